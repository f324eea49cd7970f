/* hkd_mpc.c: settings, memory layout, input checks and the MPC loop (init, replan; paper Sec. V-B); the clock. */
#define _POSIX_C_SOURCE 199309L
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "hkd_internal.h"

static const char* const status_text[HKD_STATUS_COUNT] = {
    [HKD_SUCCESS] = "success",
    [HKD_MAX_ITERATIONS] = "iteration cap reached before the tolerances",
    [HKD_ERR_NULL_ARGUMENT] = "a required pointer is NULL",
    [HKD_ERR_INVALID_SETTINGS] = "invalid settings or switch (a field outside its range, docs/c-api.md)",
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
    [HKD_ERR_BAD_WEIGHTS] = "a running or terminal weight is negative",
    [HKD_ERR_BAD_MOTION] = "a motion segment is out of range (kind, contact flag, period, duty or duration)",
};

const char* hkd_status_message(int status) {
  if (status < 0 || status >= HKD_STATUS_COUNT) return "unknown status";
  return status_text[status];
}

void hkd_settings_default(hkd_settings* settings) {
  if (!settings) return;
  settings->N = HKD_DEFAULT_N;
  settings->dt = HKD_DEFAULT_DT;
  settings->ground = HKD_DEFAULT_GROUND;
  settings->barrier_eps = HKD_DEFAULT_BARRIER_EPS;
  settings->barrier_delta = HKD_DEFAULT_BARRIER_DELTA;
  settings->max_iterations = HKD_DEFAULT_MAX_ITERATIONS;
  settings->replan_iterations = HKD_DEFAULT_REPLAN_ITERATIONS;
  settings->cost_tolerance = HKD_DEFAULT_COST_TOLERANCE;
  settings->al_inner_tolerance = HKD_DEFAULT_AL_INNER_TOLERANCE;
  settings->constraint_tolerance = HKD_DEFAULT_CONSTRAINT_TOLERANCE;
  settings->sigma_init = HKD_DEFAULT_SIGMA_INIT;
  settings->sigma_growth = HKD_DEFAULT_SIGMA_GROWTH;
  settings->sigma_max = HKD_DEFAULT_SIGMA_MAX;
  settings->penalty_threshold = HKD_DEFAULT_PENALTY_THRESHOLD;
  settings->reg_init = HKD_DEFAULT_REG_INIT;
  settings->reg_min = HKD_DEFAULT_REG_MIN;
  settings->reg_floor = HKD_DEFAULT_REG_FLOOR;
  settings->reg_max = HKD_DEFAULT_REG_MAX;
  settings->reg_increase = HKD_DEFAULT_REG_INCREASE;
  settings->reg_decrease = HKD_DEFAULT_REG_DECREASE;
  settings->ls_shrink = HKD_DEFAULT_LS_SHRINK;
  settings->ls_min_step = HKD_DEFAULT_LS_MIN_STEP;
  settings->ls_armijo = HKD_DEFAULT_LS_ARMIJO;
  settings->state_bound = HKD_DEFAULT_STATE_BOUND;
  settings->exact_touchdown_hessian = HKD_DEFAULT_EXACT_TOUCHDOWN_HESSIAN;
  settings->use_feedback_warm_start = HKD_DEFAULT_USE_FEEDBACK_WARM_START;
  settings->reuse_multipliers = HKD_DEFAULT_REUSE_MULTIPLIERS;
  settings->variant.eliminate_inactive = HKD_DEFAULT_ELIMINATE_INACTIVE;
  settings->variant.sparse_kernels = HKD_DEFAULT_SPARSE_KERNELS;
  settings->variant.generated_q_function = HKD_DEFAULT_GENERATED_Q_FUNCTION;
}

double hkd_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int is_flag(int v) { return v == 0 || v == 1; }

/* Every field in its range (docs/c-api.md). The bounds of hkd_constants.h keep each loop of a solve finite: the
 * iteration counts, the step lengths of one line search and the raises of mu of one factorisation. */
