/* hkd_rollout.c: the forward side of an HS-DDP iteration (paper Sec. V-A): rollout through the hybrid dynamics,
 * AL merit, backtracking line search, multiplier and penalty update. */
#include <math.h>
#include <string.h>

#include "hkd_internal.h"

/* Objective and AL merit of t from its stored states, controls and residuals. */
void hkd_merit(hkd_mpc* mpc, hkd_traj* t) {
  double al = 0.0, viol = 0.0;
  for (int k = 0; k < mpc->N; ++k)
    for (int j = 0; j < NL; ++j)
      if (mpc->touchdown[NL * k + j]) {
        double h = t->h[NL * k + j];
        al += mpc->multiplier[NL * k + j] * h + 0.5 * mpc->penalty[NL * k + j] * h * h;
        if (fabs(h) > viol) viol = fabs(h);
      }
  t->merit = t->cost + al;
  t->max_violation = viol;
}

/* Forward pass: u_k = ubar_k + alpha kff_k + K_k (x_k - xbar_k) around ref (eq. 11 when alpha = 0), rolled out
 * through the hybrid dynamics; fills t's states, pre-reset states, residuals, cost and merit. ref may be t
 * itself only with alpha = 0 and no feedback (a plain rollout of t->U). */
hkd_status hkd_rollout(hkd_mpc* mpc, hkd_traj* t, const hkd_traj* ref, double alpha, int use_kff) {
  const int N = mpc->N;
  const hkd_settings* settings = &mpc->settings;
  double dt = settings->dt, cost = 0.0, dx[NX];
  double* Xo = t->X;
  for (int k = 0; k < N; ++k) {
    const double* x = Xo + NX * k;
    double* u = t->U + NU * k;
    const double* s = mpc->s + NL * k;
    if (ref != t) {
      const double* Kk = mpc->K + NUX * k;
      for (int i = 0; i < NX; ++i) dx[i] = x[i] - ref->X[NX * k + i];
      for (int i = 0; i < NU; ++i) u[i] = ref->U[NU * k + i] + (use_kff ? alpha * mpc->kff[NU * k + i] : 0.0);
      for (int j = 0; j < NX; ++j) {
        double v = dx[j];
        if (v == 0.0) continue;
        const double* col = Kk + NU * j;
        for (int i = 0; i < NU; ++i) u[i] += col[i] * v;
      }
    }
    double* xpre = t->Xpre + NX * k;
    if (mpc->generated_stage) { /* x+ and the stage cost in one call, specialised to the step's contact mode */
      const int mode = hkd_contact_mode(s);
      const double* in[7] = {x, u, mpc->refs + HKD_NREF * k, mpc->weights, &dt, &settings->barrier_eps,
                             &settings->barrier_delta};
      double* out[2] = {xpre, mpc->scalar_out};
      if (hkd_eval(mpc, (hkd_function_id)(HKD_FN_STAGE_0000 + mode), in, out)) return HKD_ERR_MODEL_EVAL;
      cost += mpc->scalar_out[0];
    } else { /* values only: the derivatives are evaluated once per iteration, in the backward sweep */
      const double* in[4] = {x, u, s, &dt};
      double* out[1] = {xpre};
      if (hkd_eval(mpc, HKD_FN_STEP, in, out)) return HKD_ERR_MODEL_EVAL;
      const double* inl[6] = {x, u, s, mpc->refs + HKD_NREF * k, mpc->weights, &dt};
      double* outl[6] = {mpc->scalar_out, NULL, NULL, NULL, NULL, NULL};
      if (hkd_eval(mpc, HKD_FN_RUNNING_COST, inl, outl)) return HKD_ERR_MODEL_EVAL;
      cost += mpc->scalar_out[0];
      for (int j = 0; j < NL; ++j) { /* GRF barrier of the stance legs (swing legs have none) */
        if (s[j] == 0.0) continue;
        const double* inb[3] = {u + HKD_U_GRF + 3 * j, &settings->barrier_eps, &settings->barrier_delta};
        double* outb[3] = {mpc->scalar_out, NULL, NULL};
        if (hkd_eval(mpc, HKD_FN_GRF_BARRIER_LEG, inb, outb)) return HKD_ERR_MODEL_EVAL;
        cost += dt * mpc->scalar_out[0];
      }
    }
    int any_td = 0;
    for (int j = 0; j < NL; ++j) {
      t->h[NL * k + j] = 0.0;
      any_td |= mpc->touchdown[NL * k + j];
    }
    if (any_td) {
      double h[NL];
      const double* in[2] = {xpre, &settings->ground};
      double* out[2] = {h, NULL};
      if (hkd_eval(mpc, HKD_FN_TOUCHDOWN_CONSTRAINT, in, out)) return HKD_ERR_MODEL_EVAL;
      for (int j = 0; j < NL; ++j)
        if (mpc->touchdown[NL * k + j]) t->h[NL * k + j] = h[j];
    }
    double* xn = Xo + NX * (k + 1);
    if (mpc->switches[k]) {
      const double* in[3] = {xpre, s, s + NL};
      double* out[2] = {xn, NULL};
      if (hkd_eval(mpc, HKD_FN_RESET_MAP, in, out)) return HKD_ERR_MODEL_EVAL;
    } else {
      memcpy(xn, xpre, sizeof(double) * NX);
    }
    if (!hkd_finite_bounded(xn, NX, settings->state_bound) || !hkd_finite_bounded(u, NU, HKD_CONTROL_BOUND))
      return HKD_ERR_DIVERGED;
  }
  {
    const double* in[4] = {Xo + NX * N, mpc->s + NL * N, mpc->refs + HKD_NREF * N, mpc->terminal_weights};
    double* out[3] = {mpc->scalar_out, NULL, NULL};
    if (hkd_eval(mpc, HKD_FN_TERMINAL_COST, in, out)) return HKD_ERR_MODEL_EVAL;
    cost += mpc->scalar_out[0];
  }
  if (!isfinite(cost)) return HKD_ERR_DIVERGED;
  t->cost = cost;
  hkd_merit(mpc, t);
  return HKD_SUCCESS;
}

