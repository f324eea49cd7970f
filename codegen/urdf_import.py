"""Import a 12-joint quadruped URDF with Pinocchio: write ``robots/<name>/robot.toml`` and a MuJoCo MJCF.

The legs are found by structure, not by name: four chains of three revolute joints hanging off the root link, sorted
into FR, FL, RR, RL by the sign of each abad joint's position (x forward, y left). Joint origins may carry rotations
and axes may point anywhere: every joint's position and axis is expressed in the trunk frame at the zero pose (exact
for a serial chain of revolute joints), so the offsets and axes of robot.toml are in trunk axes. The SRB mass and
inertia are the composite values at the standing pose, from Pinocchio's centroidal composite rigid-body algorithm
(ccrba).

What the importer does with URDF features the description has no field for (each shows in the import report):

- Fixed joints: Pinocchio merges a link on a fixed joint into its moving parent; MuJoCo keeps it as a welded body
  (the same rigid body). Axes and limits of fixed joints are not read.
- Dummy links: a link lighter than DUMMY_MASS_FRACTION of the robot's total mass (a ``base`` frame, an IMU) is a
  dummy; its inertia is not checked. A dummy whose inertia is not a rigid body's (e.g. go1's ``base``: 1e-6 kg with
  every entry 1e-6) is merged the way Pinocchio merges fixed joints: its mass and inertia are added to the link it is
  fixed to (its parent; for the root link, its heaviest fixed child), for Pinocchio and MuJoCo alike.
- Joint limits beyond +-2 pi mean "unlimited" on that side, and continuous joints are unlimited: robot.toml gets
  +-UNLIMITED_RANGE (pi: one full turn) there, or the ``q_limits`` given.
- Meshes: visual meshes are never read. Collision meshes are not carried into the MJCF (it has primitive collision
  geometry only): the trunk, if it has no primitive collision, gets a box, the bounding box of its collision meshes
  (found through ``package://`` and relative URIs, see :func:`resolve_mesh`) or, with ``use_meshes=False`` or no
  mesh, the uniform box of its inertia.
- Feet: the foot is the sphere collision farthest below the knee; without one, the deepest link frame below the knee
  (or the far end of the last link's collision geometry), with a sphere of ``foot_radius`` or, by default,
  DEFAULT_FOOT_RADIUS_FRACTION of the leg length (thigh + calf).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import shutil
import struct
import sys
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .robot import (ARMATURE_MAX, DQ_MAX, FOOT_RADIUS_MAX, GYRATION_RADIUS_MAX, JOINT_LIMIT_MAX, LEG_NAMES,
                    LENGTH_MAX, MASS_MAX, MU_MAX, ROBOTS_DIR, TAU_MAX, RobotFileError, check_inertia, name_problem,
                    parse_robot)

DEFAULT_MU = 0.7  # the HKD-MPC authors' value (the authors' implementation notes)
DUMMY_MASS_FRACTION = 1e-3  # a link lighter than this fraction of the total mass is a dummy (inertia not checked)
UNLIMITED_RANGE = math.pi  # rad: the limit written for an unlimited side (continuous, or beyond +-2 pi in the URDF)
DEFAULT_FOOT_RADIUS_FRACTION = 0.05  # foot radius without a foot sphere: 5 % of thigh + calf (A1: 0.02 m, as its URDF)
STAND_EXTENSION = 0.7  # inferred standing pose: feet under the hip joints at 70 % of the (shortest) leg's reach
PLACEHOLDER_LIMIT = 1000.0  # effort (N m) or velocity (rad/s) limits this large are reported as likely placeholders


class URDFImportError(ValueError):
    """The URDF is not a 12-joint quadruped this toolchain can map, or the import cannot be written. The message names
    the file (``path``; None when ``problem`` names it itself) and what is wrong."""

    def __init__(self, path: Path | str | None, problem: str):
        super().__init__(problem if path is None else f"{path}: {problem}")


# --------------------------------------------------------------------------------------------------------------------
# Small geometry helpers


def _rot(axis, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def rpy_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(v) for v in rpy)
    return _rot((0, 0, 1), y) @ _rot((0, 1, 0), p) @ _rot((1, 0, 0), r)


def matrix_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """The inverse of :func:`rpy_matrix` (pitch in [-pi/2, pi/2])."""
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    if abs(R[2, 0]) < 1 - 1e-12:
        roll, yaw = math.atan2(R[2, 1], R[2, 2]), math.atan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: yaw absorbs roll
        roll, yaw = 0.0, math.atan2(-R[0, 1], R[1, 1])
    return roll, pitch, yaw


def _origin(elem: ET.Element | None) -> tuple[np.ndarray, np.ndarray]:
    """(xyz, R) of an element's <origin> (identity when absent); the values were checked by the precheck."""
    o = elem.find("origin") if elem is not None else None
    xyz = np.zeros(3)
    R = np.eye(3)
    if o is not None:
        if o.get("xyz") is not None:
            xyz = np.array([float(v) for v in o.get("xyz").split()])
        if o.get("rpy") is not None:
            R = rpy_matrix([float(v) for v in o.get("rpy").split()])
    return xyz, R


def _num(v: float) -> str:
    return repr(0.0 if v == 0 else float(v))


def _set_origin(elem: ET.Element, xyz, R=None) -> None:
    o = elem.find("origin")
    if o is None:
        o = ET.Element("origin")
        elem.insert(0, o)
    o.set("xyz", " ".join(_num(v) for v in xyz))
    o.set("rpy", " ".join(_num(v) for v in (matrix_rpy(R) if R is not None else (0.0, 0.0, 0.0))))


def _shorten(names: list[str], n: int = 8) -> str:
    return ", ".join(names[:n]) + (f", ... ({len(names)} in all)" if len(names) > n else "")