static int settings_valid(const hkd_settings* s) {
  const double pos[] = {s->dt, s->barrier_delta, s->cost_tolerance, s->al_inner_tolerance, s->constraint_tolerance,
                        s->sigma_init, s->sigma_max, s->penalty_threshold, s->reg_floor, s->reg_max, s->ls_min_step,
                        s->state_bound};
  for (size_t i = 0; i < sizeof pos / sizeof pos[0]; ++i)
    if (!(pos[i] > 0.0) || !isfinite(pos[i])) return 0;
  const double nonneg[] = {s->barrier_eps, s->reg_init, s->reg_min};
  for (size_t i = 0; i < sizeof nonneg / sizeof nonneg[0]; ++i)
    if (!(nonneg[i] >= 0.0) || !isfinite(nonneg[i])) return 0;
  if (s->N < 1 || s->N > HKD_MAX_HORIZON || !(s->dt <= HKD_MAX_DT)) return 0;
  if (s->max_iterations < 1 || s->max_iterations > HKD_MAX_ITERATIONS_LIMIT || s->replan_iterations < 1 ||
      s->replan_iterations > HKD_MAX_ITERATIONS_LIMIT)
    return 0;
  if (!(s->state_bound <= HKD_MAX_STATE_BOUND) || !(fabs(s->ground) <= s->state_bound)) return 0;
  if (!(s->sigma_init <= HKD_MAX_PENALTY) || !(s->sigma_max <= HKD_MAX_PENALTY)) return 0;
  if (!(s->sigma_growth >= 1.0) || !isfinite(s->sigma_growth)) return 0;
  if (!(s->reg_increase > 1.0) || !isfinite(s->reg_increase) || !(s->reg_decrease >= 1.0) ||
      !isfinite(s->reg_decrease))
    return 0;
  if (!(s->ls_shrink > 0.0 && s->ls_shrink < 1.0) || !(s->ls_armijo >= 0.0 && s->ls_armijo < 1.0)) return 0;
  if (!(s->ls_min_step <= 1.0)) return 0;
  /* alpha = 1, ls_shrink, ls_shrink^2, ... >= ls_min_step; mu = reg_floor, reg_floor reg_increase, ... <= reg_max
   * (logs of positive finite values: no overflow) */
  if (!(log(s->ls_min_step) / log(s->ls_shrink) < HKD_MAX_LINE_SEARCH_STEPS)) return 0;
  if (!((log(s->reg_max) - log(s->reg_floor)) / log(s->reg_increase) <= HKD_MAX_REGULARIZATION_STEPS)) return 0;
  if (!is_flag(s->exact_touchdown_hessian) || !is_flag(s->use_feedback_warm_start) ||
      !is_flag(s->reuse_multipliers) || !is_flag(s->variant.eliminate_inactive) ||
      !is_flag(s->variant.sparse_kernels) || !is_flag(s->variant.generated_q_function))
    return 0;
  return 1;
}

/* Bump allocator used twice: once to size (base NULL), once to carve the buffer. Blocks start on cache lines so
 * the sweep's vector loads and stores never straddle one: offsets are multiples of ALIGN from a base that
 * hkd_mpc_create first rounds up to an ALIGN boundary, so the caller's buffer may have any alignment
 * (hkd_mpc_memory_size adds ALIGN bytes for that). */
enum { ALIGN = 64 };
typedef struct arena {
  char* base;
  size_t off;
  int overflow; /* the total would not fit a size_t (only a 32-bit size_t with N near HKD_MAX_HORIZON, or a
                   malformed model's work sizes); the sizing pass then reports 0 */
} arena;

/* n elements of elem bytes; the checks keep off + padding + ALIGN within a size_t */
static void* take_n(arena* a, size_t n, size_t elem) {
  const size_t room = SIZE_MAX - 2u * ALIGN;
  if (a->overflow || a->off > room || n > (room - a->off) / elem) {
    a->overflow = 1;
    return NULL;
  }
  size_t o = (a->off + (ALIGN - 1u)) & ~(size_t)(ALIGN - 1u);
  a->off = o + n * elem;
  return a->base ? (void*)(a->base + o) : NULL;
}
static void* take(arena* a, size_t bytes) { return take_n(a, bytes, 1); }
/* The element counts below are ints: N <= HKD_MAX_HORIZON keeps the largest, (N + 1) NU NX, far from INT_MAX. */
typedef char hkd_check_horizon[((long long)(HKD_MAX_HORIZON + 1) * NUX <= INT_MAX) ? 1 : -1];
#define TAKE_D(a, n) ((double*)take_n((a), (size_t)(n), sizeof(double)))

