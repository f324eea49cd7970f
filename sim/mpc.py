"""Python binding (ctypes) of the C HS-DDP runtime in ``runtime_c/`` (public header ``runtime_c/include/hkd_mpc.h``).

``MPC("a1")`` loads ``build/a1/liba1_hkd.so`` (model + runtime, built by ``make``), creates one solver and exposes
``init``/``replan``/``plan``. Solver errors are not raised: every call returns a :class:`SolveInfo` whose ``status``
is the C enum value and ``status_name`` its name, as the C caller sees it. Python-side shape errors raise
``ValueError`` before anything reaches C.
"""

from __future__ import annotations

import ctypes as C
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from codegen.compiled import BUILD_DIR
from codegen.model import NLEG, NREF, NU, NW, NWT, NX
from codegen.robot import load_robot

Array = NDArray[np.float64]

STATUS_NAMES = (
    "SUCCESS", "MAX_ITERATIONS", "ERR_NULL_ARGUMENT", "ERR_INVALID_SETTINGS", "ERR_BUFFER_TOO_SMALL",
    "ERR_OUT_OF_MEMORY", "ERR_MODEL_MISMATCH", "ERR_BAD_SCHEDULE", "ERR_NONFINITE_INPUT", "ERR_NOT_INITIALIZED",
    "ERR_BAD_TIME", "ERR_MODEL_EVAL", "ERR_REGULARIZATION", "ERR_DIVERGED", "ERR_INVALID_MODEL",
)
STATUS = {name: i for i, name in enumerate(STATUS_NAMES)}
USABLE = (STATUS["SUCCESS"], STATUS["MAX_ITERATIONS"])  # statuses that publish a plan


class Settings(C.Structure):
    """Mirror of ``hkd_settings`` (documented defaults in hkd_mpc.h)."""

    _fields_ = [
        ("N", C.c_int), ("dt", C.c_double), ("ground", C.c_double), ("barrier_eps", C.c_double),
        ("barrier_delta", C.c_double), ("max_iterations", C.c_int), ("replan_iterations", C.c_int),
        ("cost_tolerance", C.c_double), ("al_inner_tolerance", C.c_double), ("constraint_tolerance", C.c_double),
        ("sigma_init", C.c_double), ("sigma_growth", C.c_double), ("sigma_max", C.c_double),
        ("penalty_threshold", C.c_double),
        ("reg_init", C.c_double), ("reg_min", C.c_double), ("reg_floor", C.c_double), ("reg_max", C.c_double),
        ("reg_increase", C.c_double), ("reg_decrease", C.c_double), ("ls_shrink", C.c_double),
        ("ls_min_step", C.c_double), ("ls_armijo", C.c_double), ("state_bound", C.c_double),
        ("exact_touchdown_hessian", C.c_int), ("eliminate_inactive", C.c_int), ("sparse_kernels", C.c_int),
        ("use_feedback_warm_start", C.c_int), ("reuse_multipliers", C.c_int), ("generated_q_function", C.c_int),
    ]

    def as_dict(self) -> dict:
        return {name: getattr(self, name) for name, _ in self._fields_}


class _Problem(C.Structure):
    _fields_ = [("n_nodes", C.c_int), ("contacts", C.POINTER(C.c_int)), ("refs", C.POINTER(C.c_double)),
                ("w", C.POINTER(C.c_double)), ("w_terminal", C.POINTER(C.c_double))]


class _Info(C.Structure):
    _fields_ = [("status", C.c_int), ("iterations", C.c_int), ("al_updates", C.c_int),
                ("line_search_failures", C.c_int), ("cost", C.c_double), ("merit", C.c_double),
                ("max_violation", C.c_double), ("regularization", C.c_double),
                ("regularization_retries", C.c_long), ("solve_time", C.c_double),
                ("time_derivatives", C.c_double), ("time_backward", C.c_double), ("time_forward", C.c_double),
                ("flops_backward", C.c_long)]


