/* hkd_touchdown.c: touchdown events (sim/touchdown.py): the motion time re-timed by the measured free fall in a
 * flight, by early and late touchdowns and by an early take-off; contact from the feet's normal forces. */
#include "hkd_controller_internal.h"

hkd_status hkd_controller_sensed_contact(const hkd_model* model, const double* normal_force, int* touching) {
  if (!model || !normal_force || !touching) return HKD_ERR_NULL_ARGUMENT;
  if (!hkd_all_finite(normal_force, HKD_NLEG)) return HKD_ERR_NONFINITE_INPUT;
  const double threshold = HKD_CONTACT_FORCE_FRACTION * model->mass * HKD_GRAVITY / HKD_NLEG;
  for (int j = 0; j < HKD_NLEG; ++j) touching[j] = normal_force[j] > threshold;
  return HKD_SUCCESS;
}

/* Time until a ballistic CoM at height z rising at vz comes down to z_land (0 if it cannot be above it). */
static double remaining_flight_time(double z, double vz, double z_land) {
  const double disc = vz * vz + 2.0 * HKD_GRAVITY * (z - z_land);
  if (!(disc > 0.0)) return 0.0;
  const double left = (vz + sqrt(disc)) / HKD_GRAVITY;
  return left > 0.0 ? left : 0.0;
}

static int is_flight(const hkd_controller* c, int i) { return c->segments[i].kind == HKD_SEGMENT_FLIGHT; }

/* Segment i is the push of a flight, its feet have borne load (a bounce off a landing is not a take-off), the
 * schedule has them in stance, and now none senses contact while the CoM rises, in the last HKD_MAX_EARLY_TAKEOFF. */
static int early_takeoff(const hkd_controller* c, int i, double nominal, const double* body, int any_contact) {
  if (i + 1 >= c->n_segments || !is_flight(c, i + 1) || c->clock_loaded_segment != i + 1) return 0;
  if (c->starts[i] + c->segments[i].duration - nominal > HKD_MAX_EARLY_TAKEOFF) return 0;
  if (any_contact || !(body[HKD_X_VELOCITY + 2] > 0.0)) return 0;
  int scheduled[HKD_NLEG] = {0, 0, 0, 0};
  (void)hkd_controller_contact(c->model, c, nominal, scheduled); /* its inputs are checked (the clock's caller) */
  return scheduled[0] || scheduled[1] || scheduled[2] || scheduled[3];
}

hkd_status hkd_controller_clock_update(const hkd_model* model, hkd_controller* controller, double dt,
                                       const double* body, const int* touching, double* motion_time, int* event,
                                       double* shift) {
  if (!model || !controller || !body || !touching || !motion_time || !event || !shift) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  if (!isfinite(dt) || !hkd_all_finite(body, HKD_NB)) return HKD_ERR_NONFINITE_INPUT;
  if (!(dt > 0.0) || dt > HKD_MAX_DT) return HKD_ERR_INVALID_SETTINGS;
  if (!hkd_all_flags(touching, HKD_NLEG)) return HKD_ERR_BAD_SCHEDULE;
  hkd_controller* c = controller;
  const double nominal = c->clock_time + dt;
  const int i = hkd_controller_segment_index(c, nominal);
  const double start = c->starts[i];
  const int any_contact = touching[0] || touching[1] || touching[2] || touching[3];
  const int falling = body[HKD_X_VELOCITY + 2] < 0.0;
  double t = nominal;
  *event = HKD_EVENT_NONE;
  if (is_flight(c, i)) {
    const double end = start + c->segments[i].duration;
    if (any_contact && falling && end - nominal <= HKD_MAX_EARLY) {
      t = end + 1e-6;
      *event = HKD_EVENT_EARLY_TOUCHDOWN;
    } else if (!any_contact && nominal - start > dt) {
      const double z_land = c->config.ground + hkd_standing_com_height(model) + c->segments[i].touchdown_offset;
      const double left = remaining_flight_time(body[HKD_X_POSITION + 2], body[HKD_X_VELOCITY + 2], z_land);
      const double target = end - hkd_clip(left, end - nominal - HKD_MAX_RETIME, end - nominal + HKD_MAX_RETIME);
      t = target < end - 1e-6 ? target : end - 1e-6;
      if (t < c->clock_time) t = c->clock_time; /* never backwards; the end waits for a contact */
    }
  } else if (early_takeoff(c, i, nominal, body, any_contact)) {
    /* the flight starts now: the push's stance torques would go on into legs in the air */
    t = start + c->segments[i].duration + 1e-6;
    *event = HKD_EVENT_EARLY_TAKEOFF;
  } else if (i > 0 && is_flight(c, i - 1) && nominal - start < 2 * dt + 1e-9) {
    if (!any_contact && falling && c->clock_waited < HKD_MAX_LATE) {
      t = nominal < start + 1e-6 ? nominal : start + 1e-6;
      if (c->clock_waited == 0.0) *event = HKD_EVENT_LATE_TOUCHDOWN;
      c->clock_waited += dt;
    }
  }
  if (i == 0 || !is_flight(c, i - 1)) c->clock_waited = 0.0;
  if (any_contact) c->clock_loaded_segment = i + 1;
  *shift = t - nominal;
  c->clock_time = *motion_time = t;
  return HKD_SUCCESS;
}
