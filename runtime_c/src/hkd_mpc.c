/* hkd_mpc.c: settings, memory layout, input checks and the MPC loop (init, replan; paper Sec. V-B). */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "hkd_internal.h"

static const char* const status_text[HKD_STATUS_COUNT] = {
    [HKD_SUCCESS] = "success",
    [HKD_MAX_ITERATIONS] = "iteration cap reached before the tolerances",
    [HKD_ERR_NULL_ARGUMENT] = "a required pointer is NULL",
    [HKD_ERR_INVALID_SETTINGS] = "invalid settings (N >= 1, dt > 0, positive tolerances and factors)",
    [HKD_ERR_BUFFER_TOO_SMALL] = "buffer smaller than hkd_mpc_memory_size()",
    [HKD_ERR_OUT_OF_MEMORY] = "out of memory",
    [HKD_ERR_MODEL_MISMATCH] = "model differs from the one the solver was created with",
    [HKD_ERR_BAD_SCHEDULE] = "contact schedule: need N+1 rows of 0/1 flags",
    [HKD_ERR_NONFINITE_INPUT] = "NaN or Inf in the state, reference, weights or time",
    [HKD_ERR_NOT_INITIALIZED] = "replan before a successful init",
    [HKD_ERR_BAD_TIME] = "replan time is earlier than the previous plan",
    [HKD_ERR_MODEL_EVAL] = "a generated model function returned an error",
    [HKD_ERR_REGULARIZATION] = "Quu not positive definite at the largest regularisation",
    [HKD_ERR_DIVERGED] = "rollout diverged (non-finite or beyond the state bound)",
    [HKD_ERR_INVALID_MODEL] = "inconsistent model table (function count, output count or output pattern)",
};

const char* hkd_status_message(int status) {
  if (status < 0 || status >= HKD_STATUS_COUNT) return "unknown status";
  return status_text[status];
}