# --------------------------------------------------------------------------------------------------------------------
# Meshes: where a URI points, and the vertices of STL and OBJ files (enough for a bounding box)


def mesh_search_folders(urdf: Path, package_dirs=()) -> list[Path]:
    """Where ``package://PKG/...`` is looked for, in order: the URDF's folder and every folder above it, the
    ``--package-dir`` folders, then the ``ROS_PACKAGE_PATH`` entries. A folder F matches if F/PKG exists or F is
    itself named PKG."""
    out = [urdf.resolve().parent, *urdf.resolve().parent.parents]
    out += [Path(p) for p in package_dirs]
    out += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    return list(dict.fromkeys(out))


def resolve_mesh(uri: str, urdf: Path, package_dirs=()) -> tuple[Path | None, list[Path]]:
    """The file a mesh URI names (``package://``, ``file://``, absolute, or relative to the URDF's folder), or None;
    and the folders searched."""
    if uri.startswith("package://"):
        pkg, _, rest = uri[len("package://"):].partition("/")
        folders = mesh_search_folders(urdf, package_dirs)
        for f in folders:
            for cand in ((f / rest) if f.name == pkg else None, f / pkg / rest):
                if cand is not None and cand.is_file():
                    return cand, folders
        return None, folders
    if uri.startswith("file://"):
        p = Path(uri[len("file://"):])
        return (p if p.is_file() else None), [p.parent]
    p = Path(uri)
    if not p.is_absolute():
        p = urdf.parent / p
    return (p if p.is_file() else None), [p.parent]


class _MeshError(ValueError):
    pass


def mesh_vertices(path: Path) -> np.ndarray:
    """(n, 3) vertices of an STL (binary or ASCII) or OBJ file."""
    suffix = path.suffix.lower()
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise _MeshError(f"cannot be read: {e.strerror or e}") from None
    if suffix == ".stl":
        if len(raw) >= 84:
            n = struct.unpack("<I", raw[80:84])[0]
            if 84 + 50 * n == len(raw):
                rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
                v = np.frombuffer(raw, dtype=rec, count=n, offset=84)["v"].reshape(-1, 3).astype(float)
                if len(v):
                    return v
        words = raw.decode("ascii", errors="replace").split()
        try:
            v = np.array([[float(w) for w in words[i + 1:i + 4]] for i, w in enumerate(words) if w == "vertex"])
        except ValueError:
            raise _MeshError("is not a readable STL file") from None
    elif suffix == ".obj":
        rows = []
        for line in raw.decode("utf-8", errors="replace").splitlines():
            parts = line.split()
            if len(parts) >= 4 and parts[0] == "v":
                try:
                    rows.append([float(p) for p in parts[1:4]])
                except ValueError:
                    raise _MeshError("is not a readable OBJ file") from None
        v = np.array(rows)
    else:
        raise _MeshError(f"is a {suffix or 'suffix-less'} mesh; only STL and OBJ are read")
    if v.ndim != 2 or len(v) == 0 or not np.all(np.isfinite(v)):
        raise _MeshError("holds no finite vertices")
    return v


def _primitive_points(kind: str, g: ET.Element) -> np.ndarray:
    """Points bounding a URDF primitive, in its own frame."""
    if kind == "box":
        s = np.array([float(v) for v in g.get("size", "0 0 0").split()]) / 2
        return np.array([[sx, sy, sz] for sx in (-s[0], s[0]) for sy in (-s[1], s[1]) for sz in (-s[2], s[2])])
    r = float(g.get("radius", "0"))
    if kind == "sphere":
        return np.vstack([np.eye(3) * r, -np.eye(3) * r])
    half = float(g.get("length", "0")) / 2 + (r if kind == "capsule" else 0.0)
    ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    ring = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros_like(ang)], axis=1)
    return np.vstack([ring + (0, 0, half), ring - (0, 0, half)])


@dataclass
class _Collision:
    link: str
    elem: ET.Element
    kind: str  # sphere, box, cylinder, capsule, mesh
    xyz: np.ndarray
    R: np.ndarray
    geometry: ET.Element


def _collisions(link: ET.Element) -> list[_Collision]:
    out = []
    for c in link.findall("collision"):
        geo = c.find("geometry")
        if geo is None or len(geo) == 0:
            continue
        g = geo[0]
        xyz, R = _origin(c)
        out.append(_Collision(link.get("name"), c, g.tag, xyz, R, g))
    return out


def _points_in_link(c: _Collision, urdf: Path, package_dirs, need: str) -> np.ndarray:
    """Points bounding one collision geometry, in its link's frame; a mesh that cannot be found or read is a
    URDFImportError naming the URI (and the folders searched) and what it was needed for."""
    if c.kind == "mesh":
        uri = c.geometry.get("filename", "")
        path, folders = resolve_mesh(uri, urdf, package_dirs)
        if path is None:
            raise URDFImportError(urdf, f"link {c.link!r}: collision mesh {uri!r} (needed for {need}) not found; "
                                  f"searched {', '.join(map(str, folders))}; pass --package-dir DIR (or "
                                  "--no-meshes)")
        try:
            pts = mesh_vertices(path)
        except _MeshError as e:
            raise URDFImportError(urdf, f"link {c.link!r}: collision mesh {uri!r} ({path}, needed for {need}) {e}; "
                                  "pass --no-meshes") from None
        scale = c.geometry.get("scale")
        if scale is not None:
            s = [float(v) for v in scale.split()]
            pts = pts * np.array(s if len(s) == 3 else s * 3)
    else:
        pts = _primitive_points(c.kind, c.geometry)
    return pts @ c.R.T + c.xyz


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
_MOVING = ("revolute", "continuous", "prismatic", "planar", "floating")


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


