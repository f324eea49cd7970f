"""A linear-quadratic stand-in for a generated model: an ``hkd_model`` table whose functions are numpy callbacks.

x+ = A x + B u + c, l = dt [ 1/2 x'Qx + 1/2 u'Ru + u'Sx + q'x + r'u ], terminal 1/2 x'Qf x + qf'x, no barrier, no
touchdowns. With every leg in stance only the GRF columns of B act (the runtime holds the joint-velocity commands
at 0), so the numpy reference restricts B, R, S, r to those 12 controls."""

from __future__ import annotations

import ctypes as C
from dataclasses import dataclass

import numpy as np

from hkd.abi import FUNCTIONS, NREF, NW, NWT

NX = NU = 24
EVAL = C.CFUNCTYPE(C.c_int, C.POINTER(C.POINTER(C.c_double)), C.POINTER(C.POINTER(C.c_double)),
                   C.POINTER(C.c_int), C.POINTER(C.c_double), C.c_int)
WORK = C.CFUNCTYPE(C.c_int, C.POINTER(C.c_int), C.POINTER(C.c_int), C.POINTER(C.c_int), C.POINTER(C.c_int))


class HkdFunction(C.Structure):
    _fields_ = [("name", C.c_char_p), ("eval", EVAL), ("work", WORK), ("sparsity_out", C.c_void_p),
                ("n_in", C.c_int), ("n_out", C.c_int)]  # sparsity_out NULL: dense outputs


class HkdModel(C.Structure):
    """Mirror of ``hkd_model`` in generated/hkd_model.h."""

    _fields_ = [("name", C.c_char_p), ("mass", C.c_double), ("inertia", C.c_double * 9),
                ("com_in_trunk", C.c_double * 3), ("hip_positions", C.c_double * 12),
                ("q_default", C.c_double * 12), ("q_lower", C.c_double * 12), ("q_upper", C.c_double * 12),
                ("dq_max", C.c_double * 12), ("tau_max", C.c_double * 12), ("armature", C.c_double * 12),
                ("foot_radius", C.c_double),
                ("mu", C.c_double), ("standing_height", C.c_double), ("max_sz_arg", C.c_int),
                ("max_sz_res", C.c_int), ("max_sz_iw", C.c_int), ("max_sz_w", C.c_int),
                ("q_flops", C.c_int * 16), ("fn", HkdFunction * len(FUNCTIONS))]  # no q_function_/stage_<mode>


# argument and result sizes of each function, in hkd_function_id order
SIGNATURES = [
    ("step", [24, 24, 4, 1], [24]),
    ("step_derivatives", [24, 24, 4, 1], [24, 576, 576]),
    ("reset_map", [24, 4, 4], [24, 576]),
    ("touchdown_constraint", [24, 1], [4, 96]),
    ("touchdown_hessian", [24, 4], [576]),
    ("running_cost", [24, 24, 4, NREF, NW, 1], [1, 24, 24, 576, 576, 576]),
    ("terminal_cost", [24, 4, NREF, NWT], [1, 24, 576]),
    ("grf_constraints", [24, 4], [20, 480]),
    ("grf_barrier", [24, 4, 1, 1], [1, 24, 576]),
    ("grf_barrier_leg", [3, 1, 1], [1, 3, 9]),
    ("limb_constraints", [24, 24, 4, NREF, NW], [16]),
    ("stance_torque_map", [3, 12], [36]),
    ("grf_reference", [4], [12]),
    ("foot_positions", [6, 12], [12]),
    ("leg_kinematics", [12], [12, 36]),
    ("foot_kinematics", [3, 3, 12, 12], [12, 12]),
    ("com_offset", [12], [3, 36]),
]
assert [name for name, _, _ in SIGNATURES] == list(FUNCTIONS[:len(SIGNATURES)]), "SIGNATURES out of the ABI's order"


@dataclass
class LQProblem:
    A: np.ndarray
    B: np.ndarray
    c: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    S: np.ndarray  # (NU, NX)
    q: np.ndarray
    r: np.ndarray
    Qf: np.ndarray
    qf: np.ndarray
    dt: float = 0.01


def random_lq(seed: int = 0) -> LQProblem:
    rng = np.random.default_rng(seed)
    A = np.eye(NX) + 0.05 * rng.standard_normal((NX, NX))
    B = 0.1 * rng.standard_normal((NX, NU))
    G = rng.standard_normal((NX + NU, NX + NU))
    H = G @ G.T / (NX + NU) + 0.5 * np.eye(NX + NU)  # joint PD Hessian [[Q, S'], [S, R]]
    Gf = rng.standard_normal((NX, NX))
    return LQProblem(A=A, B=B, c=0.01 * rng.standard_normal(NX), Q=H[:NX, :NX], R=H[NX:, NX:], S=H[NX:, :NX],
                     q=rng.standard_normal(NX), r=rng.standard_normal(NU), Qf=Gf @ Gf.T / NX + np.eye(NX),
                     qf=rng.standard_normal(NX))


