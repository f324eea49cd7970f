"""Rotations of the HKD convention (docs/conventions.md): R = Rz(yaw) Ry(pitch) Rx(roll) maps body to world. Numeric (numpy);
the symbolic ones the generated code is built from are in codegen/model.py."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def cross(a, b) -> Array:
    """3-vector cross product (np.cross costs ~20 us per call here)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def rot_z(yaw: float) -> Array:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def euler_to_rotation(theta: Array) -> Array:
    """(3,) roll, pitch, yaw -> (3x3) world-from-body rotation R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(theta[0]), np.sin(theta[0])
    cp, sp = np.cos(theta[1]), np.sin(theta[1])
    cy, sy = np.cos(theta[2]), np.sin(theta[2])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def rotation_to_euler(R: Array) -> Array:
    """Inverse of R = Rz(yaw) Ry(pitch) Rx(roll): (roll, pitch, yaw)."""
    return np.array([math.atan2(R[2, 1], R[2, 2]), -math.asin(max(-1.0, min(1.0, R[2, 0]))),
                     math.atan2(R[1, 0], R[0, 0])])
