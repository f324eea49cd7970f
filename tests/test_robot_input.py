"""Bad robot input is refused in one line naming the file, the field and the value; imports are all-or-nothing.

Robot files are temporary copies of robots/a1/robot.toml edited per test; URDFs are edits of the Mini Cheetah URDF
(primitive geometry, fast) or of the A1 URDF of example-robot-data. Imports write under tmp_path; the CLI runs in a
subprocess with its working directory in tmp_path. No test may change robots/ or generated/ (checked after each).
"""

from __future__ import annotations

import os
import pathlib
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import codegen.mjcf
import codegen.urdf_import
from codegen import RobotFileError, load_robot
from codegen.cli import main as codegen_main
from codegen.mjcf import mjcf_from_urdf
from codegen.urdf_import import URDFImportError, import_urdf

from conftest import REPO, a1_urdf

HKD = Path(sys.executable).with_name("hkd")
MC_URDF = REPO / "robots/mini_cheetah/mini_cheetah.urdf"
MC_Q = (0.0, -0.8, 1.6)


pytestmark = pytest.mark.usefixtures("repo_untouched")


# --------------------------------------------------------------------------------------------------------------------
# Robot files


def _a1_copy(tmp_path: Path, edit) -> Path:
    dst = tmp_path / "a1"
    shutil.copytree(REPO / "robots/a1", dst)
    p = dst / "robot.toml"
    p.write_text(edit(p.read_text()))
    return p


def _refused(path: Path, field: str, *needles: str) -> RobotFileError:
    with pytest.raises(RobotFileError) as e:
        load_robot(path)
    msg = str(e.value)
    assert e.value.field == field, msg
    assert msg.startswith(f"{path}: {field}: ") and "\n" not in msg, msg
    for n in needles:
        assert n in e.value.problem, msg
    return e.value


UNKNOWN_KEYS = [
    ("top-level key", lambda t: t.replace('root_link = "base"\n', 'root_link = "base"\ncolour = "red"\n'), "colour",
     ["unknown key", "known keys at the top level: name, source, mjcf, root_link, body, contact, legs"]),
    ("misspelt body key", lambda t: t.replace("[body]\n", "[body]\nmasss = 20.0\n"), "body.masss",
     ["unknown key (did you mean 'mass'?)", "mass, com_in_trunk, inertia, standing_height"]),
    ("contact key", lambda t: t.replace("[contact]\n", "[contact]\nfriction = 0.9\n"), "contact.friction",
     ["unknown key", "foot_radius, mu"]),
    ("misspelt optional key", lambda t: t.replace("armature = [0.0, 0.0, 0.0]", "armatur = [0.01, 0.01, 0.01]", 1),
     "legs.FR.armatur", ["unknown key (did you mean 'armature'?)", "joints, foot, hip_in_trunk"]),
    ("fifth leg", lambda t: t + '\n[legs.FX]\nfoot = "x"\n', "legs.FX", ["unknown key", "FR, FL, RR, RL"]),
    ("extra table", lambda t: t + "\n[simulator]\ntimestep = 0.002\n", "simulator", ["unknown key"]),
    ("misspelt required key", lambda t: re.sub(r"(?m)^standing_height", "standing_heigth", t), "body.standing_height",
     ["missing", "'standing_heigth'", "known keys in [body]"]),
]


@pytest.mark.parametrize("label,edit,field,needles", UNKNOWN_KEYS, ids=[u[0] for u in UNKNOWN_KEYS])
def test_unknown_key_is_refused(tmp_path, label, edit, field, needles):
    _refused(_a1_copy(tmp_path, edit), field, *needles)


def _sub_line(key: str, value: str, count: int = 1):
    """Replace the first ``count`` lines ``key = ...`` of the file."""
    return lambda t: re.sub(rf"(?m)^{key} = .*$", f"{key} = {value}", t, count=count)


