"""The controller configuration (``sim/controller.toml``): MPC weights and settings, leg-controller gains, rates.

One file for every robot (paper Sec. VI); errors name the file and the field."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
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
    w: np.ndarray  # (25,) running weights [Q_b, Q_J, Q_f, R_lambda, R_J, w_inactive]
    w_terminal: np.ndarray  # (18,) [Q_b, Q_J, Q_f]
    swing_height: float
    kp_joint: np.ndarray  # (3,)
    kd_joint: np.ndarray
    kp_stance_joint: np.ndarray
    kd_stance_joint: np.ndarray
    kp_landing: np.ndarray
    kd_landing: np.ndarray
    use_ddp_gain: bool
    physics_dt: float
    leg_dt: float

    def mpc_settings(self) -> dict:
        """Keyword settings for :class:`hkd.solver.MPC`."""
        return dict(N=self.N, dt=self.dt, replan_iterations=self.replan_iterations, barrier_eps=self.barrier_eps,
                    barrier_delta=self.barrier_delta)


def load_config(path: str | Path = CONFIG_FILE) -> ControllerConfig:
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise ConfigError(f"{path}: {e}") from None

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
                     (W.joint_velocity, "R_joint"), (W.inactive, "w_inactive")):
        w[seg.slice] = get(m, key, seg.size)
    for seg, key in ((WT.body, "QT_body"), (WT.joint, "QT_joint"), (WT.foothold, "QT_foothold")):
        wt[seg.slice] = get(m, key, seg.size)
    N = get(m, "N", positive=True)
    iters = get(m, "replan_iterations", positive=True)
    if N != math.floor(N) or iters != math.floor(iters):
        raise ConfigError(f"{path}: mpc.N and mpc.replan_iterations must be integers")
    use_gain = data.get("legs", {}).get("use_ddp_gain", True)
    if not isinstance(use_gain, bool):
        raise ConfigError(f"{path}: legs.use_ddp_gain must be true or false, got {use_gain!r}")
    return ControllerConfig(
        N=int(N), dt=get(m, "dt", positive=True), replan_iterations=int(iters),
        barrier_eps=get(m, "barrier_eps"), barrier_delta=get(m, "barrier_delta", positive=True), w=w, w_terminal=wt,
        swing_height=get("legs", "swing_height"), kp_joint=get("legs", "kp_joint", 3),
        kd_joint=get("legs", "kd_joint", 3), kp_stance_joint=get("legs", "kp_stance_joint", 3),
        kd_stance_joint=get("legs", "kd_stance_joint", 3), kp_landing=get("legs", "kp_landing", 3),
        kd_landing=get("legs", "kd_landing", 3), use_ddp_gain=use_gain,
        physics_dt=get("rates", "physics_dt", positive=True), leg_dt=get("rates", "leg_dt", positive=True))
