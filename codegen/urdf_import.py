"""Import a 12-joint quadruped URDF with Pinocchio: write ``robots/<name>/robot.toml`` and a MuJoCo MJCF.

The legs are found by structure, not by name: four chains of three revolute joints hanging off the root link, sorted
into FR, FL, RR, RL by the sign of each abad joint's position (x forward, y left). The SRB mass and inertia are the
composite values at the standing pose, from Pinocchio's centroidal composite rigid-body algorithm (ccrba).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .robot import LEG_NAMES, NAME_CHARS, ROBOTS_DIR, RobotFileError, check_inertia, parse_robot

DEFAULT_MU = 0.7  # the HKD-MPC authors' value (the authors' implementation notes)


class URDFImportError(ValueError):
    """The URDF is not a 12-joint quadruped this toolchain can map. The message names the file and what is wrong."""

    def __init__(self, path: Path | str, problem: str):
        super().__init__(f"{path}: {problem}")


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


def _precheck_xml(urdf: Path) -> None:
    """Problems urdfdom reports only on stderr, turned into errors that name the joint."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as e:
        raise URDFImportError(urdf, f"not valid XML: {e}") from None
    if root.tag != "robot":
        raise URDFImportError(urdf, f"root element is <{root.tag}>, expected <robot>")
    for j in root.iter("joint"):
        if j.get("type") == "revolute" and j.find("limit") is None:
            raise URDFImportError(urdf, f"joint {j.get('name')!r} has no position limits (<limit lower upper>)")


def _fmt(v) -> str:
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_fmt(e) for e in v) + "]"
    f = float(v)
    return repr(0.0 if f == 0 else f)


def import_urdf(
    urdf: Path,
    name: str,
    out_dir: Path | None = None,
    q_default: tuple[float, float, float] | None = None,
    mu: float = DEFAULT_MU,
    foot_radius: float | None = None,
    armature: tuple[float, float, float] = (0.0, 0.0, 0.0),
    source: str | None = None,
) -> Path:
    """Write ``<out_dir or robots/name>/robot.toml`` and ``<name>.xml``. Returns the robot folder.

    Nothing is written unless the whole import succeeds (files go to a temporary folder first)."""
    import pinocchio as pin

    urdf = Path(urdf)
    if not urdf.is_file():
        raise URDFImportError(urdf, "file not found")
    if not name or not set(name) <= NAME_CHARS or name[0].isdigit():
        raise URDFImportError(urdf, f"robot name {name!r} must be a lower-case C identifier (a-z, 0-9, _)")
    _precheck_xml(urdf)
    try:
        model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        geom = pin.buildGeomFromUrdf(model, str(urdf), pin.COLLISION)
    except Exception as e:  # pinocchio raises plain RuntimeError/ValueError for malformed files
        raise URDFImportError(urdf, f"Pinocchio cannot read it: {e}") from None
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
    check_inertia(urdf, "composite inertia", inertia)
    feet_z = [data.oMf[model.getFrameId(leg["foot"])].translation[2] for leg in legs_toml]
    standing_height = -min(feet_z) + radius
    root_link = model.frames[2].name  # first BODY frame of the free-flyer joint: the URDF root link

    q_used = legs_toml[0]["q_default"]
    armature_opt = f" --armature {','.join(_fmt(v) for v in armature)}" if any(armature) else ""
    src = source or f"{urdf.name} (imported with Pinocchio {pin.__version__})"
    lines = [
        f"# Robot description for the HKD-MPC toolchain: {name}.",
        f"# Written by `hkd robot import {urdf.name} --name {name} --q-default {','.join(_fmt(v) for v in q_used)}"
        f" --mu {_fmt(mu)}{armature_opt}`",
        "# Edit by hand if you like, then `make generate`.",
        "# Units: SI (kg, m, rad, s, N m). Frames: the trunk frame is the URDF root link frame; the HKD body frame",
        "# has the trunk's axes and its origin at body.com_in_trunk. Leg order FR, FL, RR, RL; joints abad, hip, knee.",
        "",
        f"name = {name!r}".replace("'", '"'),
        f"source = {src!r}".replace("'", '"'),
        f'mjcf = "{name}.xml"',
        f'root_link = "{root_link}"',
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
        lines += ["", f"[legs.{leg['leg']}]", f"joints = {leg['joints']!r}".replace("'", '"'),
                  f"foot = \"{leg['foot']}\""]
        for key in ("hip_in_trunk", "abad_axis", "thigh_offset", "hip_axis", "knee_offset", "knee_axis", "foot_offset",
                    "q_default", "q_lower", "q_upper", "dq_max", "tau_max", "armature"):
            lines.append(f"{key} = {_fmt(leg[key])}")
    text = "\n".join(lines) + "\n"

    dest = Path(out_dir) if out_dir is not None else ROBOTS_DIR / name
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}-import-", dir=dest.parent))
    try:
        (tmp / "robot.toml").write_text(text)
        import tomllib

        desc = parse_robot(tmp / "robot.toml", tomllib.loads(text))  # the file we write must validate
        from .mjcf import mjcf_from_urdf

        (tmp / f"{name}.xml").write_text(mjcf_from_urdf(urdf, desc, root_link))
        # Keep other files already in the folder (e.g. a hand-written URDF); replace only ours.
        dest.mkdir(exist_ok=True)
        for f in tmp.iterdir():
            os.replace(f, dest / f.name)
    except RobotFileError as e:
        raise URDFImportError(urdf, f"imported description is invalid: {e}") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return dest
