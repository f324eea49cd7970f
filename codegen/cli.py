"""``hkd``: the toolchain's command line.

  hkd robot import URDF --name NAME   write robots/NAME/ (robot.toml + MJCF) from a 12-joint quadruped URDF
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


def _progress(items, desc: str):
    from tqdm import tqdm

    return tqdm(items, desc=desc, unit="fn", leave=False, disable=not sys.stderr.isatty())  # items None: a counter


def cmd_import(a: argparse.Namespace) -> int:
    from .urdf_import import URDFImportError, import_urdf

    try:
        dest = import_urdf(Path(a.urdf), a.name, out_dir=Path(a.out) if a.out else None, q_default=a.q_default,
                           mu=a.mu, foot_radius=a.foot_radius, armature=a.armature, source=a.source, force=a.force)
    except (URDFImportError, RobotFileError) as e:  # a problem with the URDF, the options or the destination
        one_line = "; ".join(s.strip() for s in str(e).splitlines() if s.strip())
        print(f"hkd robot import: error: {one_line}", file=sys.stderr)
        return 1
    print(f"wrote {dest}/robot.toml and {dest}/{a.name}.xml; next: make generate ROBOT={a.name} && make ROBOT={a.name}")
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
    imp.add_argument("--q-default", type=_triple, default=None, metavar="ABAD,HIP,KNEE",
                     help="standing joint angles for every leg (rad); default: found by inverse kinematics")
    imp.add_argument("--mu", type=float, default=0.7, help="friction coefficient (default 0.7)")
    imp.add_argument("--foot-radius", type=float, default=None, help="override the foot sphere radius (m)")
    imp.add_argument("--armature", type=_triple, default=(0.0, 0.0, 0.0), metavar="ABAD,HIP,KNEE",
                     help="reflected rotor inertia per joint for the simulator (kg m^2)")
    imp.add_argument("--source", default=None, help="text for the file's source field")
    imp.add_argument("--out", default=None, help="output folder (default robots/NAME)")
    imp.add_argument("--force", action="store_true", help="replace an existing robot folder (its other files are kept)")
    imp.set_defaults(func=cmd_import)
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
