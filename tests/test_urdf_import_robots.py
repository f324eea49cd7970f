"""`hkd robot import` on quadruped URDFs the importer once refused: go1, go2 and solo12 of example-robot-data 6.0.0
(a near-massless dummy root link, fixed joints with zero axes, package:// meshes, feet without spheres, limits beyond
+-2 pi), an A1 written with rotated joint frames, continuous joints, knees bending either way, feet at the end of
the calf; and `hkd robot show`.

Every import writes under tmp_path; nothing here may change robots/ or generated/.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from codegen import load_robot
from codegen.urdf_import import URDFImportError, import_urdf

from conftest import REPO, a1_urdf

ERD = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
URDFS = {
    "go1": ERD / "go1_description/urdf/go1.urdf",
    "go2": ERD / "go2_description/urdf/go2.urdf",
    "solo12": ERD / "solo_description/robots/solo12.urdf",
}
HKD = Path(sys.executable).with_name("hkd")
A1_Q = (0.0, 0.8, -1.81)
A1_SOURCE = "example-robot-data 6.0.0: robots/a1_description/urdf/a1.urdf"


pytestmark = pytest.mark.usefixtures("repo_untouched")


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """name -> (robot folder, report lines), each robot imported once, with every option at its default."""
    cache: dict = {}

    def get(name: str):
        if name not in cache:
            report: list[str] = []
            out = import_urdf(URDFS[name], name, out_dir=tmp_path_factory.mktemp(name) / name, report=report)
            cache[name] = (out, report)
        return cache[name]

    return get


# --------------------------------------------------------------------------------------------------------------------
# Helpers: MuJoCo at the standing pose, Pinocchio's foot frames, the robot.toml leg chain in numpy


def _rot(axis, angle):
    a = np.asarray(axis, float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _fk(leg, q) -> np.ndarray:
    """Foot-sphere centre in the trunk frame from robot.toml's offsets and axes (independent of codegen.model)."""
    Ra = _rot(leg.abad_axis, q[0])
    Rh = Ra @ _rot(leg.hip_axis, q[1])
    Rk = Rh @ _rot(leg.knee_axis, q[2])
    return (np.array(leg.hip_in_trunk) + Ra @ np.array(leg.thigh_offset) + Rh @ np.array(leg.knee_offset)
            + Rk @ np.array(leg.foot_offset))


def _standing_mujoco(desc):
    """(model, data) with the trunk level at standing_height and the legs at q_default, after mj_forward."""
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(desc.mjcf))
    d = mujoco.MjData(m)
    d.qpos[:] = 0
    d.qpos[2], d.qpos[3] = desc.standing_height, 1.0
    for leg in desc.legs:
        for k, jn in enumerate(leg.joints):
            d.qpos[m.jnt_qposadr[m.joint(jn).id]] = leg.q_default[k]
    mujoco.mj_forward(m, d)
    return m, d


def _foot_sphere_bottoms(desc, m, d) -> np.ndarray:
    """Lowest point (z) of each leg's foot sphere geom(s) in MuJoCo."""
    import mujoco

    out = []
    for leg in desc.legs:
        b = m.body(leg.foot).id
        gs = [g for g in range(m.ngeom) if m.geom_bodyid[g] == b and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE]
        assert len(gs) == 1, (leg.name, gs)
        assert m.geom_size[gs[0], 0] == pytest.approx(desc.foot_radius, abs=1e-12)
        np.testing.assert_allclose(d.geom_xpos[gs[0]], d.xpos[b], atol=1e-12)  # the foot body is the sphere centre
        out.append(d.geom_xpos[gs[0], 2] - m.geom_size[gs[0], 0])
    return np.array(out)


def _assert_stands(desc):
    """Trunk level at standing_height, legs at q_default: every foot sphere touches the floor (within 1 mm) and
    nothing else does."""
    import mujoco

    m, d = _standing_mujoco(desc)
    np.testing.assert_allclose(_foot_sphere_bottoms(desc, m, d), 0.0, atol=1e-3)
    floor = m.geom("floor").id
    feet = {m.body(leg.foot).id for leg in desc.legs}
    for i in range(d.ncon):
        c = d.contact[i]
        other = c.geom2 if c.geom1 == floor else c.geom1
        assert m.geom_bodyid[other] in feet, mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.geom_bodyid[other])
    key = m.key("home").id
    d2 = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d2, key)
    np.testing.assert_allclose(d2.qpos, d.qpos, atol=1e-6)  # the home keyframe is this pose (6 digits in XML)
    return m, d


