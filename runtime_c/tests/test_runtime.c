/* test_runtime: C-level tests of the HS-DDP runtime, run plain and under ASan + UBSan (make test-c, make test-asan).
 * Builds a standing and a trot problem from the model alone, solves, replans along the plan with a perturbation, and
 * checks every error path leaves the published plan untouched.
 * One robot: -DHKD_MODEL_FN=a1_model. Several in one program: -D'HKD_MODEL_LIST=X(a1_model) X(mini_cheetah_model)',
 * linked against libhkd_runtime.a once plus every robot's model library; then two solvers of different robots also
 * run side by side. Exit status 0 when every check passes; each failed check prints one line. */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hkd_mpc.h"

#if defined(HKD_MODEL_LIST)
#define X(fn) const hkd_model* fn(void);
HKD_MODEL_LIST
#undef X
#elif defined(HKD_MODEL_FN)
const hkd_model* HKD_MODEL_FN(void);
#define HKD_MODEL_LIST X(HKD_MODEL_FN)
#else
#error "define HKD_MODEL_FN (e.g. -DHKD_MODEL_FN=a1_model) or HKD_MODEL_LIST"
#endif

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

enum { N = 50, NODES = N + 1 };

typedef struct problem_data {
  int contacts[NODES * HKD_NLEG];
  double refs[NODES * HKD_NREF];
  double w[HKD_NW], wt[HKD_NWT];
  double x0[HKD_NX];
  hkd_problem p;
} problem_data;

static void call(const hkd_model* m, int id, const double** in, double** out) {
  static double work[8192];
  static int iwork[512];
  const double* arg[16];
  double* res[16];
  for (int i = 0; i < m->fn[id].n_in; ++i) arg[i] = in[i];
  for (int i = 0; i < m->fn[id].n_out; ++i) res[i] = out[i];
  if (m->max_sz_w > 8192 || m->max_sz_iw > 512 || m->fn[id].eval(arg, res, iwork, work, 0)) {
    printf("FAIL: model function %s\n", m->fn[id].name);
    exit(2);
  }
}

/* The weights of this test: the authors' table, in the layout of hkd_model.h (HKD_W_*, HKD_WT_*), and the leg-limit
 * barrier off (weight 0, fractions 1: ours, not the authors'). */
static void weights(double* w, double* wt) {
  memset(w, 0, sizeof(double) * HKD_NW);
  memset(wt, 0, sizeof(double) * HKD_NWT);
  w[HKD_W_TORQUE_FRACTION] = w[HKD_W_REACH_FRACTION] = wt[HKD_WT_REACH_FRACTION] = 1.0;
  const double qb[12] = {5, 4, 1, 1, 1, 30, 0.2, 0.2, 0.2, 4, 1, 0.5};
  const double qbt[12] = {2, 1, 1, 1, 1, 20, 0.3, 0.3, 0.3, 1, 3, 1};
  const double qf[3] = {60, 20, 0}, qft[3] = {1200, 400, 0};
  for (int i = 0; i < 12; ++i) {
    w[HKD_W_BODY + i] = qb[i];
    wt[HKD_WT_BODY + i] = 20.0 * qbt[i];
  }
  for (int i = 0; i < 3; ++i) {
    w[HKD_W_JOINT + i] = 0.2;
    w[HKD_W_FOOTHOLD + i] = qf[i];
    w[HKD_W_GRF + i] = 0.2;
    w[HKD_W_JOINT_VELOCITY + i] = 0.1;
    wt[HKD_WT_JOINT + i] = 0.2;
    wt[HKD_WT_FOOTHOLD + i] = qft[i];
  }
  w[HKD_W_INACTIVE] = 1e-3;
}

