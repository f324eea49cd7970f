"""Numbers, names and paths as the importer writes them: into the URDF it edits, robot.toml, messages and the
import report."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _num(v: float) -> str:
    return repr(0.0 if v == 0 else float(v))


def _fmt(v) -> str:
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_fmt(e) for e in v) + "]"
    f = float(v)
    return repr(0.0 if f == 0 else f)


def _g(v, digits: int = 4) -> str:
    """A short number for the report."""
    if isinstance(v, (list, tuple, np.ndarray)):
        return "(" + ", ".join(_g(e, digits) for e in v) + ")"
    return f"{float(v):.{digits}g}" if abs(float(v)) >= 1e-12 else "0"


def _shorten(names: list[str], n: int = 8) -> str:
    return ", ".join(names[:n]) + (f", ... ({len(names)} in all)" if len(names) > n else "")


_TOML_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_str(s: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped; a lone surrogate (from a file name
    that is not UTF-8) becomes U+FFFD, which TOML, unlike the surrogate, can hold."""
    out = []
    for c in s:
        if c in _TOML_ESCAPES:
            out.append(_TOML_ESCAPES[c])
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04x}")
        elif 0xD800 <= ord(c) <= 0xDFFF:
            out.append("\ufffd")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def _comment_text(s: str) -> str:
    """Text safe inside a one-line TOML comment: non-printable characters (newlines too) written as escapes."""
    return "".join(c if c.isprintable() else c.encode("unicode_escape", errors="backslashreplace").decode("ascii")
                   for c in s)


def _shown(p: Path) -> str:
    """A path as the user would type it: relative to the working directory when it lies below it."""
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except (ValueError, OSError):
        return str(p)
