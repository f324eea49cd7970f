"""Input checks of the bindings: every array that goes to C is real, finite, of the right shape, and contact flags
are exactly 0 or 1. A bad input raises ValueError (TypeError for a wrong kind) naming the input and the value,
before anything reaches C."""

from __future__ import annotations

import numbers

import numpy as np

INT32_MAX = 2 ** 31 - 1


def _array(value, what: str) -> np.ndarray:
    try:
        a = np.asarray(value)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{what}: not an array of numbers ({e})") from None
    if a.dtype.kind == "c":
        raise TypeError(f"{what}: complex values are not accepted (dtype {a.dtype})")
    if a.dtype.kind not in "biuf":
        raise TypeError(f"{what}: expected numbers, got dtype {a.dtype}")
    return a


def real_array(value, shape: tuple[int, ...], what: str, finite: bool = True) -> np.ndarray:
    """A C-contiguous float64 copy of ``value`` with exactly ``shape`` (a flat input of the same size is
    reshaped only when ``shape`` is 1-D)."""
    a = _array(value, what)
    if len(shape) == 1 and a.size == shape[0]:
        a = a.reshape(shape)
    if a.shape != shape:
        raise ValueError(f"{what}: need shape {shape}, got {a.shape}")
    out = np.ascontiguousarray(a, dtype=np.float64)
    if finite and not np.all(np.isfinite(out)):
        bad = np.argwhere(~np.isfinite(out))[0]
        raise ValueError(f"{what}: entry {tuple(int(i) for i in bad)} is {out[tuple(bad)]!r}; need finite values")
    return out


def flags(value, columns: int, what: str) -> np.ndarray:
    """Contact flags (n, columns) as C ints without a lossy cast: 0.5, 1.7 or 2**32 + 1 are refused here rather
    than truncated or wrapped (integers the library refuses, such as 2, reach it and come back as a status)."""
    a = _array(value, what)
    if a.ndim != 2 or a.shape[1] != columns:
        raise ValueError(f"{what}: need shape (n_nodes, {columns}), got {a.shape}")
    exact = np.isfinite(a) & (a == np.round(a)) & (np.abs(a) <= INT32_MAX) if a.dtype.kind == "f" else \
        np.abs(a.astype(np.float64)) <= INT32_MAX
    if not np.all(exact):
        bad = tuple(int(i) for i in np.argwhere(~exact)[0])
        raise ValueError(f"{what}: entry {bad} is {a[bad]!r}; flags must be 0 or 1")
    return np.ascontiguousarray(a, dtype=np.intc)


def c_int(value, what: str, low: int = 0, high: int = INT32_MAX) -> int:
    """A Python or numpy integer in [low, high] (a float, a bool or a value that would wrap is refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{what}: must be an integer, got {type(value).__name__} {value!r}")
    if not low <= int(value) <= high:
        raise ValueError(f"{what}: must be in [{low}, {high}], got {value!r}")
    return int(value)


def c_double(value, what: str) -> float:
    """A real number (an integer is fine; bool, complex and strings are refused); finiteness is the C side's."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{what}: must be a real number, got {type(value).__name__} {value!r}")
    return float(value)

