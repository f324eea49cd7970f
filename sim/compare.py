"""HKD-MPC against the convex MPC baseline, side by side (``python -m sim.compare``, ``make compare``).

The same robot, motions, reference generator, leg controller, simulator and metrics for both controllers. For
each robot: stand, trot at 0.5 and 1.0 m/s, pace, bound, trot -> bound -> trot, turning, the agile motions, and
the largest trunk push survived in each horizontal direction during a trot (bisection over the impulse). Writes
build/compare/compare.json, compare.md (the tables) and, for every run that falls, its plots in
build/compare/<robot>_<case>_<controller>/.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

from tqdm import tqdm  # noqa: E402

from .closed_loop import Push, SimOptions, run  # noqa: E402
from .report import write_plots  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "build" / "compare"
CONTROLLERS = ("hkd", "cmpc")
PUSH_DIRECTIONS = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+y": (0.0, 1.0), "-y": (0.0, -1.0)}
PUSH_T, PUSH_DURATION, PUSH_RUN = 2.0, 0.1, 4.0  # s: a 0.1 s push at 2 s into a 4 s trot at 0.5 m/s
PUSH_MAX = 3.0  # N s per kg of robot mass: the bisection's upper end (A1: 41 N s, a 3 m/s change of velocity)
PUSH_STEPS = 6  # bisection steps: the impulse to within PUSH_MAX / 64


@dataclass(frozen=True)
class Case:
    name: str
    motion: str
    duration: float | None = None


def cases(robot: str) -> list[Case]:
    agile = "" if robot == "a1" else "_low"  # the A1 leap and run-jump-run are tuned on A1 (see sim/suite.py)
    return [Case("stand", "stand", 3.0), Case("trot 0.5 m/s", "trot", 5.0), Case("trot 1.0 m/s", "trot_fast"),
            Case("pace", "pace"), Case("bound", "bound", 6.0), Case("trot-bound-trot", "trot_bound_trot"),
            Case("turn", "turn"), Case("leap", f"leap{agile}"), Case("run-jump-run", f"run_jump_run{agile}"),
            Case("mixed hopping", "mixed_hopping"), Case("continuous jumping", "continuous_jumping")]


def row(metrics: dict) -> dict:
    """What the table shows of one run."""
    flights = metrics["flights"]
    return {"fell": metrics["fell"], "fell_at": metrics["fell_at"], "v_rms": metrics["vel_rms_error"],
            "h_rms": metrics["height_rms_error"], "slip": metrics["slip_m"], "solve_ms": metrics["solve_ms"],
            "peak_height": max((f["peak_height"] for f in flights), default=None),
            "flight_distance": max((f["distance"] for f in flights), default=None), "flights": len(flights),
            "status_counts": metrics["status_counts"]}


def run_case(robot: str, case: Case, controller: str) -> dict:
    r = run(SimOptions(robot=robot, motion=case.motion, duration=case.duration, seed=0, controller=controller))
    if r.metrics["fell"]:
        write_plots(r, OUT / f"{robot}_{case.motion}_{controller}")
    return row(r.metrics)


def survives_push(robot: str, controller: str, direction: tuple[float, float], impulse: float, mass: float) -> bool:
    force = impulse / PUSH_DURATION
    push = Push(t=PUSH_T, force=(direction[0] * force, direction[1] * force, 0.0), duration=PUSH_DURATION)
    r = run(SimOptions(robot=robot, motion="trot", duration=PUSH_RUN, seed=0, controller=controller, push=push))
    return not r.metrics["fell"]


def largest_push(robot: str, controller: str, direction: tuple[float, float], mass: float) -> float:
    """The largest impulse (N s) survived, by bisection on [0, PUSH_MAX m]."""
    low, high = 0.0, PUSH_MAX * mass
    if survives_push(robot, controller, direction, high, mass):
        return high
    for _ in range(PUSH_STEPS):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if survives_push(robot, controller, direction, mid, mass) else (low, mid)
    return low


def markdown(results: dict) -> str:
    lines = []
    for robot, data in results.items():
        lines += [f"### {robot}", "", "| motion | HKD-MPC | cmpc |", "|---|---|---|"]
        for name, by in data["cases"].items():
            lines.append(f"| {name} | {_cell(by['hkd'])} | {_cell(by['cmpc'])} |")
        for d, by in data["pushes"].items():
            lines.append(f"| push {d} (largest survived) | {by['hkd']:.1f} N s | {by['cmpc']:.1f} N s |")
        lines.append("")
    return "\n".join(lines)


def _cell(r: dict) -> str:
    head = f"**falls** at {r['fell_at']:.2f} s" if r["fell"] else "ok"
    text = f"{head}; v {r['v_rms']:.3f}, h {r['h_rms']:.3f}, slip {r['slip']:.2f}"
    if r["flights"]:
        text += f"; apex {r['peak_height']:.2f} m, flight {r['flight_distance']:.2f} m"
    return text + f"; solve {r['solve_ms']['mean']:.2f} / {r['solve_ms']['max']:.1f} ms"


def main(argv=None) -> int:
    from codegen.robot import load_robot

    ap = argparse.ArgumentParser(prog="python -m sim.compare", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", nargs="*", default=["a1", "mini_cheetah"])
    ap.add_argument("--no-push", action="store_true", help="skip the push bisection (the slow part)")
    args = ap.parse_args(argv)
    results = {}
    for robot in args.robot:
        mass = load_robot(robot).mass
        todo = [(c, k) for c in cases(robot) for k in CONTROLLERS]
        data = {"cases": {}, "pushes": {}}
        for case, controller in tqdm(todo, desc=f"{robot} motions", unit="run"):
            data["cases"].setdefault(case.name, {})[controller] = run_case(robot, case, controller)
        if not args.no_push:
            for (d, v), controller in tqdm([(dv, k) for dv in PUSH_DIRECTIONS.items() for k in CONTROLLERS],
                                           desc=f"{robot} pushes", unit="bisection"):
                data["pushes"].setdefault(d, {})[controller] = largest_push(robot, controller, v, mass)
        results[robot] = data
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "compare.json").write_text(json.dumps(results, indent=2))
    (OUT / "compare.md").write_text(markdown(results))
    print(markdown(results))
    print(f"wrote {OUT / 'compare.md'} and compare.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
