"""State estimates for the closed loop: MuJoCo's ground truth, or a Kalman filter on noisy sensors."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from hkd.model import CompiledModel

from .mujoco_robot import MujocoRobot
from .rotations import cross, euler_to_rotation, rotation_to_euler

# "kf": the Kalman filter on a noisy IMU and joint encoders, the leg kinematics computed here (with the generated
# function); "kf-encoders": the same sensors, the kinematics computed inside hkd_controller_step (the C step only)
ESTIMATORS = ("truth", "truth-com", "kf", "kf-encoders")
GROUND_TRUTHS = ("truth", "truth-com")  # MuJoCo's state, no filter: the trunk's CoM point, or the whole robot's CoM


class GroundTruth:
    """The HKD body state from MuJoCo's free joint: CoM position and velocity, Euler angles, body angular rate.

    The CoM is the point of the trunk where the whole robot's CoM is in the standing pose (robot.toml's
    body.com_in_trunk), or with ``whole_robot`` MuJoCo's whole-robot CoM as the legs move ("truth-com": the oracle of
    :func:`whole_body_com`, which computes that CoM from the joints for any estimate)."""

    def __init__(self, mj: MujocoRobot, whole_robot: bool = False):
        self.mj, self.whole_robot = mj, whole_robot
        free = int(np.nonzero(mj.model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)[0][0])
        self.root = int(mj.model.jnt_bodyid[free])  # the trunk: its subtree is the whole robot
        self.yaw = 0.0

    def body(self) -> tuple[np.ndarray, np.ndarray]:
        """(body state [theta, p, omega, v] (12,), world-from-body R (3, 3))."""
        d, a, b = self.mj.data, self.mj.free_qpos, self.mj.free_dof
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, d.qpos[a + 3:a + 7])
        R = R.reshape(3, 3)
        th = rotation_to_euler(R)
        th[2] = self.yaw + (th[2] - self.yaw + math.pi) % (2 * math.pi) - math.pi  # continuous yaw
        self.yaw = th[2]
        om_b = d.qvel[b + 3:b + 6].copy()  # free-joint angular velocity is in the body frame
        if self.whole_robot:  # after mj_step the derived quantities are the step's start: recompute them
            m = self.mj.model
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_comVel(m, d)
            mujoco.mj_subtreeVel(m, d)
            p, v = d.subtree_com[self.root].copy(), d.subtree_linvel[self.root].copy()
        else:
            p = d.qpos[a:a + 3] + R @ self.mj.com_in_trunk
            v = d.qvel[b:b + 3] + R @ cross(om_b, self.mj.com_in_trunk)
        return np.concatenate([th, p, om_b, v]), euler_to_rotation(th)


def whole_body_com(body: np.ndarray, R: np.ndarray, q: np.ndarray, dq: np.ndarray, com_offset) -> np.ndarray:
    """The body state (12) with its point moved from the trunk point (where the whole robot's CoM is when standing)
    to the whole robot's CoM, c(q) from the links' masses (``com_offset``, the generated function: q -> (c, dc/dq),
    body axes): p + R c, v + R (omega x c + c_q dq). What hkd_controller_step does with config.whole_body_com."""
    c, c_q = com_offset(q)
    c, c_q = np.asarray(c).ravel(), np.asarray(c_q).reshape(3, 12, order="F")
    moved = body.copy()
    moved[3:6] += R @ c
    moved[9:12] += R @ (cross(body[6:9], c) + c_q @ dq)
    return moved


def mujoco_foot_kinematics(mj: MujocoRobot, xt: np.ndarray, feet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The exact leg-kinematics measurement from MuJoCo's state, world axes: (foot-sphere centre - CoM (4, 3), the
    velocity of the sphere's lowest point - the CoM's (4, 3)), for the HKD body state xt and the world feet; what
    tests/test_estimation.py checks the generated foot_kinematics against."""
    m, d = mj.model, mj.data
    vel6, vel = np.zeros(6), np.zeros((4, 3))
    down = np.array([0.0, 0.0, -mj.robot.foot_radius])
    for j, b in enumerate(mj.foot_body):
        # the contact point's velocity (the sphere rolls: its centre moves while the contact point is still),
        # from the foot body's velocity at its CoM
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, int(b), vel6, 0)
        arm = d.xpos[b] - d.xipos[b] + down
        vel[j] = vel6[3:6] + np.cross(vel6[0:3], arm) - xt[9:12]
    return feet - xt[3:6], vel


# The simulated sensors' white noise: the IMU's attitude (rad), gyro (rad/s), accelerometer (m/s^2) and the joint
# encoders (rad, rad/s). The filter's own measurement noise of the leg kinematics is kin_pos (m) and kin_vel (m/s).
NOISE = {"attitude": 2e-3, "gyro": 0.01, "accel": 0.05, "encoder_q": 1e-3, "encoder_dq": 0.1,
         "kin_pos": 3e-3, "kin_vel": 0.05}
