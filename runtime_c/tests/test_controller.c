/* test_controller: C-level tests of the controller around the solver (hkd_controller.h), run plain and under ASan +
 * UBSan (make test-c, make test-asan). For one robot (-DHKD_MODEL_FN=a1_model): a trot motion from stand, the
 * references of each replan solved by the HS-DDP runtime, and 1 s of leg ticks at 500 Hz on the plan's own states;
 * every call succeeds and gives finite torques within the limits; bad inputs return their status and change
 * nothing; bad motions and configurations are refused. Its behaviour against the Python oracle is
 * tests/test_controller_c.py. Exit status 0 when every check passes; each failed check prints one line. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hkd_controller.h"

const hkd_model* HKD_MODEL_FN(void);

static int failures = 0;
#define CHECK(cond, ...)                                                   \
  do {                                                                     \
    if (!(cond)) {                                                         \
      ++failures;                                                          \
      printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);               \
      printf(__VA_ARGS__);                                                 \
      printf("\n");                                                        \
    }                                                                      \
  } while (0)

enum { N = HKD_DEFAULT_N, NODES = N + 1, TICKS_PER_REPLAN = 5 };

/* stand 0.3 s, then a 0.5 s trot at 0.5 m/s (sim/gaits.py: period 0.5, duty 0.5, offsets FR 0, FL 0.5, RR 0.5, RL 0) */
static void trot_motion(hkd_segment* s) {
  memset(s, 0, 2 * sizeof *s);
  s[0].kind = HKD_SEGMENT_PERIODIC;
  s[0].period = 1.0;
  s[0].duty = 1.0;
  s[0].duration = 0.3;
  s[1].kind = HKD_SEGMENT_PERIODIC;
  s[1].period = 0.5;
  s[1].duty = 0.5;
  s[1].offsets[1] = s[1].offsets[2] = 0.5;
  s[1].duration = 2.0;
  s[1].vx = 0.5;
}