def _link_mass(urdf: Path, where: str, inertial: ET.Element) -> float:
    _check_origin(urdf, where, inertial)
    m_el = inertial.find("mass")
    if m_el is None or m_el.get("value") is None:
        raise URDFImportError(urdf, f"{where}: <inertial> has no <mass value>")
    m = _values(urdf, where, m_el, "value", (1,))[0]
    if not 0 <= m <= MASS_MAX:
        raise URDFImportError(urdf, f'{where}: <mass value="{m_el.get("value")}">: must be within [0, {MASS_MAX:g}] kg')
    return m


def _inertia_tensor(i_el: ET.Element) -> np.ndarray:
    ixx, ixy, ixz, iyy, iyz, izz = (float(i_el.get(k)) for k in _INERTIA)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _inertia_problem(m: float, inertia: np.ndarray, size_only: bool = False) -> str | None:
    """Why (m, inertia) is not a rigid body's inertia, or None; with ``size_only``, only a too large moment."""
    eig = np.linalg.eigvalsh(inertia)
    tol = _INERTIA_RTOL * max(abs(eig[0]), abs(eig[2]))
    if not size_only and eig[0] < -tol:
        return f"principal moments {eig.tolist()} must be >= 0"
    if not size_only and eig[0] + eig[1] < eig[2] - tol:
        return f"principal moments {eig.tolist()} violate the triangle inequality I1 + I2 >= I3 (not a rigid body)"
    if eig[2] >= m * GYRATION_RADIUS_MAX**2:
        return (f"largest principal moment {float(eig[2])!r} kg m^2 is not below mass * ({GYRATION_RADIUS_MAX:g} "
                f"m)^2 = {m * GYRATION_RADIUS_MAX**2!r} (a unit slip?)")
    return None


def _check_inertial(urdf: Path, where: str, inertial: ET.Element, dummy: bool) -> None:
    """A link that carries mass needs a physical inertia. A dummy (lighter than DUMMY_MASS_FRACTION of the total: a
    ``base`` frame on a fixed joint, an IMU) may have a degenerate one (it adds nothing that matters), as long as its
    moments stay below mass * GYRATION_RADIUS_MAX^2 (a unit slip otherwise)."""
    m = _link_mass(urdf, where, inertial)
    i_el = inertial.find("inertia")
    if i_el is None or any(i_el.get(k) is None for k in _INERTIA):
        raise URDFImportError(urdf, f"{where}: <inertial> needs <inertia {' '.join(_INERTIA)}>")
    for k in _INERTIA:
        _values(urdf, where, i_el, k, (1,))
    if m == 0:
        return
    problem = _inertia_problem(m, _inertia_tensor(i_el), size_only=dummy)
    if problem:
        attrs = " ".join(f'{k}="{i_el.get(k)}"' for k in _INERTIA)
        raise URDFImportError(urdf, f"{where}: <inertia {attrs}>: {problem}")


@dataclass
class _JointLimits:
    """A leg joint's position limits as the URDF gives them; None on a side the URDF leaves unlimited (continuous, or
    beyond +-2 pi)."""

    kind: str
    lower: float | None
    upper: float | None
    text: str  # the URDF's own words, for the report


def _check_joint(urdf: Path, where: str, joint: ET.Element) -> _JointLimits | None:
    _check_origin(urdf, where, joint)
    kind = joint.get("type")
    if kind not in _MOVING:  # fixed (or unknown, which urdfdom reports): axis and limits are not read
        return None
    ax = joint.find("axis")
    xyz = _values(urdf, where, ax, "xyz", (3,)) if ax is not None else None
    if xyz is not None and not np.linalg.norm(xyz) > 1e-9:
        raise URDFImportError(urdf, f'{where}: <axis xyz="{ax.get("xyz")}">: must not be zero')
    lim = joint.find("limit")
    if kind == "revolute":
        if lim is None or lim.get("lower") is None or lim.get("upper") is None:
            raise URDFImportError(urdf, f"joint {joint.get('name')!r} has no position limits (<limit lower upper>)")
        lo, hi = (_values(urdf, where, lim, k, (1,))[0] for k in ("lower", "upper"))
        # Beyond +-2 pi on its own side means "no limit there" (solo12: +-10); a lower limit above +2 pi or an upper
        # limit below -2 pi is no joint range at all (degrees?).
        if lo > JOINT_LIMIT_MAX:
            raise URDFImportError(urdf, f'{where}: <limit lower="{lim.get("lower")}">: must be within +-2 pi rad '
                                  "(degrees?)")
        if hi < -JOINT_LIMIT_MAX:
            raise URDFImportError(urdf, f'{where}: <limit upper="{lim.get("upper")}">: must be within +-2 pi rad '
                                  "(degrees?)")
        if not lo < hi:
            raise URDFImportError(urdf, f'{where}: <limit lower="{lim.get("lower")}" upper="{lim.get("upper")}">: '
                                  "lower must be below upper")
        limits = _JointLimits(kind, lo if lo >= -JOINT_LIMIT_MAX else None, hi if hi <= JOINT_LIMIT_MAX else None,
                              f"[{lim.get('lower')}, {lim.get('upper')}]")
    else:
        limits = _JointLimits(kind, None, None, kind)
    if lim is not None:
        for k, cap, unit in (("velocity", DQ_MAX, "rad/s"), ("effort", TAU_MAX, "N m")):
            v = _values(urdf, where, lim, k, (1,))
            if v is not None and not 0 < v[0] <= cap:
                raise URDFImportError(urdf, f'{where}: <limit {k}="{lim.get(k)}">: must be in (0, {cap:g}] {unit}')
    return limits


@dataclass
class _Checked:
    root: ET.Element
    total_mass: float
    dummy_limit: float
    joint_limits: dict[str, _JointLimits]
    ignored: list[str] = field(default_factory=list)


