"""The emitted form of ``q_function_<mode>``: CasADi derivatives plus products specialised to the mode's sparsity.

The symbolic ``q_function_<mode>`` (model.py) is the reference. Emitted by CasADi as one straight-line function, it
is about 93 KB of scalar machine code for a two-stance mode. That is too large to stay in the instruction cache
between the steps of a backward sweep, and there it ran up to 55 % slower than back to back (bench/q_study.py).
Here the C is split in two:

- ``q_derivatives_<mode>``, CasADi-generated. It returns the nonzeros of A, B (kept columns), lx, lu, lxx, luu and
  lux at one point: the first derivatives of paper eq. (1) and of the stage cost with the barrier, and its second
  derivatives (Gauss-Newton in the reach rows, model.HKDModel.reach_curvature).
- ``q_function_<mode>``, rendered from ``templates/q_function.c.mako``. It calls the derivatives and forms the
  products with V. The loops run over the structural nonzeros of A and B, which are fixed at generation time, so
  each loop is a 24-long vector update the compiler vectorises.
  Qx = lx + A'vx, Qxx = lxx + A'VA, [Qux | Qu] = [lux + B'VA | lu + B'vx], Quu = luu + B'VB.

Both have the symbolic function's inputs and outputs, and tests/test_generated.py compares them with it."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from . import model as hkd


@dataclass(frozen=True)
class QKernel:
    """One mode's derivative function and the patterns the template loops over. Pattern lists hold
    (row, column, nonzero index) of each output's structural nonzeros, in CasADi's compressed-column order."""

    mode: int
    derivatives: ca.Function  # (x, u, ref, w, dt, eps, delta) -> (lx, lu, A, B, lxx, luu, lux); lx, lu dense
    a: list[tuple[int, int, int]]    # A = dx+/dx (24 x 24)
    b: list[tuple[int, int, int]]    # B over the kept controls (24 x 12)
    lxx: list[tuple[int, int, int]]  # lower triangle of lxx (24 x 24)
    luu: list[tuple[int, int, int]]  # lower triangle of luu + dt barrier Hessian over the kept controls (12 x 12)
    lux: list[tuple[int, int, int]]  # lux over the kept controls (12 x 24)

    def column(self, pattern: str, c: int) -> list[tuple[int, int]]:
        """(row, nonzero index) of column c of one pattern."""
        return [(r, e) for r, cc, e in getattr(self, pattern) if cc == c]

    def work(self) -> tuple[int, int, int, int]:
        """(sz_arg, sz_res, sz_iw, sz_w) of the emitted q_function (its call of the derivatives takes its argument
        and result arrays from the stack)."""
        return 9, 4, self.derivatives.sz_iw(), _layout(self)[1]

    def flops(self) -> int:
        """Arithmetic of one call: the derivatives' CasADi instructions plus the kernel's multiply-adds."""
        nx, na = hkd.NX, hkd.NKEPT
        fl = arithmetic_ops(self.derivatives)
        fl += 2 * nx * len(self.a) + 2 * len(self.a)                      # M = V A, Qx
        fl += sum(2 * (nx - (c & ~3)) * len(self.column("a", c)) for c in range(nx))  # Qxx, lower
        fl += 2 * (2 * nx + 1) * len(self.b)                              # [Qux | Qu], V B
        fl += sum(2 * len(self.column("b", a1)) * (a1 + 1) for a1 in range(na))       # Quu, lower
        return fl + len(self.lxx) + len(self.luu) + len(self.lux)


def arithmetic_ops(f: ca.Function) -> int:
    """Instructions of an SX function that compute (not inputs, outputs or constants): its flop count."""
    skip = (ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST)
    return sum(1 for k in range(f.n_instructions()) if f.instruction_id(k) not in skip)


def _pattern(sp: ca.Sparsity) -> list[tuple[int, int, int]]:
    colind, row = sp.colind(), sp.row()
    return [(row[e], c, e) for c in range(sp.size2()) for e in range(colind[c], colind[c + 1])]


def build_kernel(m: hkd.HKDModel, mode: int) -> QKernel:
    SX = ca.SX
    x, u = SX.sym("x", hkd.NX), SX.sym("u", hkd.NU)
    ref, w = SX.sym("ref", hkd.NREF), SX.sym("w", hkd.NW)
    dt, eps, delta = SX.sym("dt"), SX.sym("eps"), SX.sym("delta")
    s = ca.DM(hkd.mode_status(mode))
    kept = hkd.kept_controls(mode)
    A, B, lx, lu, lxx, luu, lux = m.stage_derivatives(x, u, s, ref, w, dt, eps, delta)
    outs = [ca.densify(lx), ca.densify(lu[kept]), A, B[:, kept], ca.tril(lxx), ca.tril(luu[kept, kept]),
            lux[kept, :]]  # the kernel indexes lx, lu as dense
    f = ca.Function(f"q_derivatives_{hkd.mode_bits(mode)}", [x, u, ref, w, dt, eps, delta], outs,
                    ["x", "u", "ref", "w", "dt", "eps", "delta"], ["lx", "lu", "A", "B", "lxx", "luu", "lux"],
                    dict(cse=True))
    return QKernel(mode, f, *(_pattern(f.sparsity_out(i)) for i in range(2, 7)))


def build_kernels(robot) -> dict[int, QKernel]:
    m = hkd.HKDModel(robot)
    return {mode: build_kernel(m, mode) for mode in range(hkd.NMODE)}


def _aligned(n: int) -> int:
    return (n + 7) // 8 * 8  # 64-byte blocks when w is 64-byte aligned (the runtime's arena is)


def _layout(k: QKernel) -> tuple[list[tuple[str, int]], int]:
    """Offsets in w of the derivative outputs and the kernel's blocks, and the total."""
    nx, nua = hkd.NX, hkd.NKEPT
    sizes = [("lx", nx), ("lu", nua), ("a_nz", len(k.a)), ("b_nz", len(k.b)), ("lxx", len(k.lxx)),
             ("luu", len(k.luu)), ("lux", len(k.lux)), ("v_full", nx * nx), ("m_va", nx * nx), ("mt_va", nx * nx),
             ("v_b", nx * nua)]
    offsets, off = [], _aligned(k.derivatives.sz_w())  # CasADi's bound on the derivatives' own work
    for key, n in sizes:
        offsets.append((key, off))
        off += _aligned(max(n, 1))
    return offsets, off


