"""Reference generator (paper Sec. III-A): per-step references of the MPC horizon from a motion and the state.

- Body: constant height and velocities per segment; x, y and yaw integrated from the commanded velocities; zero
  roll, pitch and roll/pitch rates. Yaw starts at the measured yaw of each replan. x, y continue the commanded
  position integrated since the start, kept within ``max_lead`` of the measured position: the accumulated lag acts
  as integral action on the velocity (without it the trot settled 10 % slow), and the clip stops wind-up after a
  push or a fall-back.
- Swing legs: joint angles at the standing pose (q_default).
- Stance legs: the foothold of each coming stance phase from :func:`raibert_foothold`; a leg already in stance keeps
  its measured foothold. The reference is stored relative to the CoM reference of each step (p_f - p).
- GRF: paper eq. (4), m g over the number of stance legs.

Everything per robot comes from its description (mass, standing pose, foot radius); the cost is the same for all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from codegen.robot import RobotDescription
from hkd.abi import GRAVITY, NLEG, NREF, REF, X
from hkd.model import CompiledModel

from .gaits import Motion
from .rotations import rot_z

Array = NDArray[np.float64]


def nominal_footholds(model: CompiledModel) -> Array:
    """(4, 3) foot-sphere centres of the standing pose relative to the CoM, world-aligned at zero attitude.

    This is FW_j(0, 0, q_default_j) -- under the hip, displaced outwards by the abad link, at z = r - h_stand (the
    sphere touches flat ground) -- with the pattern shifted horizontally so that its centre lies under the CoM.
    With footholds centred on the CoM the equal GRFs of eq. (4) produce no moment; A1's hips sit 1.7 cm ahead of
    its CoM, and without the shift every stance phase pitches the body forward (-0.3 rad in a standing solve)."""
    feet = model.fn["foot_positions"](np.zeros(6), model.constants.q_default.ravel())[0].reshape(NLEG, 3)
    feet[:, 0:2] -= feet[:, 0:2].mean(axis=0)
    return feet


def raibert_foothold(p_hip: Array, v_ref: Array, v_measured: Array, stance_time: float, height: float) -> Array:
    """Raibert heuristic: hip position under the body at touchdown + v_ref T_stance / 2 + sqrt(h/g)(v - v_ref),
    in the horizontal plane (2,) -> (2,). The feedback term steps towards a velocity error to cancel it."""
    return p_hip + 0.5 * stance_time * v_ref + math.sqrt(max(height, 0.0) / GRAVITY) * (v_measured - v_ref)


@dataclass
class ReferenceGenerator:
    robot: RobotDescription
    motion: Motion
    model: CompiledModel
    N: int = 50
    dt: float = 0.01
    ground: float = 0.0
    feedback: bool = True  # Raibert velocity-feedback term
    max_lead: float = 0.1  # m, largest lead of the commanded position over the measured one
    nominal: Array = field(init=False)  # (4, 3) foot-sphere centres relative to the CoM at the standing pose

    def __post_init__(self) -> None:
        self.nominal = nominal_footholds(self.model)
        self.height0 = self.robot.standing_com_height
        self._p_cmd: Array | None = None
        self._t_cmd = 0.0
        self._commands = self.motion.commands()  # (segments, 4) vx, vy, yaw_rate, height_offset

    def start_position(self, t0: float, x: Array) -> Array:
        """Commanded horizontal position at t0 (see the module docstring); call once per replan, in time order."""
        p_meas = np.asarray(x[3:5], dtype=float)
        if self._p_cmd is None or t0 < self._t_cmd:
            self._p_cmd, self._t_cmd = p_meas.copy(), t0
        steps = int(round((t0 - self._t_cmd) / self.dt))
        for k in range(steps):
            seg = self.motion.segment(self._t_cmd + (k + 0.5) * self.dt)
            self._p_cmd = self._p_cmd + self.dt * (rot_z(float(x[2])) @ np.array([seg.vx, seg.vy, 0.0]))[0:2]
        self._t_cmd = t0
        lead = self._p_cmd - p_meas
        n = float(np.linalg.norm(lead))
        if n > self.max_lead:
            lead *= self.max_lead / n
        self._p_cmd = p_meas + lead
        return self._p_cmd.copy()

    def body(self, t0: float, x: Array) -> Array:
        """(N+1, 12) body reference [theta, p, omega, v] of the nodes t0 + k dt (vectorised over the nodes)."""
        n = self.N + 1
        _, idx = self.motion.indices(t0, n, self.dt)
        cmd = self._commands[idx]
        vx, vy, wz, dz = cmd[:, 0], cmd[:, 1], cmd[:, 2], cmd[:, 3]
        yaw = float(x[2]) + self.dt * np.concatenate([[0.0], np.cumsum(wz[:-1])])
        c, s_ = np.cos(yaw), np.sin(yaw)
        v = np.stack([c * vx - s_ * vy, s_ * vx + c * vy], axis=1)
        out = np.zeros((n, 12))
        out[:, 2] = yaw
        out[:, 3:5] = self.start_position(t0, x) + self.dt * np.concatenate([[[0.0, 0.0]], np.cumsum(v[:-1], axis=0)])
        out[:, 5] = self.ground + self.height0 + dz
        out[:, 8] = wz
        out[:, 9:11] = v
        return out

    def __call__(self, t0: float, x: Array) -> tuple[NDArray[np.int_], Array]:
        """(contacts (N+1, 4), refs (N+1, 48)) for the horizon starting at t0 from the measured state x (24,)."""
        x = np.asarray(x, dtype=float)
        c = self.motion.schedule(t0, self.N + 1, self.dt)
        refs = np.zeros((self.N + 1, NREF))
        body = self.body(t0, x)
        refs[:, REF.body.slice] = body
        refs[:, REF.joint.slice] = self.robot.q_default.reshape(-1)
        r = self.robot.foot_radius
        v_meas = x[9:11]
        for j in range(NLEG):
            cols = REF.foothold.leg(j)
            refs[:, cols] = self.nominal[j]  # swing nodes: unused (weighted by s = 0)
            # stance intervals [start, end) of leg j inside the horizon
            edges = np.diff(np.concatenate([[0], c[:, j], [0]]))
            for k, end in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
                if k == 0:  # the current stance (the state is built with the schedule's status at t0)
                    foot = x[X.feet.leg(j)]
                else:
                    yaw = body[k, 2]
                    hip = body[k, 3:5] + (rot_z(yaw) @ self.nominal[j])[0:2]
                    t_st = (end - k) * self.dt if end <= self.N else self.motion.stance_time(t0 + k * self.dt)
                    v_ref = body[k, 9:11]
                    xy = raibert_foothold(hip, v_ref, v_meas if self.feedback else v_ref, t_st,
                                          body[k, 5] - self.ground)
                    foot = np.array([xy[0], xy[1], self.ground + r])
                refs[k:end, cols] = foot - body[k:end, 3:6]
        n = np.maximum(c.sum(axis=1), 1)
        for j in range(NLEG):
            refs[:, REF.grf.leg(j).start + 2] = c[:, j] * self.robot.mass * GRAVITY / n  # eq. (4)
        return c, refs

    def touchdown_target(self, j: int, t: float, x: Array, lead_time: float) -> Array:
        """Foothold (3,) of leg j for a touchdown ``lead_time`` after t, beyond the horizon: the Raibert foothold
        of its hip moved on by the commanded velocity, on the ground."""
        seg = self.motion.segment(t)
        v_ref = (rot_z(x[2]) @ np.array([seg.vx, seg.vy, 0.0]))[0:2]
        hip = x[3:5] + (rot_z(x[2]) @ self.nominal[j])[0:2] + v_ref * lead_time
        xy = raibert_foothold(hip, v_ref, x[9:11], self.motion.stance_time(t), x[5] - self.ground)
        return np.array([xy[0], xy[1], self.ground + self.robot.foot_radius])
