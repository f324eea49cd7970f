"""Gait library and gait composer (paper Sec. III-A).

A motion is data: a list of segments, each naming a gait and its duration, desired height offset, forward and lateral
velocity and yaw rate (``sim/motions/<name>.toml``). Periodic gaits are phase-based (period, duty factor, per-leg
phase offset); ``jump`` (four-leg push-off) and ``flight`` are time-based. :func:`gait_composer` strings the segments
into one contact schedule per leg over time. Leg order FR, FL, RR, RL; 1 = stance.
"""

from __future__ import annotations

import math
import tomllib
from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .ballistics import TOUCHDOWN_OFFSET, apex_height, flight_time, takeoff_velocity

MOTIONS_DIR = Path(__file__).resolve().parent / "motions"


@dataclass(frozen=True)
class Gait:
    """Phase-based gait: leg j is in stance while ((t - t_start) / period + offset_j) mod 1 < duty."""

    name: str
    period: float  # s
    duty: float  # stance fraction of the period
    offsets: tuple[float, float, float, float] = (0, 0, 0, 0)  # FR, FL, RR, RL phase offsets
    fixed: tuple[int, int, int, int] | None = None  # time-based segments: this contact for the whole segment

    def contacts(self, tau: np.ndarray) -> NDArray[np.int_]:
        """(n, 4) contact flags at the times ``tau`` (n,) since the segment started."""
        out = np.zeros((len(tau), 4), dtype=int)
        if self.fixed is not None:
            out[:] = self.fixed
        elif self.duty >= 1.0:
            out[:] = 1
        elif self.duty > 0.0:
            ph = np.mod(np.asarray(tau)[:, None] / self.period + np.asarray(self.offsets)[None, :], 1.0)
            out[:] = ph < self.duty - 1e-9
        return out

    def contact(self, tau: float) -> NDArray[np.int_]:
        return self.contacts(np.array([tau]))[0]

    @property
    def stance_time(self) -> float:
        return self.duty * self.period


# Timings follow the authors' references (the authors' implementation notes): flying trot and bound 0.16 s stance + 0.04 s
# flight; plain trot 0.25 s per pair.
GAITS: dict[str, Gait] = {g.name: g for g in (
    Gait("stand", 1.0, 1.0, (0, 0, 0, 0)),
    Gait("trot", 0.5, 0.5, (0, 0.5, 0.5, 0)),
    Gait("flying_trot", 0.4, 0.4, (0, 0.5, 0.5, 0)),
    Gait("pace", 0.5, 0.5, (0, 0.5, 0, 0.5)),
    Gait("bound", 0.4, 0.4, (0, 0, 0.5, 0.5)),
    Gait("pronk", 0.5, 0.5, (0, 0, 0, 0)),
    # time-based segments
    Gait("jump", 1.0, 1.0, fixed=(1, 1, 1, 1)),  # four-leg push-off for the segment's duration
    Gait("flight", 1.0, 0.0, fixed=(0, 0, 0, 0)),  # all legs in the air
    Gait("diagonal", 1.0, 0.5, fixed=(1, 0, 0, 1)),  # FR + RL stance (mixed-gait hopping)
    Gait("other_diagonal", 1.0, 0.5, fixed=(0, 1, 1, 0)),  # FL + RR stance
)}


class MotionFileError(ValueError):
    """A motion file or segment list is invalid; the message names the file, segment and field."""


@dataclass(frozen=True)
class Segment:
    gait: str
    duration: float  # s
    height_offset: float = 0.0  # desired CoM height relative to the robot's standing CoM height, m
    vx: float = 0.0  # forward velocity (body heading), m/s
    vy: float = 0.0  # lateral velocity, m/s
    yaw_rate: float = 0.0  # rad/s
    apex: float | None = None  # flight: CoM apex relative to the standing CoM height, m (sim/jumps.py)
    distance: float | None = None  # flight: horizontal CoM travel in the air, m
    # flight: CoM height offset (m) at its touchdown; derived for a robot, not read from motion files
    # (sim/jump_check.py, absorbing_touchdowns): 0 (the standing height) unless its landing needs more stroke
    touchdown_offset: float = 0.0
    # flight: the largest upward CoM acceleration (m/s^2) its landing's rise may ask, derived for a robot like
    # touchdown_offset (sim/jump_check.py, landing_acceleration); 0: no limit
    landing_acceleration: float = 0.0


SEGMENT_FIELDS = {"gait": str, "duration": float, "height_offset": float, "vx": float, "vy": float,
                  "yaw_rate": float, "apex": float, "distance": float}
# Ranges of the numeric fields: far beyond any legged robot, tight enough that a typo (1e300 s, 50 m/s) is caught.
SEGMENT_RANGES = {"duration": (0.0, 3600.0), "height_offset": (-1.0, 1.0), "vx": (-10.0, 10.0),
                  "vy": (-10.0, 10.0), "yaw_rate": (-10.0, 10.0), "apex": (-1.0, 2.0), "distance": (-10.0, 10.0)}
