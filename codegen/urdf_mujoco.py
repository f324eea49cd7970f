"""The URDF MuJoCo reads: primitive collision geometry only (the trunk gets a box in place of its meshes), foot
spheres of the robot's radius; and the MJCF MuJoCo compiles from it."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .urdf_errors import URDFImportError
from .urdf_geometry import _set_origin
from .urdf_legs import _Foot
from .urdf_meshes import _collisions, _points_in_link
from .urdf_report import _Report
from .urdf_text import _g, _num, _shorten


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
    _drop_collision_meshes(links, rep)
    for ch in chains:
        _add_foot(root, links, joint_names, ch.foot, radius)
    if box is not None:
        xyz, R, size = box
        col = ET.SubElement(links[model.frames[2].name], "collision")
        _set_origin(col, xyz, R)
        ET.SubElement(ET.SubElement(col, "geometry"), "box", size=" ".join(_num(v) for v in size))
    return ET.tostring(root, encoding="unicode")


def _drop_collision_meshes(links: dict[str, ET.Element], rep: _Report) -> None:
    """Collision meshes out: the MJCF keeps primitive collision geometry only."""
    dropped = []
    for name, link in links.items():
        for c in link.findall("collision"):
            if c.find("geometry/mesh") is not None:
                link.remove(c)
                dropped.append(str(name))
    if dropped:
        rep.ignored.append(f"{len(dropped)} collision meshes, not carried into the MJCF (primitive collision "
                           f"geometry only), on links {_shorten(list(dict.fromkeys(dropped)))}")


def _add_foot(root: ET.Element, links: dict[str, ET.Element], joint_names: set[str], ft: _Foot,
              radius: float) -> None:
    """A foot sphere of ``radius``: on a new foot link fixed where the sphere centre is (not a link origin), else on
    the foot link, resizing its sphere if it has one."""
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


def build_mjcf(urdf: Path, desc, root_link: str, mj_text: str) -> str:
    """The MJCF MuJoCo compiles from ``mj_text`` (see :func:`_mujoco_urdf`) for the description ``desc``."""
    from .mjcf import mjcf_from_urdf

    try:
        return mjcf_from_urdf(urdf, desc, root_link, mj_text)
    except ValueError as e:  # MuJoCo parse/compile errors and warnings, a root link MuJoCo does not find
        raise URDFImportError(urdf, f"MuJoCo cannot build the model: {e}") from None
