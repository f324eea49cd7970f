"""The simulated robot as data, where it differs from the controller's model: a payload, the floor's friction and
stiffness, motor and joint properties, torque-speed limits, sensor noise and latency, the initial state, and terrain.

The controller keeps its nominal model (robot.toml, the generated code); only MuJoCo's model changes. A
:class:`Plant` comes from a ``[plant]`` table (a campaign, ``hkd sim --plant key=value``); every field is checked
against a range and named on error. The default plant is the nominal robot on flat ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import mujoco
import numpy as np

TERRAINS = ("flat", "tiles", "steps", "slope")
# s: the time constant of every contact (MuJoCo's solref[0]; its default is 0.02). MuJoCo scales a contact's
# stiffness with the effective mass at it, and the Mini Cheetah's light shanks (0.064 kg, no foot mass) let its feet
# sink 12-18 mm into the floor under 22-32 N at the default, nearly the foot radius (19 mm): its stance feet moved
# down at 0.085 m/s in a bound, which the state estimate read as the body rising, and they left the ground 25 ms
# after a jump's take-off. At 5 physics steps (MuJoCo needs 2 for stability) they sink 0.8 mm, A1's 0.2 mm.
CONTACT_TIME_CONSTANT = 0.005
TERRAIN_FLAT_START = 0.6  # m: the terrain is flat within this distance of the start, where the robot stands up
TERRAIN_EXTENT = 12.0  # m: the heightfield covers [-2, 10] x [-6, 6]
TERRAIN_RESOLUTION = 0.02  # m per heightfield cell


class PlantError(ValueError):
    """A plant field is unknown, of the wrong type or out of range; the message names it."""


@dataclass(frozen=True)
class Terrain:
    kind: str = "flat"  # flat, tiles (random heights), steps (up every `size` m), slope (a ramp)
    height: float = 0.0  # m: tiles' largest height, each step's rise
    size: float = 0.3  # m: tile edge or step run
    slope: float = 0.0  # rad: the ramp's incline (kind = slope)
    seed: int = 0

    def elevation(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height (m) at world points (x, y) (arrays of one shape)."""
        ahead = x - TERRAIN_FLAT_START
        if self.kind == "tiles":
            rng = np.random.default_rng(self.seed)
            n = int(math.ceil(TERRAIN_EXTENT / self.size)) + 2
            heights = rng.uniform(0.0, self.height, (n, n))
            i = np.clip(((x + 2.0) / self.size).astype(int), 0, n - 1)
            j = np.clip(((y + TERRAIN_EXTENT / 2) / self.size).astype(int), 0, n - 1)
            return np.where(ahead > 0, heights[i, j], 0.0)
        if self.kind == "steps":
            return np.where(ahead > 0, (np.floor(ahead / self.size) + 1) * self.height, 0.0)
        if self.kind == "slope":
            return np.clip(ahead, 0.0, None) * math.tan(self.slope)
        return np.zeros_like(x)


@dataclass(frozen=True)
class Plant:
    payload_mass: float = 0.0  # kg on the trunk
    payload_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, trunk frame, from the trunk's CoM
    friction: float | None = None  # floor and feet; None: the robot's mu
    contact_time_constant: float = CONTACT_TIME_CONSTANT  # s, of every contact: lower is stiffer
    armature: float = 0.0  # kg m^2 added to every leg joint
    joint_damping: float = 0.0  # N m s / rad on every leg joint
    friction_loss: float = 0.0  # N m of dry friction on every leg joint
    torque_speed: bool = False  # |tau| <= tau_max (1 - |dq| / dq_max): the motors' torque-speed line
    sensor_noise: float = 0.0  # x a standard noise on the joint encoders (1e-3 rad, 0.02 rad/s) and, with ground
    # truth, the body state (2e-3 rad, 1e-3 m, 0.01 rad/s, 0.01 m/s)
    latency: float = 0.0  # s: the controller sees the measurements this old
    initial_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m/s, world, of the trunk at t = 0
    terrain: Terrain = field(default_factory=Terrain)

    def is_nominal(self) -> bool:
        return self == Plant()


