"""What a closed-loop run recorded (:class:`Run`) and the metrics computed from it (the keys are an interface:
``metrics.json``, the suite, the tests)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from .gaits import Motion


@dataclass
class Run:
    robot: str
    motion: str
    t: np.ndarray  # (T,) leg-controller ticks
    x: np.ndarray  # (T, 12) measured body state
    ref: np.ndarray  # (T, 12) body reference of the active horizon's first node
    contact_plan: np.ndarray  # (T, 4) scheduled contact
    contact_actual: np.ndarray  # (T, 4) MuJoCo foot contact
    grf: np.ndarray  # (T, 4) normal contact force per foot, N
    tau: np.ndarray  # (T, 12)
    solve_t: np.ndarray  # (M,) replan times
    solve_ms: np.ndarray  # (M,)
    status: list  # (M,) status names
    iterations: np.ndarray
    solve_cost: np.ndarray  # (M,) plan cost J of each replan
    solve_violation: np.ndarray  # (M,) max touchdown violation of each replan, m
    fell_at: float | None
    body_contact: bool
    slip: float
    wall_time: float
    leg_scuff_ticks: int  # leg-controller ticks with a leg link other than a foot touching the floor
    metrics: dict = field(default_factory=dict)
    fall_reason: str | None = None  # trunk contact, attitude, height, solver
    link_contact_s: dict = field(default_factory=dict)  # link name -> seconds on the ground (links other than feet)
    push: object = None  # the sim.closed_loop.Push of the run, if any
    standing_com_height: float = 0.0  # m, the robot's (for the minimum-height metric)
    com: np.ndarray | None = None  # (T, 3) the whole robot's centre of mass (MuJoCo), legs included


LANDING_FORCE_WINDOW = 0.01  # s: the landing force is the peak of its 10 ms average (the first millisecond's
# collision of the foot's own mass is not a force the legs hold)


def _moving_average(f: np.ndarray, window: float, dt: float) -> float:
    """The largest mean of ``f`` over ``window`` s (the whole of f if shorter)."""
    n = max(1, min(len(f), int(round(window / dt)))) if dt > 0 else 1
    return float(np.convolve(f, np.ones(n) / n, mode="valid").max()) if len(f) else 0.0


def flights(r: Run, min_duration: float = 0.05) -> list[dict]:
    """Every interval with all four feet off the ground (MuJoCo contacts) for at least ``min_duration``: take-off
    and landing time, flight time, the body point's (the HKD model's CoM: the standing CoM fixed to the trunk)
    displacement over the flight and its peak height, the same of the whole robot's CoM (``com_``: A1's legs are
    56 % of its mass, and in the air they move it by centimetres against the trunk), and the landing impact (peak
    total normal GRF within 0.1 s of touchdown; ``landing_force_N`` its peak 10 ms average), and the lowest CoM
    height within 0.5 s of touchdown."""
    air = r.contact_actual.sum(axis=1) == 0
    com = r.com if r.com is not None else r.x[:, 3:6]
    out, k, n = [], 0, len(r.t)
    dt = float(r.t[1] - r.t[0]) if n > 1 else 0.0
    while k < n:
        if not air[k]:
            k += 1
            continue
        e = k
        while e < n and air[e]:
            e += 1
        if (e - k) * dt >= min_duration and e < n:
            after = slice(e, min(n, e + int(round(0.1 / dt)) + 1))
            landing = slice(e, min(n, e + int(round(0.5 / dt)) + 1))
            out.append({"takeoff_t": float(r.t[k]), "landing_t": float(r.t[e]), "flight_time": (e - k) * dt,
                        "distance": float(np.linalg.norm(r.x[e, 3:5] - r.x[k, 3:5])),
                        "peak_height": float(r.x[k:e, 5].max()),
                        "com_distance": float(np.linalg.norm(com[e, 0:2] - com[k, 0:2])),
                        "com_peak_height": float(com[k:e, 2].max()),
                        "landing_impact_N": float(r.grf[after].sum(axis=1).max()),
                        "landing_force_N": float(_moving_average(r.grf[after].sum(axis=1), LANDING_FORCE_WINDOW, dt)),
                        "landing_min_height": float(r.x[landing, 5].min())})
        k = e
    return out


def metrics(r: Run, motion: Motion) -> dict:
    """The metrics of one run (the keys of metrics.json)."""
    t = r.t
    if len(t) == 0:
        return {}
    heading = r.x[:, 2]
    v_fwd = np.cos(heading) * r.x[:, 9] + np.sin(heading) * r.x[:, 10]
    v_cmd = np.array([motion.segment(tt).vx for tt in t])
    h_ref = r.ref[:, 5]
    counts = dict(Counter(r.status))
    fell = r.fell_at is not None
    stance_grf = r.grf[r.contact_actual.astype(bool)]
    sim_time = float(t[-1] + (t[1] - t[0] if len(t) > 1 else 0.0))
    return {
        "robot": r.robot,
        "motion": r.motion,
        "fell": bool(fell),
        "fell_at": r.fell_at,
        "body_contact": bool(r.body_contact),
        "leg_scuff_s": r.leg_scuff_ticks * float(t[1] - t[0]) if len(t) > 1 else 0.0,
        "vel_rms_error": float(np.sqrt(np.mean((v_fwd - v_cmd) ** 2))),
        "height_rms_error": float(np.sqrt(np.mean((r.x[:, 5] - h_ref) ** 2))),
        "solve_ms": {"mean": float(np.mean(r.solve_ms)), "std": float(np.std(r.solve_ms)),
                     "max": float(np.max(r.solve_ms)), "min": float(np.min(r.solve_ms))},
        "status_counts": counts,
        "realtime_factor": sim_time / r.wall_time if r.wall_time > 0 else None,
        "slip_m": float(r.slip),
        "grf_min": float(stance_grf.min()) if stance_grf.size else 0.0,
        "grf_max": float(r.grf.max()),
        "peak_height": float(r.x[:, 5].max()),
        "distance": float(np.linalg.norm(r.x[-1, 3:5] - r.x[0, 3:5])),
        "sim_time": sim_time,
        "flights": flights(r),
        "mean_forward_velocity": float(np.mean(v_fwd[len(v_fwd) // 2:])),
        **extended(r, motion, v_fwd - v_cmd),
    }


RECOVERY_BAND = (0.15, 0.15)  # m/s planar velocity error, rad roll and pitch: "recovered" inside both ...
RECOVERY_HOLD = 0.3  # s ... for this long


def commanded(motion: Motion, t: np.ndarray, yaw0: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(world planar velocity (T, 2), yaw rate (T,), planar position (T, 2) from the start) the motion commands,
    its yaw integrated from ``yaw0``."""
    seg = [motion.segment(tt) for tt in t]
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    wz = np.array([s.yaw_rate for s in seg])
    yaw = yaw0 + dt * np.concatenate([[0.0], np.cumsum(wz[:-1])])
    body_v = np.array([[s.vx, s.vy] for s in seg])
    c, s_ = np.cos(yaw), np.sin(yaw)
    v = np.stack([c * body_v[:, 0] - s_ * body_v[:, 1], s_ * body_v[:, 0] + c * body_v[:, 1]], axis=1)
    p = dt * np.concatenate([[[0.0, 0.0]], np.cumsum(v[:-1], axis=0)])
    return v, wz, p