/* trot: 0 = stand; else 5 steps four legs, then FR+RL and FL+RR for 25 steps each. */
static void make_problem(const hkd_model* m, int trot, problem_data* d) {
  double base[6] = {0, 0, 0, 0, 0, 0}, feet[12];
  const double* in[2] = {base, m->q_default};
  double* out[1] = {feet};
  call(m, HKD_FN_FOOT_POSITIONS, in, out);
  for (int k = 0; k < NODES; ++k)
    for (int j = 0; j < HKD_NLEG; ++j) {
      int s = 1;
      if (trot && k >= 5) s = ((k - 5) / 25) % 2 == 0 ? (j == 0 || j == 3) : (j == 1 || j == 2);
      d->contacts[HKD_NLEG * k + j] = s;
    }
  memset(d->x0, 0, sizeof d->x0);
  const int z = HKD_X_POSITION + 2;
  d->x0[z] = m->standing_height + m->com_in_trunk[2]; /* CoM height */
  for (int j = 0; j < HKD_NLEG; ++j)
    for (int i = 0; i < 3; ++i) d->x0[HKD_X_FEET + 3 * j + i] = (i == 2 ? d->x0[z] : 0.0) + feet[3 * j + i];
  for (int k = 0; k < NODES; ++k) {
    double* r = d->refs + HKD_NREF * k;
    double s[4];
    memset(r, 0, sizeof(double) * HKD_NREF);
    r[HKD_REF_BODY + z] = d->x0[z]; /* the body reference has the layout of x's first 12 entries */
    for (int i = 0; i < 12; ++i) {
      r[HKD_REF_JOINT + i] = m->q_default[i];
      r[HKD_REF_FOOTHOLD + i] = feet[i];
    }
    for (int j = 0; j < 4; ++j) s[j] = d->contacts[HKD_NLEG * k + j];
    const double* gin[1] = {s};
    double* gout[1] = {r + HKD_REF_GRF};
    call(m, HKD_FN_GRF_REFERENCE, gin, gout);
  }
  weights(d->w, d->wt);
  d->p.n_nodes = NODES;
  d->p.contacts = d->contacts;
  d->p.refs = d->refs;
  d->p.w = d->w;
  d->p.w_terminal = d->wt;
}

static int plan_equal(const hkd_plan* a, const double* X, const double* U, double t0) {
  return memcmp(a->X, X, sizeof(double) * NODES * HKD_NX) == 0 && memcmp(a->U, U, sizeof(double) * N * HKD_NU) == 0 &&
         a->t0 == t0;
}

static void solve_and_replan(const hkd_model* m, hkd_mpc* mpc, int trot) {
  static problem_data d;
  hkd_solve_info info;
  hkd_plan plan;
  make_problem(m, trot, &d);
  int st = hkd_mpc_init(m, mpc, d.x0, 0.0, &d.p, NULL, &info);
  CHECK(st == HKD_SUCCESS, "%s init: %s", trot ? "trot" : "stand", hkd_status_message(st));
  CHECK(info.iterations >= 1 && isfinite(info.cost), "iterations %d cost %g", info.iterations, info.cost);
  CHECK(hkd_mpc_get_plan(m, mpc, &plan) == HKD_SUCCESS, "get_plan");
  double x[HKD_NX];
  for (int step = 1; step <= 20; ++step) {
    memcpy(x, plan.X + HKD_NX, sizeof x); /* next planned state, perturbed */
    x[HKD_X_OMEGA] += 0.02 * ((step % 3) - 1);
    x[HKD_X_VELOCITY] += 0.01;
    st = hkd_mpc_replan(m, mpc, x, 0.01 * step, &d.p, &info);
    CHECK(st == HKD_SUCCESS, "replan %d: %s", step, hkd_status_message(st));
    CHECK(info.iterations == 3, "replan iterations %d", info.iterations);
    hkd_mpc_get_plan(m, mpc, &plan);
  }
}

