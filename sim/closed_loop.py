"""The closed loop of paper Fig. 3 in MuJoCo: gait composer -> reference generator -> MPC (100 Hz) -> leg controller
(500 Hz) -> MuJoCo (1 kHz), with the state estimate fed back.

:class:`ClosedLoop` runs one motion on one robot (``replan``, ``leg_tick``, ``physics_steps``, ``log`` per tick);
:func:`run` builds it from :class:`SimOptions` and returns a :class:`sim.metrics.Run` with the logs and metrics.
The controller is anything with the :class:`sim.controller.Controller` interface; HKD-MPC is the default.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field, replace
from functools import partial

import mujoco
import numpy as np

from codegen.robot import RobotDescription, load_robot
from hkd.abi import GRAVITY, REF, USABLE, status_name
from hkd.controller import EVENTS
from hkd.model import CompiledModel

from .config import ControllerConfig, load_config
from .contacts import ContactReading, ContactSensor
from .controller import Controller, Measurement
from .estimation import (ESTIMATORS, GROUND_TRUTHS, GroundTruth, KalmanEstimator, generated_foot_kinematics,
                         whole_body_com)
from .gaits import Motion, load_motion
from .jump_check import absorbing_touchdowns
from .touchdown import MotionClock, sensed_contact
from .cmpc import ConvexMPC
from .controller_c import KalmanEstimatorC, LegControllerC, MotionClockC, PlanFollowerC, ReferenceGeneratorC, make_controller
from .hkd_mpc import HKDMPC
from .legs import LegController
from .metrics import Run, metrics
from .mujoco_robot import MujocoRobot
from .plant import Plant, torque_speed_limit
from .reference import ReferenceGenerator
from .rotations import euler_to_rotation


SOLVER_FALL_S = 0.2  # s of consecutive failed replans that count as a fall (reason "solver")
BODY_NOISE = np.array([2e-3] * 3 + [1e-3] * 3 + [0.01] * 3 + [0.01] * 3)  # plant.sensor_noise = 1, ground truth


@dataclass(frozen=True)
class StepTick:
    """What :meth:`ClosedLoop.log` reads of a tick run by hkd_controller_step."""

    contact: np.ndarray  # (4,) scheduled contact


class OptionsError(ValueError):
    """SimOptions that name no such thing, or that do not go together."""


class StartError(RuntimeError):
    """The first MPC solve failed: the run cannot start from this state and motion."""


@dataclass
class Push:
    """An external force on the trunk CoM, world frame: ``force`` (3,) N for ``duration`` s from ``t``."""

    t: float
    force: tuple[float, float, float]
    duration: float = 0.1

    def __post_init__(self) -> None:
        values = (self.t, *self.force, self.duration)
        if len(self.force) != 3 or not all(math.isfinite(float(v)) for v in values) or self.t < 0 \
                or self.duration <= 0:
            raise ValueError(f"push: need a finite 3-vector force, t >= 0 and duration > 0, got {self}")


@dataclass
class SimOptions:
    robot: str = "a1"
    motion: str | Motion = "stand"
    duration: float | None = None  # s; default: the motion's length
    simulate_latency: bool = False  # apply each plan only after its measured solve time
    estimator: str = "truth"  # "truth" (MuJoCo state), "truth-com" (with the whole robot's CoM as the body point),
    # "kf" (IMU + leg kinematics on noisy sensors) or
    # "kf-encoders" (IMU + joint encoders, the kinematics computed in the C step; needs ClosedLoop.step_mode)
    use_ddp_gain: bool | None = None  # override the config's stance feedback switch
    absorbing_touchdowns: bool = True  # flights touch down higher where their landings need it (False: standing)
    use_feedback_warm_start: bool = True
    reuse_multipliers: bool = True
    push: Push | None = None
    seed: int = 0
    swing_state: str = "plan"  # MPC state of swing legs: "plan" (the previous plan's joints) or "measured"
    config: ControllerConfig | None = None
    controller: str = "hkd"  # "hkd" (HKD-MPC, the paper's) or "cmpc" (the convex MPC baseline on OSQP)
    # "c": the controller in C (runtime_c/include/hkd_controller.h): one hkd_controller_step per tick where it applies
    # (ClosedLoop.step_mode), else "c-parts"; "c-parts": its pieces (estimator, touchdown clock, reference generator,
    # plan follower, leg controller) driven by this loop; "python": their Python implementations, the C one's oracles
    implementation: str = "c"
    plant: Plant = field(default_factory=Plant)  # how the simulated robot differs from the model (sim/plant.py)
    frame_callback: object = None  # called as f(t, mjModel, mjData) at 30 Hz (video, viewer)
    progress: object = None  # called as f(dt_sim) after every MPC period


NO_FEET = np.full((4, 3), np.nan)  # world feet hkd_controller_step does not read (it places them from its estimate)

# Per-tick log columns: (width, dtype). Preallocated for the whole run, so memory grows only by what is recorded.
TICK_COLUMNS = {"t": (1, np.float64), "x": (12, np.float64), "ref": (12, np.float64), "cp": (4, np.int8),
                "ca": (4, np.int8), "grf": (4, np.float64), "tau": (12, np.float64), "com": (3, np.float64)}


@dataclass
class RunLog:
    """What the loop records: one row per leg tick (preallocated), one per replan."""

    n_ticks: int
    ticks: dict[str, np.ndarray] = field(init=False)
    rows: int = 0
    solves: dict[str, list] = field(default_factory=lambda: {k: [] for k in ("t", "ms", "status", "iterations",
                                                                               "cost", "violation")})
    fell_at: float | None = None
    fall_reason: str | None = None
    body_contact: bool = False
    slip: float = 0.0
    leg_scuff_ticks: int = 0
    link_ticks: dict = field(default_factory=dict)  # MuJoCo body id -> ticks on the ground (links other than feet)

    def __post_init__(self) -> None:
        self.ticks = {k: np.zeros((self.n_ticks, w), dtype=dt) for k, (w, dt) in TICK_COLUMNS.items()}

    def record(self, **values) -> None:
        for key, value in values.items():
            self.ticks[key][self.rows] = value
        self.rows += 1

    def recorded(self) -> dict[str, np.ndarray]:
        """Views of the rows written so far (t as a vector; contacts stay int8)."""
        out = {k: v[:self.rows] for k, v in self.ticks.items()}
        out["t"] = out["t"][:, 0]
        return out


def hkd_controller(robot: RobotDescription, cfg: ControllerConfig, reference: ReferenceGenerator,
                   opts: SimOptions) -> HKDMPC:
    return HKDMPC(robot.name, cfg, reference, use_ddp_gain=opts.use_ddp_gain,
                  use_feedback_warm_start=opts.use_feedback_warm_start, reuse_multipliers=opts.reuse_multipliers,
                  swing_state=opts.swing_state)


def cmpc_controller(robot: RobotDescription, cfg: ControllerConfig, reference: ReferenceGenerator,
                    opts: SimOptions) -> ConvexMPC:
    return ConvexMPC(robot, cfg, reference)


CONTROLLERS = {"hkd": hkd_controller, "cmpc": cmpc_controller}
IMPLEMENTATIONS = ("c", "c-parts", "python")


class ClosedLoop:
    """One robot, one motion, one controller in MuJoCo; the robot description is loaded once."""

    def __init__(self, opts: SimOptions, robot: RobotDescription | None = None, controller_factory=None):
        if opts.estimator not in ESTIMATORS:
            raise OptionsError(f"estimator must be one of {ESTIMATORS}, got {opts.estimator!r}")
        if opts.implementation not in IMPLEMENTATIONS:
            raise OptionsError(f"implementation must be one of {IMPLEMENTATIONS}, got {opts.implementation!r}")
        if controller_factory is None and opts.controller not in CONTROLLERS:
            raise OptionsError(f"controller must be one of {sorted(CONTROLLERS)}, got {opts.controller!r}")
        controller_factory = controller_factory or CONTROLLERS[opts.controller]
        self.opts = opts
        self.robot = robot or load_robot(opts.robot)
        self.cfg = cfg = (opts.config or load_config()).scaled_for(self.robot)  # one file, any robot size
        if opts.estimator == "truth-com":  # MuJoCo's CoM already: not moved again by the kinematics' c(q)
            self.cfg = cfg = replace(cfg, whole_body_com=False)
        motion = opts.motion if isinstance(opts.motion, Motion) else load_motion(opts.motion)
        # each flight touches down where its landing has the stroke it needs on this robot (sim/jump_check.py)
        self.motion = (absorbing_touchdowns(self.robot, motion, cfg.torque_fraction) if opts.absorbing_touchdowns
                       else motion)
        self.duration = opts.duration if opts.duration is not None else self.motion.duration
        if not self.motion.contact(1e-9).all():
            # The robot starts at rest on four feet; lifting legs in the very first step of a cold start is what
            # makes A1 fall in a trot from rest (at 1.85 s), while 0.01 s of stand first is enough.
            raise StartError(f"motion {self.motion.name} begins with legs in the air (gait "
                             f"{self.motion.segments[0].gait!r} at t = 0), but the run starts standing on four feet: "
                             "begin it with a four-leg segment, e.g. a 'stand' of 0.1 s")
        self.model = CompiledModel(self.robot.name)
        self.plant = opts.plant
        self.mj = mj = MujocoRobot(self.robot, opts.plant)
        mj.model.opt.timestep = cfg.physics_dt
        # MuJoCo's default soft friction (pyramidal cone, impratio 1) lets a stance foot creep at a few cm/s under
        # tangential loads far inside the friction cone (Mini Cheetah standing: 4 cm in 0.8 s at |f_t| / f_n = 0.11).
        # The elliptic cone with impratio 10 is MuJoCo's recommended setting against such creep.
        mj.model.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        mj.model.opt.impratio = 10.0
        self.motor = np.array([mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{n}_motor")
                               for leg in self.robot.legs for n in leg.joints])
        self.sensor = ContactSensor(mj, self.robot.foot_radius)
        self.clock = MotionClock(self.motion, self.robot)  # motion time, re-timed at touchdowns (sim/touchdown.py)
        self.reference = ReferenceGenerator(self.robot, self.motion, self.model, N=cfg.N, dt=cfg.dt)
        self.controller: Controller = controller_factory(self.robot, cfg, self.reference, opts)
        if opts.estimator == "kf-encoders" and not self.step_mode:
            raise OptionsError("estimator 'kf-encoders' runs inside hkd_controller_step: it needs implementation "
                               "'c', controller 'hkd', no simulated or plant latency and swing_state 'plan'")
        self.legs = self._leg_controller(opts)
        self.to_whole_body_com = self._whole_body_com() if cfg.whole_body_com else None

        # start standing at the nominal pose, feet on the ground
        mj.set_pose(np.zeros(3), [0.0, 0.0, self.robot.standing_com_height], self.robot.q_default.reshape(12),
                    forward=True)
        mj.data.qvel[mj.free_dof:mj.free_dof + 3] = opts.plant.initial_velocity
        mujoco.mj_forward(mj.model, mj.data)
        self.truth = GroundTruth(mj, whole_robot=opts.estimator == "truth-com")
        self.truth_now = self.truth.body()  # (body state (12), R) after the last physics step
        rng = np.random.default_rng(opts.seed)
        self.estimator = None
        if opts.estimator not in GROUND_TRUTHS:  # the same simulated sensors either way; the filter in C or Python
            kinematics = generated_foot_kinematics(self.model)
            self.estimator = (KalmanEstimator(mj, rng, cfg.leg_dt, kinematics) if opts.implementation == "python"
                              else KalmanEstimatorC(mj, rng, cfg.leg_dt, kinematics, self.legs.c))
        self.n_physics = int(round(cfg.leg_dt / cfg.physics_dt))  # physics steps per leg tick
        self.period = self.controller.period  # s between replans (HKD-MPC: cfg.dt; cmpc: its own rate)
        self.n_leg = int(round(self.period / cfg.leg_dt))  # leg ticks per replan
        self.accel_world = np.zeros(3)
        self.prev_v = np.zeros(3)
        self.touching = np.ones(4, dtype=int)
        self.ref_body = np.zeros(12)
        self.pending_at: float | None = None  # simulated latency: when the last plan takes over
        self.last_frame = -1.0
        self.n_ticks = int(round(self.duration / cfg.leg_dt))
        self.log_data = RunLog(self.n_ticks)
        self.noise_rng = np.random.default_rng(opts.seed + 1)  # sensor noise, apart from the estimator's stream
        self.n_delay = int(round(opts.plant.latency / cfg.leg_dt))
        self.delayed: deque[Measurement] = deque(maxlen=self.n_delay + 1)  # the last ones, for the plant's latency
        self.failing_for = 0.0  # s of consecutive failed replans

    def sensed_contact(self, normal_force: np.ndarray) -> np.ndarray:
        if self.opts.implementation != "python":
            return self.legs.c.sensed_contact(normal_force)
        return sensed_contact(self.robot, normal_force)

    def _leg_controller(self, opts: SimOptions):
        """The leg controller; with the C implementation on one C controller, which also generates the references
        and follows HKD-MPC's plan."""
        if opts.implementation == "python":
            return LegController(self.robot, self.model, self.cfg, self.motion)
        use_gain = self.cfg.use_ddp_gain if opts.use_ddp_gain is None else opts.use_ddp_gain
        c = make_controller(self.robot, replace(self.cfg, use_ddp_gain=use_gain), self.motion,
                            estimate_state="off" if opts.estimator in GROUND_TRUTHS or not self._steps_in_c(opts)
                            else opts.estimator)
        if isinstance(self.controller, HKDMPC):
            self.controller.follower = PlanFollowerC(c)
        self.reference = ReferenceGeneratorC(c, self.reference)
        self.clock = MotionClockC(c)
        return LegControllerC(c)

    def _whole_body_com(self):
        """(body, R, q, dq) -> body at the whole robot's CoM: the C controller's own function where the loop drives
        it (so that the pieces run as the step does), else the Python one on the generated com_offset."""
        c = getattr(self.legs, "c", None)
        if c is not None:
            return c.whole_body_com
        return partial(whole_body_com, com_offset=self.model.fn["com_offset"])

    def _sense(self, contact: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(body, R, feet, q, dq): the estimate (or ground truth) and the joint sensors, with the sensor noise."""
        q, dq = self._joints()
        if self.estimator is None:
            body, R = self.truth_now  # the state after the last physics step: measured once per tick
            feet = self.mj.foot_positions()
        else:  # the encoders' joints; the feet where the estimate and the kinematics put them (as the C step does)
            body, R = self.estimator.body(q, dq, contact, self.accel_world, self.touching)
            q, dq, feet = self.estimator.read.q, self.estimator.read.dq, body[3:6] + self.estimator.rel
        noise = self.plant.sensor_noise
        if noise > 0 and self.estimator is None:
            body = body + self.noise_rng.normal(0, noise, 12) * BODY_NOISE
            R = euler_to_rotation(body[0:3])
        return body, R, feet, q, dq

    def _joints(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, dq) as the joint encoders give them, with the plant's sensor noise."""
        q, dq = self.mj.joint_positions(), self.mj.data.qvel[self.mj.dof_adr].copy()
        noise = self.plant.sensor_noise
        if noise > 0:
            q = q + self.noise_rng.normal(0, 1e-3 * noise, 12)
            dq = dq + self.noise_rng.normal(0, 0.02 * noise, 12)
        return q, dq

    def measure(self, t: float) -> Measurement:
        """What the controller sees at motion time t (the clock's, sim/touchdown.py): the estimate (or ground truth)
        and the joint sensors, with the plant's sensor noise, as of the plant's latency ago."""
        contact = self.motion.contact(t + 1e-9)
        body, R, feet, q, dq = self._sense(contact)
        leg_body = None
        if self.to_whole_body_com is not None:  # as hkd_controller_step does (run_step hands it the trunk point)
            leg_body, body = body, self.to_whole_body_com(body, R, q, dq)
        m = Measurement(t=t, body=body, R=R, feet=feet, q=q, dq=dq, contact=contact, touching=self.touching,
                        leg_body=leg_body)
        if self.n_delay == 0:
            return m
        self.delayed.append(m)
        old = self.delayed[0]  # n_delay ticks old once the buffer is full, the first measurement before
        return Measurement(t=t, body=old.body, R=old.R, feet=old.feet, q=old.q, dq=old.dq, contact=contact,
                           touching=old.touching, leg_body=old.leg_body)

    def replan(self, t: float, x: np.ndarray) -> None:
        """One MPC update; the first must succeed. The new plan is used at once, or after its solve time."""
        contacts, refs = self.reference(t, x)
        report = self.controller.replan(t, x, contacts, refs)
        self._log_solve(t, report.solve_time, report.status, report.iterations, report.cost, report.max_violation,
                        report.ok)
        self.ref_body = refs[0, REF.body.slice]
        if report.ok:
            if not self.controller.has_plan or not self.opts.simulate_latency:
                self.controller.publish()
            else:
                self.pending_at = t + report.solve_time
        if not self.controller.has_plan:
            raise StartError(f"the first MPC solve of {self.robot.name} / {self.motion.name} failed with "
                             f"{report.status} ({report.message}); the run starts standing at the nominal pose, so "
                             "the motion's first segment is the likely cause (its commands or its contact schedule)")
        if self.opts.progress:
            self.opts.progress(self.period)

    def leg_tick(self, m: Measurement, x: np.ndarray) -> np.ndarray:
        """Joint torques (12,) at the leg rate from the plan in use."""
        if self.pending_at is not None and m.t >= self.pending_at:
            self.controller.publish()
            self.pending_at = None
        targets, swing_times = self.controller.swing_targets(m.t, x)
        return self.legs.torques(m.for_legs(), self.controller.stance_forces(m.t, m.body), targets, swing_times)

    def physics_steps(self, tau: np.ndarray) -> ContactReading:
        """Apply tau for one leg period of MuJoCo steps (with the push and the frame callback); sense contacts."""
        mj, push, cb = self.mj, self.opts.push, self.opts.frame_callback
        trunk = self.sensor.trunk
        if self.plant.torque_speed:  # the motors' torque-speed line, at the joint speed of this tick
            tau = torque_speed_limit(tau, mj.data.qvel[mj.dof_adr], self.robot.tau_max.reshape(12),
                                     self.robot.dq_max.reshape(12))
        mj.data.ctrl[self.motor] = tau
        for _ in range(self.n_physics):
            if push:  # applied at the trunk body's CoM (xfrc_applied acts there)
                active = push.t <= mj.data.time < push.t + push.duration
                mj.data.xfrc_applied[trunk, 0:3] = push.force if active else 0.0
            mujoco.mj_step(mj.model, mj.data)
            if cb and mj.data.time - self.last_frame >= 1 / 30 - 1e-9:
                self.last_frame = mj.data.time
                cb(mj.data.time, mj.model, mj.data)
        reading = self.sensor.read()
        self.touching = self.sensed_contact(reading.normal_force)  # what a foot force sensor reports
        self.truth_now = self.truth.body()
        v = self.truth_now[0][9:12]
        self.accel_world = (v - self.prev_v) / self.cfg.leg_dt
        self.prev_v = v
        return reading

    def log(self, t: float, m: Measurement, tau: np.ndarray, reading: ContactReading) -> bool:
        """Record one tick; True when the robot has fallen, with the reason: the trunk on the ground, |roll| or
        |pitch| > 1.2 rad, the CoM below 40 % of the standing height, or SOLVER_FALL_S of failed replans."""
        log, dt = self.log_data, self.cfg.leg_dt
        log.leg_scuff_ticks += int(reading.other_link)
        for b in reading.other_bodies:
            log.link_ticks[b] = log.link_ticks.get(b, 0) + 1
        log.body_contact |= reading.trunk
        for j in range(4):  # slip: tangential speed of the foot's material point at the contact, integrated
            if m.contact[j] and reading.feet[j]:
                log.slip += self.sensor.slip_speed(j) * dt
        x = self.truth_now[0]
        log.record(t=t, x=x, ref=self.ref_body, cp=m.contact, ca=reading.feet, grf=reading.normal_force, tau=tau,
                   com=self.mj.data.subtree_com[self.sensor.trunk])
        if log.fell_at is None:
            reason = ("trunk contact" if reading.trunk else "attitude" if max(abs(x[0]), abs(x[1])) > 1.2 else
                      "height" if x[5] < 0.4 * self.robot.standing_com_height else
                      "solver" if self.failing_for >= SOLVER_FALL_S else None)
            if reason:
                log.fell_at, log.fall_reason = t, reason
        return log.fell_at is not None

    def _steps_in_c(self, o: SimOptions) -> bool:
        """The whole controller runs in one C call per tick (hkd_controller_step, with its Kalman filter for "kf"):
        HKD-MPC, the C implementation, no simulated solve latency or plant latency, swing states from the plan."""
        return (o.implementation == "c" and isinstance(self.controller, HKDMPC) and not o.simulate_latency
                and o.swing_state == "plan" and round(o.plant.latency / self.cfg.leg_dt) == 0)

    @property
    def step_mode(self) -> bool:
        return self._steps_in_c(self.opts)

    def _log_solve(self, t: float, solve_time: float, status: str, iterations: int, cost: float, violation: float,
                   ok: bool) -> None:
        """Record one replan and track how long replans have been failing."""
        s = self.log_data.solves
        for key, value in (("t", t), ("ms", solve_time * 1e3), ("status", status), ("iterations", iterations),
                           ("cost", cost), ("violation", violation)):
            s[key].append(value)
        self.failing_for = 0.0 if ok else self.failing_for + self.period

    def _record_solve(self, t: float, cmd) -> None:
        """Log hkd_controller_step's replan (as :meth:`replan` does)."""
        self._log_solve(t, cmd.solve_time, status_name(cmd.solve_status), cmd.iterations, cmd.cost,
                        cmd.max_violation, cmd.solve_status in USABLE)
        if self.opts.progress:
            self.opts.progress(self.period)

    def run_step(self) -> Run:
        """:meth:`run` with the whole controller in C: per tick the sensors in (ground truth, or with "kf" the
        simulated IMU and leg kinematics for the step's own filter), one hkd_controller_step, the torques out."""
        wall0 = time.perf_counter()
        c, mpc = self.legs.c, self.controller.solver
        views, cmd, out = c.step_views, c.commands, c.command_views
        # the run starts standing: every foot bears its share of the weight before the first physics step
        forces = np.full(4, self.robot.mass * GRAVITY / 4)
        for tick in range(self.n_ticks):
            t = tick * self.cfg.leg_dt
            if self.estimator is None:
                body, R, feet, q, dq = self._sense(None)
                views["body"][:], views["R"][:] = body, R.ravel(order="F")
            else:  # the simulated IMU and encoders; the filter runs in the step, which places the feet itself
                if self.opts.estimator == "kf-encoders":  # and computes the kinematics
                    self.estimator.sense(*self._joints(), self.accel_world)
                else:
                    _, _, _, rel, rel_vel, _, _ = self.estimator.measure(*self._joints(), np.zeros(4, bool),
                                                                         self.accel_world, self.touching)
                    views["foot_position"][:], views["foot_velocity"][:] = rel.ravel(), rel_vel.ravel()
                r = self.estimator.read
                views["attitude"][:], views["body_rate"][:], views["accel_world"][:] = r.attitude, r.body_rate, r.accel
                q, dq, feet = r.q, r.dq, NO_FEET
            views["feet"][:], views["q"][:], views["dq"][:], views["foot_force"][:] = feet.ravel(), q, dq, forces
            status = c.step(mpc)
            if status != 0:
                raise StartError(f"{self.robot.name} / {self.motion.name}: hkd_controller_step at t = {t:.3f} s: "
                                 f"{c.status_message(status)}")
            if cmd.event:
                self.clock.events.append((t, EVENTS[cmd.event], cmd.event_shift))
            if cmd.replanned:
                self._record_solve(cmd.motion_time, cmd)
                self.ref_body = c.step_references()[0, REF.body.slice].copy()
            tau = out["tau"].copy()
            reading = self.physics_steps(tau)
            forces = reading.normal_force
            if self.log(t, StepTick(out["contact"].copy()), tau, reading):
                break
        return self.result(time.perf_counter() - wall0)

    def run(self) -> Run:
        if self.step_mode:
            return self.run_step()
        wall0 = time.perf_counter()
        dt = self.cfg.leg_dt
        body = self.truth_now[0]
        for tick in range(self.n_ticks):
            t = tick * dt
            t_motion = self.clock.update(t, dt, body, self.touching) if tick else 0.0
            m = self.measure(t_motion)
            body = m.body
            x = self.controller.model_state(m)
            if tick % self.n_leg == 0:
                self.replan(m.t, x)
            tau = self.leg_tick(m, x)
            if self.log(t, m, tau, self.physics_steps(tau)):
                break
        return self.result(time.perf_counter() - wall0)

    def result(self, wall: float) -> Run:
        lg, s = self.log_data, self.log_data.solves
        ticks = lg.recorded()
        out = Run(robot=self.robot.name, motion=self.motion.name, t=ticks["t"], x=ticks["x"], ref=ticks["ref"],
                  contact_plan=ticks["cp"], contact_actual=ticks["ca"], grf=ticks["grf"], tau=ticks["tau"],
                  solve_t=np.array(s["t"]), solve_ms=np.array(s["ms"]), status=s["status"],
                  iterations=np.array(s["iterations"]), solve_cost=np.array(s["cost"]),
                  solve_violation=np.array(s["violation"]), fell_at=lg.fell_at, body_contact=lg.body_contact,
                  slip=lg.slip, wall_time=wall, leg_scuff_ticks=lg.leg_scuff_ticks, fall_reason=lg.fall_reason,
                  link_contact_s={mujoco.mj_id2name(self.mj.model, mujoco.mjtObj.mjOBJ_BODY, b): n * self.cfg.leg_dt
                                  for b, n in sorted(lg.link_ticks.items())},
                  push=self.opts.push, standing_com_height=self.robot.standing_com_height, com=ticks["com"])
        out.metrics = metrics(out, self.motion)
        out.metrics["touchdown_events"] = [{"t": t, "kind": k, "shift_s": d} for t, k, d in self.clock.events]
        return out


def run(opts: SimOptions) -> Run:
    """Simulate ``opts.motion`` on ``opts.robot`` with HKD-MPC in the loop."""
    return ClosedLoop(opts).run()
