"""The C controller (runtime_c/include/hkd_controller.h, binding :mod:`hkd.controller`) in the closed loop.

:func:`motion_segments` and :func:`controller_config` hand a motion and the scaled ``sim/controller.toml`` to C;
:class:`KalmanEstimatorC` is the loop's state estimator, :class:`MotionClockC` its touchdown clock, :class:`ReferenceGeneratorC` its reference generator, :class:`LegControllerC` its leg controller and
:class:`PlanFollowerC` the stance forces and swing targets of an HKD-MPC plan, each with the interface of its Python
oracle (sim/estimation.py, sim/touchdown.py, sim/reference.py, sim/legs.py, sim/hkd_mpc.py), which tests/test_controller_c.py compares them with on the
loop's inputs.
"""

from __future__ import annotations

import numpy as np

from codegen.robot import RobotDescription
from hkd.controller import ESTIMATE_MODES, EVENTS, SEGMENT_KINDS, Config, Controller, CPlan, Segment

from .config import ControllerConfig
from .controller import Measurement
from .estimation import KalmanEstimator
from .gaits import GAITS, Motion
from .legs import knee_branch_limits
from .plant import CONTACT_TIME_CONSTANT
from .reference import ReferenceGenerator

MAX_LEAD = ReferenceGenerator.max_lead  # m, the Python reference generator's


def motion_segments(motion: Motion) -> list:
    """The motion's segments as ``hkd_segment`` structs (flights already resolved by ballistics)."""
    out = []
    for s in motion.segments:
        g = GAITS[s.gait]
        seg = Segment(duration=s.duration, height_offset=s.height_offset, vx=s.vx, vy=s.vy, yaw_rate=s.yaw_rate,
                      apex=s.apex or 0.0, distance=s.distance or 0.0, touchdown_offset=s.touchdown_offset,
                      landing_acceleration=s.landing_acceleration)
        if s.gait == "flight":
            seg.kind = SEGMENT_KINDS["flight"]
        elif g.fixed is not None:
            seg.kind = SEGMENT_KINDS["fixed"]
            seg.contact[:] = g.fixed
        else:
            seg.kind, seg.period, seg.duty = SEGMENT_KINDS["periodic"], g.period, g.duty
            seg.offsets[:] = g.offsets
        out.append(seg)
    return out


def controller_config(robot: RobotDescription, cfg: ControllerConfig, ground: float = 0.0,
                      estimate_state: str = "off") -> Config:
    """``hkd_controller_config`` from the configuration scaled for the robot (ControllerConfig.scaled_for);
    ``estimate_state``: where hkd_controller_step's estimate comes from (hkd.controller.ESTIMATE_MODES)."""
    lower, upper = knee_branch_limits(robot)
    c = Config(swing_height=cfg.swing_height, use_ddp_gain=int(cfg.use_ddp_gain), ground=ground, N=cfg.N, dt=cfg.dt,
               max_lead=MAX_LEAD, raibert_feedback=1, leg_dt=cfg.leg_dt,
               estimate_state=ESTIMATE_MODES[estimate_state], whole_body_com=int(cfg.whole_body_com))
    c.w[:], c.w_terminal[:] = cfg.w, cfg.w_terminal
    for field in ("kp_joint", "kd_joint", "kd_stance_joint", "kp_landing", "kd_landing"):
        getattr(c, field)[:] = getattr(cfg, field)
    c.ik_lower[:], c.ik_upper[:] = lower.ravel(), upper.ravel()
    return c


def make_controller(robot: RobotDescription, cfg: ControllerConfig, motion: Motion,
                    estimate_state: str = "off") -> Controller:
    return Controller(robot.name, motion_segments(motion), controller_config(robot, cfg,
                                                                             estimate_state=estimate_state))


class KalmanEstimatorC(KalmanEstimator):
    """sim.estimation.KalmanEstimator with the filter in C (hkd_estimator); the simulated sensors stay Python, drawn
    in the same order, so a seed gives the same measurements to both."""

    def __init__(self, mj, rng, dt: float, kinematics, controller: Controller):
        self.c, self._started = controller, False
        self.in_step = bool(controller.config.estimate_state)  # hkd_controller_step runs the filter
        super().__init__(mj, rng, dt, kinematics)

    @property
    def s(self) -> np.ndarray | None:
        """The filter's state [p, v, b, f_1 .. f_4] (21,), a view of the C struct (in step mode, the one inside the
        C controller); None before the first tick."""
        if not self._started:
            return None
        return np.ctypeslib.as_array((self.c.step_estimator() if self.in_step else self.c.estimator).s)

    @s.setter
    def s(self, value) -> None:  # the Python filter's start marker
        self._started = value is not None

    def start(self, p: np.ndarray, v: np.ndarray, rel: np.ndarray) -> None:
        self._started = True  # the start for sense(); the feet come from the first update's kinematics
        if self.in_step:
            self.c.start_estimate(p, v)
        else:
            self.c.estimator_reset(self.dt, p, v)

    def filter(self, th, om, accel, rel, rel_vel, contact, sensed) -> tuple[np.ndarray, np.ndarray]:
        return self.c.estimator_update(th, om, accel, rel, rel_vel, contact.astype(int), sensed.astype(int))


