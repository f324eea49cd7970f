"""Binding of a robot's generated model (ctypes, ABI only: no compiler or CasADi at import time).

``CompiledModel(name)`` loads ``build/<name>/lib<name>_hkd.so`` (built by ``make ROBOT=<name>``), calls the
CasADi-generated functions directly through their C calling convention, and reads the robot constants the
generated ``<name>_model()`` table holds (mass, inertia, standing pose, limits)."""

from __future__ import annotations

import ctypes as C
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from .abi import FUNCTIONS, NLEG, NU, NX, STRUCTS
from .paths import shared_library
from .validate import real_array

_dptr = C.POINTER(C.c_double)


class CFunction:
    """One generated function ``<robot>_<name>``: dense inputs in, dense (column-major) outputs out; sparse outputs
    are scattered from their nonzeros."""

    def __init__(self, lib: C.CDLL, symbol: str):
        self.symbol = symbol
        self._eval = getattr(lib, symbol)
        self._eval.restype = C.c_int
        self._eval.argtypes = [C.POINTER(C.c_void_p), C.POINTER(C.c_void_p), C.POINTER(C.c_int), _dptr, C.c_int]
        n_in, n_out = getattr(lib, f"{symbol}_n_in"), getattr(lib, f"{symbol}_n_out")
        n_in.restype = n_out.restype = C.c_int
        sp_in, sp_out = getattr(lib, f"{symbol}_sparsity_in"), getattr(lib, f"{symbol}_sparsity_out")
        sp_in.restype = sp_out.restype = C.POINTER(C.c_int)
        sp_in.argtypes = sp_out.argtypes = [C.c_int]
        self.shape_in = [self._shape(sp_in(i), dense_only=True)[0] for i in range(n_in())]
        outs = [self._shape(sp_out(i)) for i in range(n_out())]
        self.shape_out = [shp for shp, _ in outs]
        # sparse outputs: (column-major flat indices of the nonzeros, buffer the C code writes them into)
        self._sparse = {i: (idx, np.zeros(idx.size)) for i, (_, idx) in enumerate(outs) if idx is not None}
        work = getattr(lib, f"{symbol}_work")
        work.argtypes = [C.POINTER(C.c_int)] * 4
        sz = [C.c_int() for _ in range(4)]
        if work(*[C.byref(v) for v in sz]) != 0:
            raise RuntimeError(f"{symbol}_work failed")
        sz_arg, sz_res, sz_iw, sz_w = (v.value for v in sz)
        self._arg = (C.c_void_p * max(sz_arg, 1))()  # raw addresses: much cheaper than ctypes pointer objects
        self._res = (C.c_void_p * max(sz_res, 1))()
        self._iw = (C.c_int * max(sz_iw, 1))()
        self._w = (C.c_double * max(sz_w, 1))()

    def _shape(self, sp, dense_only: bool = False) -> tuple[tuple[int, int], np.ndarray | None]:
        """(shape, flat column-major indices of the nonzeros or None when dense) of a CasADi pattern."""
        nrow, ncol = sp[0], sp[1]
        if sp[2] == 1:  # CasADi's compact marker for a dense pattern (a CCS colind[0] is always 0)
            return (nrow, ncol), None
        colind = np.array([sp[2 + c] for c in range(ncol + 1)])
        if colind[-1] == nrow * ncol:
            return (nrow, ncol), None
        if dense_only:
            raise RuntimeError(f"{self.symbol}: generated functions must have dense inputs")
        row = np.array([sp[3 + ncol + k] for k in range(colind[-1])], dtype=int)
        col = np.repeat(np.arange(ncol), np.diff(colind))
        return (nrow, ncol), row + nrow * col

    def fast(self, ins: Sequence[np.ndarray], outs: Sequence[np.ndarray]) -> None:
        """Hot-loop call without checks or copies: ``ins``/``outs`` are contiguous float64 arrays of the right
        sizes (column-major for matrices), owned by the caller and reused."""
        for i, v in enumerate(ins):
            self._arg[i] = v.ctypes.data
        for i, v in enumerate(outs):
            self._res[i] = (self._sparse[i][1] if i in self._sparse else v).ctypes.data
        if self._eval(self._arg, self._res, self._iw, self._w, 0) != 0:
            raise RuntimeError(f"{self.symbol} returned an error")
        for i, (idx, nz) in self._sparse.items():  # scatter, like the runtime's hkd_eval
            outs[i][:] = 0.0
            outs[i][idx] = nz

    def __call__(self, *args) -> list[np.ndarray]:
        if len(args) != len(self.shape_in):
            raise TypeError(f"{self.symbol} takes {len(self.shape_in)} inputs, got {len(args)}")
        ins = []
        for i, (a, shp) in enumerate(zip(args, self.shape_in)):
            v = real_array(np.ravel(a, order="F"), (int(np.size(a)),), f"{self.symbol} input {i}", finite=False)
            if v.size != shp[0] * shp[1]:
                raise ValueError(f"{self.symbol} input {i}: expected {shp[0]}x{shp[1]} values, got {v.size}")
            ins.append(v)
        outs = [np.zeros(r * c) for r, c in self.shape_out]
        self.fast(ins, outs)
        return [o.reshape(shp, order="F") if shp[1] > 1 else o for o, shp in zip(outs, self.shape_out)]


