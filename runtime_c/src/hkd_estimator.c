/* hkd_estimator.c: the state estimator of sim/estimation.py (KalmanEstimator) in C: a linear Kalman filter on the
 * CoM position and velocity, the accelerometer bias and the four feet, with stance-foot kinematics weighted by the
 * trust in each contact (in the spirit of the MIT Cheetah 3 estimator, Bledt et al. 2018). */
#include <string.h>

#include "hkd_controller_internal.h"
#include "hkd_internal.h"

enum { NS = HKD_KF_NS, MAX_ROWS = 4 * 7 }; /* per leg: 3 position rows, and for a trusted foot 3 velocity + 1 height */

hkd_status hkd_estimator_reset(hkd_estimator* e, double dt, const double* p, const double* v) {
  if (!e || !p || !v) return HKD_ERR_NULL_ARGUMENT;
  if (!isfinite(dt) || !hkd_all_finite(p, 3) || !hkd_all_finite(v, 3)) return HKD_ERR_NONFINITE_INPUT;
  if (!(dt > 0.0) || dt > HKD_MAX_DT) return HKD_ERR_INVALID_SETTINGS;
  memset(e, 0, sizeof *e);
  e->dt = dt;
  memcpy(e->s, p, 3 * sizeof(double));
  memcpy(e->s + 3, v, 3 * sizeof(double));
  for (int i = 0; i < NS; ++i)
    e->P[i + NS * i] = i < 3 ? 1e-6 : i < 6 ? 1e-4 : i < 9 ? HKD_KF_BIAS_MAX * HKD_KF_BIAS_MAX : 1e-4;
  return HKD_SUCCESS;
}

/* s and P over dt: p += dt v + dt^2 / 2 a, v += dt a with a = a_measured - b; P = F P F^T + Q. */
static void predict(hkd_estimator* e, const double* a_measured, const double* trust) {
  const double dt = e->dt;
  double* s = e->s;
  for (int i = 0; i < 3; ++i) {
    const double a = a_measured[i] - s[6 + i];
    s[i] += dt * s[3 + i] + 0.5 * dt * dt * a;
    s[3 + i] += dt * a;
  }
  /* F = I + dt E_pv - dt E_vb: row p_i += dt row v_i, row v_i -= dt row b_i; then the same on the columns */
  double* P = e->P;
  for (int c = 0; c < NS; ++c)
    for (int i = 0; i < 3; ++i) {
      P[i + NS * c] += dt * P[3 + i + NS * c];
      P[3 + i + NS * c] -= dt * P[6 + i + NS * c];
    }
  for (int r = 0; r < NS; ++r)
    for (int i = 0; i < 3; ++i) {
      P[r + NS * i] += dt * P[r + NS * (3 + i)];
      P[r + NS * (3 + i)] -= dt * P[r + NS * (6 + i)];
    }
  for (int i = 0; i < 3; ++i) {
    const double qp = 0.5 * dt * dt * HKD_KF_NOISE_ACCEL, qv = dt * HKD_KF_NOISE_ACCEL;
    P[i + NS * i] += qp * qp;
    P[3 + i + NS * (3 + i)] += qv * qv;
    P[6 + i + NS * (6 + i)] += HKD_BIAS_DRIFT * HKD_BIAS_DRIFT * dt;
  }
  for (int j = 0; j < 4; ++j) {
    const double drift = trust[j] > 0 ? HKD_FOOT_STANCE_DRIFT : HKD_FOOT_SWING_DRIFT;
    for (int i = 0; i < 3; ++i) P[9 + 3 * j + i + NS * (9 + 3 * j + i)] += drift * drift * dt;
  }
}

/* One measurement row: the state index with coefficient +1 (or -1 for negative), its value and noise. */
typedef struct row {
  int plus, minus; /* state indices with +1 and -1 (-1: none) */
  double y, noise;
} row;

static int measurement_rows(const hkd_model* m, const hkd_estimator_input* in, const double* trust, row* rows) {
  int n = 0;
  for (int j = 0; j < 4; ++j) {
    const double scale = 1.0 + HKD_UNTRUSTED * (1.0 - trust[j]);
    for (int i = 0; i < 3; ++i) /* f_j - p = rel */
      rows[n++] = (row){9 + 3 * j + i, i, in->foot_position[3 * j + i], HKD_KF_NOISE_KIN_POS * scale};
    if (trust[j] > 0) {
      for (int i = 0; i < 3; ++i) /* the foot is still: -v = rel_vel */
        rows[n++] = (row){-1, 3 + i, in->foot_velocity[3 * j + i], HKD_KF_NOISE_KIN_VEL * scale};
      rows[n++] = (row){11 + 3 * j, -1, m->foot_radius, HKD_KF_NOISE_KIN_POS * scale}; /* on the ground */
    }
  }
  return n;
}

/* (H X)_r for a state-sized column x. */
static double apply_row(const row* r, const double* x) {
  return (r->plus >= 0 ? x[r->plus] : 0.0) - (r->minus >= 0 ? x[r->minus] : 0.0);
}

