/* hkd_internal.h: solver data layout shared by the runtime's translation units (not installed). */
#ifndef HKD_INTERNAL_H
#define HKD_INTERNAL_H

#include <math.h>

#include "hkd_mpc.h"

/* The offsets of the segments of x, u, refs, w and w_terminal (HKD_X_*, HKD_U_*, HKD_REF_*, HKD_W_*, HKD_WT_*)
 * come from the generated hkd_model.h. */
#ifndef HKD_REF_BODY
#error "generated/hkd_model.h predates the layout macros (HKD_X_FEET, HKD_REF_GRF, ...): regenerate it"
#endif

enum {
  NX = HKD_NX,
  NU = HKD_NU,
  NL = HKD_NLEG,
  NUA = HKD_NKEPT,     /* active controls per step: 3 per leg, GRF in stance or joint velocity in swing */
  NUMAX = HKD_NU,      /* without elimination (settings.variant.eliminate_inactive = 0) all 24 stay in the sweep */
  NXX = HKD_NX * HKD_NX,
  NUX = HKD_NU * HKD_NX,
  NRS = HKD_NX + 4,     /* row stride of [Qux | Qu | 0 0 0]: a multiple of 4 doubles keeps rows 32-byte aligned */
  QU_COL = HKD_NX,      /* column of Qu in those rows */
  MAXOUT = 8            /* outputs per generated function */
};

/* Full unrolling of the short triangular loops of the factorisation (GCC >= 8; other compilers keep the loops). */
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 8
#define HKD_UNROLL_12 _Pragma("GCC unroll 12")
#else
#define HKD_UNROLL_12
#endif

/* The generated Q-functions write R in the runtime's row layout, one per mode and in mode order. */
typedef char hkd_check_qrow[(HKD_QROW == NRS) ? 1 : -1];
typedef char hkd_check_qmodes[(HKD_FN_Q_FUNCTION_1111 == HKD_FN_Q_FUNCTION_0000 + HKD_NMODE - 1) ? 1 : -1];
typedef char hkd_check_stages[(HKD_FN_STAGE_1111 == HKD_FN_STAGE_0000 + HKD_NMODE - 1) ? 1 : -1];

/* Divergence bound on |u_i| in a rollout (the state's is settings.state_bound) and on |Vx_i| after a sweep. */
#define HKD_CONTROL_BOUND 1e12
#define HKD_VALUE_BOUND 1e300

/* One trajectory: nominal or line-search candidate. */
typedef struct hkd_traj {
  double* X;     /* (N+1) x NX */
  double* U;     /* N x NU */
  double* Xpre;  /* N x NX  pre-reset states x_pre_k = step(x_k, u_k) */
  double* h;     /* N x NL  touchdown residuals h_j(x_pre_k) (0 where leg j does not touch down) */
  double cost;   /* J */
  double merit;  /* J + sum lambda h + sigma/2 h^2 */
  double max_violation;
} hkd_traj;

/* Sparsity of a 24x24 block as a column-compressed list (probed once at create). */
typedef struct hkd_pattern {
  int col_start[NX + 1];
  int row[NXX];
  int nnz;
} hkd_pattern;

struct hkd_mpc {
  const hkd_model* model;
  hkd_settings settings;
  int N;

  /* problem of the current solve */
  int* contacts;        /* (N+1) x NL */
  unsigned char* touchdown; /* N x NL: leg j touches down at the end of step k (eq. 9 applies) */
  unsigned char* switches;  /* N: contact status changes at the end of step k (reset map applies) */
  int n_active;         /* controls kept per step: NUA, or NUMAX without elimination */
  int* active;          /* N x n_active: indices of the controls kept at step k */
  double* s;            /* (N+1) x NL contact flags as doubles (generated functions take doubles) */
  double* refs;         /* (N+1) x HKD_NREF */
  double weights[HKD_NW], terminal_weights[HKD_NWT];

  /* solver state */
  hkd_traj nominal, candidate;
  double* kff;          /* N x NU  feedforward (zero on inactive controls) */
  double* K;            /* N x NUX feedback gains, column-major per step (zero rows on inactive controls) */
  double* multiplier;   /* N x NL  touchdown multipliers lambda */
  double* penalty;      /* N x NL  touchdown penalties sigma */
  double Vx0[NX];       /* value gradient at node 0 of the last backward sweep */
  double regularization;          /* Levenberg-Marquardt mu (global: raised by failed line searches) */
  double regularization_step_max; /* largest per-step mu of the last sweep */
  long regularization_retries;    /* refactorisations with a raised mu, this call */
  double expected_linear, expected_quadratic; /* expected change: alpha linear + alpha^2 / 2 quadratic */
  long flops;

  /* published plan */
  int has_plan;
  double plan_time;
  int* plan_contacts;   /* (N+1) x NL */
  double *plan_X, *plan_U, *plan_K, *plan_kff, *plan_multiplier, plan_Vx0[NX];

