"""Binding (ctypes) of the C controller around the solver (``runtime_c/include/hkd_controller.h``): the gait
schedule of a motion, the touchdown clock, the reference generator, the plan follower (eq. 5 stance forces, swing targets) and the leg
controller.

``Controller("a1", segments, config)`` loads ``build/a1/liba1_hkd.so`` and creates one controller; segments and
config are the ctypes mirrors of ``hkd_segment`` and ``hkd_controller_config`` (:mod:`hkd.abi`; sim/controller_c.py
builds them from a motion and sim/controller.toml). Errors of the C calls raise :class:`ControllerError` with the
status name; the controller is then unchanged, as in C.
"""

from __future__ import annotations

import ctypes as C
from pathlib import Path
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from .abi import NLEG, NREF, NU, NX, STRUCTS, status_name
from .paths import shared_library

Array = NDArray[np.float64]
Segment = STRUCTS["hkd_segment"]
Config = STRUCTS["hkd_controller_config"]
Sensors = STRUCTS["hkd_leg_sensors"]
StepSensors = STRUCTS["hkd_sensors"]
Commands = STRUCTS["hkd_commands"]
Estimator = STRUCTS["hkd_estimator"]
EstimatorInput = STRUCTS["hkd_estimator_input"]
_Plan = STRUCTS["hkd_plan"]
SEGMENT_KINDS = {"periodic": 0, "fixed": 1, "flight": 2}  # hkd_segment_kind
EVENTS = (None, "early touchdown", "late touchdown", "early take-off")  # hkd_touchdown_event
ESTIMATE_MODES = {"off": 0, "kf": 1, "kf-encoders": 2}  # hkd_estimate_mode

_dp = C.POINTER(C.c_double)
_ip = C.POINTER(C.c_int)


class ControllerError(RuntimeError):
    """A C controller call returned an error status (the status name is in the message)."""


def _view(struct, field: str) -> np.ndarray:
    """A numpy view of an array field of a ctypes struct (writes go to the struct)."""
    return np.ctypeslib.as_array(getattr(struct, field))


class CPlan:
    """A solver plan (:class:`hkd.solver.Plan`) as the C follower reads it: contiguous arrays and an ``hkd_plan``
    pointing to them, K back in the C layout (column-major per step)."""

    def __init__(self, plan) -> None:
        N = plan.U.shape[0]
        self.contacts = np.ascontiguousarray(plan.contacts, dtype=np.intc)
        self.X = np.ascontiguousarray(plan.X, dtype=float)
        self.U = np.ascontiguousarray(plan.U, dtype=float)
        self.K = np.ascontiguousarray(np.asarray(plan.K, dtype=float).transpose(0, 2, 1)).reshape(N, NU * NX)
        self.struct = _Plan(N=N, dt=plan.dt, t0=plan.t0, contacts=self.contacts.ctypes.data_as(_ip),
                            X=self.X.ctypes.data_as(_dp), U=self.U.ctypes.data_as(_dp), K=self.K.ctypes.data_as(_dp))


