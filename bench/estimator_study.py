"""The state estimators side by side in the closed loop: ground truth, the Kalman filter on MuJoCo's leg kinematics
("kf") and the same filter on the IMU and joint encoders with the kinematics in C ("kf-encoders"), over seeds, for
each robot and gait. Prints falls, the worst pitch and the mean forward speed against the command, per estimator,
and the issue 16 targets (no fall, pitch within 0.1 rad of ground truth, speed within 5 % of the command); the speed
is also given against the ground-truth run's, which misses the command on its own in some gaits. Run with
``python -m bench.estimator_study [--seeds 10] [--robots a1 mini_cheetah] [--motions trot bound]``."""

from __future__ import annotations

import argparse
from datetime import date

import numpy as np

from sim.closed_loop import SimOptions, run
from sim.gaits import load_motion
from sim.report import machine_description

ESTIMATORS = ("truth", "kf", "kf-encoders")
PITCH_MARGIN = 0.1  # rad above the ground-truth run's worst pitch (issue 16)
SPEED_TOLERANCE = 0.05  # of the commanded speed


def commanded_speed(motion: str, duration: float | None) -> float:
    """The commanded forward speed over the run's second half, where sim/metrics.py takes the mean forward speed."""
    m = load_motion(motion)
    end = duration or m.duration
    times = np.linspace(end / 2, end, 200, endpoint=False)
    segment = np.searchsorted(m.starts, times, side="right") - 1
    return float(np.mean([m.segments[i].vx for i in segment]))


def study(robot: str, motion: str, seeds: int, duration: float | None) -> list[str]:
    rows, truth_pitch, truth_speed, command = [], None, None, commanded_speed(motion, duration)
    for estimator in ESTIMATORS:
        runs = [run(SimOptions(robot=robot, motion=motion, estimator=estimator, seed=seed, duration=duration)).metrics
                for seed in range(1 if estimator == "truth" else seeds)]
        falls = sum(bool(m["fell"]) for m in runs)
        pitch = max(m["max_pitch"] for m in runs)
        speeds = np.array([m["mean_forward_velocity"] for m in runs])
        if estimator == "truth":
            truth_pitch, truth_speed = pitch, speeds[0]
        speed_error = np.abs(speeds / command - 1.0).max() if command else float("nan")
        from_truth = np.abs(speeds / truth_speed - 1.0).max() if truth_speed else float("nan")
        met = falls == 0 and pitch <= truth_pitch + PITCH_MARGIN and speed_error <= SPEED_TOLERANCE
        rows.append(f"| {robot} | {motion} | {estimator} | {len(runs)} | {falls} | {pitch:.3f} | "
                    f"{speeds.min():.3f}-{speeds.max():.3f} ({command:.2f}) | {100 * speed_error:.1f} % | "
                    f"{100 * from_truth:.1f} % | {'yes' if met else 'no'} |")
        print(rows[-1], flush=True)
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--robots", nargs="+", default=["a1", "mini_cheetah"])
    p.add_argument("--motions", nargs="+", default=["trot", "bound"])
    p.add_argument("--duration", type=float, default=None, help="s per run (default: the motion's length)")
    a = p.parse_args()
    print(f"# estimators on {machine_description()}, {date.today()}")
    print("| robot | motion | estimator | runs | falls | worst pitch (rad) | forward speed, m/s (command) | "
          "worst speed error | from the truth run's speed | targets met |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for robot in a.robots:
        for motion in a.motions:
            study(robot, motion, a.seeds, a.duration)


if __name__ == "__main__":
    main()