  /* per-step scratch of the backward sweep (column-major). A, B, P, lxx, luu, lux, buu, hxx and hx receive sparse
   * outputs: only hkd_eval writes them, always the same nonzeros, so they stay zero elsewhere. */
  double *A, *B, *P, *lxx, *luu, *lux, *buu, *hxx, *M, *MT, *VB;
  double *lx, *lu, *vx, *vxx, *Qx, *Qxx, *Qu, *Quu, *L, *R, *hx, *xtmp, *Vx, *Vxx;
  double* step_kff;     /* n_active: feedforward of step k over the kept controls, before the scatter into kff */
  double scalar_out[4]; /* scalar outputs (costs) of the generated functions */

  /* generated-function call work */
  const int* sparsity[HKD_FN_COUNT][MAXOUT]; /* pattern of each sparse output; NULL when dense */
  int nonzeros_offset[HKD_FN_COUNT][MAXOUT]; /* its place in nonzeros */
  double* nonzeros;                          /* nonzeros of one call's sparse outputs, before the scatter */
  int lux_zero;                              /* running_cost's lux has no structural nonzeros */
  int generated_q;                           /* Q-functions from the generated q_function_<mode> */
  int generated_stage;                       /* rollout steps from the generated stage_<mode> */
  const double** casadi_arg;
  double** casadi_res;
  int* casadi_iwork;
  double* casadi_work;

  /* nonzeros of A and B per contact mode (bit j: leg j in stance) */
  hkd_pattern pattern_A[HKD_NMODE], pattern_B[HKD_NMODE];
  void* owned;          /* set by hkd_mpc_new */
};

/* Index of a contact status (4 flags) among the 16 modes: bit j set when leg j is in stance. */
static inline int hkd_contact_mode(const double* s) {
  int mode = 0;
  for (int j = 0; j < NL; ++j) mode |= (s[j] != 0.0) << j;
  return mode;
}

/* 1 if every |v_i| <= bound (0 for NaN too). */
static inline int hkd_finite_bounded(const double* v, int n, double bound) {
  for (int i = 0; i < n; ++i)
    if (!(fabs(v[i]) <= bound)) return 0; /* false for NaN too */
  return 1;
}

/* Upper triangle of a symmetric 24x24 block from its lower one. */
static inline void hkd_mirror_lower(double* V) {
  for (int c = 0; c < NX; ++c)
    for (int r = c + 1; r < NX; ++r) V[c + NX * r] = V[r + NX * c];
}

/* hkd_mpc.c: settings, memory layout, input checks and the MPC loop (init, replan) */
double hkd_now_s(void); /* monotonic clock, s */

/* hkd_eval.c: the model table and calls to its generated functions */
/* Total nonzeros of one function's sparse outputs, maximised over the model; -1 if a pattern does not fit a
 * 24 x 24 block or the table is malformed. Fills mpc->sparsity / mpc->nonzeros_offset when mpc is given. */
int hkd_model_patterns(const hkd_model* m, hkd_mpc* mpc);
/* 1 if the model has all HKD_NMODE per-mode functions from id first (q_function_<mode>, stage_<mode>). */
int hkd_model_has_all_modes(const hkd_model* m, int first);
/* Calls a generated function; dense outputs are written in place, sparse ones as their nonzeros only, so the rest
 * of such a target block must already be zero. A NULL output is skipped. */
int hkd_eval(hkd_mpc* mpc, hkd_function_id id, const double* const* in, double* const* out);
/* Nonzeros of A and B in each contact mode into pattern_A / pattern_B (all entries with sparse_kernels = 0). */
hkd_status hkd_probe_patterns(hkd_mpc* mpc);

/* hkd_rollout.c: forward pass, merit, line search, AL update (paper Sec. V-A) */
hkd_status hkd_rollout(hkd_mpc* mpc, hkd_traj* t, const hkd_traj* ref, double alpha, int use_kff);
void hkd_merit(hkd_mpc* mpc, hkd_traj* t);
hkd_status hkd_line_search(hkd_mpc* mpc, int* accepted, double* t_forward);
void hkd_al_update(hkd_mpc* mpc);

/* hkd_backward.c: the backward sweep across resets (paper Sec. V-A) */
hkd_status hkd_backward_sweep(hkd_mpc* mpc, double* t_deriv);
/* pieces of the sweep, also timed on their own by bench/c/bench_q_assembly.c */
hkd_status hkd_step_derivatives(hkd_mpc* mpc, int k); /* A, B, l*, barrier of step k at the nominal */
long hkd_q_assembly(hkd_mpc* mpc, int k);             /* Qx, Qxx, Quu, R = [Qux | Qu] from those and (vx, vxx) */
int hkd_backward_step(hkd_mpc* mpc, int k);           /* hkd_q_assembly, factor, gains, value at node k; -1: not PD */

/* hkd_factor.c: factorisation of one step's Q-function (Quu + mu I = L L^T), gains K_k, kff_k and the value
 * (Vx, Vxx) at node k; fl: flops spent on the Q-function, added to mpc->flops. -1 if not PD at reg_max. */
int hkd_factor_step(hkd_mpc* mpc, int k, long fl);

/* hkd_linalg.c: small dense kernels, column-major */
int hkd_cholesky(int n, double* a); /* lower factor in place (upper triangle untouched); -1 if not PD */

#endif /* HKD_INTERNAL_H */