def extended(r: Run, motion: Motion, forward_error: np.ndarray) -> dict:
    """The metrics that say what happened: fall reason, velocity error as a vector, lateral drift, extremes,
    recovery after a push, per-link contacts, per-gait summaries."""
    t, x = r.t, r.x
    v_cmd, wz_cmd, p_cmd = commanded(motion, t, float(x[0, 2]))
    heading = x[:, 2]
    lateral = -np.sin(heading) * (x[:, 9] - v_cmd[:, 0]) + np.cos(heading) * (x[:, 10] - v_cmd[:, 1])
    offset = x[-1, 3:5] - x[0, 3:5] - p_cmd[-1]
    h = float(heading[-1])
    return {
        "fall_reason": r.fall_reason,
        "lateral_vel_rms_error": float(np.sqrt(np.mean(lateral ** 2))),
        "yaw_rate_rms_error": float(np.sqrt(np.mean((x[:, 8] - wz_cmd) ** 2))),
        "lateral_drift": float(-np.sin(h) * offset[0] + np.cos(h) * offset[1]),
        "min_height": float(x[:, 5].min()),
        "min_height_fraction": float(x[:, 5].min() / r.standing_com_height) if r.standing_com_height else None,
        "max_roll": float(np.abs(x[:, 0]).max()),
        "max_pitch": float(np.abs(x[:, 1]).max()),
        "recovery_s": recovery_time(r, v_cmd),
        "link_contact_s": dict(r.link_contact_s),
        "gaits": gait_summaries(r, motion, forward_error),
    }


def recovery_time(r: Run, v_cmd: np.ndarray) -> float | None:
    """Seconds from the end of the push until the planar velocity error and roll and pitch stay inside
    RECOVERY_BAND for RECOVERY_HOLD; None without a push or if never (or fallen)."""
    if r.push is None or r.fell_at is not None:
        return None
    end = r.push.t + r.push.duration
    err = np.linalg.norm(r.x[:, 9:11] - v_cmd, axis=1)
    inside = (err < RECOVERY_BAND[0]) & (np.abs(r.x[:, 0]) < RECOVERY_BAND[1]) & (np.abs(r.x[:, 1]) < RECOVERY_BAND[1])
    dt = float(r.t[1] - r.t[0])
    hold = int(round(RECOVERY_HOLD / dt))
    after = np.nonzero(r.t >= end)[0]
    for k in after:
        if k + hold <= len(inside) and inside[k:k + hold].all():
            return float(r.t[k] - end)
    return None


def gait_summaries(r: Run, motion: Motion, forward_error: np.ndarray) -> dict:
    """Per gait of the motion: seconds run in it and its forward-velocity RMS error."""
    names = np.array([motion.segment(tt).gait for tt in r.t])
    out = {}
    for g in dict.fromkeys(names):
        sel = names == g
        out[str(g)] = {"seconds": float(sel.sum() * (r.t[1] - r.t[0])) if len(r.t) > 1 else 0.0,
                       "vel_rms_error": float(np.sqrt(np.mean(forward_error[sel] ** 2)))}
    return out
