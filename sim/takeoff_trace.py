"""Where a jump's take-off loses speed: the plan's GRF against the one the legs deliver, each foot's lift-off
against the schedule, and how close each leg is to its knee stop.

``python -m sim.takeoff_trace --robot a1 --motion run_jump_run`` runs one jump-grid cell (sim/jump_grid.py) in the
closed loop with the controller's parts in C, traces the push before the motion's first flight, prints a summary
and writes build/takeoff_trace/<robot>_<motion>.png. The delivered GRF is exact: the change of the whole robot's
momentum over each leg tick, plus its weight. A foot's extension is its abad-to-foot distance over the longest one
its knee's joint limits allow (:func:`knee_limited_reach`; A1's knee stops at 0.90 of the straight leg's reach).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from codegen.robot import RobotDescription, load_robot
from hkd.abi import GRAVITY

from .ballistics import takeoff_velocity
from .closed_loop import ClosedLoop, SimOptions
from .config import ControllerConfig, load_config
from .gaits import Motion, MotionFileError, load_motion
from .jump_check import absorbing_touchdowns
from .jump_grid import JUMPS, Cell, variant
from .kinematics import LegKinematics
from .plant import Plant
from .touchdown import CONTACT_FORCE_FRACTION

Array = NDArray[np.float64]
OUT = Path("build/takeoff_trace")
BEFORE = 0.3  # s of the push traced before the scheduled take-off
AFTER = 0.02  # s traced after it
KNEE_SAMPLES = 721  # knee angles tried across the joint range by knee_limited_reach


def knee_limited_reach(robot: RobotDescription) -> Array:
    """(4,) the largest abad-to-foot distance (m) of each leg with its knee inside the joint limits (the straight
    leg's where the limits allow it)."""
    kin = LegKinematics(robot)
    lower, upper = robot.q_lower[:, 2], robot.q_upper[:, 2]
    knees = lower[None, :] + (upper - lower)[None, :] * np.linspace(0.0, 1.0, KNEE_SAMPLES)[:, None]
    q = np.zeros((KNEE_SAMPLES, 4, 3))
    q[:, :, 2] = knees
    feet, _ = kin.chain(q)
    return np.linalg.norm(feet, axis=2).max(axis=0)


@dataclass(frozen=True)
class Trace:
    """Per leg tick over the traced window; forces in N, world axes."""

    t: Array  # (n,) s
    scheduled: NDArray[np.int_]  # (n, 4) the schedule's contact
    plan_force: Array  # (n, 3) sum of the plan's GRFs applied over the tick
    delivered_force: Array  # (n, 3) the mean total GRF over the tick (momentum change + weight)
    normal_force: Array  # (n, 4) each foot's sensed normal force at the tick's end
    extension: Array  # (n, 4) abad-to-foot distance / knee_limited_reach
    knee_margin: Array  # (n, 4) rad from the knee's nearer joint limit
    com_velocity: Array  # (n, 3) the controller's body point (m/s)
    pitch_rate: Array  # (n,) rad/s, body y
    planned_vz: Array  # (n,) m/s: the published plan's CoM vz at its take-off node (nan: no take-off in its horizon)


@dataclass(frozen=True)
class Summary:
    takeoff: float  # s: the schedule's take-off (first tick with no foot scheduled in stance)
    lift_off: Array  # (4,) s: each foot's last sensed contact before the take-off (nan: none in the window)
    extension_at_lift_off: Array  # (4,)
    knee_margin_at_lift_off: Array  # (4,) rad
    delivered_ratio: float  # delivered / planned vertical impulse over the push's second half
    velocity_at_lift_off: Array  # (2,) forward and vertical velocity (m/s) when the last foot left
    asked_vz: float  # the ballistic take-off vz the flight asks (m/s)
    pitch_rate_at_lift_off: float
    planned_vz: float  # m/s: the take-off vz of the last plan published before the take-off


def run_trace(robot_name: str, motion_name: str, cell: Cell, config: ControllerConfig | None = None
              ) -> tuple[Trace, Summary, Motion]:
    robot = load_robot(robot_name)
    config = config or load_config()
    motion = absorbing_touchdowns(robot, variant(load_motion(motion_name), cell), config.torque_fraction)  # as run
    i_flight = next(i for i, s in enumerate(motion.segments) if s.gait == "flight")
    loop = ClosedLoop(SimOptions(robot=robot_name, motion=motion, plant=Plant(payload_mass=cell.payload * robot.mass),
                                 seed=0, config=config, implementation="c-parts"))
    rows = _record(loop, robot)
    t = rows["t"]
    in_flight = np.flatnonzero((rows["scheduled"].sum(axis=1) == 0) & (rows["segment"] >= i_flight))
    if in_flight.size == 0:
        raise RuntimeError(f"{robot_name} / {motion_name}: the loop ended before the flight's take-off")
    takeoff = float(t[in_flight[0]])
    keep = (t >= takeoff - BEFORE) & (t <= takeoff + AFTER)
    trace = Trace(**{f: rows[f][keep] for f in Trace.__dataclass_fields__})
    return trace, _summarise(trace, robot, motion, i_flight, takeoff), motion


def _record(loop: ClosedLoop, robot: RobotDescription) -> dict[str, Array]:
    """Runs the loop; every Trace field and the motion segment, one row per leg tick. The loop steps the physics
    before it logs the tick, so each row holds the force delivered under its own command."""
    mj, kin, reach = loop.mj, LegKinematics(robot), knee_limited_reach(robot)
    mass = float(np.sum(mj.model.body_mass))
    root = int(mj.model.body_rootid[loop.sensor.trunk])  # the floating base: its subtree is the whole robot
    rows: dict[str, list] = {f: [] for f in list(Trace.__dataclass_fields__) + ["segment"]}
    delivered = np.zeros(3)
    physics_steps, log = loop.physics_steps, loop.log

    def momentum() -> Array:
        mujoco.mj_subtreeVel(mj.model, mj.data)
        return mj.data.subtree_linvel[root] * mass

    def traced_steps(tau):
        p0, t0 = momentum(), mj.data.time
        reading = physics_steps(tau)
        delivered[:] = (momentum() - p0) / (mj.data.time - t0) + mass * np.array([0.0, 0.0, GRAVITY])
        return reading

    def traced_log(t, m, tau, reading):
        q = m.q.reshape(4, 3)
        feet, _ = kin.chain(q)
        row = {"t": t, "scheduled": m.contact.astype(int), "delivered_force": delivered.copy(),
               "plan_force": loop.controller.stance_forces(m.t, m.body).reshape(4, 3).sum(axis=0),
               "normal_force": np.array(reading.normal_force, dtype=float),
               "extension": np.linalg.norm(feet, axis=1) / reach,
               "knee_margin": np.minimum(q[:, 2] - robot.q_lower[:, 2], robot.q_upper[:, 2] - q[:, 2]),
               "com_velocity": m.body[9:12].copy(), "pitch_rate": m.body[7], "segment": loop.motion.index(m.t),
               "planned_vz": _planned_takeoff_vz(loop.controller.plan)}
        for f, v in row.items():
            rows[f].append(v)
        return log(t, m, tau, reading)

    loop.physics_steps, loop.log = traced_steps, traced_log
    loop.run()
    return {f: np.array(v) for f, v in rows.items()}


def _planned_takeoff_vz(plan) -> float:
    """The plan's CoM vz at its first node with no foot in contact after one with a foot in contact (nan: none)."""
    if plan is None:
        return math.nan
    air = plan.contacts.sum(axis=1) == 0
    starts = np.flatnonzero(air[1:] & ~air[:-1]) + 1
    return float(plan.X[starts[0], 11]) if starts.size else math.nan


def _summarise(tr: Trace, robot: RobotDescription, motion: Motion, i_flight: int, takeoff: float) -> Summary:
    threshold = CONTACT_FORCE_FRACTION * robot.mass * GRAVITY / 4  # what the controller counts as a loaded foot
    before = tr.t < takeoff
    lift = np.full(4, np.nan)
    ext, margin = np.full(4, np.nan), np.full(4, np.nan)
    for j in range(4):
        loaded = np.flatnonzero(before & (tr.normal_force[:, j] > threshold))
        if loaded.size:
            k = loaded[-1]
            lift[j], ext[j], margin[j] = tr.t[k], tr.extension[k, j], tr.knee_margin[k, j]
    last = int(np.searchsorted(tr.t, np.nanmax(lift))) if np.isfinite(lift).any() else 0
    second_half = before & (tr.t >= takeoff - BEFORE / 2)
    planned = float(tr.plan_force[second_half, 2].sum())
    push = motion.segments[i_flight - 1]
    flight = motion.segments[i_flight]
    plans_vz = tr.planned_vz[before][np.isfinite(tr.planned_vz[before])]  # the plans published before the take-off
    return Summary(takeoff=takeoff, lift_off=lift, extension_at_lift_off=ext, knee_margin_at_lift_off=margin,
                   delivered_ratio=float(tr.delivered_force[second_half, 2].sum()) / max(planned, 1e-9),
                   velocity_at_lift_off=np.array([np.hypot(*tr.com_velocity[last, :2]), tr.com_velocity[last, 2]]),
                   asked_vz=takeoff_velocity(flight.duration, push.height_offset, flight.touchdown_offset),
                   pitch_rate_at_lift_off=float(tr.pitch_rate[last]),
                   planned_vz=float(plans_vz[-1]) if plans_vz.size else math.nan)


def describe(robot: RobotDescription, s: Summary) -> str:
    legs = [leg.name for leg in robot.legs]
    lines = [f"take-off on the schedule at {s.takeoff:.3f} s; plan's vertical impulse delivered over the push's "
             f"second half: {100 * s.delivered_ratio:.0f} %",
             f"velocity when the last foot left: forward {s.velocity_at_lift_off[0]:.2f}, vertical "
             f"{s.velocity_at_lift_off[1]:.2f} m/s (the flight asks vz {s.asked_vz:.2f}, the last plan before the "
             f"take-off planned {s.planned_vz:.2f}); pitch rate {s.pitch_rate_at_lift_off:+.2f} rad/s",
             "| leg | left the ground, before the schedule (ms) | extension of the knee-limited reach "
             "| knee from its stop (rad) |", "|---|---|---|---|"]
    for j, name in enumerate(legs):
        early = "—" if np.isnan(s.lift_off[j]) else f"{1000 * (s.takeoff - s.lift_off[j]):.0f}"
        lines.append(f"| {name} | {early} | {s.extension_at_lift_off[j]:.2f} | {s.knee_margin_at_lift_off[j]:.2f} |")
    return "\n".join(lines)


def plot(robot: RobotDescription, tr: Trace, s: Summary, title: str, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    t = tr.t - s.takeoff
    ax[0].plot(t, tr.plan_force[:, 2], label="plan, sum of λz")
    ax[0].plot(t, tr.delivered_force[:, 2], label="delivered (momentum)")
    ax[0].set_ylabel("vertical GRF (N)")
    for j, leg in enumerate(robot.legs):
        ax[1].plot(t, tr.extension[:, j], label=leg.name)
        ax[2].plot(t, tr.normal_force[:, j], label=leg.name)
    ax[1].axhline(1.0, color="k", lw=0.8, ls="--")
    ax[1].set_ylabel("extension / knee-limited reach")
    ax[2].set_ylabel("sensed normal force (N)")
    ax[2].set_xlabel("time from the schedule's take-off (s)")
    for a in ax:
        a.axvline(0.0, color="k", lw=0.8)
        a.legend(loc="upper left", fontsize=8)
    ax[0].set_title(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim.takeoff_trace", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="a1", choices=sorted(JUMPS))
    ap.add_argument("--motion", help="a jump of the robot (default: its last in sim/jump_grid.py JUMPS)")
    ap.add_argument("--flight-time", type=float, default=0.0, help="s added to the first flight (its distance kept)")
    ap.add_argument("--apex-factor", type=float, default=1.0, help="the first flight's apex, scaled")
    ap.add_argument("--payload", type=float, default=0.0, help="trunk payload, fraction of the robot's mass")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    motion_name = args.motion or JUMPS[args.robot][-1]
    if motion_name not in JUMPS[args.robot]:
        ap.error(f"--motion {motion_name}: not a jump of {args.robot}; known: {', '.join(JUMPS[args.robot])}")
    if not 0.0 <= args.payload <= 1.0:
        ap.error(f"--payload {args.payload}: must be a fraction of the robot's mass in [0, 1]")
    if args.apex_factor <= 0.0:
        ap.error(f"--apex-factor {args.apex_factor}: must be > 0")
    robot = load_robot(args.robot)
    cell = Cell("traced", flight_time=args.flight_time, apex_factor=args.apex_factor, payload=args.payload)
    try:
        trace, summary, _ = run_trace(args.robot, motion_name, cell)
    except (RuntimeError, MotionFileError) as err:  # a loop that ends before the flight; a cell's bad segment
        print(f"error: {err}")
        return 1
    print(describe(robot, summary))
    path = args.out / f"{args.robot}_{motion_name}.png"
    plot(robot, trace, summary, f"{args.robot} {motion_name}: the push before the first flight", path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