def _pin_model(urdf: Path, free: bool = False):
    """Pinocchio's model of the original URDF; with a fixed base its world frame is the trunk frame."""
    import pinocchio as pin

    return pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer()) if free else pin.buildModelFromUrdf(str(urdf))


def _assert_fk_matches_pinocchio(desc, urdf: Path, atol: float, n: int = 20, foot_points=None):
    import pinocchio as pin

    model = _pin_model(urdf)
    data = model.createData()
    rng = np.random.default_rng(7)
    for _ in range(n):
        q = pin.neutral(model)
        qs = {}
        for leg in desc.legs:
            qs[leg.name] = rng.uniform(leg.q_lower, leg.q_upper)
            for k, jn in enumerate(leg.joints):
                jm = model.joints[model.getJointId(jn)]
                if jm.nq == 2:  # a continuous joint: (cos, sin)
                    q[jm.idx_q:jm.idx_q + 2] = np.cos(qs[leg.name][k]), np.sin(qs[leg.name][k])
                else:
                    q[jm.idx_q] = qs[leg.name][k]
        pin.framesForwardKinematics(model, data, q)
        for leg in desc.legs:
            frame, point = foot_points[leg.name] if foot_points else (leg.foot, np.zeros(3))
            target = data.oMf[model.getFrameId(frame)].act(point)
            np.testing.assert_allclose(_fk(leg, qs[leg.name]), target, rtol=0, atol=atol)


# --------------------------------------------------------------------------------------------------------------------
# go1, go2, solo12


@pytest.mark.parametrize("name", list(URDFS))
def test_robot_imports_loads_and_stands(imported, name):
    import mujoco

    out, _ = imported(name)
    desc = load_robot(out)
    assert desc.name == name and desc.mjcf == out / f"{name}.xml"
    m = mujoco.MjModel.from_xml_path(str(desc.mjcf))
    assert m.nu == 12 and m.njnt == 13
    _assert_stands(desc)


@pytest.mark.parametrize("name", list(URDFS))
def test_robot_mass_matches_pinocchio_and_mujoco(imported, name):
    import mujoco
    import pinocchio as pin

    desc = load_robot(imported(name)[0])
    assert desc.mass == pytest.approx(pin.computeTotalMass(_pin_model(URDFS[name], free=True)), rel=1e-12)
    m = mujoco.MjModel.from_xml_path(str(desc.mjcf))
    assert float(np.sum(m.body_mass)) == pytest.approx(desc.mass, rel=1e-5)  # MuJoCo writes 6 significant digits


@pytest.mark.parametrize("name", list(URDFS))
def test_robot_leg_fk_matches_pinocchio(imported, name):
    desc = load_robot(imported(name)[0])
    _assert_fk_matches_pinocchio(desc, URDFS[name], atol=1e-9)


def test_hkd_model_fk_matches_pinocchio(imported):
    """The symbolic model built from the imported robot.toml (codegen.model) agrees with Pinocchio too."""
    import casadi as ca
    import pinocchio as pin

    from codegen.model import HKDModel

    desc = load_robot(imported("solo12")[0])
    hkd = HKDModel(desc)
    model = _pin_model(URDFS["solo12"])
    data = model.createData()
    q = pin.neutral(model)
    qs = {leg.name: np.array([0.3, -0.7, 1.9]) * (1 if leg.name[1] == "L" else -1) for leg in desc.legs}
    for leg in desc.legs:
        for k, jn in enumerate(leg.joints):
            q[model.joints[model.getJointId(jn)].idx_q] = qs[leg.name][k]
    pin.framesForwardKinematics(model, data, q)
    for j, leg in enumerate(desc.legs):
        world = ca.DM(hkd.forward_kinematics(j, ca.DM.zeros(3), ca.DM(desc.com), ca.DM(qs[leg.name]))).full().ravel()
        np.testing.assert_allclose(world, data.oMf[model.getFrameId(leg.foot)].translation, atol=1e-12)