def _vec(a, n: int, what: str) -> np.ndarray:
    return real_array(a, (n,), what, finite=False)


def _contact(c: Sequence[int], what: str = "contact") -> np.ndarray:
    v = real_array(c, (NLEG,), what)
    if not np.all((v == 0) | (v == 1)):
        raise ValueError(f"{what} must be a length-4 sequence of 0/1 (FR, FL, RR, RL), got {list(c)}")
    return v


@dataclass(frozen=True)
class ModelConstants:
    """The robot constants of the generated model table (``hkd_model`` in generated/hkd_model.h)."""

    name: str
    mass: float  # kg, the SRB mass
    inertia: np.ndarray  # (3, 3) about the CoM, body axes
    com_in_trunk: np.ndarray  # (3,)
    hip_positions: np.ndarray  # (4, 3) abad joints in the body frame
    q_default: np.ndarray  # (4, 3) standing pose
    q_lower: np.ndarray  # (4, 3)
    q_upper: np.ndarray
    dq_max: np.ndarray
    tau_max: np.ndarray
    armature: np.ndarray  # (4, 3) reflected rotor inertia (kg m^2)
    foot_radius: float
    mu: float
    standing_height: float

    @staticmethod
    def read(lib: C.CDLL, name: str) -> "ModelConstants":
        table = getattr(lib, f"{name}_model")
        table.restype = C.POINTER(STRUCTS["hkd_model_constants"])
        c = table().contents
        legs = {f: np.array(getattr(c, f)[:]).reshape(NLEG, 3)
                for f in ("hip_positions", "q_default", "q_lower", "q_upper", "dq_max", "tau_max", "armature")}
        inertia = np.array(c.inertia[:]).reshape(3, 3, order="F")
        return ModelConstants(name=c.name.decode(), mass=c.mass, inertia=inertia,
                              com_in_trunk=np.array(c.com_in_trunk[:]), foot_radius=c.foot_radius, mu=c.mu,
                              standing_height=c.standing_height, **legs)


class CompiledModel:
    """The generated C model of one robot, callable from Python."""

    FUNCTIONS = FUNCTIONS

    def __init__(self, name: str, library: Path | None = None):
        self.name = name
        self._lib = C.CDLL(str(shared_library(name, library)))
        self.constants = ModelConstants.read(self._lib, name)
        self.fn = {k: CFunction(self._lib, f"{self.name}_{k}") for k in self.FUNCTIONS}

    def step(self, x, u, contact, dt: float = 0.01) -> np.ndarray:
        """x+ = x + dt f(x, u, s), paper eq. (1) with explicit Euler."""
        return self.fn["step"](_vec(x, NX, "x"), _vec(u, NU, "u"), _contact(contact), dt)[0]

    def step_jacobians(self, x, u, contact, dt: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) = (dx+/dx, dx+/du), each 24x24."""
        _, A, B = self.fn["step_derivatives"](_vec(x, NX, "x"), _vec(u, NU, "u"), _contact(contact), dt)
        return A, B

    def foot_position(self, x, leg: int, q) -> np.ndarray:
        """World position of leg ``leg``'s foot-sphere centre for the body pose in x and joint angles q (3,)."""
        if leg not in range(NLEG):
            raise ValueError(f"leg must be 0..3 (FR, FL, RR, RL), got {leg}")
        qa = self.constants.q_default.reshape(-1).copy()
        qa[3 * leg: 3 * leg + 3] = _vec(q, 3, "q")
        base = _vec(x, NX, "x")[0:6]
        return self.fn["foot_positions"](base, qa)[0][3 * leg: 3 * leg + 3]

    def reset(self, x, contact_before, contact_after) -> np.ndarray:
        """Reset maps (2)-(3) for every leg whose contact changes."""
        return self.fn["reset_map"](_vec(x, NX, "x"), _contact(contact_before, "contact_before"),
                                    _contact(contact_after, "contact_after"))[0]

    def reset_jacobian(self, x, contact_before, contact_after) -> np.ndarray:
        return self.fn["reset_map"](_vec(x, NX, "x"), _contact(contact_before, "contact_before"),
                                    _contact(contact_after, "contact_after"))[1]