def _precheck_xml(urdf: Path) -> _Checked:
    """Structure and every numeric value of the URDF, before Pinocchio and MuJoCo read it."""
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as e:
        raise URDFImportError(urdf, f"not valid XML: {e}") from None
    except OSError as e:
        raise URDFImportError(urdf, f"cannot be read: {e.strerror or e}") from None
    if root.tag != "robot":
        raise URDFImportError(urdf, f"root element is <{root.tag}>, expected <robot>")
    masses = {}
    for link in root.findall("link"):
        for section in link:
            _check_numbers(urdf, f"link {link.get('name')!r} {section.tag}", section)
        inertial = link.find("inertial")
        if inertial is not None:
            masses[link.get("name")] = _link_mass(urdf, f"link {link.get('name')!r} inertial", inertial)
    total = sum(masses.values())
    dummy_limit = DUMMY_MASS_FRACTION * total
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is not None:
            _check_inertial(urdf, f"link {link.get('name')!r} inertial", inertial,
                            dummy=masses[link.get("name")] < dummy_limit)
    limits = {}
    fixed_with_extras = []
    for j in root.findall("joint"):
        where = f"joint {j.get('name')!r}"
        _check_numbers(urdf, where, j)
        got = _check_joint(urdf, where, j)
        if got is not None:
            limits[j.get("name")] = got
        elif j.find("axis") is not None or j.find("limit") is not None:
            fixed_with_extras.append(str(j.get("name")))
    checked = _Checked(root, total, dummy_limit, limits)
    other = sorted({e.tag for e in root if e.tag not in ("link", "joint", "material", "mujoco")})
    if other:
        checked.ignored.append(f"{', '.join(f'<{t}>' for t in other)} elements (not read)")
    if fixed_with_extras:
        checked.ignored.append(f"<axis>/<limit> of {len(fixed_with_extras)} fixed joints (not read): "
                               f"{_shorten(fixed_with_extras, 4)}")
    return checked


def _merge_inertial(target: ET.Element, dummy_inertial: ET.Element, t: np.ndarray, R: np.ndarray) -> None:
    """Add ``dummy_inertial`` (whose link frame is at (t, R) in ``target``'s frame) to the inertial of the link
    ``target``, as Pinocchio adds the inertia of a link on a fixed joint to its parent: one rigid body."""
    def read(inertial):
        xyz, Ri = _origin(inertial)
        m = float(inertial.find("mass").get("value"))
        i_el = inertial.find("inertia")
        inertia = _inertia_tensor(i_el) if i_el is not None and i_el.get("ixx") is not None else np.zeros((3, 3))
        return m, xyz, Ri @ inertia @ Ri.T

    m_d, c_d, I_d = read(dummy_inertial)
    c_d, I_d = R @ c_d + t, R @ I_d @ R.T
    own = target.find("inertial")
    m_p, c_p, I_p = read(own) if own is not None else (0.0, np.zeros(3), np.zeros((3, 3)))
    m = m_p + m_d
    c = (m_p * c_p + m_d * c_d) / m if m > 0 else c_p
    inertia = np.zeros((3, 3))
    for mi, ci, Ii in ((m_p, c_p, I_p), (m_d, c_d, I_d)):
        r = ci - c
        inertia += Ii + mi * (r @ r * np.eye(3) - np.outer(r, r))
    if own is None:
        own = ET.SubElement(target, "inertial")
    for child in list(own):
        own.remove(child)
    ET.SubElement(own, "origin", xyz=" ".join(_num(v) for v in c), rpy="0 0 0")
    ET.SubElement(own, "mass", value=_num(m))
    ET.SubElement(own, "inertia", **{k: _num(inertia[a, b]) for k, (a, b) in zip(
        _INERTIA, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))})


def _merge_dummies(checked: _Checked, report: _Report) -> None:
    """Merge the dummies whose inertia is not a rigid body's (MuJoCo refuses them) into the link they are fixed to."""
    root = checked.root
    links = {lk.get("name"): lk for lk in root.findall("link")}
    parent_joint = {}
    children: dict[str, list[ET.Element]] = {}
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is not None and c is not None:
            parent_joint[c.get("link")] = j
            children.setdefault(p.get("link"), []).append(j)
    for name, link in links.items():
        inertial = link.find("inertial")
        if inertial is None:
            continue
        m = float(inertial.find("mass").get("value"))
        i_el = inertial.find("inertia")
        if not (0 < m < checked.dummy_limit):
            continue
        tensor = _inertia_tensor(i_el)
        if _inertia_problem(m, tensor) is None and np.linalg.eigvalsh(tensor)[0] > 0:
            continue  # a valid (if tiny) rigid body: kept as it is
        j = parent_joint.get(name)
        target = None
        if j is not None and j.get("type") == "fixed":
            target = links.get(j.find("parent").get("link"))
            xyz, R = _origin(j)
        elif j is None:
            fixed = [c for c in children.get(name, []) if c.get("type") == "fixed"
                     and links.get(c.find("child").get("link")) is not None]
            if fixed:
                def mass(jc):
                    el = links[jc.find("child").get("link")].find("inertial")
                    return float(el.find("mass").get("value")) if el is not None else 0.0
                jc = max(fixed, key=mass)
                target = links[jc.find("child").get("link")]
                t_c, R_c = _origin(jc)
                xyz, R = -R_c.T @ t_c, R_c.T
        where = f"dummy link {name!r} ({m:g} kg < {DUMMY_MASS_FRACTION:g} x total, inertia not a rigid body's)"
        link.remove(inertial)
        if target is not None:
            _merge_inertial(target, inertial, xyz, R)
            report.merged.append(f"{where}: merged into {target.get('name')!r} (as Pinocchio merges fixed joints)")
        else:
            report.merged.append(f"{where}: dropped (no link is fixed to it)")