OUT_OF_RANGE = [
    ("mass 1e300", _sub_line("mass", "1e300"), "body.mass", "<= 1000 kg, got 1e+300"),
    ("mass above a tonne", _sub_line("mass", "1500.0"), "body.mass", "<= 1000 kg, got 1500.0"),
    ("mass huge integer", _sub_line("mass", "1" + "0" * 400), "body.mass", "must be finite"),
    ("com in mm", _sub_line("com_in_trunk", "[-8.4, 1.8, -18.7]"), "body.com_in_trunk[0]", "[-3, 3] m, got -8.4"),
    ("inertia in kg mm^2", lambda t: re.sub(r"(?s)inertia = \[.*?\n\]", "inertia = [[141368.7, 0, 0], "
                                           "[0, 360455.1, 0], [0, 0, 389921.9]]", t), "body.inertia", "(5 m)^2"),
    ("standing height in mm", _sub_line("standing_height", "265.7"), "body.standing_height", "<= 3 m, got 265.7"),
    ("foot radius 0.6 m", _sub_line("foot_radius", "0.6"), "contact.foot_radius", "< 0.5 m, got 0.6"),
    ("foot radius above calf", _sub_line("foot_radius", "0.25"), "contact.foot_radius", "below the FR calf length"),
    ("mu 10", _sub_line("mu", "10.0"), "contact.mu", "<= 5, got 10.0"),
    ("hip in mm", _sub_line("hip_in_trunk", "[180.5, -47.0, 0.0]"), "legs.FR.hip_in_trunk[0]", "got 180.5"),
    ("knee offset in mm", _sub_line("knee_offset", "[0.0, 0.0, -200.0]"), "legs.FR.knee_offset[2]", "got -200.0"),
    ("limits in degrees", _sub_line("q_upper", "[46.0, 240.0, -52.5]"), "legs.FR.q_upper[0]", "(+-2 pi), got 46.0"),
    ("dq_max absurd", _sub_line("dq_max", "[21.0, 21.0, 1e9]"), "legs.FR.dq_max[2]", "(0, 1000] rad/s"),
    ("dq_max huge integer", _sub_line("dq_max", "[21, 21, 1" + "0" * 400 + "]"), "legs.FR.dq_max[2]", "finite"),
    ("tau_max absurd", _sub_line("tau_max", "[33.5, 33.5, 1e7]"), "legs.FR.tau_max[2]", "(0, 5000] N m"),
    ("armature absurd", _sub_line("armature", "[0.0, 0.0, 100.0]"), "legs.FR.armature[2]", "[0, 10] kg m^2"),
    ("name too long", _sub_line("name", '"' + "a" * 41 + '"'), "name", "at most 40 characters"),
    ("link mass negative", _sub_line("link_masses", "[0.696, -1.0, 0.226]"), "legs.FR.link_masses[1]",
     "[0, 13.741] kg (up to body.mass), got -1.0"),
    ("link com in mm", _sub_line("link_coms", "[[0, 0, 0], [-3.2, 22.3, -27.3], [0, 0, 0]]"),
     "legs.FR.link_coms[1][0]", "[-3, 3] m, got -3.2"),
    ("link coms without masses", lambda t: re.sub(r"(?m)^link_masses = .*\n", "", t, count=1),
     "legs.FR.link_masses", "missing (it goes with legs.FR.link_coms)"),
    ("links on some legs only", lambda t: re.sub(r"(?m)^link_(masses|coms) = .*\n", "", t, count=2), "legs",
     "given for some legs but not all"),
    ("links heavier than the robot", _sub_line("link_masses", "[5.0, 5.0, 3.0]", count=4), "legs",
     "add up to 52.0 kg, not less than body.mass 13.741000000000001 kg"),
]


@pytest.mark.parametrize("label,edit,field,problem", OUT_OF_RANGE, ids=[o[0] for o in OUT_OF_RANGE])
def test_out_of_range_number_is_refused(tmp_path, label, edit, field, problem):
    _refused(_a1_copy(tmp_path, edit), field, problem)


