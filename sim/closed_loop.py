"""The closed loop of paper Fig. 3 in MuJoCo: gait composer -> reference generator -> HKD-MPC (HS-DDP, 100 Hz) ->
leg controller (500 Hz) -> MuJoCo (1 kHz), with the state estimate fed back.

:func:`run` simulates one motion on one robot and returns a :class:`Run` with the logs and the metrics; the CLI
(``hkd sim``) writes them out with plots and an optional video.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from codegen.compiled import CompiledModel
from codegen.robot import load_robot

from .config import ControllerConfig, load_config
from .gaits import Motion, load_motion
from .legs import LegController
from .mpc import MPC, Plan
from .mujoco_robot import MujocoRobot, euler_to_rotation
from .reference import ReferenceGenerator, raibert_foothold, rot_z


def cross(a, b) -> np.ndarray:
    """3-vector cross product (np.cross costs ~20 us per call here)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def rotation_to_euler(R: np.ndarray) -> np.ndarray:
    """Inverse of R = Rz(yaw) Ry(pitch) Rx(roll): (roll, pitch, yaw)."""
    return np.array([math.atan2(R[2, 1], R[2, 2]), -math.asin(max(-1.0, min(1.0, R[2, 0]))),
                     math.atan2(R[1, 0], R[0, 0])])


@dataclass
class Push:
    """An external force on the trunk CoM, world frame: ``force`` (3,) N for ``duration`` s from ``t``."""

    t: float
    force: tuple[float, float, float]
    duration: float = 0.1


@dataclass
class SimOptions:
    robot: str = "a1"
    motion: str | Motion = "stand"
    duration: float | None = None  # s; default: the motion's length
    simulate_latency: bool = False  # apply each plan only after its measured solve time
    estimator: str = "truth"  # "truth" (MuJoCo state) or "kf" (IMU + leg kinematics on noisy sensors)
    use_ddp_gain: bool | None = None  # override the config's stance feedback switch
    use_feedback_warm_start: bool = True
    reuse_multipliers: bool = True
    push: Push | None = None
    seed: int = 0
    swing_state: str = "plan"  # MPC state of swing legs: "plan" (the previous plan's joints) or "measured"
    config: ControllerConfig | None = None
    frame_callback: object = None  # called as f(t, mjModel, mjData) at 30 Hz (video, viewer)
    progress: object = None  # called as f(dt_sim) after every MPC period


@dataclass
class Run:
    robot: str
    motion: str
    t: np.ndarray  # (T,) leg-controller ticks
    x: np.ndarray  # (T, 12) measured body state
    ref: np.ndarray  # (T, 12) body reference of the active horizon's first node
    contact_plan: np.ndarray  # (T, 4) scheduled contact
    contact_actual: np.ndarray  # (T, 4) MuJoCo foot contact
    grf: np.ndarray  # (T, 4) normal contact force per foot, N
    tau: np.ndarray  # (T, 12)
    solve_t: np.ndarray  # (M,) replan times
    solve_ms: np.ndarray  # (M,)
    status: list  # (M,) status names
    iterations: np.ndarray
    solve_cost: np.ndarray  # (M,) plan cost J of each replan
    solve_violation: np.ndarray  # (M,) max touchdown violation of each replan, m
    fell_at: float | None
    body_contact: bool
    slip: float
    wall_time: float
    leg_scuff_ticks: int  # leg-controller ticks with a leg link other than a foot touching the floor
    metrics: dict = field(default_factory=dict)


class GroundTruth:
    """The HKD body state from MuJoCo's free joint: CoM position and velocity, Euler angles, body angular rate."""

    def __init__(self, mj: MujocoRobot):
        self.mj = mj
        self.yaw = 0.0

    def body(self) -> tuple[np.ndarray, np.ndarray]:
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


def _foot_contacts(mj: MujocoRobot, floor_geom: int, trunk: int) -> tuple[np.ndarray, np.ndarray, bool, bool]:
    """(contact flags (4,), normal forces (4,), trunk touches the floor, another leg link touches the floor)."""
    m, d = mj.model, mj.data
    flags, fn = np.zeros(4, dtype=int), np.zeros(4)
    body_contact = leg_contact = False
    for i in range(d.ncon):
        con = d.contact[i]
        g = con.geom2 if con.geom1 == floor_geom else con.geom1 if con.geom2 == floor_geom else -1
        if g < 0:
            continue
        b = m.geom_bodyid[g]
        hit = np.nonzero(mj.foot_body == b)[0]
        if hit.size:
            flags[hit[0]] = 1
            # normal force: the first constraint row of the contact (elliptic cone); mj_contactForce costs 30 us
            fn[hit[0]] += d.efc_force[con.efc_address] if con.efc_address >= 0 else 0.0
        elif b == trunk:
            body_contact = True
        else:
            leg_contact = True
    return flags, fn, body_contact, leg_contact


