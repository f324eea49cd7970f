"""The take-off trace (sim/takeoff_trace.py): the knee-limited reach, and what the legs deliver of the plan's push.

The delivered GRF is the change of MuJoCo's whole-robot momentum over each leg tick, so these tests check the leg
controller's stance map tau = -J^T R^T lambda (paper Sec. III-B) against the physics, not against itself."""

from __future__ import annotations

import math

import numpy as np
import pytest

from codegen.robot import load_robot
from sim.jump_grid import Cell
from sim.kinematics import LegKinematics
from sim.touchdown import MAX_EARLY_TAKEOFF
from sim.takeoff_trace import describe, knee_limited_reach, run_trace


def straight_reach(robot) -> np.ndarray:
    q = np.zeros((4, 3))
    q[:, 2] = [leg.knee_straight for leg in robot.legs]
    feet, _ = LegKinematics(robot).chain(q)
    return np.linalg.norm(feet, axis=1)


def test_a1_knee_stops_before_the_straight_leg():
    """A1's knee range ends at -0.916 rad: the longest leg is there, sqrt(abad^2 + l1^2 + l2^2 + 2 l1 l2 cos q)."""
    robot = load_robot("a1")
    leg = robot.legs[0]
    l1, l2 = leg.thigh_length, leg.calf_length
    at_stop = math.sqrt(leg.abad_offset ** 2 + l1 ** 2 + l2 ** 2 + 2 * l1 * l2 * math.cos(leg.q_upper[2]))
    reach = knee_limited_reach(robot)
    assert reach == pytest.approx(np.full(4, at_stop), rel=1e-4)
    assert np.all(reach / straight_reach(robot) == pytest.approx(0.901, abs=0.002))


def test_solo12_knee_reaches_straight():
    """Solo12's knees turn through +-pi, so the straight leg is inside the limits."""
    robot = load_robot("solo12")
    assert knee_limited_reach(robot) == pytest.approx(straight_reach(robot), rel=1e-6)


def test_a1_leap_push_is_delivered():
    """A1's MJCF has no rotor inertia: the legs deliver the plan's vertical impulse over the push's stroke within
    5 % (1.00 measured on 2026-12-23), every foot leaves within the early take-off's window, and the CoM leaves at
    the take-off speed the flight asks within 5 %. A sign or frame error in the stance map, or a leg controller that
    dropped the plan's forces, fails all three."""
    robot = load_robot("a1")
    trace, s, _ = run_trace("a1", "leap", Cell("as shipped"))
    assert 0.95 <= s.delivered_ratio <= 1.05, describe(robot, s)
    early = s.takeoff - s.lift_off
    assert np.all((early >= 0) & (early <= MAX_EARLY_TAKEOFF)), describe(robot, s)
    assert s.velocity_at_lift_off[1] == pytest.approx(s.asked_vz, rel=0.05), describe(robot, s)
    assert trace.t[0] < s.takeoff < trace.t[-1]
    # the last plan before the take-off aims at the flight's vz (2.11 of 1.98 m/s measured on 2026-12-24); its
    # forward speed (1.4 m/s) or height in that place would miss by a third
    assert s.planned_vz == pytest.approx(s.asked_vz, rel=0.1), describe(robot, s)


@pytest.mark.parametrize("motion,least", [("leap_low", 0.95), ("run_jump_run_low", 0.9)])
def test_mini_cheetah_push_is_delivered_through_its_rotors(motion, least):
    """Mini Cheetah's joints carry its rotors' reflected inertia (MJCF armature 0.00227 / 0.00548 kg m^2). Without
    the leg controller's armature feed-forward (sim/legs.py, stance_acceleration) its pushes delivered 89 % and 78 %
    of the plan's vertical impulse; with it 100 % and 96 % (2026-12-23)."""
    robot = load_robot("mini_cheetah")
    _, s, _ = run_trace("mini_cheetah", motion, Cell("as shipped"))
    assert s.delivered_ratio >= least, describe(robot, s)