@pytest.mark.parametrize("mjcf", ["../a1/a1.xml", str(REPO / "robots/a1/a1.xml"), "sub/../../a1/a1.xml", "", "."],
                         ids=["climbs out", "absolute", "climbs out via a subfolder", "empty", "the folder"])
def test_mjcf_path_outside_the_robot_folder_is_refused(tmp_path, mjcf):
    _refused(_a1_copy(tmp_path, _sub_line("mjcf", f'"{mjcf}"')), "mjcf", "inside it", repr(mjcf))


def test_mjcf_path_inside_the_robot_folder_is_accepted(tmp_path):
    p = _a1_copy(tmp_path, _sub_line("mjcf", '"sub/../a1.xml"'))
    (p.parent / "sub").mkdir()
    assert load_robot(p).mjcf.is_file()


def test_binary_robot_file_is_refused(tmp_path):
    p = _a1_copy(tmp_path, lambda t: t)
    p.write_bytes(bytes(range(256)))
    _refused(p, "(file)", "binary file (NUL byte at offset 0)")


def test_non_utf8_robot_file_is_refused(tmp_path):
    p = _a1_copy(tmp_path, lambda t: t)
    p.write_bytes(p.read_text().replace("example-robot-data", "M\u00fcller").encode("latin-1"))
    _refused(p, "(file)", "not UTF-8 text (byte 0xfc at offset")


def test_unreadable_robot_file_is_refused(tmp_path, monkeypatch):
    p = _a1_copy(tmp_path, lambda t: t)
    real_open = pathlib.Path.open

    def denied(self, *args, **kwargs):  # root reads any file whatever its mode: deny it here
        if self == p:
            raise PermissionError(13, "Permission denied", str(self))
        return real_open(self, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "open", denied)
    _refused(p, "(file)", "cannot be read: Permission denied")


def test_robot_file_that_is_a_folder_is_refused(tmp_path):
    p = tmp_path / "x" / "robot.toml"
    p.mkdir(parents=True)
    _refused(p, "(file)", "not a regular file")


def test_committed_robots_still_load():
    assert [load_robot(r).name for r in ("a1", "mini_cheetah")] == ["a1", "mini_cheetah"]


# --------------------------------------------------------------------------------------------------------------------
# URDF values


def _mc_edit(tmp_path: Path, edit, name: str = "robot.urdf") -> Path:
    p = tmp_path / name
    p.write_text(edit(MC_URDF.read_text()))
    return p


def _in(element: str, name: str, old: str, new: str):
    """Replace ``old`` by ``new`` inside the URDF element <element name="name"> ... </element>."""
    def edit(t: str) -> str:
        m = re.search(rf'<{element} name="{name}"[^>]*>.*?</{element}>', t, flags=re.S)
        assert m and old in m.group(0), (element, name, old)
        return t[:m.start()] + m.group(0).replace(old, new, 1) + t[m.end():]
    return edit


