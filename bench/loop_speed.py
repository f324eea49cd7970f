"""Where the closed loop's time goes, side by side in one run: the same A1 motion in MuJoCo with the controller in
Python (``implementation="python"``), its C pieces driven by the Python loop (``"c-parts"``), one C call per tick
(``"c"``, hkd_controller_step) and the C-only loop of examples/mujoco_c (no Python; ``make example-mujoco`` builds
it). Prints each one's real-time factor, the ratios, and for the C-only loop the bound that MuJoCo's stepping and
the replans alone allow. ``python -m bench.loop_speed [--motion trot_fast] [--duration 4]`` (``make bench`` runs it).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import re  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from bench.mpc import machine  # noqa: E402
from codegen.robot import load_robot  # noqa: E402
from sim.closed_loop import ClosedLoop, SimOptions  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
C_LOOP = ROOT / "build" / "examples" / "mujoco_loop_a1"


def python_loop(robot, motion: str, duration: float, implementation: str) -> float:
    """Real-time factor of ClosedLoop.run (start-up excluded)."""
    loop = ClosedLoop(SimOptions(robot=robot.name, motion=motion, duration=duration, implementation=implementation),
                      robot=robot)
    t = time.perf_counter()
    run = loop.run()
    if run.fell_at is not None:
        raise SystemExit(f"{implementation}: the robot fell at {run.fell_at:.2f} s; the figure would not compare")
    return duration / (time.perf_counter() - t)


def c_loop(duration: float) -> dict[str, float]:
    """The C-only loop's printed figures (its motion is the one its header was exported with)."""
    out = subprocess.run([str(C_LOOP), str(ROOT / "robots" / "a1" / "a1.xml"), str(duration)], check=True,
                         capture_output=True, text=True).stdout
    rtf, bound = re.search(r"real-time factor ([\d.]+); physics \+ replans alone allow ([\d.]+)", out).groups()
    step = re.search(r"without a replan: mean ([\d.]+) us, worst ([\d.]+) us", out).groups()
    return {"rtf": float(rtf), "bound": float(bound), "step_mean_us": float(step[0]), "step_worst_us": float(step[1])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.loop_speed", description=__doc__.splitlines()[0])
    ap.add_argument("--motion", default="trot_fast", help="the C-only loop runs the motion of its exported header")
    ap.add_argument("--duration", type=float, default=4.0)
    a = ap.parse_args(argv)
    robot = load_robot("a1")
    print(f"A1 {a.motion}, {a.duration:g} s simulated, ground truth; {machine()}")
    rtf = {impl: python_loop(robot, a.motion, a.duration, impl) for impl in ("python", "c-parts", "c")}
    for impl, v in rtf.items():
        print(f"  ClosedLoop implementation={impl!r:10} real-time factor {v:5.2f}  ({v / rtf['python']:.1f}x Python)")
    if C_LOOP.is_file():
        c = c_loop(a.duration)
        print(f"  C-only loop (examples/mujoco_c)         real-time factor {c['rtf']:5.2f}  "
              f"({c['rtf'] / rtf['python']:.1f}x Python); physics + replans alone allow {c['bound']:.2f}: "
              f"{100 * c['rtf'] / c['bound']:.0f} % of that bound")
        print(f"  hkd_controller_step without a replan: mean {c['step_mean_us']:.2f} us, worst {c['step_worst_us']:.1f} us")
    else:
        print(f"  ({C_LOOP} not built: make example-mujoco)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