RANGES = {"payload_mass": (0.0, 1000.0), "payload_offset": (-1.0, 1.0), "friction": (0.01, 5.0),
          "contact_time_constant": (0.002, 1.0),
          "armature": (0.0, 10.0), "joint_damping": (0.0, 100.0), "friction_loss": (0.0, 100.0),
          "sensor_noise": (0.0, 100.0), "latency": (0.0, 0.5), "initial_velocity": (-10.0, 10.0)}
TERRAIN_RANGES = {"height": (0.0, 0.5), "size": (0.05, 5.0), "slope": (-0.6, 0.6), "seed": (0, 2 ** 31 - 1)}


def plant_from_dict(data: dict, where: str = "plant") -> Plant:
    """A Plant from a ``[plant]`` table (terrain as a sub-table or ``terrain.<key>`` keys); PlantError names the
    field."""
    if not isinstance(data, dict):
        raise PlantError(f"{where}: expected a table, got {data!r:.60}")
    data = dict(data)
    terrain = dict(data.pop("terrain", {}) or {})
    for key in [k for k in data if k.startswith("terrain.")]:
        terrain[key.split(".", 1)[1]] = data.pop(key)
    known = {f.name for f in fields(Plant)} - {"terrain"}
    unknown = set(data) - known
    if unknown:
        raise PlantError(f"{where}: unknown field(s) {sorted(unknown)}; known: {sorted(known | {'terrain'})}")
    values = {k: _checked(f"{where}.{k}", v, RANGES.get(k)) for k, v in data.items()}
    if "torque_speed" in values and not isinstance(values["torque_speed"], bool):
        raise PlantError(f"{where}.torque_speed: must be true or false, got {values['torque_speed']!r}")
    return Plant(**values, terrain=terrain_from_dict(terrain, f"{where}.terrain"))


def terrain_from_dict(data: dict, where: str) -> Terrain:
    unknown = set(data) - {f.name for f in fields(Terrain)}
    if unknown:
        raise PlantError(f"{where}: unknown field(s) {sorted(unknown)}; known: {[f.name for f in fields(Terrain)]}")
    kind = data.get("kind", "flat")
    if kind not in TERRAINS:
        raise PlantError(f"{where}.kind: {kind!r} unknown; known: {list(TERRAINS)}")
    values = {k: _checked(f"{where}.{k}", v, TERRAIN_RANGES[k]) for k, v in data.items() if k != "kind"}
    if "seed" in values and values["seed"] != int(values["seed"]):
        raise PlantError(f"{where}.seed: must be an integer, got {values['seed']!r}")
    return Terrain(kind=kind, **{k: int(v) if k == "seed" else v for k, v in values.items()})


def _checked(name: str, value, bounds):
    if isinstance(value, bool) or bounds is None or (value is None and name.endswith(".friction")):
        return value
    items = list(value) if isinstance(value, (list, tuple)) else [value]
    if name.endswith(("payload_offset", "initial_velocity")) and len(items) != 3:
        raise PlantError(f"{name}: expected 3 numbers, got {value!r}")
    for v in items:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise PlantError(f"{name}: must be a finite number, got {value!r}")
        if not bounds[0] <= v <= bounds[1]:
            raise PlantError(f"{name}: must be in [{bounds[0]:g}, {bounds[1]:g}], got {value!r}")
    return tuple(float(v) for v in items) if isinstance(value, (list, tuple)) else value


def plant_to_args(plant: Plant) -> list[str]:
    """``--plant key=value`` arguments that rebuild ``plant`` (only the fields that differ from the nominal)."""
    out, nominal = [], Plant()
    for f in fields(Plant):
        v = getattr(plant, f.name)
        if f.name == "terrain":
            for tf in fields(Terrain):
                tv = getattr(v, tf.name)
                if tv != getattr(nominal.terrain, tf.name):
                    out.append(f"terrain.{tf.name}={tv}")
        elif v != getattr(nominal, f.name):
            out.append(f"{f.name}={','.join(map(str, v)) if isinstance(v, tuple) else str(v).lower()}")
    return out


def parse_plant_args(args: list[str]) -> Plant:
    """The Plant of ``key=value`` strings (``hkd sim --plant``): numbers, true/false, comma-separated triples."""
    data: dict = {}
    for a in args:
        key, sep, text = a.partition("=")
        if not sep:
            raise PlantError(f"--plant {a}: expected key=value")
        data[key.strip()] = _value(text.strip())
    return plant_from_dict(data, "--plant")


