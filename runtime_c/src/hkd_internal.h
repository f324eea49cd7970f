/* hkd_internal.h: solver data layout shared by the runtime's translation units (not installed). */
#ifndef HKD_INTERNAL_H
#define HKD_INTERNAL_H

#include "hkd_mpc.h"

enum {
  NX = HKD_NX,
  NU = HKD_NU,
  NL = HKD_NLEG,
  NUA = 12,            /* active controls per step: 3 per leg, GRF in stance or joint velocity in swing */
  NUMAX = HKD_NU,      /* without elimination (settings.eliminate_inactive = 0) all 24 stay in the sweep */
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
  hkd_settings set;
  int N;

  /* problem of the current solve */
  int* contacts;        /* (N+1) x NL */
  unsigned char* td;    /* N x NL: leg j touches down at the end of step k (eq. 9 applies) */
  unsigned char* sw;    /* N: contact status changes at the end of step k (reset map applies) */
  int nua;              /* controls kept per step: NUA, or NUMAX without elimination */
  int* active;          /* N x nua: indices of the controls kept at step k */
  double* s;            /* (N+1) x NL contact flags as doubles (generated functions take doubles) */
  double* refs;         /* (N+1) x HKD_NREF */
  double w[HKD_NW], wt[HKD_NWT];

  /* solver state */
  hkd_traj nom, cand;
  double* kff;          /* N x NU  feedforward (zero on inactive controls) */
  double* K;            /* N x NUX feedback gains, column-major per step (zero rows on inactive controls) */
  double* lam;          /* N x NL  touchdown multipliers */
  double* sig;          /* N x NL  touchdown penalties */
  double Vx0[NX];       /* value gradient at node 0 of the last backward sweep */
  double reg;           /* Levenberg-Marquardt mu (global: raised by failed line searches) */
  double reg_step_max;  /* largest per-step mu of the last sweep */
  long reg_retries;     /* refactorisations with a raised mu, this call */
  double d1, d2;        /* expected change: alpha d1 + alpha^2 / 2 d2 */
  long flops;

  /* published plan */
  int has_plan;
  double plan_t;
  int* plan_contacts;   /* (N+1) x NL */
  double *plan_X, *plan_U, *plan_K, *plan_kff, *plan_lam, plan_Vx0[NX];

  /* per-step scratch of the backward sweep (column-major). A, B, P, lxx, luu, lux, buu, hxx and hx receive sparse
   * outputs: only hkd_eval writes them, always the same nonzeros, so they stay zero elsewhere. */
  double *A, *B, *P, *lxx, *luu, *lux, *buu, *hxx, *M, *MT, *VB;
  double *lx, *lu, *vx, *vxx, *Qx, *Qxx, *Qu, *Quu, *L, *R, *kr, *hx, *xtmp, *Vx, *Vxx;
  double l1[4];         /* scalar outputs */

  /* generated-function call work */
  const int* sparsity[HKD_FN_COUNT][MAXOUT]; /* pattern of each sparse output; NULL when dense */
  int nz_off[HKD_FN_COUNT][MAXOUT];         /* its place in nz */
  double* nz;                               /* nonzeros of one call's sparse outputs, before the scatter */
  int lux_zero;                             /* running_cost's lux has no structural nonzeros */
  int gen_q;                                /* Q-functions from the generated q_function_<mode> */
  int gen_stage;                            /* rollout steps from the generated stage_<mode> */
  const double** arg;
  double** res;
  int* iw;
  double* cw;

  hkd_pattern pa[HKD_NMODE], pb[HKD_NMODE]; /* nonzeros of A and B per contact mode (bit j: leg j in stance) */
  void* owned;          /* set by hkd_mpc_new */
};

/* hkd_ddp.c */
/* Calls a generated function; dense outputs are written in place, sparse ones as their nonzeros only, so the rest
 * of such a target block must already be zero. A NULL output is skipped. */
int hkd_eval(hkd_mpc* d, hkd_function_id id, const double* const* in, double* const* out);
hkd_status hkd_probe_patterns(hkd_mpc* d);
hkd_status hkd_rollout(hkd_mpc* d, hkd_traj* t, const hkd_traj* ref, double alpha, int use_kff);
void hkd_merit(hkd_mpc* d, hkd_traj* t);
hkd_status backward_sweep(hkd_mpc* d, double* t_deriv);
/* pieces of the sweep, also timed on their own by runtime_c/tools/bench_q_assembly.c */
hkd_status hkd_step_derivatives(hkd_mpc* d, int k); /* A, B, l*, barrier of step k at the nominal */
long hkd_q_assembly(hkd_mpc* d, int k);             /* Qx, Qxx, Quu, R = [Qux | Qu] from those and (vx, vxx) */
int hkd_backward_step(hkd_mpc* d, int k);           /* hkd_q_assembly, factor, gains, value at node k; -1: not PD */
hkd_status hkd_line_search(hkd_mpc* d, int* accepted, double* t_forward);
void hkd_al_update(hkd_mpc* d);

/* hkd_mpc.c: total nonzeros of one function's sparse outputs, maximised over the model; -1 if a pattern does not
 * fit a 24 x 24 block or the table is malformed. Fills d->sparsity / d->nz_off when d is given. */
int hkd_model_patterns(const hkd_model* m, hkd_mpc* d);

/* hkd_linalg.c: small dense kernels, column-major */
int hkd_cholesky(int n, double* a); /* lower factor in place (upper triangle untouched); -1 if not PD */

#endif /* HKD_INTERNAL_H */
