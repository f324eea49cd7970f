"""Robot description: typed dataclasses, TOML loading and validation.

One file per robot, ``robots/<name>/robot.toml``, is the single source of every per-robot number (mass, inertia,
geometry, limits, friction). It is checked as a whole before anything is derived or rendered; an error names the file
and the field.

Frames: the *trunk* frame is the URDF root link frame. The HKD *body* frame has the trunk's axes and its origin at
the composite centre of mass at the standing pose (``body.com_in_trunk``); ``hip_positions`` are given in that frame.
"""

from __future__ import annotations

import difflib
import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

LEG_NAMES = ("FR", "FL", "RR", "RL")
JOINT_NAMES = ("abad", "hip", "knee")
ROBOTS_DIR = Path(__file__).resolve().parent.parent / "robots"
NAME_CHARS = set("abcdefghijklmnopqrstuvwxyz0123456789_")

# Physical ranges. They are generous on purpose: their job is to catch unit slips (g for kg, mm for m, deg for rad),
# typos and placeholder values (1e300), not to second-guess a real legged robot.
NAME_MAX_LEN = 40  # the name prefixes every generated C symbol and file (longest suffix today: 37 characters)
MASS_MAX = 1000.0  # kg: (0, MASS_MAX]; the heaviest legged robots weigh a few hundred kg, 1e3 kg is a unit slip
LENGTH_MAX = 3.0  # m: |each coordinate| of the CoM, hip positions and link offsets, and the standing height; a
#                   quadruped's trunk and legs are well under a few metres, millimetres read as metres are not
GYRATION_RADIUS_MAX = 5.0  # m: every principal moment of inertia below mass * (5 m)^2, the moment of the whole
#                            mass at 5 m from the axis; kg mm^2 read as kg m^2 (x 1e6) fails it
FOOT_RADIUS_MAX = 0.5  # m: foot sphere radius in (0, 0.5) and also below each calf length (a foot, not a wheel)
MU_MAX = 5.0  # friction coefficient in (0, 5]: rubber on dry concrete is about 1; 5 is already far beyond any floor
JOINT_LIMIT_MAX = 2 * math.pi  # rad: joint limits (and the default pose) within [-2 pi, 2 pi]; degrees fail it
DQ_MAX = 1000.0  # rad/s: velocity limit in (0, 1000]; ~10000 rpm, a motor shaft without any gearing
TAU_MAX = 5000.0  # N m: torque limit in (0, 5000]; hydraulic joints of the heaviest legged robots reach a few kN m
ARMATURE_MAX = 10.0  # kg m^2: reflected rotor inertia in [0, 10]; rotor inertia x gear ratio^2 is ~1e-3 to 1

# Every key a robot.toml may hold; anything else is a misspelling (it would otherwise be ignored silently).
TOP_KEYS = ("name", "source", "mjcf", "root_link", "body", "contact", "legs")
BODY_KEYS = ("mass", "com_in_trunk", "inertia", "standing_height")
CONTACT_KEYS = ("foot_radius", "mu")
LEG_KEYS = ("joints", "foot", "hip_in_trunk", "abad_axis", "thigh_offset", "hip_axis", "knee_offset", "knee_axis",
            "foot_offset", "q_default", "q_lower", "q_upper", "dq_max", "tau_max", "armature", "link_masses",
            "link_coms")
LINK_KEYS = ("link_masses", "link_coms")  # optional: a hand-written robot.toml may leave the legs' links out


