"""The CoM in free fall: the relations between a flight's take-off, apex, time and touchdown (sim/jumps.py).

Heights are offsets from the robot's standing CoM height. A flight takes off at its push's height h_to and touches
down at TOUCHDOWN_OFFSET, the standing height: the legs then reach the ground in their default pose, the pose the
HKD model gives a leg at take-off (paper eq. 3). (Landing at the take-off height instead asks the swing legs of the
plan to stretch back out; it made the run-jump-run's take-off 7 % faster and its push fail.)
"""

from __future__ import annotations

import math

from hkd.abi import GRAVITY

TOUCHDOWN_OFFSET = 0.0  # m, CoM height offset at touchdown


def flight_time(apex: float, takeoff: float) -> float:
    """T (s) of a flight from height ``takeoff`` up to ``apex`` and down to the touchdown height."""
    return math.sqrt(2.0 * (apex - takeoff) / GRAVITY) + math.sqrt(2.0 * (apex - TOUCHDOWN_OFFSET) / GRAVITY)


def takeoff_velocity(duration: float, takeoff: float) -> float:
    """vz0 (m/s) with which a flight of ``duration`` from height ``takeoff`` comes down at the touchdown height:
    takeoff + vz0 T - g T^2 / 2 = TOUCHDOWN_OFFSET."""
    return (0.5 * GRAVITY * duration ** 2 + TOUCHDOWN_OFFSET - takeoff) / duration


def apex_height(duration: float, takeoff: float) -> float:
    """The highest CoM offset (m) of a flight of ``duration`` from ``takeoff``."""
    v0 = takeoff_velocity(duration, takeoff)
    return takeoff + max(v0, 0.0) ** 2 / (2.0 * GRAVITY)


def touchdown_velocity(duration: float, takeoff: float) -> float:
    """vz (m/s, negative) at touchdown."""
    return takeoff_velocity(duration, takeoff) - GRAVITY * duration


def remaining_flight_time(z: float, vz: float, z_land: float) -> float:
    """Time (s) until a ballistic CoM at height z rising at vz comes down to z_land (0 if it cannot be above it)."""
    disc = vz * vz + 2.0 * GRAVITY * (z - z_land)
    return max(0.0, (vz + math.sqrt(disc)) / GRAVITY) if disc > 0 else 0.0
