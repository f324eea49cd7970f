"""Legs, found by structure in Pinocchio's model: four serial chains of three revolute joints off the root link,
sorted into FR, FL, RR, RL, folded into trunk axes at the zero pose, with per-joint limits and a foot each."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .robot import JOINT_LIMIT_MAX, LEG_NAMES
from .urdf_checks import _Checked
from .urdf_defaults import DEFAULT_FOOT_RADIUS_FRACTION, UNLIMITED_RANGE
from .urdf_errors import URDFImportError
from .urdf_meshes import _collisions, _points_in_link
from .urdf_report import _Report
from .urdf_text import _g


@dataclass
class _Foot:
    """A leg's foot sphere: its centre in the knee joint's frame, the link it hangs on, and whether the MJCF needs
    a new foot body (the sphere centre is not a link origin)."""

    centre: np.ndarray  # in the knee joint frame
    link: str  # the link whose frame holds the centre
    local: np.ndarray  # the centre in that link's frame
    radius: float | None  # the URDF sphere's, if any
    frame: int | None  # Pinocchio frame of ``link``
    how: str  # for the report
    sphere: ET.Element | None = None  # the URDF <collision> holding the sphere
    name: str = ""  # the foot body in the MJCF and robot.toml


@dataclass
class _LegChain:
    joints: list[int]  # pinocchio joint ids, abad -> hip -> knee
    foot: _Foot


_REVOLUTE = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


def _axis(jmodel) -> np.ndarray:
    short = jmodel.shortname()
    if short in _REVOLUTE:
        return np.array(_REVOLUTE[short])
    if short == "JointModelRevoluteUnaligned":
        a = np.array(jmodel.extract().axis, dtype=float)
        return a / np.linalg.norm(a)
    raise ValueError(short)


def _find_foot(model, knee: int, links: dict[str, ET.Element], urdf: Path, package_dirs, use_meshes) -> _Foot:
    """The sphere collision farthest from the knee joint on a link the knee moves; else the deepest link frame
    there; else the far end of the knee link's collision geometry."""
    frames = [i for i, f in enumerate(model.frames) if f.parentJoint == knee and str(f.type) == "BODY"]
    spheres = []
    for i in frames:
        f = model.frames[i]
        for c in _collisions(links.get(f.name, ET.Element("link"))):
            if c.kind == "sphere":
                p = f.placement.rotation @ c.xyz + f.placement.translation if np.any(c.xyz) else \
                    np.array(f.placement.translation)
                spheres.append((np.linalg.norm(p), i, c, p))
    if spheres and max(s[0] for s in spheres) > 1e-6:
        _, i, c, p = max(spheres, key=lambda s: s[0])
        return _Foot(p, model.frames[i].name, c.xyz, float(c.geometry.get("radius")), i,
                     f"sphere collision of link {model.frames[i].name!r}", sphere=c.elem)
    deep = [(np.linalg.norm(model.frames[i].placement.translation), i) for i in frames]
    if deep and max(deep)[0] > 1e-6:
        i = max(deep)[1]
        return _Foot(np.array(model.frames[i].placement.translation), model.frames[i].name, np.zeros(3), None, i,
                     f"origin of link {model.frames[i].name!r}, no sphere collision")
    if not frames:
        raise URDFImportError(urdf, f"no link found below joint {model.names[knee]!r}")
    return _foot_at_link_end(model, knee, frames[0], links, urdf, package_dirs, use_meshes)


def _foot_at_link_end(model, knee: int, i: int, links: dict[str, ET.Element], urdf: Path, package_dirs,
                      use_meshes) -> _Foot:
    """No foot link: the far end of the knee link's collision geometry (frame ``i``), along the line from the knee
    joint through the geometry's centre."""
    f = model.frames[i]
    pts = []
    for c in _collisions(links.get(f.name, ET.Element("link"))):
        if c.kind == "mesh" and not use_meshes:
            continue
        pts.append(_points_in_link(c, urdf, package_dirs, f"the foot at the end of link {f.name!r}"))
    if not pts:
        raise URDFImportError(urdf, f"no foot below joint {model.names[knee]!r}: no link with an offset and no "
                              f"collision geometry on link {f.name!r} to find the end of the leg")
    P = np.vstack(pts) @ np.asarray(f.placement.rotation).T + np.asarray(f.placement.translation)
    mid = (P.min(axis=0) + P.max(axis=0)) / 2
    if np.linalg.norm(mid) < 1e-6:
        raise URDFImportError(urdf, f"no foot below joint {model.names[knee]!r}: the collision geometry of link "
                              f"{f.name!r} is centred on the joint")
    d = mid / np.linalg.norm(mid)
    end = d * float(np.max(P @ d))
    local = np.asarray(f.placement.rotation).T @ (end - np.asarray(f.placement.translation))
    return _Foot(end, f.name, local, None, i, f"end of link {f.name!r} (its collision geometry; no foot link)")


