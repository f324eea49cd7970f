"""MuJoCo model (MJCF) of a robot, built from its URDF with MjSpec.

Floating base, 12 hinge joints, one torque motor per joint clamped at the robot's torque limit, foot collision
spheres with the robot's friction coefficient, a floor, a light, and a ``home`` keyframe at the standing pose.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

from .robot import RobotDescription

TIMESTEP = 0.001  # s: physics at 1 kHz (the controller runs at 500 Hz / 100 Hz on top)


@contextlib.contextmanager
def mujoco_warnings_raise():
    """MuJoCo's default warning handler prints the warning and appends it to MUJOCO_LOG.TXT in the working directory
    (e.g. "XML contains a 'NaN'" while parsing). Inside this block a Python handler collects the warnings instead,
    the log file is switched off, and a warning becomes a ValueError when the block ends. (Errors already arrive as
    Python exceptions from the bindings.)"""
    import mujoco

    warnings: list[str] = []
    previous = mujoco.get_mju_user_warning()
    log = mujoco.MjLogConfig.get()
    log_to_file = log.logto_file
    mujoco.set_mju_user_warning(warnings.append)
    log.logto_file = False
    log.set()
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(previous)
        log.logto_file = log_to_file
        log.set()
    if warnings:
        raise ValueError("MuJoCo warning: " + "; ".join(w.strip() for w in warnings))


def mjcf_from_urdf(urdf: Path, desc: RobotDescription, root_link: str, text: str | None = None) -> str:
    """The MJCF text; a MuJoCo error or warning on the way is a ValueError (and leaves no MUJOCO_LOG.TXT).

    ``text``: the URDF as the importer prepared it for MuJoCo (dummy links merged, collision meshes replaced by
    primitives, foot spheres of the robot's radius; see codegen/urdf_mujoco.py), read as if it were ``urdf``."""
    with mujoco_warnings_raise():
        return _mjcf_from_urdf(urdf, desc, root_link, text)


def _spec_from_urdf(urdf: Path, text: str | None = None):
    import mujoco

    if text is not None:
        with contextlib.chdir(urdf.parent):
            return mujoco.MjSpec.from_string(text)
    if "\\" not in str(urdf):
        return mujoco.MjSpec.from_file(str(urdf))
    # MuJoCo reads a backslash in a file path as a separator and cannot open the file: parse the text instead, from
    # the URDF's folder so that relative mesh paths still resolve (the output is the same as from_file's).
    try:
        text = urdf.read_text(encoding="utf-8")
    except (OSError, UnicodeError) as e:
        raise ValueError(f"cannot read {urdf}: {e}") from None
    with contextlib.chdir(urdf.parent):
        return mujoco.MjSpec.from_string(text)


def _mjcf_from_urdf(urdf: Path, desc: RobotDescription, root_link: str, text: str | None) -> str:
    import mujoco

    spec = _spec_from_urdf(urdf, text)
    for b in spec.bodies:
        # A massless dummy link (e.g. a "base" frame on a fixed joint) may carry a degenerate placeholder inertia,
        # which MuJoCo's compiler rejects; without mass it contributes nothing, so drop it (bodies with mass keep it).
        full = np.asarray(b.fullinertia, dtype=float)
        if b.mass == 0 and not np.isnan(full[0]):
            tensor = np.array([[full[0], full[3], full[4]], [full[3], full[1], full[5]], [full[4], full[5], full[2]]])
            if np.linalg.eigvalsh(tensor)[0] <= 0:
                b.fullinertia = [np.nan, 0.0, 0.0, 0.0, 0.0, 0.0]
                b.inertia = [0.0, 0.0, 0.0]
    spec.compiler.degree = False
    spec.compiler.fusestatic = False  # keep foot bodies, so their frames can be looked up by name
    spec.compiler.discardvisual = True
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE  # URDF inertials only
    spec.modelname = desc.name
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    root = spec.body(root_link)
    if root is None:
        raise ValueError(f"{urdf}: root link {root_link!r} not found by MuJoCo")
    for j in list(root.joints):
        spec.delete(j)
    root.add_freejoint(name="floating_base")
    # Contacts: robot geoms collide with the floor only (contype 1 / conaffinity 0 against the floor's 0 / 1).
    feet = {leg.foot for leg in desc.legs}
    for g in spec.geoms:
        g.contype, g.conaffinity = 1, 0
        g.condim = 3
        if g.parent.name in feet:
            g.friction = [desc.mu, 0.005, 0.0001]
            g.rgba = [0.9, 0.5, 0.1, 1]
    for leg in desc.legs:
        for k, jn in enumerate(leg.joints):
            j = spec.joint(jn)
            if j is None:
                raise ValueError(f"{urdf}: joint {jn!r} not found by MuJoCo")
            j.armature = leg.armature[k]
            j.damping = [0.0, 0.0, 0.0] if np.ndim(j.damping) else 0.0
            j.range = [leg.q_lower[k], leg.q_upper[k]]
            j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            spec.add_actuator(
                name=f"{jn}_motor",
                target=jn,
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
                ctrlrange=[-leg.tau_max[k], leg.tau_max[k]],
            )
    world = spec.worldbody
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.25, 0.3, 0.35], rgb2=[0.35, 0.4, 0.45], width=256, height=256)
    mat = spec.add_material(name="grid", texrepeat=[8, 8], reflectance=0.1)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], material="grid",
                   friction=[desc.mu, 0.005, 0.0001], contype=0, conaffinity=1, condim=3)
    world.add_light(name="sun", type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, pos=[0, 0, 3], dir=[0, 0.3, -1])
    model = spec.compile()
    qpos = np.zeros(model.nq)
    qpos[2] = desc.standing_height
    qpos[3] = 1.0
    for leg in desc.legs:
        for k, jn in enumerate(leg.joints):
            qpos[model.jnt_qposadr[model.joint(jn).id]] = leg.q_default[k]
    spec.add_key(name="home", qpos=qpos.tolist(), ctrl=[0.0] * model.nu)
    spec.compile()
    return spec.to_xml()
