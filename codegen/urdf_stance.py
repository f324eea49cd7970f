"""The standing pose: the robot.toml leg chain at given angles, knee branches, and the inferred stance (abad 0, every
foot under its hip joint at one height, on a knee branch inside the joint limits)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .robot import LEG_NAMES
from .urdf_defaults import STAND_EXTENSION
from .urdf_errors import URDFImportError
from .urdf_geometry import _rot
from .urdf_legs import _Leg
from .urdf_report import _Report


def _leg_points(offs, axes, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hip joint, knee joint and foot centre in the trunk frame at joint angles q (the robot.toml chain)."""
    Ra = _rot(axes[0], q[0])
    Rh = Ra @ _rot(axes[1], q[1])
    Rk = Rh @ _rot(axes[2], q[2])
    hip = offs[0] + Ra @ offs[1]
    knee = hip + Rh @ offs[2]
    return hip, knee, knee + Rk @ offs[3]


def knee_branch(offs, axes, q) -> str:
    """'backward' when the knee lies behind the line from the hip joint to the foot (x forward, seen from the side),
    'forward' when in front of it, 'straight' on it."""
    hip, knee, foot = _leg_points(offs, axes, q)
    s = np.cross(foot - hip, knee - hip)[1]
    scale = np.linalg.norm(foot - hip) * np.linalg.norm(knee - hip)
    return "straight" if abs(s) <= 1e-9 * max(scale, 1e-12) else ("backward" if s > 0 else "forward")


def _in_limits(q: float, lo: float, hi: float) -> float | None:
    """q, or q shifted by a full turn, inside [lo, hi]; None if neither."""
    for k in (0, -1, 1, -2, 2):
        v = q + 2 * math.pi * k
        if lo <= v <= hi:
            return v
    return None


def _stand_solutions(offs, axes, z_target: float) -> dict[str, np.ndarray]:
    """Hip and knee angles (abad 0) putting the foot at x = the hip joint's x and z = z_target, per knee branch."""
    hip = offs[0] + offs[1]
    target = np.array([hip[0], z_target])
    grid = np.linspace(-np.pi, np.pi, 73)[:-1]

    def feet(q1s, q2):
        return np.array([_leg_points(offs, axes, (0.0, q1, q2))[2][[0, 2]] for q1 in q1s])

    best: dict[str, tuple[float, float, float]] = {}
    for q2 in grid:
        res = np.linalg.norm(feet(grid, q2) - target, axis=1)
        for k in np.argsort(res)[:3]:
            br = knee_branch(offs, axes, (0.0, grid[k], q2))
            if br != "straight" and (br not in best or res[k] < best[br][0]):
                best[br] = (float(res[k]), float(grid[k]), float(q2))
    out = {}
    for br, (_, q1, q2) in best.items():
        q = _refine_stand(offs, axes, target, np.array([q1, q2]))
        q = (q + np.pi) % (2 * np.pi) - np.pi
        ok = np.linalg.norm(_leg_points(offs, axes, (0.0, *q))[2][[0, 2]] - target) < 1e-9
        if ok and knee_branch(offs, axes, (0.0, *q)) == br:
            out[br] = np.array([0.0, *q])
    return out


def _refine_stand(offs, axes, target: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hip and knee angles from ``q`` by Newton on the two equations (foot x and z), numeric Jacobian, steps capped
    at 0.5 rad."""
    for _ in range(60):
        f0 = _leg_points(offs, axes, (0.0, *q))[2][[0, 2]] - target
        if np.linalg.norm(f0) < 1e-13:
            break
        J = np.empty((2, 2))
        for i in range(2):
            dq = np.zeros(2)
            dq[i] = 1e-7
            J[:, i] = (_leg_points(offs, axes, (0.0, *(q + dq)))[2][[0, 2]] -
                       _leg_points(offs, axes, (0.0, *(q - dq)))[2][[0, 2]]) / 2e-7
        try:
            step = np.linalg.solve(J, -f0)
        except np.linalg.LinAlgError:
            break
        q = q + step * min(1.0, 0.5 / max(np.linalg.norm(step), 1e-300))
    return q


def _infer_stance(legs: dict[str, _Leg], urdf: Path, rep: _Report) -> dict[str, np.ndarray]:
    """Abad 0 and every foot under its hip joint at one common height, STAND_EXTENSION of the shortest leg's reach
    below the lowest hip joint; per leg, the knee branch inside the joint limits (backward if both fit)."""
    def reach(L):
        off, ax = L.offs, L.axes
        return sum(np.linalg.norm(v - (v @ a) * a) for v, a in ((off[2], ax[1]), (off[3], ax[2])))

    z_target = min((L.offs[0] + L.offs[1])[2] for L in legs.values()) - STAND_EXTENSION * min(
        reach(L) for L in legs.values())
    out, why = {}, {}
    for ln, L in legs.items():
        lo, hi = L.lo, L.hi
        fits = {}
        for br, q in _stand_solutions(L.offs, L.axes, z_target).items():
            qs = [_in_limits(float(v), lo[k], hi[k]) for k, v in enumerate(q)]
            if all(v is not None for v in qs):
                fits[br] = np.array(qs)
        if not fits:
            raise URDFImportError(urdf, f"leg {ln}: no standing pose within the joint limits puts the foot under the "
                                  "hip; pass --q-default")
        br = "backward" if "backward" in fits else next(iter(fits))
        out[ln] = fits[br]
        why[ln] = "both branches fit the limits; backward chosen" if len(fits) == 2 else \
            "the only branch inside the joint limits"
    # Round for a readable file, as long as the feet stay level to 0.1 mm.
    for digits in range(3, 13):
        rounded = {ln: np.clip(np.round(q, digits), legs[ln].lo, legs[ln].hi) for ln, q in out.items()}
        z = [_leg_points(legs[ln].offs, legs[ln].axes, q)[2][2] for ln, q in rounded.items()]
        if max(z) - min(z) <= 1e-4:
            break
    for ln in legs:
        legs[ln].branch_why = why[ln]
    return rounded


def choose_stance(model, legs: dict[str, _Leg], q_default, urdf: Path, rep: _Report) -> np.ndarray:
    """Set each leg's standing pose (``q_default``: 3 angles, every leg, or 12; else inferred) and knee branch, every
    angle inside its joint's limits. Returns Pinocchio's configuration at that pose."""
    import pinocchio as pin

    if q_default is not None:
        qs = [float(v) for v in q_default]
        for k, ln in enumerate(LEG_NAMES):
            legs[ln].q = np.array(qs[3 * k:3 * k + 3] if len(qs) == 12 else qs)
            legs[ln].branch_why = "from --q-default"
    else:
        for ln, q in _infer_stance(legs, urdf, rep).items():
            legs[ln].q = q
    q_full = pin.neutral(model)
    for ln, L in legs.items():
        c, qd = L.chain, L.q
        for k in range(3):
            if not L.lo[k] <= qd[k] <= L.hi[k]:
                raise URDFImportError(urdf, f"leg {ln}: default angle {qd[k]} of joint {model.names[c.joints[k]]!r} "
                                      f"outside its limits [{L.lo[k]}, {L.hi[k]}]")
            q_full[model.joints[c.joints[k]].idx_q] = qd[k]
        L.branch = knee_branch(L.offs, L.axes, qd)
    return q_full