def _check_joint_kinds(model, urdf: Path) -> None:
    """Twelve joints, all revolute."""
    if model.nv != 18 or model.njoints != 14:
        names = [model.names[i] for i in range(2, model.njoints)]
        raise URDFImportError(urdf, f"expected 12 revolute joints (a quadruped), found {model.nv - 6}: {names}")
    for j in range(2, model.njoints):
        try:
            _axis(model.joints[j])
        except ValueError:
            raise URDFImportError(
                urdf, f"joint {model.names[j]!r} is {model.joints[j].shortname()}, only revolute joints are supported"
            ) from None


def _find_legs(model, links, urdf: Path, package_dirs, use_meshes) -> list[_LegChain]:
    _check_joint_kinds(model, urdf)
    children: dict[int, list[int]] = {}
    for j in range(2, model.njoints):
        children.setdefault(model.parents[j], []).append(j)
    roots = children.get(1, [])
    if len(roots) != 4:
        raise URDFImportError(urdf, f"expected 4 legs attached to the root link, found {len(roots)} joints there: "
                              f"{[model.names[j] for j in roots]}")
    legs = []
    for a in roots:
        chain = [a]
        while len(chain) < 4 and len(children.get(chain[-1], [])) == 1:
            chain.append(children[chain[-1]][0])
        if len(chain) != 3 or children.get(chain[-1]):
            raise URDFImportError(urdf, f"leg starting at joint {model.names[a]!r} is not a serial chain of 3 "
                                  f"revolute joints: {[model.names[j] for j in chain]}")
        for j in chain:
            if model.inertias[j].mass <= 0:
                raise URDFImportError(urdf, f"the link moved by joint {model.names[j]!r} has no mass/inertia")
        legs.append(_LegChain(chain, _find_foot(model, chain[-1], links, urdf, package_dirs, use_meshes)))
    return legs


def _by_corner(model, chains: list[_LegChain], urdf: Path) -> dict[str, _LegChain]:
    """The legs sorted into FR, FL, RR, RL by where their abad joints sit."""
    by_corner = {}
    for c in chains:
        p = model.jointPlacements[c.joints[0]].translation
        corner = ("F" if p[0] > 0 else "R") + ("L" if p[1] > 0 else "R")
        if abs(p[0]) < 1e-6 or abs(p[1]) < 1e-6 or corner in by_corner:
            raise URDFImportError(urdf, f"cannot map legs to FR, FL, RR, RL: abad joint {model.names[c.joints[0]]!r}"
                                  f" at {p.tolist()}")
        by_corner[corner] = c
    return by_corner


def link_inertials(model, chain: _LegChain) -> tuple[np.ndarray, np.ndarray]:
    """(masses (3,), CoMs (3, 3)) of what each leg joint moves on its own (Pinocchio's joint inertia: the link and
    the fixed links under it, such as the foot), each CoM relative to its joint in trunk axes at q = 0, folded as
    :func:`_fold` folds the offsets."""
    R = np.eye(3)
    masses, coms = [], []
    for j in chain.joints:
        R = R @ np.asarray(model.jointPlacements[j].rotation)
        masses.append(float(model.inertias[j].mass))
        coms.append(R @ np.asarray(model.inertias[j].lever))
    return np.array(masses), np.array(coms)


def _fold(model, chain: _LegChain) -> tuple[list[np.ndarray], list[np.ndarray], bool]:
    """Offsets [hip_in_trunk, thigh, knee, foot] and axes [abad, hip, knee], all in trunk axes at q = 0 (each
    joint's frame taken parallel to the trunk's): exact for a serial chain of revolute joints. Also whether a
    rotation had to be folded in. With unrotated joint frames the numbers are the URDF's, bit for bit."""
    R = np.eye(3)
    offs, axes = [], []
    rotated = False
    for j in chain.joints:
        M = model.jointPlacements[j]
        rotated |= not np.array_equal(np.asarray(M.rotation), np.eye(3))
        offs.append(R @ np.asarray(M.translation))
        R = R @ np.asarray(M.rotation)
        axes.append(R @ _axis(model.joints[j]))
    offs.append(R @ chain.foot.centre)
    return offs, axes, rotated


def _q_limits_per_joint(q_limits) -> list[tuple[float, float]] | None:
    if q_limits is None:
        return None
    flat = [float(v) for v in np.ravel(q_limits)]
    return [(flat[0], flat[1]), (flat[2], flat[3]), (flat[4], flat[5])]


