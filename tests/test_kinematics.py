"""Kinematics of the generated HKD model against Pinocchio (URDF) and MuJoCo (MJCF), plus Jacobians and resets."""

from __future__ import annotations

import itertools
import math
from functools import lru_cache
from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from codegen.model import NLEG, NX, build_functions, y_slice
from codegen.reference_ocp import standing_state
from hkd.abi import REF
from hkd.model import CompiledModel
from codegen.robot import RobotDescription, load_robot
from conftest import ROBOTS, source_urdf
from sim.gaits import load_motion
from sim.kinematics import LegKinematics
from sim.mujoco_robot import MujocoRobot
from sim.reference import ReferenceGenerator
from sim.rotations import euler_to_rotation

N_POSES = 100
TOL_PIN = 1e-12
TOL_MUJOCO = 1e-6
FD_STEP, TOL_FD = 1e-6, 1e-7


@lru_cache(maxsize=None)
def robot(name: str) -> RobotDescription:
    return load_robot(name)


@lru_cache(maxsize=None)
def functions(name: str) -> dict[str, ca.Function]:
    return build_functions(robot(name))


@lru_cache(maxsize=None)
def compiled(name: str) -> CompiledModel:
    return CompiledModel(name)


def random_pose(rng: np.random.Generator, rb: RobotDescription) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta (3,) in +-0.5 rad, CoM position p (3,), joint angles q (12,) = q_default +- 0.4 rad."""
    theta = rng.uniform(-0.5, 0.5, 3)
    p = rng.uniform(-1.0, 1.0, 3)
    q = rb.q_default.reshape(-1) + rng.uniform(-0.4, 0.4, 12)
    return theta, p, q


def state(theta, p, q) -> np.ndarray:
    """x (24) with the given base pose, zero velocities and y_j = q_j (all legs read as swing)."""
    x = np.zeros(NX)
    x[0:3], x[3:6], x[12:24] = theta, p, q
    return x


def symbolic_feet(name: str, theta, p, q) -> np.ndarray:
    """(4x3) casadi foot_positions."""
    return np.array(functions(name)["foot_positions"](np.r_[theta, p], q)).reshape(4, 3)


def compiled_feet(name: str, theta, p, q) -> np.ndarray:
    """(4x3) compiled C foot positions, one leg at a time through CompiledModel.foot_position."""
    cm, x = compiled(name), state(theta, p, q)
    return np.array([cm.foot_position(x, j, q[3 * j: 3 * j + 3]) for j in range(NLEG)])


class PinocchioRobot:
    """Pinocchio free-flyer model of a URDF with q mapped by joint name to the project order."""

    def __init__(self, rb: RobotDescription, urdf: Path):
        self.rb = rb
        self.model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.idx_q = []  # (12,) Pinocchio q index of each project joint
        for leg in rb.legs:
            for jn in leg.joints:
                assert self.model.existJointName(jn), f"{urdf}: no joint {jn}"
                self.idx_q.append(self.model.joints[self.model.getJointId(jn)].idx_q)
        self.foot_frames = []
        for leg in rb.legs:
            assert self.model.existFrame(leg.foot), f"{urdf}: no frame {leg.foot}"
            self.foot_frames.append(self.model.getFrameId(leg.foot))

    def feet(self, theta, p, q) -> np.ndarray:
        """(4x3) foot-frame origins, world frame, with the trunk origin at p - R com_in_trunk."""
        R = euler_to_rotation(theta)
        qp = pin.neutral(self.model)
        qp[0:3] = p - R @ self.rb.com
        qp[3:7] = pin.Quaternion(R).coeffs()  # x, y, z, w
        qp[self.idx_q] = q
        self.last_q = qp
        pin.framesForwardKinematics(self.model, self.data, qp)
        return np.array([self.data.oMf[f].translation for f in self.foot_frames])


@pytest.mark.parametrize("name", ROBOTS)
def test_foot_positions_match_pinocchio_urdf(name):
    rb = robot(name)
    pr = PinocchioRobot(rb, source_urdf(name))
    rng = np.random.default_rng(1)
    err_sym = err_c = 0.0
    for _ in range(N_POSES):
        theta, p, q = random_pose(rng, rb)
        ref = pr.feet(theta, p, q)
        err_sym = max(err_sym, np.abs(symbolic_feet(name, theta, p, q) - ref).max())
        err_c = max(err_c, np.abs(compiled_feet(name, theta, p, q) - ref).max())
    print(f"{name}: max |casadi - pinocchio| = {err_sym:.3e}, max |C - pinocchio| = {err_c:.3e}")
    assert err_sym < TOL_PIN and err_c < TOL_PIN, (err_sym, err_c)


@pytest.mark.parametrize("name", ROBOTS)
def test_link_inertials_give_pinocchios_centre_of_mass(name):
    """robot.toml's link_masses and link_coms (what each leg joint moves) put the whole robot's CoM where Pinocchio
    puts it from the URDF, in any pose: LegKinematics.com_offset is that CoM minus the HKD body point, which is the
    CoM of the standing pose. The legs' masses and the trunk's add up to body.mass."""
    rb = robot(name)
    pr = PinocchioRobot(rb, source_urdf(name))
    kin = LegKinematics(rb)
    rng = np.random.default_rng(3)
    legs_mass = sum(sum(leg.link_masses) for leg in rb.legs)
    assert 0 < legs_mass < rb.mass
    for _ in range(N_POSES):
        theta, p, q = random_pose(rng, rb)
        pr.feet(theta, p, q)  # places the robot
        com = pin.centerOfMass(pr.model, pr.data, pr.last_q)
        R = euler_to_rotation(theta)
        np.testing.assert_allclose(p + R @ kin.com_offset(q.reshape(4, 3)), com, rtol=0, atol=1e-9)
    standing = np.array([leg.q_default for leg in rb.legs])
    np.testing.assert_allclose(kin.com_offset(standing), 0.0, atol=1e-15)


@pytest.mark.parametrize("name", ROBOTS)
def test_foot_positions_match_mujoco_mjcf(name):
    rb = robot(name)
    mj = MujocoRobot(rb)
    rng = np.random.default_rng(2)
    err = 0.0
    for _ in range(N_POSES):
        theta, p, q = random_pose(rng, rb)
        mj.set_pose(theta, p, q)
        np.testing.assert_allclose(mj.joint_positions(), q, rtol=0, atol=0)
        ref = mj.foot_positions()
        err = max(err, np.abs(symbolic_feet(name, theta, p, q) - ref).max(),
                  np.abs(compiled_feet(name, theta, p, q) - ref).max())
    print(f"{name}: max |casadi or C - mujoco| = {err:.3e}")
    assert err < TOL_MUJOCO, err


@pytest.mark.parametrize("name", ROBOTS)
def test_leg_jacobian_matches_finite_differences(name):
    rb = robot(name)
    sym = functions(name)["leg_kinematics"]
    impls = {"casadi": lambda q: [np.array(o) for o in sym(q)], "C": lambda q: compiled(name).fn["leg_kinematics"](q)}
    rng = np.random.default_rng(3)
    for impl, f in impls.items():
        err = 0.0
        for _ in range(N_POSES):
            _, _, q = random_pose(rng, rb)
            p_hip, J = f(q)
            p_hip, J = np.reshape(p_hip, 12), np.reshape(J, (3, 12))
            for k in range(12):
                dq = np.zeros(12)
                dq[k] = FD_STEP
                fd = (np.reshape(f(q + dq)[0], 12) - np.reshape(f(q - dq)[0], 12)) / (2 * FD_STEP)
                j = k // 3
                err = max(err, np.abs(J[:, k] - fd[3 * j: 3 * j + 3]).max())
                # p_hip of the other legs must not depend on this joint.
                assert np.abs(np.delete(fd, np.s_[3 * j: 3 * j + 3])).max() == 0.0
        print(f"{name} {impl}: max |J - central FD| = {err:.3e}")
        assert err < TOL_FD, (impl, err)


@pytest.mark.parametrize("name", ROBOTS)
def test_hip_vector_plus_hip_position_is_foot_in_body(name):
    rb = robot(name)
    F = functions(name)
    rng = np.random.default_rng(4)
    err = 0.0
    for _ in range(N_POSES):
        _, _, q = random_pose(rng, rb)
        p_hip = np.array(F["leg_kinematics"](q)[0]).reshape(4, 3)
        p_hip_c = compiled(name).fn["leg_kinematics"](q)[0].reshape(4, 3)
        feet_body = symbolic_feet(name, np.zeros(3), np.zeros(3), q)
        err = max(err, np.abs(p_hip + rb.hip_positions - feet_body).max(), np.abs(p_hip_c - p_hip).max())
    print(f"{name}: max |p_hip + hip_positions - foot_in_body| = {err:.3e}")
    assert err < 1e-12, err


@pytest.mark.parametrize("name", ROBOTS)
def test_touchdown_reset_puts_foot_at_forward_kinematics(name):
    """Every leg, every (s_before, s_after) pair: touchdown -> FK(q_j), takeoff -> q_default, else unchanged."""
    rb = robot(name)
    cm = compiled(name)
    sym = functions(name)["reset_map"]
    rng = np.random.default_rng(5)
    modes = [np.array(s, dtype=float) for s in itertools.product((0, 1), repeat=NLEG)]
    err = 0.0
    for _ in range(100):
        x = state(*random_pose(rng, rb))
        x[6:12] = rng.normal(size=6)  # body velocities must pass through untouched
        fk = [cm.foot_position(x, j, x[y_slice(j)]) for j in range(NLEG)]
        for s_before, s_after in itertools.product(modes, modes):
            xp = cm.reset(x, s_before, s_after)
            xp_sym = np.array(sym(x, s_before, s_after)[0]).reshape(-1)
            assert np.abs(xp - xp_sym).max() < 1e-12
            assert np.array_equal(xp[0:12], x[0:12])
            for j in range(NLEG):
                if s_before[j] == 0 and s_after[j] == 1:
                    expect = fk[j]
                elif s_before[j] == 1 and s_after[j] == 0:
                    expect = rb.q_default[j]
                else:
                    expect = x[y_slice(j)]
                err = max(err, np.abs(xp[y_slice(j)] - expect).max())
    print(f"{name}: max reset error = {err:.3e}")
    assert err < 1e-12, err


def _knee_to_foot_reach(leg, q: float) -> float:
    """|hip joint -> foot| of the leg chain at knee angle q (hip joint frame, zero hip angle)."""
    rot = pin.AngleAxis(q, np.array(leg.knee_axis) / np.linalg.norm(leg.knee_axis)).matrix()
    return float(np.linalg.norm(np.array(leg.knee_offset) + rot @ np.array(leg.foot_offset)))


@pytest.mark.parametrize("name", ROBOTS)
def test_knee_straight_is_the_longest_leg(name):
    """Leg.knee_straight is the knee angle of the straight leg: the hip-to-foot distance is largest there (the
    singular pose between the two knee branches), and the swing IK's limits keep the standing knee's side of it."""
    from sim.legs import KNEE_BRANCH_MARGIN, knee_branch_limits

    robot = load_robot(name)
    lower, upper = knee_branch_limits(robot)
    for j, leg in enumerate(robot.legs):
        q0 = leg.knee_straight
        reach = _knee_to_foot_reach(leg, q0)
        assert all(reach > _knee_to_foot_reach(leg, q0 + d) for d in (-0.05, 0.05))
        side = np.sign(math.remainder(leg.q_default[2] - q0, 2 * math.pi))
        assert lower[j, 2] <= leg.q_default[2] <= upper[j, 2]
        edge = upper[j, 2] if side < 0 else lower[j, 2]
        assert side * (edge - q0) >= KNEE_BRANCH_MARGIN - 1e-12, (leg.name, edge, q0)


# ---- the numpy leg kinematics of the reference generator (sim/kinematics.py) ----------------------------------------
@pytest.mark.parametrize("name", ROBOTS)
def test_numpy_leg_chain_and_inverse_match_the_generated_kinematics(name):
    rb, lk = robot(name), LegKinematics(robot(name))
    rng = np.random.default_rng(11)
    q = rb.q_default + rng.uniform(-0.4, 0.4, (N_POSES, 4, 3))
    foot, J = lk.chain(q)
    for k in range(0, N_POSES, 10):
        p_hip, Jg = compiled(name).fn["leg_kinematics"](q[k].ravel())
        Jg = np.asarray(Jg).reshape(3, 12, order="F")
        np.testing.assert_allclose(foot[k], np.asarray(p_hip).reshape(4, 3), atol=1e-12)
        np.testing.assert_allclose(J[k], np.stack([Jg[:, 3 * j:3 * j + 3] for j in range(4)]), atol=1e-12)
    # inverse from the standing pose: back to the foot positions of poses near it (the standing knee branch)
    near = rb.q_default + rng.uniform(-0.25, 0.25, (N_POSES, 4, 3))
    target, _ = lk.chain(near)
    q_ik, _, _ = lk.inverse(target)
    np.testing.assert_allclose(lk.chain(q_ik)[0], target, atol=1e-9)


@pytest.mark.parametrize("name", ["a1", "mini_cheetah"])
def test_reference_torque_maps_are_the_generated_map(name):
    """The reference generator's torque maps (numpy) equal the generated stance_torque_map at its joint angles."""
    gen = ReferenceGenerator(robot(name), load_motion("trot"), compiled(name))
    x = standing_state(robot(name))
    for t in (0.0, 0.31, 0.62):  # a cold start, then warm starts inside the trot
        _, refs = gen(t, x)
        for k in (0, 17, 50):
            (want,) = compiled(name).fn["stance_torque_map"](refs[k, REF.body.slice][0:3], gen.q_map[k].ravel())
            np.testing.assert_allclose(refs[k, REF.torque_map.slice], np.asarray(want).ravel(), atol=1e-12)