@pytest.mark.parametrize("name", list(URDFS))
def test_report_lists_legs_feet_and_stance(imported, name):
    out, report = imported(name)
    desc = load_robot(out)
    text = "\n".join(report)
    for leg in desc.legs:
        line = next(x for x in report if x.strip().startswith(f"{leg.name}: joints"))
        assert all(jn in line for jn in leg.joints) and f"foot {leg.foot}" in line, line
        assert re.search(rf"{leg.name}: \(.*\) rad, knee (backward|forward)", text)
    assert f"radius {desc.foot_radius:.4g} m" in text
    assert f"total mass {desc.mass:.6g} kg" in text and "SRB inertia" in text
    assert f"standing height {desc.standing_height:.5g} m" in text


def test_what_each_robot_needed(imported):
    """The import report says what was merged, replaced and ignored for each of the three URDFs."""
    go1 = "\n".join(imported("go1")[1])
    assert "dummy link 'base' (1e-06 kg" in go1 and "merged into 'trunk'" in go1
    go2 = "\n".join(imported("go2")[1])
    assert "<axis>/<limit> of 6 fixed joints (not read): FL_foot_joint" in go2
    assert "no foot spheres: the default, 5 % of the leg length 0.426 m" in go2
    assert "bounding box of its collision mesh (base_convex.stl)" in go2
    solo = "\n".join(imported("solo12")[1])
    assert "URDF [-10, 10]: unlimited beyond +-2 pi; robot.toml [-3.14159, 3.14159]" in solo
    assert "both branches fit the limits; backward chosen" in solo and "look like placeholders" in solo
    desc = load_robot(imported("solo12")[0])
    assert desc.q_lower.min() == -np.pi and desc.q_upper.max() == np.pi
    assert desc.foot_radius == pytest.approx(0.05 * np.mean([leg.thigh_length + leg.calf_length
                                                             for leg in desc.legs]), abs=5e-5)


# --------------------------------------------------------------------------------------------------------------------
# A1: still reproduced; written with rotated joint frames it gives the same numbers


def test_a1_still_reproduces_with_a_report(tmp_path):
    report: list[str] = []
    out = import_urdf(a1_urdf(), "a1", out_dir=tmp_path / "a1", q_default=A1_Q, source=A1_SOURCE, report=report)
    assert (out / "robot.toml").read_bytes() == (REPO / "robots/a1/robot.toml").read_bytes()
    assert (out / "a1.xml").read_bytes() == (REPO / "robots/a1/a1.xml").read_bytes()
    assert any(line.strip().startswith("FR: joints FR_hip_joint") for line in report)


def _R(rpy) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("xyz", rpy).as_matrix()  # URDF rpy: extrinsic x, y, z = Rz Ry Rx


def _rpy(R) -> str:
    from scipy.spatial.transform import Rotation

    return " ".join(repr(float(v)) for v in Rotation.from_matrix(R).as_euler("xyz"))


def _origin(el):
    o = el.find("origin")
    xyz = np.array([float(v) for v in o.get("xyz", "0 0 0").split()]) if o is not None else np.zeros(3)
    rpy = [float(v) for v in o.get("rpy", "0 0 0").split()] if o is not None else [0, 0, 0]
    return xyz, _R(rpy)


def _set_origin(el, xyz, R):
    o = el.find("origin")
    if o is None:
        o = ET.SubElement(el, "origin")
    o.set("xyz", " ".join(repr(float(v)) for v in xyz))
    o.set("rpy", _rpy(R))


def _rotated_frames(urdf: Path, out: Path, seed: int = 1) -> Path:
    """The same robot with every link frame but the root's turned by a random rotation Q: joint origins become
    Q_parent^T (t, R) Q_child, axes Q_child^T a, and each link's inertial/visual/collision origins Q^T (x, R)."""
    from scipy.spatial.transform import Rotation

    tree = ET.parse(urdf)
    root = tree.getroot()
    child_links = {j.find("child").get("link") for j in root.findall("joint")}
    Q = {lk.get("name"): (Rotation.random(random_state=seed + i).as_matrix() if lk.get("name") in child_links
                          else np.eye(3)) for i, lk in enumerate(root.findall("link"))}
    for lk in root.findall("link"):
        q = Q[lk.get("name")]
        for el in list(lk.findall("inertial")) + list(lk.findall("visual")) + list(lk.findall("collision")):
            xyz, R = _origin(el)
            _set_origin(el, q.T @ xyz, q.T @ R)
    for j in root.findall("joint"):
        qp, qc = Q[j.find("parent").get("link")], Q[j.find("child").get("link")]
        xyz, R = _origin(j)
        _set_origin(j, qp.T @ xyz, qp.T @ R @ qc)
        ax = j.find("axis")
        if ax is not None and j.get("type") != "fixed":
            ax.set("xyz", " ".join(repr(float(v)) for v in qc.T @ np.array([float(v) for v in ax.get("xyz").split()])))
    tree.write(out)
    return out


