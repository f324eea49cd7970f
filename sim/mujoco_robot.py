"""Thin MuJoCo wrapper for one robot: project-ordered joint addresses, foot bodies, pose setting."""

from __future__ import annotations

import mujoco
import numpy as np

from codegen.robot import RobotDescription

from .rotations import euler_to_rotation

FREE_JOINT = "floating_base"


class MujocoRobot:
    """MuJoCo model and data of ``robot.mjcf``, addressed in the project order (FR, FL, RR, RL x abad, hip, knee)."""

    def __init__(self, robot: RobotDescription, plant=None):
        """``plant``: a :class:`sim.plant.Plant` that changes the simulated robot (payload, friction, contact
        stiffness, terrain, ...); None loads the MJCF as it is."""
        from .plant import apply_to_model

        self.robot = robot
        self.model: mujoco.MjModel = mujoco.MjModel.from_xml_path(str(robot.mjcf))
        if plant is not None and not plant.is_nominal():
            self.model = self._plant_model(plant)
        if plant is not None:
            apply_to_model(self.model, plant)
        self.data: mujoco.MjData = mujoco.MjData(self.model)
        free = self._joint_id(FREE_JOINT)
        if self.model.jnt_type[free] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"{robot.mjcf}: joint {FREE_JOINT!r} is not a free joint")
        self.free_qpos: int = int(self.model.jnt_qposadr[free])  # 7 entries: xyz, quaternion w,x,y,z
        self.free_dof: int = int(self.model.jnt_dofadr[free])  # 6 entries
        ids = [self._joint_id(name) for leg in robot.legs for name in leg.joints]
        self.qpos_adr: np.ndarray = np.array([self.model.jnt_qposadr[i] for i in ids], dtype=int)  # (12,)
        self.dof_adr: np.ndarray = np.array([self.model.jnt_dofadr[i] for i in ids], dtype=int)  # (12,)
        self.foot_body: np.ndarray = np.array([self._body_id(leg.foot) for leg in robot.legs], dtype=int)  # (4,)
        self.com_in_trunk: np.ndarray = robot.com  # (3,)

    def _plant_model(self, plant) -> mujoco.MjModel:
        from .plant import apply_to_spec

        m = self.model
        free_body = int(m.jnt_bodyid[self._joint_id(FREE_JOINT)])
        welded = [b for b in range(m.nbody) if m.body_weldid[b] == m.body_weldid[free_body]]
        trunk = max(welded, key=lambda b: m.body_mass[b])  # A1: 'trunk', welded to the massless 'base'
        spec = mujoco.MjSpec.from_file(str(self.robot.mjcf))
        apply_to_spec(spec, plant, mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, trunk),
                      [name for leg in self.robot.legs for name in leg.joints])
        return spec.compile()

    def _joint_id(self, name: str) -> int:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if i < 0:
            raise KeyError(f"{self.robot.mjcf}: no joint named {name!r}")
        return int(i)

    def _body_id(self, name: str) -> int:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            raise KeyError(f"{self.robot.mjcf}: no body named {name!r}")
        return int(i)

    def set_pose(self, theta, p_com, q12, forward: bool = False) -> None:
        """Place the trunk so its CoM point is p_com (3,) with orientation R(theta) (3,), set joints q12 (12,).

        Runs mj_kinematics (or the full mj_forward if ``forward``); velocities are left untouched."""
        R = euler_to_rotation(np.asarray(theta, dtype=float))
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, R.reshape(-1))
        a = self.free_qpos
        self.data.qpos[a:a + 3] = np.asarray(p_com, dtype=float) - R @ self.com_in_trunk  # trunk origin
        self.data.qpos[a + 3:a + 7] = quat
        self.data.qpos[self.qpos_adr] = np.asarray(q12, dtype=float).reshape(12)
        if forward:
            mujoco.mj_forward(self.model, self.data)
        else:
            mujoco.mj_kinematics(self.model, self.data)

    def foot_positions(self) -> np.ndarray:
        """(4x3) world positions of the foot bodies (foot-sphere centres), legs FR, FL, RR, RL."""
        return self.data.xpos[self.foot_body].copy()

    def joint_positions(self) -> np.ndarray:
        """(12,) joint angles in the project order."""
        return self.data.qpos[self.qpos_adr].copy()
