"""The controller configuration (``sim/controller.toml``): MPC weights and settings, leg-controller gains, rates.

One file for every robot (paper Sec. VI); errors name the file and the field."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from hkd.abi import W, WT

CONFIG_FILE = Path(__file__).resolve().parent / "controller.toml"


class ConfigError(ValueError):
    pass


@dataclass(frozen=True)
class ControllerConfig:
    N: int
    dt: float
    replan_iterations: int
    barrier_eps: float
    barrier_delta: float
    w: np.ndarray  # running weights [Q_b, Q_J, Q_f, R_lambda, R_J, w_inactive, limb barrier] (codegen/layout.py)
    w_terminal: np.ndarray  # [Q_b, Q_J, Q_f, limb barrier weight, reach fraction] (codegen/layout.py)
    swing_height: float
    kp_joint: np.ndarray  # (3,)
    kd_joint: np.ndarray
    kp_stance_joint: np.ndarray
    kd_stance_joint: np.ndarray
    kp_landing: np.ndarray
    kd_landing: np.ndarray
    use_ddp_gain: bool
    whole_body_com: bool  # the HKD body point is the whole robot's CoM as the legs move it (mpc.whole_body_com)
    physics_dt: float
    leg_dt: float
    reference_mass: float  # kg: the robot size the numbers above are stated for (see scaled_for)
    reference_leg_length: float  # m

    def scaled_for(self, robot) -> "ControllerConfig":
        """The configuration for ``robot`` (a codegen.robot.RobotDescription) by the rule of controller.toml:
        every weight and gain keeps its meaning in the robot's own units of mass m, leg length l (thigh + calf)
        and gravity g, so that the same file serves a 2.5 kg and a 50 kg robot. For the reference robot the
        factors are exactly 1."""
        mu, lam = self.size_ratios(robot)
        if abs(mu - 1.0) < 1e-9 and abs(lam - 1.0) < 1e-9:  # the reference robot itself: no rounding
            return self
        body = body_weight_factors(lam)
        w, wt = self.w.copy(), self.w_terminal.copy()
        w[W.body.slice] *= body
        w[W.foothold.slice] *= lam ** -2
        w[W.grf.slice] *= mu ** -2
        w[W.joint_velocity.slice] *= lam
        wt[WT.body.slice] *= body
        wt[WT.foothold.slice] *= lam ** -2
        stiffness, damping = mu * lam, mu * lam ** 1.5  # torque per rad ~ m g l; per rad/s ~ m g l sqrt(l/g)
        return replace(self, w=w, w_terminal=wt, barrier_delta=self.barrier_delta * mu,
                       swing_height=self.swing_height * lam, kp_joint=self.kp_joint * stiffness,
                       kd_joint=self.kd_joint * damping, kp_stance_joint=self.kp_stance_joint * stiffness,
                       kd_stance_joint=self.kd_stance_joint * damping, kp_landing=self.kp_landing * stiffness,
                       kd_landing=self.kd_landing * damping)

    @property
    def torque_fraction(self) -> float:
        """The share of each joint's torque limit the OCP's stance torque rows allow (mpc.torque_fraction)."""
        return float(self.w[W.torque_fraction.offset])

    def size_ratios(self, robot) -> tuple[float, float]:
        """(mu, lam): the robot's mass and mean leg length (thigh + calf) over the reference robot's."""
        legs = float(np.mean([leg.thigh_length + leg.calf_length for leg in robot.legs]))
        return robot.mass / self.reference_mass, legs / self.reference_leg_length

    def mpc_settings(self) -> dict:
        """Keyword settings for :class:`hkd.solver.MPC`."""
        return dict(N=self.N, dt=self.dt, replan_iterations=self.replan_iterations, barrier_eps=self.barrier_eps,
                    barrier_delta=self.barrier_delta)


def body_weight_factors(lam: float) -> np.ndarray:
    """(12,) the factors of weights on [theta, p, omega, v] for leg-length ratio lam: weight ~ 1 / unit^2 with
    angles in rad, positions in l, body rates in sqrt(g / l), velocities in sqrt(g l)."""
    return np.concatenate([np.ones(3), np.full(3, lam ** -2), np.full(3, lam), np.full(3, 1 / lam)])


def read_toml(path: Path) -> dict:
    """A configuration file's tables; ConfigError names the file."""
    try:
        return tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise ConfigError(f"{path}: {e}") from None