def run(opts: SimOptions) -> Run:
    cfg = opts.config or load_config()
    robot = load_robot(opts.robot)
    motion = opts.motion if isinstance(opts.motion, Motion) else load_motion(opts.motion)
    duration = opts.duration if opts.duration is not None else motion.duration
    model = CompiledModel(opts.robot)
    mj = MujocoRobot(robot)
    mj.model.opt.timestep = cfg.physics_dt
    # MuJoCo's default soft friction (pyramidal cone, impratio 1) lets a stance foot creep at a few cm/s under
    # tangential loads far inside the friction cone (Mini Cheetah standing: 4 cm in 0.8 s at |f_t| / f_n = 0.11).
    # The elliptic cone with impratio 10 is MuJoCo's recommended setting against such creep.
    mj.model.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    mj.model.opt.impratio = 10.0
    rng = np.random.default_rng(opts.seed)
    floor = mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    motor = np.array([mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{n}_motor")
                      for leg in robot.legs for n in leg.joints])
    trunk = int(mj.model.jnt_bodyid[mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_JOINT, "floating_base")])

    gen = ReferenceGenerator(robot, motion, N=cfg.N, dt=cfg.dt)
    mpc = MPC(opts.robot, **cfg.mpc_settings())
    mpc.set_switches(opts.use_feedback_warm_start, opts.reuse_multipliers)
    legs = LegController(robot, model, cfg)
    if opts.use_ddp_gain is not None:
        legs.use_ddp_gain = opts.use_ddp_gain

    # start standing at the nominal pose, feet on the ground
    mj.set_pose(np.zeros(3), [0.0, 0.0, robot.standing_com_height], robot.q_default.reshape(12), forward=True)
    mujoco.mj_forward(mj.model, mj.data)
    truth = GroundTruth(mj)
    truth_now = truth.body()  # (body state (12), R)
    est = KalmanEstimator(mj, rng, cfg.leg_dt) if opts.estimator == "kf" else None
    if opts.estimator not in ("truth", "kf"):
        raise ValueError(f"estimator must be 'truth' or 'kf', got {opts.estimator!r}")

    n_leg = int(round(cfg.leg_dt / cfg.physics_dt))
    n_mpc = int(round(cfg.dt / cfg.leg_dt))
    ticks = int(round(duration / cfg.leg_dt))
    logs = {k: [] for k in ("t", "x", "ref", "cp", "ca", "grf", "tau")}
    solve_t, solve_ms, status, iters, costs, viols = [], [], [], [], [], []
    plan: Plan | None = None
    td, td_for = None, None
    pending: tuple[float, Plan] | None = None
    fell_at, body_contact, slip, leg_scuffs = None, False, 0.0, 0
    vel6 = np.zeros(6)
    last_frame = -1.0
    prev_v = np.zeros(3)
    wall0 = time.perf_counter()
    tau = np.zeros(12)
    ref_body = np.zeros(12)

    def measured_state(contact, t):
        feet = mj.foot_positions()
        if est is None:
            xb, R = truth_now  # the state after the last physics step: measured once per tick
        else:
            xb, R = est.body(feet, contact, acc_world)
        q = mj.joint_positions()
        y = np.concatenate([feet[j] if contact[j] else q[3 * j:3 * j + 3] for j in range(4)])
        if plan is not None and opts.swing_state == "plan":
            # A swing leg's y in the HKD model is the MPC's own foothold-planning state: the real leg follows the
            # Bezier of the leg controller (lifted by swing_height), not the planned joint path. Feeding the
            # lifted leg back makes every replan lower the body to reach the ground by touchdown.
            k = int(min(max(round((t - plan.t0) / plan.dt), 0), plan.X.shape[0] - 1))
            for j in range(4):
                if not contact[j] and not plan.contacts[k, j]:
                    y[3 * j:3 * j + 3] = plan.X[k, 12 + 3 * j:15 + 3 * j]
        return xb, R, feet, q, np.concatenate([xb, y])

    acc_world = np.array([0.0, 0.0, 0.0])
    touching = np.ones(4, dtype=int)
    for tick in range(ticks):
        t = tick * cfg.leg_dt
        contact = motion.contact(t + 1e-9)
        xb, R, feet, q, x = measured_state(contact, t)
        if tick % n_mpc == 0:
            c, refs = gen(t, x)
            if plan is None:
                info = mpc.init(x, t, c, refs, cfg.w, cfg.w_terminal)
            else:
                info = mpc.replan(x, t, c, refs, cfg.w, cfg.w_terminal)
            solve_t.append(t)
            solve_ms.append(info.solve_time * 1e3)
            status.append(info.status_name)
            iters.append(info.iterations)
            costs.append(info.cost)
            viols.append(info.max_violation)
            ref_body = refs[0, :12]
            new_plan = mpc.plan() if info.ok else None
            if new_plan is not None:
                if plan is None or not opts.simulate_latency:
                    plan = new_plan
                else:
                    pending = (t + info.solve_time, new_plan)
            if plan is None:
                raise RuntimeError(f"first MPC solve failed: {info.status_name} ({info.message})")
            if opts.progress:
                opts.progress(cfg.dt)
        if pending is not None and t >= pending[0]:
            plan, pending = pending[1], None
        if plan is not td_for:
            td, td_for = _next_touchdowns(plan), plan
        node = int(min(max((t - plan.t0) / plan.dt, 0), plan.U.shape[0] - 1))
        targets, swing_times = _swing_targets(plan, td, node, motion, gen, robot, t, x)
        dq = mj.data.qvel[mj.dof_adr]
        tau = legs.torques(t, R, xb, q, dq, feet, contact, plan, node, targets, swing_times, touching)
        mj.data.ctrl[motor] = tau
        for _ in range(n_leg):
            if opts.push:  # applied at the trunk body's CoM (xfrc_applied acts there)
                active = opts.push.t <= mj.data.time < opts.push.t + opts.push.duration
                mj.data.xfrc_applied[trunk, 0:3] = opts.push.force if active else 0.0
            mujoco.mj_step(mj.model, mj.data)
            if opts.frame_callback and mj.data.time - last_frame >= 1 / 30 - 1e-9:
                last_frame = mj.data.time
                opts.frame_callback(mj.data.time, mj.model, mj.data)
        flags, fn, bc, lc = _foot_contacts(mj, floor, trunk)
        touching = flags
        leg_scuffs += int(lc)
        truth_now = truth.body()
        xb_now = truth_now[0]
        acc_world = (xb_now[9:12] - prev_v) / cfg.leg_dt
        prev_v = xb_now[9:12]
        body_contact |= bc
        for j in range(4):  # slip: tangential speed of the foot's material point at the contact, integrated
            if contact[j] and flags[j]:
                b = int(mj.foot_body[j])
                mujoco.mj_objectVelocity(mj.model, mj.data, mujoco.mjtObj.mjOBJ_BODY, b, vel6, 0)  # at the body CoM
                arm = mj.data.xpos[b] - mj.data.xipos[b] - (0.0, 0.0, robot.foot_radius)  # CoM -> contact point
                v_contact = vel6[3:6] + cross(vel6[0:3], arm)  # material point at the contact: rolling is not slip
                slip += float(np.linalg.norm(v_contact[:2])) * cfg.leg_dt
        logs["t"].append(t)
        logs["x"].append(xb_now)
        logs["ref"].append(ref_body)
        logs["cp"].append(contact)
        logs["ca"].append(flags)
        logs["grf"].append(fn)
        logs["tau"].append(tau)
        if fell_at is None and (xb_now[5] < 0.4 * robot.standing_com_height or abs(xb_now[0]) > 1.2
                                or abs(xb_now[1]) > 1.2 or bc):
            fell_at = t
            break
    wall = time.perf_counter() - wall0
    out = Run(robot=opts.robot, motion=motion.name, t=np.array(logs["t"]), x=np.array(logs["x"]),
              ref=np.array(logs["ref"]), contact_plan=np.array(logs["cp"]), contact_actual=np.array(logs["ca"]),
              grf=np.array(logs["grf"]), tau=np.array(logs["tau"]), solve_t=np.array(solve_t),
              solve_ms=np.array(solve_ms), status=status, iterations=np.array(iters), fell_at=fell_at,
              solve_cost=np.array(costs), solve_violation=np.array(viols),
              body_contact=body_contact, slip=slip, wall_time=wall, leg_scuff_ticks=leg_scuffs)
    out.metrics = metrics(out, motion)
    return out