# --------------------------------------------------------------------------------------------------------------------
# Legs: found by structure in Pinocchio's model, folded into trunk axes at the zero pose


@dataclass
class _Report:
    """What the import inferred, merged and ignored; printed by ``hkd robot import``."""

    merged: list[str] = field(default_factory=list)
    ignored: list[str] = field(default_factory=list)
    limits: list[tuple[str, str]] = field(default_factory=list)  # (joint, what was done)
    visual_meshes: int = 0
    notes: list[str] = field(default_factory=list)
    body: list[str] = field(default_factory=list)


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
    # No foot link: the far end of the knee link's collision geometry, along the line from the knee joint through
    # the geometry's centre.
    if not frames:
        raise URDFImportError(urdf, f"no link found below joint {model.names[knee]!r}")
    i = frames[0]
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


def _find_legs(model, links, urdf: Path, package_dirs, use_meshes) -> list[_LegChain]:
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
        q = np.array([q1, q2])
        for _ in range(60):  # Newton on the two equations, numeric Jacobian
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
        q = (q + np.pi) % (2 * np.pi) - np.pi
        ok = np.linalg.norm(_leg_points(offs, axes, (0.0, *q))[2][[0, 2]] - target) < 1e-9
        if ok and knee_branch(offs, axes, (0.0, *q)) == br:
            out[br] = np.array([0.0, *q])
    return out


# --------------------------------------------------------------------------------------------------------------------
# Import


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


def _check_options(urdf: Path, q_default, mu: float, foot_radius: float | None, armature, q_limits,
                   package_dirs) -> None:
    def bad(option: str, value, rule: str):
        raise URDFImportError(urdf, f"{option} {value}: must be {rule}")

    if not (math.isfinite(mu) and 0 < mu <= MU_MAX):
        bad("--mu", mu, f"in (0, {MU_MAX:g}]")
    if foot_radius is not None and not (math.isfinite(foot_radius) and 0 < foot_radius < FOOT_RADIUS_MAX):
        bad("--foot-radius", foot_radius, f"in (0, {FOOT_RADIUS_MAX:g}) m")
    if not (len(armature) == 3 and all(math.isfinite(a) and 0 <= a <= ARMATURE_MAX for a in armature)):
        bad("--armature", ",".join(map(str, armature)), f"3 numbers in [0, {ARMATURE_MAX:g}] kg m^2")
    if q_default is not None and not (len(q_default) in (3, 12) and
                                      all(math.isfinite(q) and abs(q) <= JOINT_LIMIT_MAX for q in q_default)):
        bad("--q-default", ",".join(map(str, q_default)),
            "3 angles (abad, hip, knee, every leg) or 12 (legs FR, FL, RR, RL) within +-2 pi rad")
    if q_limits is not None:
        flat = [float(v) for v in np.ravel(q_limits)]
        if not (len(flat) == 6 and all(math.isfinite(v) and abs(v) <= JOINT_LIMIT_MAX for v in flat)
                and all(flat[2 * k] < flat[2 * k + 1] for k in range(3))):
            bad("--q-limits", ",".join(map(str, flat)),
                "6 angles LO,HI for abad, hip, knee (LO < HI) within +-2 pi rad")
    for d in package_dirs:
        if not Path(d).is_dir():
            raise URDFImportError(None, f"--package-dir {d}: not a folder")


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


def _continuous_to_revolute(checked: _Checked, urdf: Path) -> list[str]:
    """Continuous joints become revolute ones for Pinocchio (one angle, not cos/sin); their limits are set later."""
    names = []
    for j in checked.root.findall("joint"):
        if j.get("type") != "continuous":
            continue
        lim = j.find("limit")
        if lim is None or lim.get("effort") is None or lim.get("velocity") is None:
            raise URDFImportError(urdf, f"joint {j.get('name')!r} (continuous) has no velocity/effort limits "
                                  "(<limit velocity effort>)")
        j.set("type", "revolute")
        lim.set("lower", _num(-UNLIMITED_RANGE))
        lim.set("upper", _num(UNLIMITED_RANGE))
        names.append(str(j.get("name")))
    return names


def _trunk_box(model, links, urdf: Path, package_dirs, use_meshes, rep: _Report) -> tuple | None:
    """A collision box for the trunk (the root link and the links fixed to it) in place of its collision meshes (which
    the MJCF does not keep): their bounding box, or with ``use_meshes=False`` the uniform box of the trunk's inertia;
    the inertia box too if the trunk has no collision geometry at all. Returns (xyz, R, size) in the root frame, or
    None when the trunk has primitive collision geometry only."""
    group = [f for f in model.frames if f.parentJoint == 1 and str(f.type) == "BODY" and f.name in links]
    cols = [(f, c) for f in group for c in _collisions(links[f.name])]
    meshes = [(f, c) for f, c in cols if c.kind == "mesh"]
    if not meshes and cols:
        return None  # primitive collision geometry only: kept as it is
    if meshes and use_meshes:
        pts = [_points_in_link(c, urdf, package_dirs, "the trunk's collision box") @
               np.asarray(f.placement.rotation).T + np.asarray(f.placement.translation) for f, c in meshes]
        P = np.vstack(pts)
        lo, hi = P.min(axis=0), P.max(axis=0)
        uris = ", ".join(Path(c.geometry.get("filename", "")).name for _, c in meshes)
        rep.body.append(f"trunk collision: box {_g(hi - lo, 3)} m, the bounding box of its collision mesh ({uris})")
        return (lo + hi) / 2, np.eye(3), hi - lo
    Y = model.inertias[1]
    m, c, inertia = float(Y.mass), np.asarray(Y.lever), np.asarray(Y.inertia)
    eig, V = np.linalg.eigh(inertia)
    if np.linalg.det(V) < 0:
        V[:, 0] = -V[:, 0]
    sides = np.sqrt(np.maximum(6 * (eig.sum() - 2 * eig) / m, 1e-6))
    why = "--no-meshes" if meshes else "no collision geometry"
    rep.body.append(f"trunk collision: box {_g(sides, 3)} m, the uniform box of the trunk's inertia ({why})")
    return c, V, sides