def test_a_push_that_speeds_up_plants_its_feet_under_the_mid_stance_hips():
    """A1's run-jump-run push speeds the body from 1.2 to 2.4 m/s in 0.2 s. A foot that lands in the bound before it
    and stays down through the push is planted under its hip's mid-stance position (within one step's travel), not
    v T / 2 ahead at the touchdown's speed: that left the rear feet 0.3 m behind their hips at take-off, beyond
    reach, and A1 fell (2026-12-19)."""
    rb, motion = robot("a1"), load_motion("run_jump_run")
    gen = ReferenceGenerator(rb, motion, compiled("a1"), feedback=False)
    push = next(t for s, t in zip(motion.segments, motion.starts) if s.gait == "jump")
    x = standing_state(rb)
    x[9] = 1.2
    contacts, refs = gen(push - 0.15, x)
    body = refs[:, REF.body.slice]
    checked = 0
    for j in range(NLEG):
        edges = np.diff(np.concatenate([[0], contacts[:, j], [0]]))
        for k, end in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
            if k == 0 or end > gen.N or body[end - 1, 9] - body[k, 9] < 0.5:  # a stance that speeds up by 0.5 m/s
                continue
            hip = body[[k, end - 1], 3:5] + gen.nominal[j, 0:2]  # yaw 0
            foot = refs[k, REF.foothold.leg(j)][0:2] + body[k, 3:5]
            assert np.all(np.abs(foot - hip.mean(axis=0)) < 2.4 * gen.dt), (j, foot, hip)
            checked += 1
    assert checked >= 2, "no stance through the push inside the horizon"