TRUNK_INERTIA = 'ixx="0.011253" ixy="0" ixz="0" iyy="0.036203" iyz="0" izz="0.042673"'
BAD_URDF_VALUES = [
    ("trunk ixx nan", _in("link", "trunk", 'ixx="0.011253"', 'ixx="nan"'), ["link 'trunk' inertial", 'ixx="nan"']),
    ("trunk ixx overflow", _in("link", "trunk", 'ixx="0.011253"', 'ixx="1e999"'), ["link 'trunk'", 'ixx="1e999"']),
    ("trunk mass inf", _in("link", "trunk", 'value="3.3"', 'value="inf"'), ["link 'trunk'", 'value="inf"']),
    ("trunk mass not a number", _in("link", "trunk", 'value="3.3"', 'value="3.3kg"'), ["link 'trunk'", '"3.3kg"']),
    ("trunk mass negative", _in("link", "trunk", 'value="3.3"', 'value="-3.3"'), ["link 'trunk'", "[0, 1000] kg"]),
    ("trunk mass 5 t", _in("link", "trunk", 'value="3.3"', 'value="5000"'), ["link 'trunk'", "[0, 1000] kg"]),
    ("trunk inertia in kg mm^2", _in("link", "trunk", TRUNK_INERTIA,
                                     'ixx="11253" ixy="0" ixz="0" iyy="36203" iyz="0" izz="42673"'),
     ["link 'trunk'", "(5 m)^2"]),
    ("trunk inertia negative", _in("link", "trunk", 'ixx="0.011253"', 'ixx="-0.011253"'),
     ["link 'trunk'", "must be >= 0"]),
    ("trunk inertia triangle", _in("link", "trunk", 'izz="0.042673"', 'izz="0.5"'), ["link 'trunk'", "triangle"]),
    ("inertial origin nan", _in("link", "trunk", 'xyz="0 0 0"', 'xyz="0 nan 0"'), ["link 'trunk' inertial", "xyz"]),
    ("joint origin nan", _in("joint", "FR_hip_joint", 'xyz="0.19 -0.049 0"', 'xyz="nan -0.049 0"'),
     ["joint 'FR_hip_joint'", '<origin xyz="nan -0.049 0">']),
    ("joint origin in mm", _in("joint", "FR_hip_joint", 'xyz="0.19 -0.049 0"', 'xyz="190 -49 0"'),
     ["joint 'FR_hip_joint'", "+-3 m"]),
    ("joint origin two numbers", _in("joint", "FR_hip_joint", 'xyz="0.19 -0.049 0"', 'xyz="0.19 -0.049"'),
     ["joint 'FR_hip_joint'", "3 finite numbers"]),
    ("joint rpy nan", _in("joint", "FR_hip_joint", 'rpy="0 0 0"', 'rpy="0 nan 0"'),
     ["joint 'FR_hip_joint'", 'rpy="0 nan 0"']),
    ("axis nan", _in("joint", "FR_hip_joint", 'xyz="1 0 0"', 'xyz="nan 0 0"'), ["joint 'FR_hip_joint'", "<axis"]),
    ("axis zero", _in("joint", "FR_hip_joint", 'xyz="1 0 0"', 'xyz="0 0 0"'), ["joint 'FR_hip_joint'", "not be zero"]),
    ("limit lower nan", _in("joint", "FR_calf_joint", 'lower="0.5"', 'lower="nan"'),
     ["joint 'FR_calf_joint'", 'lower="nan"']),
    ("limit upper inf", _in("joint", "FR_calf_joint", 'upper="2.7"', 'upper="inf"'),
     ["joint 'FR_calf_joint'", 'upper="inf"']),
    ("limits in degrees", _in("joint", "FR_calf_joint", 'lower="0.5" upper="2.7"', 'lower="28.6" upper="154.7"'),
     ["joint 'FR_calf_joint'", "+-2 pi"]),
    ("limits reversed", _in("joint", "FR_calf_joint", 'lower="0.5" upper="2.7"', 'lower="2.7" upper="0.5"'),
     ["joint 'FR_calf_joint'", "lower must be below upper"]),
    ("velocity nan", _in("joint", "FR_calf_joint", 'velocity="40"', 'velocity="nan"'),
     ["joint 'FR_calf_joint'", 'velocity="nan"']),
    ("velocity absurd", _in("joint", "FR_calf_joint", 'velocity="40"', 'velocity="1e9"'),
     ["joint 'FR_calf_joint'", "(0, 1000] rad/s"]),
    ("effort negative", _in("joint", "FR_calf_joint", 'effort="26"', 'effort="-26"'),
     ["joint 'FR_calf_joint'", "(0, 5000] N m"]),
    ("damping nan", _in("joint", "FR_calf_joint", 'damping="0"', 'damping="nan"'),
     ["joint 'FR_calf_joint'", 'damping="nan"']),
    ("foot sphere radius nan", _in("link", "FR_foot", 'radius="0.019"', 'radius="nan"'),
     ["link 'FR_foot' collision", 'radius="nan"']),
]


