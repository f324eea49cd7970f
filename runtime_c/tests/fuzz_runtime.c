/* fuzz_runtime: seeded random-input driver of the runtime's C API (make fuzz; built with ASan + UBSan, linked with
 * one robot's model: -DHKD_MODEL_FN=a1_model).
 *
 *   fuzz_runtime SEED COUNT [FIRST]   runs inputs FIRST .. FIRST+COUNT-1 (FIRST defaults to 0) of seed SEED
 *
 * Input i draws everything from its own generator (seeded by SEED and i), so one input replays alone with
 * `fuzz_runtime SEED 1 i`; FUZZ_VERBOSE=1 in the environment prints every call. An input is random settings (mostly
 * valid, sometimes fields set to 0, negative, NaN, Inf, huge or tiny values), a solver (hkd_mpc_new, or
 * hkd_mpc_create in a buffer of exactly the claimed size at an odd address, sometimes too small or NULL) of the
 * model or of a copy without its per-mode stage_ / q_function_ functions (the general paths), and a sequence of
 * calls (init, replan, get_plan, set_switches, ...) on random problems: near a standing or stepping
 * problem built from the model, or with a wrong node count, junk contact flags, NaN/Inf/huge/negative references,
 * weights or states, NULL pointers, a foreign model, odd times. Caller arrays are allocated at exactly the size
 * the problem declares, so any read beyond them is an ASan error.
 *
 * Checked after every call: the status is one of hkd_status (and one the call may return); an input known to be
 * invalid (NaN, negative weight, wrong node count, ...) is refused; on an error the published plan is byte-identical
 * to the copy taken before the call (and an error never publishes a first plan); on success the plan is finite, has
 * the solver's N and dt, the call's time and the problem's schedule. The sanitizers abort on any memory error or
 * undefined behaviour. Each failed check prints one line; the exit status is 1 if any failed. The last line counts
 * the statuses returned. */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hkd_mpc.h"

#ifndef HKD_MODEL_FN
#error "define HKD_MODEL_FN (e.g. -DHKD_MODEL_FN=a1_model)"
#endif
const hkd_model* HKD_MODEL_FN(void);

/* ---- random numbers ----------------------------------------------------------------------------------------------- */
typedef struct rng {
  uint64_t s;
} rng;

