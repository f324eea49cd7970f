"""Agile motions in the MuJoCo closed loop (paper Sec. VI), unchanged MPC configuration: the leap and mixed-gait
hopping on both robots. Each asserts a landing without a fall and a minimum peak height, so a lost jump fails."""

from __future__ import annotations

import pytest

from codegen.robot import load_robot
from sim.closed_loop import SimOptions, run
from sim.gaits import load_motion

# (robot, motion, minimum peak CoM height in m, minimum flight time in s). A1's standing CoM height is 0.247 m,
# Mini Cheetah's 0.29 m. The leaps state their apex and distance (sim/motions): they must reach the apex within
# 4 cm and fly at least 75 % of the flight time the apex asks (``None``: from the motion file).
CASES = [
    ("a1", "leap", None, None),
    ("mini_cheetah", "leap_low", None, None),
    ("a1", "mixed_hopping", 0.30, 0.1),
    ("mini_cheetah", "mixed_hopping", 0.33, 0.1),
]


def _asked(robot: str, motion: str) -> tuple[float, float]:
    flight = next(s for s in load_motion(motion).segments if s.gait == "flight")
    return load_robot(robot).standing_com_height + flight.apex - 0.04, 0.75 * flight.duration


@pytest.mark.parametrize("robot,motion,min_peak,min_flight", CASES)
def test_jump_lands_without_falling(robot, motion, min_peak, min_flight):
    if min_peak is None:
        min_peak, min_flight = _asked(robot, motion)
    r = run(SimOptions(robot=robot, motion=motion, seed=0))
    m = r.metrics
    assert not m["fell"], m
    assert not m["body_contact"], "the trunk touched the ground"
    assert m["peak_height"] >= min_peak, m["peak_height"]
    assert m["flights"], "no flight phase: the jump was lost"
    assert max(f["flight_time"] for f in m["flights"]) >= min_flight, m["flights"]
    # it keeps standing/tracking afterwards: the last half second stays near the reference height
    tail = r.t > r.t[-1] - 0.5
    assert abs(r.x[tail, 5] - r.ref[tail, 5]).max() < 0.06
