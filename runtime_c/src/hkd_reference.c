/* hkd_reference.c: the reference generator (sim/reference.py, paper Sec. III-A): the horizon's contact schedule and
 * per-node references [body, swing joints, stance footholds, GRFs, stance torque maps] from the motion and the
 * measured state. */
#include <string.h>

#include "hkd_controller_internal.h"

/* The landing's lowest height offset: HKD_LOWEST_FRACTION of the standing CoM height. */
static double lowest_offset(const hkd_controller* c) {
  return -(1.0 - HKD_LOWEST_FRACTION) * hkd_standing_com_height(c->model);
}

/* Segment of step k of a horizon from t0 (sampled mid-step, as the schedule). */
static int step_segment(const hkd_controller* c, double t0, long k) {
  return hkd_controller_segment_index(c, t0 + ((double)k + 0.5) * c->config.dt);
}

/* The commanded horizontal position at t0 (sim/reference.py, start_position): the last one moved on by the
 * commanded (and around a flight the jump's) velocities since then, at most max_lead ahead of the measured one.
 * The accumulated lag acts as integral action on the velocity. Writes the new state into *st. */
static void start_position(const hkd_controller* c, hkd_reference_state* st, double t0, const double* x,
                           double* p) {
  const double dt = c->config.dt, lowest = lowest_offset(c);
  if (!st->has_command || t0 < st->t_command) {
    st->p_command[0] = x[3];
    st->p_command[1] = x[4];
    st->t_command = t0;
    st->has_command = 1;
  }
  const double steps = nearbyint((t0 - st->t_command) / dt); /* ties to even, as Python's round */
  const double cy = cos(x[2]), sy = sin(x[2]);
  double sum[2] = {0.0, 0.0};
  for (long k = 0; k < (long)steps; ++k) {
    const double t = st->t_command + dt * (double)k;
    const int i = step_segment(c, st->t_command, k);
    double dz, vz, vx;
    hkd_jump_profile(c, t, i, lowest, dt, &dz, &vz, &vx);
    const double vy = c->segments[i].vy;
    sum[0] += cy * vx - sy * vy;
    sum[1] += sy * vx + cy * vy;
  }
  double lead[2];
  for (int a = 0; a < 2; ++a) lead[a] = st->p_command[a] + dt * sum[a] - x[3 + a];
  const double n = sqrt(lead[0] * lead[0] + lead[1] * lead[1]);
  if (n > c->config.max_lead)
    for (int a = 0; a < 2; ++a) lead[a] *= c->config.max_lead / n;
  for (int a = 0; a < 2; ++a) p[a] = st->p_command[a] = x[3 + a] + lead[a];
  st->t_command = t0;
}

/* The jump profile of every node (times t0 + k dt, segments of the steps) into c->dz, vz, vx, jumping. */
static void node_profile(hkd_controller* c, double t0) {
  const int n = c->config.N + 1;
  const double dt = c->config.dt, lowest = lowest_offset(c);
  for (int k = 0; k < n; ++k) {
    c->node_segment[k] = step_segment(c, t0, k);
    c->jumping[k] = hkd_jump_profile(c, t0 + dt * k, c->node_segment[k], lowest, dt, &c->dz[k], &c->vz[k], &c->vx[k]);
  }
  /* each run of jump nodes: the height integrated from its first node as the plan's explicit Euler step does */
  for (int a = 0; a < n;) {
    if (!c->jumping[a]) {
      ++a;
      continue;
    }
    int b = a;
    while (b < n && c->jumping[b]) ++b;
    double z = c->dz[a];
    for (int k = a + 1; k < b; ++k) c->dz[k] = (z += dt * c->vz[k - 1]);
    a = b;
  }
}

/* Body references (N+1) x 12 [theta, p, omega, v] into c->body. */
static void body_references(hkd_controller* c, hkd_reference_state* st, double t0, const double* x) {
  const int n = c->config.N + 1;
  const double dt = c->config.dt;
  double p[2];
  start_position(c, st, t0, x, p);
  double yaw = x[2];
  for (int k = 0; k < n; ++k) {
    const hkd_segment* s = &c->segments[c->node_segment[k]];
    double* b = c->body + HKD_NB * k;
    memset(b, 0, HKD_NB * sizeof(double));
    const double cy = cos(yaw), sy = sin(yaw);
    b[2] = yaw;
    b[3] = p[0];
    b[4] = p[1];
    b[5] = c->config.ground + hkd_standing_com_height(c->model) + c->dz[k];
    b[8] = s->yaw_rate;
    b[9] = cy * c->vx[k] - sy * s->vy;
    b[10] = sy * c->vx[k] + cy * s->vy;
    b[11] = c->vz[k];
    p[0] += dt * b[9];
    p[1] += dt * b[10];
    yaw += dt * s->yaw_rate;
  }
}