def _next_touchdowns(plan: Plan) -> np.ndarray:
    """(N, 4): for each step k and leg j, the first step >= k at whose end leg j touches down, or -1."""
    N = plan.U.shape[0]
    c = plan.contacts
    out = np.full((N, 4), -1, dtype=int)
    for j in range(4):
        nxt = -1
        for k in range(N - 1, -1, -1):
            if c[k, j] == 0 and c[k + 1, j] == 1:
                nxt = k
            out[k, j] = nxt
    return out


def _swing_targets(plan: Plan, td: np.ndarray, node: int, motion: Motion, gen: ReferenceGenerator, robot, t: float,
                   x):
    """Touchdown targets (4, 3) and the time left until touchdown (4,) for every leg: the plan's foothold (its
    post-reset state) at the leg's next touchdown inside the horizon; beyond the horizon, the Raibert foothold of
    the hip at the end of the horizon. ``td``: :func:`_next_touchdowns` of the plan."""
    N = plan.U.shape[0]
    targets, remaining = np.zeros((4, 3)), np.zeros(4)
    for j in range(4):
        k_td = td[node, j]
        if k_td >= 0:
            targets[j] = plan.X[k_td + 1, 12 + 3 * j:15 + 3 * j]
            remaining[j] = plan.t0 + (k_td + 1) * plan.dt - t
            continue
        remaining[j] = (N - node) * plan.dt
        seg = motion.segment(t)
        v_ref = (rot_z(x[2]) @ np.array([seg.vx, seg.vy, 0.0]))[0:2]
        hip = x[3:5] + (rot_z(x[2]) @ gen.nominal[j])[0:2] + v_ref * remaining[j]
        xy = raibert_foothold(hip, v_ref, x[9:11], motion.stance_time(t), x[5] - gen.ground)
        targets[j] = [xy[0], xy[1], gen.ground + robot.foot_radius]
    return targets, remaining


