"""Binding (ctypes) of the C HS-DDP runtime in ``runtime_c/`` (public header ``runtime_c/include/hkd_mpc.h``).

``MPC("a1")`` loads ``build/a1/liba1_hkd.so`` (model + runtime, built by ``make``), creates one solver and exposes
``init``/``replan``/``plan``. Solver errors are not raised: every call returns a :class:`SolveInfo` whose ``status``
is the C enum value and ``status_name`` its name, as the C caller sees it (NaN, negative weights, ... are the
library's to refuse). What C cannot see is checked here first (:mod:`hkd.validate`): shapes, real dtypes, contact
flags exactly 0 or 1, integer settings that would wrap; those raise ValueError or TypeError. The structs are the ctypes mirrors of :mod:`hkd.abi`.
"""

from __future__ import annotations

import ctypes as C
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .abi import NLEG, NREF, NU, NW, NWT, NX, STRUCTS, USABLE, status_name
from .paths import shared_library
from .validate import c_double, c_int, flags, real_array

Array = NDArray[np.float64]

Settings = STRUCTS["hkd_settings"]
Variant = STRUCTS["hkd_solver_variant"]
_Problem, _Info, _Plan = STRUCTS["hkd_problem"], STRUCTS["hkd_solve_info"], STRUCTS["hkd_plan"]
SETTING_NAMES = tuple(f for f, _ in Settings._fields_ if f != "variant")
VARIANT_NAMES = tuple(f for f, _ in Variant._fields_)


def settings_dict(s) -> dict:
    """The settings as a flat dict (the variant's switches under their own names)."""
    out = {name: getattr(s, name) for name in SETTING_NAMES}
    out.update({name: getattr(s.variant, name) for name in VARIANT_NAMES})
    return out


@dataclass(frozen=True)
class SolveInfo:
    status: int
    iterations: int
    al_updates: int
    line_search_failures: int
    cost: float
    merit: float
    max_violation: float
    regularization: float
    regularization_retries: int
    solve_time: float  # s, the C call
    time_derivatives: float
    time_backward: float
    time_forward: float
    flops_backward: int
    message: str

    @property
    def status_name(self) -> str:
        return status_name(self.status)

    @property
    def ok(self) -> bool:
        return self.status in USABLE


@dataclass(frozen=True)
class Plan:
    """Copy of the published plan. K[k] is (24 u, 24 x): du/dx of step k, zero rows on eliminated controls."""

    t0: float
    dt: float
    contacts: NDArray[np.int_]  # (N+1, 4)
    X: Array  # (N+1, 24)
    U: Array  # (N, 24)
    K: Array  # (N, 24, 24)
    k_ff: Array  # (N, 24)
    lambda_td: Array  # (N, 4)
    Vx0: Array  # (24,)


def _dptr(a: np.ndarray):
    return a.ctypes.data_as(C.POINTER(C.c_double))