/* Stance footholds of leg j relative to the CoM reference: a current stance keeps the measured foot, a coming one
 * the Raibert foothold of its hip (sim/reference.py, raibert_foothold); swing nodes the nominal one (unused). */
static void footholds(const hkd_controller* c, const int* contacts, double t0, const double* x, int j, double* refs) {
  const int n = c->config.N + 1, N = c->config.N;
  const double dt = c->config.dt, ground = c->config.ground;
  const double* nominal = c->nominal + 3 * j;
  for (int k = 0; k < n; ++k) memcpy(refs + HKD_NREF * k + HKD_REF_FOOTHOLD + 3 * j, nominal, 3 * sizeof(double));
  for (int k = 0; k < n;) {
    if (!contacts[HKD_NLEG * k + j]) {
      ++k;
      continue;
    }
    int end = k;
    while (end < n && contacts[HKD_NLEG * end + j]) ++end;
    double foot[3];
    if (k == 0) {
      memcpy(foot, x + HKD_X_FEET + 3 * j, sizeof foot);
    } else {
      const double* b = c->body + HKD_NB * k;
      const double cy = cos(b[2]), sy = sin(b[2]);
      const double hip[2] = {b[3] + cy * nominal[0] - sy * nominal[1], b[4] + sy * nominal[0] + cy * nominal[1]};
      /* past the horizon: the stance's gait at its first step's middle, where the schedule samples it (at t0 + k dt,
       * up to half a step before a touchdown, it read the flight's duration) */
      const double stance = end <= N ? (end - k) * dt : hkd_controller_stance_time(c, t0 + (k + 0.5) * dt);
      const double height = b[5] - ground;
      const double gain = sqrt((height > 0.0 ? height : 0.0) / HKD_GRAVITY);
      for (int a = 0; a < 2; ++a) {
        const double v_ref = b[9 + a], v_meas = c->config.raibert_feedback ? x[9 + a] : v_ref;
        double v_stance = v_ref; /* the reference's mean velocity over a stance inside the horizon: a push that
                                    speeds up puts the foot under its mid-stance hip, not behind it */
        if (end <= N) {
          v_stance = 0.0;
          for (int i = k; i < end; ++i) v_stance += c->body[HKD_NB * i + 9 + a];
          v_stance /= end - k;
        }
        foot[a] = hip[a] + 0.5 * stance * v_stance + gain * (v_meas - v_ref);
      }
      foot[2] = ground + c->model->foot_radius;
    }
    for (int i = k; i < end; ++i)
      for (int a = 0; a < 3; ++a)
        refs[HKD_NREF * i + HKD_REF_FOOTHOLD + 3 * j + a] = foot[a] - c->body[HKD_NB * i + 3 + a];
    k = end;
  }
}

/* GRF references: eq. (4), m g over the stance legs, plus in a jump m a of its reference over each step
 * ((v(t + dt) - v(t)) / dt, what the plan's explicit Euler step needs; sim/jumps.py, jump_accelerations). */
static void grf_references(const hkd_controller* c, const int* contacts, double t0, double* refs) {
  const int n = c->config.N + 1;
  const double dt = c->config.dt, lowest = lowest_offset(c), m = c->model->mass;
  for (int k = 0; k < n; ++k) {
    double az = 0.0, ax = 0.0;
    if (c->jumping[k]) {
      double dz1, vz1, vx1;
      hkd_jump_profile(c, t0 + dt * k + dt, c->node_segment[k], lowest, dt, &dz1, &vz1, &vx1);
      az = (vz1 - c->vz[k]) / dt;
      ax = (vx1 - c->vx[k]) / dt;
    }
    const int* s = contacts + HKD_NLEG * k;
    const int stance = s[0] + s[1] + s[2] + s[3];
    const double yaw = c->body[HKD_NB * k + 2], share = 1.0 / (stance > 0 ? stance : 1);
    const double force[3] = {m * cos(yaw) * ax, m * sin(yaw) * ax, m * (HKD_GRAVITY + az)};
    for (int j = 0; j < HKD_NLEG; ++j)
      for (int a = 0; a < 3; ++a) refs[HKD_NREF * k + HKD_REF_GRF + 3 * j + a] = s[j] ? force[a] * share : 0.0;
  }
}

/* Stance torque maps M_j = J_j(q)^T R^T (column-major per leg) at the IK angles q of each foothold reference under
 * the body reference (zero roll and pitch): damped Newton steps warm-started from the last call shifted to t0 (one
 * step), from the standing pose the first time (HKD_IK_ITERATIONS), each step at most HKD_IK_MAX_STEP per joint
 * and clipped to the IK limits
 * (config.ik_lower, ik_upper); J is the Jacobian before the last step. */
