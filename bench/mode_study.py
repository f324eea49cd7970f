"""How contact modes enter the generated code: one function with a runtime status vector s, or one specialisation
per mode (16). Measures CasADi instruction counts, generated C size, -O2 compile time and evaluation time, for the
two functions the solver calls at every step (step_derivatives, running_cost). Run with ``python -m
bench.mode_study`` (part of ``make bench``)."""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
from mako.template import Template

from codegen.emit import CODEGEN_OPTS, renamed
from codegen.model import build_functions
from codegen.robot import load_robot

TEMPLATES_DIR = Path(__file__).resolve().parent / "templates"

STUDIED = ("step_derivatives", "running_cost")
MODES = list(itertools.product((0, 1), repeat=4))


def _specialise(f: ca.Function, mode, name: str) -> ca.Function:
    ins = f.sx_in()
    idx = f.index_in("s")
    fixed = list(ins)
    fixed[idx] = ca.SX(ca.DM(mode))
    free = [v for i, v in enumerate(ins) if i != idx]
    names = [n for i, n in enumerate(f.name_in()) if i != idx]
    return ca.Function(name, free, f.call(fixed), names, f.name_out(), dict(cse=True))


def _compile(srcs: list[Path]) -> float:
    """Compile with make -j2 semantics (two files at a time), -O2; returns wall seconds."""
    t0 = time.perf_counter()
    procs: list[subprocess.Popen] = []
    for s in srcs:
        procs.append(subprocess.Popen(["cc", "-std=c99", "-O2", "-c", str(s), "-o", str(s.with_suffix(".o"))]))
        if len(procs) == 2:
            for p in procs:
                p.wait()
            procs = []
    for p in procs:
        p.wait()
    return time.perf_counter() - t0


def study(robot: str = "a1") -> list[dict]:
    F = build_functions(load_robot(robot))
    rows = []
    with tempfile.TemporaryDirectory(prefix="hkd-modes-") as tmp:
        d = Path(tmp)
        for variant in ("runtime s", "per mode"):
            funcs: list[ca.Function] = []
            for key in STUDIED:
                if variant == "runtime s":
                    funcs.append(renamed(F[key], f"rt_{key}"))
                else:
                    funcs += [_specialise(F[key], m, f"m{''.join(map(str, m))}_{key}") for m in MODES]
            tag = "rt" if variant == "runtime s" else "pm"
            srcs = []
            for f in funcs:
                cg = ca.CodeGenerator(f"{f.name()}.c", CODEGEN_OPTS)
                cg.add(f)
                cg.generate(str(d) + os.sep)
                srcs.append(d / f"{f.name()}.c")
            size = sum(p.stat().st_size for p in srcs)
            t_compile = _compile(srcs)
            # per-mode functions take one argument fewer (no s): the harness passes the same fixed inputs
            harness = d / f"bench_{tag}.c"
            reps = 20000
            harness.write_text(Template(filename=str(TEMPLATES_DIR / "mode_bench.c.mako")).render(
                functions=[f.name() for f in funcs], reps=reps))
            exe = d / f"bench_{tag}"
            subprocess.run(["cc", "-std=c99", "-O2", str(harness), *[str(s.with_suffix(".o")) for s in srcs],
                            "-lm", "-o", str(exe)], check=True)
            out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split()
            times = dict(zip(out[0::2], map(float, out[1::2])))
            for key in STUDIED:
                sel = [f for f in funcs if f.name().endswith(key)]
                rows.append(dict(
                    variant=variant, function=key, n_functions=len(sel),
                    instructions=sum(f.n_instructions() for f in sel) / len(sel),
                    eval_us=sum(times[f.name()] for f in sel) / len(sel)))
            rows.append(dict(variant=variant, function="(both)", compile_s=t_compile, c_bytes=size))
    return rows


def main() -> int:
    robot = sys.argv[1] if len(sys.argv) > 1 else "a1"
    rows = study(robot)
    print(f"\ncontact modes, robot {robot}: runtime status vector vs one specialisation per mode (16)")
    print(f"  {'variant':<10} {'function':<17} {'#fn':>4} {'instr/fn':>9} {'eval us':>8}")
    for r in rows:
        if "eval_us" in r:
            print(f"  {r['variant']:<10} {r['function']:<17} {r['n_functions']:>4} {r['instructions']:9.0f} "
                  f"{r['eval_us']:8.3f}")
    for r in rows:
        if "compile_s" in r:
            print(f"  {r['variant']:<10} C source {r['c_bytes'] / 1024:7.0f} KiB, -O2 compile (2 jobs) "
                  f"{r['compile_s']:6.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
