"""Solver time without the machine's interference: the same replans, replayed, each replan's best kept.

Records one benchmark run (``bench.mpc``'s moving trajectory: the plan rolled out through the HKD model with noise,
replanned every 10 ms), then replays the recorded problems on fresh solvers ``--repeats`` times and keeps, for every
replan, its fastest run. A delay of the VM hits one replay of a replan, rarely all of them, so the result is the
solver's own time. The replays are deterministic: the script checks that every replay returns the recorded cost.
Run with ``python -m bench.replay --robot a1 --motion trot`` (pinned to one core, like ``make bench``).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402

import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from bench.mpc import replan_pass  # noqa: E402
from codegen.robot import load_robot  # noqa: E402
from hkd.solver import MPC  # noqa: E402
from sim.config import load_config  # noqa: E402


def record(robot_name: str, motion_name: str, steps: int, seed: int) -> tuple[tuple, list[tuple], list[float]]:
    """The first-solve problem, the replan problems (x, t, contacts, refs) of one benchmark pass, and their costs."""
    p = replan_pass(robot_name, motion_name, 0.0, steps, seed, f"recording {robot_name} {motion_name}",
                    keep_problems=True)
    return p.start, p.problems, [i.cost for i in p.infos]


def replay(robot_name: str, first: tuple, problems: list[tuple], costs: list[float], repeats: int) -> dict:
    """Best time of every replan over ``repeats`` replays, and the time split of each replan's best replay."""
    cfg = load_config().scaled_for(load_robot(robot_name))
    best = np.full(len(problems), np.inf)
    split = np.zeros((len(problems), 3))
    for _ in tqdm(range(repeats), desc=f"replays {robot_name}", leave=False):
        mpc = MPC(robot_name, **cfg.mpc_settings())
        mpc.init(first[0], 0.0, first[1], first[2], cfg.w, cfg.w_terminal)
        for k, (x, t, c, refs) in enumerate(problems):
            info = mpc.replan(x, t, c, refs, cfg.w, cfg.w_terminal)
            if not np.isclose(info.cost, costs[k], rtol=1e-12, atol=1e-12):
                raise RuntimeError(f"replay {k}: cost {info.cost} differs from the recorded {costs[k]}")
            if info.solve_time < best[k]:
                best[k] = info.solve_time
                split[k] = [info.time_derivatives, info.time_backward, info.time_forward]
    ms = best * 1e3
    return {"replans": len(problems), "mean_ms": float(ms.mean()), "median_ms": float(np.median(ms)),
            "max_ms": float(ms.max()), "min_ms": float(ms.min()),
            "split_ms": dict(zip(("derivatives", "backward", "forward"), (split.mean(0) * 1e3).tolist()))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.replay", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="a1")
    ap.add_argument("--motion", default="trot")
    ap.add_argument("--steps", type=int, default=300, help="replans recorded (capped by the motion length)")
    ap.add_argument("--repeats", type=int, default=5, help="replays; each replan keeps its best")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)),
                    help="core to pin to (default: the last one; -1 leaves it unpinned)")
    args = ap.parse_args(argv)
    if args.cpu >= 0:
        os.sched_setaffinity(0, {args.cpu})
    first, problems, costs = record(args.robot, args.motion, args.steps, args.seed)
    r = replay(args.robot, first, problems, costs, args.repeats)
    s = r["split_ms"]
    print(f"{args.robot} {args.motion}: {r['replans']} replans, best of {args.repeats} replays: mean "
          f"{r['mean_ms']:.3f} ms, median {r['median_ms']:.3f}, max {r['max_ms']:.3f}, min {r['min_ms']:.3f} "
          f"(deriv + Q {s['derivatives']:.3f}, backward {s['backward']:.3f}, forward {s['forward']:.3f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