def _mujoco_urdf(root: ET.Element, model, chains, radius: float, box, rep: _Report) -> str:
    """The URDF MuJoCo reads (``root`` is edited in place): collision meshes out (primitive geometry only), foot
    spheres of the robot's radius (on a new foot link where the sphere centre is not a link origin), and the trunk
    box if one is needed."""
    links = {lk.get("name"): lk for lk in root.findall("link")}
    joint_names = {j.get("name") for j in root.findall("joint")}
    dropped = []
    for name, link in links.items():
        for c in link.findall("collision"):
            if c.find("geometry/mesh") is not None:
                link.remove(c)
                dropped.append(str(name))
    if dropped:
        rep.ignored.append(f"{len(dropped)} collision meshes, not carried into the MJCF (primitive collision "
                           f"geometry only), on links {_shorten(list(dict.fromkeys(dropped)))}")
    for ch in chains:
        ft = ch.foot
        link = links[ft.link]
        sphere = ft.sphere if ft.sphere is not None and any(c is ft.sphere for c in link) else None
        if ft.name != ft.link:  # a new foot body at the sphere centre
            if sphere is not None:
                link.remove(sphere)
            new = ET.SubElement(root, "link", name=ft.name)
            col = ET.SubElement(new, "collision")
            ET.SubElement(ET.SubElement(col, "geometry"), "sphere", radius=_num(radius))
            jn = f"{ft.name}_fixed"
            while jn in joint_names:
                jn += "_"
            joint_names.add(jn)
            j = ET.SubElement(root, "joint", name=jn, type="fixed")
            ET.SubElement(j, "origin", xyz=" ".join(_num(v) for v in ft.local), rpy="0 0 0")
            ET.SubElement(j, "parent", link=ft.link)
            ET.SubElement(j, "child", link=ft.name)
        elif sphere is not None:
            g = sphere.find("geometry/sphere")
            if float(g.get("radius")) != radius:
                g.set("radius", _num(radius))
        else:
            col = ET.SubElement(link, "collision")
            ET.SubElement(ET.SubElement(col, "geometry"), "sphere", radius=_num(radius))
    if box is not None:
        xyz, R, size = box
        col = ET.SubElement(links[model.frames[2].name], "collision")
        _set_origin(col, xyz, R)
        ET.SubElement(ET.SubElement(col, "geometry"), "box", size=" ".join(_num(v) for v in size))
    return ET.tostring(root, encoding="unicode")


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


def _infer_stance(legs: dict, urdf: Path, rep: _Report) -> dict[str, np.ndarray]:
    """Abad 0 and every foot under its hip joint at one common height, STAND_EXTENSION of the shortest leg's reach
    below the lowest hip joint; per leg, the knee branch inside the joint limits (backward if both fit)."""
    def reach(L):
        off, ax = L["offs"], L["axes"]
        return sum(np.linalg.norm(v - (v @ a) * a) for v, a in ((off[2], ax[1]), (off[3], ax[2])))

    z_target = min((L["offs"][0] + L["offs"][1])[2] for L in legs.values()) - STAND_EXTENSION * min(
        reach(L) for L in legs.values())
    out, why = {}, {}
    for ln, L in legs.items():
        lo, hi = L["lo"], L["hi"]
        fits = {}
        for br, q in _stand_solutions(L["offs"], L["axes"], z_target).items():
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
        rounded = {ln: np.clip(np.round(q, digits), legs[ln]["lo"], legs[ln]["hi"]) for ln, q in out.items()}
        z = [_leg_points(legs[ln]["offs"], legs[ln]["axes"], q)[2][2] for ln, q in rounded.items()]
        if max(z) - min(z) <= 1e-4:
            break
    for ln in legs:
        legs[ln]["branch_why"] = why[ln]
    return rounded


