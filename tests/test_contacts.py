"""Contact sensing: a trunk lying on the floor is a trunk contact on every robot, including A1, whose trunk box sits
on a body welded to the free joint's massless body (it used to count as a leg scuff, and a fall was declared only
when the attitude limit was reached)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from codegen.robot import load_robot
from conftest import ROBOTS
from sim.contacts import ContactSensor
from sim.mujoco_robot import MujocoRobot


@pytest.mark.parametrize("name", ROBOTS)
def test_trunk_on_the_floor_is_a_trunk_contact(name):
    robot = load_robot(name)
    mj = MujocoRobot(robot)
    sensor = ContactSensor(mj, robot.foot_radius)
    # standing, the feet 1 mm into the floor (at the exact standing height the contact distance is 0 to rounding)
    mj.set_pose(np.zeros(3), [0.0, 0.0, robot.standing_com_height - 1e-3], robot.q_default.reshape(12), forward=True)
    standing = sensor.read()
    assert not standing.trunk and standing.feet.all()
    trunk_origin_on_floor = [0.0, 0.0, robot.com_in_trunk[2]]  # the CoM where the trunk origin lies on the floor
    mj.set_pose(np.zeros(3), trunk_origin_on_floor, robot.q_default.reshape(12), forward=True)
    mujoco.mj_forward(mj.model, mj.data)
    assert sensor.read().trunk