@pytest.mark.parametrize("label,edit,needles", BAD_URDF_VALUES, ids=[b[0] for b in BAD_URDF_VALUES])
def test_bad_urdf_value_is_refused(tmp_path, label, edit, needles):
    urdf = _mc_edit(tmp_path, edit)
    with pytest.raises(URDFImportError) as e:
        import_urdf(urdf, "bad", out_dir=tmp_path / "out", q_default=MC_Q)
    msg = str(e.value)
    assert msg.startswith(f"{urdf}: ") and "\n" not in msg, msg
    for n in needles:
        assert n in msg, msg
    assert not (tmp_path / "out").exists()


def _with_dummy_base(inertial: str):
    """A massless ``base`` root link on a fixed joint above the trunk (as in the go1 and A1 URDFs)."""
    def edit(t: str) -> str:
        i = t.index('  <link name="trunk">')
        return (t[:i] + f'  <link name="base">{inertial}</link>\n  <joint name="base_fixed" type="fixed">'
                '<parent link="base"/><child link="trunk"/></joint>\n' + t[i:])
    return edit


ZERO_INERTIA = '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>'


@pytest.mark.parametrize("inertial", [
    "",
    f'<inertial><mass value="0"/>{ZERO_INERTIA}</inertial>',
    '<inertial><mass value="0"/><inertia ixx="1e-9" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>',
], ids=["no inertial", "mass 0, inertia 0", "mass 0, degenerate inertia"])
def test_massless_dummy_link_is_accepted(tmp_path, inertial):
    urdf = _mc_edit(tmp_path, _with_dummy_base(inertial))
    r = load_robot(import_urdf(urdf, "dummy", out_dir=tmp_path / "out", q_default=MC_Q))
    assert r.root_link == "base" and r.mass == pytest.approx(load_robot("mini_cheetah").mass)


# --------------------------------------------------------------------------------------------------------------------
# The import command: exit statuses, one-line errors, --force, atomic writes, TOML escaping, no MUJOCO_LOG.TXT


