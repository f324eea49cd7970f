"""Collision geometry of URDF links: where a mesh URI points, the vertices of STL and OBJ files (enough for a
bounding box), and points bounding each collision element in its link's frame."""

from __future__ import annotations

import os
import struct
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .urdf_errors import URDFImportError
from .urdf_geometry import _origin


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
