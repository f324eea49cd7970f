"""The Kalman estimate (sim/estimation.py KalmanEstimator) against MuJoCo's ground truth, in the closed loop: it
finds the accelerometer's bias, tracks the CoM velocity and height, and the robot trots and bounds on it as on
ground truth (the filter it replaced let every bound fall)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bench.estimator_study import commanded_speed
from codegen.robot import load_robot
from conftest import ROBOTS
from hkd.model import CompiledModel
from sim.closed_loop import ClosedLoop, SimOptions, run
from sim.estimation import GroundTruth, mujoco_foot_kinematics, whole_body_com
from sim.kinematics import LegKinematics
from sim.mujoco_robot import MujocoRobot


def estimated_run(robot: str, motion: str, seed: int) -> tuple[ClosedLoop, np.ndarray]:
    """The loop after a 4 s run on the Kalman estimate, and (ticks, 6) estimate minus truth of [p, v]. The loop drives
    the C pieces ("c-parts"), so that each tick's measurement can be read here; inside hkd_controller_step the same
    filter gives the same run bit for bit (tests/test_controller_c.py)."""
    loop = ClosedLoop(SimOptions(robot=robot, motion=motion, duration=4.0, estimator="kf", seed=seed,
                                 implementation="c-parts"))
    errors, measure = [], loop.measure

    def compared(t):
        m = measure(t)
        truth, R = loop.truth_now
        if loop.cfg.whole_body_com:  # the estimate's point is moved to the whole robot's CoM: the truth's the same way
            truth = whole_body_com(truth, R, m.q, m.dq, loop.model.fn["com_offset"])
        errors.append(np.r_[m.body[3:6] - truth[3:6], m.body[9:12] - truth[9:12]])
        return m

    loop.measure = compared
    loop.run()
    return loop, np.array(errors)


@pytest.mark.parametrize("robot", ["a1", "mini_cheetah"])
@pytest.mark.parametrize("motion", ["trot", "bound"])
def test_estimate_tracks_ground_truth(robot, motion):
    loop, err = estimated_run(robot, motion, seed=1)
    assert not loop.log_data.fell_at, loop.log_data.fall_reason
    settled = err[250:]  # after the first 0.5 s
    vel_rms = np.sqrt((settled[:, 3:6] ** 2).mean(axis=0))
    assert np.all(vel_rms < 0.04), vel_rms  # m/s; seen 0.002-0.027
    assert np.sqrt((settled[:, 2] ** 2).mean()) < 0.03  # height, m; seen 0.004-0.023
    np.testing.assert_allclose(loop.estimator.s[6:9], loop.estimator.bias, atol=0.02)  # seen within 0.007 m/s^2


@pytest.mark.parametrize("robot", ["a1", "mini_cheetah"])
def test_bound_on_the_estimate_is_like_ground_truth(robot):
    """Issue 16's targets: with the Kalman estimate no fall, the pitch within 0.1 rad of the ground-truth run's, the
    speed within 5 % of the command, and ground truth within 5 % too. (Until 2026-12-21 A1's bound ran 14 % slow on
    ground truth: its early touchdowns scuffed forward over the ground; sim/legs.py now holds them.)"""
    command = commanded_speed("bound", 5.0)
    truth = run(SimOptions(robot=robot, motion="bound", duration=5.0)).metrics
    assert abs(truth["mean_forward_velocity"] - command) < 0.05 * command, truth["mean_forward_velocity"]
    for seed in range(3):
        m = run(SimOptions(robot=robot, motion="bound", duration=5.0, estimator="kf", seed=seed)).metrics
        assert not m["fell"], (seed, m["fell_at"], m["fall_reason"])
        assert m["max_pitch"] < truth["max_pitch"] + 0.1, (seed, m["max_pitch"], truth["max_pitch"])
        assert abs(m["mean_forward_velocity"] - command) < 0.05 * command, (seed, m["mean_forward_velocity"])


@pytest.mark.parametrize("robot", ROBOTS)
def test_generated_foot_kinematics_is_what_mujoco_measures(robot):
    """The generated foot_kinematics (codegen/model.py: from attitude, body rate and encoders, a rolling foot) against
    MuJoCo's own kinematics of its MJCF, at random poses, joint angles and velocities of the whole robot."""
    description, model = load_robot(robot), CompiledModel(robot)
    mj, rng = MujocoRobot(description), np.random.default_rng(3)
    truth = GroundTruth(mj)
    for _ in range(10):
        q = description.q_default.reshape(12) + rng.uniform(-0.3, 0.3, 12)
        mj.set_pose(rng.uniform(-0.4, 0.4, 3), [0.0, 0.0, 0.4], q)
        mj.data.qvel[:] = rng.uniform(-4, 4, mj.model.nv)
        mujoco.mj_forward(mj.model, mj.data)
        xt, _ = truth.body()
        want = mujoco_foot_kinematics(mj, xt, mj.foot_positions())
        got = model.fn["foot_kinematics"](xt[0:3], xt[6:9], mj.joint_positions(), mj.data.qvel[mj.dof_adr])
        np.testing.assert_allclose(got[0], want[0].ravel(), atol=1e-12)  # seen 2e-16 m
        np.testing.assert_allclose(got[1], want[1].ravel(), atol=1e-12)  # seen 1e-15 m/s


