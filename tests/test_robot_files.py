"""Robot files: validation errors, the URDF importer, and deterministic, all-or-nothing generation."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from codegen import RobotFileError, load_robot
from codegen.cli import _diff_trees
from codegen.emit import GENERATED_DIR, generate
from codegen.urdf_import import URDFImportError, import_urdf

from conftest import REPO, ROBOTS, a1_urdf

A1_IMPORT = dict(q_default=(0.0, 0.8, -1.81), source="example-robot-data 6.0.0: robots/a1_description/urdf/a1.urdf")


def test_import_reproduces_committed_a1(tmp_path):
    out = import_urdf(a1_urdf(), "a1", out_dir=tmp_path / "a1", **A1_IMPORT)
    assert (out / "robot.toml").read_text() == (REPO / "robots/a1/robot.toml").read_text()
    assert (out / "a1.xml").read_text() == (REPO / "robots/a1/a1.xml").read_text()


def test_a1_numbers_match_reference():
    r = load_robot("a1")
    assert r.mass == pytest.approx(13.741, abs=1e-9)
    # Composite inertia at the standing pose, ~diag(0.141, 0.360, 0.390), Ixz ~ -0.0069 (from Cheetah-Software's MiniCheetah.h numbers).
    np.testing.assert_allclose(np.diag(r.inertia), [0.141, 0.360, 0.390], atol=2e-3)
    assert r.inertia[0, 2] == pytest.approx(-0.0069, abs=3e-4)
    np.testing.assert_allclose(r.hip_positions_trunk, [[0.1805, -0.047, 0], [0.1805, 0.047, 0],
                                                       [-0.1805, -0.047, 0], [-0.1805, 0.047, 0]])
    assert [leg.abad_offset for leg in r.legs] == [0.0838] * 4
    assert [leg.thigh_length for leg in r.legs] == [0.2] * 4 and [leg.calf_length for leg in r.legs] == [0.2] * 4
    assert r.foot_radius == 0.02 and np.all(r.tau_max == 33.5)


def test_mini_cheetah_numbers():
    r = load_robot("mini_cheetah")
    assert r.mass == pytest.approx(8.912, abs=1e-6)
    np.testing.assert_allclose(np.abs(r.hip_positions_trunk), [[0.19, 0.049, 0]] * 4)
    assert [leg.thigh_length for leg in r.legs] == [0.209] * 4 and [leg.calf_length for leg in r.legs] == [0.195] * 4
    np.testing.assert_allclose(r.q_default, [[0, -0.8, 1.6]] * 4)


@pytest.mark.parametrize("name", ROBOTS)
def test_public_description_api(name):
    r = load_robot(name)
    assert r.inertia.shape == (3, 3) and r.hip_positions.shape == (4, 3) and r.q_default.shape == (4, 3)
    assert r.mass > 0 and 0 < r.mu < 2
    assert r.q_lower.shape == r.q_upper.shape == r.tau_max.shape == (4, 3)


def _bad_copy(tmp_path: Path, edit) -> Path:
    src = REPO / "robots/a1"
    dst = tmp_path / "a1"
    shutil.copytree(src, dst)
    p = dst / "robot.toml"
    p.write_text(edit(p.read_text()))
    return p


BAD_FILES = [
    ("missing mass", lambda t: re.sub(r"(?m)^mass = .*\n", "", t), "body.mass", "missing"),
    ("string mass", lambda t: re.sub(r"(?m)^mass = .*$", 'mass = "heavy"', t), "body.mass", "must be a number"),
    ("negative mass", lambda t: re.sub(r"(?m)^mass = .*$", "mass = -1.0", t), "body.mass", "must be > 0"),
    ("zero mass", lambda t: re.sub(r"(?m)^mass = .*$", "mass = 0", t), "body.mass", "must be > 0"),
    ("inertia not PD", lambda t: re.sub(r"  \[0\.1413[^\]]*\],", "  [-0.1, 0.0, 0.0],", t), "body.inertia",
     "symmetric"),
    ("inertia negative", lambda t: re.sub(r"(?s)inertia = \[.*?\n\]", "inertia = [[-0.1, 0, 0], [0, 0.3, 0], "
                                          "[0, 0, 0.3]]", t), "body.inertia", "positive definite"),
    ("triangle", lambda t: re.sub(r"(?s)inertia = \[.*?\n\]", "inertia = [[0.01, 0, 0], [0, 0.02, 0], "
                                  "[0, 0, 0.5]]", t), "body.inertia", "triangle inequality"),
    ("short vector", lambda t: t.replace("hip_in_trunk = [0.1805, -0.047, 0.0]", "hip_in_trunk = [0.1805, -0.047]"),
     "legs.FR.hip_in_trunk", "list of 3"),
    ("missing leg", lambda t: t.replace("[legs.RL]", "[legs.XX]"), "legs.RL", "missing"),
    ("bad friction", lambda t: re.sub(r"(?m)^mu = .*$", "mu = -0.5", t), "contact.mu", "must be > 0"),
    ("default outside limits", lambda t: t.replace("q_default = [0.0, 0.8, -1.81]", "q_default = [0.0, 0.8, 1.0]", 1),
     "legs.FR.q_default[2]", "outside limits"),
    ("toml syntax", lambda t: t + "\nthis is not toml\n", "(syntax)", ""),
]


@pytest.mark.parametrize("label,edit,field,problem", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_robot_file_names_file_and_field(tmp_path, label, edit, field, problem):
    path = _bad_copy(tmp_path, edit)
    with pytest.raises(RobotFileError) as e:
        load_robot(path)
    assert e.value.field == field and str(path) in str(e.value) and problem in e.value.problem


def test_failed_generation_leaves_generated_unchanged(tmp_path):
    out = tmp_path / "generated"
    generate("a1", out)
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    bad = _bad_copy(tmp_path, lambda t: re.sub(r"(?m)^mass = .*$", "mass = -3.0", t))
    with pytest.raises(RobotFileError):
        generate(bad, out)
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before


def test_generation_is_deterministic_and_matches_committed(tmp_path):
    for r in ROBOTS:
        generate(r, tmp_path / "one")
        generate(r, tmp_path / "two")
    assert _diff_trees(tmp_path / "one", tmp_path / "two") == []
    assert _diff_trees(GENERATED_DIR, tmp_path / "one") == []
    text = "".join(p.read_text() for p in (tmp_path / "one").rglob("*.[ch]"))
    assert not re.search(r"\b(19|20)\d\d-\d\d-\d\d\b", text), "generated code must not carry dates"


def _public_api() -> set[str]:
    """The functions the public headers declare with HKD_API (runtime_c/include/*.h)."""
    import re

    names: set[str] = set()
    for header in (REPO / "runtime_c" / "include").glob("*.h"):
        names.update(re.findall(r"HKD_API[^;{(]*?\b(hkd_\w+)\s*\(", header.read_text()))
    return names


def test_exported_symbols_are_prefixed():
    """Generated symbols carry the robot name; the runtime exports only its public hkd_ API, the functions its
    headers declare (internals are hidden)."""
    public = _public_api()
    assert {"hkd_mpc_replan", "hkd_controller_step", "hkd_async_create", "hkd_estimator_update"} <= public
    for r in ROBOTS:
        lib = REPO / "build" / r / f"lib{r}_hkd.so"
        out = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True, check=True)
        syms = [line.split()[-1] for line in out.stdout.splitlines() if line.split()[1] in "TDRB"]
        bad = [s for s in syms if not (s.startswith(f"{r}_") or s in public)]
        assert syms and not bad, bad
        assert "backward_sweep" not in syms and "hkd_eval" not in syms and "hkd_step_replan" not in syms


def _urdf_edit(tmp_path: Path, edit) -> Path:
    p = tmp_path / "robot.urdf"
    p.write_text(edit(a1_urdf().read_text()))
    return p


def test_import_rejects_three_legged_robot(tmp_path):
    def drop_rl(t):  # turn RL's abad joint fixed: 11 revolute joints
        return re.sub(r'<joint name="RL_hip_joint" type="revolute">', '<joint name="RL_hip_joint" type="fixed">', t)

    with pytest.raises(URDFImportError, match="expected 12 revolute joints"):
        import_urdf(_urdf_edit(tmp_path, drop_rl), "bad", out_dir=tmp_path / "out")
    assert not (tmp_path / "out" / "robot.toml").exists()


def test_import_rejects_missing_inertia(tmp_path):
    def no_calf_mass(t):
        return re.sub(r'(<link name="FR_calf">.*?)<inertial>.*?</inertial>', r"\1", t, flags=re.S)

    def no_foot_mass(t):
        return re.sub(r'(<link name="FR_foot">.*?)<inertial>.*?</inertial>', r"\1", t, flags=re.S)

    def both(t):
        return no_foot_mass(no_calf_mass(t))

    with pytest.raises(URDFImportError, match="FR_calf_joint.*no mass"):
        import_urdf(_urdf_edit(tmp_path, both), "bad", out_dir=tmp_path / "out")


def test_import_rejects_unmappable_legs(tmp_path):
    def move_rl(t):  # put RL's hip on the RR corner: two legs on one corner
        return t.replace('<origin rpy="0 0 0" xyz="-0.1805 0.047 0"/>', '<origin rpy="0 0 0" xyz="-0.1805 -0.05 0"/>')

    with pytest.raises(URDFImportError, match="cannot map legs"):
        import_urdf(_urdf_edit(tmp_path, move_rl), "bad", out_dir=tmp_path / "out")


def test_import_rejects_bad_name_and_missing_file(tmp_path):
    with pytest.raises(URDFImportError, match="lower-case C identifier"):
        import_urdf(a1_urdf(), "A1-robot", out_dir=tmp_path)
    with pytest.raises(URDFImportError, match="file not found"):
        import_urdf(tmp_path / "nope.urdf", "x", out_dir=tmp_path)


def recipe_commands(name: str, urdf: Path) -> list[str]:
    """The shell commands of docs/adding-a-robot.md's recipe, as written there, for robot ``name`` from ``urdf``:
    options in [brackets] dropped, comments cut, the placeholders replaced."""
    text = (REPO / "docs" / "adding-a-robot.md").read_text()
    block = re.search(r"## The recipe\n+```sh\n(.*?)```", text, flags=re.S)
    assert block, "docs/adding-a-robot.md: no ```sh block under '## The recipe'"
    commands = []
    for line in block.group(1).splitlines():
        line = re.sub(r"\s+\[[^\]]*\]", "", line.split("#")[0]).strip()
        if line:
            commands.append(line.replace("path/to/robot.urdf", str(urdf)).replace("my_robot", name))
    return commands


def test_new_robot_recipe_runs_literally():
    """The documented recipe, command for command, on go1 of example-robot-data imported here: import, show,
    generate, build, check, and a 5 s trot that must not fall. Runs in the repository; removes what it made."""
    from conftest import example_robot_data

    name = "zz_recipe_test"
    made = [REPO / "robots" / name, REPO / "generated" / name, REPO / "build" / name, REPO / "build/sim",
            REPO / "build/show" / f"{name}.png"]
    existed = {p: p.exists() for p in made}
    commands = recipe_commands(name, example_robot_data() / "go1_description/urdf/go1.urdf")
    assert [c.split()[0:2] for c in commands][0] == [".venv/bin/hkd", "robot"], commands
    try:
        for command in commands:
            r = subprocess.run(command, shell=True, cwd=REPO, capture_output=True, text=True)
            assert r.returncode == 0, f"{command}:\n{r.stdout[-2000:]}{r.stderr[-2000:]}"
        assert (REPO / "build/show" / f"{name}.png").stat().st_size > 10_000
        assert re.search(r"^\s*fell\s+False$", r.stdout, flags=re.M), r.stdout  # the last command: the trot
    finally:
        for p in made:
            if not existed[p]:
                shutil.rmtree(p, ignore_errors=True) if p.is_dir() else p.unlink(missing_ok=True)


def test_import_rejects_foot_without_sphere_and_missing_limits(tmp_path):
    def no_foot_sphere(t):  # drop FR_foot's collision sphere
        return re.sub(r'(<link name="FR_foot">.*?)<collision>.*?</collision>', r"\1", t, flags=re.S)

    with pytest.raises(URDFImportError, match="no sphere collision; pass --foot-radius"):
        import_urdf(_urdf_edit(tmp_path, no_foot_sphere), "bad", out_dir=tmp_path / "out")

    def no_limits(t):  # FR knee without a <limit> element
        return re.sub(r'(<joint name="FR_calf_joint" type="revolute">.*?)<limit[^>]*/>', r"\1", t, flags=re.S)

    with pytest.raises(URDFImportError, match="FR_calf_joint.*no (position|velocity/effort) limits"):
        import_urdf(_urdf_edit(tmp_path, no_limits), "bad", out_dir=tmp_path / "out")
