"""Robot description: typed dataclasses, TOML loading and validation.

One file per robot, ``robots/<name>/robot.toml``, is the single source of every per-robot number (mass, inertia,
geometry, limits, friction). It is checked as a whole before anything is derived or rendered; an error names the file
and the field.

Frames: the *trunk* frame is the URDF root link frame. The HKD *body* frame has the trunk's axes and its origin at
the composite centre of mass at the standing pose (``body.com_in_trunk``); ``hip_positions`` are given in that frame.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

LEG_NAMES = ("FR", "FL", "RR", "RL")
JOINT_NAMES = ("abad", "hip", "knee")
ROBOTS_DIR = Path(__file__).resolve().parent.parent / "robots"
NAME_CHARS = set("abcdefghijklmnopqrstuvwxyz0123456789_")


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
    armature: tuple[float, float, float]  # reflected rotor inertia for the simulator (kg m^2)

    @property
    def abad_offset(self) -> float:
        return abs(self.thigh_offset[1])

    @property
    def thigh_length(self) -> float:
        return float(np.linalg.norm(self.knee_offset))

    @property
    def calf_length(self) -> float:
        return float(np.linalg.norm(self.foot_offset))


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

    def number(self, field: str, positive: bool = False, nonneg: bool = False) -> float:
        v = self.get(field)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(field, f"must be a number, got {type(v).__name__} {v!r}")
        v = float(v)
        if not math.isfinite(v):
            self.fail(field, f"must be finite, got {v!r}")
        if positive and v <= 0:
            self.fail(field, f"must be > 0, got {v!r}")
        if nonneg and v < 0:
            self.fail(field, f"must be >= 0, got {v!r}")
        return v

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
            if isinstance(e, bool) or not isinstance(e, (int, float)) or not math.isfinite(float(e)):
                self.fail(f"{field}[{i}]", f"must be a finite number, got {e!r}")
        return (float(v[0]), float(v[1]), float(v[2]))


def check_inertia(path: Path | str, field: str, inertia: np.ndarray) -> None:
    """Symmetric, positive definite, and principal moments satisfying the triangle inequality."""
    if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-12):
        raise RobotFileError(path, field, f"must be symmetric, got {inertia.tolist()}")
    eig = np.linalg.eigvalsh(inertia)
    if eig[0] <= 0:
        raise RobotFileError(path, field, f"must be positive definite, principal moments {eig.tolist()}")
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


def parse_robot(path: Path, data: dict[str, Any]) -> RobotDescription:
    """Validate a parsed robot.toml as a whole and build the description."""
    r = _Reader(path, data)
    name = r.string("name")
    if not name or not set(name) <= NAME_CHARS or name[0].isdigit():
        r.fail("name", f"must be a C identifier in lower case (a-z, 0-9, _), got {name!r}")
    source = r.string("source")
    mass = r.number("body.mass", positive=True)
    com = r.vec3("body.com_in_trunk")
    inertia = r.mat3("body.inertia")
    check_inertia(path, "body.inertia", np.array(inertia))
    standing_height = r.number("body.standing_height", positive=True)
    foot_radius = r.number("contact.foot_radius", positive=True)
    mu = r.number("contact.mu", positive=True)
    mjcf_name = r.string("mjcf")
    legs = []
    for ln in LEG_NAMES:
        f = f"legs.{ln}"
        r.get(f)
        lo, hi = r.vec3(f"{f}.q_lower"), r.vec3(f"{f}.q_upper")
        qd = r.vec3(f"{f}.q_default")
        for i, jn in enumerate(JOINT_NAMES):
            if not lo[i] < hi[i]:
                r.fail(f"{f}.q_lower[{i}]", f"{jn} lower limit {lo[i]} must be below upper limit {hi[i]}")
            if not lo[i] <= qd[i] <= hi[i]:
                r.fail(f"{f}.q_default[{i}]", f"{jn} default {qd[i]} outside limits [{lo[i]}, {hi[i]}]")
        dq, tau = r.vec3(f"{f}.dq_max"), r.vec3(f"{f}.tau_max")
        for i in range(3):
            if dq[i] <= 0:
                r.fail(f"{f}.dq_max[{i}]", f"must be > 0, got {dq[i]}")
            if tau[i] <= 0:
                r.fail(f"{f}.tau_max[{i}]", f"must be > 0, got {tau[i]}")
        arm = r.vec3(f"{f}.armature", default=(0.0, 0.0, 0.0))
        if min(arm) < 0:
            r.fail(f"{f}.armature", f"must be >= 0, got {list(arm)}")
        joints = r.get(f"{f}.joints")
        if not (isinstance(joints, list) and len(joints) == 3 and all(isinstance(j, str) and j for j in joints)):
            r.fail(f"{f}.joints", f"must be a list of 3 joint names (abad, hip, knee), got {joints!r}")
        leg = Leg(
            name=ln,
            joints=(joints[0], joints[1], joints[2]),
            foot=r.string(f"{f}.foot"),
            hip_in_trunk=r.vec3(f"{f}.hip_in_trunk"),
            abad_axis=_unit(r, f"{f}.abad_axis"),
            thigh_offset=r.vec3(f"{f}.thigh_offset"),
            hip_axis=_unit(r, f"{f}.hip_axis"),
            knee_offset=r.vec3(f"{f}.knee_offset"),
            knee_axis=_unit(r, f"{f}.knee_axis"),
            foot_offset=r.vec3(f"{f}.foot_offset"),
            q_default=qd,
            q_lower=lo,
            q_upper=hi,
            dq_max=dq,
            tau_max=tau,
            armature=arm,
        )
        if leg.thigh_length <= 0:
            r.fail(f"{f}.knee_offset", "thigh length must be > 0")
        if leg.calf_length <= 0:
            r.fail(f"{f}.foot_offset", "calf length must be > 0")
        legs.append(leg)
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
        root_link=r.string("root_link"),
    )


def robot_file(name_or_path: str | Path) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml":
        return p
    if p.is_dir():
        return p / "robot.toml"
    return ROBOTS_DIR / str(name_or_path) / "robot.toml"


def load_robot(name_or_path: str | Path) -> RobotDescription:
    """Load and validate ``robots/<name>/robot.toml`` (or a given .toml path / robot folder)."""
    path = robot_file(name_or_path)
    if not path.is_file():
        known = sorted(d.name for d in ROBOTS_DIR.iterdir() if (d / "robot.toml").is_file()) if ROBOTS_DIR.is_dir() else []
        raise RobotFileError(path, "(file)", f"not found; known robots: {', '.join(known) or 'none'}")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise RobotFileError(path, "(syntax)", str(e)) from None
    desc = parse_robot(path, data)
    if not desc.mjcf.is_file():
        raise RobotFileError(path, "mjcf", f"file {desc.mjcf} not found")
    return desc


def list_robots() -> list[str]:
    return sorted(d.name for d in ROBOTS_DIR.iterdir() if (d / "robot.toml").is_file())