static void error_paths(const hkd_model* m, hkd_mpc* mpc) {
  static problem_data d;
  static double X[NODES * HKD_NX], U[N * HKD_NU];
  hkd_plan plan;
  hkd_solve_info info;
  make_problem(m, 1, &d);
  CHECK(hkd_mpc_get_plan(m, mpc, &plan) == HKD_SUCCESS, "plan before error tests");
  memcpy(X, plan.X, sizeof X);
  memcpy(U, plan.U, sizeof U);
  const double t0 = plan.t0;
  double x[HKD_NX];
  memcpy(x, d.x0, sizeof x);
  x[HKD_X_POSITION + 1] = NAN;
  CHECK(hkd_mpc_replan(m, mpc, x, t0 + 0.01, &d.p, &info) == HKD_ERR_NONFINITE_INPUT, "NaN state");
  x[HKD_X_POSITION + 1] = INFINITY;
  CHECK(hkd_mpc_replan(m, mpc, x, t0 + 0.01, &d.p, &info) == HKD_ERR_NONFINITE_INPUT, "Inf state");
  x[HKD_X_POSITION + 1] = 0.0;
  CHECK(hkd_mpc_replan(m, mpc, x, NAN, &d.p, &info) == HKD_ERR_NONFINITE_INPUT, "NaN time");
  d.p.n_nodes = N;
  CHECK(hkd_mpc_replan(m, mpc, x, t0 + 0.01, &d.p, &info) == HKD_ERR_BAD_SCHEDULE, "short schedule");
  d.p.n_nodes = NODES;
  d.contacts[7] = 3;
  CHECK(hkd_mpc_replan(m, mpc, x, t0 + 0.01, &d.p, &info) == HKD_ERR_BAD_SCHEDULE, "flag 3");
  d.contacts[7] = 1;
  d.refs[100] = NAN;
  CHECK(hkd_mpc_replan(m, mpc, x, t0 + 0.01, &d.p, &info) == HKD_ERR_NONFINITE_INPUT, "NaN reference");
  d.refs[100] = 0.0;
  CHECK(hkd_mpc_replan(m, mpc, x, t0 - 1.0, &d.p, &info) == HKD_ERR_BAD_TIME, "time backwards");
  CHECK(hkd_mpc_replan(m, mpc, NULL, t0 + 0.01, &d.p, &info) == HKD_ERR_NULL_ARGUMENT, "NULL state");
  CHECK(hkd_mpc_replan(m, NULL, x, t0 + 0.01, &d.p, &info) == HKD_ERR_NULL_ARGUMENT, "NULL solver");
  hkd_model other = *m;
  CHECK(hkd_mpc_replan(&other, mpc, x, t0 + 0.01, &d.p, &info) == HKD_ERR_MODEL_MISMATCH, "other model");
  x[HKD_X_VELOCITY] = 1e5; /* beyond the state bound */
  CHECK(hkd_mpc_replan(m, mpc, x, t0 + 0.01, &d.p, &info) == HKD_ERR_DIVERGED, "divergence");
  hkd_mpc_get_plan(m, mpc, &plan);
  CHECK(plan_equal(&plan, X, U, t0), "an error changed the published plan");
}

static int plan_unchanged(const hkd_model* m, hkd_mpc* mpc, const double* X, const double* U, double t0) {
  hkd_plan plan;
  return hkd_mpc_get_plan(m, mpc, &plan) == HKD_SUCCESS && plan_equal(&plan, X, U, t0);
}

