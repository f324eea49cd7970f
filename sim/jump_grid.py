"""The jump grid of issue 16: each jump motion with one of its targets changed at a time, in the closed loop.

A cell changes the motion's first flight (its time, with the distance kept, or its apex) or the plant (a trunk
payload of 10 % of the robot's mass), everything else as shipped. ``python -m sim.jump_grid`` runs every cell on
A1 and Mini Cheetah and writes build/jump_grid/grid.{md,json}: whether it fell, the peak CoM height, the distance
and time of the flight against what the motion asks, the lowest CoM height after landing (as a fraction of the
standing height) and the landing's peak GRF against what the legs' torque limits hold (sim/jump_check.py,
:func:`leg_capacity`).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from codegen.robot import load_robot

from .closed_loop import SimOptions, run
from .config import ControllerConfig, load_config
from .gaits import Motion, Segment, gait_composer, load_motion
from .jump_check import absorbing_touchdowns, leg_capacity
from .plant import Plant
from .report import machine_description

JUMPS = {"a1": ("leap", "run_jump_run"), "mini_cheetah": ("leap_low", "run_jump_run_low")}
OUT = Path("build/jump_grid")


@dataclass(frozen=True)
class Cell:
    name: str
    flight_time: float = 0.0  # s added to the first flight (its distance kept)
    apex_factor: float = 1.0  # the first flight's apex above standing, scaled
    payload: float = 0.0  # trunk payload as a fraction of the robot's mass


GRID = (Cell("as shipped"), Cell("flight -0.04 s", flight_time=-0.04), Cell("flight -0.02 s", flight_time=-0.02),
        Cell("flight +0.02 s", flight_time=0.02), Cell("flight +0.04 s", flight_time=0.04),
        Cell("apex -20 %", apex_factor=0.8), Cell("apex -10 %", apex_factor=0.9),
        Cell("apex +10 %", apex_factor=1.1), Cell("apex +20 %", apex_factor=1.2),
        Cell("payload +10 %", payload=0.1))


def _fields(s: Segment) -> dict:
    if s.gait == "flight":
        return {"gait": s.gait, "duration": s.duration, "distance": s.distance, "vy": s.vy, "yaw_rate": s.yaw_rate}
    return {"gait": s.gait, "duration": s.duration, "height_offset": s.height_offset, "vx": s.vx, "vy": s.vy,
            "yaw_rate": s.yaw_rate}


def variant(motion: Motion, cell: Cell) -> Motion:
    """The motion with the cell's change to its first flight."""
    segments = [_fields(s) for s in motion.segments]
    i = next(k for k, s in enumerate(motion.segments) if s.gait == "flight")
    flight = motion.segments[i]
    if cell.flight_time:
        segments[i]["duration"] = flight.duration + cell.flight_time
    elif cell.apex_factor != 1.0:
        del segments[i]["duration"]
        segments[i]["apex"] = flight.apex * cell.apex_factor
    return gait_composer(segments, name=f"{motion.name} ({cell.name})")


def run_cell(robot_name: str, motion_name: str, cell: Cell, config: ControllerConfig | None = None) -> dict:
    robot = load_robot(robot_name)
    fraction = (config or load_config()).torque_fraction
    motion = absorbing_touchdowns(robot, variant(load_motion(motion_name), cell), fraction)  # what the loop runs
    plant = Plant(payload_mass=cell.payload * robot.mass)
    r = run(SimOptions(robot=robot_name, motion=motion, plant=plant, seed=0, config=config))
    m = r.metrics
    flight = next(s for s in motion.segments if s.gait == "flight")
    first = max(m["flights"], key=lambda f: f["flight_time"]) if m["flights"] else None
    low = first["landing_min_height"] if first else None
    standing = robot.standing_com_height
    return {"robot": robot_name, "motion": motion_name, "cell": cell.name, "fell": m["fell"],
            "asked": {"apex": standing + flight.apex, "distance": flight.distance, "flight_time": flight.duration},
            "peak_height": first["peak_height"] if first else None,
            "distance": first["distance"] if first else None,
            "flight_time": first["flight_time"] if first else None,
            "landing_min_fraction": low / standing if low is not None else None,
            "landing_peak_grf": first["landing_force_N"] if first else None,
            "grf_capacity": leg_capacity(robot, (low - standing) if low is not None else 0.0),
            "links_on_ground": {k: v for k, v in m["link_contact_s"].items() if v > 0}}


