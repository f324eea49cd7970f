"""What the HKD body should stand for: the trunk's CoM point (robot.toml's body.com_in_trunk, where the whole
robot's CoM is in the standing pose), or the whole robot's CoM as the legs move. Runs each motion on ground truth
three ways and prints the jumps' flights, peaks and distances against what they ask, and the bound's speed, side by
side: "trunk point" (controller.toml's mpc.whole_body_com = false), "whole-body CoM" (mpc.whole_body_com = true,
the default since 2026-12-23: the trunk point moved by c(q) from the links' masses, as a robot would compute it)
and "truth-com" (MuJoCo's own whole-robot CoM, the oracle). The legs are 56-60 % of A1's and the Mini Cheetah's
mass; in a push the trunk outruns the whole robot's CoM, and after the take-off only the CoM's speed counts. The speeds are the logged trunk point's (the same
on average), the peaks and distances the whole robot's CoM's. Run with ``python -m bench.com_study``."""

from __future__ import annotations

import argparse
from dataclasses import replace
from datetime import date

from sim.closed_loop import SimOptions, run
from sim.config import load_config
from sim.gaits import load_motion
from sim.report import machine_description

MOTIONS = {"a1": ("continuous_jumping", "leap", "run_jump_run", "bound"),
           "mini_cheetah": ("continuous_jumping", "leap_low", "run_jump_run_low", "bound")}
BODY_POINTS = {"trunk point": ("truth", False), "whole-body CoM": ("truth", True), "truth-com": ("truth-com", False)}


def summary(robot: str, motion: str, estimator: str, whole_body_com: bool) -> str:
    config = replace(load_config(), whole_body_com=whole_body_com)
    m = run(SimOptions(robot=robot, motion=motion, estimator=estimator, seed=0, config=config)).metrics
    fell = f"falls at {m['fell_at']:.2f} s" if m["fell"] else "lands"
    if not m["flights"]:
        return f"{fell}, {m['mean_forward_velocity']:.3f} m/s"
    flights = ", ".join(f"{f['flight_time']:.3f}" for f in m["flights"])
    first = max(m["flights"], key=lambda f: f["flight_time"])
    # the whole robot's CoM in every run (the body point differs between them)
    return f"{fell}; flights {flights} s; CoM peak {first['com_peak_height']:.2f} m, {first['com_distance']:.2f} m far"


def asked(motion: str) -> str:
    segments = load_motion(motion).segments
    flights = [s for s in segments if s.gait == "flight"]
    if not flights:
        return f"{segments[-1].vx:.2f} m/s"
    return ", ".join(f"{s.duration:.3f}" for s in flights) + " s" + (
        f"; apex {flights[0].apex:.2f} m over standing, {flights[0].distance:.2f} m" if len(flights) == 1 else "")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m bench.com_study", description=__doc__.splitlines()[0])
    p.add_argument("--robots", nargs="+", default=sorted(MOTIONS), choices=sorted(MOTIONS))
    args = p.parse_args(argv)
    print(f"# the HKD body point on {machine_description()}, {date.today()}, ground truth, seed 0, controller in C")
    print("| robot | motion | asks | " + " | ".join(BODY_POINTS) + " |\n|---|---|---|---|---|---|")
    for robot in args.robots:
        for motion in MOTIONS[robot]:
            cells = [summary(robot, motion, *how) for how in BODY_POINTS.values()]
            print(f"| {robot} | {motion} | {asked(motion)} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
