/* hkd_jumps.c: jumps as physics (sim/jumps.py, sim/ballistics.py), one node at a time: the push, the ballistic
 * flight, the landing and the rebound between two flights. Heights are offsets from the standing CoM height. */
#include "hkd_controller_internal.h"

static double min2(double a, double b) { return a < b ? a : b; }
static double max2(double a, double b) { return a > b ? a : b; }

/* vz0 of a flight of `duration` from `takeoff` down to `touchdown` (offsets, m; sim/ballistics.py) */
double hkd_takeoff_velocity(double duration, double takeoff, double touchdown) {
  return (0.5 * HKD_GRAVITY * duration * duration + touchdown - takeoff) / duration;
}

/* vz at the touchdown of `flight` taking off from `takeoff` (negative) */
static double touchdown_velocity(const hkd_segment* flight, double takeoff) {
  return hkd_takeoff_velocity(flight->duration, takeoff, flight->touchdown_offset) - HKD_GRAVITY * flight->duration;
}

/* The rest-to-rest cubic from 0 to 1 over `duration` and its rate at tau (held outside). */
static void smoothstep(double tau, double duration, double* s, double* ds) {
  const double r = hkd_clip(tau / duration, 0.0, 1.0);
  *s = r * r * (3 - 2 * r);
  *ds = 6 * r * (1 - r) / duration;
}

/* A constant deceleration from height h falling at v to rest after `stop` (held after). */
static void brake(double tau, double h, double v, double stop, double* z, double* w) {
  const double a = v / stop, tc = min2(tau, stop);
  *z = h - v * tc + 0.5 * a * tc * tc;
  *w = -v + a * tc;
}

/* (z - z_end, vz) of a constant-acceleration stroke from rest that rises dz and leaves at v_end when the segment of
 * `duration` ends, reaching v_end `hold` before the end and keeping it (sim/jumps.py, _stroke). */
static void stroke(double tau, double duration, double dz, double v_end, double hold, double* z, double* w) {
  if (v_end <= 0) {
    *z = *w = 0.0;
    return;
  }
  hold = min2(hold, max2(dz / v_end - 0.5 * HKD_MIN_STROKE, 0.0));
  const double length = hkd_clip(2.0 * (dz - v_end * hold) / v_end, HKD_MIN_STROKE, duration - hold);
  const double a = v_end / length;
  const double to_end = max2(duration - tau, 0.0);
  const double left = hkd_clip(to_end - hold, 0.0, length);
  *z = -v_end * min2(to_end, hold) - v_end * left + 0.5 * a * left * left;
  *w = v_end - a * left;
}

/* The deepest dip whose smoothstep falls at most HKD_DIP_FALL_FRACTION g, t_free the dip's time with no dip: the
 * smaller root of a (t_free - 2 d / v0)^2 / 6 = d (sim/jumps.py, _dip_depth). */
static double dip_depth(double t_free, double v0) {
  if (!(t_free > 0.0)) return 0.0;
  const double k = HKD_DIP_FALL_FRACTION * HKD_GRAVITY / 6.0, b = 2.0 / v0;
  return 2.0 * k * t_free * t_free / (2.0 * k * b * t_free + 1.0 + sqrt(4.0 * k * b * t_free + 1.0));
}

/* A push from rest at h_start: a dip to the low point, then the stroke up to h_to at v0 (sim/jumps.py, _push). */
static void push(double tau, double duration, double h_start, double h_to, double v0, double lowest, double hold,
                 double* z, double* w) {
  const double t_room = max2(duration - hold - HKD_MIN_STROKE, HKD_MIN_STROKE);
  double h_low = max2(min2(h_start, lowest), h_to - 0.5 * v0 * t_room);
  if (v0 > 0.0 && h_low < h_start)
    h_low = h_start - min2(h_start - h_low, dip_depth(duration + hold - 2.0 * (h_to - h_start) / v0, v0));
  double z_up, w_up;
  stroke(tau, duration, h_to - h_low, v0, hold, &z_up, &w_up);
  const double t_stroke = v0 > 0 ? duration - hold - 2.0 * (h_to - h_low - v0 * hold) / v0 : duration;
  const double t_dip = max2(t_stroke, 0.0);
  if (h_low >= h_start || t_dip < HKD_MIN_STROKE || !(tau < t_dip)) {
    *z = h_to + z_up;
    *w = w_up;
    return;
  }
  double s, ds;
  smoothstep(tau, t_dip, &s, &ds);
  *z = h_start + (h_low - h_start) * s;
  *w = (h_low - h_start) * ds;
}

/* A four-leg segment between two flights: brake from the landing, then stroke to the next take-off; the low point
 * the highest for which both fit, never below `lowest` (sim/jumps.py, _rebound). */
