"""``hkd``: the toolchain's command line.

  hkd robot import URDF --name NAME   write robots/NAME/ (robot.toml + MJCF) from a 12-joint quadruped URDF
  hkd robot show NAME_OR_FOLDER       render the robot standing to a PNG, feet and CoM marked
  hkd generate [ROBOT ...]            regenerate generated/ROBOT/ (all robots by default)
  hkd check-generated                 regenerate into a temporary folder and compare with generated/
(``hkd check`` and ``hkd bench``, on the compiled model, are added by hkd/checks.py; the simulator's commands by
sim/cli.py, which builds the ``hkd`` command.)
"""

from __future__ import annotations

import argparse
import filecmp
import sys
import tempfile
from pathlib import Path

from .robot import RobotFileError, list_robots


def _triple(text: str) -> tuple[float, float, float]:
    parts = [p for p in text.replace(",", " ").split() if p]
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected 3 numbers (abad, hip, knee), got {text!r}")
    try:
        a, b, c = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 3 numbers (abad, hip, knee), got {text!r}") from None
    return a, b, c


def _numbers(text: str, counts: tuple[int, ...], what: str) -> tuple[float, ...]:
    parts = [p for p in text.replace(",", " ").replace(":", " ").replace(";", " ").split() if p]
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        vals = ()
    if len(vals) not in counts:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return vals


def _q_default(text: str) -> tuple[float, ...]:
    return _numbers(text, (3, 12), "3 numbers (abad, hip, knee: every leg) or 12 (legs FR, FL, RR, RL)")


def _q_limits(text: str) -> tuple[float, ...]:
    return _numbers(text, (6,), "6 numbers LO,HI for abad, hip and knee")


def _progress(items, desc: str):
    from tqdm import tqdm

    return tqdm(items, desc=desc, unit="fn", leave=False, disable=not sys.stderr.isatty())  # items None: a counter


def cmd_import(a: argparse.Namespace) -> int:
    from .urdf_import import URDFImportError, import_urdf

    report: list[str] = []
    try:
        dest = import_urdf(Path(a.urdf), a.name, out_dir=Path(a.out) if a.out else None, q_default=a.q_default,
                           mu=a.mu, foot_radius=a.foot_radius, armature=a.armature, source=a.source, force=a.force,
                           q_limits=a.q_limits, package_dirs=a.package_dir or (), use_meshes=not a.no_meshes,
                           report=report, tau_max=a.tau_max, dq_max=a.dq_max)
    except (URDFImportError, RobotFileError) as e:  # a problem with the URDF, the options or the destination
        one_line = "; ".join(s.strip() for s in str(e).splitlines() if s.strip())
        print(f"hkd robot import: error: {one_line}", file=sys.stderr)
        return 1
    print(f"imported {a.urdf} as {a.name!r}:")
    print("\n".join("  " + line for line in report))
    print(f"wrote {dest}/robot.toml and {dest}/{a.name}.xml; next: make generate ROBOT={a.name} && make ROBOT={a.name}")
    return 0


