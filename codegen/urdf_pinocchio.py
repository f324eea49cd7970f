"""Pinocchio's side of the import: building the model from the URDF text (urdfdom's complaints on stderr made
errors) and the composite rigid body at the standing pose."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .robot import RobotFileError, check_inertia
from .urdf_errors import URDFImportError
from .urdf_legs import _Leg


@contextlib.contextmanager
def _captured_stderr():
    """Collect what C/C++ code writes to file descriptor 2 (urdfdom reports problems there and carries on)."""
    out: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with tempfile.TemporaryFile() as f:
            os.dup2(f.fileno(), 2)
            try:
                yield out
            finally:
                os.dup2(saved, 2)
                f.seek(0)
                out.append(f.read().decode("utf-8", errors="replace"))
    finally:
        os.close(saved)


def build_model(urdf: Path, text: str):
    """Pinocchio's model of the (checked and edited) URDF ``text``, with a free-flyer root. urdfdom's "Error:" lines
    on stderr are errors here (it carries on without the element); its other output is passed on."""
    import pinocchio as pin

    with _captured_stderr() as said:
        try:
            model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
            error = None
        except Exception as e:  # pinocchio raises plain RuntimeError/ValueError for malformed files
            error = e
    said_text = "".join(said)
    parser_errors = list(dict.fromkeys(  # urdfdom's "Error: ..." lines
        line.split(":", 1)[1].strip() for line in said_text.splitlines() if line.startswith("Error:")))
    if error is not None or parser_errors:
        detail = "; ".join(parser_errors + ([str(error)] if error is not None else []))
        raise URDFImportError(urdf, f"Pinocchio cannot read it: {detail}")
    if said_text:
        sys.stderr.write(said_text)  # not an error: pass it on
    if model.inertias[1].mass <= 0:
        raise URDFImportError(urdf, "the root (trunk) link has no mass/inertia")
    return model


@dataclass
class _Composite:
    """The single rigid body of the HKD model: the composite (locked-joint) body at the standing pose, trunk frame."""

    mass: float
    com: np.ndarray  # in the trunk frame
    inertia: np.ndarray  # about the CoM, trunk axes
    standing_height: float  # trunk origin above flat ground, foot spheres touching it


def composite_body(model, legs: dict[str, _Leg], q_full: np.ndarray, radius: float, urdf: Path) -> _Composite:
    """The composite rigid body at ``q_full`` (Pinocchio ccrba), trunk frame at the origin, and the standing height
    of feet spheres of ``radius``."""
    import pinocchio as pin

    data = model.createData()
    pin.forwardKinematics(model, data, q_full)
    pin.updateFramePlacements(model, data)
    pin.ccrba(model, data, q_full, np.zeros(model.nv))
    mass = float(data.Ig.mass)
    com = np.array(data.com[0])
    inertia = np.array(data.Ig.inertia)
    inertia = 0.5 * (inertia + inertia.T)
    try:
        check_inertia(urdf, "composite inertia", inertia, mass=mass)
    except RobotFileError as e:
        raise URDFImportError(urdf, f"{e.field} at the standing pose {e.problem}") from None
    feet_z = []
    for L in legs.values():
        ft = L.chain.foot
        M = data.oMf[ft.frame]
        feet_z.append(M.translation[2] if not np.any(ft.local) else M.act(ft.local)[2])
    return _Composite(mass, com, inertia, -min(feet_z) + radius)