static void layout(arena* a, const hkd_model* m, int N, hkd_mpc* mpc) {
  hkd_mpc tmp;
  if (!mpc) mpc = &tmp; /* sizing pass: pointers are discarded */
  take(a, sizeof(hkd_mpc));
  mpc->contacts = (int*)take_n(a, (size_t)(N + 1) * NL, sizeof(int));
  mpc->touchdown = (unsigned char*)take(a, (size_t)N * NL);
  mpc->switches = (unsigned char*)take(a, (size_t)N);
  mpc->active = (int*)take_n(a, (size_t)N * NUMAX, sizeof(int));
  mpc->s = TAKE_D(a, (N + 1) * NL);
  mpc->refs = TAKE_D(a, (N + 1) * HKD_NREF);
  hkd_traj* tr[2] = {&mpc->nominal, &mpc->candidate};
  for (int i = 0; i < 2; ++i) {
    tr[i]->X = TAKE_D(a, (N + 1) * NX);
    tr[i]->U = TAKE_D(a, N * NU);
    tr[i]->Xpre = TAKE_D(a, N * NX);
    tr[i]->h = TAKE_D(a, N * NL);
  }
  mpc->kff = TAKE_D(a, N * NU);
  mpc->K = TAKE_D(a, (size_t)N * NUX);
  mpc->multiplier = TAKE_D(a, N * NL);
  mpc->penalty = TAKE_D(a, N * NL);
  mpc->plan_contacts = (int*)take_n(a, (size_t)(N + 1) * NL, sizeof(int));
  mpc->plan_X = TAKE_D(a, (N + 1) * NX);
  mpc->plan_U = TAKE_D(a, N * NU);
  mpc->plan_K = TAKE_D(a, (size_t)N * NUX);
  mpc->plan_kff = TAKE_D(a, N * NU);
  mpc->plan_multiplier = TAKE_D(a, N * NL);
  double** blocks[] = {&mpc->A, &mpc->B, &mpc->P, &mpc->lxx, &mpc->luu, &mpc->lux, &mpc->buu,
                       &mpc->hxx, &mpc->M, &mpc->MT, &mpc->VB, &mpc->vxx, &mpc->Qxx, &mpc->Vxx};
  for (size_t i = 0; i < sizeof blocks / sizeof blocks[0]; ++i) *blocks[i] = TAKE_D(a, NXX);
  double** vecs[] = {&mpc->lx, &mpc->lu, &mpc->vx, &mpc->Qx, &mpc->Qu, &mpc->step_kff, &mpc->xtmp, &mpc->Vx};
  for (size_t i = 0; i < sizeof vecs / sizeof vecs[0]; ++i) *vecs[i] = TAKE_D(a, NX);
  mpc->Quu = TAKE_D(a, NUMAX * NUMAX);
  mpc->L = TAKE_D(a, NUMAX * NUMAX);
  mpc->R = TAKE_D(a, NUMAX * NRS);
  mpc->hx = TAKE_D(a, NL * NX);
  mpc->casadi_arg = (const double**)take_n(a, (size_t)m->max_sz_arg + 1, sizeof(double*));
  mpc->casadi_res = (double**)take_n(a, (size_t)m->max_sz_res + 1, sizeof(double*));
  mpc->casadi_iwork = (int*)take_n(a, (size_t)m->max_sz_iw + 1, sizeof(int));
  mpc->casadi_work = TAKE_D(a, (size_t)m->max_sz_w + 1);
  mpc->nonzeros = TAKE_D(a, hkd_model_patterns(m, NULL) + 1);
}

size_t hkd_mpc_memory_size(const hkd_model* model, const hkd_settings* settings) {
  if (!model || !settings || !settings_valid(settings) || hkd_model_patterns(model, NULL) < 0) return 0;
  arena a = {NULL, 0, 0};
  layout(&a, model, settings->N, NULL);
  return a.overflow ? 0 : a.off + ALIGN; /* take leaves room for the ALIGN */
}

