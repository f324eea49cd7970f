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

This module runs the steps; each lives in its own codegen/urdf_*.py module (checks, meshes, legs, stance,
pinocchio, toml, mujoco, report, write).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .robot import ARMATURE_MAX, DQ_MAX, FOOT_RADIUS_MAX, JOINT_LIMIT_MAX, MU_MAX, ROBOTS_DIR, TAU_MAX, name_problem
from .urdf_checks import prepare_urdf
from .urdf_defaults import DEFAULT_MU
from .urdf_errors import URDFImportError
from .urdf_legs import find_legs, foot_radius_of, name_feet
from .urdf_mujoco import _mujoco_urdf, _trunk_box, build_mjcf
from .urdf_pinocchio import build_model, composite_body
from .urdf_report import _Report, report_lines
from .urdf_stance import choose_stance
from .urdf_text import _shown
from .urdf_toml import _command_options, read_back, render_toml
from .urdf_write import _write_folder

# Re-exported: users, tests and codegen/cli.py import these from here, whichever module does the work.
from .urdf_defaults import DEFAULT_FOOT_RADIUS_FRACTION, DUMMY_MASS_FRACTION, PLACEHOLDER_LIMIT  # noqa: F401
from .urdf_defaults import STAND_EXTENSION, UNLIMITED_RANGE  # noqa: F401
from .urdf_geometry import matrix_rpy, rpy_matrix  # noqa: F401
from .urdf_meshes import mesh_search_folders, mesh_vertices, resolve_mesh  # noqa: F401
from .urdf_stance import knee_branch  # noqa: F401


def _check_options(urdf: Path, q_default, mu: float, foot_radius: float | None, armature, q_limits,
                   package_dirs, tau_max=None, dq_max=None) -> None:
    def bad(option: str, value, rule: str):
        raise URDFImportError(urdf, f"{option} {value}: must be {rule}")

    if not (math.isfinite(mu) and 0 < mu <= MU_MAX):
        bad("--mu", mu, f"in (0, {MU_MAX:g}]")
    if foot_radius is not None and not (math.isfinite(foot_radius) and 0 < foot_radius < FOOT_RADIUS_MAX):
        bad("--foot-radius", foot_radius, f"in (0, {FOOT_RADIUS_MAX:g}) m")
    if not (len(armature) == 3 and all(math.isfinite(a) and 0 <= a <= ARMATURE_MAX for a in armature)):
        bad("--armature", ",".join(map(str, armature)), f"3 numbers in [0, {ARMATURE_MAX:g}] kg m^2")
    for option, value, high, unit in (("--tau-max", tau_max, TAU_MAX, "N m"), ("--dq-max", dq_max, DQ_MAX, "rad/s")):
        if value is not None and not (len(value) == 3 and all(math.isfinite(v) and 0 < v <= high for v in value)):
            bad(option, ",".join(map(str, value)), f"3 numbers in (0, {high:g}] {unit} (abad, hip, knee)")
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


def override_limits(legs, model, tau_max, dq_max, rep: _Report) -> None:
    """Replace every leg's torque / velocity limits by the ``--tau-max`` / ``--dq-max`` triples, and say so."""
    for option, value, attr in (("--tau-max", tau_max, "tau"), ("--dq-max", dq_max, "dq")):
        if value is None:
            continue
        for L in legs.values():
            setattr(L, attr, np.array(value, dtype=float))
            rep.limits += [(model.names[j], f"{option} {','.join(f'{v:g}' for v in value)} (the URDF's replaced)")
                           for j in L.chain.joints]


def _destination(urdf: Path, name: str, out_dir: Path | None, force: bool) -> Path:
    """The robot folder to write, once the URDF, the name and the folder (replaced only with ``force``) allow it."""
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
    return dest


def _pinocchio_source(urdf: Path) -> str:
    """robot.toml's default ``source``: the URDF file and the Pinocchio version that read it."""
    import pinocchio as pin

    return f"{urdf.name} (imported with Pinocchio {pin.__version__})"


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
    tau_max: tuple[float, float, float] | None = None,
    dq_max: tuple[float, float, float] | None = None,
) -> Path:
    """Write ``<out_dir or robots/name>/robot.toml`` and ``<name>.xml``. Returns the robot folder.

    ``q_default``: 3 angles (every leg) or 12 (legs FR, FL, RR, RL); default: inferred (see
    :func:`codegen.urdf_stance._infer_stance`).
    ``q_limits``: 6 angles, LO,HI of abad, hip, knee, for the joint sides the URDF leaves unlimited (default
    +-UNLIMITED_RANGE). ``package_dirs``: folders to look for ``package://`` meshes in (after the URDF's own folder
    tree, before ``ROS_PACKAGE_PATH``). ``use_meshes=False``: no mesh is read (the trunk box comes from its inertia).
    ``report``: if given, the import report's lines are appended to it. ``tau_max``, ``dq_max``: joint torque (N m)
    and velocity (rad/s) limits of abad, hip, knee for every leg, replacing the URDF's (where those are placeholders).

    An existing folder is replaced only with ``force`` (other files in it, e.g. a hand-written URDF, are kept). Nothing
    is written unless the whole import succeeds: the folder is built next to the destination and renamed into place."""
    urdf = Path(urdf)
    dest = _destination(urdf, name, out_dir, force)
    package_dirs = [Path(d) for d in package_dirs]
    _check_options(urdf, q_default, mu, foot_radius, armature, q_limits, package_dirs, tau_max, dq_max)
    rep = _Report()
    checked, continuous = prepare_urdf(urdf, rep)
    model = build_model(urdf, ET.tostring(checked.root, encoding="unicode"))
    links = {lk.get("name"): lk for lk in checked.root.findall("link")}
    legs, rotated = find_legs(model, checked, links, urdf, q_limits, rep, package_dirs, use_meshes)
    override_limits(legs, model, tau_max, dq_max, rep)
    q_full = choose_stance(model, legs, q_default, urdf, rep)
    radius, radius_how = foot_radius_of(legs, foot_radius, urdf)
    name_feet(legs, links)
    body = composite_body(model, legs, q_full, radius, urdf)
    root_link = model.frames[2].name  # first BODY frame of the free-flyer joint: the URDF root link
    toml_text = render_toml(urdf, name, source if source is not None else _pinocchio_source(urdf),
                            _command_options(legs, mu, armature, foot_radius, q_limits, tau_max, dq_max), rotated,
                            root_link, body,
                            radius, mu, legs, model, armature)
    desc = read_back(dest, toml_text, urdf)
    box = _trunk_box(model, links, urdf, package_dirs, use_meshes, rep)
    mj_text = _mujoco_urdf(checked.root, model, [L.chain for L in legs.values()], radius, box, rep)
    _write_folder(dest, {"robot.toml": toml_text, f"{name}.xml": build_mjcf(urdf, desc, root_link, mj_text)})
    if report is not None:
        report += report_lines(model, legs, radius, radius_how, body, rep, continuous, rotated)
    return dest