def markdown(rows: list[dict]) -> str:
    head = ("| robot | motion | change | result | peak (asked) m | distance (asked) m | flight (asked) s "
            "| landing min / standing | landing peak GRF / capacity N | other links on the floor (s) |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n")

    def f(v, fmt):
        return "—" if v is None else format(v, fmt)
    lines = []
    for r in rows:
        a = r["asked"]
        lines.append(f"| {r['robot']} | {r['motion']} | {r['cell']} | {'**falls**' if r['fell'] else 'lands'} "
                     f"| {f(r['peak_height'], '.2f')} ({a['apex']:.2f}) | {f(r['distance'], '.2f')} "
                     f"({a['distance']:.2f}) | {f(r['flight_time'], '.2f')} ({a['flight_time']:.2f}) "
                     f"| {f(r['landing_min_fraction'], '.2f')} | {f(r['landing_peak_grf'], '.0f')} / "
                     f"{r['grf_capacity']:.0f} | {_links(r.get('links_on_ground', {}))} |")
    return head + "\n".join(lines) + "\n"


def _links(links: dict) -> str:
    return ", ".join(f"{k} {v:.3f}" for k, v in links.items()) or "—"


def summary(rows: list[dict]) -> str:
    """One line per robot and motion over its cells: falls, the mean flight distance and flight time over what they
    ask (the shipped cell is one sample of a chaotic outcome; the mean is the steadier figure), the lowest landing,
    the landings whose peak GRF is above the capacity, and the cells where links other than the feet touched the
    floor (knees, in the leaps' landings)."""
    out = []
    for key in dict.fromkeys((r["robot"], r["motion"]) for r in rows):
        cells = [r for r in rows if (r["robot"], r["motion"]) == key]
        landed = [r for r in cells if r["flight_time"] is not None]
        line = f"{key[0]} {key[1]}: {sum(r['fell'] for r in cells)} of {len(cells)} fell"
        if landed:
            distance = np.mean([r["distance"] for r in landed])
            flight = np.mean([r["flight_time"] / r["asked"]["flight_time"] for r in landed])
            low = min(r["landing_min_fraction"] for r in landed if r["landing_min_fraction"] is not None)
            above = sum(r["landing_peak_grf"] > r["grf_capacity"] for r in landed if r["landing_peak_grf"] is not None)
            kneeling = sum(bool(r.get("links_on_ground")) for r in cells)
            line += (f"; mean flight {distance:.2f} m, {flight:.2f} of the asked time; lowest landing {low:.2f} of "
                     f"standing; {above} of {len(landed)} landings above the capacity; other links on the floor in "
                     f"{kneeling} of {len(cells)}")
        out.append(line)
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim.jump_grid", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", action="append", choices=sorted(JUMPS), help="default: both")
    ap.add_argument("--motion", action="append", help="default: every jump of the robot (JUMPS)")
    ap.add_argument("--whole-body-com", choices=("true", "false"),
                    help="override controller.toml's mpc.whole_body_com (the HKD body point)")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    config = load_config()
    if args.whole_body_com:
        config = replace(config, whole_body_com=args.whole_body_com == "true")
    robots = args.robot or sorted(JUMPS)
    known = sorted({mo for r in robots for mo in JUMPS[r]})
    for name in args.motion or []:
        if name not in known:
            ap.error(f"--motion {name}: not a jump of {', '.join(robots)}; known: {', '.join(known)}")
    jobs = [(r, mo, c) for r in robots for mo in JUMPS[r] for c in GRID if not args.motion or mo in args.motion]
    rows = [run_cell(*job, config=config) for job in tqdm(jobs, desc="jump grid")]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "grid.json").write_text(json.dumps({"machine": machine_description(),
                                                    "whole_body_com": config.whole_body_com, "rows": rows}, indent=1))
    text = markdown(rows) + "\n" + summary(rows)
    (args.out / "grid.md").write_text(text)
    print(text)
    falls = sum(r["fell"] for r in rows)
    print(f"{falls} of {len(rows)} cells fell; wrote {args.out}/grid.md and grid.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
