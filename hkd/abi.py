"""The C ABI, read once from ``generated/hkd_abi.json`` (emitted by ``codegen/abi.py``): sizes, vector layouts,
status names and ctypes mirrors of the structs that cross the boundary. ``tests/test_abi.py`` checks the file
against the C headers."""

from __future__ import annotations

import ctypes as C
import json

from codegen.layout import Segment, VectorLayout

from .paths import ABI_FILE

_ABI = json.loads(ABI_FILE.read_text())


def _layout(key: str) -> VectorLayout:
    """One vector's layout as the file states it (``REF.foothold.leg(j)``, ``X.theta.slice``, ...)."""
    spec = _ABI["layouts"][key]
    return VectorLayout(spec["macro"], tuple(Segment(n, o, s, p) for n, o, s, p in spec["segments"]))


LEGS: tuple[str, ...] = tuple(_ABI["legs"])
GRAVITY: float = float(_ABI["gravity"])  # m/s^2, the model's
SIZES: dict[str, int] = dict(_ABI["sizes"])
NX, NU, NB, NLEG, NREF = SIZES["NX"], SIZES["NU"], SIZES["NB"], SIZES["NLEG"], SIZES["NREF"]
NW, NWT, NMODE, NKEPT = SIZES["NW"], SIZES["NWT"], SIZES["NMODE"], SIZES["NKEPT"]
X, U, REF, W, WT = (_layout(k) for k in ("x", "u", "ref", "w", "w_terminal"))
STATUS_NAMES: tuple[str, ...] = tuple(_ABI["status_names"])
STATUS = {name: i for i, name in enumerate(STATUS_NAMES)}
USABLE = tuple(STATUS[s] for s in _ABI["usable_statuses"])  # statuses that publish a plan
FUNCTIONS: tuple[str, ...] = tuple(_ABI["functions"])  # the dispatch table, in order

_SCALARS = {"int": C.c_int, "long": C.c_long, "double": C.c_double, "size_t": C.c_size_t,
            "const int*": C.POINTER(C.c_int), "const double*": C.POINTER(C.c_double), "const char*": C.c_char_p}


def _ctype(spec: str, structs: dict[str, type]):
    base, _, count = spec.partition("[")
    t = structs[base] if base in structs else _SCALARS[base]
    return t * int(count.rstrip("]")) if count else t


def _structures() -> dict[str, type]:
    out: dict[str, type] = {}
    for name, fields in _ABI["structs"].items():  # in dependency order: a nested struct comes first
        out[name] = type(name, (C.Structure,), {"_fields_": [(f, _ctype(t, out)) for f, t in fields]})
    return out


STRUCTS = _structures()
STRUCT_PREFIX_OF: dict[str, str] = dict(_ABI["struct_prefix_of"])


def status_name(status: int) -> str:
    return STATUS_NAMES[status] if 0 <= status < len(STATUS_NAMES) else f"UNKNOWN({status})"