/* Problem inputs refused before anything is solved (each was accepted or misread before its check existed). */
static void input_checks(const hkd_model* m) {
  static problem_data d;
  static double X[NODES * HKD_NX], U[N * HKD_NU];
  hkd_settings s;
  hkd_settings_default(&s);
  hkd_mpc* mpc = NULL;
  hkd_solve_info info;
  hkd_plan plan;
  CHECK(hkd_mpc_new(m, &s, &mpc) == HKD_SUCCESS, "new");
  make_problem(m, 1, &d);
  CHECK(hkd_mpc_init(m, mpc, d.x0, 0.0, &d.p, NULL, &info) == HKD_SUCCESS, "init");
  hkd_mpc_get_plan(m, mpc, &plan);
  memcpy(X, plan.X, sizeof X);
  memcpy(U, plan.U, sizeof U);
  const double t0 = plan.t0;

  /* Negative weights: a cost unbounded below (a replan with every w = -1 returned SUCCESS, cost -336). */
  for (int i = 0; i < HKD_NW; ++i) d.w[i] = -1.0;
  hkd_status st = hkd_mpc_replan(m, mpc, d.x0, t0 + 0.01, &d.p, &info);
  CHECK(st == HKD_ERR_BAD_WEIGHTS, "replan with every w = -1: %s", hkd_status_message(st));
  weights(d.w, d.wt);
  d.w[HKD_W_GRF + 1] = -1e-9;
  st = hkd_mpc_replan(m, mpc, d.x0, t0 + 0.01, &d.p, &info);
  CHECK(st == HKD_ERR_BAD_WEIGHTS, "replan with one running weight -1e-9: %s", hkd_status_message(st));
  weights(d.w, d.wt);
  d.wt[HKD_WT_FOOTHOLD] = -5.0;
  st = hkd_mpc_init(m, mpc, d.x0, t0, &d.p, NULL, &info);
  CHECK(st == HKD_ERR_BAD_WEIGHTS, "init with a negative terminal weight: %s", hkd_status_message(st));
  weights(d.w, d.wt);
  d.w[3] = NAN; /* NaN and Inf stay ERR_NONFINITE_INPUT, checked first */
  st = hkd_mpc_replan(m, mpc, d.x0, t0 + 0.01, &d.p, &info);
  CHECK(st == HKD_ERR_NONFINITE_INPUT, "NaN weight: %s", hkd_status_message(st));
  d.w[3] = -INFINITY;
  st = hkd_mpc_replan(m, mpc, d.x0, t0 + 0.01, &d.p, &info);
  CHECK(st == HKD_ERR_NONFINITE_INPUT, "-Inf weight: %s", hkd_status_message(st));
  CHECK(plan_unchanged(m, mpc, X, U, t0), "a refused weight changed the published plan");
  weights(d.w, d.wt);

  /* A state already beyond settings.state_bound: a swing joint angle of 2e4 rad on a leg that touches down at the
   * end of step 0, so the reset map (foot position from the joint angles) brings x_1 back inside the bound and the
   * rollout's check of x_1..x_N never sees it. */
  {
    static problem_data e;
    make_problem(m, 0, &e);
    e.contacts[0] = 0; /* leg 0 in swing at node 0 only */
    for (int i = 0; i < 3; ++i) e.x0[HKD_X_FEET + i] = m->q_default[i];
    e.x0[HKD_X_FEET + 1] += 2.0 * s.state_bound;
    st = hkd_mpc_init(m, mpc, e.x0, t0, &e.p, NULL, &info);
    CHECK(st == HKD_ERR_DIVERGED, "init from a state beyond the bound: %s", hkd_status_message(st));
    st = hkd_mpc_replan(m, mpc, e.x0, t0 + 0.01, &e.p, &info);
    CHECK(st == HKD_ERR_DIVERGED, "replan from a state beyond the bound: %s", hkd_status_message(st));
    CHECK(plan_unchanged(m, mpc, X, U, t0), "a refused state changed the published plan");
  }

  /* set_switches: flags 0 or 1 only; a refusal changes nothing */
  const hkd_settings before = *hkd_mpc_settings(mpc);
  st = hkd_mpc_set_switches(m, mpc, 2, 1);
  CHECK(st == HKD_ERR_INVALID_SETTINGS, "set_switches(2, 1): %s", hkd_status_message(st));
  st = hkd_mpc_set_switches(m, mpc, 0, -1);
  CHECK(st == HKD_ERR_INVALID_SETTINGS, "set_switches(0, -1): %s", hkd_status_message(st));
  CHECK(memcmp(&before, hkd_mpc_settings(mpc), sizeof before) == 0, "a refused set_switches changed the settings");
  CHECK(hkd_mpc_set_switches(m, mpc, 0, 0) == HKD_SUCCESS, "set_switches(0, 0)");
  CHECK(hkd_mpc_settings(mpc)->use_feedback_warm_start == 0 && hkd_mpc_settings(mpc)->reuse_multipliers == 0,
        "switches not set");
  CHECK(hkd_mpc_set_switches(m, mpc, 1, 1) == HKD_SUCCESS, "set_switches(1, 1)");
  CHECK(plan_unchanged(m, mpc, X, U, t0), "set_switches changed the published plan");

  /* Huge times: the shift saturates at N and the published time is the call's */
  st = hkd_mpc_replan(m, mpc, d.x0, 1e300, &d.p, &info);
  CHECK(st == HKD_SUCCESS, "replan at t = 1e300: %s", hkd_status_message(st));
  st = hkd_mpc_replan(m, mpc, d.x0, DBL_MAX, &d.p, &info);
  CHECK(st == HKD_SUCCESS, "replan at t = DBL_MAX: %s", hkd_status_message(st));
  CHECK(hkd_mpc_get_plan(m, mpc, &plan) == HKD_SUCCESS && plan.t0 == DBL_MAX && isfinite(plan.t0 + N * plan.dt),
        "plan time at DBL_MAX");
  CHECK(hkd_mpc_replan(m, mpc, d.x0, 1e300, &d.p, &info) == HKD_ERR_BAD_TIME, "back from DBL_MAX to 1e300");
  hkd_mpc_free(mpc);
}

