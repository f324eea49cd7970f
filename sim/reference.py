"""Reference generator (paper Sec. III-A): per-step references of the MPC horizon from a motion and the state.

- Body: constant height and velocities per segment, except around a flight, whose push, ballistic arc and landing
  follow from physics (sim/jumps.py); x, y and yaw integrated from the commanded velocities; zero
  roll, pitch and roll/pitch rates. Yaw starts at the measured yaw of each replan. x, y continue the commanded
  position integrated since the start, kept within ``max_lead`` of the measured position: the accumulated lag acts
  as integral action on the velocity (without it the trot settled 10 % slow), and the clip stops wind-up after a
  push or a fall-back.
- Swing legs: joint angles at the standing pose (q_default), also in a flight, which touches down at the standing
  height or, where its landing needs the stroke, up to its take-off height (sim/jump_check.py,
  absorbing_touchdowns): the plan then stretches the legs against this reference to meet the ground.
- Stance legs: the foothold of each coming stance phase from :func:`raibert_foothold`; a leg already in stance keeps
  its measured foothold. The reference is stored relative to the CoM reference of each step (p_f - p).
- GRF: paper eq. (4), m g over the number of stance legs.
- Stance torque map: M_j = J_j(q)^T R^T at the inverse kinematics q of each foothold reference under the body
  reference (warm-started from the last replan), which the OCP's stance torque limit uses (codegen/model.py,
  limb_constraints; the generated ``stance_torque_map`` is the same map).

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
from .jumps import jump_accelerations, jump_profile, lowest_offset
from .kinematics import IK_ITERATIONS, LegKinematics
from .legs import knee_branch_limits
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


def raibert_foothold(p_hip: Array, v_ref: Array, v_measured: Array, stance_time: float, height: float,
                     v_stance: Array | None = None) -> Array:
    """Raibert heuristic: hip position under the body at touchdown + v_ref T_stance / 2 + sqrt(h/g)(v - v_ref),
    in the horizontal plane (2,) -> (2,). The feedback term steps towards a velocity error to cancel it.
    ``v_stance``: the reference's mean velocity over the stance, where it changes (v_ref if None): the foot then
    lands under the hip's mid-stance position."""
    v_stance = v_ref if v_stance is None else v_stance
    return p_hip + 0.5 * stance_time * v_stance + math.sqrt(max(height, 0.0) / GRAVITY) * (v_measured - v_ref)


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
        self.lowest = lowest_offset(self.height0)  # the landing's lowest height offset (sim/jumps.py)
        self.kinematics = LegKinematics(self.robot)
        self.ik_limits = knee_branch_limits(self.robot)  # the joint limits, the knee on its standing side
        self._q_stance: Array | None = None  # (N+1, 4, 3) the last replan's stance joint angles
        self.q_map: Array | None = None  # (N+1, 4, 3) the angles of the last torque maps
        self._t_stance = 0.0

    def start_position(self, t0: float, x: Array) -> Array:
        """Commanded horizontal position at t0 (see the module docstring); call once per replan, in time order."""
        p_meas = np.asarray(x[3:5], dtype=float)
        if self._p_cmd is None or t0 < self._t_cmd:
            self._p_cmd, self._t_cmd = p_meas.copy(), t0
        steps = int(round((t0 - self._t_cmd) / self.dt))
        if steps > 0:  # the velocities of body(): the commands, and around a flight the jump's (sim/jumps.py)
            _, cmd, (_, _, vx, _) = self._profile(self._t_cmd, steps)
            v = np.stack([vx, cmd[:, 1], np.zeros(steps)], axis=1) @ rot_z(float(x[2])).T
            self._p_cmd = self._p_cmd + self.dt * v[:, 0:2].sum(axis=0)
        self._t_cmd = t0
        lead = self._p_cmd - p_meas
        n = float(np.linalg.norm(lead))
        if n > self.max_lead:
            lead *= self.max_lead / n
        self._p_cmd = p_meas + lead
        return self._p_cmd.copy()

    def _profile(self, t0: float, n: int) -> tuple[NDArray[np.int_], Array, tuple]:
        """(segment of each step, its commands (n, 4), :func:`jump_profile` at the n node times t0 + k dt)."""
        _, idx = self.motion.indices(t0, n, self.dt)
        cmd = self._commands[idx]
        return idx, cmd, jump_profile(self.motion, t0 + self.dt * np.arange(n), idx, cmd[:, 3], cmd[:, 0],
                                      self.lowest, self.dt)

    def body(self, t0: float, x: Array, horizon: tuple | None = None) -> Array:
        """(N+1, 12) body reference [theta, p, omega, v] of the nodes t0 + k dt (vectorised over the nodes);
        ``horizon``: :meth:`_profile` of those nodes, if the caller has it."""
        n = self.N + 1
        _, cmd, (dz, vz, vx, jumping) = horizon if horizon is not None else self._profile(t0, n)
        vy, wz = cmd[:, 1], cmd[:, 2]
        dz = self._integrated(dz, vz, jumping)
        yaw = float(x[2]) + self.dt * np.concatenate([[0.0], np.cumsum(wz[:-1])])
        c, s_ = np.cos(yaw), np.sin(yaw)
        v = np.stack([c * vx - s_ * vy, s_ * vx + c * vy], axis=1)
        out = np.zeros((n, 12))
        out[:, 2] = yaw
        out[:, 3:5] = self.start_position(t0, x) + self.dt * np.concatenate([[[0.0, 0.0]], np.cumsum(v[:-1], axis=0)])
        out[:, 5] = self.ground + self.height0 + dz
        out[:, 8] = wz
        out[:, 9:11] = v
        out[:, 11] = vz
        return out

    def _integrated(self, dz: Array, vz: Array, jumping: NDArray[np.bool_]) -> Array:
        """The height reference of each run of jump nodes integrated from its first node as the plan's explicit
        Euler model does (z_k+1 = z_k + dt vz_k). The exact profile, z of the continuous motion, ran ahead of what
        its own velocities give the model by a dt^2 / 2 per step, and the plans traded take-off speed for it."""
        dz = dz.copy()
        edges = np.diff(np.concatenate([[0], jumping.astype(int), [0]]))
        for a, b in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
            dz[a + 1:b] = dz[a] + self.dt * np.cumsum(vz[a:b - 1])
        return dz

    def __call__(self, t0: float, x: Array) -> tuple[NDArray[np.int_], Array]:
        """(contacts (N+1, 4), refs (N+1, NREF)) for the horizon starting at t0 from the measured state x (24,)."""
        x = np.asarray(x, dtype=float)
        c = self.motion.schedule(t0, self.N + 1, self.dt)
        refs = np.zeros((self.N + 1, NREF))
        horizon = self._profile(t0, self.N + 1)
        body = self.body(t0, x, horizon)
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
                    v_ref = body[k, 9:11]
                    if end <= self.N:  # v_ref T_stance / 2 as the reference's travel over the stance: a push that
                        # speeds up puts the foot under its mid-stance hip, not behind it
                        t_st, v_mean = (end - k) * self.dt, body[k:end, 9:11].mean(axis=0)
                    else:  # the stance's gait at its first step's middle, where the schedule samples it (at
                        # t0 + k dt, up to half a step before a touchdown, it read the flight's duration)
                        t_st, v_mean = self.motion.stance_time(t0 + (k + 0.5) * self.dt), v_ref
                    xy = raibert_foothold(hip, v_ref, v_meas if self.feedback else v_ref, t_st,
                                          body[k, 5] - self.ground, v_mean)
                    foot = np.array([xy[0], xy[1], self.ground + r])
                refs[k:end, cols] = foot - body[k:end, 3:6]
        # eq. (4), m g over the stance legs, plus in a jump the force its reference accelerates with (sim/jumps.py)
        n = np.maximum(c.sum(axis=1), 1)
        idx, cmd, at_t = horizon
        az, ax = jump_accelerations(self.motion, t0 + self.dt * np.arange(self.N + 1), idx, cmd[:, 3], cmd[:, 0],
                                    self.lowest, self.dt, at_t)
        yaw = body[:, 2]
        force = self.robot.mass * np.stack([np.cos(yaw) * ax, np.sin(yaw) * ax, GRAVITY + az], axis=1)
        for j in range(NLEG):
            refs[:, REF.grf.leg(j)] = c[:, j:j + 1] * force / n[:, None]
        refs[:, REF.torque_map.slice] = self.torque_maps(t0, body, refs[:, REF.foothold.slice].reshape(-1, NLEG, 3))
        return c, refs

    def torque_maps(self, t0: float, body: Array, footholds: Array) -> Array:
        """(N+1, 36) per node and leg M_j = J_j(q)^T R^T, column-major, at the joint angles q that put the foot at
        its foothold reference (relative to the CoM reference, world axes) under the body reference (zero roll and
        pitch). The angles are warm-started from the last call shifted to t0 (one Newton step: between replans a
        node's target moves by millimetres), from the standing pose the first time (IK_ITERATIONS steps), each step
        clipped to the joint limits with the knee on its standing side; J is the Jacobian before the last step. Swing legs get the map of their (nominal) foothold, which is not used."""
        yaw = body[:, 2]
        c, s_ = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        fx, fy = footholds[..., 0], footholds[..., 1]
        local = np.stack([c * fx + s_ * fy, -s_ * fx + c * fy, footholds[..., 2]], axis=-1)  # R^T, roll = pitch = 0
        q0, iterations = None, IK_ITERATIONS
        if self._q_stance is not None and t0 >= self._t_stance:
            shift = min(int(round((t0 - self._t_stance) / self.dt)), self.N)
            q0 = np.concatenate([self._q_stance[shift:], np.repeat(self._q_stance[-1:], shift, axis=0)])
            iterations = 1
        q, self.q_map, J = self.kinematics.inverse(local - self.robot.hip_positions, q0, iterations, self.ik_limits)
        self._q_stance, self._t_stance = q, t0  # J (N+1, 4, 3, 3) is at q_map, the angles before the last step
        Rz = np.zeros((len(yaw), 3, 3))
        Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c[:, 0], -s_[:, 0], s_[:, 0], c[:, 0], 1.0
        M = np.swapaxes(J, -1, -2) @ np.swapaxes(Rz, -1, -2)[:, None]  # J^T R^T
        return np.swapaxes(M, -1, -2).reshape(len(yaw), 36)  # column-major per leg

    def touchdown_target(self, j: int, t: float, x: Array, lead_time: float) -> Array:
        """Foothold (3,) of leg j for a touchdown ``lead_time`` after t, beyond the horizon: the Raibert foothold
        of its hip moved on by the commanded velocity, on the ground."""
        seg = self.motion.segment(t)
        v_ref = (rot_z(x[2]) @ np.array([seg.vx, seg.vy, 0.0]))[0:2]
        hip = x[3:5] + (rot_z(x[2]) @ self.nominal[j])[0:2] + v_ref * lead_time
        xy = raibert_foothold(hip, v_ref, x[9:11], self.motion.stance_time(t), x[5] - self.ground)
        return np.array([xy[0], xy[1], self.ground + self.robot.foot_radius])
