"""The plant (sim/plant.py): how the simulated robot differs from the model, as data. Each change shows in the
MuJoCo model or the loop, and bad fields are refused by name."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from codegen.robot import load_robot
from sim.closed_loop import ClosedLoop, SimOptions
from sim.contacts import ContactSensor
from sim.mujoco_robot import MujocoRobot
from sim.plant import Plant, PlantError, Terrain, parse_plant_args, plant_from_dict, plant_to_args, torque_speed_limit


def composite_com(mj: MujocoRobot) -> np.ndarray:
    mujoco.mj_forward(mj.model, mj.data)
    m, d = mj.model, mj.data
    return (m.body_mass[:, None] * d.xipos).sum(axis=0) / m.body_mass.sum()


@pytest.mark.parametrize("name", ["a1", "mini_cheetah"])
def test_payload_adds_its_mass_at_its_place(name):
    robot = load_robot(name)
    nominal = MujocoRobot(robot)
    nominal.set_pose(np.zeros(3), [0, 0, 0.5], robot.q_default.reshape(12))
    offset = np.array([0.05, -0.02, 0.03])
    loaded = MujocoRobot(robot, Plant(payload_mass=2.5, payload_offset=tuple(offset)))
    loaded.set_pose(np.zeros(3), [0, 0, 0.5], robot.q_default.reshape(12))
    m0 = nominal.model.body_mass.sum()
    assert loaded.model.body_mass.sum() == pytest.approx(m0 + 2.5)
    trunk = max(range(nominal.model.nbody), key=lambda b: nominal.model.body_mass[b])
    mujoco.mj_forward(nominal.model, nominal.data)
    payload_at = nominal.data.xipos[trunk] + offset  # the trunk is level: trunk frame = world axes
    expected = (m0 * composite_com(nominal) + 2.5 * payload_at) / (m0 + 2.5)
    np.testing.assert_allclose(composite_com(loaded), expected, atol=1e-9)


def test_joint_and_friction_fields_reach_the_model():
    robot = load_robot("a1")
    mj = MujocoRobot(robot, Plant(friction=0.3, armature=0.01, joint_damping=0.2, friction_loss=0.1))
    dofs = mj.dof_adr
    nominal = MujocoRobot(robot)
    np.testing.assert_allclose(mj.model.dof_armature[dofs], nominal.model.dof_armature[dofs] + 0.01)
    np.testing.assert_allclose(mj.model.dof_damping[dofs], nominal.model.dof_damping[dofs] + 0.2)
    np.testing.assert_allclose(mj.model.dof_frictionloss[dofs], 0.1)
    assert np.all(mj.model.geom_friction[:, 0] == 0.3)  # MuJoCo mixes by max: every geom carries it


@pytest.mark.parametrize("terrain", [Terrain("steps", 0.05, 0.3), Terrain("slope", slope=0.12),
                                     Terrain("tiles", 0.04, 0.3, seed=3)])
def test_terrain_heightfield_has_the_elevation_asked_for(terrain):
    mj = MujocoRobot(load_robot("a1"), Plant(terrain=terrain))
    mujoco.mj_forward(mj.model, mj.data)
    geom = np.zeros(1, np.int32)
    for x, y in ((0.3, 0.0), (0.75, 0.1), (1.45, -0.4), (3.05, 1.2)):
        ray = mujoco.mj_ray(mj.model, mj.data, np.array([x, y, 2.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom)
        assert 2.0 - ray == pytest.approx(float(terrain.elevation(np.array([x]), np.array([y]))[0]), abs=2e-3)


def test_tiles_are_deterministic_by_seed():
    xs, ys = np.meshgrid(np.linspace(1, 5, 40), np.linspace(-2, 2, 40))
    a, b, c = (Terrain("tiles", 0.05, 0.3, seed=s).elevation(xs, ys) for s in (1, 1, 2))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c) and a.max() <= 0.05


def test_feet_and_trunk_on_terrain_are_ground_contacts():
    robot = load_robot("a1")
    mj = MujocoRobot(robot, Plant(terrain=Terrain("steps", 0.06, 2.0)))  # one step up, 2 m long, from x = 0.6
    sensor = ContactSensor(mj, robot.foot_radius)
    z = 0.06 + robot.standing_com_height - 1e-3
    mj.set_pose(np.zeros(3), [1.5, 0.0, z], robot.q_default.reshape(12), forward=True)
    reading = sensor.read()
    assert reading.feet.all() and not reading.trunk
    mj.set_pose(np.zeros(3), [1.5, 0.0, 0.06 + robot.com_in_trunk[2]], robot.q_default.reshape(12), forward=True)
    assert sensor.read().trunk


def test_torque_speed_line():
    tau = np.array([10.0, -10.0, 10.0, 10.0])
    out = torque_speed_limit(tau, np.array([0.0, 5.0, 10.0, 20.0]), np.full(4, 10.0), np.full(4, 10.0))
    np.testing.assert_allclose(out, [10.0, -5.0, 0.0, 0.0])


def test_latency_delays_what_the_controller_sees():
    """With 6 ms of latency the controller's measurement at t is the state at t - 6 ms."""
    plain = ClosedLoop(SimOptions(robot="a1", motion="trot", duration=1.0))
    late = ClosedLoop(SimOptions(robot="a1", motion="trot", duration=1.0, plant=Plant(latency=0.006)))
    truth, seen = [], []
    for loop, out in ((plain, truth), (late, seen)):
        for tick in range(200):
            m = loop.measure(tick * 0.002)
            out.append(m.body.copy())
            x = loop.controller.model_state(m)
            if tick % loop.n_leg == 0:
                loop.replan(m.t, x)
            loop.physics_steps(np.zeros(12))  # the same open-loop plant in both: zero torques
    np.testing.assert_allclose(np.array(seen)[3:], np.array(truth)[:-3], atol=1e-12)


@pytest.mark.parametrize("data, field", [
    ({"payload_mas": 1.0}, "unknown field(s) ['payload_mas']"),
    ({"friction": 0.0}, "plant.friction: must be in [0.01, 5]"),
    ({"latency": "fast"}, "plant.latency: must be a finite number"),
    ({"payload_offset": [0.1, 0.0]}, "plant.payload_offset: expected 3 numbers"),
    ({"terrain": {"kind": "moon"}}, "plant.terrain.kind: 'moon' unknown"),
    ({"terrain": {"height": 2.0}}, "plant.terrain.height: must be in [0, 0.5]"),
    ({"torque_speed": 1}, "plant.torque_speed: must be true or false"),
])
def test_bad_plant_fields_are_named(data, field):
    with pytest.raises(PlantError) as e:
        plant_from_dict(data)
    assert field in str(e.value)


def test_plant_arguments_round_trip():
    plant = Plant(payload_mass=4.1223, payload_offset=(-0.03, 0.0, 0.01), friction=0.4, torque_speed=True,
                  latency=0.004, terrain=Terrain("tiles", 0.03, 0.3, seed=7))
    assert parse_plant_args(plant_to_args(plant)) == plant
    assert plant_to_args(Plant()) == []
