"""Agile motions in the MuJoCo closed loop (paper Sec. VI), unchanged MPC configuration: the leap and mixed-gait
hopping on both robots. Each asserts a landing without a fall and a minimum peak height, so a lost jump fails."""

from __future__ import annotations

import pytest

from sim.closed_loop import SimOptions, run

# (robot, motion, minimum peak CoM height in m, minimum flight time in s). A1's standing CoM height is 0.247 m,
# Mini Cheetah's 0.29 m; the leap must gain at least ~0.15 m.
CASES = [
    ("a1", "leap", 0.45, 0.3),
    ("mini_cheetah", "leap_low", 0.45, 0.2),
    ("a1", "mixed_hopping", 0.30, 0.1),
    ("mini_cheetah", "mixed_hopping", 0.33, 0.1),
]


@pytest.mark.parametrize("robot,motion,min_peak,min_flight", CASES)
def test_jump_lands_without_falling(robot, motion, min_peak, min_flight):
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
