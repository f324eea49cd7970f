"""The leg controller's stance map (sim/legs.py): the joint accelerations of the rotors' feed-forward."""

from __future__ import annotations

import numpy as np
import pytest

from codegen.robot import load_robot
from hkd.abi import GRAVITY
from hkd.model import CompiledModel
from sim.config import load_config
from sim.legs import LegController
from sim.rotations import euler_to_rotation


@pytest.mark.parametrize("name", ["mini_cheetah", "a1"])
def test_stance_acceleration_keeps_the_feet_at_rest(name):
    """Moving the joints with the returned qdd from (q, dq), the feet accelerate relative to the body as -R^T a:
    at rest in the world while the body accelerates at a = sum(lambda) / m - g (checked by a second difference in
    time of the foot's path, independent of the Jdot qd the controller takes along dq)."""
    robot = load_robot(name)
    legs = LegController(robot, CompiledModel(name), load_config().scaled_for(robot))
    rng = np.random.default_rng(3)
    q = np.array([leg.q_default for leg in robot.legs]).reshape(12) + rng.uniform(-0.2, 0.2, 12)
    dq = rng.uniform(-8.0, 8.0, 12)
    lam = np.tile([5.0, -3.0, robot.mass * GRAVITY / 2], 4)  # 2 g up: a = g
    R = euler_to_rotation(np.array([0.1, -0.2, 0.3]))
    rel, J = legs.leg_kinematics(q)
    qdd = legs.stance_acceleration(q, dq, rel, J, lam, R).reshape(12)
    a = R.T @ (lam.reshape(4, 3).sum(axis=0) / robot.mass - np.array([0.0, 0.0, GRAVITY]))
    tau = 1e-4
    path = [legs.leg_kinematics(q + dq * s + 0.5 * qdd * s * s)[0] for s in (-tau, 0.0, tau)]
    foot_acceleration = (path[0] - 2 * path[1] + path[2]) / tau ** 2  # (4, 3)
    # within 2 % of |a|: the solve is damped as the swing's rate solve (RATE_DAMPING); Jdot qd alone is 6-28 m/s^2 here
    error = np.linalg.norm(foot_acceleration + a, axis=1)
    assert np.all(error <= 0.02 * np.linalg.norm(a)), error