def test_a_landing_foothold_past_the_horizon_does_not_depend_on_where_the_touchdown_falls_in_a_step():
    """A stance that outlasts the horizon takes its stance time from the gait at its first step's middle, where the
    schedule samples the contacts. Read at the node's own time, a touchdown up to half a step after it read the
    flight's duration (0.44 s) instead of the landing's (0.15 s): A1's run-jump-run landing footholds jumped 0.35 m
    ahead between replans and the plans took off 10 % short to reach them (2026-12-24, docs/measurements.md)."""
    rb, motion = robot("a1"), load_motion("run_jump_run")
    gen = ReferenceGenerator(rb, motion, compiled("a1"), feedback=False)
    flight = next(i for i, s in enumerate(motion.segments) if s.gait == "flight")
    touchdown = motion.starts[flight] + motion.segments[flight].duration
    x = standing_state(rb)
    x[9] = 2.4
    ahead = []
    for phase in (0.25, 0.75):  # the touchdown a quarter and three quarters of a step after a node's time
        t0 = touchdown - 0.4 - phase * gen.dt  # in the flight; the landing ends past the horizon
        contacts, refs = gen(t0, x)
        k = int(np.argmax(contacts.sum(axis=1) == NLEG))  # the landing's first node
        assert k > 0 and contacts[k - 1].sum() == 0 and contacts[-1].sum() == NLEG, (phase, k)
        body = refs[k, REF.body.slice]
        ahead.append(refs[k, REF.foothold.slice].reshape(NLEG, 3)[:, 0] - gen.nominal[:, 0])  # foot - hip, yaw 0
        # v T / 2 of the landing's own segment (0.15 s), not of the flight
        np.testing.assert_allclose(ahead[-1], 0.5 * motion.segments[flight + 1].duration * body[9], atol=1e-9)
    np.testing.assert_allclose(ahead[0], ahead[1], atol=0.01)
