"""URDF values, checked in the XML before Pinocchio or MuJoCo see them, and the edits both need (dummy links merged,
continuous joints made revolute).

urdfdom (Pinocchio's parser) drops an inertial it cannot read with only a message on stderr, and MuJoCo takes a NaN
with a warning; either would import another robot than the file describes. Every message names the file, the link
or joint, and the attribute with its value."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .robot import DQ_MAX, GYRATION_RADIUS_MAX, JOINT_LIMIT_MAX, LENGTH_MAX, MASS_MAX, TAU_MAX
from .urdf_defaults import DUMMY_MASS_FRACTION, UNLIMITED_RANGE
from .urdf_errors import URDFImportError
from .urdf_geometry import _origin
from .urdf_report import _Report
from .urdf_text import _num, _shorten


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


def _read_xml(urdf: Path) -> ET.Element:
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as e:
        raise URDFImportError(urdf, f"not valid XML: {e}") from None
    except OSError as e:
        raise URDFImportError(urdf, f"cannot be read: {e.strerror or e}") from None
    if root.tag != "robot":
        raise URDFImportError(urdf, f"root element is <{root.tag}>, expected <robot>")
    return root


def _check_links(urdf: Path, root: ET.Element) -> tuple[float, float]:
    """Every link's numbers and mass, then its inertia (a dummy's is judged by the total mass). Returns the total
    mass and the dummy limit."""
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
    return total, dummy_limit


def _check_joints(urdf: Path, root: ET.Element) -> tuple[dict[str, _JointLimits], list[str]]:
    """Every joint's numbers; the limits of the moving ones, and the fixed joints that carry an axis or limits."""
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
    return limits, fixed_with_extras


def _precheck_xml(urdf: Path) -> _Checked:
    """Structure and every numeric value of the URDF, before Pinocchio and MuJoCo read it."""
    root = _read_xml(urdf)
    total, dummy_limit = _check_links(urdf, root)
    limits, fixed_with_extras = _check_joints(urdf, root)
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


def _joint_graph(root: ET.Element) -> tuple[dict[str, ET.Element], dict[str, list[ET.Element]]]:
    """Per link, the joint it hangs on, and the joints hanging on it."""
    parent_joint = {}
    children: dict[str, list[ET.Element]] = {}
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is not None and c is not None:
            parent_joint[c.get("link")] = j
            children.setdefault(p.get("link"), []).append(j)
    return parent_joint, children


def _merge_target(name: str, links: dict[str, ET.Element], parent_joint, children):
    """The link a dummy is fixed to (its parent; for the root link, its heaviest fixed child), or None, and the
    dummy's frame (xyz, R) in that link's frame."""
    j = parent_joint.get(name)
    if j is not None and j.get("type") == "fixed":
        xyz, R = _origin(j)
        return links.get(j.find("parent").get("link")), xyz, R
    if j is None:
        fixed = [c for c in children.get(name, []) if c.get("type") == "fixed"
                 and links.get(c.find("child").get("link")) is not None]
        if fixed:
            def mass(jc):
                el = links[jc.find("child").get("link")].find("inertial")
                return float(el.find("mass").get("value")) if el is not None else 0.0
            jc = max(fixed, key=mass)
            t_c, R_c = _origin(jc)
            return links[jc.find("child").get("link")], -R_c.T @ t_c, R_c.T
    return None, None, None


def _merge_dummies(checked: _Checked, report: _Report) -> None:
    """Merge the dummies whose inertia is not a rigid body's (MuJoCo refuses them) into the link they are fixed to."""
    links = {lk.get("name"): lk for lk in checked.root.findall("link")}
    parent_joint, children = _joint_graph(checked.root)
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
        target, xyz, R = _merge_target(name, links, parent_joint, children)
        where = f"dummy link {name!r} ({m:g} kg < {DUMMY_MASS_FRACTION:g} x total, inertia not a rigid body's)"
        link.remove(inertial)
        if target is not None:
            _merge_inertial(target, inertial, xyz, R)
            report.merged.append(f"{where}: merged into {target.get('name')!r} (as Pinocchio merges fixed joints)")
        else:
            report.merged.append(f"{where}: dropped (no link is fixed to it)")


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


def prepare_urdf(urdf: Path, rep: _Report) -> tuple[_Checked, list[str]]:
    """The checked URDF, edited for Pinocchio and MuJoCo (dummies merged, continuous joints made revolute), and the
    names of the continuous joints."""
    checked = _precheck_xml(urdf)
    rep.ignored += checked.ignored
    rep.visual_meshes = len(checked.root.findall("link/visual/geometry/mesh"))
    _merge_dummies(checked, rep)
    return checked, _continuous_to_revolute(checked, urdf)