class _Plan(C.Structure):
    _fields_ = [("N", C.c_int), ("dt", C.c_double), ("t0", C.c_double), ("contacts", C.POINTER(C.c_int)),
                ("X", C.POINTER(C.c_double)), ("U", C.POINTER(C.c_double)), ("K", C.POINTER(C.c_double)),
                ("k_ff", C.POINTER(C.c_double)), ("lambda_td", C.POINTER(C.c_double)),
                ("Vx0", C.POINTER(C.c_double))]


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
        return STATUS_NAMES[self.status] if 0 <= self.status < len(STATUS_NAMES) else f"UNKNOWN({self.status})"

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
    """One HS-DDP solver for one robot. ``settings`` keys override the C defaults (see ``Settings``).

    ``model``: address of another ``hkd_model`` to solve with this library's runtime (tests use a hand-made
    linear-quadratic model); by default the robot's generated ``<robot>_model()``."""

    def __init__(self, robot: str, library: Path | None = None, model: int | None = None, **settings):
        self.robot = load_robot(robot)
        name = self.robot.name
        path = Path(library) if library else BUILD_DIR / name / f"lib{name}_hkd.so"
        if not path.is_file():
            raise FileNotFoundError(f"{path} not found: build it with `make ROBOT={name}`")
        lib = self._lib = C.CDLL(str(path))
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
            if key not in dict(Settings._fields_):
                raise TypeError(f"MPC: unknown setting {key!r}; known: {[f for f, _ in Settings._fields_]}")
            setattr(self.settings, key, value)
        self._mpc = C.c_void_p()
        status = lib.hkd_mpc_new(self._model, C.byref(self.settings), C.byref(self._mpc))
        if status != 0:
            raise ValueError(f"hkd_mpc_new: {STATUS_NAMES[status]}: {self.message(status)} "
                             f"(settings {self.settings.as_dict()})")
        self.N = int(self.settings.N)
        self.memory_bytes = int(lib.hkd_mpc_memory_size(self._model, C.byref(self.settings)))

    def __del__(self):
        mpc = getattr(self, "_mpc", None)
        if mpc:
            self._lib.hkd_mpc_free(mpc)
            self._mpc = None

    def message(self, status: int) -> str:
        return self._lib.hkd_status_message(int(status)).decode()

    # ---- problem marshalling -----------------------------------------------------------------------------------
    def _problem(self, contacts: ArrayLike, refs: ArrayLike, w: ArrayLike, w_terminal: ArrayLike):
        c = np.ascontiguousarray(np.asarray(contacts), dtype=np.intc)
        if c.ndim != 2 or c.shape[1] != NLEG:
            raise ValueError(f"contacts: need shape (n_nodes, 4), got {c.shape}")
        r = np.ascontiguousarray(refs, dtype=float)
        if r.shape != (c.shape[0], NREF):
            raise ValueError(f"refs: need shape ({c.shape[0]}, {NREF}) to match contacts, got {r.shape}")
        wv = np.ascontiguousarray(w, dtype=float).ravel()
        wt = np.ascontiguousarray(w_terminal, dtype=float).ravel()
        if wv.size != NW or wt.size != NWT:
            raise ValueError(f"w needs {NW} and w_terminal {NWT} entries, got {wv.size} and {wt.size}")
        keep = (c, r, wv, wt)  # the buffers the pointers below point into: the caller holds them across the C call
        prob = _Problem(c.shape[0], c.ctypes.data_as(C.POINTER(C.c_int)), _dptr(r), _dptr(wv), _dptr(wt))
        return prob, keep

    def _info(self, info: _Info) -> SolveInfo:
        values = {name: getattr(info, name) for name, _ in _Info._fields_}
        return SolveInfo(message=self.message(info.status), **values)

    @staticmethod
    def _state(x: ArrayLike) -> np.ndarray:
        v = np.ascontiguousarray(x, dtype=float).ravel()
        if v.size != NX:
            raise ValueError(f"state must have {NX} entries, got {v.size}")
        return v

    # ---- API ---------------------------------------------------------------------------------------------------
    def init(self, x0: ArrayLike, t: float, contacts: ArrayLike, refs: ArrayLike, w: ArrayLike,
             w_terminal: ArrayLike, u_guess: ArrayLike | None = None) -> SolveInfo:
        x = self._state(x0)
        prob, keep = self._problem(contacts, refs, w, w_terminal)
        ug = None
        if u_guess is not None:
            ug = np.ascontiguousarray(u_guess, dtype=float)
            if ug.shape != (self.N, NU):
                raise ValueError(f"u_guess: need shape ({self.N}, {NU}), got {ug.shape}")
        info = _Info()
        status = self._lib.hkd_mpc_init(self._model, self._mpc, _dptr(x), float(t), C.byref(prob),
                                        _dptr(ug) if ug is not None else None, C.byref(info))
        del keep
        if info.status != status:  # early input errors return before filling info
            info = _Info(status=status)
        return self._info(info)

    def replan(self, x: ArrayLike, t: float, contacts: ArrayLike, refs: ArrayLike, w: ArrayLike,
               w_terminal: ArrayLike) -> SolveInfo:
        xv = self._state(x)
        prob, keep = self._problem(contacts, refs, w, w_terminal)
        info = _Info()
        status = self._lib.hkd_mpc_replan(self._model, self._mpc, _dptr(xv), float(t), C.byref(prob), C.byref(info))
        del keep
        if info.status != status:
            info = _Info(status=status)
        return self._info(info)

    def set_switches(self, use_feedback_warm_start: bool, reuse_multipliers: bool) -> None:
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