def _assert_same_numbers(a, b, path="", tol=1e-9):
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            if k != "source":
                _assert_same_numbers(a[k], b[k], f"{path}.{k}", tol)
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same_numbers(x, y, f"{path}[{i}]", tol)
    elif isinstance(a, float):
        assert abs(a - b) <= tol, (path, a, b)
    else:
        assert a == b, (path, a, b)


def _assert_same_step(a, b, n: int = 20, tol: float = 1e-12) -> None:
    """The HKD step (eq. 1) of two descriptions agrees at random states, controls and contacts (the step that is
    generated as C; generated against symbolic is tests/test_generated.py)."""
    from codegen.model import NU, NX, build_functions

    step_a, step_b = build_functions(a)["step"], build_functions(b)["step"]
    rng = np.random.default_rng(7)
    for _ in range(n):
        x = np.r_[rng.uniform(-0.5, 0.5, 12), a.q_default.reshape(12) + rng.uniform(-0.3, 0.3, 12)]
        u, s = rng.uniform(-50, 50, NU), rng.integers(0, 2, 4).astype(float)
        assert x.shape == (NX,)
        xa, xb = np.array(step_a(x, u, s, 0.01)).ravel(), np.array(step_b(x, u, s, 0.01)).ravel()
        np.testing.assert_allclose(xb, xa, rtol=0, atol=tol * max(1.0, np.abs(xa).max()))


@pytest.mark.parametrize("q_default", [A1_Q, None], ids=["given stance", "inferred stance"])
def test_a1_with_rotated_joint_frames_gives_the_same_numbers(tmp_path, q_default):
    rotated = _rotated_frames(a1_urdf(), tmp_path / "a1_rotated.urdf")
    assert 'rpy="0 0 0"' not in rotated.read_text()
    report: list[str] = []
    ref = import_urdf(a1_urdf(), "a1", out_dir=tmp_path / "ref", q_default=q_default)
    out = import_urdf(rotated, "a1", out_dir=tmp_path / "rot", q_default=q_default, report=report)
    assert "joint frames with rotations: folded into trunk axes at q = 0" in report
    _assert_same_numbers(tomllib.loads((ref / "robot.toml").read_text()),
                         tomllib.loads((out / "robot.toml").read_text()))
    desc = load_robot(out)
    _assert_fk_matches_pinocchio(desc, rotated, atol=1e-12)
    _assert_same_step(load_robot(ref), desc)
    # MuJoCo reads the rotated frames the same way: the same foot positions at the standing pose, standing (to
    # 1e-5 m: MuJoCo writes the MJCF's body positions and quaternions with 6 significant digits).
    _, d_ref = _standing_mujoco(load_robot(ref))
    m, d = _assert_stands(desc)
    for leg in desc.legs:
        np.testing.assert_allclose(d.xpos[m.body(leg.foot).id], d_ref.xpos[m.body(leg.foot).id], rtol=0, atol=1e-5)


# --------------------------------------------------------------------------------------------------------------------
# Joints: continuous, knees bending either way, --q-default per leg, --q-limits


def _a1_edit(tmp_path: Path, edit, name: str = "robot.urdf") -> Path:
    p = tmp_path / name
    p.write_text(edit(a1_urdf().read_text()))
    return p


def _hind_knees_forward(t: str) -> str:
    """Mirror the hind legs' hip and knee limits, so that only the forward-bending knee fits them (as on robots
    whose front and hind knees bend opposite ways)."""
    for leg in ("RR", "RL"):
        t = re.sub(rf'(<joint name="{leg}_thigh_joint".*?<limit[^>]*?)lower="[^"]*" upper="[^"]*"',
                   r'\1lower="-4.1887902047863905" upper="1.0471975511965976"', t, flags=re.S)
        t = re.sub(rf'(<joint name="{leg}_calf_joint".*?<limit[^>]*?)lower="[^"]*" upper="[^"]*"',
                   r'\1lower="0.9162978572970231" upper="2.6965336943312392"', t, flags=re.S)
    return t


