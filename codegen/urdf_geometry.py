"""Rotations and URDF <origin> elements: roll-pitch-yaw to a matrix and back, reading and writing an origin."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from .urdf_text import _num


def _rot(axis, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def rpy_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(v) for v in rpy)
    return _rot((0, 0, 1), y) @ _rot((0, 1, 0), p) @ _rot((1, 0, 0), r)


def matrix_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """The inverse of :func:`rpy_matrix` (pitch in [-pi/2, pi/2])."""
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    if abs(R[2, 0]) < 1 - 1e-12:
        roll, yaw = math.atan2(R[2, 1], R[2, 2]), math.atan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: yaw absorbs roll
        roll, yaw = 0.0, math.atan2(-R[0, 1], R[1, 1])
    return roll, pitch, yaw


def _origin(elem: ET.Element | None) -> tuple[np.ndarray, np.ndarray]:
    """(xyz, R) of an element's <origin> (identity when absent); the values were checked by the precheck."""
    o = elem.find("origin") if elem is not None else None
    xyz = np.zeros(3)
    R = np.eye(3)
    if o is not None:
        if o.get("xyz") is not None:
            xyz = np.array([float(v) for v in o.get("xyz").split()])
        if o.get("rpy") is not None:
            R = rpy_matrix([float(v) for v in o.get("rpy").split()])
    return xyz, R


def _set_origin(elem: ET.Element, xyz, R=None) -> None:
    o = elem.find("origin")
    if o is None:
        o = ET.Element("origin")
        elem.insert(0, o)
    o.set("xyz", " ".join(_num(v) for v in xyz))
    o.set("rpy", " ".join(_num(v) for v in (matrix_rpy(R) if R is not None else (0.0, 0.0, 0.0))))