def _leg_limits(model, checked: _Checked, c: _LegChain, q_limits, rep: _Report, urdf: Path, ln: str):
    iq = [model.joints[j].idx_q for j in c.joints]
    iv = [model.joints[j].idx_v for j in c.joints]
    lo, hi = model.lowerPositionLimit[iq].copy(), model.upperPositionLimit[iq].copy()
    dq, tau = model.velocityLimit[iv].copy(), model.effortLimit[iv].copy()
    given = _q_limits_per_joint(q_limits)
    for k, j in enumerate(c.joints):
        jn = model.names[j]
        jl = checked.joint_limits.get(jn)
        if jl is not None and (jl.lower is None or jl.upper is None):
            sub = given[k] if given is not None else (-UNLIMITED_RANGE, UNLIMITED_RANGE)
            lo[k] = jl.lower if jl.lower is not None else sub[0]
            hi[k] = jl.upper if jl.upper is not None else sub[1]
            if not lo[k] < hi[k]:  # one side given and beyond the substitute: a full turn from it
                if jl.lower is None:
                    lo[k] = max(hi[k] - 2 * math.pi, -JOINT_LIMIT_MAX)
                else:
                    hi[k] = min(lo[k] + 2 * math.pi, JOINT_LIMIT_MAX)
            how = "--q-limits" if given is not None else "+-pi, one full turn"
            rep.limits.append((jn, f"URDF {jl.text}: unlimited{'' if jl.kind == 'continuous' else ' beyond +-2 pi'}"
                                   f"; robot.toml [{_g(lo[k], 6)}, {_g(hi[k], 6)}] ({how})"))
        if not (np.isfinite(lo[k]) and np.isfinite(hi[k]) and abs(lo[k]) < 1e100 and abs(hi[k]) < 1e100
                and lo[k] < hi[k]):
            raise URDFImportError(urdf, f"joint {jn!r} has no position limits (<limit lower upper>)")
        if not (0 < dq[k] < 1e100 and 0 < tau[k] < 1e100):
            raise URDFImportError(urdf, f"joint {jn!r} has no velocity/effort limits (<limit velocity effort>)")
    return lo, hi, dq, tau


@dataclass
class _Leg:
    """One leg as robot.toml describes it: offsets [hip_in_trunk, thigh, knee, foot] and axes [abad, hip, knee] in
    trunk axes, per-joint limits (abad, hip, knee), and the standing pose once chosen."""

    chain: _LegChain
    offs: list[np.ndarray]
    axes: list[np.ndarray]
    lo: np.ndarray
    hi: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    q: np.ndarray | None = None
    branch: str = ""  # knee branch at q, see knee_branch
    branch_why: str = ""  # for the report


def find_legs(model, checked: _Checked, links: dict[str, ET.Element], urdf: Path, q_limits, rep: _Report,
              package_dirs, use_meshes) -> tuple[dict[str, _Leg], bool]:
    """The four legs in order FR, FL, RR, RL, folded into trunk axes, with their limits; and whether any joint frame
    carried a rotation."""
    by_corner = _by_corner(model, _find_legs(model, links, urdf, package_dirs, use_meshes), urdf)
    legs: dict[str, _Leg] = {}
    any_rotated = False
    for ln in LEG_NAMES:
        c = by_corner[ln]
        offs, axes, rotated = _fold(model, c)
        any_rotated |= rotated
        lo, hi, dq, tau = _leg_limits(model, checked, c, q_limits, rep, urdf, ln)
        legs[ln] = _Leg(c, offs, axes, lo, hi, dq, tau)
    return legs, any_rotated


def foot_radius_of(legs: dict[str, _Leg], foot_radius: float | None, urdf: Path) -> tuple[float, str]:
    """The one foot radius of the robot, and where it came from: ``foot_radius``, the URDF's four foot spheres, or
    the default fraction of the leg length (no foot spheres)."""
    with_sphere = {ln: L.chain.foot.radius for ln, L in legs.items() if L.chain.foot.radius is not None}
    if foot_radius is not None:
        return float(foot_radius), "--foot-radius"
    if len(with_sphere) == 4:
        radii = list(with_sphere.values())
        if max(radii) - min(radii) > 1e-12:
            raise URDFImportError(urdf, f"feet have different sphere radii {radii}; pass --foot-radius")
        return radii[0], "the URDF's foot spheres"
    if with_sphere:
        ln = next(ln for ln in LEG_NAMES if ln not in with_sphere)
        raise URDFImportError(urdf, f"leg {ln}: the foot link {legs[ln].chain.foot.link!r} has no sphere "
                              f"collision; pass --foot-radius (the other feet have spheres of radius "
                              f"{next(iter(with_sphere.values()))})")
    length = float(np.mean([np.linalg.norm(L.offs[2]) + np.linalg.norm(L.offs[3]) for L in legs.values()]))
    return round(DEFAULT_FOOT_RADIUS_FRACTION * length, 4), (
        f"no foot spheres: the default, {100 * DEFAULT_FOOT_RADIUS_FRACTION:g} % of the leg length {_g(length)} m; "
        "--foot-radius sets it")


def name_feet(legs: dict[str, _Leg], links: dict[str, ET.Element]) -> None:
    """Each foot's body name in the MJCF and robot.toml: its link, or a new ``<link>_foot`` body (a name no link
    has) where the sphere centre is not the link origin."""
    taken = set(links)
    for L in legs.values():
        ft = L.chain.foot
        ft.name = ft.link
        if np.any(ft.local):  # the sphere centre is not a link origin: the MJCF gets a foot body there
            ft.name = f"{ft.link}_foot"
            while ft.name in taken:
                ft.name += "_"
            taken.add(ft.name)