class MPC:
    """One HS-DDP solver for one robot. ``settings`` keys override the C defaults (``hkd_settings`` fields, and
    the benchmark switches of ``hkd_solver_variant`` by their names).

    ``model``: address of another ``hkd_model`` to solve with this library's runtime (tests use a hand-made
    linear-quadratic model); by default the robot's generated ``<robot>_model()``."""

    def __init__(self, robot: str, library: Path | None = None, model: int | None = None, **settings):
        name = self.robot_name = robot
        lib = self._lib = C.CDLL(str(shared_library(name, library)))
        getattr(lib, f"{name}_model").restype = C.c_void_p
        self._model = C.c_void_p(model if model is not None else getattr(lib, f"{name}_model")())
        lib.hkd_settings_default.argtypes = [C.POINTER(Settings)]
        lib.hkd_status_message.restype = C.c_char_p
        lib.hkd_status_message.argtypes = [C.c_int]
        lib.hkd_mpc_new.argtypes = [C.c_void_p, C.POINTER(Settings), C.POINTER(C.c_void_p)]
        lib.hkd_mpc_free.argtypes = [C.c_void_p]
        lib.hkd_mpc_init.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(C.c_double), C.c_double,
                                     C.POINTER(_Problem), C.POINTER(C.c_double), C.POINTER(_Info)]
        lib.hkd_mpc_replan.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(C.c_double), C.c_double,
                                       C.POINTER(_Problem), C.POINTER(_Info)]
        lib.hkd_mpc_get_plan.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(_Plan)]
        lib.hkd_mpc_set_switches.argtypes = [C.c_void_p, C.c_void_p, C.c_int, C.c_int]
        lib.hkd_mpc_memory_size.restype = C.c_size_t
        lib.hkd_mpc_memory_size.argtypes = [C.c_void_p, C.POINTER(Settings)]
        self.settings = Settings()
        lib.hkd_settings_default(C.byref(self.settings))
        for key, value in settings.items():
            self._set(key, value)
        self._mpc = C.c_void_p()
        status = lib.hkd_mpc_new(self._model, C.byref(self.settings), C.byref(self._mpc))
        if status != 0:
            raise ValueError(f"hkd_mpc_new: {status_name(status)}: {self.message(status)} "
                             f"(settings {settings_dict(self.settings)})")
        self.N = int(self.settings.N)
        self.memory_bytes = int(lib.hkd_mpc_memory_size(self._model, C.byref(self.settings)))

    def _set(self, key: str, value) -> None:
        """One setting, type-checked so that ctypes never truncates or casts it (N = 2**32 + 50 is not 50)."""
        fields = {**dict(Settings._fields_), **dict(Variant._fields_)}
        if key not in SETTING_NAMES and key not in VARIANT_NAMES:
            raise TypeError(f"MPC: unknown setting {key!r}; known: {[*SETTING_NAMES, *VARIANT_NAMES]}")
        target = self.settings.variant if key in VARIANT_NAMES else self.settings
        if fields[key] is C.c_int:
            if isinstance(value, bool):
                value = int(value)
            setattr(target, key, c_int(value, f"MPC setting {key}", low=-2 ** 31))
        else:
            setattr(target, key, c_double(value, f"MPC setting {key}"))

    def __del__(self):
        mpc = getattr(self, "_mpc", None)
        if mpc:
            self._lib.hkd_mpc_free(mpc)
            self._mpc = None

    def message(self, status: int) -> str:
        return self._lib.hkd_status_message(int(status)).decode()

    # ---- problem marshalling -----------------------------------------------------------------------------------
    def _problem(self, contacts: ArrayLike, refs: ArrayLike, w: ArrayLike, w_terminal: ArrayLike):
        c = flags(contacts, NLEG, "contacts")
        # values (NaN, negative weights, a wrong node count, ...) are the library's to refuse, with a status
        r = real_array(refs, (c.shape[0], NREF), "refs", finite=False)
        wv = real_array(w, (NW,), "w", finite=False)
        wt = real_array(w_terminal, (NWT,), "w_terminal", finite=False)
        keep = (c, r, wv, wt)  # the buffers the pointers below point into: the caller holds them across the C call
        prob = _Problem(c.shape[0], c.ctypes.data_as(C.POINTER(C.c_int)), _dptr(r), _dptr(wv), _dptr(wt))
        return prob, keep

    def _info(self, info: _Info) -> SolveInfo:
        values = {name: getattr(info, name) for name, _ in _Info._fields_}
        return SolveInfo(message=self.message(info.status), **values)

    @staticmethod
    def _state(x: ArrayLike) -> np.ndarray:
        return real_array(x, (NX,), "state x", finite=False)

    # ---- API ---------------------------------------------------------------------------------------------------
    def init(self, x0: ArrayLike, t: float, contacts: ArrayLike, refs: ArrayLike, w: ArrayLike,
             w_terminal: ArrayLike, u_guess: ArrayLike | None = None) -> SolveInfo:
        x = self._state(x0)
        t = c_double(t, "t")
        prob, keep = self._problem(contacts, refs, w, w_terminal)
        ug = None if u_guess is None else real_array(u_guess, (self.N, NU), "u_guess")
        info = _Info()
        status = self._lib.hkd_mpc_init(self._model, self._mpc, _dptr(x), t, C.byref(prob),
                                        _dptr(ug) if ug is not None else None, C.byref(info))
        del keep
        if info.status != status:  # early input errors return before filling info
            info = _Info(status=status)
        return self._info(info)

    def replan(self, x: ArrayLike, t: float, contacts: ArrayLike, refs: ArrayLike, w: ArrayLike,
               w_terminal: ArrayLike) -> SolveInfo:
        xv = self._state(x)
        t = c_double(t, "t")
        prob, keep = self._problem(contacts, refs, w, w_terminal)
        info = _Info()
        status = self._lib.hkd_mpc_replan(self._model, self._mpc, _dptr(xv), t, C.byref(prob), C.byref(info))
        del keep
        if info.status != status:
            info = _Info(status=status)
        return self._info(info)

    def set_switches(self, use_feedback_warm_start: bool, reuse_multipliers: bool) -> None:
        for name, v in (("use_feedback_warm_start", use_feedback_warm_start), ("reuse_multipliers", reuse_multipliers)):
            if not isinstance(v, (bool, np.bool_)) and v not in (0, 1):
                raise ValueError(f"set_switches: {name} must be true/false or 0/1, got {v!r}")
        status = self._lib.hkd_mpc_set_switches(self._model, self._mpc, int(use_feedback_warm_start),
                                                int(reuse_multipliers))
        if status != 0:
            raise RuntimeError(self.message(status))

    def plan(self) -> Plan | None:
        """A copy of the published plan, or None before the first successful solve."""
        p = _Plan()
        if self._lib.hkd_mpc_get_plan(self._model, self._mpc, C.byref(p)) != 0:
            return None
        N = p.N

        def arr(ptr, shape, dtype=float):
            return np.ctypeslib.as_array(ptr, shape=shape).astype(dtype, copy=True)

        K = arr(p.K, (N, NX * NU)).reshape(N, NX, NU).transpose(0, 2, 1)  # column-major per step -> (u, x)
        return Plan(t0=p.t0, dt=p.dt, contacts=arr(p.contacts, (N + 1, NLEG), int), X=arr(p.X, (N + 1, NX)),
                    U=arr(p.U, (N, NU)), K=np.ascontiguousarray(K), k_ff=arr(p.k_ff, (N, NU)),
                    lambda_td=arr(p.lambda_td, (N, NLEG)), Vx0=arr(p.Vx0, (NX,)))
