"""What a motion's jumps ask of a robot's legs, before anything runs (``hkd jump-check``).

For each flight: the ballistic take-off velocity and touchdown speed (sim/ballistics.py), and for its push and its
landing the largest GRF the reference asks, |m (g e_z + a)| with a the profile's acceleration over each MPC step
(sim/jumps.py, the force the reference generator hands the plan), against what the four legs hold within their
torque limits at that height (:func:`leg_capacity`). A ratio above 1 is a jump the legs cannot follow as asked:
the plan's torque rows then give less (a push that takes off short, a landing that sinks lower or peaks above the
torque limits). A segment between two flights (continuous jumping) is both: its falling part lands, its rising
part pushes.

The capacity is the static one, with the feet under their standing positions: it leaves out the leg's own inertia,
the impact, and feet placed ahead or behind the hips (which hold less). A landing is sized to the share of it the
plan may use (:func:`landing_capacity`, controller.toml's mpc.torque_fraction): the touchdown rises until its
landing asks no more than that (:func:`absorbing_touchdowns`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from codegen.model import MIN_LIMIT_FRACTION
from codegen.robot import RobotDescription
from hkd.abi import GRAVITY

from .ballistics import apex_height, flight_time, takeoff_velocity, touchdown_velocity
from .config import load_config
from .gaits import Motion
from .jumps import jump_accelerations, jump_profile, lowest_offset
from .kinematics import LegKinematics

TOUCHDOWN_BISECTIONS = 40  # absorbing_touchdown's bisection steps: 2^-40 of the take-off height
RISE_FLOOR = 1e-6  # m/s^2: landing_acceleration of legs that do not hold the weight (practically no rise; 0 is none)


def leg_capacity(robot: RobotDescription, height_offset: float) -> float:
    """The vertical GRF (N) the four legs hold within their torque limits with the CoM at ``height_offset`` above
    standing and each foot under its standing position: sum over legs of min_i tau_max_i / |(J^T e_z)_i|."""
    kin = LegKinematics(robot)
    foot, _ = kin.chain(robot.q_default)
    q, _, _ = kin.inverse(foot - np.array([0.0, 0.0, height_offset]))
    _, J = kin.chain(q)
    lever = np.abs(J[:, 2, :])  # d foot_z / d q: the torque per newton of vertical force
    return float(np.sum(np.min(robot.tau_max / np.maximum(lever, 1e-9), axis=1)))


def landing_capacity(robot: RobotDescription, torque_fraction: float) -> float:
    """The vertical GRF (N) a landing may plan at its lowest height: leg_capacity there within the
    ``torque_fraction`` of the torque limits that the OCP's torque rows allow (mpc.torque_fraction; the rest is left
    to the leg controller's feedback), a share clamped to [MIN_LIMIT_FRACTION, 1] (a larger fraction lifts the OCP's
    rows off the limits, not the legs' limits themselves). A landing sized to the whole capacity asked more than any
    plan gives (docs/measurements.md, "A landing sized to what the plan may give")."""
    share = min(max(torque_fraction, MIN_LIMIT_FRACTION), 1.0)
    return share * leg_capacity(robot, lowest_offset(robot.standing_com_height))


@dataclass(frozen=True)
class Demand:
    """The largest force a push or a landing reference asks, relative to what the legs hold where it asks it."""

    time: float  # s, motion time of the step that asks it
    force: float  # N, |m (g e_z + a)|
    height_offset: float  # m above the standing CoM height, at that step
    capacity: float  # N, leg_capacity at that height

    @property
    def ratio(self) -> float:
        return self.force / self.capacity


@dataclass(frozen=True)
class JumpDemand:
    flight: int  # index of the flight segment
    takeoff_velocity: tuple[float, float]  # (forward, vertical) m/s
    touchdown_speed: float  # m/s, downwards
    touchdown_offset: float  # m above the standing CoM height where it touches down (absorbing_touchdowns)
    apex: float  # m above the standing CoM height
    apex_held: float | None  # m: the highest apex whose landing the plan may hold (held_apex); None: no landing
    push: Demand | None  # None: the flight does not follow a four-leg segment
    landing: Demand | None  # None: the motion ends in the air


def jump_demands(robot: RobotDescription, motion: Motion, step: float | None = None,
                 torque_fraction: float | None = None) -> list[JumpDemand]:
    """One JumpDemand per flight segment of ``motion`` on ``robot`` (its flights' touchdowns raised where their
    landings need it, :func:`absorbing_touchdowns`; an empty list for a motion without a flight). ``step``: the MPC
    step the accelerations are taken over, and ``torque_fraction`` the share of the torque limits a plan uses,
    controller.toml's mpc.dt and mpc.torque_fraction by default (what the controller runs with)."""
    if step is None or torque_fraction is None:
        cfg = load_config()
        step = cfg.dt if step is None else step
        torque_fraction = cfg.torque_fraction if torque_fraction is None else torque_fraction
    motion = absorbing_touchdowns(robot, motion, torque_fraction)  # as the controller runs it on this robot
    t = np.arange(0.0, motion.duration, step)
    seg = np.array([motion.index(x) for x in t])
    cmd = motion.commands()[seg]
    lowest = lowest_offset(robot.standing_com_height)
    at_t = jump_profile(motion, t, seg, cmd[:, 3], cmd[:, 0], lowest, step)
    az, ax = jump_accelerations(motion, t, seg, cmd[:, 3], cmd[:, 0], lowest, step, at_t)
    dz, vz = at_t[0], at_t[1]
    force = robot.mass * np.hypot(GRAVITY + az, ax)
    rising, falling = vz >= 0, vz <= 0
    out = []
    for i, s in enumerate(motion.segments):
        if s.gait != "flight":
            continue
        lands = i + 1 < len(motion.segments)
        h_to, h_td = s.height_offset, s.touchdown_offset
        out.append(JumpDemand(flight=i, takeoff_velocity=(s.vx, takeoff_velocity(s.duration, h_to, h_td)),
                              touchdown_speed=-touchdown_velocity(s.duration, h_to, h_td), touchdown_offset=h_td,
                              apex=apex_height(s.duration, h_to, h_td),
                              apex_held=(held_apex(robot, abs(s.vx - motion.segments[i + 1].vx), torque_fraction)
                                         if lands else None),
                              push=_largest(robot, t, dz, force, (seg == i - 1) & rising) if i > 0 else None,
                              landing=_largest(robot, t, dz, force, (seg == i + 1) & falling) if lands else None))
    return out