class Controller:
    """One C controller (``hkd_controller``) for one robot and one motion."""

    def __init__(self, robot: str, segments: Sequence, config=None, library: Path | None = None):
        self.robot = robot
        lib = self._lib = C.CDLL(str(shared_library(robot, library)))
        getattr(lib, f"{robot}_model").restype = C.c_void_p
        self._model = C.c_void_p(getattr(lib, f"{robot}_model")())
        lib.hkd_status_message.restype = C.c_char_p
        lib.hkd_controller_config_default.argtypes = [C.c_void_p, C.POINTER(Config)]
        lib.hkd_controller_new.argtypes = [C.c_void_p, C.POINTER(Config), C.POINTER(Segment), C.c_int,
                                           C.POINTER(C.c_void_p)]
        lib.hkd_controller_free.argtypes = [C.c_void_p]
        lib.hkd_controller_contact.argtypes = [C.c_void_p, C.c_void_p, C.c_double, _ip]
        lib.hkd_controller_schedule.argtypes = [C.c_void_p, C.c_void_p, C.c_double, C.c_int, C.c_double, _ip]
        lib.hkd_controller_stance_time.argtypes = [C.c_void_p, C.c_double]
        lib.hkd_controller_stance_time.restype = C.c_double
        lib.hkd_controller_segment_index.argtypes = [C.c_void_p, C.c_double]
        lib.hkd_controller_nominal_footholds.argtypes = [C.c_void_p]
        lib.hkd_controller_nominal_footholds.restype = _dp
        lib.hkd_controller_stance_forces.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(_Plan), C.c_double, _dp, _dp]
        lib.hkd_controller_swing_targets.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(_Plan), C.c_double, _dp, _dp,
                                                     _dp]
        lib.hkd_controller_leg_torques.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(Sensors), _dp, _dp, _dp, _dp]
        lib.hkd_controller_reset_legs.argtypes = [C.c_void_p]
        lib.hkd_controller_reset_references.argtypes = [C.c_void_p]
        lib.hkd_controller_clock_update.argtypes = [C.c_void_p, C.c_void_p, C.c_double, _dp, _ip, _dp, _ip, _dp]
        lib.hkd_controller_sensed_contact.argtypes = [C.c_void_p, _dp, _ip]
        lib.hkd_controller_step.argtypes = [C.c_void_p, C.c_void_p, C.c_void_p, C.POINTER(StepSensors),
                                            C.POINTER(Commands)]
        lib.hkd_controller_restart.argtypes = [C.c_void_p]
        lib.hkd_controller_start_estimate.argtypes = [C.c_void_p, _dp, _dp]
        lib.hkd_controller_whole_body_com.argtypes = [C.c_void_p, C.c_void_p, _dp, _dp, _dp, _dp]
        lib.hkd_controller_estimator.argtypes = [C.c_void_p]
        lib.hkd_controller_estimator.restype = C.POINTER(Estimator)
        lib.hkd_estimator_reset.argtypes = [C.POINTER(Estimator), C.c_double, _dp, _dp]
        lib.hkd_estimator_update.argtypes = [C.c_void_p, C.POINTER(Estimator), C.POINTER(EstimatorInput), _dp, _dp]
        lib.hkd_controller_step_references.argtypes = [C.c_void_p]
        lib.hkd_controller_step_references.restype = _dp
        lib.hkd_controller_references.argtypes = [C.c_void_p, C.c_void_p, C.c_double, _dp, _ip, _dp]
        if config is None:
            config = self.default_config()
        self.config = config
        seg_array = (Segment * len(segments))(*segments)
        self._ctrl = C.c_void_p()
        self._check(lib.hkd_controller_new(self._model, C.byref(config), seg_array, len(segments),
                                           C.byref(self._ctrl)), "hkd_controller_new")
        # reused buffers of the hot-loop calls
        self.sensors = Sensors()
        self._sensor_views = {f: _view(self.sensors, f) for f in ("body", "R", "feet", "q", "dq", "contact",
                                                                  "touching")}
        self._tau, self._lam, self._targets, self._remaining = np.zeros(12), np.zeros(12), np.zeros(12), np.zeros(4)
        self._in = {k: np.zeros(n) for k, n in (("lam", 12), ("targets", 12), ("swing", 4), ("body", 12), ("x", NX))}
        self.N = int(config.N)
        self.step_sensors, self.commands = StepSensors(), Commands()
        self.step_views = {f: _view(self.step_sensors, f) for f, _ in StepSensors._fields_}
        self.command_views = {f: _view(self.commands, f) for f in ("tau", "contact", "touching", "body")}
        self._touching = np.zeros(NLEG, dtype=np.intc)
        self._contacts = np.zeros((self.N + 1, NLEG), dtype=np.intc)
        self._refs = np.zeros((self.N + 1, NREF))
        self._force, self._sensed = np.zeros(NLEG), np.zeros(NLEG, dtype=np.intc)
        self._sensed_args = (self._force.ctypes.data_as(_dp), self._sensed.ctypes.data_as(_ip))

    def default_config(self):
        cfg = Config()
        self._lib.hkd_controller_config_default(self._model, C.byref(cfg))
        return cfg

    def _check(self, status: int, what: str) -> None:
        if status != 0:
            raise ControllerError(f"{what}: {status_name(status)}: "
                                  f"{self._lib.hkd_status_message(status).decode()}")

    def __del__(self) -> None:
        ctrl = getattr(self, "_ctrl", None)
        if ctrl:
            self._lib.hkd_controller_free(ctrl)
            self._ctrl = None

    # --- gait schedule ---------------------------------------------------------------------------------------
    def contact(self, t: float) -> NDArray[np.int_]:
        out = np.zeros(NLEG, dtype=np.intc)
        self._check(self._lib.hkd_controller_contact(self._model, self._ctrl, t, out.ctypes.data_as(_ip)), "contact")
        return out.astype(int)

    def schedule(self, t0: float, n_nodes: int, dt: float) -> NDArray[np.int_]:
        out = np.zeros((n_nodes, NLEG), dtype=np.intc)
        self._check(self._lib.hkd_controller_schedule(self._model, self._ctrl, t0, n_nodes, dt,
                                                      out.ctypes.data_as(_ip)), "schedule")
        return out.astype(int)

    def stance_time(self, t: float) -> float:
        return float(self._lib.hkd_controller_stance_time(self._ctrl, t))

    def segment_index(self, t: float) -> int:
        return int(self._lib.hkd_controller_segment_index(self._ctrl, t))

    @property
    def nominal_footholds(self) -> Array:
        p = self._lib.hkd_controller_nominal_footholds(self._ctrl)
        return np.ctypeslib.as_array(p, shape=(12,)).reshape(NLEG, 3).copy()

    # --- the whole controller ------------------------------------------------------------------------------
    def step(self, mpc) -> int:
        """One leg tick of hkd_controller_step with the solver ``mpc`` (a :class:`hkd.solver.MPC` of the same
        library) on ``step_views`` (write the sensors there first); the status (the commands are in
        ``commands`` and ``command_views``). A status other than 0 is an input error or a failed first solve."""
        return self._lib.hkd_controller_step(self._model, self._ctrl, mpc._mpc, C.byref(self.step_sensors),
                                             C.byref(self.commands))

    def step_references(self) -> Array:
        """A view (N+1, NREF) of the references of the last replan of :meth:`step` (valid until the next)."""
        p = self._lib.hkd_controller_step_references(self._ctrl)
        return np.ctypeslib.as_array(p, shape=(self.N + 1, NREF))

    def start_estimate(self, p: Array, v: Array) -> None:
        """Start the Kalman filter hkd_controller_step runs with config.estimate_state, from CoM p and v (3,)."""
        pv, vv = np.ascontiguousarray(p, dtype=float), np.ascontiguousarray(v, dtype=float)
        self._check(self._lib.hkd_controller_start_estimate(self._ctrl, pv.ctypes.data_as(_dp),
                                                            vv.ctypes.data_as(_dp)), "start_estimate")

    def whole_body_com(self, body: Array, R: Array, q: Array, dq: Array) -> Array:
        """body (12) with its point moved from the trunk point to the whole robot's CoM (hkd_controller_whole_body_com,
        what the step does with config.whole_body_com); R (3, 3) world-from-body."""
        out = np.array(body, dtype=float)
        Rv = np.asfortranarray(R, dtype=float)
        qv, dqv = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(dq, dtype=float)
        self._check(self._lib.hkd_controller_whole_body_com(self._model, self._ctrl, Rv.ctypes.data_as(_dp),
                                                            qv.ctypes.data_as(_dp), dqv.ctypes.data_as(_dp),
                                                            out.ctypes.data_as(_dp)), "whole_body_com")
        return out

    def step_estimator(self):
        """The hkd_estimator that hkd_controller_step runs (a ctypes view of the controller's)."""
        return self._lib.hkd_controller_estimator(self._ctrl).contents

    def status_message(self, status: int) -> str:
        return f"{status_name(status)}: {self._lib.hkd_status_message(status).decode()}"

    def restart(self) -> None:
        self._lib.hkd_controller_restart(self._ctrl)

    # --- state estimator ------------------------------------------------------------------------------------
    def estimator_reset(self, dt: float, p: Array, v: Array) -> None:
        """Start this controller's Kalman filter (hkd_estimator) from CoM position p and velocity v (3,)."""
        self.estimator = Estimator()
        self.estimator_input = EstimatorInput()
        self._estimator_views = {f: _view(self.estimator_input, f) for f, _ in EstimatorInput._fields_}
        self._body_out, self._R_out = np.zeros(12), np.zeros(9)
        pv, vv = np.ascontiguousarray(p, dtype=float), np.ascontiguousarray(v, dtype=float)
        self._check(self._lib.hkd_estimator_reset(C.byref(self.estimator), dt, pv.ctypes.data_as(_dp),
                                                  vv.ctypes.data_as(_dp)), "estimator_reset")

    def estimator_update(self, attitude, body_rate, accel_world, foot_position, foot_velocity, contact,
                         touching) -> tuple[Array, Array]:
        """(body state (12,), R (3, 3)) after one predict and update."""
        v = self._estimator_views
        v["attitude"][:], v["body_rate"][:], v["accel_world"][:] = attitude, body_rate, accel_world
        v["foot_position"][:] = np.asarray(foot_position).ravel()
        v["foot_velocity"][:] = np.asarray(foot_velocity).ravel()
        v["contact"][:], v["touching"][:] = contact, touching
        self._check(self._lib.hkd_estimator_update(self._model, C.byref(self.estimator),
                                                   C.byref(self.estimator_input), self._body_out.ctypes.data_as(_dp),
                                                   self._R_out.ctypes.data_as(_dp)), "estimator_update")
        return self._body_out.copy(), self._R_out.reshape(3, 3, order="F").copy()

    # --- touchdown events -----------------------------------------------------------------------------------
    def clock_update(self, dt: float, body: Array, touching) -> tuple[float, int, float]:
        """(motion time, event (EVENTS index), shift of the motion time by it (s)) after dt."""
        b, tv = self._in["body"], self._touching
        b[:] = body
        tv[:] = touching
        t, event, shift = C.c_double(), C.c_int(), C.c_double()
        self._check(self._lib.hkd_controller_clock_update(self._model, self._ctrl, dt, b.ctypes.data_as(_dp),
                                                          tv.ctypes.data_as(_ip), C.byref(t), C.byref(event),
                                                          C.byref(shift)), "clock_update")
        return t.value, event.value, shift.value

    def sensed_contact(self, normal_force: Array) -> NDArray[np.int_]:
        self._force[:] = normal_force
        self._check(self._lib.hkd_controller_sensed_contact(self._model, *self._sensed_args), "sensed_contact")
        return self._sensed.astype(int)

    # --- reference generator -------------------------------------------------------------------------------
    def references(self, t0: float, x: Array) -> tuple[NDArray[np.int_], Array]:
        """(contacts (N+1, 4), refs (N+1, NREF)) of the horizon from t0 for the measured HKD state x (24,)."""
        xv = self._in["x"]
        xv[:] = x
        self._check(self._lib.hkd_controller_references(self._model, self._ctrl, t0, xv.ctypes.data_as(_dp),
                                                        self._contacts.ctypes.data_as(_ip),
                                                        self._refs.ctypes.data_as(_dp)), "references")
        return self._contacts.astype(int), self._refs.copy()

    def reset_references(self) -> None:
        self._lib.hkd_controller_reset_references(self._ctrl)

    # --- plan follower ---------------------------------------------------------------------------------------
    def stance_forces(self, plan: CPlan, t: float, body: Array) -> Array:
        b = self._in["body"]
        b[:] = body
        self._check(self._lib.hkd_controller_stance_forces(self._model, self._ctrl, C.byref(plan.struct), t,
                                                           b.ctypes.data_as(_dp), self._lam.ctypes.data_as(_dp)),
                    "stance_forces")
        return self._lam.copy()

    def swing_targets(self, plan: CPlan, t: float, x: Array) -> tuple[Array, Array]:
        xv = self._in["x"]
        xv[:] = x
        self._check(self._lib.hkd_controller_swing_targets(
            self._model, self._ctrl, C.byref(plan.struct), t, xv.ctypes.data_as(_dp),
            self._targets.ctypes.data_as(_dp), self._remaining.ctypes.data_as(_dp)), "swing_targets")
        return self._targets.reshape(NLEG, 3).copy(), self._remaining.copy()

    # --- leg controller --------------------------------------------------------------------------------------
    def leg_torques(self, t: float, body: Array, R: Array, feet: Array, q: Array, dq: Array, contact, touching,
                    lam: Array, targets: Array, swing_times: Array) -> Array:
        """Joint torques (12,); R is the (3, 3) world-from-body rotation, feet (4, 3)."""
        s, v = self.sensors, self._sensor_views
        s.t = t
        v["body"][:] = body
        v["R"][:] = np.asarray(R).ravel(order="F")
        v["feet"][:] = np.asarray(feet).ravel()
        v["q"][:] = q
        v["dq"][:] = dq
        v["contact"][:] = contact
        v["touching"][:] = touching
        ins = self._in
        ins["lam"][:] = lam
        ins["targets"][:] = np.asarray(targets).ravel()
        ins["swing"][:] = swing_times
        self._check(self._lib.hkd_controller_leg_torques(
            self._model, self._ctrl, C.byref(s), ins["lam"].ctypes.data_as(_dp), ins["targets"].ctypes.data_as(_dp),
            ins["swing"].ctypes.data_as(_dp), self._tau.ctypes.data_as(_dp)), "leg_torques")
        return self._tau.copy()

    def reset_legs(self) -> None:
        self._lib.hkd_controller_reset_legs(self._ctrl)
