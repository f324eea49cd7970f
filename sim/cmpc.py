"""``cmpc``: the convex MPC baseline (Di Carlo et al., IROS 2018) behind the loop's
:class:`sim.controller.Controller` interface, so that it runs with the same gait composer, reference generator,
swing-leg controller and state estimate as HKD-MPC (``hkd sim --controller cmpc``).

Every ``dt`` (0.03 s) it solves the QP of :mod:`sim.cmpc_qp` over ``horizon`` steps, linearised about the
reference yaw and the reference footholds (the contact points of the reference generator's footholds). The stance
forces are the plan's GRFs of the step the time falls in (no feedback gain: the QP is re-solved instead), and the
leg controller turns them into torques, tau = -J^T R^T f. A swing leg's touchdown target is the reference
generator's foothold for its next stance (Raibert heuristic). A QP that fails (infeasible, iteration cap,
non-finite) reports its status and the previous plan stays in use.

The configuration is ``sim/cmpc.toml``, scaled to the robot like ``sim/controller.toml``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path

import mujoco
import numpy as np

from hkd.abi import GRAVITY, NLEG, REF

from .config import ConfigError, ControllerConfig, body_weight_factors, read_toml
from .mujoco_robot import FREE_JOINT, MujocoRobot
from .controller import Measurement, SolveReport
from .cmpc_qp import ConvexMPCQP, QPSettings
from .reference import ReferenceGenerator
from .rotations import euler_to_rotation

CMPC_FILE = Path(__file__).resolve().parent / "cmpc.toml"
MPC_KEYS = {"horizon", "dt", "Q", "alpha", "f_max", "kd_stance", "force_reference"}
OSQP_KEYS = {"eps_abs": float, "eps_rel": float, "max_iter": int, "polishing": bool, "adaptive_rho": bool,
             "warm_starting": bool}


@dataclass(frozen=True)
class CMPCConfig:
    horizon: int
    dt: float  # s per step and between solves
    Q: np.ndarray  # (12,) [theta, p, omega_world, v]
    alpha: float  # N^-2
    f_max: float  # per leg, in units of m g
    kd_stance: float  # N s/m, Cartesian damping of a stance foot (Cheetah-Software's Kd_stance)
    force_reference: bool  # alpha |f - f_ref|^2 with eq. (4)'s m g / n per stance leg, instead of alpha |f|^2
    osqp: dict

    def scaled_for(self, robot, base: ControllerConfig) -> "CMPCConfig":
        """The rule of controller.toml, with its reference robot: angles x 1, positions x lam^-2, body rates x lam,
        velocities x lam^-1, the force weight x mu^-2, the stance damping x mu lam^-0.5 (force per velocity, unit
        m sqrt(g / l)); f_max is already relative to the robot's weight."""
        mu, lam = base.size_ratios(robot)
        return replace(self, Q=self.Q * body_weight_factors(lam), alpha=self.alpha * mu ** -2,
                       kd_stance=self.kd_stance * mu / lam ** 0.5)


def load_cmpc_config(path: str | Path = CMPC_FILE) -> CMPCConfig:
    path = Path(path)
    data = read_toml(path)
    mpc, solver = data.get("mpc", {}), data.get("osqp", {})
    unknown = (set(data) - {"mpc", "osqp"}) | (set(mpc) - MPC_KEYS) | (set(solver) - set(OSQP_KEYS))
    if unknown:
        raise ConfigError(f"{path}: unknown field(s) {sorted(unknown)}")
    try:
        cfg = CMPCConfig(horizon=int(mpc["horizon"]), dt=float(mpc["dt"]), Q=np.array(mpc["Q"], dtype=float),
                         alpha=float(mpc["alpha"]), f_max=float(mpc["f_max"]), kd_stance=float(mpc["kd_stance"]),
                         force_reference=bool(mpc["force_reference"]),
                         osqp={k: OSQP_KEYS[k](v) for k, v in solver.items()})
    except KeyError as e:
        raise ConfigError(f"{path}: missing field mpc.{e.args[0]}") from None
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{path}: {e}") from None
    if cfg.Q.shape != (12,) or not np.all(np.isfinite(cfg.Q)) or np.any(cfg.Q < 0):
        raise ConfigError(f"{path}: mpc.Q: expected 12 finite numbers >= 0, got {mpc['Q']!r}")
    if not (cfg.horizon >= 1 and cfg.dt > 0 and cfg.alpha > 0 and cfg.f_max > 0 and cfg.kd_stance >= 0):
        raise ConfigError(f"{path}: mpc.horizon >= 1, dt > 0, alpha > 0, f_max > 0 and kd_stance >= 0 are required")
    return cfg


