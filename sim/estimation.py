"""State estimates for the closed loop: MuJoCo's ground truth, or a Kalman filter on noisy sensors."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from .mujoco_robot import MujocoRobot
from .rotations import cross, euler_to_rotation, rotation_to_euler

ESTIMATORS = ("truth", "kf")


class GroundTruth:
    """The HKD body state from MuJoCo's free joint: CoM position and velocity, Euler angles, body angular rate."""

    def __init__(self, mj: MujocoRobot):
        self.mj = mj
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
        c = R @ self.mj.com_in_trunk
        om_b = d.qvel[b + 3:b + 6].copy()  # free-joint angular velocity is in the body frame
        v = d.qvel[b:b + 3] + R @ cross(om_b, self.mj.com_in_trunk)
        return np.concatenate([th, d.qpos[a:a + 3] + c, om_b, v]), euler_to_rotation(th)


class KalmanEstimator:
    """IMU + leg kinematics on noisy sensors (in the spirit of the paper's Kalman filter): orientation and body rate
    from a noisy IMU, position and velocity from a linear Kalman filter whose process model integrates the IMU
    acceleration and whose measurements are the stance feet (assumed fixed) seen through leg kinematics."""

    def __init__(self, mj: MujocoRobot, rng: np.random.Generator, dt: float):
        self.truth = GroundTruth(mj)
        self.rng, self.dt = rng, dt
        self.p = None
        self.v = None
        self.P = np.eye(6) * 1e-4
        self.feet: dict[int, np.ndarray] = {}

    def body(self, feet_measured: np.ndarray, contact: np.ndarray, accel_world: np.ndarray):
        xt, _ = self.truth.body()
        th = xt[0:3] + self.rng.normal(0, 0.002, 3)  # attitude estimate noise, rad
        om = xt[6:9] + self.rng.normal(0, 0.01, 3)  # gyro noise, rad/s
        if self.p is None:
            self.p, self.v = xt[3:6].copy(), xt[9:12].copy()
        a = accel_world + self.rng.normal(0, 0.05, 3)
        self.p = self.p + self.dt * self.v + 0.5 * self.dt ** 2 * a
        self.v = self.v + self.dt * a
        F = np.eye(6)
        F[0:3, 3:6] = self.dt * np.eye(3)
        self.P = F @ self.P @ F.T + np.diag([1e-7] * 3 + [1e-4] * 3)
        kin_noise = 0.003
        for j in range(4):
            if not contact[j]:
                self.feet.pop(j, None)
                continue
            rel = feet_measured[j] - xt[3:6] + self.rng.normal(0, kin_noise, 3)  # leg kinematics, noisy
            if j not in self.feet:
                self.feet[j] = self.p + rel
                continue
            H = np.hstack([np.eye(3), np.zeros((3, 3))])
            S = H @ self.P @ H.T + kin_noise ** 2 * np.eye(3)
            K = self.P @ H.T @ np.linalg.inv(S)
            innov = (self.feet[j] - rel) - self.p
            dz = K @ innov
            self.p, self.v = self.p + dz[0:3], self.v + dz[3:6]
            self.P = (np.eye(6) - K @ H) @ self.P
        x = np.concatenate([th, self.p, om, self.v])
        return x, euler_to_rotation(th)