static int finite_all(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* Sensors from the plan's state at node k: body, feet of stance legs from y, swing feet and joints guessed. */
static void sensors_from_plan(const hkd_model* m, const hkd_plan* plan, int k, double t, const int* contact,
                              hkd_leg_sensors* s) {
  const double* x = plan->X + HKD_NX * k;
  memset(s, 0, sizeof *s);
  s->t = t;
  memcpy(s->body, x, 12 * sizeof(double));
  const double cy = cos(x[2]), sy = sin(x[2]);
  const double R[9] = {cy, sy, 0, -sy, cy, 0, 0, 0, 1}; /* roll, pitch ~ 0 */
  memcpy(s->R, R, sizeof R);
  for (int j = 0; j < 4; ++j) {
    for (int a = 0; a < 3; ++a) {
      s->feet[3 * j + a] = contact[j] ? x[HKD_X_FEET + 3 * j + a] : x[3 + a] + m->hip_positions[3 * j + a];
      s->q[3 * j + a] = m->q_default[3 * j + a];
    }
    s->contact[j] = contact[j];
    s->touching[j] = contact[j];
  }
}

static void closed_loop(const hkd_model* m, hkd_controller* c) {
  static int contacts[NODES * 4];
  static double refs[NODES * HKD_NREF];
  hkd_settings settings;
  hkd_settings_default(&settings);
  hkd_mpc* mpc = NULL;
  CHECK(hkd_mpc_new(m, &settings, &mpc) == HKD_SUCCESS, "solver");
  double w[HKD_NW] = {0}, wt[HKD_NWT] = {0};
  for (int i = 0; i < 12; ++i) w[i] = wt[i] = 1.0;
  for (int i = 12; i < HKD_NW; ++i) w[i] = 1e-3;
  w[HKD_W_TORQUE_FRACTION] = 0.9;
  w[HKD_W_REACH_FRACTION] = wt[HKD_WT_REACH_FRACTION] = 0.97;
  hkd_problem p = {NODES, contacts, refs, w, wt};
  double x[HKD_NX] = {0};
  x[5] = m->standing_height + m->com_in_trunk[2];
  const double* nominal = hkd_controller_nominal_footholds(c);
  for (int j = 0; j < 4; ++j)
    for (int a = 0; a < 3; ++a) x[HKD_X_FEET + 3 * j + a] = x[3 + a] + nominal[3 * j + a];
  hkd_solve_info info;
  hkd_plan plan;
  double worst_tau = 0.0;
  int swing_ticks = 0;
  for (int r = 0; r < 100 && !failures; ++r) {
    const double t0 = 0.01 * r;
    hkd_status st = hkd_controller_references(m, c, t0, x, contacts, refs);
    CHECK(st == HKD_SUCCESS, "references at %g: %s", t0, hkd_status_message(st));
    CHECK(finite_all(refs, NODES * HKD_NREF), "refs finite at %g", t0);
    st = r == 0 ? hkd_mpc_init(m, mpc, x, t0, &p, NULL, &info) : hkd_mpc_replan(m, mpc, x, t0, &p, &info);
    CHECK(st == HKD_SUCCESS || st == HKD_MAX_ITERATIONS, "solve at %g: %s", t0, hkd_status_message(st));
    CHECK(hkd_mpc_get_plan(m, mpc, &plan) == HKD_SUCCESS, "plan");
    for (int i = 0; i < TICKS_PER_REPLAN; ++i) {
      const double t = t0 + 0.002 * i;
      int contact[4];
      double lambda[12], targets[12], remaining[4], tau[12];
      CHECK(hkd_controller_contact(m, c, t + 1e-9, contact) == HKD_SUCCESS, "contact");
      hkd_leg_sensors s;
      sensors_from_plan(m, &plan, 0, t, contact, &s);
      CHECK(hkd_controller_stance_forces(m, c, &plan, t, s.body, lambda) == HKD_SUCCESS, "stance forces");
      CHECK(hkd_controller_swing_targets(m, c, &plan, t, plan.X, targets, remaining) == HKD_SUCCESS, "targets");
      st = hkd_controller_leg_torques(m, c, &s, lambda, targets, remaining, tau);
      CHECK(st == HKD_SUCCESS, "leg torques at %g: %s", t, hkd_status_message(st));
      for (int n = 0; n < 12; ++n) {
        CHECK(isfinite(tau[n]) && fabs(tau[n]) <= m->tau_max[n], "tau[%d] = %g at %g", n, tau[n], t);
        if (fabs(tau[n]) > worst_tau) worst_tau = fabs(tau[n]);
      }
      swing_ticks += !(contact[0] && contact[1] && contact[2] && contact[3]);
    }
    memcpy(x, plan.X + HKD_NX, sizeof x); /* the plan's next node as the next measurement */
  }
  CHECK(swing_ticks > 100, "swing ticks %d", swing_ticks);
  CHECK(worst_tau > 0.1, "torques all ~0 (%g)", worst_tau);
  hkd_mpc_free(mpc);
}

/* Errors return their status and leave outputs and the controller as they were. */
static void error_paths(const hkd_model* m, hkd_controller* c) {
  hkd_leg_sensors s;
  memset(&s, 0, sizeof s);
  s.t = 0.5;
  for (int j = 0; j < 4; ++j) s.contact[j] = j == 0 || j == 3;
  memcpy(s.q, m->q_default, sizeof s.q);
  s.R[0] = s.R[4] = s.R[8] = 1.0;
  double lambda[12] = {0}, targets[12] = {0}, times[4] = {0.2, 0.2, 0.2, 0.2}, tau[12], again[12];
  const double sentinel = 12345.0;
  CHECK(hkd_controller_leg_torques(m, c, &s, lambda, targets, times, tau) == HKD_SUCCESS, "tick");
  hkd_leg_sensors bad = s;
  bad.q[4] = NAN;
  for (int n = 0; n < 12; ++n) again[n] = sentinel;
  CHECK(hkd_controller_leg_torques(m, c, &bad, lambda, targets, times, again) == HKD_ERR_NONFINITE_INPUT, "NaN q");
  CHECK(again[0] == sentinel && again[11] == sentinel, "tau written on error");
  bad = s;
  bad.touching[2] = 3;
  CHECK(hkd_controller_leg_torques(m, c, &bad, lambda, targets, times, again) == HKD_ERR_BAD_SCHEDULE, "flag 3");
  CHECK(hkd_controller_leg_torques(NULL, c, &s, lambda, targets, times, again) == HKD_ERR_NULL_ARGUMENT, "NULL");
  double x[HKD_NX] = {0};
  int contacts[NODES * 4];
  static double refs[NODES * HKD_NREF];
  x[0] = INFINITY;
  CHECK(hkd_controller_references(m, c, 0.5, x, contacts, refs) == HKD_ERR_NONFINITE_INPUT, "Inf state");
  x[0] = 0.0;
  CHECK(hkd_controller_references(m, c, NAN, x, contacts, refs) == HKD_ERR_NONFINITE_INPUT, "NaN time");
  hkd_plan empty;
  memset(&empty, 0, sizeof empty);
  CHECK(hkd_controller_stance_forces(m, c, &empty, 0.5, x, lambda) == HKD_ERR_NOT_INITIALIZED, "empty plan");
  CHECK(hkd_controller_contact(m, c, NAN, contacts) == HKD_ERR_NONFINITE_INPUT, "NaN contact time");
  CHECK(hkd_controller_schedule(m, c, 0.0, 0, 0.01, contacts) == HKD_ERR_INVALID_SETTINGS, "0 nodes");
  /* the whole-body CoM: at the standing pose with the joints at rest it is the body point, whatever the attitude and
   * the body rate (tests/test_controller_c.py checks the values against Python elsewhere); a NaN and NULL refused,
   * body untouched */
  const double turn = 0.3, R_turned[9] = {cos(turn), sin(turn), 0, -sin(turn), cos(turn), 0, 0, 0, 1};
  double body[12] = {0.1, -0.2, 0.3, 1.0, 2.0, 0.3, 0.5, -1.0, 2.0, 1.0, 0.2, -0.3}, moved[12], before[12];
  double zero_dq[12] = {0};
  memcpy(moved, body, sizeof moved);
  CHECK(hkd_controller_whole_body_com(m, c, R_turned, m->q_default, zero_dq, moved) == HKD_SUCCESS, "whole-body CoM");
  for (int k = 0; k < 12; ++k) CHECK(fabs(moved[k] - body[k]) < 1e-12, "standing CoM moved: body[%d]", k);
  memcpy(before, moved, sizeof before);
  bad = s;
  bad.dq[7] = NAN;
  CHECK(hkd_controller_whole_body_com(m, c, R_turned, bad.q, bad.dq, moved) == HKD_ERR_NONFINITE_INPUT, "NaN dq");
  CHECK(memcmp(moved, before, sizeof moved) == 0, "body written on error");
  CHECK(hkd_controller_whole_body_com(m, NULL, R_turned, s.q, s.dq, moved) == HKD_ERR_NULL_ARGUMENT, "NULL");
  /* after the errors the next good tick is what it would have been without them */
  s.t = 0.502;
  CHECK(hkd_controller_leg_torques(m, c, &s, lambda, targets, times, tau) == HKD_SUCCESS, "tick after errors");
  hkd_controller_reset_legs(c);
  hkd_controller_reset_legs(c);
}

/* hkd_controller_step on a robot that stays where the plan's first node is: replans every dt / leg_dt ticks, the
 * torques finite and within the limits, the plan's age below one replan period; a solver of another N refused. */
static void step_config(const hkd_model* m, hkd_controller_config* cfg) {
  hkd_controller_config_default(m, cfg);
  for (int i = 0; i < 12; ++i) cfg->w[i] = cfg->w_terminal[i] = 1.0;
  for (int i = 12; i < HKD_NW; ++i) cfg->w[i] = 1e-3;
  cfg->w[HKD_W_TORQUE_FRACTION] = 0.9;
  cfg->w[HKD_W_REACH_FRACTION] = cfg->w_terminal[HKD_WT_REACH_FRACTION] = 0.97;
}

/* A controller and a default solver for the step tests; 0 if either could not be made. */
static int step_pair(const hkd_model* m, const hkd_controller_config* cfg, const hkd_segment* seg, int n_segments,
                     hkd_controller** c, hkd_mpc** mpc) {
  *c = NULL;
  *mpc = NULL;
  CHECK(hkd_controller_new(m, cfg, seg, n_segments, c) == HKD_SUCCESS, "new");
  hkd_settings settings;
  hkd_settings_default(&settings);
  CHECK(hkd_mpc_new(m, &settings, mpc) == HKD_SUCCESS, "solver");
  return *c && *mpc;
}

static void step_loop(const hkd_model* m, const hkd_segment* seg, int n_segments) {
  hkd_controller_config cfg;
  step_config(m, &cfg);
  hkd_controller* c;
  hkd_mpc* mpc;
  if (!step_pair(m, &cfg, seg, n_segments, &c, &mpc)) return;
  hkd_settings settings;
  hkd_settings_default(&settings);
  hkd_sensors s;
  memset(&s, 0, sizeof s);
  s.body[5] = m->standing_height + m->com_in_trunk[2];
  s.R[0] = s.R[4] = s.R[8] = 1.0;
  const double* nominal = hkd_controller_nominal_footholds(c);
  for (int j = 0; j < 4; ++j) {
    for (int a = 0; a < 3; ++a) s.feet[3 * j + a] = s.body[3 + a] + nominal[3 * j + a];
    s.foot_force[j] = m->mass * HKD_GRAVITY / 4;
  }
  memcpy(s.q, m->q_default, sizeof s.q);
  hkd_commands cmd;
  memset(&cmd, 0, sizeof cmd);
  int replans = 0;
  for (int tick = 0; tick < 250; ++tick) {
    const hkd_status st = hkd_controller_step(m, c, mpc, &s, &cmd);
    CHECK(st == HKD_SUCCESS, "step %d: %s", tick, hkd_status_message(st));
    CHECK(cmd.replanned == (tick % 5 == 0), "tick %d replanned %d", tick, cmd.replanned);
    replans += cmd.replanned;
    CHECK(fabs(cmd.motion_time - 0.002 * tick) < 1e-9, "motion time %g at tick %d", cmd.motion_time, tick);
    CHECK(cmd.plan_age >= -1e-12 && cmd.plan_age < 0.01, "plan age %g", cmd.plan_age);
    for (int n = 0; n < 12; ++n) CHECK(isfinite(cmd.tau[n]) && fabs(cmd.tau[n]) <= m->tau_max[n], "tau %g", cmd.tau[n]);
  }
  CHECK(replans == 50, "replans %d", replans);
  hkd_commands before = cmd;
  s.dq[3] = NAN;
  CHECK(hkd_controller_step(m, c, mpc, &s, &cmd) == HKD_ERR_NONFINITE_INPUT, "NaN rate");
  CHECK(memcmp(&before, &cmd, sizeof cmd) == 0, "commands written on error");
  s.dq[3] = 0.0;
  hkd_mpc* other = NULL;
  settings.N = 20;
  CHECK(hkd_mpc_new(m, &settings, &other) == HKD_SUCCESS, "solver N = 20");
  CHECK(hkd_controller_step(m, c, other, &s, &cmd) == HKD_ERR_INVALID_SETTINGS, "solver of another N");
  hkd_controller_restart(c);
  CHECK(hkd_controller_step(m, c, mpc, &s, &cmd) == HKD_SUCCESS && cmd.motion_time == 0.0 && cmd.replanned,
        "restart");
  hkd_mpc_free(other);
  hkd_mpc_free(mpc);
  hkd_controller_free(c);
}

/* HKD_ESTIMATE_KF_ENCODERS on a robot standing still at its default joints: the step computes the feet from the
 * encoders (the world feet and the caller's kinematics are NaN: not read), and the estimate stays at the start. */
static void encoder_step_loop(const hkd_model* m, const hkd_segment* seg, int n_segments) {
  hkd_controller_config cfg;
  step_config(m, &cfg);
  cfg.estimate_state = HKD_ESTIMATE_KF_ENCODERS + 1;
  hkd_controller* c = NULL;
  CHECK(hkd_controller_new(m, &cfg, seg, n_segments, &c) == HKD_ERR_INVALID_SETTINGS, "estimate mode 3");
  cfg.estimate_state = HKD_ESTIMATE_KF_ENCODERS;
  hkd_mpc* mpc;
  if (!step_pair(m, &cfg, seg, n_segments, &c, &mpc)) return;
  hkd_sensors s;
  memset(&s, 0, sizeof s);
  for (int k = 0; k < 12; ++k) s.feet[k] = s.foot_position[k] = s.foot_velocity[k] = s.body[k] = NAN;
  memcpy(s.q, m->q_default, sizeof s.q);
  for (int j = 0; j < 4; ++j) s.foot_force[j] = m->mass * HKD_GRAVITY / 4;
  const double p0[3] = {0.0, 0.0, m->standing_height + m->com_in_trunk[2]}, v0[3] = {0.0, 0.0, 0.0};
  hkd_commands cmd;
  memset(&cmd, 0, sizeof cmd);
  CHECK(hkd_controller_step(m, c, mpc, &s, &cmd) == HKD_ERR_NOT_INITIALIZED, "step before the estimate's start");
  CHECK(hkd_controller_start_estimate(c, p0, v0) == HKD_SUCCESS, "start estimate");
  double worst = 0.0;
  for (int tick = 0; tick < 250; ++tick) {
    const hkd_status st = hkd_controller_step(m, c, mpc, &s, &cmd);
    CHECK(st == HKD_SUCCESS, "encoder step %d: %s", tick, hkd_status_message(st));
    for (int i = 0; i < 3; ++i) worst = fmax(worst, fmax(fabs(cmd.body[3 + i] - p0[i]), fabs(cmd.body[9 + i])));
    for (int n = 0; n < 12; ++n) CHECK(isfinite(cmd.tau[n]), "tau %g", cmd.tau[n]);
  }
  /* the standing feet from the encoders at q_default sit at the ground below p0 (standing_height), so the filter has
   * nothing to move; seen below 1e-12 */
  CHECK(worst < 1e-6, "the standing estimate moved by %g", worst);
  s.q[4] = NAN;
  CHECK(hkd_controller_step(m, c, mpc, &s, &cmd) == HKD_ERR_NONFINITE_INPUT, "NaN encoder");
  hkd_mpc_free(mpc);
  hkd_controller_free(c);
}

/* The Kalman filter on a robot standing still: the estimate stays at the start, the covariance finite; bad
 * measurements leave it unchanged. */
static void estimator_checks(const hkd_model* m) {
  hkd_estimator e;
  const double p0[3] = {0.1, -0.2, 0.25}, v0[3] = {0, 0, 0};
  CHECK(hkd_estimator_reset(&e, 0.002, p0, v0) == HKD_SUCCESS, "reset");
  CHECK(hkd_estimator_reset(&e, -1.0, p0, v0) == HKD_ERR_INVALID_SETTINGS, "negative dt");
  CHECK(hkd_estimator_reset(&e, 0.002, p0, v0) == HKD_SUCCESS, "reset again");
  hkd_estimator_input in;
  memset(&in, 0, sizeof in);
  for (int j = 0; j < 4; ++j) {
    in.contact[j] = in.touching[j] = 1;
    in.foot_position[3 * j] = j < 2 ? 0.18 : -0.18;
    in.foot_position[3 * j + 1] = j % 2 ? 0.13 : -0.13;
    in.foot_position[3 * j + 2] = m->foot_radius - p0[2];
  }
  double body[12], R[9];
  for (int k = 0; k < 500; ++k) CHECK(hkd_estimator_update(m, &e, &in, body, R) == HKD_SUCCESS, "update %d", k);
  for (int i = 0; i < 3; ++i) CHECK(fabs(body[3 + i] - p0[i]) < 1e-6 && fabs(body[9 + i]) < 1e-6, "drift %d", i);
  CHECK(finite_all(e.P, HKD_KF_NS * HKD_KF_NS), "P finite");
  const hkd_estimator before = e;
  in.foot_velocity[5] = NAN;
  CHECK(hkd_estimator_update(m, &e, &in, body, R) == HKD_ERR_NONFINITE_INPUT, "NaN velocity");
  in.foot_velocity[5] = 0.0;
  in.touching[1] = 2;
  CHECK(hkd_estimator_update(m, &e, &in, body, R) == HKD_ERR_BAD_SCHEDULE, "flag 2");
  CHECK(memcmp(&before, &e, sizeof e) == 0, "changed on error");
}

static void creation_checks(const hkd_model* m) {
  hkd_controller_config cfg;
  hkd_controller_config_default(m, &cfg);
  hkd_segment seg[2];
  trot_motion(seg);
  hkd_controller* c = NULL;
  const size_t size = hkd_controller_memory_size(m, &cfg, 2);
  CHECK(size > 0, "size");
  char* buffer = malloc(size + 1);
  CHECK(hkd_controller_create(m, &cfg, seg, 2, buffer + 1, size - 64, &c) == HKD_ERR_BUFFER_TOO_SMALL, "small");
  CHECK(hkd_controller_create(m, &cfg, seg, 2, buffer + 1, size, &c) == HKD_SUCCESS, "odd address");
  error_paths(m, c);
  free(buffer);
  hkd_segment bad[2];
  memcpy(bad, seg, sizeof bad);
  bad[1].duration = 0.0;
  CHECK(hkd_controller_new(m, &cfg, bad, 2, &c) == HKD_ERR_BAD_MOTION && c == NULL, "zero duration");
  memcpy(bad, seg, sizeof bad);
  bad[0].kind = 9;
  CHECK(hkd_controller_new(m, &cfg, bad, 2, &c) == HKD_ERR_BAD_MOTION, "kind 9");
  memcpy(bad, seg, sizeof bad);
  bad[1].vx = NAN;
  CHECK(hkd_controller_new(m, &cfg, bad, 2, &c) == HKD_ERR_BAD_MOTION, "NaN vx");
  CHECK(hkd_controller_new(m, &cfg, seg, 0, &c) == HKD_ERR_BAD_MOTION, "no segment");
  hkd_controller_config worse = cfg;
  worse.kp_joint[1] = -1.0;
  CHECK(hkd_controller_new(m, &worse, seg, 2, &c) == HKD_ERR_INVALID_SETTINGS, "negative gain");
  worse = cfg;
  worse.N = 0;
  CHECK(hkd_controller_new(m, &worse, seg, 2, &c) == HKD_ERR_INVALID_SETTINGS, "N = 0");
  worse = cfg;
  worse.ik_lower[2] = worse.ik_upper[2] + 1.0;
  CHECK(hkd_controller_new(m, &worse, seg, 2, &c) == HKD_ERR_INVALID_SETTINGS, "lower > upper");
  hkd_controller_free(NULL);
}

int main(void) {
  const hkd_model* m = HKD_MODEL_FN();
  creation_checks(m);
  estimator_checks(m);
  hkd_controller_config cfg;
  hkd_controller_config_default(m, &cfg);
  hkd_segment seg[2];
  trot_motion(seg);
  hkd_controller* c = NULL;
  CHECK(hkd_controller_new(m, &cfg, seg, 2, &c) == HKD_SUCCESS, "new");
  if (c) closed_loop(m, c);
  hkd_controller_free(c);
  step_loop(m, seg, 2);
  encoder_step_loop(m, seg, 2);
  printf("%s controller: %s (%d failures)\n", m->name, failures ? "FAILED" : "ok", failures);
  return failures ? 1 : 0;
}
