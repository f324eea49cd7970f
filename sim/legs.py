"""Leg controller (paper Sec. III-B), run at 500 Hz between MPC updates.

- Stance: tau = -J^T R^T lambda for the controller's stance forces (with HKD-MPC, lambda* + K_lambda,B (x_B - x*_B),
  eq. 5). The minus sign: the leg pushes on the ground with -lambda. J is the foot Jacobian in body axes (generated
  ``leg_kinematics``). Joints with rotor inertia (robot.toml ``armature``) add armature x the joint acceleration
  that keeps the foot at rest while the body accelerates (:meth:`LegController.stance_acceleration`).
- Swing: a cubic Bezier from the liftoff point to the MPC's foot placement (the foothold the plan reaches at its
  touchdown; the Raibert foothold of the reference when the touchdown lies beyond the horizon), inverse kinematics
  to joint angles, joint PD. A foot that meets the ground early stays at that point until its stance begins.
  After a jump's take-off (all four legs lift at once) the foot moves in the body frame instead, from its lift-off
  pose to :func:`landing_pose` (:meth:`LegController.swing_path`).
- Torques are clipped to the robot's limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from codegen.robot import RobotDescription
from hkd.abi import GRAVITY
from hkd.model import CompiledModel

from .config import ControllerConfig
from .controller import Measurement
from .gaits import Motion
from .kinematics import IK_DAMPING, IK_MAX_STEP, damped_solve


def bezier_swing(p0: np.ndarray, p1: np.ndarray, s: float, height: float, duration: float):
    """Cubic Bezier foot path from p0 to p1 (3,), phase s in [0, 1]: (position, velocity).

    Horizontal: control points (p0, p0, p1, p1), so the foot leaves and arrives with zero horizontal speed.
    Vertical: two cubic halves rising ``height`` above the higher end point at s = 1/2 with zero vertical speed."""
    s = min(max(s, 0.0), 1.0)
    pos, vel = rest_to_rest(p0, p1, s, duration)  # Bezier (0, 0, 1, 1)
    top = max(p0[2], p1[2]) + height
    if s < 0.5:
        u = 2 * s
        z0, z1, du = p0[2], top, 2.0 / duration
    else:
        u = 2 * s - 1
        z0, z1, du = top, p1[2], 2.0 / duration
    pos[2] = z0 + (z1 - z0) * (3 * u * u - 2 * u ** 3)
    vel[2] = (z1 - z0) * (6 * u - 6 * u * u) * du
    return pos, vel


def rest_to_rest(p0: np.ndarray, p1: np.ndarray, s: float, duration: float):
    """(position, velocity) at phase s in [0, 1] of the cubic from p0 to p1 that starts and ends at rest."""
    s = min(max(s, 0.0), 1.0)
    b, db = 3 * s * s - 2 * s ** 3, (6 * s - 6 * s * s) / duration
    return p0 + (p1 - p0) * b, (p1 - p0) * db


# s: over a jump's last 40 ms its feet slow to rest in the world (touchdown_match); at the body's 2.2 m/s the lower
# legs struck the ground in one 2 ms tick at twice the landing's planned force
TOUCHDOWN_MATCH_TIME = 0.04


def touchdown_match(R: np.ndarray, body: np.ndarray, left: float) -> tuple[np.ndarray, np.ndarray]:
    """(offset, velocity) relative to the body (body axes, 3 each) that a jump's swing adds over its last
    TOUCHDOWN_MATCH_TIME T, so the foot comes to rest in the world as it touches down instead of striking the ground
    at the body's speed: e(u) = -v_m u (1 - u / T)^2, u the time ``left``, v_m = -R^T v_td the velocity relative to
    the body that cancels the body's ballistic velocity v_td at the touchdown. e and de/dt vanish at u = T, e at
    u = 0, where de/dt = v_m; the foot reaches at most 0.15 v_m T beyond the landing pose. Zero outside (0, T)."""
    if not 0.0 < left < TOUCHDOWN_MATCH_TIME:
        return np.zeros(3), np.zeros(3)
    v_match = -R.T @ (body[9:12] - np.array([0.0, 0.0, GRAVITY * left]))
    r = left / TOUCHDOWN_MATCH_TIME
    return -v_match * left * (1.0 - r) ** 2, v_match * (1.0 - r) * (1.0 - 3.0 * r)


def landing_pose(robot: RobotDescription, hip: np.ndarray, R: np.ndarray, body: np.ndarray, target: np.ndarray,
                 left: float, touchdown_offset: float = 0.0, trunk_above_com: float = 0.0) -> np.ndarray:
    """Foot at the touchdown target relative to its abad joint ``hip`` (body axes, 3) as the body will be at the
    touchdown, ``left`` s from now: moved on at its measured horizontal velocity, its CoM at the flight's touchdown
    height (``touchdown_offset`` above standing, sim/ballistics.py) over the ground under the target, the attitude
    as now."""
    ground = target[2] - robot.foot_radius
    land = np.array([body[3] + body[9] * left, body[4] + body[10] * left,
                     ground + robot.standing_com_height + touchdown_offset + trunk_above_com])
    return R.T @ (target - land) - hip


JDOT_STEP = 1e-3  # s: the time step of the second difference that gives Jdot qd
RATE_DAMPING = 0.01  # m/rad: damping of the foot-velocity-to-joint-rate solve (1 cm of foot motion per rad)
EARLY_LANDING_PHASE = 0.5  # a swing foot touching the ground after this fraction of its swing has landed early
# A jump's leg whose stance begins with its foot still in the air (a late touchdown) reaches down at REACH_SPEED
# until it senses the ground, for at most MAX_REACH, before it takes the plan's force: stance torques on a leg in the
# air drove the foot into the ground at 1.8-2.5 m/s
REACH_SPEED = 0.5  # m/s
MAX_REACH = 0.01  # s
REACH_TOLERANCE = 0.002  # m: a reaching foot this close above its touchdown target's height is down
KNEE_BRANCH_MARGIN = 0.1  # rad: the swing IK keeps the knee this far from straight, on its standing branch


def knee_branch_limits(robot: RobotDescription) -> tuple[np.ndarray, np.ndarray]:
    """(4, 3) joint limits of the swing IK: the robot's, with the knee kept on the side of the straight leg its
    standing angle is on. A stance leg pushed to full extension (the HKD model has no leg-length limit) can cross
    straight into the mirrored branch; where the robot's limits allow both (Solo12: +-pi) the IK would then follow
    the mirrored branch and swing the leg backwards, so it is clipped back onto the standing branch instead."""
    lower, upper = robot.q_lower.copy(), robot.q_upper.copy()
    for j, leg in enumerate(robot.legs):
        straight = leg.knee_straight
        if math.remainder(leg.q_default[2] - straight, 2 * math.pi) < 0:
            upper[j, 2] = min(upper[j, 2], straight - KNEE_BRANCH_MARGIN)
        else:
            lower[j, 2] = max(lower[j, 2], straight + KNEE_BRANCH_MARGIN)
    return lower, upper


@dataclass
class SwingState:
    t_lift: float = 0.0
    p_lift: np.ndarray = field(default_factory=lambda: np.zeros(3))
    q_des: np.ndarray = field(default_factory=lambda: np.zeros(3))
    target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    duration: float = 0.2
    landed: bool = False  # a jump's swing touched the ground before its scheduled touchdown: the joints hold
    q_hold: np.ndarray = field(default_factory=lambda: np.zeros(3))
    held: bool = False  # any other swing touched down early: the foot holds its world touchdown point
    p_hold: np.ndarray = field(default_factory=lambda: np.zeros(3))
    jump: bool = False  # began with all four legs lifting at once: a jump's take-off (swing_path)
    r_lift: np.ndarray = field(default_factory=lambda: np.zeros(3))  # foot relative to the abad joint, body axes
    touchdown_offset: float = 0.0  # a jump's: its flight's CoM height offset at the touchdown (landing_pose)
    reaching: bool = False  # a jump's leg scheduled in stance before its foot met the ground: it reaches down
    reach_time: float = 0.0  # s it has reached for
    p_reach: np.ndarray = field(default_factory=lambda: np.zeros(3))  # the foot when its stance began, world


class LegController:
    def __init__(self, robot: RobotDescription, model: CompiledModel, cfg: ControllerConfig,
                 motion: Motion | None = None):
        self.robot, self.model, self.cfg, self.motion = robot, model, cfg, motion  # motion: its flights' touchdowns
        self._com_offset, self.trunk_above_com = model.fn["com_offset"], 0.0
        self.hips = robot.hip_positions  # (4, 3) abad joints, body frame
        self.tau_max = robot.tau_max.reshape(12)
        self.swing = [SwingState() for _ in range(4)]
        self.was_stance = np.ones(4, dtype=bool)
        self._lk = model.fn["leg_kinematics"]
        self._q, self._p, self._J = np.zeros(12), np.zeros(12), np.zeros(36)
        self._kd_stance = np.tile(cfg.kd_stance_joint, 4)
        self.q_lower, self.q_upper = knee_branch_limits(robot)
        self.armature = np.array([leg.armature for leg in robot.legs], dtype=float)  # (4, 3) kg m^2

    def leg_kinematics(self, q12: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(foot relative to the abad joint, body axes (4, 3); J (4, 3, 3)), through the generated C."""
        self._q[:] = q12
        self._lk.fast((self._q,), (self._p, self._J))
        # J is 3 x 12 column-major: column 3j+i is d p_j / d q_ji
        return self._p.reshape(4, 3).copy(), self._J.reshape(4, 3, 3).transpose(0, 2, 1).copy()

    def stance_acceleration(self, q: np.ndarray, dq: np.ndarray, rel: np.ndarray, J: np.ndarray, lam: np.ndarray,
                            R: np.ndarray) -> np.ndarray:
        """(4, 3) joint accelerations that keep each foot at rest in the world while the body accelerates as the
        stance forces ``lam`` push it, a = sum(lam) / m - g (the trunk's rotation left out): J qdd = -R^T a - Jdot
        qd, with Jdot qd the second difference of the foot along qd. Damped as the swing's rate solve (near the
        straight leg J is singular)."""
        a = R.T @ (lam.reshape(4, 3).sum(axis=0) / self.robot.mass - np.array([0.0, 0.0, GRAVITY]))
        h = JDOT_STEP
        ahead, _ = self.leg_kinematics(q + h * dq)
        behind, _ = self.leg_kinematics(q - h * dq)
        jdot_qd = (ahead - 2.0 * rel + behind) / (h * h)  # (4, 3)
        return damped_solve(J, -a[None, :] - jdot_qd, RATE_DAMPING ** 2)

    def start_swing(self, j: int, t: float, foot_world: np.ndarray, q: np.ndarray, duration: float, jump: bool,
                    foot_rel: np.ndarray) -> None:
        sw = self.swing[j]
        sw.t_lift, sw.p_lift, sw.q_des, sw.duration = t, foot_world.copy(), q.copy(), max(duration, 0.02)
        sw.target = foot_world.copy()
        sw.landed = sw.held = False
        sw.jump, sw.r_lift = jump, foot_rel.copy()
        flight = self.motion.segments[self.motion.index(t)] if jump and self.motion is not None else None
        sw.touchdown_offset = flight.touchdown_offset if flight is not None and flight.gait == "flight" else 0.0

    def swing_path(self, j: int, t: float, R: np.ndarray, xb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Swing leg j's desired foot relative to its abad joint and its velocity relative to the body, body
        axes (angular motion neglected, except for a held or reaching foot, where it is exact).

        After a jump's take-off the foot moves in the body frame, at rest relative to the body at first, to the
        landing pose. A world-fixed start, as the Bezier's, held the feet on the ground while the body rose at the
        take-off speed: the legs stretched out and dragged it (A1 left the ground 18 ms after the schedule's take-off
        and 0.11 m/s slower). Moving with the body they come off at once, and arriving at the landing pose relative
        to the body they touch the ground when the CoM is where the flight's plan lands it, not higher up on
        stretched legs."""
        sw = self.swing[j]
        s = (t - sw.t_lift) / sw.duration
        if sw.jump and not sw.reaching:
            left = max(sw.t_lift + sw.duration - t, 0.0)
            r_land = landing_pose(self.robot, self.hips[j], R, xb, sw.target, left, sw.touchdown_offset,
                                  self.trunk_above_com)
            r, v = rest_to_rest(sw.r_lift, r_land, s, sw.duration)
            e, de = touchdown_match(R, xb, left)
            return r + e, v + de
        if sw.reaching:  # down from where the stance found it, at REACH_SPEED in the world
            p, v = sw.p_reach - np.array([0.0, 0.0, REACH_SPEED * sw.reach_time]), np.array([0.0, 0.0, -REACH_SPEED])
        elif sw.held:  # touched down early: at rest where it met the ground
            p, v = sw.p_hold, np.zeros(3)
        else:
            p, v = bezier_swing(sw.p_lift, sw.target, s, self.cfg.swing_height, sw.duration)
        r, v_rel = R.T @ (p - xb[3:6]), R.T @ (v - xb[9:12])
        if sw.held or sw.reaching:  # a foot moving in the world: relative to the body -omega x r more, exactly
            v_rel = v_rel - np.cross(xb[6:9], r)
        return r - self.hips[j], v_rel

    def torques(self, m: Measurement, lam: np.ndarray, targets: np.ndarray, swing_times: np.ndarray) -> np.ndarray:
        """Joint torques (12,) for the measurement ``m`` and its scheduled contact.

        lam: the controller's world GRFs (12,); targets: swing touchdown targets (4, 3); swing_times: (4,) swing
        duration of a leg that lifts off now. A flight segment's touchdown re-times the schedule (sim/touchdown.py).
        A leg that touches the ground in the second half of its swing -- an early landing -- waits for the schedule
        to switch it to stance: after a jump's take-off (and with no leg in stance) it holds its joint angles with
        the landing PD, so the body does not drop onto limp legs; in every other gait its foot holds the world point
        where it met the ground. (Holding the joints, or going on along the Bezier, dragged the foot forward over
        the ground: A1's bound touches down 18-28 ms early, and the scuffs braked it to 14 % under its command.)
        A jump's leg whose stance begins with its foot still in the air reaches down for up to MAX_REACH before it
        takes the plan's force (a late touchdown)."""
        t, R, xb, q, dq, feet, contact, touching = m.t, m.R, m.body, m.q, m.dq, m.feet, m.contact, m.touching
        rel, J = self.leg_kinematics(q)
        jump = not contact.any() and bool(self.was_stance.all())  # every leg lifts off now
        # in a jump's flight, the trunk point's height above the whole robot's CoM as the legs stand now: the clock
        # times the touchdown by the CoM, and the landing pose places the feet from the trunk point (the feet
        # hovered 5-7 mm above the ground at the touchdown without it)
        flying = jump or any(s.jump and not c for s, c in zip(self.swing, contact))
        self.trunk_above_com = (-float((R @ np.asarray(self._com_offset(q)[0]).ravel())[2])
                                if self.cfg.whole_body_com and flying else 0.0)
        # stance, all legs at once: tau = -J^T R^T lambda
        tau = -np.einsum("jab,ja->jb", J, lam.reshape(4, 3) @ R).reshape(12) - self._kd_stance * dq
        if self.armature.any():
            tau += (self.armature * self.stance_acceleration(q, dq, rel, J, lam, R)).reshape(12)
        swing, r_des, v_rel = [], {}, {}
        for j in range(4):
            sl = slice(3 * j, 3 * j + 3)
            if contact[j]:
                sw = self.swing[j]
                if not self.was_stance[j]:  # the stance begins: a jump's foot still in the air reaches down
                    sw.reaching = sw.jump and not sw.landed and touching is not None and not touching[j]
                    sw.reach_time, sw.p_reach = 0.0, feet[j].copy()
                self.was_stance[j] = True
                # it has arrived when it senses the ground or its foot is down at its target's height
                down = feet[j][2] <= sw.target[2] + REACH_TOLERANCE
                if sw.reaching and (touching[j] or down or sw.reach_time >= MAX_REACH):
                    sw.reaching = False
                if not sw.reaching:
                    continue
                sw.reach_time += self.cfg.leg_dt
                r_des[j], v_rel[j] = self.swing_path(j, t, R, xb)
                swing.append(j)
                continue
            if self.was_stance[j]:
                self.start_swing(j, t, feet[j], q[sl], swing_times[j], jump, rel[j])
                self.was_stance[j] = False
            sw = self.swing[j]
            early = touching is not None and touching[j] and (t - sw.t_lift) > EARLY_LANDING_PHASE * sw.duration
            if early and sw.jump and not contact.any() and not sw.landed:
                sw.landed, sw.q_hold = True, q[sl].copy()
            if early and not sw.jump and not sw.held:
                sw.held, sw.p_hold = True, feet[j].copy()
            if sw.landed:
                tau[sl] = self.cfg.kp_landing * (sw.q_hold - q[sl]) - self.cfg.kd_landing * dq[sl]
                continue
            sw.target = targets[j]
            r_des[j], v_rel[j] = self.swing_path(j, t, R, xb)
            swing.append(j)
        if not swing:
            return np.clip(tau, -self.tau_max, self.tau_max)
        # inverse kinematics of every swing leg at once, from the last solution (hip frame)
        q_des = q.copy()
        for j in swing:
            q_des[3 * j:3 * j + 3] = self.swing[j].q_des
        idx = np.array(swing)
        for _ in range(1):  # one Newton step per tick, warm-started: at 500 Hz the target moves < 1 mm per tick
            pk, Jk = self.leg_kinematics(q_des)
            err = np.stack([r_des[j] - pk[j] for j in swing])
            step = damped_solve(Jk[idx], err, IK_DAMPING)  # all swing legs in one batched solve
            # trust region: a target that jumps (a replan in flight) asked for steps of 1 rad in one tick
            step *= np.minimum(1.0, IK_MAX_STEP / np.maximum(np.abs(step).max(axis=1, keepdims=True), 1e-300))
            for i, j in enumerate(swing):
                q_des[3 * j:3 * j + 3] += step[i]
        # damped: an undamped solve near the straight leg kicked Solo12's knee across straight in one tick
        dq_all = damped_solve(J[idx], np.stack([v_rel[j] for j in swing]), RATE_DAMPING ** 2)
        for i, j in enumerate(swing):
            sl = slice(3 * j, 3 * j + 3)
            sw = self.swing[j]
            sw.q_des = np.clip(q_des[sl], self.q_lower[j], self.q_upper[j])
            # desired joint rates from the foot velocity relative to the body (angular motion neglected)
            tau[sl] = self.cfg.kp_joint * (sw.q_des - q[sl]) + self.cfg.kd_joint * (dq_all[i] - dq[sl])
        return np.clip(tau, -self.tau_max, self.tau_max)
