"""The one controller configuration scales with the robot by the rule written in sim/controller.toml: the
reference robot gets the file's numbers exactly, any other robot the same quantities in its own units."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from codegen.robot import load_robot
from hkd.abi import W, WT
from sim.config import load_config


def _resized(robot, mass_factor: float, length_factor: float):
    legs = tuple(replace(leg, knee_offset=tuple(length_factor * v for v in leg.knee_offset),
                         foot_offset=tuple(length_factor * v for v in leg.foot_offset)) for leg in robot.legs)
    return replace(robot, mass=robot.mass * mass_factor, legs=legs)


def test_the_reference_robot_gets_the_file_numbers_exactly():
    base = load_config()
    assert base.scaled_for(load_robot("a1")) is base


def test_a_larger_robot_gets_the_rule_of_the_file():
    base, a1 = load_config(), load_robot("a1")
    mu, lam = 3.0, 1.5
    big = base.scaled_for(_resized(a1, mu, lam))
    np.testing.assert_allclose(big.kp_joint, base.kp_joint * mu * lam)
    np.testing.assert_allclose(big.kd_joint, base.kd_joint * mu * lam ** 1.5)
    np.testing.assert_allclose(big.kp_landing, base.kp_landing * mu * lam)
    assert np.isclose(big.swing_height, base.swing_height * lam)
    assert np.isclose(big.barrier_delta, base.barrier_delta * mu)
    w, w0 = big.w, base.w
    body, body0 = w[W.body.slice], w0[W.body.slice]
    np.testing.assert_allclose(body[0:3], body0[0:3])  # angles
    np.testing.assert_allclose(body[3:6], body0[3:6] / lam ** 2)  # positions
    np.testing.assert_allclose(body[6:9], body0[6:9] * lam)  # body rates
    np.testing.assert_allclose(body[9:12], body0[9:12] / lam)  # velocities
    np.testing.assert_allclose(w[W.grf.slice], w0[W.grf.slice] / mu ** 2)
    np.testing.assert_allclose(w[W.foothold.slice], w0[W.foothold.slice] / lam ** 2)
    np.testing.assert_allclose(w[W.joint.slice], w0[W.joint.slice])
    np.testing.assert_allclose(big.w_terminal[WT.foothold.slice], base.w_terminal[WT.foothold.slice] / lam ** 2)


def test_the_nondimensional_cost_is_the_same():
    """A GRF error of 10 % of the weight and a height error of 2 % of the leg cost the same on both robots."""
    base, a1 = load_config(), load_robot("a1")
    small = _resized(a1, 0.2, 0.8)
    for robot in (a1, small):
        cfg = base.scaled_for(robot)
        leg = np.mean([leg.thigh_length + leg.calf_length for leg in robot.legs])
        grf_cost = cfg.w[W.grf.slice][2] * (0.1 * robot.mass * 9.81) ** 2
        height_cost = cfg.w[W.body.slice][5] * (0.02 * leg) ** 2
        assert np.isclose(grf_cost / height_cost, _ratio(base, a1)), robot.mass


def _ratio(base, a1) -> float:
    return (base.w[W.grf.slice][2] * (0.1 * a1.mass * 9.81) ** 2) / (base.w[W.body.slice][5] * (0.02 * 0.4) ** 2)