static void rebound(double tau, const hkd_segment* s, const hkd_segment* landed, const hkd_segment* next_flight,
                    double lowest, double hold, double* z, double* w, double* v) {
  const double v_in = -touchdown_velocity(landed, landed->height_offset);
  const double v_out = hkd_takeoff_velocity(next_flight->duration, s->height_offset, next_flight->touchdown_offset);
  const double h_in = landed->touchdown_offset, h_out = s->height_offset;
  double h_low = (h_in / v_in + h_out / v_out - 0.5 * s->duration) / (1.0 / v_in + 1.0 / v_out);
  h_low = min2(min2(max2(h_low, lowest), h_in), h_out);
  const double t_down = max2(2.0 * (h_in - h_low) / v_in, HKD_MIN_STROKE);
  if (tau < t_down) {
    brake(tau, h_in, v_in, t_down, z, w);
    *v = landed->vx;
    return;
  }
  stroke(tau, s->duration, h_out - h_low, v_out, hold, z, w);
  *z += h_out;
  *v = next_flight->vx;
}

/* How far a smoothstep of `rise_time` climbs towards `height` with its largest acceleration, 6 h / T^2, within
 * `acceleration` (0: no limit). */
static double rise_height(double height, double rise_time, double acceleration) {
  if (!(acceleration > 0.0)) return height;
  const double most = acceleration * rise_time * rise_time / 6.0;
  return height > most ? most : height;
}

/* After a flight: brake from the touchdown velocity to rest at `lowest`, then a smooth rise to the segment's height,
 * or as far towards it as the flight's landing_acceleration allows in the time left (sim/jumps.py, _landing). */
static void landing(double tau, const hkd_segment* s, const hkd_segment* landed, double lowest, double* z, double* w,
                    double* v) {
  const double v0 = -touchdown_velocity(landed, landed->height_offset);
  const double h_to = landed->touchdown_offset;
  const double h_low = min2(min2(lowest, h_to), s->height_offset);
  const double stop = v0 > 0 ? hkd_clip(2.0 * (h_to - h_low) / v0, HKD_MIN_STROKE, s->duration) : HKD_MIN_STROKE;
  if (tau < stop) {
    brake(tau, h_to, v0, stop, z, w);
  } else {
    double sm, dsm;
    const double rise_time = max2(s->duration - stop, HKD_MIN_STROKE);
    smoothstep(tau - stop, rise_time, &sm, &dsm);
    const double rise = rise_height(s->height_offset - h_low, rise_time, landed->landing_acceleration);
    *z = h_low + rise * sm;
    *w = rise * dsm;
  }
  *v = landed->vx + (s->vx - landed->vx) * (min2(tau, stop) / stop);
}

int hkd_jump_profile(const hkd_controller* c, double t, int i, double lowest, double hold, double* dz, double* vz,
                     double* vx) {
  const hkd_segment* segs = c->segments;
  const hkd_segment* s = &segs[i];
  const double tau = t - c->starts[i];
  const int after_flight = i > 0 && segs[i - 1].kind == HKD_SEGMENT_FLIGHT;
  const int before_flight = i + 1 < c->n_segments && segs[i + 1].kind == HKD_SEGMENT_FLIGHT;
  *dz = s->height_offset;
  *vz = 0.0;
  *vx = s->vx;
  if (s->kind == HKD_SEGMENT_FLIGHT) {
    const double v0 = hkd_takeoff_velocity(s->duration, s->height_offset, s->touchdown_offset);
    *dz = s->height_offset + v0 * tau - 0.5 * HKD_GRAVITY * tau * tau;
    *vz = v0 - HKD_GRAVITY * tau;
  } else if (before_flight && after_flight) { /* land and push again (continuous jumping) */
    rebound(tau, s, &segs[i - 1], &segs[i + 1], lowest, hold, dz, vz, vx);
  } else if (before_flight) {
    const hkd_segment* f = &segs[i + 1];
    const double h0 = i > 0 ? segs[i - 1].height_offset : s->height_offset;
    const double v_before = i > 0 ? segs[i - 1].vx : 0.0;
    push(tau, s->duration, h0, s->height_offset, hkd_takeoff_velocity(f->duration, s->height_offset,
         f->touchdown_offset), lowest, hold, dz, vz);
    /* forward speed over the whole push (the stroke alone asked for more than friction gives) */
    *vx = v_before + (f->vx - v_before) * hkd_clip(tau / max2(s->duration - hold, HKD_MIN_STROKE), 0.0, 1.0);
  } else if (after_flight) {
    landing(tau, s, &segs[i - 1], lowest, dz, vz, vx);
  } else {
    return 0;
  }
  return 1;
}