def held_apex(robot: RobotDescription, speed_change: float, torque_fraction: float) -> float:
    """The highest apex (m above the standing CoM height, where a flight touches down) whose landing the plan may
    hold within the landing_capacity:
    the landing reference brakes the touchdown speed v = sqrt(2 g apex) to rest at a = v^2 / 2 d over the depth d
    down to its lowest height, and the forward ``speed_change`` over the same 2 d / v, so it asks
    m |(speed_change v / 2 d, g + a)|; the largest v for which that is within the landing_capacity C.
    With u = v^2, k = 1 / 2 d, s = speed_change k: k^2 u^2 + (s^2 + 2 g k) u + g^2 - (C / m)^2 = 0."""
    depth = -lowest_offset(robot.standing_com_height)
    held = landing_capacity(robot, torque_fraction) / robot.mass  # C / m
    if held <= GRAVITY:
        return 0.0
    k = 1.0 / (2.0 * depth)
    b = (speed_change * k) ** 2 + 2.0 * GRAVITY * k
    u = (math.sqrt(b * b - 4.0 * k * k * (GRAVITY ** 2 - held ** 2)) - b) / (2.0 * k * k)
    return u / (2.0 * GRAVITY)


def landing_ask(robot: RobotDescription, apex: float, touchdown: float, speed_change: float) -> float:
    """The GRF (N) the landing reference asks of a flight that peaks at ``apex`` and touches down at ``touchdown``
    (offsets from the standing CoM height, m): it brakes v = sqrt(2 g (apex - touchdown)) to rest over the depth
    d = touchdown - lowest at a = v^2 / 2 d, and the forward ``speed_change`` over the same 2 d / v, so it asks
    m |(speed_change v / 2 d, g + a)| (sim/jumps.py, _landing)."""
    depth = touchdown - lowest_offset(robot.standing_com_height)
    v2 = 2.0 * GRAVITY * max(apex - touchdown, 0.0)
    return robot.mass * math.hypot(speed_change * math.sqrt(v2) / (2.0 * depth), GRAVITY + v2 / (2.0 * depth))


def absorbing_touchdown(robot: RobotDescription, apex: float, takeoff: float, speed_change: float,
                        torque_fraction: float) -> float:
    """The touchdown offset (m) that gives a landing the stroke it needs: 0 (the standing height) when its landing
    asks no more than the plan may give (landing_capacity), else the lowest touchdown whose landing asks exactly
    that, and never above the take-off height, where the legs left the ground."""
    capacity = landing_capacity(robot, torque_fraction)
    if landing_ask(robot, apex, 0.0, speed_change) <= capacity or takeoff <= 0.0:
        return 0.0
    high = min(takeoff, apex)
    if landing_ask(robot, apex, high, speed_change) > capacity:
        return high
    low = 0.0
    for _ in range(TOUCHDOWN_BISECTIONS):  # the ask falls as the touchdown rises: less speed, more depth
        mid = 0.5 * (low + high)
        low, high = (mid, high) if landing_ask(robot, apex, mid, speed_change) > capacity else (low, mid)
    return high


def landing_acceleration(robot: RobotDescription, torque_fraction: float) -> float:
    """The largest upward CoM acceleration (m/s^2) a landing's rise may ask: landing_capacity / m - g, and a
    positive floor where the legs do not even hold the weight there (0 means no limit, sim/gaits.py Segment)."""
    return max(landing_capacity(robot, torque_fraction) / robot.mass - GRAVITY, RISE_FLOOR)