ACCEL_BIAS_MAX = 0.1  # m/s^2 per axis, the simulated sensor's bias
FOOT_STANCE_DRIFT = 1e-3  # m / sqrt(s): a stance foot's random walk
FOOT_SWING_DRIFT = 10.0  # m / sqrt(s): a swing foot is not tracked
BIAS_DRIFT = 1e-3  # m/s^2 / sqrt(s)
UNTRUSTED = 1e3  # noise scale of a measurement from a foot not (yet) trusted on the ground
TRUST_RAMP = 0.02  # s

# (attitude, body rate, q, dq) -> (foot - CoM (4, 3), contact-point velocity - CoM velocity (4, 3)), world axes
FootKinematics = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def generated_foot_kinematics(model: CompiledModel) -> FootKinematics:
    """The robot's generated ``foot_kinematics`` (the function hkd_controller_step calls with
    HKD_ESTIMATE_KF_ENCODERS), as the leg-kinematics sensor of the Python side."""
    f = model.fn["foot_kinematics"]

    def kinematics(theta, omega, q, dq):
        rel, vel = f(theta, omega, q, dq)
        return np.reshape(rel, (4, 3)), np.reshape(vel, (4, 3))
    return kinematics


@dataclass
class Sensors:
    """One tick of a robot's sensors, noisy: the IMU (attitude, gyro, accelerometer: world CoM acceleration with
    gravity removed, and the sensor's bias) and the joint encoders."""

    attitude: np.ndarray
    body_rate: np.ndarray
    accel: np.ndarray
    q: np.ndarray
    dq: np.ndarray


