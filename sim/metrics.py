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


def flights(r: Run, min_duration: float = 0.05) -> list[dict]:
    """Every interval with all four feet off the ground (MuJoCo contacts) for at least ``min_duration``: take-off
    and landing time, flight time, CoM displacement over the flight, peak CoM height, and the landing impact (peak
    total normal GRF within 0.1 s of touchdown)."""
    air = r.contact_actual.sum(axis=1) == 0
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
            out.append({"takeoff_t": float(r.t[k]), "landing_t": float(r.t[e]), "flight_time": (e - k) * dt,
                        "distance": float(np.linalg.norm(r.x[e, 3:5] - r.x[k, 3:5])),
                        "peak_height": float(r.x[k:e, 5].max()),
                        "landing_impact_N": float(r.grf[after].sum(axis=1).max())})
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
    }