def import_urdf(
    urdf: Path,
    name: str,
    out_dir: Path | None = None,
    q_default=None,
    mu: float = DEFAULT_MU,
    foot_radius: float | None = None,
    armature: tuple[float, float, float] = (0.0, 0.0, 0.0),
    source: str | None = None,
    force: bool = False,
    q_limits=None,
    package_dirs=(),
    use_meshes: bool = True,
    report: list[str] | None = None,
) -> Path:
    """Write ``<out_dir or robots/name>/robot.toml`` and ``<name>.xml``. Returns the robot folder.

    ``q_default``: 3 angles (every leg) or 12 (legs FR, FL, RR, RL); default: inferred (see :func:`_infer_stance`).
    ``q_limits``: 6 angles, LO,HI of abad, hip, knee, for the joint sides the URDF leaves unlimited (default
    +-UNLIMITED_RANGE). ``package_dirs``: folders to look for ``package://`` meshes in (after the URDF's own folder
    tree, before ``ROS_PACKAGE_PATH``). ``use_meshes=False``: no mesh is read (the trunk box comes from its inertia).
    ``report``: if given, the import report's lines are appended to it.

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
    package_dirs = [Path(d) for d in package_dirs]
    _check_options(urdf, q_default, mu, foot_radius, armature, q_limits, package_dirs)
    checked = _precheck_xml(urdf)
    rep = _Report()
    rep.ignored += checked.ignored
    rep.visual_meshes = len(checked.root.findall("link/visual/geometry/mesh"))
    _merge_dummies(checked, rep)
    continuous = _continuous_to_revolute(checked, urdf)
    text = ET.tostring(checked.root, encoding="unicode")
    with _captured_stderr() as said:
        try:
            model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
            error = None
        except Exception as e:  # pinocchio raises plain RuntimeError/ValueError for malformed files
            error = e
    said_text = "".join(said)
    parser_errors = list(dict.fromkeys(  # urdfdom's "Error: ..." lines
        line.split(":", 1)[1].strip() for line in said_text.splitlines() if line.startswith("Error:")))
    if error is not None or parser_errors:
        detail = "; ".join(parser_errors + ([str(error)] if error is not None else []))
        raise URDFImportError(urdf, f"Pinocchio cannot read it: {detail}")
    if said_text:
        sys.stderr.write(said_text)  # not an error: pass it on
    if model.inertias[1].mass <= 0:
        raise URDFImportError(urdf, "the root (trunk) link has no mass/inertia")
    links = {lk.get("name"): lk for lk in checked.root.findall("link")}
    chains = _find_legs(model, links, urdf, package_dirs, use_meshes)
    # Sort legs into FR, FL, RR, RL by where their abad joints sit.
    by_corner = {}
    for c in chains:
        p = model.jointPlacements[c.joints[0]].translation
        corner = ("F" if p[0] > 0 else "R") + ("L" if p[1] > 0 else "R")
        if abs(p[0]) < 1e-6 or abs(p[1]) < 1e-6 or corner in by_corner:
            raise URDFImportError(urdf, f"cannot map legs to FR, FL, RR, RL: abad joint {model.names[c.joints[0]]!r}"
                                  f" at {p.tolist()}")
        by_corner[corner] = c
    legs: dict[str, dict] = {}
    any_rotated = False
    for ln in LEG_NAMES:
        c = by_corner[ln]
        offs, axes, rotated = _fold(model, c)
        any_rotated |= rotated
        lo, hi, dq, tau = _leg_limits(model, checked, c, q_limits, rep, urdf, ln)
        legs[ln] = dict(chain=c, offs=offs, axes=axes, lo=lo, hi=hi, dq=dq, tau=tau)
    # The standing pose.
    if q_default is not None:
        qs = [float(v) for v in q_default]
        for k, ln in enumerate(LEG_NAMES):
            legs[ln]["q"] = np.array(qs[3 * k:3 * k + 3] if len(qs) == 12 else qs)
            legs[ln]["branch_why"] = "from --q-default"
    else:
        for ln, q in _infer_stance(legs, urdf, rep).items():
            legs[ln]["q"] = q
    q_full = pin.neutral(model)
    for ln, L in legs.items():
        c, qd = L["chain"], L["q"]
        for k in range(3):
            if not L["lo"][k] <= qd[k] <= L["hi"][k]:
                raise URDFImportError(urdf, f"leg {ln}: default angle {qd[k]} of joint {model.names[c.joints[k]]!r} "
                                      f"outside its limits [{L['lo'][k]}, {L['hi'][k]}]")
            q_full[model.joints[c.joints[k]].idx_q] = qd[k]
        L["branch"] = knee_branch(L["offs"], L["axes"], qd)
    # The foot radius.
    with_sphere = {ln: L["chain"].foot.radius for ln, L in legs.items() if L["chain"].foot.radius is not None}
    if foot_radius is not None:
        radius, radius_how = float(foot_radius), "--foot-radius"
    elif len(with_sphere) == 4:
        radii = list(with_sphere.values())
        if max(radii) - min(radii) > 1e-12:
            raise URDFImportError(urdf, f"feet have different sphere radii {radii}; pass --foot-radius")
        radius, radius_how = radii[0], "the URDF's foot spheres"
    elif with_sphere:
        ln = next(ln for ln in LEG_NAMES if ln not in with_sphere)
        raise URDFImportError(urdf, f"leg {ln}: the foot link {legs[ln]['chain'].foot.link!r} has no sphere "
                              f"collision; pass --foot-radius (the other feet have spheres of radius "
                              f"{next(iter(with_sphere.values()))})")
    else:
        length = float(np.mean([np.linalg.norm(L["offs"][2]) + np.linalg.norm(L["offs"][3]) for L in legs.values()]))
        radius = round(DEFAULT_FOOT_RADIUS_FRACTION * length, 4)
        radius_how = (f"no foot spheres: the default, {100 * DEFAULT_FOOT_RADIUS_FRACTION:g} % of the leg length "
                      f"{_g(length)} m; --foot-radius sets it")
    taken = set(links)
    for L in legs.values():
        ft = L["chain"].foot
        ft.name = ft.link
        if np.any(ft.local):  # the sphere centre is not a link origin: the MJCF gets a foot body there
            ft.name = f"{ft.link}_foot"
            while ft.name in taken:
                ft.name += "_"
            taken.add(ft.name)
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
    feet_z = []
    for L in legs.values():
        ft = L["chain"].foot
        M = data.oMf[ft.frame]
        feet_z.append(M.translation[2] if not np.any(ft.local) else M.act(ft.local)[2])
    standing_height = -min(feet_z) + radius
    root_link = model.frames[2].name  # first BODY frame of the free-flyer joint: the URDF root link

    legs_toml = []
    for ln, L in legs.items():
        c, offs, axes = L["chain"], L["offs"], L["axes"]
        legs_toml.append(dict(
            leg=ln, joints=[model.names[j] for j in c.joints], foot=c.foot.name, hip_in_trunk=offs[0],
            abad_axis=axes[0], thigh_offset=offs[1], hip_axis=axes[1], knee_offset=offs[2], knee_axis=axes[2],
            foot_offset=offs[3], q_default=L["q"], q_lower=L["lo"], q_upper=L["hi"], dq_max=L["dq"],
            tau_max=L["tau"], armature=np.array(armature, dtype=float)))
    all_q = [leg["q_default"] for leg in legs_toml]
    q_used = all_q[0] if all(np.array_equal(q, all_q[0]) for q in all_q) else np.concatenate(all_q)
    options = f" --q-default {','.join(_fmt(v) for v in q_used)} --mu {_fmt(mu)}"
    if any(armature):
        options += f" --armature {','.join(_fmt(v) for v in armature)}"
    if foot_radius is not None:
        options += f" --foot-radius {_fmt(foot_radius)}"
    if q_limits is not None:
        options += f" --q-limits={','.join(_fmt(v) for v in np.ravel(q_limits))}"
    src = source if source is not None else f"{urdf.name} (imported with Pinocchio {pin.__version__})"
    lines = [
        f"# Robot description for the HKD-MPC toolchain: {name}.",
        f"# Written by `hkd robot import {_comment_text(urdf.name)} --name {name}{options}`",
        "# Edit by hand if you like, then `make generate`.",
        "# Units: SI (kg, m, rad, s, N m). Frames: the trunk frame is the URDF root link frame; the HKD body frame",
        "# has the trunk's axes and its origin at body.com_in_trunk. Leg order FR, FL, RR, RL; joints abad, hip, knee.",
        *(["# The URDF's joint frames carry rotations: offsets and axes are folded into trunk axes at q = 0."]
          if any_rotated else []),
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
    toml_text = "\n".join(lines) + "\n"

    import tomllib

    from .mjcf import mjcf_from_urdf

    try:  # the file we write must read back and validate; messages name the field, not the temporary file
        desc = parse_robot(dest / "robot.toml", tomllib.loads(toml_text))
    except (RobotFileError, tomllib.TOMLDecodeError) as e:
        what = f"{e.field}: {e.problem}" if isinstance(e, RobotFileError) else str(e)
        raise URDFImportError(urdf, f"the imported description is invalid: {what}") from None
    box = _trunk_box(model, links, urdf, package_dirs, use_meshes, rep)
    mj_text = _mujoco_urdf(checked.root, model, [L["chain"] for L in legs.values()], radius, box, rep)
    try:
        xml = mjcf_from_urdf(urdf, desc, root_link, mj_text)
    except ValueError as e:  # MuJoCo parse/compile errors and warnings, a root link MuJoCo does not find
        raise URDFImportError(urdf, f"MuJoCo cannot build the model: {e}") from None
    _write_folder(dest, {"robot.toml": toml_text, f"{name}.xml": xml})
    if report is not None:
        report += _report_lines(model, legs, radius, radius_how, mass, com, inertia, standing_height, rep, continuous,
                                any_rotated)
    return dest


def _report_lines(model, legs, radius, radius_how, mass, com, inertia, standing_height, rep: _Report, continuous,
                  rotated) -> list[str]:
    out = ["legs (found by structure; FR, FL, RR, RL from the abad joint positions, x forward, y left):"]
    for ln, L in legs.items():
        c = L["chain"]
        out.append(f"  {ln}: joints {', '.join(model.names[j] for j in c.joints)}; foot {c.foot.name} "
                   f"({c.foot.how})")
    out.append(f"feet: spheres of radius {_g(radius)} m ({radius_how})")
    out.append(f"total mass {_g(mass, 6)} kg (= SRB mass); CoM in trunk {_g(com, 4)} m")
    rows = "; ".join(" ".join(f"{v: .5f}" for v in row) for row in inertia)
    out.append(f"SRB inertia about the CoM at the standing pose, trunk axes (kg m^2): [{rows}]")
    out.append(f"standing height {_g(standing_height, 5)} m (trunk origin above flat ground, feet touching); pose "
               f"(abad, hip, knee):")
    for ln, L in legs.items():
        out.append(f"  {ln}: {_g(L['q'], 6)} rad, knee {L['branch']} ({L['branch_why']})")
    if rotated:
        out.append("joint frames with rotations: folded into trunk axes at q = 0")
    if continuous:
        out.append(f"continuous joints, treated as revolute: {_shorten(continuous)}")
    pin_merged = [f.name for f in model.frames if str(f.type) == "BODY" and _on_fixed_joint(model, f)]
    if pin_merged:
        out.append(f"merged: {len(pin_merged)} links on fixed joints into their moving parent (Pinocchio; welded "
                   f"bodies in the MJCF): {_shorten(pin_merged)}")
    for m in rep.merged:
        out.append(f"merged: {m}")
    for b in rep.body:
        out.append(b)
    grouped: dict[str, list[str]] = {}
    for jn, what in rep.limits:
        grouped.setdefault(what, []).append(jn)
    for what, names in grouped.items():
        out.append(f"limits: {_shorten(names, 4)}: {what}")
    out.append(f"ignored: visual geometry ({rep.visual_meshes} visual meshes, not read; the MJCF has no visuals)")
    for i in rep.ignored:
        out.append(f"ignored: {i}")
    big = sorted({f"{model.names[j]}" for L in legs.values() for k, j in enumerate(L["chain"].joints)
                  if L["tau"][k] >= PLACEHOLDER_LIMIT or L["dq"][k] >= PLACEHOLDER_LIMIT})
    if big:
        out.append(f"note: effort or velocity limits >= {PLACEHOLDER_LIMIT:g} (N m, rad/s) look like placeholders, on "
                   f"{_shorten(big, 4)}: set tau_max / dq_max in robot.toml")
    return out


def _on_fixed_joint(model, f) -> bool:
    """A BODY frame Pinocchio merged into its joint's body: its parent frame is a FIXED_JOINT frame."""
    return str(model.frames[f.parentFrame].type) == "FIXED_JOINT"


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