def _value(text: str):
    if text in ("true", "false"):
        return text == "true"
    parts = text.split(",")
    try:
        nums = [float(p) if any(c in p for c in ".eE") or p.strip() in ("inf", "nan") else int(p) for p in parts]
    except ValueError:
        return text
    return nums if len(nums) > 1 else nums[0]


def apply_to_spec(spec: mujoco.MjSpec, plant: Plant, trunk_body: str, leg_joints: list[str]) -> None:
    """Change the MuJoCo model (before compiling) to this plant: payload on ``trunk_body`` (the heaviest body welded
    to the free joint), leg-joint properties, friction, terrain."""
    if plant.payload_mass > 0:
        _add_payload(spec.body(trunk_body), plant.payload_mass, np.array(plant.payload_offset))
    for name in leg_joints:
        j = spec.joint(name)
        j.armature += plant.armature
        j.damping += plant.joint_damping
        j.frictionloss += plant.friction_loss
    if plant.friction is not None:  # MuJoCo takes the larger of two geoms' frictions: set every geom's
        for g in spec.geoms:
            g.friction[0] = plant.friction
    if plant.terrain.kind != "flat":
        _add_terrain(spec, plant.terrain, spec.geom("floor").friction[0])


def apply_to_model(model: mujoco.MjModel, plant: Plant) -> None:
    """What the plant changes in a compiled model: the time constant of every contact (MuJoCo mixes the two geoms'
    solref, so every geom gets it). MuJoCo keeps it at 2 physics steps or more."""
    model.geom_solref[:, 0] = plant.contact_time_constant


def _add_payload(body, mass: float, offset: np.ndarray) -> None:
    """A point mass at ``offset`` from the body's CoM (body frame): new mass, CoM and full inertia."""
    q = np.array(body.iquat, dtype=float)
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q / np.linalg.norm(q))
    inertia = R.reshape(3, 3) @ np.diag(body.inertia) @ R.reshape(3, 3).T  # body frame, about the old CoM
    m0, c0 = float(body.mass), np.array(body.ipos, dtype=float)
    c1 = (m0 * c0 + mass * (c0 + offset)) / (m0 + mass)
    for m, c in ((m0, c0), (mass, c0 + offset)):  # both about the new CoM (parallel axes)
        d = c - c1
        inertia = inertia + m * (d @ d * np.eye(3) - np.outer(d, d))
    # principal axes and moments of the new inertia: MuJoCo's inertial frame (iquat, diagonal inertia)
    moments, axes = np.linalg.eigh(inertia)
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, axes.reshape(-1))
    body.mass, body.ipos, body.iquat, body.inertia = m0 + mass, c1, quat, moments


def _add_terrain(spec: mujoco.MjSpec, terrain: Terrain, friction: float) -> None:
    n = int(round(TERRAIN_EXTENT / TERRAIN_RESOLUTION)) + 1
    xs = np.linspace(-2.0, TERRAIN_EXTENT - 2.0, n)
    ys = np.linspace(-TERRAIN_EXTENT / 2, TERRAIN_EXTENT / 2, n)
    X, Y = np.meshgrid(xs, ys)  # rows along y, columns along x (MuJoCo's heightfield layout)
    Z = terrain.elevation(X, Y)
    top = max(float(Z.max()), 1e-4)
    spec.add_hfield(name="terrain", size=[TERRAIN_EXTENT / 2, TERRAIN_EXTENT / 2, top, 0.05], nrow=n, ncol=n,
                    userdata=(Z / top).ravel().tolist())
    spec.worldbody.add_geom(name="terrain", type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname="terrain",
                            pos=[TERRAIN_EXTENT / 2 - 2.0, 0.0, 0.0], friction=[friction, 0.005, 0.0001],
                            contype=0, conaffinity=1, rgba=[0.55, 0.5, 0.45, 1])


def torque_speed_limit(tau: np.ndarray, dq: np.ndarray, tau_max: np.ndarray, dq_max: np.ndarray) -> np.ndarray:
    """tau clipped to the motors' torque-speed line: |tau| <= tau_max (1 - |dq| / dq_max), never below 0."""
    bound = tau_max * np.clip(1.0 - np.abs(dq) / dq_max, 0.0, 1.0)
    return np.clip(tau, -bound, bound)
