"""The convex MPC's QP solve time next to the HKD-MPC replan, on the same recorded problems, as a ratio.

Records ``bench.mpc``'s moving trajectory (the HKD plan rolled out through the HKD model with noise, a problem
every 10 ms), then solves every recorded problem with both controllers in turn, ``--repeats`` times, keeping each
problem's best time: HKD-MPC's replan (the C solver's own time), and cmpc's OSQP update + solve (OSQP's own time)
and its whole replan in Python (building the QP's matrices included). Both warm-start from their previous solve, as
in the loop. Run with ``python -m bench.cmpc_time --robot a1 --motion trot`` (``make bench`` runs it pinned to one
core).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from bench.mpc import machine  # noqa: E402
from bench.replay import record  # noqa: E402
from codegen.robot import load_robot  # noqa: E402
from hkd.model import CompiledModel  # noqa: E402
from hkd.solver import MPC  # noqa: E402
from sim.cmpc import ConvexMPC  # noqa: E402
from sim.config import load_config  # noqa: E402
from sim.gaits import load_motion  # noqa: E402
from sim.reference import ReferenceGenerator  # noqa: E402


def hkd_times(robot_name: str, first: tuple, problems: list) -> np.ndarray:
    cfg = load_config().scaled_for(load_robot(robot_name))
    mpc = MPC(robot_name, **cfg.mpc_settings())
    mpc.init(first[0], 0.0, first[1], first[2], cfg.w, cfg.w_terminal)
    return np.array([mpc.replan(x, t, c, refs, cfg.w, cfg.w_terminal).solve_time for x, t, c, refs in problems])


def cmpc_times(robot_name: str, motion_name: str, problems: list) -> tuple[np.ndarray, np.ndarray, int]:
    robot = load_robot(robot_name)
    cfg = load_config().scaled_for(robot)
    ref = ReferenceGenerator(robot, load_motion(motion_name), CompiledModel(robot_name), N=cfg.N, dt=cfg.dt)
    ctrl = ConvexMPC(robot, cfg, ref)
    osqp, wall, failed = [], [], 0
    for x, t, c, refs in problems:
        t0 = time.perf_counter()
        report = ctrl.replan(t, x, c, refs)
        wall.append(time.perf_counter() - t0)
        osqp.append(ctrl.last_osqp_time)
        failed += not report.ok
    return np.array(osqp), np.array(wall), failed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.cmpc_time", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", nargs="*", default=["a1", "mini_cheetah"])
    ap.add_argument("--motion", default="trot")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)),
                    help="core to pin to (default: the last one; -1 leaves it unpinned)")
    args = ap.parse_args(argv)
    if args.cpu >= 0:
        os.sched_setaffinity(0, {args.cpu})
    print(f"{machine()}; best of {args.repeats} passes per problem")
    print(f"{'robot':14s} {'problems':>8s} {'HKD replan ms':>14s} {'cmpc OSQP ms':>13s} {'cmpc whole ms':>14s} "
          f"{'OSQP / HKD':>11s} {'whole / HKD':>12s}")
    for robot in args.robot:
        first, problems, _ = record(robot, args.motion, args.steps, 0)
        best = {k: np.full(len(problems), np.inf) for k in ("hkd", "osqp", "wall")}
        failed = 0
        for _ in tqdm(range(args.repeats), desc=f"{robot} passes", leave=False):
            best["hkd"] = np.minimum(best["hkd"], hkd_times(robot, first, problems))
            osqp, wall, failed = cmpc_times(robot, args.motion, problems)
            best["osqp"], best["wall"] = np.minimum(best["osqp"], osqp), np.minimum(best["wall"], wall)
        ms = {k: v * 1e3 for k, v in best.items()}
        print(f"{robot:14s} {len(problems):8d} {ms['hkd'].mean():8.3f} / {ms['hkd'].max():4.2f} "
              f"{ms['osqp'].mean():7.3f} / {ms['osqp'].max():4.2f} {ms['wall'].mean():8.3f} / {ms['wall'].max():4.2f} "
              f"{ms['osqp'].mean() / ms['hkd'].mean():10.2f}x {ms['wall'].mean() / ms['hkd'].mean():11.2f}x"
              + (f"  ({failed} cmpc solves failed)" if failed else ""))
    print("(mean / max ms; the cmpc QP has a 10-step horizon of 0.03 s, the HKD-MPC problem 50 steps of 0.01 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