hkd_status hkd_mpc_create(const hkd_model* model, const hkd_settings* settings, void* buffer, size_t size,
                          hkd_mpc** out) {
  if (!model || !settings || !buffer || !out) return HKD_ERR_NULL_ARGUMENT;
  *out = NULL;
  if (!settings_valid(settings)) return HKD_ERR_INVALID_SETTINGS;
  if (hkd_model_patterns(model, NULL) < 0) return HKD_ERR_INVALID_MODEL;
  const size_t need = hkd_mpc_memory_size(model, settings);
  if (need == 0) return HKD_ERR_INVALID_SETTINGS; /* does not fit a size_t */
  char* base = (char*)buffer;
  const size_t pad = (ALIGN - ((uintptr_t)base & (ALIGN - 1u))) & (ALIGN - 1u);
  if (size < need || size - pad < need - ALIGN) return HKD_ERR_BUFFER_TOO_SMALL;
  base += pad;
  memset(base, 0, need - ALIGN);
  hkd_mpc* mpc = (hkd_mpc*)(void*)base;
  arena a = {base, 0, 0};
  layout(&a, model, settings->N, mpc);
  mpc->model = model;
  mpc->settings = *settings;
  mpc->N = settings->N;
  mpc->owned = NULL;
  const hkd_solver_variant* variant = &settings->variant;
  mpc->n_active = variant->eliminate_inactive ? NUA : NUMAX;
  mpc->generated_q = variant->generated_q_function && variant->eliminate_inactive && variant->sparse_kernels &&
                     hkd_model_has_all_modes(model, HKD_FN_Q_FUNCTION_0000);
  mpc->generated_stage = hkd_model_has_all_modes(model, HKD_FN_STAGE_0000);
  hkd_model_patterns(model, mpc);
  { /* output 5 of running_cost is lux */
    const int* sp = mpc->sparsity[HKD_FN_RUNNING_COST][5];
    mpc->lux_zero = sp && sp[2 + sp[1]] == 0;
  }
  hkd_status st = hkd_probe_patterns(mpc);
  if (st != HKD_SUCCESS) return st;
  *out = mpc;
  return HKD_SUCCESS;
}

hkd_status hkd_mpc_set_switches(const hkd_model* model, hkd_mpc* mpc, int use_feedback_warm_start,
                                int reuse_multipliers) {
  if (!model || !mpc) return HKD_ERR_NULL_ARGUMENT;
  if (model != mpc->model) return HKD_ERR_MODEL_MISMATCH;
  if (!is_flag(use_feedback_warm_start) || !is_flag(reuse_multipliers)) return HKD_ERR_INVALID_SETTINGS;
  mpc->settings.use_feedback_warm_start = use_feedback_warm_start;
  mpc->settings.reuse_multipliers = reuse_multipliers;
  return HKD_SUCCESS;
}

const hkd_settings* hkd_mpc_settings(const hkd_mpc* mpc) { return mpc ? &mpc->settings : NULL; }

static int all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

static int all_nonnegative(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!(v[i] >= 0.0)) return 0;
  return 1;
}

/* Check the problem, then copy it in; nothing is written unless every check passes. */
static hkd_status load_problem(hkd_mpc* mpc, const double* x, double t, const hkd_problem* p) {
  const int N = mpc->N;
  if (!x || !p || !p->contacts || !p->refs || !p->w || !p->w_terminal) return HKD_ERR_NULL_ARGUMENT;
  if (p->n_nodes != N + 1) return HKD_ERR_BAD_SCHEDULE;
  for (int i = 0; i < (N + 1) * NL; ++i)
    if (p->contacts[i] != 0 && p->contacts[i] != 1) return HKD_ERR_BAD_SCHEDULE;
  if (!isfinite(t) || !all_finite(x, NX) || !all_finite(p->refs, (N + 1) * HKD_NREF) ||
      !all_finite(p->w, HKD_NW) || !all_finite(p->w_terminal, HKD_NWT))
    return HKD_ERR_NONFINITE_INPUT;
  if (!all_nonnegative(p->w, HKD_NW) || !all_nonnegative(p->w_terminal, HKD_NWT)) return HKD_ERR_BAD_WEIGHTS;
  if (!hkd_finite_bounded(x, NX, mpc->settings.state_bound)) return HKD_ERR_DIVERGED; /* already beyond the bound */
  memcpy(mpc->contacts, p->contacts, sizeof(int) * (size_t)(N + 1) * NL);
  memcpy(mpc->refs, p->refs, sizeof(double) * (size_t)(N + 1) * HKD_NREF);
  memcpy(mpc->weights, p->w, sizeof mpc->weights);
  memcpy(mpc->terminal_weights, p->w_terminal, sizeof mpc->terminal_weights);
  for (int k = 0; k <= N; ++k)
    for (int j = 0; j < NL; ++j) mpc->s[NL * k + j] = (double)p->contacts[NL * k + j];
  for (int k = 0; k < N; ++k) {
    const int *c = p->contacts + NL * k, *cn = c + NL;
    mpc->switches[k] = 0;
    for (int j = 0; j < NL; ++j) {
      mpc->touchdown[NL * k + j] = (unsigned char)(c[j] == 0 && cn[j] == 1);
      if (c[j] != cn[j]) mpc->switches[k] = 1;
      /* active controls: the leg's GRF in stance, its joint-velocity command in swing */
      if (mpc->n_active == NUA)
        for (int i = 0; i < 3; ++i)
          mpc->active[NUA * k + 3 * j + i] = (c[j] ? HKD_U_GRF + 3 * j : HKD_U_JOINT_VELOCITY + 3 * j) + i;
    }
    if (mpc->n_active != NUA)
      for (int i = 0; i < NUMAX; ++i) mpc->active[NUMAX * k + i] = i;
  }
  return HKD_SUCCESS;
}

