"""The CoM in free fall: the relations between a flight's take-off, apex, time and touchdown (sim/jumps.py).

Heights are offsets from the robot's standing CoM height. A flight takes off at its push's height h_to and touches
down at ``touchdown``: by default TOUCHDOWN_OFFSET, the standing height, where the legs reach the ground in their
default pose, the pose the HKD model gives a leg at take-off (paper eq. 3). A landing that needs more stroke than
that touches down higher (sim/jump_check.py, absorbing_touchdowns; the flight segment's ``touchdown_offset``).
(Landing at the take-off height in every jump asked the swing legs of the plan to stretch back out; it made the
run-jump-run's take-off 7 % faster and its push fail.)
"""

from __future__ import annotations

import math

from hkd.abi import GRAVITY

TOUCHDOWN_OFFSET = 0.0  # m, CoM height offset at touchdown


def flight_time(apex: float, takeoff: float, touchdown: float = TOUCHDOWN_OFFSET) -> float:
    """T (s) of a flight from height ``takeoff`` up to ``apex`` and down to ``touchdown``."""
    return math.sqrt(2.0 * (apex - takeoff) / GRAVITY) + math.sqrt(2.0 * (apex - touchdown) / GRAVITY)


def takeoff_velocity(duration: float, takeoff: float, touchdown: float = TOUCHDOWN_OFFSET) -> float:
    """vz0 (m/s) with which a flight of ``duration`` from height ``takeoff`` comes down at ``touchdown``:
    takeoff + vz0 T - g T^2 / 2 = touchdown."""
    return (0.5 * GRAVITY * duration ** 2 + touchdown - takeoff) / duration


def apex_height(duration: float, takeoff: float, touchdown: float = TOUCHDOWN_OFFSET) -> float:
    """The highest CoM offset (m) of a flight of ``duration`` from ``takeoff`` down to ``touchdown``."""
    v0 = takeoff_velocity(duration, takeoff, touchdown)
    return takeoff + max(v0, 0.0) ** 2 / (2.0 * GRAVITY)


def touchdown_velocity(duration: float, takeoff: float, touchdown: float = TOUCHDOWN_OFFSET) -> float:
    """vz (m/s, negative) at touchdown."""
    return takeoff_velocity(duration, takeoff, touchdown) - GRAVITY * duration


def remaining_flight_time(z: float, vz: float, z_land: float) -> float:
    """Time (s) until a ballistic CoM at height z rising at vz comes down to z_land (0 if it cannot be above it)."""
    disc = vz * vz + 2.0 * GRAVITY * (z - z_land)
    return max(0.0, (vz + math.sqrt(disc)) / GRAVITY) if disc > 0 else 0.0