def load_config(path: str | Path = CONFIG_FILE) -> ControllerConfig:
    path = Path(path)
    data = read_toml(path)

    def get(section: str, key: str, n: int | None = None, positive: bool = False):
        try:
            v = data[section][key]
        except KeyError:
            raise ConfigError(f"{path}: missing field {section}.{key}") from None
        arr = np.atleast_1d(np.asarray(v, dtype=float)) if not isinstance(v, bool) else None
        if arr is None or not np.all(np.isfinite(arr)) or (n is not None and arr.size != n):
            raise ConfigError(f"{path}: {section}.{key}: expected {n or 1} finite number(s), got {v!r}")
        if positive and np.any(arr <= 0):
            raise ConfigError(f"{path}: {section}.{key}: must be > 0, got {v!r}")
        if np.any(arr < 0):
            raise ConfigError(f"{path}: {section}.{key}: must be >= 0, got {v!r}")
        return arr if n is not None and n > 1 else float(arr[0])

    m = "mpc"
    w, wt = np.zeros(W.size), np.zeros(WT.size)  # placed by the generated layout (codegen/layout.py)
    for seg, key in ((W.body, "Q_body"), (W.joint, "Q_joint"), (W.foothold, "Q_foothold"), (W.grf, "R_grf"),
                     (W.joint_velocity, "R_joint"), (W.inactive, "w_inactive"), (W.limb_barrier, "limb_barrier"),
                     (W.torque_fraction, "torque_fraction"), (W.reach_fraction, "reach_fraction")):
        w[seg.slice] = get(m, key, seg.size)
    for seg, key in ((WT.body, "QT_body"), (WT.joint, "QT_joint"), (WT.foothold, "QT_foothold")):
        wt[seg.slice] = get(m, key, seg.size)
    # the terminal node's reach barrier: the running one's weight and fraction
    wt[WT.limb_barrier.offset], wt[WT.reach_fraction.offset] = w[W.limb_barrier.offset], w[W.reach_fraction.offset]
    N = get(m, "N", positive=True)
    iters = get(m, "replan_iterations", positive=True)
    if N != math.floor(N) or iters != math.floor(iters):
        raise ConfigError(f"{path}: mpc.N and mpc.replan_iterations must be integers")
    use_gain = data.get("legs", {}).get("use_ddp_gain", True)
    if not isinstance(use_gain, bool):
        raise ConfigError(f"{path}: legs.use_ddp_gain must be true or false, got {use_gain!r}")
    whole_body_com = data.get(m, {}).get("whole_body_com", True)  # HKD_DEFAULT_WHOLE_BODY_COM
    if not isinstance(whole_body_com, bool):
        raise ConfigError(f"{path}: mpc.whole_body_com must be true or false, got {whole_body_com!r}")
    return ControllerConfig(
        N=int(N), dt=get(m, "dt", positive=True), replan_iterations=int(iters),
        barrier_eps=get(m, "barrier_eps"), barrier_delta=get(m, "barrier_delta", positive=True), w=w, w_terminal=wt,
        swing_height=get("legs", "swing_height"), kp_joint=get("legs", "kp_joint", 3),
        kd_joint=get("legs", "kd_joint", 3), kp_stance_joint=get("legs", "kp_stance_joint", 3),
        kd_stance_joint=get("legs", "kd_stance_joint", 3), kp_landing=get("legs", "kp_landing", 3),
        kd_landing=get("legs", "kd_landing", 3), use_ddp_gain=use_gain, whole_body_com=whole_body_com,
        physics_dt=get("rates", "physics_dt", positive=True), leg_dt=get("rates", "leg_dt", positive=True),
        reference_mass=get("scaling", "reference_mass", positive=True),
        reference_leg_length=get("scaling", "reference_leg_length", positive=True))