class MotionClockC:
    """sim.touchdown.MotionClock's interface on the C clock (events kept here, as the Python clock keeps them)."""

    def __init__(self, controller: Controller):
        self.c = controller
        self.time = 0.0
        self.events: list[tuple[float, str, float]] = []

    def update(self, t: float, dt: float, body: np.ndarray, contact: np.ndarray) -> float:
        self.time, event, shift = self.c.clock_update(dt, body, contact)
        if event:
            self.events.append((t, EVENTS[event], shift))
        return self.time


class ReferenceGeneratorC:
    """sim.reference.ReferenceGenerator's interface with the horizon's references from C (touchdown_target, N, dt
    and the rest from the Python generator it wraps, which the convex MPC reads)."""

    def __init__(self, controller: Controller, python: ReferenceGenerator):
        self.c, self.python = controller, python

    def __call__(self, t0: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.c.references(t0, x)

    def __getattr__(self, name: str):
        return getattr(self.python, name)


class LegControllerC:
    """sim.legs.LegController's interface on the C leg controller."""

    def __init__(self, controller: Controller):
        self.c = controller

    def torques(self, m: Measurement, lam: np.ndarray, targets: np.ndarray, swing_times: np.ndarray) -> np.ndarray:
        return self.c.leg_torques(m.t, m.body, m.R, m.feet, m.q, m.dq, m.contact, m.touching, lam, targets,
                                  swing_times)


class PlanFollowerC:
    """The stance forces (eq. 5) and swing targets of a published plan, from C."""

    def __init__(self, controller: Controller):
        self.c = controller
        self.plan: CPlan | None = None

    def publish(self, plan) -> None:
        self.plan = CPlan(plan)

    def stance_forces(self, t: float, body: np.ndarray) -> np.ndarray:
        return self.c.stance_forces(self.plan, t, body)

    def swing_targets(self, t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.c.swing_targets(self.plan, t, x)


def _c_array(values) -> str:
    return "{" + ", ".join(repr(float(v)) for v in np.ravel(values)) + "}"


def c_header(robot: RobotDescription, cfg: ControllerConfig, motion: Motion) -> str:
    """A C header with the controller configuration scaled for ``robot``, ``motion`` as hkd_segment initialisers and
    the MJCF names a MuJoCo loop needs (examples/mujoco_c): what a robot's computer needs without Python."""
    c = controller_config(robot, cfg)
    lines = [f"/* {robot.name} / {motion.name}: written by `hkd export-c` from sim/controller.toml (scaled for "
             f"{robot.name}) and the motion {motion.name}; do not edit. */",
             "#include \"hkd_controller.h\"", "",
             f'#define EXPORT_ROBOT "{robot.name}"', f'#define EXPORT_MOTION "{motion.name}"',
             f'#define EXPORT_MJCF "{robot.mjcf.name}"', f"#define EXPORT_DURATION {motion.duration!r}",
             f"#define EXPORT_PHYSICS_DT {cfg.physics_dt!r}",
             f"#define EXPORT_CONTACT_TIME_CONSTANT {CONTACT_TIME_CONSTANT!r} /* s, sim/plant.py */",
             "static const char* const export_joints[12] = {"
             + ", ".join(f'"{n}"' for leg in robot.legs for n in leg.joints) + "};",
             "static const char* const export_feet[4] = {" + ", ".join(f'"{leg.foot}"' for leg in robot.legs) + "};",
             "", "static void export_config(hkd_controller_config* c) {"]
    for name, ctype in type(c)._fields_:
        value = getattr(c, name)
        if hasattr(value, "__len__"):
            lines.append(f"  {{ static const double v[] = {_c_array(list(value))}; "
                         f"for (unsigned i = 0; i < sizeof v / sizeof v[0]; ++i) c->{name}[i] = v[i]; }}")
        else:
            lines.append(f"  c->{name} = {value!r};")
    lines += ["}", "", "/* the solver settings of sim/controller.toml over hkd_settings_default's */",
              "static void export_settings(hkd_settings* s) {"]
    lines += [f"  s->{k} = {v!r};" for k, v in cfg.mpc_settings().items()]
    lines += ["}", "", "static const hkd_segment export_segments[] = {"]
    for s in motion_segments(motion):
        lines.append(f"    {{.kind = {s.kind}, .contact = {{{', '.join(str(v) for v in s.contact)}}}, "
                     f".period = {s.period!r}, .duty = {s.duty!r}, .offsets = {_c_array(list(s.offsets))}, "
                     f".duration = {s.duration!r}, .height_offset = {s.height_offset!r}, .vx = {s.vx!r}, "
                     f".vy = {s.vy!r}, .yaw_rate = {s.yaw_rate!r}, .apex = {s.apex!r}, .distance = {s.distance!r}, "
                     f".touchdown_offset = {s.touchdown_offset!r}, "
                     f".landing_acceleration = {s.landing_acceleration!r}}},")
    lines += ["};", f"#define EXPORT_N_SEGMENTS {len(motion.segments)}", ""]
    return "\n".join(lines)