def test_knee_branch_follows_the_limits_and_q_default_overrides_it(tmp_path):
    urdf = _a1_edit(tmp_path, _hind_knees_forward)
    assert urdf.read_text().count('lower="0.9162978572970231"') == 2
    report: list[str] = []
    desc = load_robot(import_urdf(urdf, "xknee", out_dir=tmp_path / "inferred", report=report))
    text = "\n".join(report)
    for leg in desc.legs:
        front = leg.name[0] == "F"
        assert (leg.q_default[2] < 0) == front and (leg.q_default[1] > 0) == front, (leg.name, leg.q_default)
        assert re.search(rf"{leg.name}: .* knee {'backward' if front else 'forward'} \(the only branch inside the "
                         "joint limits\\)", text), text
    _assert_stands(desc)

    q12 = (0.0, 0.7, -1.5, 0.0, 0.7, -1.5, 0.0, -0.7, 1.5, 0.0, -0.7, 1.5)
    out = import_urdf(urdf, "xknee", out_dir=tmp_path / "given", q_default=q12)
    desc = load_robot(out)
    np.testing.assert_array_equal(desc.q_default.ravel(), q12)
    assert "--q-default 0.0,0.7,-1.5,0.0,0.7,-1.5,0.0,-0.7,1.5,0.0,-0.7,1.5 " in (out / "robot.toml").read_text()
    with pytest.raises(URDFImportError, match=r"leg RR: default angle -1.5 of joint 'RR_calf_joint' outside"):
        import_urdf(urdf, "xknee", out_dir=tmp_path / "bad", q_default=A1_Q[:2] + (-1.5,) + (0.0, 0.7, -1.5) * 3)
    with pytest.raises(URDFImportError, match=r"--q-default .*: must be 3 angles .* or 12"):
        import_urdf(urdf, "xknee", out_dir=tmp_path / "bad", q_default=(0.0, 0.7, -1.5, 0.0))
    assert not (tmp_path / "bad").exists()


def _continuous_knees(t: str) -> str:
    return re.sub(r'(<joint name="(FR|FL|RR|RL)_calf_joint") type="revolute"', r'\1 type="continuous"', t)


def test_continuous_joints_import_as_revolute_with_default_or_given_limits(tmp_path):
    urdf = _a1_edit(tmp_path, _continuous_knees)
    assert urdf.read_text().count('type="continuous"') == 4
    report: list[str] = []
    desc = load_robot(import_urdf(urdf, "cont", out_dir=tmp_path / "a", report=report))
    for leg in desc.legs:
        assert (leg.q_lower[2], leg.q_upper[2]) == (-np.pi, np.pi)
        assert leg.q_lower[:2] == load_robot("a1").legs[0].q_lower[:2]  # the URDF's own limits stay
    text = "\n".join(report)
    assert "continuous joints, treated as revolute: FR_calf_joint" in text
    assert "URDF continuous: unlimited; robot.toml [-3.14159, 3.14159] (+-pi, one full turn)" in text
    _assert_stands(desc)
    _assert_fk_matches_pinocchio(desc, urdf, atol=1e-12, n=5)

    lim = (-0.5, 0.5, -1.0, 3.0, -2.5, -0.8)
    out = import_urdf(urdf, "cont", out_dir=tmp_path / "b", q_limits=lim)
    desc = load_robot(out)
    assert all((leg.q_lower[2], leg.q_upper[2]) == (-2.5, -0.8) for leg in desc.legs)
    assert all(leg.q_lower[0] == load_robot("a1").legs[0].q_lower[0] for leg in desc.legs)  # abad is limited
    assert "--q-limits=-0.5,0.5,-1.0,3.0,-2.5,-0.8" in (out / "robot.toml").read_text()


# --------------------------------------------------------------------------------------------------------------------
# Feet without a foot link; meshes found, missing, or not read