def absorbing_touchdowns(robot: RobotDescription, motion: Motion, torque_fraction: float) -> Motion:
    """``motion`` for ``robot``: each flight that lands touches down at its absorbing_touchdown for a plan within
    ``torque_fraction`` of the torque limits, with its apex and distance kept (its duration then ends at that
    touchdown, and its speed covers the distance in it), and its landing rises no faster than the legs hold
    (landing_acceleration)."""
    segments = list(motion.segments)
    rise = landing_acceleration(robot, torque_fraction)  # the robot's, the same for every landing
    for i, s in enumerate(segments[:-1]):
        if s.gait != "flight":
            continue
        # the speed of the same flight down to the standing height: what the motion states, so a bound motion
        # binds to itself
        speed = s.distance / flight_time(s.apex, s.height_offset)
        offset = absorbing_touchdown(robot, s.apex, s.height_offset, abs(speed - segments[i + 1].vx), torque_fraction)
        duration = flight_time(s.apex, s.height_offset, offset)
        segments[i] = replace(s, touchdown_offset=offset, duration=duration, vx=s.distance / duration,
                              landing_acceleration=rise)
    return Motion(name=motion.name, segments=tuple(segments))


def _largest(robot: RobotDescription, t: np.ndarray, dz: np.ndarray, force: np.ndarray, rows: np.ndarray
             ) -> Demand | None:
    """The step among ``rows`` whose force is the largest share of the legs' capacity at its height."""
    if not rows.any():
        return None
    idx = np.flatnonzero(rows)
    capacity = np.array([leg_capacity(robot, float(dz[k])) for k in idx])
    k = int(np.argmax(force[idx] / capacity))
    return Demand(time=float(t[idx[k]]), force=float(force[idx[k]]), height_offset=float(dz[idx[k]]),
                  capacity=float(capacity[k]))


def describe(robot: RobotDescription, motion: Motion, demands: list[JumpDemand]) -> str:
    """A markdown table, one row per flight, and one line with the largest ratio."""
    if not demands:
        return f"{motion.name}: no flight segment, nothing to check"
    lines = [f"# {motion.name} on {robot.name} ({robot.mass:.2f} kg, standing CoM {robot.standing_com_height:.3f} m)",
             "| flight | take-off vx, vz (m/s) | apex (the plan's landing holds) m | "
             "touchdown: height (m), speed (m/s) | "
             "push: asks / legs hold (N) | landing: asks / legs hold (N) |", "|---|---|---|---|---|---|"]
    for d in demands:
        cells = [_cell(p) for p in (d.push, d.landing)]
        held = "-" if d.apex_held is None else f"{d.apex_held:.2f}"
        lines.append(f"| segment {d.flight} | {d.takeoff_velocity[0]:.2f}, {d.takeoff_velocity[1]:.2f} | "
                     f"{d.apex:.2f} ({held}) | {d.touchdown_offset:+.3f}, {d.touchdown_speed:.2f} | {cells[0]} | "
                     f"{cells[1]} |")
    largest = largest_demand(demands)
    if largest is not None:
        worst = largest[1]
        verdict = ("within what the legs hold" if worst.ratio <= 1.0 else
                   "beyond what the legs hold: expect a short take-off, or a landing that sinks or peaks above the "
                   "torque limits")
        lines.append(f"largest: {worst.ratio:.2f} x the legs' capacity at t = {worst.time:.2f} s, {verdict}")
    return "\n".join(lines)


def largest_demand(demands: list[JumpDemand]) -> tuple[str, Demand] | None:
    """("push" or "landing", its Demand) with the largest ratio over every flight; None without any."""
    return max(((name, p) for d in demands for name, p in (("push", d.push), ("landing", d.landing))
                if p is not None), key=lambda item: item[1].ratio, default=None)


def capacity_note(robot: RobotDescription, motion: Motion) -> str | None:
    """One line when a jump of ``motion`` asks more than ``robot``'s legs hold (the largest push or landing ratio
    above 1), for ``hkd sim`` to print before it runs; None when every jump is within the capacity."""
    largest = largest_demand(jump_demands(robot, motion))
    if largest is None or largest[1].ratio <= 1.0:
        return None
    kind, worst = largest
    return (f"{motion.name}: its {kind} at t = {worst.time:.2f} s asks {worst.ratio:.2f} x what {robot.name}'s legs "
            f"hold within their torque limits ({worst.force:.0f} of {worst.capacity:.0f} N); expect "
            f"{'a short take-off' if kind == 'push' else 'a landing that sinks or peaks above the torque limits'} "
            f"(hkd jump-check --robot {robot.name} --motion {motion.name})")


def _cell(p: Demand | None) -> str:
    if p is None:
        return "-"
    mark = "**" if p.ratio > 1.0 else ""
    return f"{p.force:.0f} / {p.capacity:.0f} = {mark}{p.ratio:.2f}{mark} at {p.height_offset:+.3f} m"