static hkd_status torque_maps(hkd_controller* c, hkd_reference_state* st, double t0, double* refs) {
  const int n = c->config.N + 1, N = c->config.N;
  const double dt = c->config.dt;
  const hkd_model* model = c->model;
  int iterations = HKD_IK_ITERATIONS;
  if (st->has_stance_ik && t0 >= st->t_stance) {
    const double shift_steps = nearbyint((t0 - st->t_stance) / dt);
    const int shift = shift_steps < N ? (int)shift_steps : N;
    for (int k = 0; k < n; ++k)
      memcpy(c->q_work + 12 * k, c->q_stance + 12 * (k + shift < n ? k + shift : n - 1), 12 * sizeof(double));
    iterations = 1;
  } else {
    for (int k = 0; k < n; ++k) memcpy(c->q_work + 12 * k, model->q_default, 12 * sizeof(double));
  }
  for (int k = 0; k < n; ++k) {
    const double* b = c->body + HKD_NB * k;
    const double cy = cos(b[2]), sy = sin(b[2]);
    double target[12], foot[12];
    for (int j = 0; j < HKD_NLEG; ++j) { /* R^T foothold - hip: the foot relative to the abad joint, body axes */
      const double* f = refs + HKD_NREF * k + HKD_REF_FOOTHOLD + 3 * j;
      target[3 * j] = cy * f[0] + sy * f[1] - model->hip_positions[3 * j];
      target[3 * j + 1] = -sy * f[0] + cy * f[1] - model->hip_positions[3 * j + 1];
      target[3 * j + 2] = f[2] - model->hip_positions[3 * j + 2];
    }
    double* q = c->q_work + 12 * k;
    double* J = c->J_work + 36 * k;
    for (int it = 0; it < iterations; ++it) {
      const double* in[1] = {q};
      double* out[2] = {foot, J};
      if (hkd_controller_eval(c, &c->plan_work, HKD_FN_LEG_KINEMATICS, in, out) != 0) return HKD_ERR_MODEL_EVAL;
      memcpy(c->q_before + 12 * k, q, 12 * sizeof(double));
      for (int j = 0; j < HKD_NLEG; ++j) {
        double r[3], step[3];
        for (int a = 0; a < 3; ++a) r[a] = target[3 * j + a] - foot[3 * j + a];
        hkd_damped_solve(J + 9 * j, r, HKD_IK_DAMPING, step);
        hkd_trust_region(step, HKD_IK_MAX_STEP);
        for (int a = 0; a < 3; ++a) { /* within the IK limits: a target out of reach must not walk q away */
          const int i = 3 * j + a;
          q[i] = hkd_clip(q[i] + step[a], c->config.ik_lower[i], c->config.ik_upper[i]);
        }
      }
    }
    /* M = J^T Rz^T: M[a + 3 b] = sum_r J[r, a] Rz[b, r], J[r, a] = J[9 j + r + 3 a] */
    const double Rz[9] = {cy, sy, 0.0, -sy, cy, 0.0, 0.0, 0.0, 1.0}; /* column-major */
    for (int j = 0; j < HKD_NLEG; ++j)
      for (int a = 0; a < 3; ++a)
        for (int bb = 0; bb < 3; ++bb) {
          double v = 0.0;
          for (int r = 0; r < 3; ++r) v += J[9 * j + r + 3 * a] * Rz[bb + 3 * r];
          refs[HKD_NREF * k + HKD_REF_TORQUE_MAP + 9 * j + a + 3 * bb] = v;
        }
  }
  return HKD_SUCCESS;
}

hkd_status hkd_controller_references(const hkd_model* model, hkd_controller* controller, double t0,
                                     const double* x, int* contacts, double* refs) {
  if (!model || !controller || !x || !contacts || !refs) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  if (!isfinite(t0) || !hkd_all_finite(x, HKD_NX)) return HKD_ERR_NONFINITE_INPUT;
  hkd_controller* c = controller;
  const int n = c->config.N + 1;
  const hkd_status sched = hkd_controller_schedule(model, c, t0, n, c->config.dt, contacts);
  if (sched != HKD_SUCCESS) return sched;
  hkd_reference_state st = c->reference; /* committed on success */
  node_profile(c, t0);
  body_references(c, &st, t0, x);
  for (int k = 0; k < n; ++k) {
    double* r = refs + HKD_NREF * k;
    memset(r, 0, HKD_NREF * sizeof(double));
    memcpy(r + HKD_REF_BODY, c->body + HKD_NB * k, HKD_NB * sizeof(double));
    memcpy(r + HKD_REF_JOINT, model->q_default, 12 * sizeof(double));
  }
  for (int j = 0; j < HKD_NLEG; ++j) footholds(c, contacts, t0, x, j, refs);
  grf_references(c, contacts, t0, refs);
  const hkd_status ik = torque_maps(c, &st, t0, refs);
  if (ik != HKD_SUCCESS) return ik;
  memcpy(c->q_stance, c->q_work, sizeof(double) * 12 * (size_t)n);
  st.has_stance_ik = 1;
  st.t_stance = t0;
  c->reference = st;
  return HKD_SUCCESS;
}