def test_truth_com_is_the_whole_robots_centre_of_mass():
    """"truth-com" gives the whole robot's CoM (legs included) as the body point, and its velocity; "truth" the trunk
    point where that CoM is in the standing pose. Checked against MuJoCo's bodies, mass-weighted, with the legs
    moved away from the standing pose and the robot moving."""
    robot = load_robot("a1")
    mj = MujocoRobot(robot)
    q = robot.q_default.reshape(-1) + np.tile([0.1, -0.4, 0.6], 4)
    mj.set_pose(np.array([0.1, -0.2, 0.3]), np.array([0.2, -0.1, 0.3]), q)
    mj.data.qvel[:] = np.linspace(-1.0, 1.0, mj.model.nv)
    mujoco.mj_forward(mj.model, mj.data)
    for _ in range(3):  # after a step MuJoCo's derived quantities are the step's start, its qpos and qvel the end's
        mujoco.mj_step(mj.model, mj.data)
    whole, _ = GroundTruth(mj, whole_robot=True).body()
    trunk_point, _ = GroundTruth(mj).body()
    fresh = mujoco.MjData(mj.model)
    fresh.qpos[:], fresh.qvel[:] = mj.data.qpos, mj.data.qvel
    mujoco.mj_forward(mj.model, fresh)
    m = mj.model.body_mass[1:]
    com = (m[:, None] * fresh.xipos[1:]).sum(axis=0) / m.sum()
    np.testing.assert_allclose(whole[3:6], com, atol=1e-12)
    vel = np.zeros((mj.model.nbody, 6))
    for b in range(1, mj.model.nbody):
        mujoco.mj_objectVelocity(mj.model, fresh, mujoco.mjtObj.mjOBJ_BODY, b, vel[b], 0)  # at the body's CoM
    np.testing.assert_allclose(whole[9:12], (m[:, None] * vel[1:, 3:6]).sum(axis=0) / m.sum(), atol=1e-12)
    assert np.linalg.norm(whole[3:6] - trunk_point[3:6]) > 0.005  # the bent legs moved the CoM
    np.testing.assert_array_equal(whole[[0, 1, 2, 6, 7, 8]], trunk_point[[0, 1, 2, 6, 7, 8]])


@pytest.mark.parametrize("robot_name", ["a1", "mini_cheetah", "go1", "go2", "solo12"])
def test_whole_body_com_from_the_joints_is_mujocos_centre_of_mass(robot_name):
    """whole_body_com (what hkd_controller_step does with config.whole_body_com): the trunk point's state moved by
    the generated com_offset(q) from robot.toml's link inertials is the whole robot's CoM and its velocity, as
    MuJoCo's bodies give them ("truth-com"), with the legs away from the standing pose and the robot turning."""
    robot = load_robot(robot_name)
    mj = MujocoRobot(robot)
    rng = np.random.default_rng(3)
    model = CompiledModel(robot_name)
    for _ in range(3):
        q = robot.q_default.reshape(-1) + rng.uniform(-0.4, 0.4, 12)
        mj.set_pose(rng.uniform(-0.3, 0.3, 3), np.array([0.2, -0.1, 0.3]), q)
        mj.data.qvel[:] = rng.uniform(-2.0, 2.0, mj.model.nv)
        mujoco.mj_forward(mj.model, mj.data)
        mujoco.mj_step(mj.model, mj.data)
        want, _ = GroundTruth(mj, whole_robot=True).body()
        trunk_point, R = GroundTruth(mj).body()
        got = whole_body_com(trunk_point, R, mj.joint_positions(), mj.data.qvel[mj.dof_adr], model.fn["com_offset"])
        assert np.linalg.norm(want[3:6] - trunk_point[3:6]) > 1e-3  # the legs moved the CoM (3-20 mm here)
        np.testing.assert_allclose(got[3:6], want[3:6], atol=1e-6)  # the link inertials are the URDF's, rounded
        np.testing.assert_allclose(got[9:12], want[9:12], atol=1e-5)
        np.testing.assert_array_equal(got[[0, 1, 2, 6, 7, 8]], trunk_point[[0, 1, 2, 6, 7, 8]])


def test_generated_com_offset_is_the_link_inertials_centre_of_mass():
    """The generated com_offset(q) against sim/kinematics.py's (checked against Pinocchio's centerOfMass), and its
    Jacobian against central differences; zero at the standing pose."""
    for name in ("a1", "solo12"):
        robot = load_robot(name)
        fn = CompiledModel(name).fn["com_offset"]
        rng = np.random.default_rng(4)
        c0, _ = fn(robot.q_default.reshape(-1))
        np.testing.assert_allclose(np.asarray(c0).ravel(), 0.0, atol=1e-15)
        for _ in range(20):
            q = robot.q_default.reshape(-1) + rng.uniform(-0.5, 0.5, 12)
            c, c_q = fn(q)
            want = LegKinematics(robot).com_offset(q.reshape(4, 3))
            np.testing.assert_allclose(np.asarray(c).ravel(), want, atol=1e-12)
            h = 1e-6
            fd = np.array([(np.asarray(fn(q + h * e)[0]) - np.asarray(fn(q - h * e)[0])).ravel() / (2 * h)
                           for e in np.eye(12)]).T
            np.testing.assert_allclose(np.asarray(c_q).reshape(3, 12, order="F"), fd, atol=1e-8)