def lumped_leg_inertia(robot) -> np.ndarray:
    """(3, 3) the SRB inertia the QP uses, about the composite CoM at the standing pose, world = trunk axes: the
    trunk's own bodies with their inertia, every leg body as a point mass at its leg's abad joint.

    The composite inertia (robot.toml, the HKD model's) treats the legs as rigidly fixed to the trunk. Over
    planted, torque-controlled legs the trunk turns with much less: on A1 in MuJoCo a roll moment applied through
    the stance legs met 0.031 kg m^2 (the composite says 0.141), pitch 0.187 (0.361), yaw 0.385 (0.390). This
    model gives 0.038, 0.296, 0.316. With the composite roll inertia the 33 Hz QP overcorrected the roll of a
    standing A1 twofold each solve and it fell within 0.3 s."""
    mj = MujocoRobot(robot)
    m, d = mj.model, mj.data
    mj.set_pose(np.zeros(3), [0.0, 0.0, robot.standing_com_height], robot.q_default.reshape(12), forward=True)
    trunk = int(m.jnt_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, FREE_JOINT)])
    com = d.xpos[trunk] + d.xmat[trunk].reshape(3, 3) @ robot.com
    abad_body = {int(m.jnt_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, leg.joints[0])]): j
                 for j, leg in enumerate(robot.legs)}
    hips = d.xpos[trunk] + (d.xmat[trunk].reshape(3, 3) @ robot.hip_positions_trunk.T).T
    inertia = np.zeros((3, 3))
    for b in range(1, m.nbody):
        leg, up = None, b
        while up != trunk and m.body_weldid[up] != m.body_weldid[trunk] and up > 0:
            leg = abad_body.get(up, leg)
            up = int(m.body_parentid[up])
        if leg is None:  # a trunk body: its own inertia, moved to the CoM
            R = d.ximat[b].reshape(3, 3)
            inertia += R @ np.diag(m.body_inertia[b]) @ R.T + _point_inertia(m.body_mass[b], d.xipos[b] - com)
        else:
            inertia += _point_inertia(m.body_mass[b], hips[leg] - com)
    return inertia


def _point_inertia(mass: float, r: np.ndarray) -> np.ndarray:
    return mass * (float(r @ r) * np.eye(3) - np.outer(r, r))


def next_touchdowns(contacts: np.ndarray) -> np.ndarray:
    """(4,) for each leg the first node k >= 1 at which it is in stance after a swing at node k - 1 (or -1)."""
    out = np.full(NLEG, -1)
    for j in range(NLEG):
        hits = np.nonzero((contacts[:-1, j] == 0) & (contacts[1:, j] == 1))[0]
        if hits.size:
            out[j] = hits[0] + 1
    return out


