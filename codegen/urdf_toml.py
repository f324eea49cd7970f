"""robot.toml as the importer writes it: the command that reproduces it, the body, contact and leg tables, and the
read-back check that the text parses and validates as a robot description."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .robot import RobotFileError, parse_robot
from .urdf_errors import URDFImportError
from .urdf_legs import _Leg, link_inertials
from .urdf_pinocchio import _Composite
from .urdf_text import _comment_text, _fmt, _toml_str


def _command_options(legs: dict[str, _Leg], mu: float, armature, foot_radius: float | None, q_limits,
                     tau_max=None, dq_max=None) -> str:
    """The ``hkd robot import`` options that reproduce this import (the pose always written, even if inferred)."""
    all_q = [L.q for L in legs.values()]
    q_used = all_q[0] if all(np.array_equal(q, all_q[0]) for q in all_q) else np.concatenate(all_q)
    options = f" --q-default {','.join(_fmt(v) for v in q_used)} --mu {_fmt(mu)}"
    if any(armature):
        options += f" --armature {','.join(_fmt(v) for v in armature)}"
    if foot_radius is not None:
        options += f" --foot-radius {_fmt(foot_radius)}"
    for option, value in (("--tau-max", tau_max), ("--dq-max", dq_max)):
        if value is not None:
            options += f" {option} {','.join(_fmt(v) for v in value)}"
    if q_limits is not None:
        options += f" --q-limits={','.join(_fmt(v) for v in np.ravel(q_limits))}"
    return options


def _leg_lines(ln: str, L: _Leg, model, armature) -> list[str]:
    """The table ``[legs.<ln>]``, its keys in the order robot.toml documents them."""
    masses, coms = link_inertials(model, L.chain)
    values = dict(hip_in_trunk=L.offs[0], abad_axis=L.axes[0], thigh_offset=L.offs[1], hip_axis=L.axes[1],
                  knee_offset=L.offs[2], knee_axis=L.axes[2], foot_offset=L.offs[3], q_default=L.q, q_lower=L.lo,
                  q_upper=L.hi, dq_max=L.dq, tau_max=L.tau, armature=np.array(armature, dtype=float),
                  link_masses=masses, link_coms=coms)
    lines = ["", f"[legs.{ln}]", f"joints = [{', '.join(_toml_str(model.names[j]) for j in L.chain.joints)}]",
             f"foot = {_toml_str(L.chain.foot.name)}"]
    return lines + [f"{key} = {_fmt(v)}" for key, v in values.items()]


def render_toml(urdf: Path, name: str, src: str, options: str, rotated: bool, root_link: str, body: _Composite,
                radius: float, mu: float, legs: dict[str, _Leg], model, armature) -> str:
    """The text of robot.toml; ``options`` as from :func:`_command_options`."""
    lines = [
        f"# Robot description for the HKD-MPC toolchain: {name}.",
        f"# Written by `hkd robot import {_comment_text(urdf.name)} --name {name}{options}`",
        "# Edit by hand if you like, then `make generate`.",
        "# Units: SI (kg, m, rad, s, N m). Frames: the trunk frame is the URDF root link frame; the HKD body frame",
        "# has the trunk's axes and its origin at body.com_in_trunk. Leg order FR, FL, RR, RL; joints abad, hip, knee.",
        "# link_masses, link_coms: what each leg joint moves (its link, and the foot with the knee): kg, and the CoM",
        "# from the joint in trunk axes at q = 0.",
        *(["# The URDF's joint frames carry rotations: offsets and axes are folded into trunk axes at q = 0."]
          if rotated else []),
        "",
        f"name = {_toml_str(name)}",
        f"source = {_toml_str(src)}",
        f"mjcf = {_toml_str(name + '.xml')}",
        f"root_link = {_toml_str(root_link)}",
        "",
        "[body]",
        "# Total robot mass: the single-rigid-body mass of the HKD model (paper eq. 1d).",
        f"mass = {_fmt(body.mass)}",
        "# Composite centre of mass at the standing pose, trunk frame (Pinocchio ccrba).",
        f"com_in_trunk = {_fmt(body.com)}",
        "# Composite rotational inertia about that CoM at the standing pose, trunk axes (kg m^2), paper eq. (1c).",
        "inertia = [",
        *[f"  {_fmt(row)}," for row in body.inertia],
        "]",
        "# Trunk-origin height with the feet spheres touching flat ground in the standing pose.",
        f"standing_height = {_fmt(body.standing_height)}",
        "",
        "[contact]",
        f"foot_radius = {_fmt(radius)}",
        "# Friction coefficient for the linearised GRF pyramid and the simulator.",
        f"mu = {_fmt(mu)}",
    ]
    for ln, L in legs.items():
        lines += _leg_lines(ln, L, model, armature)
    return "\n".join(lines) + "\n"


def read_back(dest: Path, toml_text: str, urdf: Path):
    """The description ``toml_text`` holds: the file we write must read back and validate; messages name the field,
    not the temporary file."""
    import tomllib

    try:
        return parse_robot(dest / "robot.toml", tomllib.loads(toml_text))
    except (RobotFileError, tomllib.TOMLDecodeError) as e:
        what = f"{e.field}: {e.problem}" if isinstance(e, RobotFileError) else str(e)
        raise URDFImportError(urdf, f"the imported description is invalid: {what}") from None