/* Settings outside their ranges (hkd_constants.h), each refused by hkd_mpc_memory_size and hkd_mpc_new. */
static void settings_checks(const hkd_model* m) {
  hkd_settings s;
  hkd_settings_default(&s);
#define BAD_SETTING(field, value)                                                                             \
  do {                                                                                                        \
    hkd_settings b = s;                                                                                       \
    hkd_mpc* p = NULL;                                                                                        \
    b.field = (value);                                                                                        \
    const hkd_status st_ = hkd_mpc_new(m, &b, &p);                                                            \
    CHECK(hkd_mpc_memory_size(m, &b) == 0 && st_ == HKD_ERR_INVALID_SETTINGS && p == NULL,                    \
          "%s = %s accepted (%s)", #field, #value, hkd_status_message(st_));                                  \
    hkd_mpc_free(p);                                                                                          \
  } while (0)
  BAD_SETTING(N, HKD_MAX_HORIZON + 1);
  BAD_SETTING(dt, 2.0 * HKD_MAX_DT);
  BAD_SETTING(dt, INFINITY);
  BAD_SETTING(max_iterations, HKD_MAX_ITERATIONS_LIMIT + 1);
  BAD_SETTING(replan_iterations, HKD_MAX_ITERATIONS_LIMIT + 1);
  BAD_SETTING(replan_iterations, 0);
  BAD_SETTING(state_bound, 10.0 * HKD_MAX_STATE_BOUND);
  BAD_SETTING(state_bound, INFINITY);
  BAD_SETTING(ground, 2.0 * HKD_DEFAULT_STATE_BOUND); /* beyond the state bound */
  BAD_SETTING(ground, NAN);
  BAD_SETTING(barrier_eps, INFINITY);
  BAD_SETTING(barrier_eps, -1.0);
  BAD_SETTING(sigma_init, 10.0 * HKD_MAX_PENALTY);
  BAD_SETTING(sigma_max, 10.0 * HKD_MAX_PENALTY);
  BAD_SETTING(sigma_growth, INFINITY);
  BAD_SETTING(sigma_growth, 0.5);
  BAD_SETTING(reg_init, INFINITY);
  BAD_SETTING(reg_min, INFINITY);
  BAD_SETTING(reg_increase, INFINITY);
  BAD_SETTING(reg_increase, 1.0 + 1e-12); /* 3e13 raises of mu from reg_floor to reg_max */
  BAD_SETTING(reg_decrease, INFINITY);
  BAD_SETTING(ls_min_step, 2.0);         /* no step length would be tried */
  BAD_SETTING(ls_min_step, 1e-302);      /* 1004 step lengths at ls_shrink 0.5 */
  BAD_SETTING(ls_shrink, 1.0 - 1e-15);   /* 1e16 step lengths */
  BAD_SETTING(ls_armijo, NAN);
  BAD_SETTING(cost_tolerance, 0.0);
  BAD_SETTING(exact_touchdown_hessian, 2);
  BAD_SETTING(use_feedback_warm_start, -1);
  BAD_SETTING(reuse_multipliers, 7);
  BAD_SETTING(variant.eliminate_inactive, 2);
  BAD_SETTING(variant.sparse_kernels, -1);
  BAD_SETTING(variant.generated_q_function, 3);
#undef BAD_SETTING
  /* the bounds themselves are valid (sized only: no allocation) */
  hkd_settings edge = s;
  edge.N = HKD_MAX_HORIZON;
  edge.dt = HKD_MAX_DT;
  edge.max_iterations = edge.replan_iterations = HKD_MAX_ITERATIONS_LIMIT;
  edge.state_bound = HKD_MAX_STATE_BOUND;
  edge.sigma_init = edge.sigma_max = HKD_MAX_PENALTY;
  edge.ls_min_step = 1.0;
  const size_t big = hkd_mpc_memory_size(m, &edge);
  edge.N = HKD_MAX_HORIZON / 2;
  const size_t half = hkd_mpc_memory_size(m, &edge);
  CHECK(big > half && half > 0 && big - half > (size_t)(HKD_MAX_HORIZON / 2) * HKD_NU * HKD_NX * sizeof(double),
        "memory size at the horizon bound: %zu (half: %zu)", big, half);

  /* A model table whose work sizes do not fit the layout (max_sz + 1 overflowed an int) */
  hkd_model broken = *m;
  broken.max_sz_w = INT_MAX;
  hkd_mpc* p = NULL;
  CHECK(hkd_mpc_memory_size(&broken, &s) == 0, "memory size with max_sz_w = INT_MAX");
  CHECK(hkd_mpc_new(&broken, &s, &p) == HKD_ERR_INVALID_MODEL && p == NULL, "new with max_sz_w = INT_MAX");
  broken = *m;
  broken.max_sz_iw = -1;
  CHECK(hkd_mpc_new(&broken, &s, &p) == HKD_ERR_INVALID_MODEL && p == NULL, "new with max_sz_iw = -1");
}

static void test_model(const hkd_model* m) {
  hkd_settings s;
  hkd_settings_default(&s);

  /* settings and buffer checks */
  hkd_settings bad = s;
  bad.dt = -0.01;
  CHECK(hkd_mpc_memory_size(m, &bad) == 0, "negative dt sized");
  hkd_mpc* mpc = NULL;
  CHECK(hkd_mpc_new(m, &bad, &mpc) == HKD_ERR_INVALID_SETTINGS && mpc == NULL, "negative dt accepted");
  bad = s;
  bad.N = 0;
  CHECK(hkd_mpc_new(m, &bad, &mpc) == HKD_ERR_INVALID_SETTINGS, "N = 0 accepted");
  const size_t size = hkd_mpc_memory_size(m, &s);
  CHECK(size > 0, "memory size");
  char* buffer = malloc(size);
  CHECK(hkd_mpc_create(m, &s, buffer, size - 64, &mpc) == HKD_ERR_BUFFER_TOO_SMALL, "small buffer accepted");
  /* caller buffer at an odd address: the solver aligns itself and still fits in hkd_mpc_memory_size() bytes */
  char* big = malloc(size + 16);
  CHECK(hkd_mpc_create(m, &s, big + 1, size + 15, &mpc) == HKD_SUCCESS, "odd buffer");
  solve_and_replan(m, mpc, 0);
  free(big);
  CHECK(hkd_mpc_create(m, &s, buffer, size, &mpc) == HKD_SUCCESS, "caller buffer");
  hkd_plan plan;
  CHECK(hkd_mpc_get_plan(m, mpc, &plan) == HKD_ERR_NOT_INITIALIZED, "plan before init");
  solve_and_replan(m, mpc, 1);
  error_paths(m, mpc);
  free(buffer);

  CHECK(hkd_mpc_new(m, &s, &mpc) == HKD_SUCCESS, "new");
  solve_and_replan(m, mpc, 1);
  hkd_mpc_free(mpc);
  hkd_mpc_free(NULL);

  /* A replan time just behind the plan with a tiny dt: the shift is bounded (it was -500 steps, read before
   * the plan arrays). The state is the plan's own first node, so the replan itself is well posed. */
  hkd_settings tiny = s;
  tiny.dt = 1e-12;
  CHECK(hkd_mpc_new(m, &tiny, &mpc) == HKD_SUCCESS, "new, dt = 1e-12");
  {
    static problem_data d;
    hkd_solve_info info;
    make_problem(m, 0, &d);
    hkd_status st = hkd_mpc_init(m, mpc, d.x0, 0.0, &d.p, NULL, &info);
    CHECK(st == HKD_SUCCESS || st == HKD_MAX_ITERATIONS, "init, dt = 1e-12: %s", hkd_status_message(st));
    st = hkd_mpc_replan(m, mpc, d.x0, -5e-10, &d.p, &info);
    CHECK(st == HKD_SUCCESS, "replan 5e-10 s behind, dt = 1e-12: %s", hkd_status_message(st));
  }
  hkd_mpc_free(mpc);

  input_checks(m);
  settings_checks(m);
  printf("%s: %s (%d failures so far)\n", m->name, failures ? "FAILED" : "ok", failures);
}

/* Two robots' solvers alive at once in one program, replanning in turn. */
static void side_by_side(const hkd_model* a, const hkd_model* b) {
  static problem_data da, db;
  hkd_settings s;
  hkd_settings_default(&s);
  hkd_mpc *ma = NULL, *mb = NULL;
  hkd_solve_info info;
  CHECK(hkd_mpc_new(a, &s, &ma) == HKD_SUCCESS && hkd_mpc_new(b, &s, &mb) == HKD_SUCCESS, "two solvers");
  make_problem(a, 1, &da);
  make_problem(b, 1, &db);
  CHECK(hkd_mpc_init(a, ma, da.x0, 0.0, &da.p, NULL, &info) == HKD_SUCCESS, "%s init", a->name);
  CHECK(hkd_mpc_init(b, mb, db.x0, 0.0, &db.p, NULL, &info) == HKD_SUCCESS, "%s init", b->name);
  CHECK(hkd_mpc_replan(a, mb, da.x0, 0.01, &da.p, &info) == HKD_ERR_MODEL_MISMATCH, "crossed model accepted");
  for (int k = 1; k <= 5; ++k) {
    CHECK(hkd_mpc_replan(a, ma, da.x0, 0.01 * k, &da.p, &info) == HKD_SUCCESS, "%s replan %d", a->name, k);
    CHECK(hkd_mpc_replan(b, mb, db.x0, 0.01 * k, &db.p, &info) == HKD_SUCCESS, "%s replan %d", b->name, k);
  }
  hkd_mpc_free(ma);
  hkd_mpc_free(mb);
  printf("%s + %s side by side: %s\n", a->name, b->name, failures ? "FAILED" : "ok");
}

int main(void) {
#define X(fn) fn,
  const hkd_model* (*const models[])(void) = {HKD_MODEL_LIST};
#undef X
  const int n = (int)(sizeof models / sizeof models[0]);
  for (int i = 0; i < n; ++i) test_model(models[i]());
  for (int i = 0; i + 1 < n; ++i) side_by_side(models[i](), models[i + 1]());
  for (int i = 0; i < HKD_STATUS_COUNT; ++i) CHECK(strcmp(hkd_status_message(i), "unknown status") != 0, "%d", i);
  CHECK(strcmp(hkd_status_message(HKD_STATUS_COUNT), "unknown status") == 0, "out of range");
  printf("%s (%d failures)\n", failures ? "FAILED" : "ok", failures);
  return failures ? 1 : 0;
}
