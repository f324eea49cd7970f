"""Who should assemble the per-step Q-function: hand-written kernels, CasADi, or CasADi plus a generated kernel?

Builds the Q-function of one step (``HKDModel.q_function``: the same model, cost and barrier the solver uses) over
all 24 controls, ``(x, u, s, ref, w, dt, eps, delta, vx, vxx) -> (Qx, Qu, Qxx, Quu, Qux)`` with Qxx, Quu as lower
triangles. It generates it twice as one CasADi function, with a runtime contact status s and specialised to the trot
mode FR + RL, compiles both with the Makefile's flags for generated code, and times them on one point against
- the hand path ``hkd_step_derivatives`` + ``hkd_q_assembly`` (sparse kernels over patterns probed at run time), and
- the committed model's ``q_function_1001`` (codegen/q_kernel.py: CasADi derivatives + a Mako kernel over the
  mode's fixed patterns), the runtime's default,
checking that all four give the same numbers. Each is timed back to back and with another function called before
each call, as in a backward sweep. Run with ``python -m bench.q_study [robot]`` (part of ``make bench``); its own
functions are generated in a temporary folder and not committed."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca

from codegen.emit import CODEGEN_OPTS, ROOT
from codegen.model import NLEG, NREF, NU, NW, NX, HKDModel
from codegen.robot import load_robot

TROT = (1.0, 0.0, 0.0, 1.0)
HARNESS = ROOT / "bench" / "c" / "bench_q_assembly.c"


def q_assembly(robot_name: str, mode: tuple[float, ...] | None = None, name: str = "q_assembly") -> ca.Function:
    """HKDModel.q_function over all 24 controls, with V symmetric from its lower triangle; s fixed if mode is given."""
    m = HKDModel(load_robot(robot_name))
    SX = ca.SX
    x, u, s = SX.sym("x", NX), SX.sym("u", NU), SX.sym("s", NLEG)
    ref, w, dt = SX.sym("ref", NREF), SX.sym("w", NW), SX.sym("dt")
    eps, delta = SX.sym("eps"), SX.sym("delta")
    vx, vl = SX.sym("vx", NX), SX.sym("vxx_lower", NX * (NX + 1) // 2)
    V = ca.tril2symm(SX(ca.Sparsity.lower(NX), vl))
    Qx, Qxx, Qu, Quu, Qux = m.q_function(x, u, ca.DM(mode) if mode is not None else s, ref, w, dt, eps, delta, vx, V)
    ins = [x, u, s, ref, w, dt, eps, delta, vx, vl]
    names = ["x", "u", "s", "ref", "w", "dt", "eps", "delta", "vx", "vxx_lower"]
    if mode is not None:
        del ins[2], names[2]
    return ca.Function(name, ins, [Qx, Qu, ca.tril(Qxx), ca.tril(Quu), Qux], names, ["Qx", "Qu", "Qxx", "Quu", "Qux"],
                       dict(cse=True))


OPT = ("-O2", "-march=native", "-ffp-contract=fast")  # the Makefile's flags for generated code


def study(robot: str = "a1", reps: int = 20000, opt: tuple[str, ...] = OPT) -> dict:
    """Generate, compile (at ``opt``), run the harness; timings and the largest relative difference."""
    build = ROOT / "build"
    libs = [build / "libhkd_runtime.a", build / robot / f"lib{robot}_hkd.a"]
    for lib in libs:
        if not lib.is_file():
            raise FileNotFoundError(f"{lib} not found: run `make` first")
    with tempfile.TemporaryDirectory(prefix="hkd-q-") as tmp:
        d = Path(tmp)
        funcs = {"rt": q_assembly(robot, None, f"{robot}_q_rt"), "mode": q_assembly(robot, TROT, f"{robot}_q_mode")}
        srcs, info = [], {}
        for tag, f in funcs.items():
            cg = ca.CodeGenerator(f"{f.name()}.c", CODEGEN_OPTS)
            cg.add(f)
            cg.generate(str(d) + os.sep)
            src = d / f"{f.name()}.c"
            t0 = time.perf_counter()
            subprocess.run(["cc", "-std=c99", *opt, "-c", str(src), "-o", str(src.with_suffix(".o"))], check=True)
            info[tag] = dict(instructions=f.n_instructions(), c_kib=src.stat().st_size / 1024,
                             compile_s=time.perf_counter() - t0)
            srcs.append(src.with_suffix(".o"))
        exe = d / "bench_q"
        subprocess.run(["cc", "-std=c99", *opt, "-Iruntime_c/include", "-Iruntime_c/src", "-Igenerated", f"-DHKD_MODEL_FN={robot}_model",
                        f"-DQ_RT={robot}_q_rt", f"-DQ_MODE={robot}_q_mode", str(HARNESS), *map(str, srcs),
                        *map(str, libs), "-lm", "-o", str(exe)], check=True, cwd=ROOT)
        out = subprocess.run([str(exe), str(reps)], check=True, capture_output=True, text=True).stdout
    vals = dict(line.split() for line in out.strip().splitlines())
    res = {"robot": robot, "mode": "trot (FR+RL stance)", "generated": info,
           **{f"{key}_us": float(vals[f"{key}_us"]) for key in ("hand", "gen_rt", "gen_mode", "model")},
           **{f"{key}_sweep_us": float(vals[f"{key}_sweep_us"]) for key in ("hand", "gen_rt", "gen_mode", "model")},
           **{f"max_rel_diff_{key}": float(vals[f"diff_{key}"]) for key in ("rt", "mode", "model")}}
    return res


def print_study(r: dict) -> None:
    print(f"\nQ-function of one step, robot {r['robot']}, {r['mode']} (derivatives included, one core), us per call:")
    print(f"  {'':58s} {'back to back':>12s} {'in a sweep':>10s}")
    rows = (("hand", "hand-written sparse kernels (generated_q_function = 0)", ""),
            ("gen_rt", "one CasADi function, runtime s", "rt"),
            ("gen_mode", "one CasADi function, trot-specialised", "mode"),
            ("model", "CasADi derivatives + pattern kernel (runtime default)", "model"))
    for key, label, diff in rows:
        extra = ""
        if key in ("gen_rt", "gen_mode"):
            g = r["generated"][key.removeprefix("gen_")]
            extra = f"  ({g['instructions']} SX instructions, {g['c_kib']:.0f} KiB C, compile {g['compile_s']:.1f} s)"
        if diff:
            extra += f"  max rel. diff {r[f'max_rel_diff_{diff}']:.1e}"
        print(f"  {label:58s} {r[f'{key}_us']:12.2f} {r[f'{key}_sweep_us']:10.2f}{extra}")


def main() -> int:
    robot = sys.argv[1] if len(sys.argv) > 1 else "a1"
    r = study(robot)
    print_study(r)
    out = ROOT / "build" / f"q_study_{robot}.json"
    out.write_text(json.dumps(r, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