def cmd_show(a: argparse.Namespace) -> int:
    """Render the robot's MJCF at its standing pose (the ``home`` keyframe) to a PNG, feet and CoM marked."""
    import os

    from .robot import load_robot

    try:
        desc = load_robot(a.robot)
    except RobotFileError as e:
        print(f"hkd robot show: error: {e}", file=sys.stderr)
        return 1
    out = Path(a.out) if a.out else Path("build") / "show" / f"{desc.name}.png"
    os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen, no display needed; read when mujoco is first imported
    gl = os.environ["MUJOCO_GL"]
    try:
        import mujoco
    except (ImportError, RuntimeError) as e:  # e.g. "invalid value for environment variable MUJOCO_GL"
        print(f"hkd robot show: error: no OpenGL for offscreen rendering (MUJOCO_GL={gl}): {e}", file=sys.stderr)
        return 1
    import warnings

    import numpy as np

    from .mjcf import mujoco_warnings_raise

    try:
        with mujoco_warnings_raise():
            model = mujoco.MjModel.from_xml_path(str(desc.mjcf))
    except ValueError as e:
        print(f"hkd robot show: error: {desc.mjcf}: MuJoCo cannot load it: {e}", file=sys.stderr)
        return 1
    try:
        with warnings.catch_warnings():  # glfw warns about the missing display before it fails
            warnings.simplefilter("ignore")
            renderer = mujoco.Renderer(model, height=480, width=640)
    except Exception as e:  # noqa: BLE001 - any GL failure: no display, no EGL or OSMesa
        one_line = " ".join(str(e).split())
        print(f"hkd robot show: error: no OpenGL for offscreen rendering (MUJOCO_GL={gl}): {one_line}",
              file=sys.stderr)
        return 1
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key >= 0:
        mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    free = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "floating_base")
    trunk = int(model.jnt_bodyid[free]) if free >= 0 else 1
    com = data.subtree_com[trunk].copy()
    feet = [data.xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, leg.foot)].copy() for leg in desc.legs]
    span = max(float(np.ptp(np.array(feet)[:, 0])), float(np.ptp(np.array(feet)[:, 1])), desc.standing_height)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = [com[0], com[1], 0.6 * com[2]]
    cam.distance, cam.azimuth, cam.elevation = 2.6 * span, 135.0, -20.0
    renderer.update_scene(data, camera=cam)
    scene = renderer.scene
    for i in range(scene.ngeom):  # the model's own geometry see-through, so that the markers show
        if scene.geoms[i].objid != mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor"):
            scene.geoms[i].rgba[3] = min(scene.geoms[i].rgba[3], 0.35)

    def mark(pos, size, rgba, kind=mujoco.mjtGeom.mjGEOM_SPHERE, mat=np.eye(3)):
        if scene.ngeom < scene.maxgeom:
            mujoco.mjv_initGeom(scene.geoms[scene.ngeom], kind, np.asarray(size, float), np.asarray(pos, float),
                                mat.flatten(), np.asarray(rgba, np.float32))
            scene.ngeom += 1

    def link(a, b, width, rgba):
        if scene.ngeom < scene.maxgeom:
            g = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).flatten(),
                                np.asarray(rgba, np.float32))
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, width, np.asarray(a, float), np.asarray(b, float))
            scene.ngeom += 1

    for leg, foot in zip(desc.legs, feet):  # the leg skeleton: abad, hip and knee axes' anchors, foot centre
        pts = [data.xanchor[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, jn)].copy() for jn in leg.joints]
        pts.append(foot)
        for a_, b_ in zip(pts, pts[1:]):
            link(a_, b_, 0.25 * desc.foot_radius, [0.2, 0.3, 0.9, 1.0])
        for p in pts[:3]:
            mark(p, [0.45 * desc.foot_radius] * 3, [0.1, 0.1, 0.4, 1.0])

    for p in feet:  # foot-sphere centres (red) and their contact points on the floor (small, dark)
        mark(p, [1.15 * desc.foot_radius] * 3, [0.9, 0.1, 0.1, 0.6])
        mark([p[0], p[1], 0.001], [0.4 * desc.foot_radius] * 3, [0.2, 0.0, 0.0, 1.0])
    r_com = 0.08 * desc.standing_height
    mark(com, [r_com] * 3, [0.1, 0.9, 0.2, 0.9])  # CoM (green) and its ground projection
    mark([com[0], com[1], com[2] / 2], [0.1 * r_com, 0.1 * r_com, com[2] / 2], [0.1, 0.9, 0.2, 0.6],
         mujoco.mjtGeom.mjGEOM_CYLINDER)
    image = renderer.render()
    renderer.close()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        import imageio.v3 as iio

        iio.imwrite(out, image, extension=".png")
    except OSError as e:
        print(f"hkd robot show: error: {out}: cannot write: {e.strerror or e}", file=sys.stderr)
        return 1
    print(f"wrote {out}: {desc.name} standing (trunk at {desc.standing_height:.4g} m), feet red, CoM green "
          f"({com[0]:.3f}, {com[1]:.3f}, {com[2]:.3f}) m")
    return 0


def _generate_all(robots: list[str], out_root: Path) -> None:
    from .emit import generate
    from .robot import load_robot

    for r in robots:  # validate every robot file before writing anything
        load_robot(r)
    for r in robots:
        bar = _progress(None, f"generate {r}")
        generate(r, out_root, progress=lambda _k: bar.update(1))
        bar.close()


def cmd_generate(a: argparse.Namespace) -> int:
    from .emit import GENERATED_DIR

    robots = a.robots or list_robots()
    try:
        _generate_all(robots, Path(a.out) if a.out else GENERATED_DIR)
    except RobotFileError as e:
        print(f"hkd generate: error: {e}\nhkd generate: generated/ was left unchanged", file=sys.stderr)
        return 1
    print(f"generated {', '.join(robots)}")
    return 0


def _diff_trees(a: Path, b: Path) -> list[str]:
    out = []
    cmp = filecmp.dircmp(a, b, ignore=[])
    out += [f"only in {a}: {n}" for n in cmp.left_only if not n.startswith(".")]
    out += [f"only in {b}: {n}" for n in cmp.right_only if not n.startswith(".")]
    _, mismatch, errors = filecmp.cmpfiles(a, b, cmp.common_files, shallow=False)
    out += [f"differs: {a / n}" for n in mismatch + errors]
    for d in cmp.common_dirs:
        if not d.startswith("."):
            out += _diff_trees(a / d, b / d)
    return out