def flights(r: Run, min_duration: float = 0.05) -> list[dict]:
    """Every interval with all four feet off the ground (MuJoCo contacts) for at least ``min_duration``: take-off
    and landing time, flight time, CoM displacement over the flight, peak CoM height, and the landing impact (peak
    total normal GRF within 0.1 s of touchdown)."""
    air = r.contact_actual.sum(axis=1) == 0
    out, k, n = [], 0, len(r.t)
    dt = float(r.t[1] - r.t[0]) if n > 1 else 0.0
    while k < n:
        if not air[k]:
            k += 1
            continue
        e = k
        while e < n and air[e]:
            e += 1
        if (e - k) * dt >= min_duration and e < n:
            after = slice(e, min(n, e + int(round(0.1 / dt)) + 1))
            out.append({"takeoff_t": float(r.t[k]), "landing_t": float(r.t[e]), "flight_time": (e - k) * dt,
                        "distance": float(np.linalg.norm(r.x[e, 3:5] - r.x[k, 3:5])),
                        "peak_height": float(r.x[k:e, 5].max()),
                        "landing_impact_N": float(r.grf[after].sum(axis=1).max())})
        k = e
    return out


def metrics(r: Run, motion: Motion) -> dict:
    """The metrics JSON of issue 4 (keys are part of the interface)."""
    t = r.t
    if len(t) == 0:
        return {}
    heading = r.x[:, 2]
    v_fwd = np.cos(heading) * r.x[:, 9] + np.sin(heading) * r.x[:, 10]
    v_cmd = np.array([motion.segment(tt).vx for tt in t])
    h_ref = r.ref[:, 5]
    counts: dict[str, int] = {}
    for s in r.status:
        counts[s] = counts.get(s, 0) + 1
    fell = r.fell_at is not None
    stance_grf = r.grf[r.contact_actual.astype(bool)]
    sim_time = float(t[-1] + (t[1] - t[0] if len(t) > 1 else 0.0))
    return {
        "robot": r.robot,
        "motion": r.motion,
        "fell": bool(fell),
        "fell_at": r.fell_at,
        "body_contact": bool(r.body_contact),
        "leg_scuff_s": r.leg_scuff_ticks * float(t[1] - t[0]) if len(t) > 1 else 0.0,
        "vel_rms_error": float(np.sqrt(np.mean((v_fwd - v_cmd) ** 2))),
        "height_rms_error": float(np.sqrt(np.mean((r.x[:, 5] - h_ref) ** 2))),
        "solve_ms": {"mean": float(np.mean(r.solve_ms)), "std": float(np.std(r.solve_ms)),
                     "max": float(np.max(r.solve_ms)), "min": float(np.min(r.solve_ms))},
        "status_counts": counts,
        "realtime_factor": sim_time / r.wall_time if r.wall_time > 0 else None,
        "slip_m": float(r.slip),
        "grf_min": float(stance_grf.min()) if stance_grf.size else 0.0,
        "grf_max": float(r.grf.max()),
        "peak_height": float(r.x[:, 5].max()),
        "distance": float(np.linalg.norm(r.x[-1, 3:5] - r.x[0, 3:5])),
        "sim_time": sim_time,
        "flights": flights(r),
        "mean_forward_velocity": float(np.mean(v_fwd[len(v_fwd) // 2:])),
    }