static hkd_status update(const hkd_model* m, hkd_estimator* e, const hkd_estimator_input* in, const double* trust) {
  row rows[MAX_ROWS];
  const int n = measurement_rows(m, in, trust, rows);
  double HP[MAX_ROWS * NS], S[MAX_ROWS * MAX_ROWS]; /* HP: n x NS, column-major (leading dimension n) */
  for (int c = 0; c < NS; ++c)
    for (int r = 0; r < n; ++r) HP[r + n * c] = apply_row(&rows[r], e->P + NS * c);
  for (int c = 0; c < n; ++c) /* S = H P H^T + R: column c of H P H^T is H applied to row c of HP */
    for (int r = 0; r < n; ++r) {
      double v = 0.0;
      if (rows[c].plus >= 0) v += HP[r + n * rows[c].plus];
      if (rows[c].minus >= 0) v -= HP[r + n * rows[c].minus];
      S[r + n * c] = v + (r == c ? rows[r].noise * rows[r].noise : 0.0);
    }
  if (hkd_cholesky(n, S) != 0) return HKD_ERR_REGULARIZATION;
  /* X = S^-1 H P (n x NS) by the factor; K = X^T */
  double X[MAX_ROWS * NS];
  memcpy(X, HP, sizeof(double) * (size_t)(n * NS));
  for (int c = 0; c < NS; ++c) {
    double* x = X + n * c;
    for (int i = 0; i < n; ++i) { /* L y = b */
      double v = x[i];
      for (int k = 0; k < i; ++k) v -= S[i + n * k] * x[k];
      x[i] = v / S[i + n * i];
    }
    for (int i = n - 1; i >= 0; --i) { /* L^T z = y */
      double v = x[i];
      for (int k = i + 1; k < n; ++k) v -= S[k + n * i] * x[k];
      x[i] = v / S[i + n * i];
    }
  }
  double innovation[MAX_ROWS];
  for (int r = 0; r < n; ++r) innovation[r] = rows[r].y - apply_row(&rows[r], e->s);
  for (int i = 0; i < NS; ++i) { /* s += K (y - H s), K[i, r] = X[r, i] */
    double v = 0.0;
    for (int r = 0; r < n; ++r) v += X[r + n * i] * innovation[r];
    e->s[i] += v;
  }
  /* P = (I - K H) P = P - K (H P): P[i, c] -= sum_r X[r, i] HP[r, c] */
  for (int c = 0; c < NS; ++c)
    for (int i = 0; i < NS; ++i) {
      double v = 0.0;
      for (int r = 0; r < n; ++r) v += X[r + n * i] * HP[r + n * c];
      e->P[i + NS * c] -= v;
    }
  return HKD_SUCCESS;
}

static void euler_to_rotation(const double* th, double* R) {
  const double cr = cos(th[0]), sr = sin(th[0]), cp = cos(th[1]), sp = sin(th[1]), cy = cos(th[2]), sy = sin(th[2]);
  const double rm[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                        sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                        -sp,     cp * sr,                cp * cr};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R[i + 3 * j] = rm[3 * i + j];
}

hkd_status hkd_estimator_update(const hkd_model* model, hkd_estimator* estimator, const hkd_estimator_input* in,
                                double* body, double* R) {
  if (!model || !estimator || !in || !body || !R) return HKD_ERR_NULL_ARGUMENT;
  if (!(estimator->dt > 0.0)) return HKD_ERR_NOT_INITIALIZED;
  if (!hkd_all_finite(in->attitude, 3) || !hkd_all_finite(in->body_rate, 3) || !hkd_all_finite(in->accel_world, 3) ||
      !hkd_all_finite(in->foot_position, 12) || !hkd_all_finite(in->foot_velocity, 12))
    return HKD_ERR_NONFINITE_INPUT;
  if (!hkd_all_flags(in->contact, 4) || !hkd_all_flags(in->touching, 4)) return HKD_ERR_BAD_SCHEDULE;
  hkd_estimator e = *estimator; /* committed on success */
  if (!e.feet_set) {
    for (int k = 0; k < 12; ++k) e.s[9 + k] = e.s[k % 3] + in->foot_position[k];
    e.feet_set = 1;
  }
  double trust[4];
  for (int j = 0; j < 4; ++j) {
    const int stance = in->contact[j] && in->touching[j];
    e.in_contact_for[j] = stance ? e.in_contact_for[j] + e.dt : 0.0;
    trust[j] = stance ? hkd_clip(e.in_contact_for[j] / HKD_TRUST_RAMP, 0.0, 1.0) : 0.0;
  }
  predict(&e, in->accel_world, trust);
  const hkd_status st = update(model, &e, in, trust);
  if (st != HKD_SUCCESS) return st;
  *estimator = e;
  for (int i = 0; i < 3; ++i) {
    body[i] = in->attitude[i];
    body[3 + i] = e.s[i];
    body[6 + i] = in->body_rate[i];
    body[9 + i] = e.s[3 + i];
  }
  euler_to_rotation(in->attitude, R);
  return HKD_SUCCESS;
}