static uint64_t next_u64(rng* r) { /* splitmix64 */
  uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
static double uni(rng* r) { return (double)(next_u64(r) >> 11) * (1.0 / 9007199254740992.0); }
static int chance(rng* r, double p) { return uni(r) < p; }
static int irange(rng* r, int lo, int hi) { return lo + (int)(next_u64(r) % (uint64_t)(hi - lo + 1)); }
static double urange(rng* r, double lo, double hi) { return lo + (hi - lo) * uni(r); }

static const double junk_doubles[] = {NAN,     INFINITY, -INFINITY, 0.0,     -0.0,   -1.0,     -1e-3,  1e300,
                                      -1e300,  DBL_MAX,  -DBL_MAX,  1e-300,  DBL_MIN, 5e-324,  1e10,   -1e10,
                                      0.5,     2.0,      1e-9,      1.0,     1e8,    1e6,      1e20,   -DBL_MIN,
                                      1.0 - 1e-16, 1.0 + 1e-15};
static double junk_double(rng* r) {
  return junk_doubles[next_u64(r) % (sizeof junk_doubles / sizeof junk_doubles[0])];
}
static const int junk_ints[] = {0, -1, 1, 2, 3, INT_MAX, INT_MIN, INT_MAX - 1, 100001, -100000, 255, 1000000};
static int junk_int(rng* r) { return junk_ints[next_u64(r) % (sizeof junk_ints / sizeof junk_ints[0])]; }

/* ---- bookkeeping -------------------------------------------------------------------------------------------------- */
static long counts[HKD_STATUS_COUNT + 1]; /* last: values outside the enum */
static long n_fail = 0, n_calls = 0;
static uint64_t g_seed;
static long g_input;
static int verbose = 0;

#define CHECK(cond, ...)                                                                             \
  do {                                                                                               \
    if (!(cond)) {                                                                                   \
      ++n_fail;                                                                                      \
      if (n_fail <= 50) {                                                                            \
        printf("FAIL seed %llu input %ld, line %d: %s: ", (unsigned long long)g_seed, g_input, __LINE__, \
               #cond);                                                                               \
        printf(__VA_ARGS__);                                                                         \
        printf("\n");                                                                                \
        fflush(stdout);                                                                              \
      }                                                                                              \
    }                                                                                                \
  } while (0)

static const char* const status_names[] = {
    [HKD_SUCCESS] = "SUCCESS", [HKD_MAX_ITERATIONS] = "MAX_ITERATIONS", [HKD_ERR_NULL_ARGUMENT] = "ERR_NULL_ARGUMENT",
    [HKD_ERR_INVALID_SETTINGS] = "ERR_INVALID_SETTINGS", [HKD_ERR_BUFFER_TOO_SMALL] = "ERR_BUFFER_TOO_SMALL",
    [HKD_ERR_OUT_OF_MEMORY] = "ERR_OUT_OF_MEMORY", [HKD_ERR_MODEL_MISMATCH] = "ERR_MODEL_MISMATCH",
    [HKD_ERR_BAD_SCHEDULE] = "ERR_BAD_SCHEDULE", [HKD_ERR_NONFINITE_INPUT] = "ERR_NONFINITE_INPUT",
    [HKD_ERR_NOT_INITIALIZED] = "ERR_NOT_INITIALIZED", [HKD_ERR_BAD_TIME] = "ERR_BAD_TIME",
    [HKD_ERR_MODEL_EVAL] = "ERR_MODEL_EVAL", [HKD_ERR_REGULARIZATION] = "ERR_REGULARIZATION",
    [HKD_ERR_DIVERGED] = "ERR_DIVERGED", [HKD_ERR_INVALID_MODEL] = "ERR_INVALID_MODEL",
    [HKD_ERR_BAD_WEIGHTS] = "ERR_BAD_WEIGHTS", [HKD_ERR_BAD_MOTION] = "ERR_BAD_MOTION"};
typedef char check_status_names[(sizeof status_names / sizeof status_names[0] == HKD_STATUS_COUNT) ? 1 : -1];

static int valid_status(int st) { return st >= 0 && st < HKD_STATUS_COUNT; }
static void count(const char* what, int st) {
  ++n_calls;
  counts[valid_status(st) ? st : HKD_STATUS_COUNT]++;
  CHECK(valid_status(st), "%s returned %d", what, st);
  CHECK(hkd_status_message(st) != NULL, "message NULL");
  if (verbose) printf("  %s -> %s\n", what, valid_status(st) ? status_names[st] : "?");
}

static void* xmalloc(size_t n) {
  void* p = malloc(n ? n : 1);
  if (!p) {
    printf("fuzz_runtime: out of memory\n");
    exit(2);
  }
  return p;
}

/* ---- the model's standing problem (as runtime_c/tests/test_runtime.c builds it) ---------------------------------- */
static const hkd_model* model;
static const hkd_model* cur_model; /* the solver's: the model, or one of the copies below */
static hkd_model reduced[3];       /* without stage_<mode>, without q_function_<mode>, without both: the general
                                      functions and the hand-written kernels serve */
static hkd_model flaky_model;      /* every function wrapped: the call after fail_countdown more fails */

/* The wrappers of flaky_model: function id i calls the model's function i, or returns 1 (as a CasADi function
 * does on an error) when the countdown runs out. */
static hkd_eval_fn original_eval[64];
static long fail_countdown = -1; /* < 0: never fail */
static int flaky(int id, const double** arg, double** res, int* iw, double* w, int mem) {
  if (fail_countdown >= 0 && fail_countdown-- == 0) return 1;
  return original_eval[id](arg, res, iw, w, mem);
}
#define W(i, k)                                                                 \
  static int flaky_##i##_##k(const double** a, double** r, int* iw, double* w, int m) { \
    return flaky(8 * i + k, a, r, iw, w, m);                                    \
  }
#define W8(i) W(i, 0) W(i, 1) W(i, 2) W(i, 3) W(i, 4) W(i, 5) W(i, 6) W(i, 7)
W8(0) W8(1) W8(2) W8(3) W8(4) W8(5) W8(6) W8(7)
#undef W
#define W(i, k) flaky_##i##_##k,
static const hkd_eval_fn flaky_fn[64] = {W8(0) W8(1) W8(2) W8(3) W8(4) W8(5) W8(6) W8(7)};
#undef W
#undef W8
typedef char check_flaky_count[(HKD_FN_COUNT <= 64) ? 1 : -1];
static double stand_x[HKD_NX], feet[12], grf_ref[HKD_NMODE][12], w_base[HKD_NW], wt_base[HKD_NWT], com_height;

static void call(int id, const double** in, double** out) {
  static double work[8192];
  static int iwork[512];
  const double* arg[16];
  double* res[16];
  for (int i = 0; i < model->fn[id].n_in; ++i) arg[i] = in[i];
  for (int i = 0; i < model->fn[id].n_out; ++i) res[i] = out[i];
  if (model->max_sz_w > 8192 || model->max_sz_iw > 512 || model->fn[id].eval(arg, res, iwork, work, 0)) {
    printf("fuzz_runtime: model function %s failed\n", model->fn[id].name);
    exit(2);
  }
}

static void setup_model(void) {
  model = HKD_MODEL_FN();
  double base[6] = {0, 0, 0, 0, 0, 0};
  const double* in[2] = {base, model->q_default};
  double* out[1] = {feet};
  call(HKD_FN_FOOT_POSITIONS, in, out);
  const int z = HKD_X_POSITION + 2;
  com_height = model->standing_height + model->com_in_trunk[2];
  memset(stand_x, 0, sizeof stand_x);
  stand_x[z] = com_height;
  for (int j = 0; j < HKD_NLEG; ++j)
    for (int i = 0; i < 3; ++i) stand_x[HKD_X_FEET + 3 * j + i] = (i == 2 ? com_height : 0.0) + feet[3 * j + i];
  for (int m = 0; m < HKD_NMODE; ++m) {
    double s[4];
    for (int j = 0; j < 4; ++j) s[j] = (m >> j) & 1;
    const double* gin[1] = {s};
    double* gout[1] = {grf_ref[m]};
    call(HKD_FN_GRF_REFERENCE, gin, gout);
  }
  const double qb[12] = {5, 4, 1, 1, 1, 30, 0.2, 0.2, 0.2, 4, 1, 0.5};
  const double qbt[12] = {2, 1, 1, 1, 1, 20, 0.3, 0.3, 0.3, 1, 3, 1};
  const double qf[3] = {60, 20, 0}, qft[3] = {1200, 400, 0};
  for (int i = 0; i < 12; ++i) {
    w_base[HKD_W_BODY + i] = qb[i];
    wt_base[HKD_WT_BODY + i] = 20.0 * qbt[i];
  }
  for (int i = 0; i < 3; ++i) {
    w_base[HKD_W_JOINT + i] = 0.2;
    w_base[HKD_W_FOOTHOLD + i] = qf[i];
    w_base[HKD_W_GRF + i] = 0.2;
    w_base[HKD_W_JOINT_VELOCITY + i] = 0.1;
    wt_base[HKD_WT_JOINT + i] = 0.2;
    wt_base[HKD_WT_FOOTHOLD + i] = qft[i];
  }
  w_base[HKD_W_INACTIVE] = 1e-3;
  flaky_model = *model;
  for (int i = 0; i < HKD_FN_COUNT; ++i) {
    original_eval[i] = model->fn[i].eval;
    if (original_eval[i]) flaky_model.fn[i].eval = flaky_fn[i];
  }
  for (int v = 0; v < 3; ++v) {
    reduced[v] = *model;
    for (int i = 0; i < HKD_NMODE; ++i) {
      if (v != 1) reduced[v].fn[HKD_FN_STAGE_0000 + i].eval = NULL;
      if (v != 0) reduced[v].fn[HKD_FN_Q_FUNCTION_0000 + i].eval = NULL;
    }
  }
}

/* ---- settings ----------------------------------------------------------------------------------------------------- */
typedef struct field {
  size_t off;
  int is_int;
  int kind; /* how an injected value is judged: see settings_surely_invalid */
} field;
enum { K_POSITIVE, K_NONNEG, K_ANY_FINITE, K_COUNT_N, K_COUNT_ITER, K_FLAG, K_GE1, K_UNIT };
#define F(name, isint, kind) {offsetof(hkd_settings, name), isint, kind}
static const field fields[] = {
    F(N, 1, K_COUNT_N),
    F(dt, 0, K_POSITIVE),
    F(ground, 0, K_ANY_FINITE),
    F(barrier_eps, 0, K_NONNEG),
    F(barrier_delta, 0, K_POSITIVE),
    F(max_iterations, 1, K_COUNT_ITER),
    F(replan_iterations, 1, K_COUNT_ITER),
    F(cost_tolerance, 0, K_POSITIVE),
    F(al_inner_tolerance, 0, K_POSITIVE),
    F(constraint_tolerance, 0, K_POSITIVE),
    F(sigma_init, 0, K_POSITIVE),
    F(sigma_growth, 0, K_GE1),
    F(sigma_max, 0, K_POSITIVE),
    F(penalty_threshold, 0, K_POSITIVE),
    F(reg_init, 0, K_NONNEG),
    F(reg_min, 0, K_NONNEG),
    F(reg_floor, 0, K_POSITIVE),
    F(reg_max, 0, K_POSITIVE),
    F(reg_increase, 0, K_GE1),
    F(reg_decrease, 0, K_GE1),
    F(ls_shrink, 0, K_UNIT),
    F(ls_min_step, 0, K_POSITIVE),
    F(ls_armijo, 0, K_UNIT),
    F(state_bound, 0, K_POSITIVE),
    F(exact_touchdown_hessian, 1, K_FLAG),
    F(use_feedback_warm_start, 1, K_FLAG),
    F(reuse_multipliers, 1, K_FLAG),
    F(variant.eliminate_inactive, 1, K_FLAG),
    F(variant.sparse_kernels, 1, K_FLAG),
    F(variant.generated_q_function, 1, K_FLAG),
};
#undef F
enum { NFIELDS = (int)(sizeof fields / sizeof fields[0]) };

/* 1 if the value put into a field violates a rule any reading of docs/c-api.md implies (the library may refuse
 * more: this is the part the driver can judge without re-implementing the checks). */
static int surely_invalid(const field* f, double v, int iv) {
  if (f->is_int) {
    if (f->kind == K_FLAG) return iv != 0 && iv != 1;
    if (f->kind == K_COUNT_N) return iv < 1 || iv > HKD_MAX_HORIZON;
    return iv < 1 || iv > HKD_MAX_ITERATIONS_LIMIT;
  }
  if (!isfinite(v)) return 1;
  switch (f->kind) {
    case K_POSITIVE: return !(v > 0.0);
    case K_NONNEG: return !(v >= 0.0);
    case K_GE1: return !(v >= 1.0);
    case K_UNIT: return !(v >= 0.0 && v < 1.0);
    default: return 0;
  }
}

/* Random settings; *bad: a field surely out of range; *costly: valid but too slow for a fuzz input (only sized). */
static void random_settings(rng* r, hkd_settings* s, int* bad) {
  hkd_settings_default(s);
  *bad = 0;
  const double u = uni(r);
  s->N = u < 0.78 ? irange(r, 1, 4) : u < 0.93 ? irange(r, 5, 12) : u < 0.985 ? irange(r, 13, 24) : 50;
  s->max_iterations = chance(r, 0.7) ? irange(r, 1, 2) : irange(r, 3, 5);
  s->replan_iterations = chance(r, 0.8) ? 1 : irange(r, 2, 3);
  if (chance(r, 0.3)) s->dt = urange(r, 0.002, 0.05);
  if (chance(r, 0.03)) { /* tiny steps: the replan shift (t - t0) / dt overflows */
    const double tiny[] = {1e-9, 1e-12, 1e-300, DBL_MIN, 5e-324};
    s->dt = tiny[irange(r, 0, 4)];
  }
  if (chance(r, 0.1)) s->ground = urange(r, -0.05, 0.05);
  if (chance(r, 0.1)) s->exact_touchdown_hessian = 1;
  if (chance(r, 0.1)) s->use_feedback_warm_start = 0;
  if (chance(r, 0.1)) s->reuse_multipliers = 0;
  if (chance(r, 0.08)) s->variant.eliminate_inactive = 0;
  if (chance(r, 0.08)) s->variant.sparse_kernels = 0;
  if (chance(r, 0.1)) s->variant.generated_q_function = 0;
  if (chance(r, 0.05)) s->reg_init = urange(r, 0.0, 1.0);
  if (chance(r, 0.05)) s->cost_tolerance = 1e-12;
  if (chance(r, 0.3)) { /* mutate 1 to 3 fields */
    const int n = irange(r, 1, 3);
    for (int i = 0; i < n; ++i) {
      const field* f = &fields[irange(r, 0, NFIELDS - 1)];
      char* p = (char*)s + f->off;
      if (f->is_int) {
        int v = junk_int(r);
        memcpy(p, &v, sizeof v);
        if (verbose) printf(" settings field at %zu = %d\n", f->off, v);
      } else {
        double v = chance(r, 0.2) ? *(double*)(void*)p * urange(r, 0.1, 10.0) : junk_double(r);
        memcpy(p, &v, sizeof v);
        if (verbose) printf(" settings field at %zu = %.17g\n", f->off, v);
      }
    }
  }
  for (int i = 0; i < NFIELDS; ++i) { /* judged on the final values (a field may be hit twice) */
    int iv = 0;
    double v = 0.0;
    if (fields[i].is_int) memcpy(&iv, (char*)s + fields[i].off, sizeof iv);
    else memcpy(&v, (char*)s + fields[i].off, sizeof v);
    *bad |= surely_invalid(&fields[i], v, iv);
  }
}

/* ---- problems ----------------------------------------------------------------------------------------------------- */
typedef struct problem {
  int N;       /* the solver's */
  int rows;    /* rows allocated for contacts and refs */
  int* contacts;
  double *refs, *w, *wt, *x, *u_guess;
  hkd_problem p;
  int bad;     /* surely refused */
  int bad_guess; /* u_guess has NaN or Inf: init refuses it */
  int null_problem, null_x;
} problem;

static void free_problem(problem* q) {
  free(q->contacts);
  free(q->refs);
  free(q->w);
  free(q->wt);
  free(q->x);
  free(q->u_guess);
  memset(q, 0, sizeof *q);
}

static void random_schedule(rng* r, int* c, int rows) {
  const int kind = irange(r, 0, 4);
  const int period = irange(r, 2, 12), offset = irange(r, 0, 11);
  int phase[4];
  for (int j = 0; j < 4; ++j) phase[j] = irange(r, 0, period - 1);
  if (kind == 1) { /* trot: FR+RL, FL+RR */
    phase[0] = phase[3] = 0;
    phase[1] = phase[2] = period / 2;
  }
  for (int k = 0; k < rows; ++k)
    for (int j = 0; j < 4; ++j) {
      int s = 1;
      switch (kind) {
        case 0: s = 1; break;                                                               /* stand */
        case 1: case 2: s = k < offset ? 1 : ((k - offset + phase[j]) % period) < (period + 1) / 2; break; /* gait */
        case 3: s = k == 0 ? (int)chance(r, 0.8) : (chance(r, 0.8) ? c[4 * (k - 1) + j] : !c[4 * (k - 1) + j]);
          break; /* random switching */
        default: s = (k / period) % 2 == 0; break; /* all legs together: pronk with flight */
      }
      c[4 * k + j] = s;
    }
}

/* A problem for a solver of N steps, near the model's standing problem, with occasional junk. */
static void random_problem(rng* r, int N, double state_bound, problem* q) {
  memset(q, 0, sizeof *q);
  q->N = N;
  const int nodes = N + 1;
  int n_nodes = nodes;
  if (chance(r, 0.05)) {
    const int choices[] = {N, N + 2, 0, -1, INT_MAX, INT_MIN, 1};
    n_nodes = choices[irange(r, 0, 6)];
    if (n_nodes != nodes) q->bad = 1;
  }
  /* the caller's arrays hold exactly the rows it declares (at most N + 2; none for a junk count) */
  q->rows = n_nodes >= 1 && n_nodes <= nodes + 1 ? n_nodes : nodes;
  q->contacts = xmalloc(sizeof(int) * (size_t)q->rows * HKD_NLEG);
  q->refs = xmalloc(sizeof(double) * (size_t)q->rows * HKD_NREF);
  q->w = xmalloc(sizeof(double) * HKD_NW);
  q->wt = xmalloc(sizeof(double) * HKD_NWT);
  q->x = xmalloc(sizeof(double) * HKD_NX);
  random_schedule(r, q->contacts, q->rows);
  const double speed = chance(r, 0.5) ? urange(r, -1.0, 1.0) : 0.0;
  const double noise = chance(r, 0.7) ? 0.0 : urange(r, 0.0, 0.05);
  for (int k = 0; k < q->rows; ++k) {
    double* ref = q->refs + HKD_NREF * k;
    memset(ref, 0, sizeof(double) * HKD_NREF);
    ref[HKD_REF_BODY + HKD_X_POSITION + 2] = com_height + noise * urange(r, -1, 1);
    ref[HKD_REF_BODY + HKD_X_VELOCITY] = speed;
    for (int i = 0; i < 12; ++i) {
      ref[HKD_REF_JOINT + i] = model->q_default[i] + noise * urange(r, -1, 1);
      ref[HKD_REF_FOOTHOLD + i] = feet[i] + noise * urange(r, -1, 1);
    }
    int mode = 0;
    for (int j = 0; j < 4; ++j) mode |= (q->contacts[4 * k + j] != 0) << j;
    memcpy(ref + HKD_REF_GRF, grf_ref[mode], sizeof(double) * 12);
  }
  const double scale = chance(r, 0.8) ? 1.0 : urange(r, 0.0, 10.0);
  for (int i = 0; i < HKD_NW; ++i) q->w[i] = scale * w_base[i];
  for (int i = 0; i < HKD_NWT; ++i) q->wt[i] = scale * wt_base[i];
  if (chance(r, 0.05)) q->w[irange(r, 0, HKD_NW - 1)] = 0.0;
  memcpy(q->x, stand_x, sizeof stand_x);
  if (chance(r, 0.5)) {
    const double amp = chance(r, 0.8) ? 0.02 : urange(r, 0.0, 1.0);
    for (int i = 0; i < HKD_NX; ++i) q->x[i] += amp * urange(r, -1, 1);
  }
  if (chance(r, 0.15)) { /* u_guess: the GRF reference, sometimes noisy */
    q->u_guess = xmalloc(sizeof(double) * (size_t)N * HKD_NU);
    for (int k = 0; k < N; ++k) {
      double* u = q->u_guess + HKD_NU * k;
      memset(u, 0, sizeof(double) * HKD_NU);
      const int row = k < q->rows ? k : q->rows - 1;
      memcpy(u + HKD_U_GRF, q->refs + HKD_NREF * row + HKD_REF_GRF, sizeof(double) * 12);
      if (chance(r, 0.3))
        for (int i = 0; i < HKD_NU; ++i) u[i] += urange(r, -5, 5);
    }
    if (chance(r, 0.1)) {
      double v = junk_double(r);
      q->u_guess[irange(r, 0, N * HKD_NU - 1)] = v;
      if (!isfinite(v)) q->bad_guess = 1;
    }
  }
  /* junk */
  if (chance(r, 0.06)) {
    q->contacts[irange(r, 0, q->rows * HKD_NLEG - 1)] = junk_int(r);
  }
  for (int i = 0; i < q->rows * HKD_NLEG; ++i)
    if (q->contacts[i] != 0 && q->contacts[i] != 1) q->bad = 1;
  const int nj = chance(r, 0.25) ? irange(r, 1, 3) : 0;
  for (int i = 0; i < nj; ++i) {
    const double v = junk_double(r);
    if (verbose) printf(" problem junk %.17g\n", v);
    switch (irange(r, 0, 3)) {
      case 0: q->refs[irange(r, 0, q->rows * HKD_NREF - 1)] = v; break;
      case 1: q->w[irange(r, 0, HKD_NW - 1)] = v; break;
      case 2: q->wt[irange(r, 0, HKD_NWT - 1)] = v; break;
      default: q->x[irange(r, 0, HKD_NX - 1)] = v; break;
    }
  }
  /* judged on the final values (an entry may be hit twice) */
  for (int i = 0; i < q->rows * HKD_NREF; ++i)
    if (!isfinite(q->refs[i])) q->bad = 1;
  for (int i = 0; i < HKD_NW; ++i)
    if (!(q->w[i] >= 0.0) || !isfinite(q->w[i])) q->bad = 1;
  for (int i = 0; i < HKD_NWT; ++i)
    if (!(q->wt[i] >= 0.0) || !isfinite(q->wt[i])) q->bad = 1;
  for (int i = 0; i < HKD_NX; ++i)
    if (!(fabs(q->x[i]) <= state_bound)) q->bad = 1; /* beyond the bound (or NaN): refused */
  if (chance(r, 0.04)) { /* every weight negative: a cost unbounded below */
    for (int i = 0; i < HKD_NW; ++i) q->w[i] = -1.0;
    q->bad = 1;
  }
  q->p.n_nodes = n_nodes;
  q->p.contacts = q->contacts;
  q->p.refs = q->refs;
  q->p.w = q->w;
  q->p.w_terminal = q->wt;
  if (chance(r, 0.04)) {
    switch (irange(r, 0, 5)) {
      case 0: q->p.contacts = NULL; break;
      case 1: q->p.refs = NULL; break;
      case 2: q->p.w = NULL; break;
      case 3: q->p.w_terminal = NULL; break;
      case 4: q->null_x = 1; break;
      default: q->null_problem = 1; break;
    }
    q->bad = 1;
  }
}

/* ---- the published plan ------------------------------------------------------------------------------------------- */
typedef struct snapshot {
  int has;
  int N;
  double dt, t0;
  int* contacts;
  double *X, *U, *K, *kff, *lambda, Vx0[HKD_NX];
} snapshot;

static void snap_free(snapshot* s) {
  free(s->contacts);
  free(s->X);
  free(s->U);
  free(s->K);
  free(s->kff);
  free(s->lambda);
  memset(s, 0, sizeof *s);
}

static void snap_take(snapshot* s, const hkd_plan* p) {
  snap_free(s);
  const size_t n = (size_t)p->N;
  s->has = 1;
  s->N = p->N;
  s->dt = p->dt;
  s->t0 = p->t0;
  s->contacts = xmalloc(sizeof(int) * (n + 1) * HKD_NLEG);
  s->X = xmalloc(sizeof(double) * (n + 1) * HKD_NX);
  s->U = xmalloc(sizeof(double) * n * HKD_NU);
  s->K = xmalloc(sizeof(double) * n * HKD_NU * HKD_NX);
  s->kff = xmalloc(sizeof(double) * n * HKD_NU);
  s->lambda = xmalloc(sizeof(double) * n * HKD_NLEG);
  memcpy(s->contacts, p->contacts, sizeof(int) * (n + 1) * HKD_NLEG);
  memcpy(s->X, p->X, sizeof(double) * (n + 1) * HKD_NX);
  memcpy(s->U, p->U, sizeof(double) * n * HKD_NU);
  memcpy(s->K, p->K, sizeof(double) * n * HKD_NU * HKD_NX);
  memcpy(s->kff, p->k_ff, sizeof(double) * n * HKD_NU);
  memcpy(s->lambda, p->lambda_td, sizeof(double) * n * HKD_NLEG);
  memcpy(s->Vx0, p->Vx0, sizeof s->Vx0);
}

static int snap_equal(const snapshot* s, const hkd_plan* p) {
  const size_t n = (size_t)s->N;
  return p->N == s->N && memcmp(&p->dt, &s->dt, sizeof s->dt) == 0 && memcmp(&p->t0, &s->t0, sizeof s->t0) == 0 &&
         memcmp(p->contacts, s->contacts, sizeof(int) * (n + 1) * HKD_NLEG) == 0 &&
         memcmp(p->X, s->X, sizeof(double) * (n + 1) * HKD_NX) == 0 &&
         memcmp(p->U, s->U, sizeof(double) * n * HKD_NU) == 0 &&
         memcmp(p->K, s->K, sizeof(double) * n * HKD_NU * HKD_NX) == 0 &&
         memcmp(p->k_ff, s->kff, sizeof(double) * n * HKD_NU) == 0 &&
         memcmp(p->lambda_td, s->lambda, sizeof(double) * n * HKD_NLEG) == 0 &&
         memcmp(p->Vx0, s->Vx0, sizeof s->Vx0) == 0;
}

static int all_finite(const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* ---- one input ---------------------------------------------------------------------------------------------------- */
typedef struct solver {
  hkd_mpc* mpc;
  void* buffer; /* hkd_mpc_create's; NULL for hkd_mpc_new */
  hkd_settings settings;
  snapshot plan;
} solver;

/* After a call on s that returned st: the plan is unchanged on an error, valid and new on a publishing success. */
static void check_plan(solver* s, int st, int published, double t, const problem* q, const char* what) {
  hkd_plan plan;
  const int gst = hkd_mpc_get_plan(cur_model, s->mpc, &plan);
  count("get_plan", gst);
  if (!published) {
    if (!s->plan.has) {
      CHECK(gst == HKD_ERR_NOT_INITIALIZED, "%s failed (%d) but a plan appeared (%d)", what, st, gst);
    } else {
      CHECK(gst == HKD_SUCCESS && snap_equal(&s->plan, &plan), "%s failed (%s) and changed the plan", what,
            hkd_status_message(st));
    }
    return;
  }
  CHECK(gst == HKD_SUCCESS, "%s succeeded, get_plan %d", what, gst);
  if (gst != HKD_SUCCESS) return;
  const size_t n = (size_t)s->settings.N;
  CHECK(plan.N == s->settings.N && plan.dt == s->settings.dt, "plan N %d dt %g", plan.N, plan.dt);
  CHECK(memcmp(&plan.t0, &t, sizeof t) == 0, "plan t0 %.17g, call t %.17g", plan.t0, t);
  CHECK(all_finite(plan.X, (n + 1) * HKD_NX) && all_finite(plan.U, n * HKD_NU), "%s: non-finite X or U", what);
  CHECK(all_finite(plan.K, n * HKD_NU * HKD_NX) && all_finite(plan.k_ff, n * HKD_NU), "%s: non-finite gains", what);
  CHECK(all_finite(plan.lambda_td, n * HKD_NLEG) && all_finite(plan.Vx0, HKD_NX), "%s: non-finite lambda/Vx0",
        what);
  CHECK(memcmp(plan.contacts, q->contacts, sizeof(int) * (n + 1) * HKD_NLEG) == 0, "%s: plan schedule", what);
  for (size_t i = 0; i < (n + 1) * HKD_NX; ++i)
    if (!(fabs(plan.X[i]) <= s->settings.state_bound)) {
      CHECK(0, "%s: plan state %g beyond the bound", what, plan.X[i]);
      break;
    }
  snap_take(&s->plan, &plan);
}

static double random_time(rng* r, double base, double dt) {
  const double u = uni(r);
  if (u < 0.5) return base + dt * irange(r, 0, 3);
  if (u < 0.6) return base + dt * urange(r, 0.0, 3.0);
  if (u < 0.7) return base + dt * irange(r, 4, 200);
  const double offsets[] = {-5e-10, -1e-9, -2e-9, -1e-3, -1.0, 1e-300, 1e-12, 1e300, -1e300, DBL_MAX, -DBL_MAX,
                            NAN, INFINITY, -INFINITY, 0.0, 1e9, 5e-324};
  const double o = offsets[irange(r, 0, (int)(sizeof offsets / sizeof offsets[0]) - 1)];
  return chance(r, 0.8) ? base + o : o;
}

static void run_input(uint64_t seed, long index) {
  rng r = {seed * 0x100000001B3ull ^ (uint64_t)index * 0xD1B54A32D192ED03ull};
  for (int i = 0; i < 4; ++i) next_u64(&r);
  g_input = index;
  const double which = uni(&r);
  cur_model = which < 0.08 ? &reduced[irange(&r, 0, 2)] : which < 0.12 ? &flaky_model : model;
  /* the flaky model fails after 0 .. 400 function calls (create's probe makes 48) */
  fail_countdown = cur_model == &flaky_model ? (long)irange(&r, 0, 400) : -1;
  hkd_settings st_in;
  int bad_settings = 0;
  random_settings(&r, &st_in, &bad_settings);
  hkd_model other = *cur_model; /* same functions, another table: a mismatch */

  /* sizing; sometimes of a horizon too long to run, or of a broken model table */
  if (chance(&r, 0.02)) {
    hkd_settings big = st_in;
    big.N = chance(&r, 0.5) ? HKD_MAX_HORIZON : irange(&r, 1, HKD_MAX_HORIZON);
    const size_t sz = hkd_mpc_memory_size(cur_model, &big);
    if (sz) {
      hkd_settings one = big;
      one.N = 1;
      CHECK(sz > hkd_mpc_memory_size(cur_model, &one), "memory size not growing with N");
      char small[256];
      hkd_mpc* m = (hkd_mpc*)&other;
      int cst = hkd_mpc_create(cur_model, &big, small, sizeof small, &m);
      count("create(big N, small buffer)", cst);
      CHECK(cst == HKD_ERR_BUFFER_TOO_SMALL && m == NULL, "create of N = %d in 256 bytes: %d", big.N, cst);
    }
  }
  if (chance(&r, 0.01)) {
    hkd_model broken = *cur_model;
    switch (irange(&r, 0, 5)) {
      case 0: broken.max_sz_w = chance(&r, 0.5) ? -1 : INT_MAX; break;
      case 1: broken.max_sz_arg = chance(&r, 0.5) ? -1 : INT_MAX; break;
      case 2: broken.max_sz_iw = INT_MIN; break;
      case 3: broken.fn[irange(&r, 0, HKD_FN_COUNT - 1)].n_out = junk_int(&r); break;
      case 4: broken.fn[irange(&r, 0, HKD_FN_COUNT - 1)].n_in = -1; break;
      default: broken.fn[HKD_FN_STEP].eval = NULL; break;
    }
    const size_t sz = hkd_mpc_memory_size(&broken, &st_in);
    hkd_mpc* m = NULL;
    char small[256];
    int cst = hkd_mpc_create(&broken, &st_in, small, sizeof small, &m);
    count("create(broken model)", cst);
    CHECK(cst != HKD_SUCCESS && m == NULL, "broken model accepted");
    if (sz == 0 && !bad_settings) {
      cst = hkd_mpc_new(&broken, &st_in, &m);
      count("new(broken model)", cst);
      CHECK(cst != HKD_SUCCESS && m == NULL, "broken model accepted by new");
    }
  }

  /* the solver */
  solver s;
  memset(&s, 0, sizeof s);
  s.settings = st_in;
  int cst;
  const double how = uni(&r);
  if (how < 0.6) {
    if (chance(&r, 0.02)) {
      cst = hkd_mpc_new(chance(&r, 0.5) ? NULL : cur_model, chance(&r, 0.5) ? NULL : &st_in, NULL);
      count("new(NULL)", cst);
      CHECK(cst == HKD_ERR_NULL_ARGUMENT, "new with NULL: %d", cst);
    }
    cst = hkd_mpc_new(cur_model, &st_in, &s.mpc);
    count("new", cst);
  } else {
    const size_t need = hkd_mpc_memory_size(cur_model, &st_in);
    CHECK(bad_settings ? need == 0 : 1, "memory_size of invalid settings %zu", need);
    const size_t offset = (size_t)irange(&r, 0, 63);
    size_t claim = need;
    const double v = uni(&r);
    if (v < 0.1) claim = need > 0 ? need - 1 : 0;
    else if (v < 0.15) claim = need > 64 ? need - 64 : 0;
    else if (v < 0.2) claim = 0;
    else if (v < 0.3) claim = need + (size_t)irange(&r, 1, 200);
    else if (v < 0.32 && need == 0) claim = 4096; /* invalid settings, a buffer of some size */
    char* block = xmalloc(offset + claim);
    memset(block, 0xA5, offset + claim); /* garbage: create must not rely on a zeroed buffer */
    s.buffer = block;
    char* buf = chance(&r, 0.02) ? NULL : block + offset;
    s.mpc = (hkd_mpc*)(void*)&other; /* create sets *out = NULL on every refusal after the NULL checks */
    cst = hkd_mpc_create(cur_model, &st_in, buf, claim, &s.mpc);
    count("create", cst);
    if (buf && cst != HKD_SUCCESS) CHECK(s.mpc == NULL, "create failed (%d) but set out", cst);
    if (!buf) {
      CHECK(cst == HKD_ERR_NULL_ARGUMENT, "create with a NULL buffer: %d", cst);
      s.mpc = NULL;
    }
    if (cst == HKD_SUCCESS) CHECK(claim >= need && need > 0, "create succeeded in %zu of %zu bytes", claim, need);
  }
  if (cst != HKD_SUCCESS) {
    s.mpc = NULL;
    CHECK(cst != HKD_MAX_ITERATIONS, "creation returned MAX_ITERATIONS");
  } else {
    CHECK(!bad_settings, "invalid settings accepted");
    const hkd_settings* got = hkd_mpc_settings(s.mpc);
    CHECK(got && memcmp(got, &st_in, sizeof st_in) == 0, "hkd_mpc_settings differs from the settings given");
  }
  CHECK(hkd_mpc_settings(NULL) == NULL, "settings of NULL");
  CHECK(strcmp(hkd_status_message(chance(&r, 0.5) ? junk_int(&r) : -1 - junk_int(&r)), "") != 0, "empty message");

  /* valid but too slow for a fuzz input (a long horizon or many iterations): only sized and created */
  const int costly = s.mpc && (s.settings.N > 64 || s.settings.max_iterations > 20 || s.settings.replan_iterations > 20);
  if (s.mpc && !costly) { /* a sequence of calls */
    const int N = s.settings.N;
    const double dt = s.settings.dt;
    const int n_ops = irange(&r, 1, 4);
    for (int op = 0; op < n_ops; ++op) {
      const double u = uni(&r);
      const int kind = op == 0 ? (chance(&r, 0.85) ? 0 : irange(&r, 0, 5)) : u < 0.2 ? 0 : u < 0.75 ? 1 : irange(&r, 2, 5);
      problem q;
      if (kind <= 1) random_problem(&r, N, s.settings.state_bound, &q);
      const hkd_model* m = chance(&r, 0.02) ? &other : cur_model;
      hkd_mpc* mp = chance(&r, 0.01) ? NULL : s.mpc;
      const int wrong = m != cur_model || mp == NULL;
      hkd_solve_info info;
      hkd_solve_info* ip = chance(&r, 0.1) ? NULL : &info;
      if (kind == 0) { /* init */
        const double t = chance(&r, 0.8) ? urange(&r, -10.0, 10.0) : random_time(&r, 0.0, dt);
        if (verbose) printf(" init t %.17g n_nodes %d bad %d\n", t, q.p.n_nodes, q.bad);
        const int ist = hkd_mpc_init(m, mp, q.null_x ? NULL : q.x, t, q.null_problem ? NULL : &q.p, q.u_guess, ip);
        count("init", ist);
        const int published = ist == HKD_SUCCESS || ist == HKD_MAX_ITERATIONS;
        if (wrong) CHECK(ist == (mp ? HKD_ERR_MODEL_MISMATCH : HKD_ERR_NULL_ARGUMENT), "init wrong args %d", ist);
        if (q.bad || q.bad_guess || !isfinite(t)) CHECK(!published, "init accepted an invalid problem");
        if (ip && published) CHECK(info.status == ist && isfinite(info.cost), "info");
        check_plan(&s, ist, published, t, &q, "init");
      } else if (kind == 1) { /* replan */
        const double t = random_time(&r, s.plan.has ? s.plan.t0 : 0.0, dt);
        if (verbose) printf(" replan t %.17g (plan %.17g) n_nodes %d bad %d\n", t, s.plan.t0, q.p.n_nodes, q.bad);
        const int rst = hkd_mpc_replan(m, mp, q.null_x ? NULL : q.x, t, q.null_problem ? NULL : &q.p, ip);
        count("replan", rst);
        const int published = rst == HKD_SUCCESS;
        CHECK(rst != HKD_MAX_ITERATIONS, "replan returned MAX_ITERATIONS");
        if (wrong) CHECK(rst == (mp ? HKD_ERR_MODEL_MISMATCH : HKD_ERR_NULL_ARGUMENT), "replan wrong args %d", rst);
        if (!s.plan.has) CHECK(!published, "replan without a plan published one");
        if (q.bad || !isfinite(t) || (s.plan.has && t < s.plan.t0 - 1e-9))
          CHECK(!published, "replan accepted invalid input");
        check_plan(&s, rst, published, t, &q, "replan");
      } else if (kind == 2) { /* set_switches */
        const int a = chance(&r, 0.7) ? irange(&r, 0, 1) : junk_int(&r), b = chance(&r, 0.7) ? irange(&r, 0, 1) : junk_int(&r);
        hkd_settings before = *hkd_mpc_settings(s.mpc);
        const int sst = hkd_mpc_set_switches(m, mp, a, b);
        count("set_switches", sst);
        const hkd_settings* after = hkd_mpc_settings(s.mpc);
        if (sst == HKD_SUCCESS) {
          CHECK(!wrong && (a == 0 || a == 1) && (b == 0 || b == 1), "set_switches(%d, %d) accepted", a, b);
          CHECK(after->use_feedback_warm_start == a && after->reuse_multipliers == b, "switches not set");
          s.settings.use_feedback_warm_start = a;
          s.settings.reuse_multipliers = b;
        } else {
          CHECK(memcmp(&before, after, sizeof before) == 0, "refused set_switches changed the settings");
        }
        check_plan(&s, sst, 0, 0.0, NULL, "set_switches");
      } else if (kind == 3) { /* get_plan with odd arguments */
        hkd_plan plan;
        const int gst = hkd_mpc_get_plan(m, mp, chance(&r, 0.3) ? NULL : &plan);
        count("get_plan(odd)", gst);
        if (wrong) CHECK(gst != HKD_SUCCESS, "get_plan with wrong arguments succeeded");
      } else if (kind == 4) { /* NULL arguments everywhere */
        double x[HKD_NX];
        memcpy(x, stand_x, sizeof x);
        int a = hkd_mpc_init(NULL, s.mpc, x, 0.0, NULL, NULL, NULL);
        count("init(NULL)", a);
        CHECK(a == HKD_ERR_NULL_ARGUMENT, "init(NULL model) %d", a);
        a = hkd_mpc_init(cur_model, s.mpc, x, 0.0, NULL, NULL, NULL);
        count("init(NULL problem)", a);
        CHECK(a == HKD_ERR_NULL_ARGUMENT, "init(NULL problem) %d", a);
        a = hkd_mpc_replan(cur_model, s.mpc, NULL, s.plan.t0, NULL, NULL);
        count("replan(NULL)", a);
        CHECK(a != HKD_SUCCESS, "replan(NULL) %d", a);
        a = hkd_mpc_set_switches(NULL, NULL, 1, 1);
        count("set_switches(NULL)", a);
        CHECK(a == HKD_ERR_NULL_ARGUMENT, "set_switches(NULL) %d", a);
        check_plan(&s, a, 0, 0.0, NULL, "NULL calls");
      } else { /* sizing queries on the live settings */
        const size_t sz = hkd_mpc_memory_size(cur_model, hkd_mpc_settings(s.mpc));
        CHECK(sz > 0, "memory size of a live solver's settings is 0");
        CHECK(hkd_mpc_memory_size(NULL, &s.settings) == 0 && hkd_mpc_memory_size(cur_model, NULL) == 0, "NULL sizing");
      }
      if (kind <= 1) free_problem(&q);
    }
  }
  if (s.buffer) {
    free(s.buffer);
  } else {
    hkd_mpc_free(s.mpc);
  }
  snap_free(&s.plan);
}

int main(int argc, char** argv) {
  if (argc < 3) {
    printf("usage: fuzz_runtime SEED COUNT [FIRST]\n");
    return 2;
  }
  g_seed = strtoull(argv[1], NULL, 10);
  const long n = strtol(argv[2], NULL, 10), first = argc > 3 ? strtol(argv[3], NULL, 10) : 0;
  const char* v = getenv("FUZZ_VERBOSE");
  verbose = v && v[0] == '1';
  setup_model();
  double slowest = 0.0;
  long slowest_input = first;
  for (long i = first; i < first + n; ++i) {
    if (verbose) printf("input %ld\n", i);
    const clock_t c0 = clock();
    run_input(g_seed, i);
    const double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    if (cpu > slowest) {
      slowest = cpu;
      slowest_input = i;
    }
  }
  printf("fuzz_runtime %s seed %llu inputs %ld..%ld: %ld calls, %ld failed checks, slowest input %ld (%.3f s CPU); "
         "statuses:", model->name, (unsigned long long)g_seed, first, first + n - 1, n_calls, n_fail, slowest_input,
         slowest);
  for (int i = 0; i <= HKD_STATUS_COUNT; ++i)
    if (counts[i]) printf(" %s %ld", i < HKD_STATUS_COUNT ? status_names[i] : "INVALID", counts[i]);
  printf("\n");
  return n_fail ? 1 : 0;
}