def _hkd_import(cwd: Path, *args) -> subprocess.CompletedProcess:
    return subprocess.run([str(HKD), "robot", "import", *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


def _one_line_error(r: subprocess.CompletedProcess, *needles: str) -> str:
    assert r.returncode == 1, (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("hkd robot import: error: "), r.stderr
    for n in needles:
        assert n in lines[0], lines[0]
    assert r.stdout == ""
    return lines[0]


def test_cli_refuses_a1_with_nan_trunk_inertia_and_leaves_no_mujoco_log(tmp_path):
    """The reported case: imported with exit 0 and the trunk inertia silently dropped; MUJOCO_LOG.TXT left in cwd."""
    (tmp_path / "nan_a1.urdf").write_text(a1_urdf().read_text().replace('ixx="0.0158533"', 'ixx="nan"'))
    r = _hkd_import(tmp_path, "nan_a1.urdf", "--name", "a1nan", "--out", "out", "--q-default", "0,0.8,-1.81")
    _one_line_error(r, "nan_a1.urdf: link 'trunk' inertial", 'ixx="nan"')
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nan_a1.urdf"]


def test_cli_mujoco_error_is_one_line_and_leaves_no_mujoco_log(tmp_path):
    urdf = _mc_edit(tmp_path, lambda t: t.replace('<compiler inertiafromgeom="false"/>',
                                                  '<compiler inertiafromgeom="false" angle="sideways"/>'))
    r = _hkd_import(tmp_path, urdf.name, "--name", "x", "--out", "out", "--q-default", "0,-0.8,1.6")
    _one_line_error(r, f"{urdf.name}: MuJoCo cannot build the model", "sideways")
    assert sorted(p.name for p in tmp_path.iterdir()) == [urdf.name]


def test_mujoco_warning_raises_and_writes_no_log(tmp_path, monkeypatch):
    """MuJoCo's own warning handler appends to MUJOCO_LOG.TXT in the working directory; ours raises instead."""
    monkeypatch.chdir(tmp_path)
    urdf = _mc_edit(tmp_path, _in("link", "trunk", 'ixx="0.011253"', 'ixx="nan"'))
    desc = load_robot("mini_cheetah")
    with pytest.raises(ValueError, match="MuJoCo warning: XML contains a 'NaN'"):
        mjcf_from_urdf(urdf, desc, desc.root_link)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert mjcf_from_urdf(MC_URDF, desc, desc.root_link) == desc.mjcf.read_text()  # handlers restored, still works


@pytest.mark.parametrize("args,needles", [
    (["nope.urdf", "--name", "x"], ["nope.urdf: file not found"]),
    (["binary.urdf", "--name", "x"], ["binary.urdf: not valid XML"]),
    (["folder.urdf", "--name", "x"], ["folder.urdf: not a regular file"]),
    ([MC_URDF, "--name", "A1-robot"], ["robot name: must be a lower-case C identifier", "'A1-robot'"]),
    ([MC_URDF, "--name", "a" * 41], ["robot name: must be at most 40 characters"]),
    ([MC_URDF, "--name", "x", "--mu", "nan"], ["--mu nan: must be in (0, 5]"]),
    ([MC_URDF, "--name", "x", "--foot-radius", "-1"], ["--foot-radius -1.0: must be in (0, 0.5) m"]),
    ([MC_URDF, "--name", "x", "--armature", "0,0,1e6"], ["--armature 0.0,0.0,1000000.0: must be"]),
], ids=["missing", "binary", "folder", "bad name", "long name", "mu nan", "foot radius", "armature"])
def test_cli_user_error_exits_1_with_one_line(tmp_path, args, needles):
    (tmp_path / "binary.urdf").write_bytes(bytes(range(256)))
    (tmp_path / "folder.urdf").mkdir()
    r = _hkd_import(tmp_path, *args, "--out", "out")
    _one_line_error(r, *needles)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["binary.urdf", "folder.urdf"]


def test_cli_usage_error_exits_2(tmp_path):
    r = _hkd_import(tmp_path, MC_URDF)  # no --name
    assert r.returncode == 2 and "usage:" in r.stderr and "Traceback" not in r.stderr


def _robots_copy(tmp_path: Path) -> Path:
    robots = tmp_path / "robots"
    shutil.copytree(REPO / "robots/a1", robots / "a1")
    (robots / "a1" / "notes.txt").write_text("hand-written notes\n")
    return robots


def _snapshot(folder: Path) -> dict:
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_import_onto_existing_robot_needs_force(tmp_path):
    robots = _robots_copy(tmp_path)
    before = _snapshot(robots)
    r = _hkd_import(tmp_path, MC_URDF, "--name", "a1", "--out", "robots/a1", "--q-default", "0,-0.8,1.6")
    assert _one_line_error(r) == "hkd robot import: error: robots/a1 exists; pass --force to replace it"
    assert _snapshot(robots) == before and sorted(os.listdir(tmp_path)) == ["robots"]

    r = _hkd_import(tmp_path, MC_URDF, "--name", "a1", "--out", "robots/a1", "--q-default", "0,-0.8,1.6", "--force")
    assert r.returncode == 0, r.stderr
    new = load_robot(robots / "a1")
    assert new.name == "a1" and new.mass == pytest.approx(load_robot("mini_cheetah").mass)
    assert (robots / "a1/notes.txt").read_text() == "hand-written notes\n"  # other files are kept
    assert sorted(os.listdir(robots)) == ["a1"]  # no temporary or backup folder left


def test_import_onto_committed_robot_name_needs_force(tmp_path, monkeypatch):
    """``hkd robot import X.urdf --name a1`` (default destination robots/a1), with robots/ redirected to a copy."""
    robots = _robots_copy(tmp_path)
    before = _snapshot(robots)
    monkeypatch.setattr(codegen.urdf_import, "ROBOTS_DIR", robots)
    monkeypatch.chdir(tmp_path)
    assert codegen_main(["robot", "import", str(MC_URDF), "--name", "a1", "--q-default", "0,-0.8,1.6"]) == 1
    assert _snapshot(robots) == before


def test_failed_mjcf_step_leaves_no_folders(tmp_path, monkeypatch):
    def boom(*_args):
        raise ValueError("XML Error: simulated")

    monkeypatch.setattr(codegen.mjcf, "mjcf_from_urdf", boom)
    with pytest.raises(URDFImportError, match="MuJoCo cannot build the model: XML Error: simulated"):
        import_urdf(MC_URDF, "x", out_dir=tmp_path / "a" / "b" / "x", q_default=MC_Q)
    assert os.listdir(tmp_path) == []


def test_failed_write_removes_temporary_and_created_parent_folders(tmp_path, monkeypatch):
    def refuse(src, dst, *args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "rename", refuse)
    monkeypatch.setattr(os, "replace", refuse)
    (tmp_path / "keep").mkdir()
    with pytest.raises(URDFImportError, match="cannot write the robot folder: No space left on device"):
        import_urdf(MC_URDF, "x", out_dir=tmp_path / "keep" / "a" / "b" / "x", q_default=MC_Q)
    assert os.listdir(tmp_path) == ["keep"] and os.listdir(tmp_path / "keep") == []


def test_failed_replace_keeps_the_old_folder(tmp_path, monkeypatch):
    robots = _robots_copy(tmp_path)
    before = _snapshot(robots)
    real_rename = os.rename

    def refuse_new(src, dst, *args, **kwargs):  # moving the old folder aside works; moving the new one in fails
        if Path(src).name.startswith(".a1-import-"):
            raise OSError(5, "Input/output error")
        return real_rename(src, dst, *args, **kwargs)

    monkeypatch.setattr(os, "rename", refuse_new)
    with pytest.raises(URDFImportError, match="cannot write the robot folder"):
        import_urdf(MC_URDF, "a1", out_dir=robots / "a1", q_default=MC_Q, force=True)
    assert _snapshot(robots) == before and sorted(os.listdir(robots)) == ["a1"]


@pytest.mark.parametrize("case", ["source", "file name", "link and joint names"])
def test_written_robot_toml_round_trips_awkward_strings(tmp_path, case):
    awkward = 'a "quote", a back\\slash,\na newline and a\ttab'
    urdf, source = MC_URDF, None
    if case == "source":
        source = awkward
    elif case == "file name":
        urdf = tmp_path / 'mini "cheetah"\\copy\n.urdf'
        shutil.copy(MC_URDF, urdf)
    else:
        urdf = _mc_edit(tmp_path, lambda t: t.replace('"FR_foot"', '"FR_&quot;foot\\"').replace(
            '"FR_hip_joint"', '"FR_hip\'s &quot;joint&quot;&#10;\\x"'))
    out = import_urdf(urdf, "awkward", out_dir=tmp_path / "out", q_default=MC_Q, source=source)
    tomllib.loads((out / "robot.toml").read_text(encoding="utf-8"))
    r = load_robot(out)
    if case == "source":
        assert r.source == awkward
    elif case == "file name":
        assert r.source.startswith(urdf.name + " (imported with Pinocchio")
    else:
        assert r.legs[0].foot == 'FR_"foot\\' and r.legs[0].joints[0] == 'FR_hip\'s "joint"\n\\x'
    import mujoco

    assert mujoco.MjModel.from_xml_path(str(out / "awkward.xml")).nu == 12


def test_import_still_reproduces_committed_a1(tmp_path):
    out = import_urdf(a1_urdf(), "a1", out_dir=tmp_path / "a1", q_default=(0.0, 0.8, -1.81),
                      source="example-robot-data 6.0.0: robots/a1_description/urdf/a1.urdf")
    assert (out / "robot.toml").read_bytes() == (REPO / "robots/a1/robot.toml").read_bytes()
    assert (out / "a1.xml").read_bytes() == (REPO / "robots/a1/a1.xml").read_bytes()