def render(robot_name: str, k: QKernel, lookup) -> dict[str, str]:
    """C source and header of ``<robot>_q_function_<mode>`` (the derivatives are emitted by CasADi as usual)."""
    f = k.derivatives
    nx, nua, qrow = hkd.NX, hkd.NKEPT, hkd.QROW
    offsets, off = _layout(k)
    sz_arg, sz_res, sz_iw, _ = k.work()
    bits = hkd.mode_bits(k.mode)
    ctx = dict(name=robot_name, fname=hkd.q_function_name(k.mode), dname=f.name(), bits=bits, k=k, nx=nx, nua=nua,
               qrow=qrow, offsets=offsets, sz_w=off, sz_arg=sz_arg, sz_res=sz_res, sz_iw=sz_iw,
               d_sz_arg=f.sz_arg(), d_sz_res=f.sz_res(), d_n_in=f.n_in(), n_in=9, n_out=4,
               sp_in=[(nx, 1), (hkd.NU, 1), (hkd.NREF, 1), (hkd.NW, 1), (1, 1), (1, 1), (1, 1), (nx, 1), (nx, nx)],
               sp_out=[(nx, 1), (nx, nx), (qrow, nua), (nua, nua)])
    fn = f"{robot_name}_{hkd.q_function_name(k.mode)}"
    return {f"{fn}.c": lookup.get_template("q_function.c.mako").render(**ctx),
            f"{fn}.h": lookup.get_template("q_function.h.mako").render(**ctx)}
