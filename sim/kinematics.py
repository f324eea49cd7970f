"""Leg kinematics in numpy, vectorised over many poses at once: the reference generator's inverse kinematics.

The chain is the one of ``codegen/model.py`` (``leg_chain``: abad, hip, knee about their axes, offsets between
them), written for arrays of shape (..., 4, 3) so that the joint angles of every stance node of a horizon come from
a few batched Newton steps. tests/test_kinematics.py checks it against the generated ``leg_kinematics``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from codegen.robot import RobotDescription

Array = NDArray[np.float64]
IK_ITERATIONS = 6  # Newton steps from the standing pose: below 1e-9 m on every robot of robots/ (test)
IK_DAMPING = 1e-6  # damped least squares near the straight leg, m^2
IK_MAX_STEP = 0.3  # rad: the largest change of a joint angle per Newton step (a trust region)


def damped_solve(J: Array, r: Array, damping: float) -> Array:
    """x = (J^T J + damping I)^-1 J^T r for a batch of 3x3 J (..., 3, 3) and r (..., 3): damped least squares, as
    hkd_damped_solve in C (near the straight leg J is singular and an undamped solve asks for huge joint steps)."""
    JT = np.swapaxes(J, -1, -2)
    return np.linalg.solve(JT @ J + damping * np.eye(3), JT @ r[..., None])[..., 0]


def _cross_matrices(axes: Array) -> Array:
    """[a]x of each axis (..., 3) -> (..., 3, 3)."""
    K = np.zeros(axes.shape + (3,))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -axes[..., 2], axes[..., 1], -axes[..., 0]
    return K - np.swapaxes(K, -1, -2)


def _cross(a: Array, b: Array) -> Array:
    """a x b over the last axis (np.cross moves axes and is several times slower on small arrays)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


@dataclass
class LegKinematics:
    robot: RobotDescription
    axes: Array = field(init=False)  # (3, 4, 3): abad, hip, knee axis of each leg
    offsets: Array = field(init=False)  # (3, 4, 3): abad -> hip, hip -> knee, knee -> foot

    def __post_init__(self) -> None:
        legs = self.robot.legs
        self.axes = np.array([[leg.abad_axis for leg in legs], [leg.hip_axis for leg in legs],
                              [leg.knee_axis for leg in legs]], dtype=float)
        self.axes /= np.linalg.norm(self.axes, axis=2, keepdims=True)
        self.offsets = np.array([[leg.thigh_offset for leg in legs], [leg.knee_offset for leg in legs],
                                 [leg.foot_offset for leg in legs]], dtype=float)
        self._K = _cross_matrices(self.axes)  # (3, 4, 3, 3); Rodrigues: R = I + sin K + (1 - cos) K^2
        self._K2 = self._K @ self._K

    def chain(self, q: Array) -> tuple[Array, Array]:
        """Foot-sphere centres relative to the abad joints, body axes (..., 4, 3), and the Jacobians (..., 4, 3, 3)
        (column i: d foot / d q_i), for joint angles q (..., 4, 3)."""
        s, c = np.sin(q)[..., None, None], 1.0 - np.cos(q)[..., None, None]
        R = np.eye(3) + s[..., 0, :, :] * self._K[0] + c[..., 0, :, :] * self._K2[0]
        joints, world_axes, foot = [], [], np.zeros(q.shape)
        for i in range(3):
            if i:
                R = R @ (np.eye(3) + s[..., i, :, :] * self._K[i] + c[..., i, :, :] * self._K2[i])
            joints.append(foot)
            world_axes.append(R @ self.axes[i][..., None])
            foot = foot + (R @ self.offsets[i][..., None])[..., 0]
        # joint i sits where the offsets before it end; a revolute joint moves the foot by axis x (foot - joint)
        J = np.stack([_cross(world_axes[i][..., 0], foot - joints[i]) for i in range(3)], axis=-1)
        return foot, J

    def link_centres(self, q: Array) -> Array:
        """The CoM of what each joint moves (robot.toml's link_coms) relative to the abad joint, body axes
        (..., 4, 3, 3: leg, joint, xyz), for joint angles q (..., 4, 3)."""
        legs = self.robot.legs
        if legs[0].link_coms is None:
            raise ValueError(f"{self.robot.path}: the legs have no link_masses / link_coms (re-import the URDF)")
        coms = np.array([leg.link_coms for leg in legs], dtype=float)  # (4, 3, 3)
        s, c = np.sin(q)[..., None, None], 1.0 - np.cos(q)[..., None, None]
        R, joint, out = np.eye(3), np.zeros(q.shape), []
        for i in range(3):
            R = R @ (np.eye(3) + s[..., i, :, :] * self._K[i] + c[..., i, :, :] * self._K2[i])
            out.append(joint + (R @ coms[:, i, :, None])[..., 0])
            joint = joint + (R @ self.offsets[i][..., None])[..., 0]
        return np.stack(out, axis=-2)

    def com_offset(self, q: Array) -> Array:
        """The whole robot's CoM minus the HKD body point (where that CoM is in the standing pose), body axes
        (..., 3), for joint angles q (..., 4, 3): what the legs move it by."""
        masses = np.array([leg.link_masses for leg in self.robot.legs], dtype=float)[..., None]  # (4, 3, 1)
        q0 = np.array([leg.q_default for leg in self.robot.legs], dtype=float)
        moved = self.link_centres(q) - self.link_centres(q0)
        return (masses * moved).sum(axis=(-3, -2)) / self.robot.mass

    def inverse(self, target: Array, q0: Array | None = None, iterations: int = IK_ITERATIONS,
                limits: tuple[Array, Array] | None = None) -> tuple[Array, Array, Array]:
        """Joint angles (..., 4, 3) that put each foot at ``target`` (..., 4, 3; relative to its abad joint, body
        axes), by damped Newton steps from q0 (default: the standing pose, which keeps the standing knee branch),
        the angles before the last step and the Jacobians (..., 4, 3, 3) there (one chain evaluation per step).
        Each step is scaled to at most IK_MAX_STEP per joint and clipped to ``limits`` ((lower, upper), (4, 3)).
        Without them a target out of reach, warm-started step after step, walked the angles off by tens of radians
        or bounced between the limits, chaotically (rounding decided where)."""
        q = np.broadcast_to(self.robot.q_default, target.shape).copy() if q0 is None else np.array(q0, dtype=float)
        q_before, J = q.copy(), np.zeros(target.shape + (3,))
        for _ in range(iterations):
            foot, J = self.chain(q)
            q_before = q.copy()
            step = damped_solve(J, target - foot, IK_DAMPING)
            largest = np.max(np.abs(step), axis=-1, keepdims=True)
            q += step * np.minimum(1.0, IK_MAX_STEP / np.maximum(largest, 1e-300))
            if limits is not None:
                np.clip(q, limits[0], limits[1], out=q)
        return q, q_before, J