def name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a robot name (a lower-case C identifier of at most NAME_MAX_LEN characters), or None."""
    if not name or not set(name) <= NAME_CHARS or name[0].isdigit():
        return f"must be a lower-case C identifier (a-z, 0-9, _, not starting with a digit), got {name!r}"
    if len(name) > NAME_MAX_LEN:
        return f"must be at most {NAME_MAX_LEN} characters, got {len(name)} ({name!r})"
    return None


class RobotFileError(ValueError):
    """A robot file is missing, malformed or physically invalid. The message names the file and the field."""

    def __init__(self, path: Path | str, field: str, problem: str):
        self.path, self.field, self.problem = str(path), field, problem
        super().__init__(f"{path}: {field}: {problem}")


@dataclass(frozen=True)
class Leg:
    """One leg: a serial abad-hip-knee chain. Offsets are joint-to-joint translations (zero rotation) in the parent
    joint's frame at q = 0; axes are unit vectors in that frame; the sign convention is the URDF's."""

    name: str
    joints: tuple[str, str, str]  # joint names in the URDF/MJCF (abad, hip, knee)
    foot: str  # foot link name (its origin is the foot sphere centre)
    hip_in_trunk: tuple[float, float, float]  # abad joint origin, trunk frame (m)
    abad_axis: tuple[float, float, float]
    thigh_offset: tuple[float, float, float]  # abad joint -> hip (thigh) joint (m); |y| is the abad offset
    hip_axis: tuple[float, float, float]
    knee_offset: tuple[float, float, float]  # hip joint -> knee joint (m); its norm is the thigh length
    knee_axis: tuple[float, float, float]
    foot_offset: tuple[float, float, float]  # knee joint -> foot sphere centre (m); its norm is the calf length
    q_default: tuple[float, float, float]  # standing pose, also the takeoff reset (paper eq. 3) (rad)
    q_lower: tuple[float, float, float]  # joint position limits (rad)
    q_upper: tuple[float, float, float]
    dq_max: tuple[float, float, float]  # joint velocity limits (rad/s)
    tau_max: tuple[float, float, float]  # joint torque limits (N m)
    armature: tuple[float, float, float]  # reflected rotor inertia (kg m^2): MuJoCo joint armature, stance feed-forward
    # what each joint moves (abad, hip, knee; the knee's with the foot): masses (kg) and CoMs from the joint, trunk
    # axes at q = 0 (m); None when robot.toml leaves them out
    link_masses: tuple[float, float, float] | None = None
    link_coms: tuple[tuple[float, float, float], ...] | None = None

    @property
    def abad_offset(self) -> float:
        return abs(self.thigh_offset[1])

    @property
    def thigh_length(self) -> float:
        return float(np.linalg.norm(self.knee_offset))

    @property
    def calf_length(self) -> float:
        return float(np.linalg.norm(self.foot_offset))

    @property
    def knee_straight(self) -> float:
        """Knee angle (rad) of the straight leg: foot_offset rotated about knee_axis into line with knee_offset
        (the singular pose between the two knee branches); 0 when both offsets point the same way at zero."""
        n = np.array(self.knee_axis) / np.linalg.norm(self.knee_axis)
        a, b = np.array(self.knee_offset), np.array(self.foot_offset)
        a, b = a - n * (n @ a), b - n * (n @ b)  # components across the axis
        return float(math.atan2(n @ np.cross(b, a), b @ a))


@dataclass(frozen=True)
class RobotDescription:
    name: str
    path: Path  # the robot.toml it came from
    source: str  # where the numbers come from
    mass: float  # total robot mass = SRB mass (kg)
    com_in_trunk: tuple[float, float, float]  # composite CoM at the standing pose, trunk frame (m)
    inertia_rows: tuple[tuple[float, float, float], ...]  # composite inertia about the CoM, trunk axes (kg m^2)
    standing_height: float  # trunk-origin height above flat ground at the standing pose (m)
    foot_radius: float  # foot collision sphere radius (m)
    mu: float  # friction coefficient (GRF pyramid and simulator)
    legs: tuple[Leg, Leg, Leg, Leg]  # FR, FL, RR, RL
    mjcf: Path  # MuJoCo model
    root_link: str  # URDF root link = trunk frame

    @property
    def inertia(self) -> np.ndarray:
        """(3x3) composite rotational inertia about the CoM, body axes."""
        return np.array(self.inertia_rows, dtype=float)

    @property
    def com(self) -> np.ndarray:
        return np.array(self.com_in_trunk, dtype=float)

    @property
    def hip_positions(self) -> np.ndarray:
        """(4x3) abad joint positions in the body frame (origin at the CoM)."""
        return np.array([leg.hip_in_trunk for leg in self.legs]) - self.com

    @property
    def hip_positions_trunk(self) -> np.ndarray:
        """(4x3) abad joint positions in the trunk (URDF root) frame."""
        return np.array([leg.hip_in_trunk for leg in self.legs])

    def _per_leg(self, field: str) -> np.ndarray:
        return np.array([getattr(leg, field) for leg in self.legs], dtype=float)

    @property
    def q_default(self) -> np.ndarray:
        """(4x3) default joint angles per leg (abad, hip, knee)."""
        return self._per_leg("q_default")

    @property
    def q_lower(self) -> np.ndarray:
        return self._per_leg("q_lower")

    @property
    def q_upper(self) -> np.ndarray:
        return self._per_leg("q_upper")

    @property
    def dq_max(self) -> np.ndarray:
        return self._per_leg("dq_max")

    @property
    def tau_max(self) -> np.ndarray:
        return self._per_leg("tau_max")

    @property
    def standing_com_height(self) -> float:
        """CoM height at the standing pose (trunk level)."""
        return self.standing_height + self.com_in_trunk[2]


# --------------------------------------------------------------------------------------------------------------------
# Validation helpers: every one names the file and the dotted field path.


class _Reader:
    def __init__(self, path: Path, data: dict[str, Any]):
        self.path, self.data = path, data

    def fail(self, field: str, problem: str) -> None:
        raise RobotFileError(self.path, field, problem)

    def get(self, field: str) -> Any:
        node: Any = self.data
        for part in field.split("."):
            if not isinstance(node, dict) or part not in node:
                self.fail(field, "missing")
            node = node[part]
        return node

    def number(self, field: str, positive: bool = False, nonneg: bool = False, at_most: float | None = None,
               below: float | None = None, unit: str = "") -> float:
        v = self.get(field)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(field, f"must be a number, got {type(v).__name__} {v!r}")
        v = _to_float(v)
        if not math.isfinite(v):
            self.fail(field, f"must be finite, got {v!r}")
        if positive and v <= 0:
            self.fail(field, f"must be > 0, got {v!r}")
        if nonneg and v < 0:
            self.fail(field, f"must be >= 0, got {v!r}")
        if at_most is not None and v > at_most:
            self.fail(field, f"must be <= {at_most:g}{unit}, got {v!r}")
        if below is not None and v >= below:
            self.fail(field, f"must be < {below:g}{unit}, got {v!r}")
        return v

    def table(self, field: str, known: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict[str, Any]:
        """The table at ``field`` (the top level for ""): every key of ``known`` not in ``optional`` present, and no
        key outside ``known`` (a misspelt key would otherwise be ignored and its default used)."""
        node = self.get(field) if field else self.data
        if not isinstance(node, dict):
            self.fail(field, f"must be a table ([{field}]), got {type(node).__name__} {node!r}")
        unknown = [str(k) for k in node if k not in known]
        listing = f"known keys {f'in [{field}]' if field else 'at the top level'}: {', '.join(known)}"
        for key in known:
            if key not in node and key not in optional:
                extra = f"; unknown key(s) there: {', '.join(map(repr, unknown))} ({listing})" if unknown else ""
                self.fail(f"{field}.{key}" if field else key, "missing" + extra)
        for key in unknown:
            near = difflib.get_close_matches(key, known, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            self.fail(f"{field}.{key}" if field else key, f"unknown key{hint}; {listing}")
        return node

    def string(self, field: str) -> str:
        v = self.get(field)
        if not isinstance(v, str):
            self.fail(field, f"must be a string, got {type(v).__name__} {v!r}")
        return v

    def vec3(self, field: str, default: tuple[float, float, float] | None = None) -> tuple[float, float, float]:
        if default is not None:
            try:
                self.get(field)
            except RobotFileError:
                return default
        return self.vec3_value(field, self.get(field))

    def mat3(self, field: str) -> tuple[tuple[float, float, float], ...]:
        v = self.get(field)
        if not isinstance(v, list) or len(v) != 3:
            self.fail(field, f"must be a 3x3 list of lists, got {v!r}")
        return tuple(self.vec3_value(f"{field}[{i}]", row) for i, row in enumerate(v))

    def vec3_value(self, field: str, v: Any) -> tuple[float, float, float]:
        if not isinstance(v, list) or len(v) != 3:
            self.fail(field, f"must be a list of 3 numbers, got {v!r}")
        for i, e in enumerate(v):
            if isinstance(e, bool) or not isinstance(e, (int, float)) or not math.isfinite(_to_float(e)):
                self.fail(f"{field}[{i}]", f"must be a finite number, got {e!r}")
        return (float(v[0]), float(v[1]), float(v[2]))

    def bounded(self, field: str, v: tuple[float, ...], lo: float, hi: float, what: str) -> None:
        """Every element of ``v`` in [lo, hi]; the error names the element and the value."""
        for i, e in enumerate(v):
            if not lo <= e <= hi:
                self.fail(f"{field}[{i}]", f"must be within [{lo:g}, {hi:g}] {what}, got {e!r}")


def _to_float(v: int | float) -> float:
    """float(v), with integers too large for a double (TOML integers are unbounded) mapped to inf."""
    try:
        return float(v)
    except OverflowError:
        return math.inf


def check_inertia(path: Path | str, field: str, inertia: np.ndarray, mass: float | None = None) -> None:
    """Symmetric, positive definite, and principal moments satisfying the triangle inequality; with ``mass``, also
    every principal moment below mass * GYRATION_RADIUS_MAX^2."""
    if not np.all(np.isfinite(inertia)):
        raise RobotFileError(path, field, f"must be finite, got {inertia.tolist()}")
    if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-12):
        raise RobotFileError(path, field, f"must be symmetric, got {inertia.tolist()}")
    eig = np.linalg.eigvalsh(inertia)
    if eig[0] <= 0:
        raise RobotFileError(path, field, f"must be positive definite, principal moments {eig.tolist()}")
    if mass is not None and eig[2] >= mass * GYRATION_RADIUS_MAX**2:
        raise RobotFileError(path, field, f"largest principal moment {eig[2]!r} kg m^2 is not below mass * "
                             f"({GYRATION_RADIUS_MAX:g} m)^2 = {mass * GYRATION_RADIUS_MAX**2!r} (a unit slip?)")
    # Rigid bodies have I1 + I2 >= I3 for every ordering; the sorted check is the binding one.
    if eig[0] + eig[1] < eig[2] * (1 - 1e-9):
        raise RobotFileError(
            path, field, f"violates the triangle inequality: principal moments {eig.tolist()}, {eig[0]}+{eig[1]} < {eig[2]}"
        )


def _unit(r: _Reader, field: str) -> tuple[float, float, float]:
    a = np.array(r.vec3(field))
    n = np.linalg.norm(a)
    if abs(n - 1) > 1e-9:
        r.fail(field, f"must be a unit vector, got {a.tolist()} (norm {n})")
    return r.vec3(field)


def _mjcf_path(r: _Reader) -> str:
    """The MJCF path, relative and inside the robot folder (the folder is the unit that is copied and committed)."""
    v = r.string("mjcf")
    norm = os.path.normpath(v) if v else ""
    if not v or "\0" in v or os.path.isabs(v) or norm == "." or norm == ".." or norm.startswith(".." + os.sep):
        r.fail("mjcf", f"must be a file name relative to the robot folder, inside it (no absolute path, no '..' "
                       f"leading out), got {v!r}")
    return v


def _name(r: _Reader, field: str) -> str:
    v = r.string(field)
    if not v.strip():
        r.fail(field, f"must be a non-empty name, got {v!r}")
    return v


def parse_robot(path: Path, data: dict[str, Any]) -> RobotDescription:
    """Validate a parsed robot.toml as a whole and build the description."""
    r = _Reader(path, data)
    r.table("", TOP_KEYS)
    r.table("body", BODY_KEYS)
    r.table("contact", CONTACT_KEYS)
    r.table("legs", LEG_NAMES)
    name = r.string("name")
    problem = name_problem(name)
    if problem:
        r.fail("name", problem)
    source = r.string("source")
    mass = r.number("body.mass", positive=True, at_most=MASS_MAX, unit=" kg")
    com = r.vec3("body.com_in_trunk")
    r.bounded("body.com_in_trunk", com, -LENGTH_MAX, LENGTH_MAX, "m")
    inertia = r.mat3("body.inertia")
    check_inertia(path, "body.inertia", np.array(inertia), mass=mass)
    standing_height = r.number("body.standing_height", positive=True, at_most=LENGTH_MAX, unit=" m")
    foot_radius = r.number("contact.foot_radius", positive=True, below=FOOT_RADIUS_MAX, unit=" m")
    mu = r.number("contact.mu", positive=True, at_most=MU_MAX)
    mjcf_name = _mjcf_path(r)
    root_link = _name(r, "root_link")
    legs = []
    for ln in LEG_NAMES:
        f = f"legs.{ln}"
        node = r.table(f, LEG_KEYS, optional=("armature",) + LINK_KEYS)
        lo, hi = r.vec3(f"{f}.q_lower"), r.vec3(f"{f}.q_upper")
        qd = r.vec3(f"{f}.q_default")
        for key, v in (("q_lower", lo), ("q_upper", hi), ("q_default", qd)):
            r.bounded(f"{f}.{key}", v, -JOINT_LIMIT_MAX, JOINT_LIMIT_MAX, "rad (+-2 pi)")
        for i, jn in enumerate(JOINT_NAMES):
            if not lo[i] < hi[i]:
                r.fail(f"{f}.q_lower[{i}]", f"{jn} lower limit {lo[i]} must be below upper limit {hi[i]}")
            if not lo[i] <= qd[i] <= hi[i]:
                r.fail(f"{f}.q_default[{i}]", f"{jn} default {qd[i]} outside limits [{lo[i]}, {hi[i]}]")
        dq, tau = r.vec3(f"{f}.dq_max"), r.vec3(f"{f}.tau_max")
        for i in range(3):
            if not 0 < dq[i] <= DQ_MAX:
                r.fail(f"{f}.dq_max[{i}]", f"must be in (0, {DQ_MAX:g}] rad/s, got {dq[i]!r}")
            if not 0 < tau[i] <= TAU_MAX:
                r.fail(f"{f}.tau_max[{i}]", f"must be in (0, {TAU_MAX:g}] N m, got {tau[i]!r}")
        arm = r.vec3(f"{f}.armature", default=(0.0, 0.0, 0.0))
        if min(arm) < 0:
            r.fail(f"{f}.armature", f"must be >= 0, got {list(arm)}")
        r.bounded(f"{f}.armature", arm, 0.0, ARMATURE_MAX, "kg m^2")
        joints = r.get(f"{f}.joints")
        if not (isinstance(joints, list) and len(joints) == 3 and all(isinstance(j, str) and j for j in joints)):
            r.fail(f"{f}.joints", f"must be a list of 3 joint names (abad, hip, knee), got {joints!r}")
        offsets = {}
        for key in ("hip_in_trunk", "thigh_offset", "knee_offset", "foot_offset"):
            offsets[key] = r.vec3(f"{f}.{key}")
            r.bounded(f"{f}.{key}", offsets[key], -LENGTH_MAX, LENGTH_MAX, "m")
        link_masses, link_coms = _links(r, f, node, mass)
        leg = Leg(
            name=ln,
            joints=(joints[0], joints[1], joints[2]),
            foot=_name(r, f"{f}.foot"),
            hip_in_trunk=offsets["hip_in_trunk"],
            abad_axis=_unit(r, f"{f}.abad_axis"),
            thigh_offset=offsets["thigh_offset"],
            hip_axis=_unit(r, f"{f}.hip_axis"),
            knee_offset=offsets["knee_offset"],
            knee_axis=_unit(r, f"{f}.knee_axis"),
            foot_offset=offsets["foot_offset"],
            q_default=qd,
            q_lower=lo,
            q_upper=hi,
            dq_max=dq,
            tau_max=tau,
            armature=arm,
            link_masses=link_masses,
            link_coms=link_coms,
        )
        if leg.thigh_length <= 0:
            r.fail(f"{f}.knee_offset", "thigh length must be > 0")
        if leg.calf_length <= 0:
            r.fail(f"{f}.foot_offset", "calf length must be > 0")
        if foot_radius >= leg.calf_length:
            r.fail("contact.foot_radius", f"{foot_radius!r} m must be below the {ln} calf length "
                                          f"{leg.calf_length!r} m (norm of {f}.foot_offset)")
        legs.append(leg)
    if len({leg.link_masses is None for leg in legs}) > 1:
        r.fail("legs", "link_masses and link_coms are given for some legs but not all")
    legs_mass = sum(sum(leg.link_masses) for leg in legs) if legs[0].link_masses is not None else 0.0
    if legs_mass >= mass:
        r.fail("legs", f"the legs' link_masses add up to {legs_mass!r} kg, not less than body.mass {mass!r} kg")
    hips = np.array([leg.hip_in_trunk for leg in legs])
    # Leg order is public API: FR (x>0, y<0), FL (x>0, y>0), RR (x<0, y<0), RL (x<0, y>0).
    for ln, h in zip(LEG_NAMES, hips):
        if np.sign(h[0]) != (1 if ln[0] == "F" else -1) or np.sign(h[1]) != (1 if ln[1] == "L" else -1):
            r.fail(f"legs.{ln}.hip_in_trunk", f"{h.tolist()} is not on the {ln} corner (x front, y left)")
    return RobotDescription(
        name=name,
        path=path,
        source=source,
        mass=mass,
        com_in_trunk=com,
        inertia_rows=inertia,
        standing_height=standing_height,
        foot_radius=foot_radius,
        mu=mu,
        legs=(legs[0], legs[1], legs[2], legs[3]),
        mjcf=path.parent / mjcf_name,
        root_link=root_link,
    )


def _links(r: "_Reader", f: str, node: dict[str, Any], mass: float):
    """A leg's optional (link_masses, link_coms) from its table ``node``: both or neither, masses in [0, body.mass],
    CoMs within LENGTH_MAX."""
    present = [key for key in LINK_KEYS if key in node]
    if not present:
        return None, None
    if len(present) == 1:
        missing = next(k for k in LINK_KEYS if k not in present)
        r.fail(f"{f}.{missing}", f"missing (it goes with {f}.{present[0]})")
    masses = r.vec3(f"{f}.link_masses")
    r.bounded(f"{f}.link_masses", masses, 0.0, mass, "kg (up to body.mass)")
    coms = r.mat3(f"{f}.link_coms")
    for i, row in enumerate(coms):
        r.bounded(f"{f}.link_coms[{i}]", row, -LENGTH_MAX, LENGTH_MAX, "m")
    return masses, coms


def robot_file(name_or_path: str | Path) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml":
        return p
    if p.is_dir():
        return p / "robot.toml"
    return ROBOTS_DIR / str(name_or_path) / "robot.toml"


def read_robot_text(path: Path) -> str:
    """The text of a robot file; a missing, unreadable, binary or non-UTF-8 file is a RobotFileError."""
    if not path.is_file():
        if path.exists():
            raise RobotFileError(path, "(file)", "is not a regular file")
        raise RobotFileError(path, "(file)", f"not found; known robots: {', '.join(list_robots()) or 'none'}")
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise RobotFileError(path, "(file)", f"cannot be read: {e.strerror or e}") from None
    if b"\0" in raw:
        raise RobotFileError(path, "(file)", f"is a binary file (NUL byte at offset {raw.find(bytes(1))}), not TOML")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise RobotFileError(path, "(file)", f"is not UTF-8 text (byte 0x{raw[e.start]:02x} at offset {e.start})") \
            from None


def load_robot(name_or_path: str | Path) -> RobotDescription:
    """Load and validate ``robots/<name>/robot.toml`` (or a given .toml path / robot folder)."""
    path = robot_file(name_or_path)
    text = read_robot_text(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise RobotFileError(path, "(syntax)", str(e)) from None
    desc = parse_robot(path, data)
    if not desc.mjcf.is_file():
        raise RobotFileError(path, "mjcf", f"file {desc.mjcf} not found")
    return desc


def list_robots() -> list[str]:
    """Robot folders under robots/; hidden folders (e.g. an import under way) are not robots."""
    if not ROBOTS_DIR.is_dir():
        return []
    return sorted(d.name for d in ROBOTS_DIR.iterdir() if not d.name.startswith(".") and (d / "robot.toml").is_file())
