"""Jumps as physics: the CoM reference of the push, the flight and the landing from ballistics.

A flight segment is resolved when the motion is composed (sim/gaits.py, ``ballistic_flight``): it takes off at its
push's height h_to (relative to the standing CoM height), touches down at the standing height and lasts T, so it
leaves the ground at vz0 = (g T^2 / 2 - h_to) / T and rises to apex = h_to + vz0^2 / 2 g, at vx = distance / T
(sim/ballistics.py). The reference generator then asks for:

- **push** (the segment before a flight): a dip from the height before it to the lowest height a landing may reach
  (or as deep as the time allows falling at no more than half of g, so the feet stay loaded; none after a deeper
  crouch), then a stroke of constant acceleration that reaches
  (h_to, vz0) one MPC step before the segment ends and holds vz0 for that step (:func:`_push`, :func:`_stroke`).
  Horizontally vx ramps from the speed before the push over the whole push.
- **flight**: the ballistic arc z = h_to + vz0 tau - g tau^2 / 2, vz = vz0 - g tau, at the take-off vx.
- **landing** (the segment after a flight): a constant deceleration from the touchdown (the flight's
  touchdown_offset, vz_td) to rest at the
  lowest height the landing may reach (LOWEST_FRACTION of the standing CoM height: the gentlest deceleration,
  v^2 / 2 d), then a smooth rise to the landing segment's height_offset, or as far towards it as the flight's
  landing_acceleration allows in the segment's time (a robot's, from what its legs hold at the lowest height:
  sim/jump_check.py); vx from the flight's speed to the landing segment's. A segment between two flights lands
  and pushes again (continuous jumping), with its low point as high as the time allows, and no lower than the
  landing's.

No reference is above what the legs reach: the apex is a consequence of the take-off, and the plan's own limits
(codegen/model.py, limb_barrier) decide how close to vz0 the push gets.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hkd.abi import GRAVITY

from .ballistics import takeoff_velocity, touchdown_velocity
from .gaits import Motion, Segment

Array = NDArray[np.float64]
MIN_STROKE = 0.02  # s: shortest push stroke or landing deceleration (a step of the height reference otherwise)
# a landing reference stays above this fraction of the standing CoM height (measured: 0.697-0.99 in the jump grid)
LOWEST_FRACTION = 0.78
# a push's dip falls with at most this fraction of g: the legs keep carrying half the weight, so every stance foot
# stays loaded (a dip of 4 g asked the plan for no force; the limp legs let the feet drift off the ground)
DIP_FALL_FRACTION = 0.5


def _smoothstep(tau: Array, duration: float) -> tuple[Array, Array]:
    """The rest-to-rest cubic from 0 to 1 over ``duration`` and its rate, at the times ``tau`` (held outside)."""
    r = np.clip(tau / duration, 0.0, 1.0)
    return r * r * (3 - 2 * r), 6 * r * (1 - r) / duration


def _brake(tau: Array, h: float, v: float, stop: float) -> tuple[Array, Array]:
    """(z, vz) of a constant deceleration from height h falling at v to rest after ``stop`` (held after)."""
    a, tc = v / stop, np.minimum(tau, stop)
    return h - v * tc + 0.5 * a * tc ** 2, -v + a * tc


def _stroke(tau: Array, duration: float, dz: float, v_end: float, hold: float) -> tuple[Array, Array]:
    """(z - z_end, vz) at the segment times ``tau`` of a constant-acceleration stroke from rest that rises dz and
    leaves the ground at v_end when the segment (of ``duration``) ends. The stroke reaches v_end ``hold`` before
    the end and keeps it (one MPC step: a plan's force acts over the step after its node, so a stroke that
    peaked at the last node was taken off one step short); before the stroke the height holds."""
    if v_end <= 0:
        return np.zeros_like(tau), np.zeros_like(tau)
    hold = min(hold, max(dz / v_end - 0.5 * MIN_STROKE, 0.0))
    stroke = float(np.clip(2.0 * (dz - v_end * hold) / v_end, MIN_STROKE, duration - hold))
    a = v_end / stroke
    to_end = np.maximum(duration - tau, 0.0)
    left = np.clip(to_end - hold, 0.0, stroke)  # time to the end of the stroke, within the stroke
    return -v_end * np.minimum(to_end, hold) - v_end * left + 0.5 * a * left ** 2, v_end - a * left


def _dip_depth(t_free: float, v0: float) -> float:
    """The deepest dip d whose smoothstep falls no faster than DIP_FALL_FRACTION g: its peak acceleration
    6 d / t_dip^2 <= a, with t_dip = t_free - 2 d / v0 the time the stroke from the low point leaves (t_free: the
    dip's time with no dip). The smaller root of a (t_free - 2 d / v0)^2 / 6 = d."""
    if t_free <= 0:
        return 0.0
    k, b = DIP_FALL_FRACTION * GRAVITY / 6.0, 2.0 / v0
    return 2.0 * k * t_free ** 2 / (2.0 * k * b * t_free + 1.0 + math.sqrt(4.0 * k * b * t_free + 1.0))


def _push(tau: Array, duration: float, h_start: float, h_to: float, v0: float, lowest: float, hold: float
          ) -> tuple[Array, Array]:
    """(z, vz) of a push from rest at h_start: a dip down to the low point, then the stroke of :func:`_stroke` up
    to h_to at v0. The low point is the deepest the landing may go (``lowest``) or the start, if that is already
    lower, and no deeper than the stroke has time for: the longest stroke is the gentlest (a = v0^2 / 2 d; a run's
    push from the standing height had 6 cm and asked 3.5 g). The dip itself falls at most DIP_FALL_FRACTION g
    (:func:`_dip_depth`)."""
    t_room = max(duration - hold - MIN_STROKE, MIN_STROKE)  # time for the stroke, leaving some for a dip
    h_low = max(min(h_start, lowest), h_to - 0.5 * v0 * t_room)  # 2 (h_to - h_low) / v0 <= t_room
    if v0 > 0 and h_low < h_start:
        h_low = h_start - min(h_start - h_low, _dip_depth(duration + hold - 2.0 * (h_to - h_start) / v0, v0))
    z_up, w_up = _stroke(tau, duration, h_to - h_low, v0, hold)
    t_stroke = duration - hold - 2.0 * (h_to - h_low - v0 * hold) / v0 if v0 > 0 else duration
    t_dip = max(t_stroke, 0.0)
    if h_low >= h_start or t_dip < MIN_STROKE:
        return h_to + z_up, w_up
    smooth, dsmooth = _smoothstep(tau, t_dip)
    dip = tau < t_dip
    return (np.where(dip, h_start + (h_low - h_start) * smooth, h_to + z_up),
            np.where(dip, (h_low - h_start) * dsmooth, w_up))


def _rebound(tau: Array, s: Segment, landed: Segment, next_flight: Segment, lowest: float, hold: float
             ) -> tuple[Array, Array, Array]:
    """A four-leg segment between two flights: a constant deceleration from the landing velocity down to a low
    point, a hold, then a constant-acceleration stroke back to s.height_offset at the next take-off velocity. The
    low point is the highest for which both fit in the segment (2 d_in / v_in + 2 d_out / v_out = duration), and
    never below ``lowest``."""
    v_in = -touchdown_velocity(landed.duration, landed.height_offset, landed.touchdown_offset)
    v_out = takeoff_velocity(next_flight.duration, s.height_offset, next_flight.touchdown_offset)
    h_in, h_out = landed.touchdown_offset, s.height_offset
    h_low = (h_in / v_in + h_out / v_out - 0.5 * s.duration) / (1.0 / v_in + 1.0 / v_out)
    h_low = min(max(h_low, lowest), h_in, h_out)
    t_down = max(2.0 * (h_in - h_low) / v_in, MIN_STROKE)
    down_z, down_w = _brake(tau, h_in, v_in, t_down)
    up_z, up_w = _stroke(tau, s.duration, h_out - h_low, v_out, hold)
    down = tau < t_down
    z = np.where(down, down_z, h_out + up_z)
    w = np.where(down, down_w, up_w)
    v = np.where(down, landed.vx, next_flight.vx)
    return z, w, v


def rise_height(height: float, rise_time: float, acceleration: float) -> float:
    """How far (m) a smoothstep of ``rise_time`` climbs towards ``height``: its largest acceleration, 6 h / T^2,
    within ``acceleration`` (0: no limit). A big robot's landing segment can be too short for the whole rise: B1's
    run_jump_run_low rose 8 cm in 20 ms, at 370 m/s^2."""
    if not acceleration > 0.0:
        return height
    return min(height, acceleration * rise_time * rise_time / 6.0)


def _landing(tau: Array, s: Segment, landed: Segment, lowest: float) -> tuple[Array, Array, Array]:
    """After a flight: a constant deceleration from the touchdown velocity to rest at ``lowest`` (the gentlest the
    absorbing depth allows), then a smooth rise to s.height_offset over the rest of the segment, or as far as the
    flight's landing_acceleration allows (:func:`rise_height`)."""
    v0 = -touchdown_velocity(landed.duration, landed.height_offset, landed.touchdown_offset)
    h_to = landed.touchdown_offset
    h_low = min(lowest, h_to, s.height_offset)
    stop = float(np.clip(2.0 * (h_to - h_low) / v0, MIN_STROKE, s.duration)) if v0 > 0 else MIN_STROKE
    down_z, down_w = _brake(tau, h_to, v0, stop)
    rise_time = max(s.duration - stop, MIN_STROKE)
    smooth, dsmooth = _smoothstep(tau - stop, rise_time)
    rise = rise_height(s.height_offset - h_low, rise_time, landed.landing_acceleration)
    down = tau < stop
    z = np.where(down, down_z, h_low + rise * smooth)
    w = np.where(down, down_w, rise * dsmooth)
    v = landed.vx + (s.vx - landed.vx) * (np.minimum(tau, stop) / stop)
    return z, w, v


def lowest_offset(standing_height: float) -> float:
    """The lowest height offset (m) a landing reference asks for: LOWEST_FRACTION of the standing CoM height."""
    return -(1.0 - LOWEST_FRACTION) * standing_height


def jump_profile(motion: Motion, t: Array, seg: NDArray[np.int_], dz: Array, vx: Array, lowest: float,
                 hold: float = 0.0) -> tuple[Array, Array, Array, NDArray[np.bool_]]:
    """The height offset, vertical velocity and forward velocity references at the times ``t`` (segment ``seg``):
    the commands (dz, vx) where no jump is, the ballistic profile of the module docstring around each flight;
    ``lowest`` is the landing's lowest height offset (:func:`lowest_offset`), ``hold`` the time a push keeps its
    take-off velocity before it ends (the MPC step). The fourth array marks the times
    that are part of a jump."""
    dz, vx, vz = dz.copy(), vx.copy(), np.zeros_like(dz)
    jumping = np.zeros(len(t), dtype=bool)
    segs = motion.segments
    for i in np.unique(seg):
        rows = seg == i
        s, tau = segs[i], t[rows] - motion.starts[i]
        after_flight = i > 0 and segs[i - 1].gait == "flight"
        before_flight = i + 1 < len(segs) and segs[i + 1].gait == "flight"
        if not (s.gait == "flight" or before_flight or after_flight):
            continue
        jumping[rows] = True
        if s.gait == "flight":
            v0 = takeoff_velocity(s.duration, s.height_offset, s.touchdown_offset)
            dz[rows] = s.height_offset + v0 * tau - 0.5 * GRAVITY * tau ** 2
            vz[rows] = v0 - GRAVITY * tau
        elif before_flight and after_flight:  # land and push again (continuous jumping)
            dz[rows], vz[rows], vx[rows] = _rebound(tau, s, segs[i - 1], segs[i + 1], lowest, hold)
        elif before_flight:
            f = segs[i + 1]
            start = segs[i - 1] if i > 0 else None
            h0, v_before = (start.height_offset, start.vx) if start else (s.height_offset, 0.0)
            v0 = takeoff_velocity(f.duration, s.height_offset, f.touchdown_offset)
            dz[rows], vz[rows] = _push(tau, s.duration, h0, s.height_offset, v0, lowest, hold)
            # forward speed over the whole push (the stroke alone asked for more than friction gives)
            vx[rows] = v_before + (f.vx - v_before) * np.clip(tau / max(s.duration - hold, MIN_STROKE), 0.0, 1.0)
        elif after_flight:
            dz[rows], vz[rows], vx[rows] = _landing(tau, s, segs[i - 1], lowest)
    return dz, vz, vx, jumping


def jump_accelerations(motion: Motion, t: Array, seg: NDArray[np.int_], dz: Array, vx: Array, lowest: float,
                       dt: float, at_t: tuple | None = None) -> tuple[Array, Array]:
    """(vertical, forward) accelerations of the profile over each MPC step [t, t + dt], zero outside the jumps:
    (v(t + dt) - v(t)) / dt, the force per mass the plan's explicit-Euler step needs to follow the velocity
    reference. (The acceleration at t alone missed the part of a stroke that starts inside a step: the plans took
    off ~0.1 m/s short.) ``at_t``: :func:`jump_profile` at t with the same arguments, if the caller has it."""
    _, vz0, vx0, jumping = at_t if at_t is not None else jump_profile(motion, t, seg, dz, vx, lowest, dt)
    _, vz1, vx1, _ = jump_profile(motion, t + dt, seg, dz, vx, lowest, dt)
    return np.where(jumping, (vz1 - vz0) / dt, 0.0), np.where(jumping, (vx1 - vx0) / dt, 0.0)
