"""Validation suite: every motion of the simulator issues on both robots, with a summary table
(``python -m sim.suite [--only NAME ...]``, ``make sim-suite``). Writes build/sim/suite.json and one folder of
metrics and plots per run."""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from codegen.robot import load_robot  # noqa: E402

from .closed_loop import Push, SimOptions, run  # noqa: E402
from .report import write_metrics, write_plots  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "build" / "sim"
A1_MASS = 13.741  # the push test is 5 N s on A1, scaled by mass for other robots


def cases(robots: list[str]) -> list[tuple[str, str, dict]]:
    out = []
    for r in robots:
        scale = load_robot(r).mass / A1_MASS
        push = Push(t=2.0, force=(0.0, 50.0 * scale, 0.0), duration=0.1)  # 5 N s (A1) lateral
        out += [
            (f"{r}/stand", r, dict(motion="stand", duration=3.0)),
            (f"{r}/trot", r, dict(motion="trot", duration=5.0)),
            (f"{r}/trot_fast", r, dict(motion="trot_fast")),
            (f"{r}/pace", r, dict(motion="pace")),
            (f"{r}/bound", r, dict(motion="bound", duration=6.0)),
            (f"{r}/bound_fast", r, dict(motion="bound_fast", duration=8.0)),
            (f"{r}/trot_bound_trot", r, dict(motion="trot_bound_trot")),
            (f"{r}/turn", r, dict(motion="turn")),
            (f"{r}/push", r, dict(motion="trot", duration=4.0, push=push)),
            (f"{r}/push_no_gain", r, dict(motion="trot", duration=4.0, push=push, use_ddp_gain=False)),
            (f"{r}/trot_latency", r, dict(motion="trot", duration=4.0, simulate_latency=True)),
            (f"{r}/trot_kf", r, dict(motion="trot", duration=4.0, estimator="kf")),
            (f"{r}/leap", r, dict(motion="leap" if r == "a1" else "leap_low")),
            (f"{r}/run_jump_run", r, dict(motion="run_jump_run" if r == "a1" else "run_jump_run_low")),
            (f"{r}/mixed_hopping", r, dict(motion="mixed_hopping")),
            (f"{r}/continuous_jumping", r, dict(motion="continuous_jumping")),
        ]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim.suite", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", nargs="*", default=["a1", "mini_cheetah"])
    ap.add_argument("--only", nargs="*", default=None, help="case names (e.g. a1/trot) or motion names")
    args = ap.parse_args(argv)
    rows = []
    for name, robot, kw in cases(args.robot):
        if args.only and name not in args.only and name.split("/")[1] not in args.only:
            continue
        t0 = time.time()
        r = run(SimOptions(robot=robot, **kw))
        folder = OUT / "suite" / name.replace("/", "_")
        write_metrics(r, folder)
        write_plots(r, folder)
        m = r.metrics
        rows.append({"case": name, **m})
        print(f"{name:28s} fell={str(m['fell']):5s} v_rms={m['vel_rms_error']:.3f} v_mean={m['mean_forward_velocity']:.2f}"
              f" h_rms={m['height_rms_error']:.4f} dist={m['distance']:.2f} solve={m['solve_ms']['mean']:.2f}/"
              f"{m['solve_ms']['max']:.1f}ms rtf={m['realtime_factor']:.2f} slip={m['slip_m']:.2f}"
              f" ({time.time() - t0:.0f} s)", flush=True)
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / "suite.json"  # a partial run (--only) updates its cases and keeps the others
    old = {r["case"]: r for r in json.loads(path.read_text())} if path.is_file() else {}
    old.update({r["case"]: r for r in rows})
    order = [name for name, _, _ in cases(["a1", "mini_cheetah"])]
    path.write_text(json.dumps(sorted(old.values(), key=lambda r: order.index(r["case"]) if r["case"] in order
                                      else len(order)), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