/* Zero the controls a mode cannot use (they are eliminated from the sweep). */
static void sanitize_controls(hkd_mpc* mpc) {
  if (mpc->n_active != NUA) return;
  for (int k = 0; k < mpc->N; ++k) {
    double* u = mpc->nominal.U + NU * k;
    const int* c = mpc->contacts + NL * k;
    for (int j = 0; j < NL; ++j)
      for (int i = 0; i < 3; ++i) {
        u[(c[j] ? HKD_U_JOINT_VELOCITY : HKD_U_GRF) + 3 * j + i] = 0.0;
      }
  }
}

/* Default first guess: per step, the stance GRFs closest to the eq. (4) reference that balance gravity with zero
 * moment about the CoM, contact points from the stance-foothold reference (foot-sphere centre minus r z).
 * lambda = lambda_ref + G^T (G G^T + eps I)^-1 (b - G lambda_ref), G = [I ...; [r_j]x ...] (6 x 12),
 * b = (0, 0, m g, 0, 0, 0). A plain eq. (4) guess pitches the body over when the footholds are not centred on the
 * CoM, and DDP's first rollout then starts far away (A1: into a worse local minimum). */
static void balanced_grf_guess(hkd_mpc* mpc) {
  const double r = mpc->model->foot_radius, mg = mpc->model->mass * HKD_GRAVITY;
  for (int k = 0; k < mpc->N; ++k) {
    const int* c = mpc->contacts + NL * k;
    const double* ref = mpc->refs + HKD_NREF * k;
    double* u = mpc->nominal.U + NU * k;
    double G[6 * 12], GG[36], e[6];
    memset(G, 0, sizeof G);
    int n = 0;
    for (int j = 0; j < NL; ++j) {
      if (!c[j]) continue;
      ++n;
      const double* foothold = ref + HKD_REF_FOOTHOLD + 3 * j; /* relative to the CoM */
      const double px = foothold[0], py = foothold[1], pz = foothold[2] - r;
      const double cross[3][3] = {{0, -pz, py}, {pz, 0, -px}, {-py, px, 0}};
      for (int a = 0; a < 3; ++a) {
        G[a + 6 * (3 * j + a)] = 1.0;
        for (int b = 0; b < 3; ++b) G[3 + a + 6 * (3 * j + b)] = cross[a][b];
      }
    }
    for (int i = 0; i < 12; ++i) u[HKD_U_GRF + i] = ref[HKD_REF_GRF + i];
    if (n == 0) continue;
    for (int a = 0; a < 6; ++a) {
      e[a] = a == 2 ? mg : 0.0;
      for (int i = 0; i < 12; ++i) e[a] -= G[a + 6 * i] * u[HKD_U_GRF + i];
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
      for (int a = 0; a < 6; ++a) u[HKD_U_GRF + i] += G[a + 6 * i] * e[a];
  }
}

static void publish(hkd_mpc* mpc, double t) {
  const int N = mpc->N;
  memcpy(mpc->plan_contacts, mpc->contacts, sizeof(int) * (size_t)(N + 1) * NL);
  memcpy(mpc->plan_X, mpc->nominal.X, sizeof(double) * (size_t)(N + 1) * NX);
  memcpy(mpc->plan_U, mpc->nominal.U, sizeof(double) * (size_t)N * NU);
  memcpy(mpc->plan_K, mpc->K, sizeof(double) * (size_t)N * NUX);
  memcpy(mpc->plan_kff, mpc->kff, sizeof(double) * (size_t)N * NU);
  memcpy(mpc->plan_multiplier, mpc->multiplier, sizeof(double) * (size_t)N * NL);
  memcpy(mpc->plan_Vx0, mpc->Vx0, sizeof mpc->plan_Vx0);
  mpc->plan_time = t;
  mpc->has_plan = 1;
}

static void fill_info(const hkd_mpc* mpc, hkd_solve_info* info, int status, int iters, int al, int lsf, double t0,
                      double tder, double tbwd, double tfwd) {
  if (!info) return;
  info->status = status;
  info->iterations = iters;
  info->al_updates = al;
  info->line_search_failures = lsf;
  info->cost = mpc->nominal.cost;
  info->merit = mpc->nominal.merit;
  info->max_violation = mpc->nominal.max_violation;
  info->regularization = fmax(mpc->regularization, mpc->regularization_step_max);
  info->regularization_retries = mpc->regularization_retries;
  info->solve_time = hkd_now_s() - t0;
  info->time_derivatives = tder;
  info->time_backward = tbwd - tder;
  info->time_forward = tfwd;
  info->flops_backward = mpc->flops;
}

/* One DDP iteration: backward sweep, line search, regularisation schedule. *converged: the merit change met the
 * relative tolerance tol_rel (or no descent direction is left). */
static hkd_status iterate(hkd_mpc* mpc, double tol_rel, int* converged, int* ls_failed, double* tder, double* tbwd,
                          double* tfwd) {
  const double m0 = mpc->nominal.merit;
  double t0 = hkd_now_s();
  hkd_status st = hkd_backward_sweep(mpc, tder);
  *tbwd += hkd_now_s() - t0;
  if (st != HKD_SUCCESS) return st;
  int accepted = 0;
  st = hkd_line_search(mpc, &accepted, tfwd);
  if (st != HKD_SUCCESS) return st;
  const double tol = tol_rel * (1.0 + fabs(m0));
  *ls_failed = !accepted;
  if (accepted) {
    mpc->regularization /= mpc->settings.reg_decrease;
    if (mpc->regularization < mpc->settings.reg_min) mpc->regularization = 0.0;
    *converged = fabs(mpc->nominal.merit - m0) <= tol;
  } else {
    /* no decrease: either at a stationary point or the model is poor -> damp more */
    *converged = -(mpc->expected_linear + 0.5 * mpc->expected_quadratic) <= tol;
    mpc->regularization = fmax(mpc->regularization * mpc->settings.reg_increase, mpc->settings.reg_floor);
    if (mpc->regularization > mpc->settings.reg_max) return HKD_ERR_REGULARIZATION;
  }
  return HKD_SUCCESS;
}

hkd_status hkd_mpc_init(const hkd_model* model, hkd_mpc* mpc, const double* x0, double t, const hkd_problem* p,
                        const double* u_guess, hkd_solve_info* info) {
  const double t_start = hkd_now_s();
  double tder = 0.0, tbwd = 0.0, tfwd = 0.0;
  if (!model || !mpc) return HKD_ERR_NULL_ARGUMENT;
  if (model != mpc->model) return HKD_ERR_MODEL_MISMATCH;
  const int N = mpc->N;
  if (u_guess && !all_finite(u_guess, N * NU)) return HKD_ERR_NONFINITE_INPUT;
  hkd_status st = load_problem(mpc, x0, t, p);
  if (st != HKD_SUCCESS) return st;
  mpc->regularization_retries = 0;

  memcpy(mpc->nominal.X, x0, sizeof(double) * NX);
  if (u_guess) {
    memcpy(mpc->nominal.U, u_guess, sizeof(double) * (size_t)N * NU);
  } else {
    memset(mpc->nominal.U, 0, sizeof(double) * (size_t)N * NU);
    balanced_grf_guess(mpc);
  }
  sanitize_controls(mpc);
  for (int i = 0; i < N * NL; ++i) {
    mpc->multiplier[i] = 0.0;
    mpc->penalty[i] = mpc->settings.sigma_init;
  }
  mpc->regularization = mpc->settings.reg_init;
  memset(mpc->K, 0, sizeof(double) * (size_t)N * NUX);
  memset(mpc->kff, 0, sizeof(double) * (size_t)N * NU);
  st = hkd_rollout(mpc, &mpc->nominal, &mpc->nominal, 0.0, 0);
  if (st != HKD_SUCCESS) {
    fill_info(mpc, info, st, 0, 0, 0, t_start, 0, 0, 0);
    return st;
  }
  int iters = 0, al = 0, lsf = 0, lsf_run = 0;
  hkd_status result = HKD_MAX_ITERATIONS;
  while (iters < mpc->settings.max_iterations) {
    int converged = 0, failed = 0;
    /* Inexact inner solves while a touchdown is violated, as in the bound-constrained Lagrangian method (Nocedal &
     * Wright, Numerical Optimization, 2nd ed., Alg. 17.4): the multipliers move sooner. The inner solve that ends
     * the loop meets cost_tolerance. */
    const int far = mpc->nominal.max_violation > mpc->settings.constraint_tolerance;
    const double tol =
        far ? fmax(mpc->settings.al_inner_tolerance, mpc->settings.cost_tolerance) : mpc->settings.cost_tolerance;
    st = iterate(mpc, tol, &converged, &failed, &tder, &tbwd, &tfwd);
    ++iters;
    if (st != HKD_SUCCESS) {
      fill_info(mpc, info, st, iters, al, lsf, t_start, tder, tbwd, tfwd);
      return st;
    }
    lsf += failed;
    lsf_run = failed ? lsf_run + 1 : 0;
    if (converged || lsf_run >= 3) {
      if (mpc->nominal.max_violation <= mpc->settings.constraint_tolerance) {
        if (far) continue; /* met only the loose tolerance: go on at cost_tolerance (the iteration cap still holds) */
        result = HKD_SUCCESS;
        break;
      }
      hkd_al_update(mpc);
      ++al;
      lsf_run = 0;
    }
  }
  publish(mpc, t);
  fill_info(mpc, info, result, iters, al, lsf, t_start, tder, tbwd, tfwd);
  return result;
}

hkd_status hkd_mpc_replan(const hkd_model* model, hkd_mpc* mpc, const double* x, double t, const hkd_problem* p,
                          hkd_solve_info* info) {
  const double t_start = hkd_now_s();
  double tder = 0.0, tbwd = 0.0, tfwd = 0.0;
  if (!model || !mpc) return HKD_ERR_NULL_ARGUMENT;
  if (model != mpc->model) return HKD_ERR_MODEL_MISMATCH;
  if (!mpc->has_plan) return HKD_ERR_NOT_INITIALIZED;
  const int N = mpc->N;
  if (!isfinite(t)) return HKD_ERR_NONFINITE_INPUT;
  if (t < mpc->plan_time - 1e-9) return HKD_ERR_BAD_TIME;
  hkd_status st = load_problem(mpc, x, t, p);
  if (st != HKD_SUCCESS) return st;
  mpc->regularization_retries = 0;

  /* Shift the published plan by the elapsed steps; the tail repeats the last step. */
  /* Bounded whatever t and dt are: a time just behind the plan (allowed up to 1e-9 s) with a tiny dt gives a
   * negative count, and a huge count does not fit an int. */
  double steps = floor((t - mpc->plan_time) / mpc->settings.dt + 0.5);
  const int sh = !(steps > 0.0) ? 0 : steps > N ? N : (int)steps;
  for (int k = 0; k < N; ++k) {
    const int src = k + sh < N ? k + sh : N - 1;
    memcpy(mpc->nominal.U + NU * k, mpc->plan_U + NU * src, sizeof(double) * NU);
    memcpy(mpc->K + NUX * (size_t)k, mpc->plan_K + NUX * (size_t)src, sizeof(double) * NUX);
    memcpy(mpc->kff + NU * k, mpc->plan_kff + NU * src, sizeof(double) * NU);
    for (int j = 0; j < NL; ++j) {
      const int i = NL * k + j;
      const int reuse = mpc->settings.reuse_multipliers && mpc->touchdown[i];
      mpc->multiplier[i] = reuse ? mpc->plan_multiplier[NL * src + j] : 0.0;
      mpc->penalty[i] = mpc->settings.sigma_init; /* Sec. V-B.2: the penalty restarts, the multipliers carry over */
    }
  }
  for (int k = 0; k <= N; ++k) {
    const int src = k + sh < N ? k + sh : N;
    memcpy(mpc->nominal.X + NX * k, mpc->plan_X + NX * src, sizeof(double) * NX);
  }
  /* A leg whose status differs from the shifted plan's: start a new GRF from eq. (4), drop stale gains. */
  const int* prev = mpc->plan_contacts;
  for (int k = 0; k < N; ++k) {
    const int src = k + sh < N ? k + sh : N - 1;
    double* u = mpc->nominal.U + NU * k;
    for (int j = 0; j < NL; ++j) {
      const int was = prev[NL * src + j], is = mpc->contacts[NL * k + j];
      if (is && !was)
        for (int i = 0; i < 3; ++i) u[HKD_U_GRF + 3 * j + i] = mpc->refs[HKD_NREF * k + HKD_REF_GRF + 3 * j + i];
      if (is != was) { /* the meaning of y_j changed (foothold <-> joint angles): drop the stale gains, both the
                        * leg's control rows and every control's response to y_j, whose x* means the other thing */
        double* Kk = mpc->K + NUX * (size_t)k;
        for (int i = 0; i < 3; ++i) {
          const int grf = HKD_U_GRF + 3 * j + i, joint_velocity = HKD_U_JOINT_VELOCITY + 3 * j + i;
          for (int c = 0; c < NX; ++c) Kk[grf + NU * c] = Kk[joint_velocity + NU * c] = 0.0;
          for (int r = 0; r < NU; ++r) Kk[r + NU * (HKD_X_FEET + 3 * j + i)] = 0.0;
        }
      }
    }
  }
  sanitize_controls(mpc);

  /* Warm start, eq. (11): u = u* + K (x - x*) from the measured state (or the plain u* without feedback). */
  memcpy(mpc->candidate.X, x, sizeof(double) * NX);
  if (!mpc->settings.use_feedback_warm_start) memset(mpc->K, 0, sizeof(double) * (size_t)N * NUX);
  /* keep the shifted nominal as the reference of the feedback rollout */
  st = hkd_rollout(mpc, &mpc->candidate, &mpc->nominal, 0.0, 0);
  if (st == HKD_ERR_DIVERGED && mpc->settings.use_feedback_warm_start) {
    /* eq. (11)'s feedback from a state far off the plan (a take-off that pitched the body 0.5 rad) threw the rollout
     * out of bounds: start from the plain shifted controls instead; the sweep computes new gains anyway */
    memset(mpc->K, 0, sizeof(double) * (size_t)N * NUX);
    st = hkd_rollout(mpc, &mpc->candidate, &mpc->nominal, 0.0, 0);
  }
  if (st != HKD_SUCCESS) {
    fill_info(mpc, info, st, 0, 0, 0, t_start, 0, 0, 0);
    return st;
  }
  {
    hkd_traj tmp = mpc->nominal;
    mpc->nominal = mpc->candidate;
    mpc->candidate = tmp;
  }
  mpc->regularization = mpc->settings.reg_init;
  int iters = 0, al = 0, lsf = 0;
  for (; iters < mpc->settings.replan_iterations;) {
    int converged = 0, failed = 0;
    st = iterate(mpc, mpc->settings.cost_tolerance, &converged, &failed, &tder, &tbwd, &tfwd);
    ++iters;
    if (st != HKD_SUCCESS) {
      fill_info(mpc, info, st, iters, al, lsf, t_start, tder, tbwd, tfwd);
      return st;
    }
    lsf += failed;
    hkd_al_update(mpc);
    ++al;
  }
  publish(mpc, t);
  fill_info(mpc, info, HKD_SUCCESS, iters, al, lsf, t_start, tder, tbwd, tfwd);
  return HKD_SUCCESS;
}

hkd_status hkd_mpc_get_plan(const hkd_model* model, const hkd_mpc* mpc, hkd_plan* plan) {
  if (!model || !mpc || !plan) return HKD_ERR_NULL_ARGUMENT;
  if (model != mpc->model) return HKD_ERR_MODEL_MISMATCH;
  if (!mpc->has_plan) return HKD_ERR_NOT_INITIALIZED;
  plan->N = mpc->N;
  plan->dt = mpc->settings.dt;
  plan->t0 = mpc->plan_time;
  plan->contacts = mpc->plan_contacts;
  plan->X = mpc->plan_X;
  plan->U = mpc->plan_U;
  plan->K = mpc->plan_K;
  plan->k_ff = mpc->plan_kff;
  plan->lambda_td = mpc->plan_multiplier;
  plan->Vx0 = mpc->plan_Vx0;
  return HKD_SUCCESS;
}