/* Backtracking line search on the AL merit with the expected-decrease (Armijo) test. On acceptance the candidate
 * becomes the nominal. */
hkd_status hkd_line_search(hkd_mpc* mpc, int* accepted, double* t_forward) {
  double t0 = hkd_now_s();
  *accepted = 0;
  memcpy(mpc->candidate.X, mpc->nominal.X, sizeof(double) * NX); /* same initial state */
  for (double alpha = 1.0; alpha >= mpc->settings.ls_min_step; alpha *= mpc->settings.ls_shrink) {
    hkd_status st = hkd_rollout(mpc, &mpc->candidate, &mpc->nominal, alpha, 1);
    if (st == HKD_ERR_MODEL_EVAL) return st;
    if (st != HKD_SUCCESS) continue; /* diverged at this step length: shorten */
    const double expected = alpha * mpc->expected_linear + 0.5 * alpha * alpha * mpc->expected_quadratic;
    const double change = mpc->candidate.merit - mpc->nominal.merit;
    if (change <= mpc->settings.ls_armijo * expected || (expected > -1e-12 && change <= 1e-12)) {
      hkd_traj tmp = mpc->nominal;
      mpc->nominal = mpc->candidate;
      mpc->candidate = tmp;
      *accepted = 1;
      break;
    }
  }
  *t_forward += hkd_now_s() - t0;
  return HKD_SUCCESS;
}

/* Multiplier and penalty update for every touchdown: lambda += sigma h; sigma *= growth while |h| is large. */
void hkd_al_update(hkd_mpc* mpc) {
  const hkd_settings* settings = &mpc->settings;
  for (int i = 0; i < mpc->N * NL; ++i) {
    if (!mpc->touchdown[i]) continue;
    const double h = mpc->nominal.h[i];
    mpc->multiplier[i] += mpc->penalty[i] * h;
    if (fabs(h) > settings->penalty_threshold)
      mpc->penalty[i] = fmin(mpc->penalty[i] * settings->sigma_growth, settings->sigma_max);
  }
  hkd_merit(mpc, &mpc->nominal);
}