def cmd_check_generated(a: argparse.Namespace) -> int:
    from .emit import GENERATED_DIR

    with tempfile.TemporaryDirectory(prefix="hkd-regen-") as tmp:
        _generate_all(list_robots(), Path(tmp))
        diffs = _diff_trees(GENERATED_DIR, Path(tmp))
    if diffs:
        print("generated/ differs from a fresh regeneration (run `make generate` and commit):", file=sys.stderr)
        print("\n".join("  " + d for d in diffs), file=sys.stderr)
        return 1
    print(f"generated/ matches a fresh regeneration ({', '.join(list_robots())})")
    return 0


def build_parser() -> tuple[argparse.ArgumentParser, argparse._SubParsersAction]:
    """The code-generation commands; ``sim.cli`` adds the others to the same ``hkd`` command."""
    p = argparse.ArgumentParser(prog="hkd", description="HKD-MPC toolchain: robot -> CasADi model -> C -> MPC.")
    sub = p.add_subparsers(dest="cmd", required=True)
    rob = sub.add_parser("robot", help="robot descriptions").add_subparsers(dest="robot_cmd", required=True)
    imp = rob.add_parser("import", help="write robots/NAME/ from a 12-joint quadruped URDF")
    imp.add_argument("urdf", help="path to the URDF")
    imp.add_argument("--name", required=True, help="robot name: a lower-case C identifier, used as symbol prefix")
    imp.add_argument("--q-default", type=_q_default, default=None, metavar="ABAD,HIP,KNEE",
                     help="standing joint angles (rad), one triple for every leg or 12 numbers for FR, FL, RR, RL "
                          "(negative first value: --q-default=-0.1,...); default: found by inverse kinematics")
    imp.add_argument("--q-limits", type=_q_limits, default=None, metavar="LO,HI,LO,HI,LO,HI",
                     help="limits (rad) of abad, hip, knee where the URDF gives none (continuous joints, limits "
                          "beyond +-2 pi); default +-pi")
    imp.add_argument("--mu", type=float, default=0.7, help="friction coefficient (default 0.7)")
    imp.add_argument("--foot-radius", type=float, default=None,
                     help="foot sphere radius (m); default: the URDF's foot spheres, else 5 %% of the leg length")
    imp.add_argument("--package-dir", action="append", default=None, metavar="DIR",
                     help="a folder to look for package:// meshes in (repeatable); searched after the URDF's own "
                          "folder tree, before ROS_PACKAGE_PATH")
    imp.add_argument("--no-meshes", action="store_true",
                     help="read no mesh: the trunk's collision box comes from its inertia")
    imp.add_argument("--armature", type=_triple, default=(0.0, 0.0, 0.0), metavar="ABAD,HIP,KNEE",
                     help="reflected rotor inertia per joint for the simulator (kg m^2)")
    imp.add_argument("--tau-max", type=_triple, default=None, metavar="ABAD,HIP,KNEE",
                     help="joint torque limits (N m) for every leg, replacing the URDF's (use where those are "
                          "placeholders)")
    imp.add_argument("--dq-max", type=_triple, default=None, metavar="ABAD,HIP,KNEE",
                     help="joint velocity limits (rad/s) for every leg, replacing the URDF's")
    imp.add_argument("--source", default=None, help="text for the file's source field")
    imp.add_argument("--out", default=None, help="output folder (default robots/NAME)")
    imp.add_argument("--force", action="store_true", help="replace an existing robot folder (its other files are kept)")
    imp.set_defaults(func=cmd_import)
    show = rob.add_parser("show", help="render a robot at its standing pose to a PNG (feet and CoM marked)")
    show.add_argument("robot", metavar="NAME_OR_FOLDER", help="a robot in robots/, or a robot folder or robot.toml")
    show.add_argument("--out", default=None, metavar="PNG", help="output image (default build/show/NAME.png)")
    show.set_defaults(func=cmd_show)
    gen = sub.add_parser("generate", help="regenerate generated/ROBOT/")
    gen.add_argument("robots", nargs="*", help="robot names (default: all in robots/)")
    gen.add_argument("--out", default=None, help="output root (default generated/)")
    gen.set_defaults(func=cmd_generate)
    chk = sub.add_parser("check-generated", help="fail if generated/ differs from a fresh regeneration")
    chk.set_defaults(func=cmd_check_generated)
    return p, sub


def main(argv: list[str] | None = None) -> int:
    p, _ = build_parser()
    a = p.parse_args(argv)
    return a.func(a)


if __name__ == "__main__":
    sys.exit(main())