def _no_foot_links(t: str) -> str:
    t = re.sub(r'\s*<joint name="(FR|FL|RR|RL)_foot_fixed".*?</joint>', "", t, flags=re.S)
    return re.sub(r'\s*<link name="(FR|FL|RR|RL)_foot">.*?</link>', "", t, flags=re.S)


def test_feet_at_the_end_of_the_calf_without_a_foot_link(tmp_path):
    urdf = _a1_edit(tmp_path, _no_foot_links)
    assert "FR_foot" not in urdf.read_text()
    report: list[str] = []
    desc = load_robot(import_urdf(urdf, "nofoot", out_dir=tmp_path / "out", q_default=A1_Q, report=report))
    for leg in desc.legs:
        assert leg.foot == f"{leg.name}_calf_foot"
        np.testing.assert_allclose(leg.foot_offset, [0, 0, -0.2], atol=1e-5)  # the end of the 0.2 m calf box
    assert desc.foot_radius == 0.02  # 5 % of thigh + calf = 0.4 m
    assert "end of link 'FR_calf' (its collision geometry; no foot link)" in "\n".join(report)
    _assert_stands(desc)
    _assert_fk_matches_pinocchio(desc, urdf, atol=1e-9, n=5,
                                 foot_points={leg.name: (f"{leg.name}_calf", np.array(leg.foot_offset))
                                              for leg in desc.legs})


def _offset_foot_spheres(t: str) -> str:
    return re.sub(r'(<link name="(FR|FL|RR|RL)_foot">.*?<collision>\s*<origin rpy="0 0 0") xyz="0 0 0"',
                  r'\1 xyz="0.01 0 -0.005"', t, flags=re.S)


def test_foot_sphere_off_its_link_origin_gets_a_foot_body(tmp_path):
    urdf = _a1_edit(tmp_path, _offset_foot_spheres)
    assert urdf.read_text().count('xyz="0.01 0 -0.005"') == 4
    desc = load_robot(import_urdf(urdf, "offset", out_dir=tmp_path / "out", q_default=A1_Q))
    for leg in desc.legs:
        assert leg.foot == f"{leg.name}_foot_foot"  # a new MJCF body at the sphere centre
        np.testing.assert_allclose(leg.foot_offset, [0.01, 0, -0.205], atol=1e-15)
    assert desc.foot_radius == 0.02
    _assert_stands(desc)
    _assert_fk_matches_pinocchio(desc, urdf, atol=1e-12, n=5,
                                 foot_points={leg.name: (f"{leg.name}_foot", np.array([0.01, 0, -0.005]))
                                              for leg in desc.legs})


def test_missing_mesh_is_one_line_naming_the_uri_and_the_folders(tmp_path):
    lone = tmp_path / "go2.urdf"
    shutil.copy(URDFS["go2"], lone)  # away from example-robot-data: its package:// meshes are not found
    with pytest.raises(URDFImportError) as e:
        import_urdf(lone, "go2", out_dir=tmp_path / "out")
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(f"{lone}: link 'base': collision mesh "
                                              "'package://example-robot-data/robots/go2_description/collisions/"
                                              "base_convex.stl' (needed for the trunk's collision box) not found")
    assert f"searched {tmp_path}, " in msg and "--package-dir" in msg
    assert not (tmp_path / "out").exists()

    share = ERD.parent.parent  # the folder holding example-robot-data/
    report: list[str] = []
    desc = load_robot(import_urdf(lone, "go2", out_dir=tmp_path / "pkg", package_dirs=[share], report=report))
    assert "bounding box of its collision mesh (base_convex.stl)" in "\n".join(report)
    ref = load_robot(import_urdf(URDFS["go2"], "go2", out_dir=tmp_path / "ref"))
    assert (desc.mjcf.read_text() == ref.mjcf.read_text()) and desc.mass == ref.mass

    report = []
    desc = load_robot(import_urdf(lone, "go2", out_dir=tmp_path / "nomesh", use_meshes=False, report=report))
    assert "the uniform box of the trunk's inertia (--no-meshes)" in "\n".join(report)
    _assert_stands(desc)