MAX_MOTION_DURATION = 3600.0  # s, the whole motion
MAX_SEGMENTS = 10000


@dataclass(frozen=True)
class Motion:
    """Segments laid end to end from t = 0; after the last one its gait and commands continue.

    A periodic gait's phase runs from ``phase_starts[i]``: the segment's start, or, where the previous segment has
    the same periodic gait (a speed change within a bound), the previous one's phase origin, so the legs keep their
    rhythm across the change instead of restarting it (restarting cut a bound's swing to 0.04 s)."""

    name: str
    segments: tuple[Segment, ...]
    starts: tuple[float, ...] = field(init=False)
    phase_starts: tuple[float, ...] = field(init=False)

    def __post_init__(self) -> None:
        t, starts, phase_starts = 0.0, [], []
        for i, s in enumerate(self.segments):
            starts.append(t)
            continues = i > 0 and s.gait == self.segments[i - 1].gait and GAITS[s.gait].fixed is None
            phase_starts.append(phase_starts[-1] if continues else t)
            t += s.duration
        object.__setattr__(self, "starts", tuple(starts))
        object.__setattr__(self, "phase_starts", tuple(phase_starts))

    @property
    def duration(self) -> float:
        return self.starts[-1] + self.segments[-1].duration

    def index(self, t: float) -> int:
        return max(0, min(len(self.segments) - 1, bisect_right(self.starts, t + 1e-9) - 1))

    def segment(self, t: float) -> Segment:
        return self.segments[self.index(t)]

    def contact(self, t: float) -> NDArray[np.int_]:
        i = self.index(t)
        return GAITS[self.segments[i].gait].contact(t - self.phase_starts[i])

    def indices(self, t0: float, n_nodes: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(sample times t0 + (k + 1/2) dt, index of the segment active at each), the vectorised :meth:`index`."""
        t = t0 + (np.arange(n_nodes) + 0.5) * dt
        seg = np.clip(np.searchsorted(np.asarray(self.starts), t + 1e-9, side="right") - 1, 0, len(self.segments) - 1)
        return t, seg

    def commands(self) -> np.ndarray:
        """(segments, 4) [vx, vy, yaw_rate, height_offset] of every segment."""
        return np.array([[s.vx, s.vy, s.yaw_rate, s.height_offset] for s in self.segments])

    def schedule(self, t0: float, n_nodes: int, dt: float) -> NDArray[np.int_]:
        """(n_nodes, 4) contact flags of the steps starting at t0 + k dt (sampled mid-step)."""
        t, seg = self.indices(t0, n_nodes, dt)
        out = np.zeros((n_nodes, 4), dtype=int)
        for i in np.unique(seg):
            rows = seg == i
            out[rows] = GAITS[self.segments[i].gait].contacts(t[rows] - self.phase_starts[i])
        return out

    def stance_time(self, t: float) -> float:
        """Nominal stance duration of the gait active at t (for the Raibert heuristic)."""
        seg = self.segment(t)
        g = GAITS[seg.gait]
        if g.fixed is not None:
            return seg.duration
        return g.stance_time if 0.0 < g.duty < 1.0 else 0.2


def ballistic_flight(d: dict, before: Segment | None, where: str, before_where: str = "the segment before") -> dict:
    """A flight segment's fields resolved by ballistics (sim/ballistics.py: the CoM is in free fall): it takes off
    at the height of the segment before it (the push), h_to, and touches down at the standing height. The user
    gives ``apex`` (T follows) or ``duration`` (the apex follows), and ``distance`` (vx = distance / T) or ``vx``."""
    if before is None:
        raise MotionFileError(f"{where}: a flight needs a segment before it (the push it takes off from)")
    if "height_offset" in d and d["height_offset"] != 0.0:
        raise MotionFileError(f"{where}: field 'height_offset' does not apply to a flight: its height is ballistic "
                              f"from the take-off; give 'apex' or 'duration'")
    h_to = before.height_offset
    if before.vx != 0.0 and before.gait in ("jump", "stand"):
        raise MotionFileError(f"{before_where}: field 'vx' = {before.vx:g}: the push before a flight ramps to the "
                              f"flight's speed; give the speed in the flight ('distance' or 'vx'), not in the push")
    if d.get("apex") is not None:
        if "duration" in d:
            raise MotionFileError(f"{where}: give the flight's 'apex' or its 'duration', not both: each fixes the "
                                  f"other (free fall from the take-off height)")
        if d["apex"] <= max(h_to, TOUCHDOWN_OFFSET):
            raise MotionFileError(f"{where}: field 'apex' = {d['apex']:g} m must be above the take-off height "
                                  f"(the push segment's height_offset, {h_to:g} m) and the standing height (0)")
        d["duration"] = flight_time(d["apex"], h_to)
    else:
        if takeoff_velocity(d["duration"], h_to) < 0:
            raise MotionFileError(f"{where}: a {d['duration']:g} s flight from {h_to:g} m is a drop, not a jump; "
                                  f"make it longer or take off lower")
        d["apex"] = apex_height(d["duration"], h_to)
    if d.get("distance") is not None:
        if "vx" in d:
            raise MotionFileError(f"{where}: give the flight's 'distance' or its 'vx', not both")
        d["vx"] = d["distance"] / d["duration"]
    else:
        d["distance"] = d.get("vx", 0.0) * d["duration"]
    d["height_offset"] = h_to
    return d


def gait_composer(segments, name: str = "motion", source: str = "<segments>") -> Motion:
    """Validate ``segments`` (Segment objects or dicts with the SEGMENT_FIELDS keys) and compose a Motion."""
    out = []
    if not isinstance(segments, (list, tuple)) or not segments:
        raise MotionFileError(f"{source}: segments must be a non-empty list of tables, got {segments!r:.80}")
    if len(segments) > MAX_SEGMENTS:
        raise MotionFileError(f"{source}: {len(segments)} segments; at most {MAX_SEGMENTS}")
    for i, s in enumerate(segments):
        derived = {}
        if isinstance(s, Segment):
            d = {k: v for k, v in s.__dict__.items() if v is not None}  # a non-flight's apex, distance: unset
            for key in ("touchdown_offset", "landing_acceleration"):  # a robot's, not a file's (Segment)
                derived[key] = d.pop(key)
        elif isinstance(s, dict):
            d = dict(s)
        else:
            raise MotionFileError(f"{source}: segment {i}: expected a table, got {type(s).__name__}")
        unknown = set(d) - set(SEGMENT_FIELDS)
        if unknown:
            raise MotionFileError(f"{source}: segment {i}: unknown field(s) {sorted(unknown)}; "
                                  f"known: {sorted(SEGMENT_FIELDS)}")
        if "gait" not in d:
            raise MotionFileError(f"{source}: segment {i}: missing field 'gait'")
        if not isinstance(d["gait"], str) or d["gait"] not in GAITS:
            raise MotionFileError(f"{source}: segment {i}: gait {d['gait']!r} unknown; known: {sorted(GAITS)}")
        if d["gait"] != "flight":
            for key in ("apex", "distance"):
                if d.get(key) is not None:
                    raise MotionFileError(f"{source}: segment {i}: field {key!r} belongs to a flight segment, "
                                          f"not to {d['gait']!r}")
        if "duration" not in d and not (d["gait"] == "flight" and d.get("apex") is not None):
            raise MotionFileError(f"{source}: segment {i}: missing field 'duration'"
                                  + (" (or 'apex')" if d["gait"] == "flight" else ""))
        for key, typ in SEGMENT_FIELDS.items():
            if key in d and typ is float:
                v = d[key]
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise MotionFileError(f"{source}: segment {i}: field {key!r} must be a finite number, got {v!r}")
                d[key] = float(v)
        if d.get("duration", 1.0) <= 0:
            raise MotionFileError(f"{source}: segment {i}: field 'duration' must be > 0, got {d['duration']}")
        for key, (low, high) in SEGMENT_RANGES.items():
            if d.get(key) is not None and not low <= d[key] <= high:
                raise MotionFileError(f"{source}: segment {i}: field {key!r} must be in [{low}, {high}], got {d[key]}")
        if d["gait"] == "flight" and not (isinstance(s, Segment) and s.apex is not None):  # not yet resolved
            d = ballistic_flight(d, out[-1] if out else None, f"{source}: segment {i}", f"{source}: segment {i - 1}")
        out.append(Segment(**d, **derived))
    total = sum(seg.duration for seg in out)
    if total > MAX_MOTION_DURATION:
        raise MotionFileError(f"{source}: the segments last {total:g} s; at most {MAX_MOTION_DURATION:g} s")
    return Motion(name=name, segments=tuple(out))


def list_motions() -> list[str]:
    return sorted(p.stem for p in MOTIONS_DIR.glob("*.toml"))


def load_motion(name_or_path: str | Path) -> Motion:
    """A motion by name (``sim/motions/<name>.toml``) or path. The file has ``[[segments]]`` tables."""
    p = Path(name_or_path)
    if not p.suffix:
        p = MOTIONS_DIR / f"{name_or_path}.toml"
    if not p.is_file():
        raise MotionFileError(f"{p}: no such motion file; available: {', '.join(list_motions())}")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise MotionFileError(f"{p}: not a text file (not UTF-8)") from None
    except OSError as e:
        raise MotionFileError(f"{p}: cannot read: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise MotionFileError(f"{p}: not valid TOML: {e}") from None
    if "segments" not in data:
        raise MotionFileError(f"{p}: missing [[segments]]")
    unknown = set(data) - {"segments"}
    if unknown:
        raise MotionFileError(f"{p}: unknown top-level field(s) {sorted(unknown)}; a motion file has [[segments]]")
    return gait_composer(data["segments"], name=p.stem, source=str(p))