class LQModel:
    """Keeps the ctypes table and its callbacks alive; ``address`` goes to ``MPC(model=...)``."""

    def __init__(self, p: LQProblem):
        self.p = p
        self.table = HkdModel()
        self.table.name = b"lq"
        self.table.mass = 1.0
        self.table.max_sz_arg = self.table.max_sz_res = 6
        self._callbacks = []
        work = WORK(self._work)
        self._callbacks.append(work)
        for i, (name, ins, outs) in enumerate(SIGNATURES):
            impl = getattr(self, f"_{name}", None) or self._zeros(outs)
            cb = EVAL(self._wrap(impl, ins, outs))
            self._callbacks.append(cb)
            self.table.fn[i] = HkdFunction(name.encode(), cb, work, None, len(ins), len(outs))
        self.address = C.addressof(self.table)

    @staticmethod
    def _work(a, r, iw, w):
        a[0], r[0], iw[0], w[0] = 6, 6, 0, 0
        return 0

    @staticmethod
    def _wrap(impl, ins, outs):
        def cb(arg, res, iw, w, mem):
            try:
                x = [np.ctypeslib.as_array(arg[i], shape=(n,)).copy() for i, n in enumerate(ins)]
                y = impl(*x)
                for i, n in enumerate(outs):
                    if res[i]:  # the runtime passes NULL for results it does not need
                        np.ctypeslib.as_array(res[i], shape=(n,))[:] = np.asarray(y[i], dtype=float).ravel(order="F")
                return 0
            except Exception:  # pragma: no cover - reported to C as an evaluation error
                return 1
        return cb

    @staticmethod
    def _zeros(outs):
        """Functions the LQ problem does not use (barrier, GRF reference, kinematics): zero outputs."""
        return lambda *args: [np.zeros(n) for n in outs]

    # the LQ model
    def _step(self, x, u, s, dt):
        return [self.p.A @ x + self.p.B @ u + self.p.c]

    def _step_derivatives(self, x, u, s, dt):
        return [self.p.A @ x + self.p.B @ u + self.p.c, self.p.A, self.p.B]

    def _running_cost(self, x, u, s, ref, w, dt):
        p, h = self.p, float(dt[0])
        l = 0.5 * x @ p.Q @ x + 0.5 * u @ p.R @ u + u @ p.S @ x + p.q @ x + p.r @ u
        return [[h * l], h * (p.Q @ x + p.S.T @ u + p.q), h * (p.R @ u + p.S @ x + p.r), h * p.Q, h * p.R, h * p.S]

    def _terminal_cost(self, x, s, ref, w):
        p = self.p
        return [[0.5 * x @ p.Qf @ x + p.qf @ x], p.Qf @ x + p.qf, p.Qf]

    def _reset_map(self, x, s0, s1):
        return [x, np.eye(NX)]

    def _touchdown_constraint(self, x, ground):
        return [np.zeros(4), np.zeros(96)]


def lq_reference(p: LQProblem, x0: np.ndarray, N: int, active: np.ndarray):
    """Dense KKT solution of the LQ problem (single shooting, controls restricted to ``active``):
    (X (N+1, 24), U (N, 24), cost, dJ/dx0, K0 = du_0/dx0 (24, 24))."""
    na = len(active)
    Ba, Ra, Sa, ra = p.B[:, active], p.R[np.ix_(active, active)], p.S[active, :], p.r[active]
    # x_k = Phi_k x0 + Gam_k z + psi_k with z = [u_0; ...; u_{N-1}] (active entries only)
    Phi = [np.eye(NX)]
    Gam = [np.zeros((NX, N * na))]
    psi = [np.zeros(NX)]
    for k in range(N):
        G = p.A @ Gam[k]
        G[:, k * na:(k + 1) * na] += Ba
        Phi.append(p.A @ Phi[k])
        Gam.append(G)
        psi.append(p.A @ psi[k] + p.c)
    # J(z, x0) = 1/2 z'Hz + z'(F x0 + g) + ..., assembled term by term
    H = np.zeros((N * na, N * na))
    F = np.zeros((N * na, NX))
    g = np.zeros(N * na)
    dt = p.dt
    for k in range(N + 1):
        Q, q = (p.Qf, p.qf) if k == N else (dt * p.Q, dt * p.q)
        Gk = Gam[k]
        H += Gk.T @ Q @ Gk
        F += Gk.T @ Q @ Phi[k]
        g += Gk.T @ (Q @ psi[k] + q)
        if k < N:
            E = np.zeros((na, N * na))
            E[:, k * na:(k + 1) * na] = np.eye(na)
            H += dt * (E.T @ Ra @ E + E.T @ Sa @ Gk + Gk.T @ Sa.T @ E)
            F += dt * E.T @ Sa @ Phi[k]
            g += dt * (E.T @ (Sa @ psi[k] + ra))
    z = np.linalg.solve(H, -(F @ x0 + g))
    K0 = np.zeros((NU, NX))
    K0[active, :] = -np.linalg.solve(H, F)[:na, :]
    X = np.array([Phi[k] @ x0 + Gam[k] @ z + psi[k] for k in range(N + 1)])
    U = np.zeros((N, NU))
    U[:, active] = z.reshape(N, na)
    cost = 0.0
    for k in range(N):
        x, u = X[k], U[k]
        cost += dt * (0.5 * x @ p.Q @ x + 0.5 * u @ p.R @ u + u @ p.S @ x + p.q @ x + p.r @ u)
    cost += 0.5 * X[N] @ p.Qf @ X[N] + p.qf @ X[N]
    # envelope theorem: dJ*/dx0 = partial derivative at fixed optimal z
    grad = np.zeros(NX)
    for k in range(N + 1):
        x = X[k]
        if k == N:
            gx = p.Qf @ x + p.qf
        else:
            gx = dt * (p.Q @ x + p.S.T @ U[k] + p.q)
        grad += Phi[k].T @ gx
    return X, U, cost, grad, K0