class KalmanEstimator:
    """A state estimator that holds through a bound: a linear Kalman filter on the CoM position and velocity, the four
    feet and the accelerometer bias, with stance-foot kinematics weighted by how sure the robot is that a foot is on the
    ground (in the spirit of the MIT Cheetah 3 estimator, Bledt et al. 2018).

    Sensors, all noisy: attitude (an IMU's AHRS, 2e-3 rad) and body rate (gyro, 0.01 rad/s); the CoM acceleration
    from the accelerometer (0.05 m/s^2 white, and a constant bias of up to 0.1 m/s^2 per axis drawn from the seed);
    the joint encoders (1e-3 rad, 0.1 rad/s), from which the leg kinematics give each foot's position and velocity
    relative to the CoM (the generated foot_kinematics, at the IMU's attitude and rate); foot contact from a foot force
    sensor. State s = [p, v, b, f_1 .. f_4] (21): CoM position and velocity (world), the accelerometer bias, the feet
    (world).

    - Process: p' = v, v' = a_measured - b, b and the feet constant. A foot on the ground moves by FOOT_STANCE_DRIFT;
      a swing foot is free (FOOT_SWING_DRIFT).
    - Measurements per leg: f_j - p = the kinematic foot position; for a stance foot, also -v = the kinematic foot
      velocity (the foot is still) and f_j,z = the ground. Their noise (kin_pos, kin_vel) grows as the trust in the
      contact falls: trust is 1 for a foot that the schedule and the force sensor both put on the ground for
      TRUST_RAMP s, and ramps from 0 over the first TRUST_RAMP s of a stance (touchdown impacts, slipping), so a foot
      that has just landed or is about to leave hardly moves the estimate.
    """

    def __init__(self, mj: MujocoRobot, rng: np.random.Generator, dt: float, kinematics: FootKinematics):
        self.mj, self.truth, self.rng, self.dt, self.kinematics = mj, GroundTruth(mj), rng, dt, kinematics
        self.bias = rng.uniform(-ACCEL_BIAS_MAX, ACCEL_BIAS_MAX, 3)  # the sensor's, unknown to the filter
        self.s: np.ndarray | None = None
        self.P = np.diag([1e-6] * 3 + [1e-4] * 3 + [ACCEL_BIAS_MAX ** 2] * 3 + [1e-4] * 12)
        self.in_contact_for = np.zeros(4)  # s since the foot was last both scheduled and sensed on the ground
        self.F = np.eye(21)
        self.F[0:3, 3:6] = dt * np.eye(3)
        self.F[3:6, 6:9] = -dt * np.eye(3)
        self.read: Sensors | None = None  # the last tick's sensors (the loop gives their encoders to the legs)
        self.rel = np.zeros((4, 3))  # the last tick's feet relative to the CoM (the loop places the feet so)

    def sense(self, q: np.ndarray, dq: np.ndarray, accel_world: np.ndarray) -> Sensors:
        """The noisy sensors of one tick, from the plant's joints and CoM acceleration; the first call also starts
        the filter at the true CoM position and velocity."""
        xt, _ = self.truth.body()
        th = xt[0:3] + self.rng.normal(0, NOISE["attitude"], 3)
        om = xt[6:9] + self.rng.normal(0, NOISE["gyro"], 3)
        q = q + self.rng.normal(0, NOISE["encoder_q"], q.shape)
        dq = dq + self.rng.normal(0, NOISE["encoder_dq"], dq.shape)
        if self.s is None:
            self.start(xt[3:6], xt[9:12], self.kinematics(th, om, q, dq)[0])
        accel = accel_world + self.bias + self.rng.normal(0, NOISE["accel"], 3)
        self.read = Sensors(th, om, accel, q, dq)
        return self.read

    def body(self, q: np.ndarray, dq: np.ndarray, contact: np.ndarray, accel_world: np.ndarray,
             touching: np.ndarray | None = None):
        return self.filter(*self.measure(q, dq, contact, accel_world, touching))

    def measure(self, q: np.ndarray, dq: np.ndarray, contact: np.ndarray, accel_world: np.ndarray,
                touching: np.ndarray | None = None) -> tuple:
        """The filter's inputs of one tick: (attitude, body rate, accelerometer, foot kinematics (rel, rel_vel) from
        the encoders, scheduled contact, sensed contact)."""
        r = self.sense(q, dq, accel_world)
        self.rel, rel_vel = self.kinematics(r.attitude, r.body_rate, r.q, r.dq)
        sensed = np.ones(4, bool) if touching is None else np.asarray(touching, bool)  # the foot force sensors
        return r.attitude, r.body_rate, r.accel, self.rel, rel_vel, np.asarray(contact, dtype=bool), sensed

    def start(self, p: np.ndarray, v: np.ndarray, rel: np.ndarray) -> None:
        self.s = np.concatenate([p, v, np.zeros(3), (p + rel).ravel()])

    def filter(self, th, om, accel, rel, rel_vel, contact, sensed) -> tuple[np.ndarray, np.ndarray]:
        """Predict and update with one tick's measurements: (body state (12,), R (3, 3))."""
        stance = contact & sensed
        self.in_contact_for = np.where(stance, self.in_contact_for + self.dt, 0.0)
        trust = np.clip(self.in_contact_for / TRUST_RAMP, 0.0, 1.0) * stance
        self._predict(accel, trust)
        self._update(rel, rel_vel, trust)
        x = np.concatenate([th, self.s[0:3], om, self.s[3:6]])
        return x, euler_to_rotation(th)

    def _predict(self, a_measured: np.ndarray, trust: np.ndarray) -> None:
        dt, s = self.dt, self.s
        a = a_measured - s[6:9]
        s[0:3] += dt * s[3:6] + 0.5 * dt * dt * a
        s[3:6] += dt * a
        q = np.zeros(21)
        q[0:3] = (0.5 * dt * dt * NOISE["accel"]) ** 2
        q[3:6] = (dt * NOISE["accel"]) ** 2
        q[6:9] = BIAS_DRIFT ** 2 * dt
        drift = np.where(trust > 0, FOOT_STANCE_DRIFT, FOOT_SWING_DRIFT)
        q[9:21] = np.repeat(drift ** 2 * dt, 3)
        self.P = self.F @ self.P @ self.F.T + np.diag(q)

    def _update(self, rel: np.ndarray, rel_vel: np.ndarray, trust: np.ndarray) -> None:
        rows, y, noise = [], [], []
        for j in range(4):
            scale = 1.0 + UNTRUSTED * (1.0 - trust[j])
            H = np.zeros((3, 21))
            H[:, 0:3], H[:, 9 + 3 * j:12 + 3 * j] = -np.eye(3), np.eye(3)  # f_j - p = rel
            rows.append(H)
            y.append(rel[j])
            noise += [NOISE["kin_pos"] * scale] * 3
            if trust[j] > 0:
                Hv = np.zeros((3, 21))
                Hv[:, 3:6] = -np.eye(3)  # the foot is still: -v = rel_vel
                rows.append(Hv)
                y.append(rel_vel[j])
                noise += [NOISE["kin_vel"] * scale] * 3
                Hz = np.zeros((1, 21))
                Hz[0, 11 + 3 * j] = 1.0  # the foot on the ground (foot-sphere centre at the foot radius)
                rows.append(Hz)
                y.append([self.mj.robot.foot_radius])
                noise.append(NOISE["kin_pos"] * scale)
        H, y = np.vstack(rows), np.concatenate(y)
        S = H @ self.P @ H.T + np.diag(np.square(noise))
        K = np.linalg.solve(S, H @ self.P).T
        self.s = self.s + K @ (y - H @ self.s)
        self.P = (np.eye(21) - K @ H) @ self.P