class ConvexMPC:
    """The convex MPC of one robot in the loop (the Controller interface of sim/controller.py)."""

    def __init__(self, robot, cfg: ControllerConfig, reference: ReferenceGenerator,
                 settings: CMPCConfig | None = None):
        self.robot, self.reference = robot, reference
        self.st = (settings or load_cmpc_config()).scaled_for(robot, cfg)
        self.every = int(round(self.st.dt / reference.dt))  # reference nodes per QP step
        if self.every * reference.dt * self.st.horizon > reference.N * reference.dt + 1e-9 or \
                abs(self.every * reference.dt - self.st.dt) > 1e-9:
            raise ConfigError(f"cmpc: horizon {self.st.horizon} x {self.st.dt} s must be a multiple of the "
                              f"reference step {reference.dt} s and fit its horizon of {reference.N} steps")
        self.inertia = lumped_leg_inertia(robot)
        self.qp = ConvexMPCQP(robot.mass, self.inertia, QPSettings(
            horizon=self.st.horizon, dt=self.st.dt, Q=self.st.Q, alpha=self.st.alpha, mu=robot.mu,
            f_max=self.st.f_max * robot.mass * GRAVITY, osqp=self.st.osqp))
        self.period = self.st.dt  # the loop replans every period
        self.plan: dict | None = None
        self._candidate: dict | None = None
        self._feet = np.zeros((NLEG, 3))  # the last measured feet (for the stance damping)
        self.last_osqp_time = 0.0

    @property
    def has_plan(self) -> bool:
        return self.plan is not None

    def model_state(self, m: Measurement) -> np.ndarray:
        """The loop's state vector (24): the body estimate, stance feet and measured swing joints."""
        self._feet = m.feet
        y = np.concatenate([m.feet[j] if m.contact[j] else m.q[3 * j:3 * j + 3] for j in range(NLEG)])
        return np.concatenate([m.body, y])

    def _problem(self, x: np.ndarray, contacts: np.ndarray, refs: np.ndarray):
        """(s0, s_ref (H, 12), yaws (H,), levers (H, 4, 3), contacts (H, 4)) from the loop's horizon."""
        H, e = self.st.horizon, self.every
        R = euler_to_rotation(x[0:3])
        s0 = np.concatenate([x[0:6], R @ x[6:9], x[9:12]])  # the QP's angular velocity is in the world frame
        body = refs[:, REF.body.slice]
        s_ref = body[e:e * H + 1:e]  # s_1 .. s_H at t0 + k dt
        mid = np.arange(H) * e + e // 2  # each QP step takes the contact and footholds of its middle node
        # Lever arms from the CoM the robot will have: the reference's motion started at the measured position
        # (the reference generator stores footholds relative to its own CoM reference, which may lead by 10 cm).
        p_ref = body[:, 3:6]
        feet = refs[mid][:, REF.foothold.slice].reshape(H, NLEG, 3) + p_ref[mid, None, :]
        com = x[3:6] + p_ref[mid] - p_ref[0]
        contact_points = feet - np.array([0.0, 0.0, self.robot.foot_radius])
        levers = contact_points - com[:, None, :]
        return s0, s_ref, body[mid, 2], levers, contacts[mid], refs[mid][:, REF.grf.slice]

    def replan(self, t: float, x: np.ndarray, contacts: np.ndarray, refs: np.ndarray) -> SolveReport:
        wall = time.perf_counter()
        s0, s_ref, yaws, levers, c, f_ref = self._problem(np.asarray(x, dtype=float), contacts, refs)
        res = self.qp.solve(s0, s_ref, yaws, levers, c, f_ref if self.st.force_reference else None)
        wall = time.perf_counter() - wall
        self.last_osqp_time = res.solve_time  # OSQP's own update + solve, without the Python that builds the QP
        ok = res.status == "SUCCESS"
        if ok:
            p_ref = refs[:, REF.body.offset + 3:REF.body.offset + 6]  # footholds are stored relative to it
            footholds = refs[:, REF.foothold.slice].reshape(-1, NLEG, 3) + p_ref[:, None, :]
            self._candidate = dict(t0=t, forces=res.forces, contacts=contacts.copy(), footholds=footholds,
                                   touchdowns=next_touchdowns(contacts))
        return SolveReport(ok=ok, status=res.status, message=f"OSQP {res.status.lower()}", solve_time=wall,
                           iterations=res.iterations, cost=res.cost, max_violation=0.0)

    def publish(self) -> None:
        if self._candidate is not None:
            self.plan, self._candidate = self._candidate, None

    def stance_forces(self, t: float, body: np.ndarray) -> np.ndarray:
        """(12,) world GRFs: the plan's of the step t falls in, with Cheetah-Software's stance damping
        Kd (v_des - v_foot) in the foot's own frame, where v_des keeps the foot still in the world. For a planted
        foot that is the force -Kd (omega x r), r from the CoM to the foot: it damps the body's rotation between
        the 33 Hz solves. (Without it the A1 stand diverged in roll within 0.3 s: the composite SRB inertia
        overstates the roll inertia the trunk has over planted legs about fivefold.)"""
        k = int(min(max((t - self.plan["t0"]) / self.st.dt, 0), self.st.horizon - 1))
        omega_world = euler_to_rotation(body[0:3]) @ body[6:9]
        damping = -self.st.kd_stance * np.cross(omega_world, self._feet - body[3:6])  # (4, 3)
        forces = self.plan["forces"][k]
        loaded = forces.reshape(NLEG, 3)[:, 2:3] > 0  # the damping acts on the legs the plan puts on the ground
        return forces + (damping * loaded).reshape(-1)

    def swing_targets(self, t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The reference foothold of each leg's next touchdown in the horizon, else the Raibert foothold beyond."""
        plan, dt = self.plan, self.reference.dt
        targets, remaining = np.zeros((NLEG, 3)), np.zeros(NLEG)
        for j in range(NLEG):
            k = plan["touchdowns"][j]
            remaining[j] = plan["t0"] + (k if k >= 0 else self.reference.N) * dt - t
            if k >= 0 and remaining[j] > 0:
                targets[j] = plan["footholds"][k, j]
            else:
                remaining[j] = max(remaining[j], dt)
                targets[j] = self.reference.touchdown_target(j, t, x, remaining[j])
        return targets, remaining