def test_ros_package_path_is_searched(tmp_path, monkeypatch):
    lone = tmp_path / "solo12.urdf"
    shutil.copy(URDFS["solo12"], lone)
    monkeypatch.setenv("ROS_PACKAGE_PATH", os.pathsep.join([str(tmp_path / "nothing"), str(ERD.parent.parent)]))
    desc = load_robot(import_urdf(lone, "solo12", out_dir=tmp_path / "out"))
    assert desc.mass == pytest.approx(2.50000279)


# --------------------------------------------------------------------------------------------------------------------
# The command line: the report on stdout, one-line errors, `hkd robot show`


def _hkd(cwd: Path, *args, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([str(HKD), "robot", *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=300,
                          env=env)


def test_cli_import_prints_the_report(tmp_path):
    r = _hkd(tmp_path, "import", URDFS["solo12"], "--name", "solo12", "--out", "solo12")
    assert r.returncode == 0, r.stderr
    out = r.stdout
    for needle in ("legs (found by structure", "FR: joints FR_HAA, FR_HFE, FR_KFE; foot FR_FOOT",
                   "RL: joints HL_HAA, HL_HFE, HL_KFE; foot HL_FOOT", "feet: spheres of radius 0.0162 m",
                   "total mass 2.5 kg", "standing height", "knee backward", "limits:", "merged:", "ignored:",
                   "wrote solo12/robot.toml"):
        assert needle in out, out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["solo12"]


@pytest.mark.parametrize("args,needles", [
    (["--package-dir", "nowhere"], ["--package-dir nowhere: not a folder"]),
    (["--q-default", "0,0.8"], ["usage:"]),
    (["--q-limits", "1,2,3"], ["usage:"]),
], ids=["package dir", "q-default count", "q-limits count"])
def test_cli_import_option_errors(tmp_path, args, needles):
    shutil.copy(URDFS["go2"], tmp_path / "go2.urdf")
    r = _hkd(tmp_path, "import", "go2.urdf", "--name", "go2", "--out", "out", *args)
    assert r.returncode in (1, 2) and "Traceback" not in r.stderr
    for n in needles:
        assert n in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["go2.urdf"]


def test_cli_missing_mesh_is_one_line(tmp_path):
    shutil.copy(URDFS["go2"], tmp_path / "go2.urdf")
    r = _hkd(tmp_path, "import", "go2.urdf", "--name", "go2", "--out", "out")
    assert r.returncode == 1 and r.stdout == ""
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("hkd robot import: error: go2.urdf: link 'base': collision mesh")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["go2.urdf"]
    r = _hkd(tmp_path, "import", "go2.urdf", "--name", "go2", "--out", "out", "--package-dir", ERD.parent.parent)
    assert r.returncode == 0, r.stderr


def _gl_available() -> bool:
    code = ("import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\"1\"/></worldbody>"
            "</mujoco>'); r = mujoco.Renderer(m, 8, 8); r.update_scene(mujoco.MjData(m)); r.render()")
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, env=env, timeout=120).returncode == 0


def test_robot_show_writes_a_png(imported, tmp_path):
    if not _gl_available():
        pytest.skip("no offscreen OpenGL (MUJOCO_GL=egl) on this machine")
    import imageio.v3 as iio

    out_dir, _ = imported("go2")
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}  # `robot show` picks egl itself
    r = _hkd(tmp_path, "show", out_dir, "--out", "go2.png", env=env)
    assert r.returncode == 0, r.stderr
    assert "wrote go2.png" in r.stdout and "feet red, CoM green" in r.stdout
    img = iio.imread(tmp_path / "go2.png")
    assert img.shape[:2] == (480, 640) and img.std() > 10
    red = (img[..., 0] > 150) & (img[..., 1] < 80) & (img[..., 2] < 80)
    assert red.sum() > 50  # the foot markers


def test_robot_show_unknown_robot_is_one_line(tmp_path):
    r = _hkd(tmp_path, "show", "no_such_robot")
    assert r.returncode == 1 and len(r.stderr.splitlines()) == 1 and "not found" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_robot_show_without_gl_is_one_line(imported, tmp_path):
    out_dir, _ = imported("go1")
    r = _hkd(tmp_path, "show", out_dir, "--out", "go1.png", env={**os.environ, "MUJOCO_GL": "no_such_backend"})
    assert r.returncode == 1 and r.stdout == "", r.stdout
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("hkd robot show: error: no OpenGL for offscreen rendering"), lines
    assert list(tmp_path.iterdir()) == []