void hkd_settings_default(hkd_settings* s) {
  if (!s) return;
  s->N = 50;
  s->dt = 0.01;
  s->ground = 0.0;
  s->barrier_eps = 0.01;
  s->barrier_delta = 0.1;
  s->max_iterations = 100;
  s->replan_iterations = 3;
  s->cost_tolerance = 1e-6;
  s->al_inner_tolerance = 1e-4;
  s->constraint_tolerance = 1e-3;
  s->sigma_init = 50.0;
  s->sigma_growth = 5.0;
  s->sigma_max = 1e5;
  s->penalty_threshold = 0.01;
  s->reg_init = 0.0;
  s->reg_min = 1e-6;
  s->reg_floor = 1e-3;
  s->reg_max = 1e8;
  s->reg_increase = 4.0;
  s->reg_decrease = 20.0;
  s->ls_shrink = 0.5;
  s->ls_min_step = 1e-4;
  s->ls_armijo = 0.01;
  s->state_bound = 1e4;
  s->exact_touchdown_hessian = 0;
  s->eliminate_inactive = 1;
  s->sparse_kernels = 1;
  s->use_feedback_warm_start = 1;
  s->reuse_multipliers = 1;
  s->generated_q_function = 1;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int settings_valid(const hkd_settings* s) {
  const double pos[] = {s->dt, s->barrier_delta, s->cost_tolerance, s->al_inner_tolerance, s->constraint_tolerance,
                        s->sigma_init, s->sigma_max, s->penalty_threshold, s->reg_floor, s->reg_max, s->ls_min_step,
                        s->state_bound};
  for (size_t i = 0; i < sizeof pos / sizeof pos[0]; ++i)
    if (!(pos[i] > 0.0) || !isfinite(pos[i])) return 0;
  if (s->N < 1 || s->N > 100000 || s->max_iterations < 1 || s->replan_iterations < 1) return 0;
  if (!(s->barrier_eps >= 0.0) || !isfinite(s->ground) || !(s->reg_init >= 0.0) || !(s->reg_min >= 0.0)) return 0;
  if (!(s->sigma_growth >= 1.0) || !(s->reg_increase > 1.0) || !(s->reg_decrease >= 1.0)) return 0;
  if (!(s->ls_shrink > 0.0 && s->ls_shrink < 1.0) || !(s->ls_armijo >= 0.0 && s->ls_armijo < 1.0)) return 0;
  return 1;
}

/* Bump allocator used twice: once to size (base NULL), once to carve the buffer. Blocks start on cache lines so
 * the sweep's vector loads and stores never straddle one. */
enum { ALIGN = 64 };
typedef struct arena {
  char* base;
  size_t off;
} arena;

static void* take(arena* a, size_t bytes) {
  size_t o = (a->off + (ALIGN - 1u)) & ~(size_t)(ALIGN - 1u);
  a->off = o + bytes;
  return a->base ? (void*)(a->base + o) : NULL;
}
#define TAKE_D(a, n) ((double*)take((a), sizeof(double) * (size_t)(n)))

/* The per-mode functions (q_function_<mode>, stage_<mode>) are optional: without them the general ones serve. */
static int in_mode_range(int f, int first) { return f >= first && f < first + HKD_NMODE; }

static int has_all_modes(const hkd_model* m, int first) {
  for (int i = 0; i < HKD_NMODE; ++i)
    if (!m->fn[first + i].eval) return 0;
  return 1;
}

int hkd_model_patterns(const hkd_model* m, hkd_mpc* d) {
  int most = 0;
  for (int f = 0; f < HKD_FN_COUNT; ++f) {
    const hkd_function* fn = &m->fn[f];
    if (!fn->eval && (in_mode_range(f, HKD_FN_Q_FUNCTION_0000) || in_mode_range(f, HKD_FN_STAGE_0000))) continue;
    if (!fn->eval || fn->n_out < 0 || fn->n_out > MAXOUT || fn->n_in < 0 || fn->n_in > m->max_sz_arg ||
        fn->n_out > m->max_sz_res)
      return -1;
    int total = 0;
    for (int i = 0; i < MAXOUT; ++i) {
      const int* sp = (fn->sparsity_out && i < fn->n_out) ? fn->sparsity_out(i) : NULL;
      if (sp && sp[2] == 1) sp = NULL; /* CasADi's marker of a dense pattern */
      if (sp) {
        const int nrow = sp[0], ncol = sp[1];
        if (nrow < 1 || ncol < 1 || nrow * ncol > NXX) return -1;
        const int* colind = sp + 2;
        const int* row = sp + 3 + ncol;
        for (int c = 0; c < ncol; ++c)
          if (colind[c + 1] < colind[c]) return -1;
        for (int k = 0; k < colind[ncol]; ++k)
          if (row[k] < 0 || row[k] >= nrow) return -1;
      }
      if (d) {
        d->sparsity[f][i] = sp;
        d->nz_off[f][i] = total;
      }
      if (sp) total += sp[2 + sp[1]];
    }
    if (total > most) most = total;
  }
  return most;
}

static void layout(arena* a, const hkd_model* m, int N, hkd_mpc* d) {
  hkd_mpc tmp;
  if (!d) d = &tmp; /* sizing pass: pointers are discarded */
  take(a, sizeof(hkd_mpc));
  d->contacts = (int*)take(a, sizeof(int) * (size_t)(N + 1) * NL);
  d->td = (unsigned char*)take(a, (size_t)N * NL);
  d->sw = (unsigned char*)take(a, (size_t)N);
  d->active = (int*)take(a, sizeof(int) * (size_t)N * NUMAX);
  d->s = TAKE_D(a, (N + 1) * NL);
  d->refs = TAKE_D(a, (N + 1) * HKD_NREF);
  hkd_traj* tr[2] = {&d->nom, &d->cand};
  for (int i = 0; i < 2; ++i) {
    tr[i]->X = TAKE_D(a, (N + 1) * NX);
    tr[i]->U = TAKE_D(a, N * NU);
    tr[i]->Xpre = TAKE_D(a, N * NX);
    tr[i]->h = TAKE_D(a, N * NL);
  }
  d->kff = TAKE_D(a, N * NU);
  d->K = TAKE_D(a, (size_t)N * NUX);
  d->lam = TAKE_D(a, N * NL);
  d->sig = TAKE_D(a, N * NL);
  d->plan_contacts = (int*)take(a, sizeof(int) * (size_t)(N + 1) * NL);
  d->plan_X = TAKE_D(a, (N + 1) * NX);
  d->plan_U = TAKE_D(a, N * NU);
  d->plan_K = TAKE_D(a, (size_t)N * NUX);
  d->plan_kff = TAKE_D(a, N * NU);
  d->plan_lam = TAKE_D(a, N * NL);
  double** blocks[] = {&d->A, &d->B, &d->P, &d->lxx, &d->luu, &d->lux, &d->buu, &d->hxx, &d->M, &d->MT, &d->VB,
                       &d->vxx, &d->Qxx, &d->Vxx};
  for (size_t i = 0; i < sizeof blocks / sizeof blocks[0]; ++i) *blocks[i] = TAKE_D(a, NXX);
  double** vecs[] = {&d->lx, &d->lu, &d->vx, &d->Qx, &d->Qu, &d->kr, &d->xtmp, &d->Vx};
  for (size_t i = 0; i < sizeof vecs / sizeof vecs[0]; ++i) *vecs[i] = TAKE_D(a, NX);
  d->Quu = TAKE_D(a, NUMAX * NUMAX);
  d->L = TAKE_D(a, NUMAX * NUMAX);
  d->R = TAKE_D(a, NUMAX * NRS);
  d->hx = TAKE_D(a, NL * NX);
  d->arg = (const double**)take(a, sizeof(double*) * (size_t)(m->max_sz_arg + 1));
  d->res = (double**)take(a, sizeof(double*) * (size_t)(m->max_sz_res + 1));
  d->iw = (int*)take(a, sizeof(int) * (size_t)(m->max_sz_iw + 1));
  d->cw = TAKE_D(a, m->max_sz_w + 1);
  d->nz = TAKE_D(a, hkd_model_patterns(m, NULL) + 1);
}

size_t hkd_mpc_memory_size(const hkd_model* model, const hkd_settings* settings) {
  if (!model || !settings || !settings_valid(settings) || hkd_model_patterns(model, NULL) < 0) return 0;
  arena a = {NULL, 0};
  layout(&a, model, settings->N, NULL);
  return a.off + ALIGN;
}

hkd_status hkd_mpc_create(const hkd_model* model, const hkd_settings* settings, void* buffer, size_t size,
                          hkd_mpc** out) {
  if (!model || !settings || !buffer || !out) return HKD_ERR_NULL_ARGUMENT;
  *out = NULL;
  if (!settings_valid(settings)) return HKD_ERR_INVALID_SETTINGS;
  if (hkd_model_patterns(model, NULL) < 0) return HKD_ERR_INVALID_MODEL;
  const size_t need = hkd_mpc_memory_size(model, settings);
  char* base = (char*)buffer;
  const size_t pad = (ALIGN - ((uintptr_t)base & (ALIGN - 1u))) & (ALIGN - 1u);
  if (size < need || size - pad < need - ALIGN) return HKD_ERR_BUFFER_TOO_SMALL;
  base += pad;
  memset(base, 0, need - ALIGN);
  hkd_mpc* d = (hkd_mpc*)(void*)base;
  arena a = {base, 0};
  layout(&a, model, settings->N, d);
  d->model = model;
  d->set = *settings;
  d->N = settings->N;
  d->owned = NULL;
  d->nua = settings->eliminate_inactive ? NUA : NUMAX;
  d->gen_q = settings->generated_q_function && settings->eliminate_inactive && settings->sparse_kernels &&
             has_all_modes(model, HKD_FN_Q_FUNCTION_0000);
  d->gen_stage = has_all_modes(model, HKD_FN_STAGE_0000);
  hkd_model_patterns(model, d);
  { /* output 5 of running_cost is lux */
    const int* sp = d->sparsity[HKD_FN_RUNNING_COST][5];
    d->lux_zero = sp && sp[2 + sp[1]] == 0;
  }
  hkd_status st = hkd_probe_patterns(d);
  if (st != HKD_SUCCESS) return st;
  *out = d;
  return HKD_SUCCESS;
}

hkd_status hkd_mpc_set_switches(const hkd_model* model, hkd_mpc* d, int use_feedback_warm_start,
                                int reuse_multipliers) {
  if (!model || !d) return HKD_ERR_NULL_ARGUMENT;
  if (model != d->model) return HKD_ERR_MODEL_MISMATCH;
  d->set.use_feedback_warm_start = use_feedback_warm_start != 0;
  d->set.reuse_multipliers = reuse_multipliers != 0;
  return HKD_SUCCESS;
}

const hkd_settings* hkd_mpc_settings(const hkd_mpc* d) { return d ? &d->set : NULL; }

static int all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* Check the problem, then copy it in; nothing is written unless every check passes. */
static hkd_status load_problem(hkd_mpc* d, const double* x, double t, const hkd_problem* p) {
  const int N = d->N;
  if (!x || !p || !p->contacts || !p->refs || !p->w || !p->w_terminal) return HKD_ERR_NULL_ARGUMENT;
  if (p->n_nodes != N + 1) return HKD_ERR_BAD_SCHEDULE;
  for (int i = 0; i < (N + 1) * NL; ++i)
    if (p->contacts[i] != 0 && p->contacts[i] != 1) return HKD_ERR_BAD_SCHEDULE;
  if (!isfinite(t) || !all_finite(x, NX) || !all_finite(p->refs, (N + 1) * HKD_NREF) ||
      !all_finite(p->w, HKD_NW) || !all_finite(p->w_terminal, HKD_NWT))
    return HKD_ERR_NONFINITE_INPUT;
  memcpy(d->contacts, p->contacts, sizeof(int) * (size_t)(N + 1) * NL);
  memcpy(d->refs, p->refs, sizeof(double) * (size_t)(N + 1) * HKD_NREF);
  memcpy(d->w, p->w, sizeof d->w);
  memcpy(d->wt, p->w_terminal, sizeof d->wt);
  for (int k = 0; k <= N; ++k)
    for (int j = 0; j < NL; ++j) d->s[NL * k + j] = (double)p->contacts[NL * k + j];
  for (int k = 0; k < N; ++k) {
    const int *c = p->contacts + NL * k, *cn = c + NL;
    d->sw[k] = 0;
    for (int j = 0; j < NL; ++j) {
      d->td[NL * k + j] = (unsigned char)(c[j] == 0 && cn[j] == 1);
      if (c[j] != cn[j]) d->sw[k] = 1;
      /* active controls: the leg's GRF in stance, its joint-velocity command in swing */
      if (d->nua == NUA)
        for (int i = 0; i < 3; ++i) d->active[NUA * k + 3 * j + i] = (c[j] ? 3 * j : 12 + 3 * j) + i;
    }
    if (d->nua != NUA)
      for (int i = 0; i < NUMAX; ++i) d->active[NUMAX * k + i] = i;
  }
  return HKD_SUCCESS;
}

/* Zero the controls a mode cannot use (they are eliminated from the sweep). */
static void sanitize_controls(hkd_mpc* d) {
  if (d->nua != NUA) return;
  for (int k = 0; k < d->N; ++k) {
    double* u = d->nom.U + NU * k;
    const int* c = d->contacts + NL * k;
    for (int j = 0; j < NL; ++j)
      for (int i = 0; i < 3; ++i) {
        u[(c[j] ? 12 : 0) + 3 * j + i] = 0.0;
      }
  }
}

/* Default first guess: per step, the stance GRFs closest to the eq. (4) reference that balance gravity with zero
 * moment about the CoM, contact points from the stance-foothold reference (foot-sphere centre minus r z).
 * lambda = lambda_ref + G^T (G G^T + eps I)^-1 (b - G lambda_ref), G = [I ...; [r_j]x ...] (6 x 12),
 * b = (0, 0, m g, 0, 0, 0). A plain eq. (4) guess pitches the body over when the footholds are not centred on the
 * CoM, and DDP's first rollout then starts far away (A1: into a worse local minimum). */
static void balanced_grf_guess(hkd_mpc* d) {
  const double r = d->model->foot_radius, mg = d->model->mass * 9.81;
  for (int k = 0; k < d->N; ++k) {
    const int* c = d->contacts + NL * k;
    const double* ref = d->refs + HKD_NREF * k;
    double* u = d->nom.U + NU * k;
    double G[6 * 12], GG[36], e[6];
    memset(G, 0, sizeof G);
    int n = 0;
    for (int j = 0; j < NL; ++j) {
      if (!c[j]) continue;
      ++n;
      const double px = ref[24 + 3 * j], py = ref[25 + 3 * j], pz = ref[26 + 3 * j] - r;
      const double cross[3][3] = {{0, -pz, py}, {pz, 0, -px}, {-py, px, 0}};
      for (int a = 0; a < 3; ++a) {
        G[a + 6 * (3 * j + a)] = 1.0;
        for (int b = 0; b < 3; ++b) G[3 + a + 6 * (3 * j + b)] = cross[a][b];
      }
    }
    for (int i = 0; i < 12; ++i) u[i] = ref[36 + i];
    if (n == 0) continue;
    for (int a = 0; a < 6; ++a) {
      e[a] = a == 2 ? mg : 0.0;
      for (int i = 0; i < 12; ++i) e[a] -= G[a + 6 * i] * u[i];
      for (int b = 0; b < 6; ++b) {
        double acc = a == b ? 1e-9 : 0.0;
        for (int i = 0; i < 12; ++i) acc += G[a + 6 * i] * G[b + 6 * i];
        GG[a + 6 * b] = acc;
      }
    }
    if (hkd_cholesky(6, GG)) continue; /* keep the eq. (4) guess */
    for (int i = 0; i < 6; ++i) { /* GG y = e */
      for (int k2 = 0; k2 < i; ++k2) e[i] -= GG[i + 6 * k2] * e[k2];
      e[i] /= GG[i + 6 * i];
    }
    for (int i = 5; i >= 0; --i) {
      for (int k2 = i + 1; k2 < 6; ++k2) e[i] -= GG[k2 + 6 * i] * e[k2];
      e[i] /= GG[i + 6 * i];
    }
    for (int i = 0; i < 12; ++i)
      for (int a = 0; a < 6; ++a) u[i] += G[a + 6 * i] * e[a];
  }
}

static void publish(hkd_mpc* d, double t) {
  const int N = d->N;
  memcpy(d->plan_contacts, d->contacts, sizeof(int) * (size_t)(N + 1) * NL);
  memcpy(d->plan_X, d->nom.X, sizeof(double) * (size_t)(N + 1) * NX);
  memcpy(d->plan_U, d->nom.U, sizeof(double) * (size_t)N * NU);
  memcpy(d->plan_K, d->K, sizeof(double) * (size_t)N * NUX);
  memcpy(d->plan_kff, d->kff, sizeof(double) * (size_t)N * NU);
  memcpy(d->plan_lam, d->lam, sizeof(double) * (size_t)N * NL);
  memcpy(d->plan_Vx0, d->Vx0, sizeof d->plan_Vx0);
  d->plan_t = t;
  d->has_plan = 1;
}

static void fill_info(const hkd_mpc* d, hkd_solve_info* info, int status, int iters, int al, int lsf, double t0,
                      double tder, double tbwd, double tfwd) {
  if (!info) return;
  info->status = status;
  info->iterations = iters;
  info->al_updates = al;
  info->line_search_failures = lsf;
  info->cost = d->nom.cost;
  info->merit = d->nom.merit;
  info->max_violation = d->nom.max_violation;
  info->regularization = fmax(d->reg, d->reg_step_max);
  info->regularization_retries = d->reg_retries;
  info->solve_time = now_s() - t0;
  info->time_derivatives = tder;
  info->time_backward = tbwd - tder;
  info->time_forward = tfwd;
  info->flops_backward = d->flops;
}

/* One DDP iteration: backward sweep, line search, regularisation schedule. *converged: the merit change met the
 * relative tolerance tol_rel (or no descent direction is left). */
static hkd_status iterate(hkd_mpc* d, double tol_rel, int* converged, int* ls_failed, double* tder, double* tbwd,
                          double* tfwd) {
  const double m0 = d->nom.merit;
  double t0 = now_s();
  hkd_status st = backward_sweep(d, tder);
  *tbwd += now_s() - t0;
  if (st != HKD_SUCCESS) return st;
  int accepted = 0;
  st = hkd_line_search(d, &accepted, tfwd);
  if (st != HKD_SUCCESS) return st;
  const double tol = tol_rel * (1.0 + fabs(m0));
  *ls_failed = !accepted;
  if (accepted) {
    d->reg /= d->set.reg_decrease;
    if (d->reg < d->set.reg_min) d->reg = 0.0;
    *converged = fabs(d->nom.merit - m0) <= tol;
  } else {
    /* no decrease: either at a stationary point or the model is poor -> damp more */
    *converged = -(d->d1 + 0.5 * d->d2) <= tol;
    d->reg = fmax(d->reg * d->set.reg_increase, d->set.reg_floor);
    if (d->reg > d->set.reg_max) return HKD_ERR_REGULARIZATION;
  }
  return HKD_SUCCESS;
}

hkd_status hkd_mpc_init(const hkd_model* model, hkd_mpc* d, const double* x0, double t, const hkd_problem* p,
                        const double* u_guess, hkd_solve_info* info) {
  const double t_start = now_s();
  double tder = 0.0, tbwd = 0.0, tfwd = 0.0;
  if (!model || !d) return HKD_ERR_NULL_ARGUMENT;
  if (model != d->model) return HKD_ERR_MODEL_MISMATCH;
  const int N = d->N;
  if (u_guess && !all_finite(u_guess, N * NU)) return HKD_ERR_NONFINITE_INPUT;
  hkd_status st = load_problem(d, x0, t, p);
  if (st != HKD_SUCCESS) return st;
  d->reg_retries = 0;

  memcpy(d->nom.X, x0, sizeof(double) * NX);
  if (u_guess) {
    memcpy(d->nom.U, u_guess, sizeof(double) * (size_t)N * NU);
  } else {
    memset(d->nom.U, 0, sizeof(double) * (size_t)N * NU);
    balanced_grf_guess(d);
  }
  sanitize_controls(d);
  for (int i = 0; i < N * NL; ++i) {
    d->lam[i] = 0.0;
    d->sig[i] = d->set.sigma_init;
  }
  d->reg = d->set.reg_init;
  memset(d->K, 0, sizeof(double) * (size_t)N * NUX);
  memset(d->kff, 0, sizeof(double) * (size_t)N * NU);
  st = hkd_rollout(d, &d->nom, &d->nom, 0.0, 0);
  if (st != HKD_SUCCESS) {
    fill_info(d, info, st, 0, 0, 0, t_start, 0, 0, 0);
    return st;
  }
  int iters = 0, al = 0, lsf = 0, lsf_run = 0;
  hkd_status result = HKD_MAX_ITERATIONS;
  while (iters < d->set.max_iterations) {
    int converged = 0, failed = 0;
    /* Inexact inner solves while a touchdown is violated, as in the bound-constrained Lagrangian method (Nocedal &
     * Wright, Numerical Optimization, 2nd ed., Alg. 17.4): the multipliers move sooner. The inner solve that ends
     * the loop meets cost_tolerance. */
    const int far = d->nom.max_violation > d->set.constraint_tolerance;
    const double tol = far ? fmax(d->set.al_inner_tolerance, d->set.cost_tolerance) : d->set.cost_tolerance;
    st = iterate(d, tol, &converged, &failed, &tder, &tbwd, &tfwd);
    ++iters;
    if (st != HKD_SUCCESS) {
      fill_info(d, info, st, iters, al, lsf, t_start, tder, tbwd, tfwd);
      return st;
    }
    lsf += failed;
    lsf_run = failed ? lsf_run + 1 : 0;
    if (converged || lsf_run >= 3) {
      if (d->nom.max_violation <= d->set.constraint_tolerance) {
        if (far) continue; /* met only the loose tolerance: go on at cost_tolerance (the iteration cap still holds) */
        result = HKD_SUCCESS;
        break;
      }
      hkd_al_update(d);
      ++al;
      lsf_run = 0;
    }
  }
  publish(d, t);
  fill_info(d, info, result, iters, al, lsf, t_start, tder, tbwd, tfwd);
  return result;
}

hkd_status hkd_mpc_replan(const hkd_model* model, hkd_mpc* d, const double* x, double t, const hkd_problem* p,
                          hkd_solve_info* info) {
  const double t_start = now_s();
  double tder = 0.0, tbwd = 0.0, tfwd = 0.0;
  if (!model || !d) return HKD_ERR_NULL_ARGUMENT;
  if (model != d->model) return HKD_ERR_MODEL_MISMATCH;
  if (!d->has_plan) return HKD_ERR_NOT_INITIALIZED;
  const int N = d->N;
  if (!isfinite(t)) return HKD_ERR_NONFINITE_INPUT;
  if (t < d->plan_t - 1e-9) return HKD_ERR_BAD_TIME;
  hkd_status st = load_problem(d, x, t, p);
  if (st != HKD_SUCCESS) return st;
  d->reg_retries = 0;

  /* Shift the published plan by the elapsed steps; the tail repeats the last step. */
  double steps = floor((t - d->plan_t) / d->set.dt + 0.5);
  const int sh = steps > N ? N : (int)steps;
  for (int k = 0; k < N; ++k) {
    const int src = k + sh < N ? k + sh : N - 1;
    memcpy(d->nom.U + NU * k, d->plan_U + NU * src, sizeof(double) * NU);
    memcpy(d->K + NUX * (size_t)k, d->plan_K + NUX * (size_t)src, sizeof(double) * NUX);
    memcpy(d->kff + NU * k, d->plan_kff + NU * src, sizeof(double) * NU);
    for (int j = 0; j < NL; ++j) {
      const int i = NL * k + j;
      d->lam[i] = (d->set.reuse_multipliers && d->td[i]) ? d->plan_lam[NL * src + j] : 0.0;
      d->sig[i] = d->set.sigma_init; /* Sec. V-B.2: the penalty restarts, the multipliers carry over */
    }
  }
  for (int k = 0; k <= N; ++k) {
    const int src = k + sh < N ? k + sh : N;
    memcpy(d->nom.X + NX * k, d->plan_X + NX * src, sizeof(double) * NX);
  }
  /* A leg whose status differs from the shifted plan's: start a new GRF from eq. (4), drop stale gains. */
  const int* prev = d->plan_contacts;
  for (int k = 0; k < N; ++k) {
    const int src = k + sh < N ? k + sh : N - 1;
    double* u = d->nom.U + NU * k;
    for (int j = 0; j < NL; ++j) {
      const int was = prev[NL * src + j], is = d->contacts[NL * k + j];
      if (is && !was)
        for (int i = 0; i < 3; ++i) u[3 * j + i] = d->refs[HKD_NREF * k + 36 + 3 * j + i];
      if (is != was) { /* the meaning of y_j changed (foothold <-> joint angles): drop the stale gains, both the
                        * leg's control rows and every control's response to y_j, whose x* means the other thing */
        double* Kk = d->K + NUX * (size_t)k;
        for (int i = 0; i < 3; ++i) {
          for (int c = 0; c < NX; ++c) Kk[(3 * j + i) + NU * c] = Kk[(12 + 3 * j + i) + NU * c] = 0.0;
          for (int r = 0; r < NU; ++r) Kk[r + NU * (12 + 3 * j + i)] = 0.0;
        }
      }
    }
  }
  sanitize_controls(d);

  /* Warm start, eq. (11): u = u* + K (x - x*) from the measured state (or the plain u* without feedback). */
  memcpy(d->cand.X, x, sizeof(double) * NX);
  if (!d->set.use_feedback_warm_start) memset(d->K, 0, sizeof(double) * (size_t)N * NUX);
  /* keep the shifted nominal as the reference of the feedback rollout */
  st = hkd_rollout(d, &d->cand, &d->nom, 0.0, 0);
  if (st != HKD_SUCCESS) {
    fill_info(d, info, st, 0, 0, 0, t_start, 0, 0, 0);
    return st;
  }
  {
    hkd_traj tmp = d->nom;
    d->nom = d->cand;
    d->cand = tmp;
  }
  d->reg = d->set.reg_init;
  int iters = 0, al = 0, lsf = 0;
  for (; iters < d->set.replan_iterations;) {
    int converged = 0, failed = 0;
    st = iterate(d, d->set.cost_tolerance, &converged, &failed, &tder, &tbwd, &tfwd);
    ++iters;
    if (st != HKD_SUCCESS) {
      fill_info(d, info, st, iters, al, lsf, t_start, tder, tbwd, tfwd);
      return st;
    }
    lsf += failed;
    hkd_al_update(d);
    ++al;
  }
  publish(d, t);
  fill_info(d, info, HKD_SUCCESS, iters, al, lsf, t_start, tder, tbwd, tfwd);
  return HKD_SUCCESS;
}

hkd_status hkd_mpc_get_plan(const hkd_model* model, const hkd_mpc* d, hkd_plan* plan) {
  if (!model || !d || !plan) return HKD_ERR_NULL_ARGUMENT;
  if (model != d->model) return HKD_ERR_MODEL_MISMATCH;
  if (!d->has_plan) return HKD_ERR_NOT_INITIALIZED;
  plan->N = d->N;
  plan->dt = d->set.dt;
  plan->t0 = d->plan_t;
  plan->contacts = d->plan_contacts;
  plan->X = d->plan_X;
  plan->U = d->plan_U;
  plan->K = d->plan_K;
  plan->k_ff = d->plan_kff;
  plan->lambda_td = d->plan_lam;
  plan->Vx0 = d->plan_Vx0;
  return HKD_SUCCESS;
}
