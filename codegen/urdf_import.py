"""Import a 12-joint quadruped URDF with Pinocchio: write ``robots/<name>/robot.toml`` and a MuJoCo MJCF.

The legs are found by structure, not by name: four chains of three revolute joints hanging off the root link, sorted
into FR, FL, RR, RL by the sign of each abad joint's position (x forward, y left). The SRB mass and inertia are the
composite values at the standing pose, from Pinocchio's centroidal composite rigid-body algorithm (ccrba).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .robot import (ARMATURE_MAX, DQ_MAX, FOOT_RADIUS_MAX, GYRATION_RADIUS_MAX, JOINT_LIMIT_MAX, LEG_NAMES,
                    LENGTH_MAX, MASS_MAX, MU_MAX, ROBOTS_DIR, TAU_MAX, RobotFileError, check_inertia, name_problem,
                    parse_robot)

DEFAULT_MU = 0.7  # the HKD-MPC authors' value (the authors' implementation notes)


class URDFImportError(ValueError):
    """The URDF is not a 12-joint quadruped this toolchain can map, or the import cannot be written. The message names
    the file (``path``; None when ``problem`` names it itself) and what is wrong."""

    def __init__(self, path: Path | str | None, problem: str):
        super().__init__(problem if path is None else f"{path}: {problem}")


@dataclass
class _LegChain:
    joints: list[int]  # pinocchio joint ids, abad -> hip -> knee
    foot_frame: int
    foot_radius: float | None


def _axis(pin, jmodel) -> np.ndarray:
    short = jmodel.shortname()
    fixed = {"JointModelRX": (1.0, 0, 0), "JointModelRY": (0, 1.0, 0), "JointModelRZ": (0, 0, 1.0)}
    if short in fixed:
        return np.array(fixed[short])
    if short == "JointModelRevoluteUnaligned":
        return np.array(jmodel.extract().axis, dtype=float)
    raise ValueError(short)


def _find_legs(pin, model, geom, path: Path) -> list[_LegChain]:
    if model.nv != 18 or model.njoints != 14:
        names = [model.names[i] for i in range(2, model.njoints)]
        raise URDFImportError(path, f"expected 12 revolute joints (a quadruped), found {model.nv - 6}: {names}")
    for j in range(2, model.njoints):
        try:
            _axis(pin, model.joints[j])
        except ValueError:
            raise URDFImportError(
                path, f"joint {model.names[j]!r} is {model.joints[j].shortname()}, only revolute joints are supported"
            ) from None
    children: dict[int, list[int]] = {}
    for j in range(2, model.njoints):
        children.setdefault(model.parents[j], []).append(j)
    roots = children.get(1, [])
    if len(roots) != 4:
        raise URDFImportError(path, f"expected 4 legs attached to the root link, found {len(roots)} joints there: "
                              f"{[model.names[j] for j in roots]}")
    sphere_of_frame: dict[int, float] = {}
    for g in geom.geometryObjects:
        if type(g.geometry).__name__ == "Sphere":
            sphere_of_frame[g.parentFrame] = float(g.geometry.radius)
    legs = []
    for a in roots:
        chain = [a]
        while len(chain) < 4 and len(children.get(chain[-1], [])) == 1:
            chain.append(children[chain[-1]][0])
        if len(chain) != 3 or children.get(chain[-1]):
            raise URDFImportError(path, f"leg starting at joint {model.names[a]!r} is not a serial chain of 3 "
                                  f"revolute joints: {[model.names[j] for j in chain]}")
        for j in chain:
            if model.inertias[j].mass <= 0:
                raise URDFImportError(path, f"the link moved by joint {model.names[j]!r} has no mass/inertia")
        knee = chain[-1]
        frames = [i for i, f in enumerate(model.frames) if f.parentJoint == knee and str(f.type) == "BODY"]
        with_sphere = [i for i in frames if i in sphere_of_frame]
        if with_sphere:
            foot = max(with_sphere, key=lambda i: np.linalg.norm(model.frames[i].placement.translation))
            radius: float | None = sphere_of_frame[foot]
        elif frames:
            foot = max(frames, key=lambda i: np.linalg.norm(model.frames[i].placement.translation))
            radius = None
        else:
            raise URDFImportError(path, f"no foot link found below joint {model.names[knee]!r}")
        if np.linalg.norm(model.frames[foot].placement.translation) < 1e-6:
            raise URDFImportError(path, f"no foot link with an offset found below joint {model.names[knee]!r}")
        legs.append(_LegChain(chain, foot, radius))
    return legs


def _standing_pose(leg_offsets, axes, lower, upper, path: Path, name: str) -> np.ndarray:
    """Default stance: abad 0, foot under the hip joint at 70 % of full leg length, knee pointing backwards."""
    t_off, k_off, f_off = leg_offsets
    l1, l2 = np.linalg.norm(k_off), np.linalg.norm(f_off)
    target = 0.7 * (l1 + l2)
    # Solve in the sagittal plane by brute-force search on a grid, refined: robust for any axis signs.
    grid = np.linspace(-np.pi, np.pi, 361)
    cand = []
    for hip in grid:
        Rh = _rot(axes[1], hip)
        knee_pos = Rh @ k_off
        for knee in grid:
            foot = knee_pos + Rh @ _rot(axes[2], knee) @ f_off
            err = abs(foot[0]) + abs(foot[2] + target)
            if err < 0.02 and knee_pos[0] < 0 and lower[1] <= hip <= upper[1] and lower[2] <= knee <= upper[2]:
                cand.append((err, hip, knee))
    if not cand:
        raise URDFImportError(path, f"leg {name}: no standing pose within the joint limits puts the foot under the "
                              "hip; pass --q-default")
    best = min(cand)
    return np.array([0.0, round(best[1], 2), round(best[2], 2)])


def _rot(axis, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


# --------------------------------------------------------------------------------------------------------------------
# URDF values, checked in the XML before Pinocchio or MuJoCo see them: urdfdom (Pinocchio's parser) drops an inertial
# it cannot read with only a message on stderr, and MuJoCo takes a NaN with a warning; either would import another
# robot than the file describes. Every message names the file, the link or joint, and the attribute with its value.

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")  # a decimal number; no nan, inf, hex or "1_0"
_INERTIA = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
# The numeric attributes of URDF elements, with how many numbers each may hold; all must be finite when present.
_NUMERIC: dict[str, dict[str, tuple[int, ...]]] = {
    "origin": {"xyz": (3,), "rpy": (3,)},
    "axis": {"xyz": (3,)},
    "mass": {"value": (1,)},
    "inertia": {k: (1,) for k in _INERTIA},
    "limit": {"lower": (1,), "upper": (1,), "effort": (1,), "velocity": (1,)},
    "dynamics": {"damping": (1,), "friction": (1,)},
    "safety_controller": {"soft_lower_limit": (1,), "soft_upper_limit": (1,), "k_position": (1,), "k_velocity": (1,)},
    "calibration": {"rising": (1,), "falling": (1,), "reference_position": (1,)},
    "mimic": {"multiplier": (1,), "offset": (1,)},
    "box": {"size": (3,)},
    "sphere": {"radius": (1,)},
    "cylinder": {"radius": (1,), "length": (1,)},
    "capsule": {"radius": (1,), "length": (1,)},
    "mesh": {"scale": (1, 3)},
}
# Relative tolerance on principal moments (URDFs print about 6 significant digits): a moment may be this much below
# zero, and I1 + I2 this much below I3, relative to the largest moment.
_INERTIA_RTOL = 1e-6


def _values(urdf: Path, where: str, elem: ET.Element, attr: str, counts: tuple[int, ...]) -> list[float] | None:
    text = elem.get(attr)
    if text is None:
        return None
    parts = text.split()
    want = "a finite number" if counts == (1,) else f"{' or '.join(map(str, counts))} finite numbers"
    if len(parts) not in counts or not all(_NUMBER.fullmatch(p) for p in parts):
        raise URDFImportError(urdf, f'{where}: <{elem.tag} {attr}="{text}">: must be {want}')
    vals = [float(p) for p in parts]
    if not all(math.isfinite(v) for v in vals):  # e.g. 1e999
        raise URDFImportError(urdf, f'{where}: <{elem.tag} {attr}="{text}">: must be {want}')
    return vals


def _check_numbers(urdf: Path, where: str, elem: ET.Element) -> None:
    for e in elem.iter():
        for attr, counts in _NUMERIC.get(e.tag, {}).items():
            _values(urdf, where, e, attr, counts)


def _check_origin(urdf: Path, where: str, parent: ET.Element) -> None:
    o = parent.find("origin")
    xyz = _values(urdf, where, o, "xyz", (3,)) if o is not None else None
    if xyz is not None and max(abs(v) for v in xyz) > LENGTH_MAX:
        raise URDFImportError(urdf, f'{where}: <origin xyz="{o.get("xyz")}">: each coordinate must be within '
                              f"+-{LENGTH_MAX:g} m (a unit slip?)")


def _check_inertial(urdf: Path, where: str, inertial: ET.Element) -> None:
    """A negative mass is refused; a link that carries mass needs a physical inertia. A massless link (a dummy frame
    such as a ``base`` link on a fixed joint) may have a degenerate inertia: it adds nothing."""
    _check_origin(urdf, where, inertial)
    m_el = inertial.find("mass")
    if m_el is None or m_el.get("value") is None:
        raise URDFImportError(urdf, f"{where}: <inertial> has no <mass value>")
    m = _values(urdf, where, m_el, "value", (1,))[0]
    if not 0 <= m <= MASS_MAX:
        raise URDFImportError(urdf, f'{where}: <mass value="{m_el.get("value")}">: must be within [0, {MASS_MAX:g}] kg')
    i_el = inertial.find("inertia")
    if i_el is None or any(i_el.get(k) is None for k in _INERTIA):
        raise URDFImportError(urdf, f"{where}: <inertial> needs <inertia {' '.join(_INERTIA)}>")
    ixx, ixy, ixz, iyy, iyz, izz = (_values(urdf, where, i_el, k, (1,))[0] for k in _INERTIA)
    if m == 0:
        return
    eig = np.linalg.eigvalsh(np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))
    tol = _INERTIA_RTOL * max(abs(eig[0]), abs(eig[2]))
    attrs = " ".join(f'{k}="{i_el.get(k)}"' for k in _INERTIA)
    if eig[0] < -tol:
        raise URDFImportError(urdf, f"{where}: <inertia {attrs}>: principal moments {eig.tolist()} must be >= 0")
    if eig[0] + eig[1] < eig[2] - tol:
        raise URDFImportError(urdf, f"{where}: <inertia {attrs}>: principal moments {eig.tolist()} violate the "
                              "triangle inequality I1 + I2 >= I3 (not a rigid body)")
    if eig[2] >= m * GYRATION_RADIUS_MAX**2:
        raise URDFImportError(urdf, f"{where}: <inertia {attrs}>: largest principal moment {eig[2]!r} kg m^2 is not "
                              f"below mass * ({GYRATION_RADIUS_MAX:g} m)^2 = {m * GYRATION_RADIUS_MAX**2!r} "
                              "(a unit slip?)")


def _check_joint(urdf: Path, where: str, joint: ET.Element) -> None:
    _check_origin(urdf, where, joint)
    ax = joint.find("axis")
    xyz = _values(urdf, where, ax, "xyz", (3,)) if ax is not None else None
    if xyz is not None and not np.linalg.norm(xyz) > 1e-9:
        raise URDFImportError(urdf, f'{where}: <axis xyz="{ax.get("xyz")}">: must not be zero')
    if joint.get("type") != "revolute":
        return
    lim = joint.find("limit")
    if lim is None or lim.get("lower") is None or lim.get("upper") is None:
        raise URDFImportError(urdf, f"joint {joint.get('name')!r} has no position limits (<limit lower upper>)")
    lo, hi = (_values(urdf, where, lim, k, (1,))[0] for k in ("lower", "upper"))
    for k, v in (("lower", lo), ("upper", hi)):
        if abs(v) > JOINT_LIMIT_MAX:
            raise URDFImportError(urdf, f'{where}: <limit {k}="{lim.get(k)}">: must be within +-2 pi rad (degrees?)')
    if not lo < hi:
        raise URDFImportError(urdf, f'{where}: <limit lower="{lim.get("lower")}" upper="{lim.get("upper")}">: '
                              "lower must be below upper")
    for k, cap, unit in (("velocity", DQ_MAX, "rad/s"), ("effort", TAU_MAX, "N m")):
        v = _values(urdf, where, lim, k, (1,))
        if v is not None and not 0 < v[0] <= cap:
            raise URDFImportError(urdf, f'{where}: <limit {k}="{lim.get(k)}">: must be in (0, {cap:g}] {unit}')


def _precheck_xml(urdf: Path) -> None:
    """Structure and every numeric value of the URDF, before Pinocchio and MuJoCo read it."""
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as e:
        raise URDFImportError(urdf, f"not valid XML: {e}") from None
    except OSError as e:
        raise URDFImportError(urdf, f"cannot be read: {e.strerror or e}") from None
    if root.tag != "robot":
        raise URDFImportError(urdf, f"root element is <{root.tag}>, expected <robot>")
    for link in root.findall("link"):
        for section in link:
            _check_numbers(urdf, f"link {link.get('name')!r} {section.tag}", section)
        inertial = link.find("inertial")
        if inertial is not None:
            _check_inertial(urdf, f"link {link.get('name')!r} inertial", inertial)
    for j in root.findall("joint"):
        where = f"joint {j.get('name')!r}"
        _check_numbers(urdf, where, j)
        _check_joint(urdf, where, j)


@contextlib.contextmanager
def _captured_stderr():
    """Collect what C/C++ code writes to file descriptor 2 (urdfdom reports problems there and carries on)."""
    out: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with tempfile.TemporaryFile() as f:
            os.dup2(f.fileno(), 2)
            try:
                yield out
            finally:
                os.dup2(saved, 2)
                f.seek(0)
                out.append(f.read().decode("utf-8", errors="replace"))
    finally:
        os.close(saved)


def _check_options(urdf: Path, q_default, mu: float, foot_radius: float | None, armature) -> None:
    def bad(option: str, value, rule: str):
        raise URDFImportError(urdf, f"{option} {value}: must be {rule}")

    if not (math.isfinite(mu) and 0 < mu <= MU_MAX):
        bad("--mu", mu, f"in (0, {MU_MAX:g}]")
    if foot_radius is not None and not (math.isfinite(foot_radius) and 0 < foot_radius < FOOT_RADIUS_MAX):
        bad("--foot-radius", foot_radius, f"in (0, {FOOT_RADIUS_MAX:g}) m")
    if not (len(armature) == 3 and all(math.isfinite(a) and 0 <= a <= ARMATURE_MAX for a in armature)):
        bad("--armature", ",".join(map(str, armature)), f"3 numbers in [0, {ARMATURE_MAX:g}] kg m^2")
    if q_default is not None and not (len(q_default) == 3 and
                                      all(math.isfinite(q) and abs(q) <= JOINT_LIMIT_MAX for q in q_default)):
        bad("--q-default", ",".join(map(str, q_default)), "3 angles within +-2 pi rad")


def _fmt(v) -> str:
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_fmt(e) for e in v) + "]"
    f = float(v)
    return repr(0.0 if f == 0 else f)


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


def import_urdf(
    urdf: Path,
    name: str,
    out_dir: Path | None = None,
    q_default: tuple[float, float, float] | None = None,
    mu: float = DEFAULT_MU,
    foot_radius: float | None = None,
    armature: tuple[float, float, float] = (0.0, 0.0, 0.0),
    source: str | None = None,
    force: bool = False,
) -> Path:
    """Write ``<out_dir or robots/name>/robot.toml`` and ``<name>.xml``. Returns the robot folder.

    An existing folder is replaced only with ``force`` (other files in it, e.g. a hand-written URDF, are kept). Nothing
    is written unless the whole import succeeds: the folder is built next to the destination and renamed into place."""
    import pinocchio as pin

    urdf = Path(urdf)
    if not urdf.is_file():
        raise URDFImportError(urdf, "file not found" if not urdf.exists() else "not a regular file")
    problem = name_problem(name)
    if problem:
        raise URDFImportError(urdf, f"robot name: {problem}")
    dest = Path(out_dir) if out_dir is not None else ROBOTS_DIR / name
    if dest.exists() or dest.is_symlink():
        if not dest.is_dir() or dest.is_symlink():
            raise URDFImportError(None, f"{_shown(dest)} exists and is not a folder; nothing was written")
        if not force:
            raise URDFImportError(None, f"{_shown(dest)} exists; pass --force to replace it")
    _check_options(urdf, q_default, mu, foot_radius, armature)
    _precheck_xml(urdf)
    with _captured_stderr() as said:
        try:
            model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
            geom = pin.buildGeomFromUrdf(model, str(urdf), pin.COLLISION)
            error = None
        except Exception as e:  # pinocchio raises plain RuntimeError/ValueError for malformed files
            error = e
    said_text = "".join(said)
    parser_errors = list(dict.fromkeys(  # urdfdom's "Error: ..." lines (the model and the geometry parse repeat them)
        line.split(":", 1)[1].strip() for line in said_text.splitlines() if line.startswith("Error:")))
    if error is not None or parser_errors:
        detail = "; ".join(parser_errors + ([str(error)] if error is not None else []))
        raise URDFImportError(urdf, f"Pinocchio cannot read it: {detail}")
    if said_text:
        sys.stderr.write(said_text)  # not an error: pass it on
    if model.inertias[1].mass <= 0:
        raise URDFImportError(urdf, "the root (trunk) link has no mass/inertia")
    chains = _find_legs(pin, model, geom, urdf)
    # Sort legs into FR, FL, RR, RL by where their abad joints sit.
    by_corner = {}
    for c in chains:
        p = model.jointPlacements[c.joints[0]].translation
        corner = ("F" if p[0] > 0 else "R") + ("L" if p[1] > 0 else "R")
        if abs(p[0]) < 1e-6 or abs(p[1]) < 1e-6 or corner in by_corner:
            raise URDFImportError(urdf, f"cannot map legs to FR, FL, RR, RL: abad joint {model.names[c.joints[0]]!r}"
                                  f" at {p.tolist()}")
        by_corner[corner] = c
    legs_toml = []
    q_full = pin.neutral(model)
    radii = []
    for ln in LEG_NAMES:
        c = by_corner[ln]
        offs, axes = [], []
        for k, j in enumerate(c.joints):
            M = model.jointPlacements[j]
            if not np.allclose(M.rotation, np.eye(3), atol=1e-9):
                raise URDFImportError(urdf, f"cannot map leg {ln}: joint {model.names[j]!r} origin has a rotation "
                                      "(rpy must be 0)")
            offs.append(M.translation.copy())
            axes.append(_axis(pin, model.joints[j]))
        Mf = model.frames[c.foot_frame].placement
        offs.append(Mf.translation.copy())
        iq = [model.joints[j].idx_q for j in c.joints]
        iv = [model.joints[j].idx_v for j in c.joints]
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        dq, tau = model.velocityLimit[iv], model.effortLimit[iv]
        for k, j in enumerate(c.joints):
            jn = model.names[j]
            if not (np.isfinite(lo[k]) and np.isfinite(hi[k]) and abs(lo[k]) < 1e100 and abs(hi[k]) < 1e100
                    and lo[k] < hi[k]):
                raise URDFImportError(urdf, f"joint {jn!r} has no position limits (<limit lower upper>)")
            if not (0 < dq[k] < 1e100 and 0 < tau[k] < 1e100):
                raise URDFImportError(urdf, f"joint {jn!r} has no velocity/effort limits (<limit velocity effort>)")
        qd = np.array(q_default, dtype=float) if q_default is not None else _standing_pose(
            offs[1:], axes, lo, hi, urdf, ln)
        for k in range(3):
            if not lo[k] <= qd[k] <= hi[k]:
                raise URDFImportError(urdf, f"leg {ln}: default angle {qd[k]} of joint {model.names[c.joints[k]]!r} "
                                      f"outside its limits [{lo[k]}, {hi[k]}]")
        for k, j in enumerate(c.joints):
            q_full[model.joints[j].idx_q] = qd[k]
        r = foot_radius if foot_radius is not None else c.foot_radius
        if r is None:
            raise URDFImportError(urdf, f"leg {ln}: the foot link {model.frames[c.foot_frame].name!r} has no sphere "
                                  "collision; pass --foot-radius")
        radii.append(r)
        legs_toml.append(dict(
            leg=ln, joints=[model.names[j] for j in c.joints], foot=model.frames[c.foot_frame].name,
            hip_in_trunk=offs[0], abad_axis=axes[0], thigh_offset=offs[1], hip_axis=axes[1], knee_offset=offs[2],
            knee_axis=axes[2], foot_offset=offs[3], q_default=qd, q_lower=lo, q_upper=hi, dq_max=dq, tau_max=tau,
            armature=np.array(armature, dtype=float)))
    if max(radii) - min(radii) > 1e-12:
        raise URDFImportError(urdf, f"feet have different sphere radii {radii}; pass --foot-radius")
    radius = radii[0]
    # Composite (locked-joint) rigid body at the standing pose, trunk frame at the origin.
    data = model.createData()
    pin.forwardKinematics(model, data, q_full)
    pin.updateFramePlacements(model, data)
    pin.ccrba(model, data, q_full, np.zeros(model.nv))
    mass = float(data.Ig.mass)
    com = np.array(data.com[0])
    inertia = np.array(data.Ig.inertia)
    inertia = 0.5 * (inertia + inertia.T)
    try:
        check_inertia(urdf, "composite inertia", inertia, mass=mass)
    except RobotFileError as e:
        raise URDFImportError(urdf, f"{e.field} at the standing pose {e.problem}") from None
    feet_z = [data.oMf[model.getFrameId(leg["foot"])].translation[2] for leg in legs_toml]
    standing_height = -min(feet_z) + radius
    root_link = model.frames[2].name  # first BODY frame of the free-flyer joint: the URDF root link

    q_used = legs_toml[0]["q_default"]
    armature_opt = f" --armature {','.join(_fmt(v) for v in armature)}" if any(armature) else ""
    src = source if source is not None else f"{urdf.name} (imported with Pinocchio {pin.__version__})"
    lines = [
        f"# Robot description for the HKD-MPC toolchain: {name}.",
        f"# Written by `hkd robot import {_comment_text(urdf.name)} --name {name} --q-default "
        f"{','.join(_fmt(v) for v in q_used)} --mu {_fmt(mu)}{armature_opt}`",
        "# Edit by hand if you like, then `make generate`.",
        "# Units: SI (kg, m, rad, s, N m). Frames: the trunk frame is the URDF root link frame; the HKD body frame",
        "# has the trunk's axes and its origin at body.com_in_trunk. Leg order FR, FL, RR, RL; joints abad, hip, knee.",
        "",
        f"name = {_toml_str(name)}",
        f"source = {_toml_str(src)}",
        f"mjcf = {_toml_str(name + '.xml')}",
        f"root_link = {_toml_str(root_link)}",
        "",
        "[body]",
        "# Total robot mass: the single-rigid-body mass of the HKD model (paper eq. 1d).",
        f"mass = {_fmt(mass)}",
        "# Composite centre of mass at the standing pose, trunk frame (Pinocchio ccrba).",
        f"com_in_trunk = {_fmt(com)}",
        "# Composite rotational inertia about that CoM at the standing pose, trunk axes (kg m^2), paper eq. (1c).",
        "inertia = [",
        *[f"  {_fmt(row)}," for row in inertia],
        "]",
        "# Trunk-origin height with the feet spheres touching flat ground in the standing pose.",
        f"standing_height = {_fmt(standing_height)}",
        "",
        "[contact]",
        f"foot_radius = {_fmt(radius)}",
        "# Friction coefficient for the linearised GRF pyramid and the simulator.",
        f"mu = {_fmt(mu)}",
    ]
    for leg in legs_toml:
        lines += ["", f"[legs.{leg['leg']}]", f"joints = [{', '.join(_toml_str(j) for j in leg['joints'])}]",
                  f"foot = {_toml_str(leg['foot'])}"]
        for key in ("hip_in_trunk", "abad_axis", "thigh_offset", "hip_axis", "knee_offset", "knee_axis", "foot_offset",
                    "q_default", "q_lower", "q_upper", "dq_max", "tau_max", "armature"):
            lines.append(f"{key} = {_fmt(leg[key])}")
    text = "\n".join(lines) + "\n"

    import tomllib

    from .mjcf import mjcf_from_urdf

    try:  # the file we write must read back and validate; messages name the field, not the temporary file
        desc = parse_robot(dest / "robot.toml", tomllib.loads(text))
    except (RobotFileError, tomllib.TOMLDecodeError) as e:
        what = f"{e.field}: {e.problem}" if isinstance(e, RobotFileError) else str(e)
        raise URDFImportError(urdf, f"the imported description is invalid: {what}") from None
    try:
        xml = mjcf_from_urdf(urdf, desc, root_link)
    except ValueError as e:  # MuJoCo parse/compile errors and warnings, a root link MuJoCo does not find
        raise URDFImportError(urdf, f"MuJoCo cannot build the model: {e}") from None
    _write_folder(dest, {"robot.toml": text, f"{name}.xml": xml})
    return dest


def _write_folder(dest: Path, files: dict[str, str]) -> None:
    """Create or replace the folder ``dest`` holding ``files`` (other files already in it are kept), atomically: the
    new folder is built as a hidden sibling and renamed into place; on failure it, and any parent folders created
    for it, are removed and ``dest`` is as before."""
    created = []  # parent folders this call creates, deepest first
    p = dest.parent
    while not p.exists():
        created.append(p)
        p = p.parent
    tmp: Path | None = None
    old: Path | None = None
    try:
        dest.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}-import-", dir=dest.parent))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, (dest.stat().st_mode if dest.is_dir() else 0o777 & ~umask) & 0o7777)
        if dest.is_dir():
            for f in dest.iterdir():
                if f.name in files:
                    continue
                if f.is_dir() and not f.is_symlink():
                    shutil.copytree(f, tmp / f.name, symlinks=True)
                else:
                    shutil.copy2(f, tmp / f.name, follow_symlinks=False)
        for fname, content in files.items():
            (tmp / fname).write_text(content, encoding="utf-8")
        if dest.is_dir():  # replace: old folder aside, new one in, old one removed
            old = Path(tempfile.mkdtemp(prefix=f".{dest.name}-old-", dir=dest.parent))
            os.rename(dest, old)  # onto the empty placeholder folder: POSIX rename replaces it
            try:
                os.rename(tmp, dest)
            except BaseException:
                os.rename(old, dest)
                raise
            tmp = None
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, dest)
            tmp = None
    except OSError as e:
        raise URDFImportError(None, f"{_shown(dest)}: cannot write the robot folder: {e.strerror or e}; "
                              "nothing was written") from None
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
            for d in created:
                try:
                    d.rmdir()
                except OSError:
                    break
        if old is not None:  # the placeholder, if still empty; never the old folder itself
            with contextlib.suppress(OSError):
                old.rmdir()
