/* hkd_mpc.h: HS-DDP solver and MPC loop for the hybrid kinodynamic (HKD) model (paper Sec. V).
 *
 * The runtime is robot-agnostic: every call takes the generated model (`const hkd_model*`, e.g. `a1_model()`) and
 * the solver data (`hkd_mpc*`). All memory is sized once by hkd_mpc_create; solve/replan never allocate, print or
 * exit. Errors come back as hkd_status codes (hkd_status_message gives the text); on any error the previously
 * published plan is left untouched.
 *
 * The problem (paper eq. 8), N steps of dt:
 *   nodes k = 0..N with contact status contacts[k] (4 flags, leg order FR, FL, RR, RL); row N only enters the
 *   terminal cost. Step k: x_pre = step(x_k, u_k, s_k, dt); x_{k+1} = reset_map(x_pre, s_k, s_{k+1}) where the
 *   status changes (eqs. 2, 3), else x_pre. Touchdown (eq. 9): h_j(x_pre) = ground for every leg j that goes
 *   swing -> stance at the end of step k (augmented Lagrangian). GRF pyramid: relaxed log barrier in the cost.
 *   J = sum_k [running_cost_k + dt * grf_barrier_k] + terminal_cost_N.
 *   Controls that do nothing in the current mode (GRF of a swing leg, joint-velocity command of a stance leg) are
 *   eliminated: held at 0, their rows of K and k are 0, so each step solves a 12x12 Quu.
 *
 * Array conventions: row-major over nodes, each row the model's vector layout (hkd_model.h); matrices column-major.
 */
#ifndef HKD_MPC_H
#define HKD_MPC_H

#include <stddef.h>

#include "hkd_constants.h"
#include "hkd_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The runtime is compiled with -fvisibility=hidden; only these entry points are exported from a shared library. */
#if defined(__GNUC__)
#define HKD_API __attribute__((visibility("default")))
#else
#define HKD_API
#endif

typedef enum hkd_status {
  HKD_SUCCESS = 0,            /* converged (init) or ran its fixed iterations (replan); plan published */
  HKD_MAX_ITERATIONS,         /* init: iteration cap reached before the tolerances; best plan published */
  HKD_ERR_NULL_ARGUMENT,      /* a required pointer is NULL */
  HKD_ERR_INVALID_SETTINGS,   /* N < 1 or > HKD_MAX_HORIZON, dt <= 0, > HKD_MAX_DT or not finite, or another
                                 setting out of its range (docs/c-api.md); hkd_mpc_set_switches: a flag not 0/1 */
  HKD_ERR_BUFFER_TOO_SMALL,   /* caller buffer smaller than hkd_mpc_memory_size() */
  HKD_ERR_OUT_OF_MEMORY,      /* hkd_mpc_new could not allocate */
  HKD_ERR_MODEL_MISMATCH,     /* the model passed is not the one the solver was created with */
  HKD_ERR_BAD_SCHEDULE,       /* contact schedule has the wrong number of rows or a flag other than 0/1 */
  HKD_ERR_NONFINITE_INPUT,    /* NaN or Inf in the state, reference, weights, initial controls or time */
  HKD_ERR_NOT_INITIALIZED,    /* replan before a successful init */
  HKD_ERR_BAD_TIME,           /* replan time earlier than the previous plan's */
  HKD_ERR_MODEL_EVAL,         /* a generated function returned an error */
  HKD_ERR_REGULARIZATION,     /* Quu not positive definite even at the largest regularisation */
  HKD_ERR_DIVERGED,           /* the rollout or its cost became non-finite or left the state bound (also: the
                                 given state is beyond settings.state_bound) */
  HKD_ERR_INVALID_MODEL,      /* the model table is inconsistent (an output pattern larger than 24x24, ...) */
  HKD_ERR_BAD_WEIGHTS,        /* a running or terminal weight is negative (NaN or Inf: HKD_ERR_NONFINITE_INPUT) */
  HKD_ERR_BAD_MOTION,         /* hkd_controller (hkd_controller.h): a segment's kind, contact flag, period, duty or
                                 duration out of range, or no segment */
  HKD_STATUS_COUNT
} hkd_status;

/* Never NULL; "unknown status" for values outside the enum. */
HKD_API const char* hkd_status_message(int status);

/* Structure switches of the solver, for benchmarks and ablation studies; the defaults are the product. */
typedef struct hkd_solver_variant {
  int eliminate_inactive;   /* drop controls without effect in the mode from the sweep (default
                               HKD_DEFAULT_ELIMINATE_INACTIVE = 1); with 0 all 24 stay, regularised only by the
                               w_inactive cost (for the speed comparison) */
  int sparse_kernels;       /* use the structural nonzeros of A and B (default HKD_DEFAULT_SPARSE_KERNELS = 1);
                               0 = dense products */
  int generated_q_function; /* assemble each step's Q-function with the model's generated q_function_<mode>
                               (default HKD_DEFAULT_GENERATED_Q_FUNCTION = 1) instead of the hand-written sparse
                               kernels; used only with eliminate_inactive and sparse_kernels, and when the model has
                               all 16 */
} hkd_solver_variant;

/* Solver settings; hkd_settings_default fills them with the HKD_DEFAULT_* values of hkd_constants.h. */
typedef struct hkd_settings {
  int N;                    /* horizon steps, 1 .. HKD_MAX_HORIZON (default HKD_DEFAULT_N) */
  double dt;                /* step, s (default HKD_DEFAULT_DT) */
  double ground;            /* ground height in the touchdown constraint, m (default HKD_DEFAULT_GROUND) */
  double barrier_eps;       /* GRF barrier weight (default HKD_DEFAULT_BARRIER_EPS) */
  double barrier_delta;     /* relaxation threshold of the barrier, N (default HKD_DEFAULT_BARRIER_DELTA) */
  int max_iterations;       /* DDP iterations of init (default HKD_DEFAULT_MAX_ITERATIONS, as in the paper) */
  int replan_iterations;    /* DDP iterations per replan (default HKD_DEFAULT_REPLAN_ITERATIONS) */
  double cost_tolerance;    /* inner stop: |merit change| <= cost_tolerance * (1 + |merit|)
                               (default HKD_DEFAULT_COST_TOLERANCE) */
  double al_inner_tolerance; /* init: the inner stop's tolerance while some touchdown |h| > constraint_tolerance,
                               if larger than cost_tolerance (default HKD_DEFAULT_AL_INNER_TOLERANCE): inexact inner
                               solves move the multipliers sooner. The inner solve that ends init meets
                               cost_tolerance */
  double constraint_tolerance; /* outer stop: max touchdown |h|, m (default HKD_DEFAULT_CONSTRAINT_TOLERANCE) */
  double sigma_init;        /* AL penalty at start and after each replan's reset (default HKD_DEFAULT_SIGMA_INIT) */
  double sigma_growth;      /* penalty factor when |h| stays above penalty_threshold
                               (default HKD_DEFAULT_SIGMA_GROWTH) */
  double sigma_max;         /* penalty cap (default HKD_DEFAULT_SIGMA_MAX) */
  double penalty_threshold; /* |h| above which sigma grows at an AL update, m (default HKD_DEFAULT_PENALTY_THRESHOLD) */
  double reg_init;          /* Levenberg-Marquardt mu on Quu at the first iteration (default HKD_DEFAULT_REG_INIT);
                               a step whose Quu + mu I is not positive definite retries with a raised mu of its own */
  double reg_min;           /* mu below this snaps to 0 (default HKD_DEFAULT_REG_MIN) */
  double reg_floor;         /* first nonzero mu after a failed factorisation (default HKD_DEFAULT_REG_FLOOR) */
  double reg_max;           /* give up above this (default HKD_DEFAULT_REG_MAX) */
  double reg_increase;      /* mu <- max(reg_increase mu, reg_floor) on failure (default HKD_DEFAULT_REG_INCREASE) */
  double reg_decrease;      /* mu <- mu / reg_decrease on success (default HKD_DEFAULT_REG_DECREASE) */
  double ls_shrink;         /* line-search step factor (default HKD_DEFAULT_LS_SHRINK) */
  double ls_min_step;       /* smallest step tried (default HKD_DEFAULT_LS_MIN_STEP) */
  double ls_armijo;         /* accept if merit change <= armijo * expected change (default HKD_DEFAULT_LS_ARMIJO) */
  double state_bound;       /* |x_i| above this counts as divergence (default HKD_DEFAULT_STATE_BOUND) */
  int exact_touchdown_hessian; /* add (lambda + sigma h) h_xx to the AL Hessian
                                  (default HKD_DEFAULT_EXACT_TOUCHDOWN_HESSIAN: 0, Gauss-Newton) */
  int use_feedback_warm_start; /* replan's first rollout u = u* + K (x - x*), eq. (11)
                                  (default HKD_DEFAULT_USE_FEEDBACK_WARM_START) */
  int reuse_multipliers;    /* replan keeps the touchdown multipliers (Sec. V-B.2)
                               (default HKD_DEFAULT_REUSE_MULTIPLIERS) */
  hkd_solver_variant variant; /* structure switches, for benchmarks (defaults: the product) */
} hkd_settings;

HKD_API void hkd_settings_default(hkd_settings* settings);

/* The per-call problem data. contacts: n_nodes x 4 flags (0/1); refs: n_nodes x HKD_NREF; n_nodes must be N+1.
 * w: HKD_NW running weights, w_terminal: HKD_NWT (layouts in hkd_model.h), each finite and >= 0. */
typedef struct hkd_problem {
  int n_nodes;
  const int* contacts;
  const double* refs;
  const double* w;
  const double* w_terminal;
} hkd_problem;

typedef struct hkd_solve_info {
  int status;                /* hkd_status */
  int iterations;            /* DDP iterations (backward sweep + line search) */
  int al_updates;            /* multiplier/penalty updates */
  int line_search_failures;  /* iterations whose line search found no decrease */
  double cost;               /* J of the plan (without AL terms) */
  double merit;              /* J + sum lambda h + sigma/2 h^2 */
  double max_violation;      /* max touchdown |h| of the plan, m (0 without touchdowns) */
  double regularization;     /* final mu (largest of the global one and the per-step ones of the last sweep) */
  long regularization_retries; /* Cholesky retries with a raised per-step mu during the call */
  double solve_time;         /* wall time of the call, s */
  double time_derivatives;   /* of which: the generated functions of the sweep (with variant.generated_q_function, the
                                q_function_<mode> calls, i.e. derivatives and Q assembly) and the reset/AL terms, s */
  double time_backward;      /* the rest of the backward sweep (hand Q assembly if used, factorisation, value), s */
  double time_forward;       /* forward rollouts of the line search, s */
  long flops_backward;       /* floating-point operations of one backward sweep (last one; a generated q_function
                                counts its CasADi operation count) */
} hkd_solve_info;

typedef struct hkd_mpc hkd_mpc;

/* Bytes needed for one solver (0 if the settings are invalid). */
HKD_API size_t hkd_mpc_memory_size(const hkd_model* model, const hkd_settings* settings);
/* Lay the solver out in a caller buffer of at least hkd_mpc_memory_size() bytes, at any address: the solver
 * aligns its blocks to 64 bytes itself (hkd_mpc_memory_size() includes the padding that takes). */
HKD_API hkd_status hkd_mpc_create(const hkd_model* model, const hkd_settings* settings, void* buffer, size_t size,
                          hkd_mpc** out);
/* Same with one malloc (the only allocation of the library); release with hkd_mpc_free. */
HKD_API hkd_status hkd_mpc_new(const hkd_model* model, const hkd_settings* settings, hkd_mpc** out);
HKD_API void hkd_mpc_free(hkd_mpc* mpc);

/* First solve from x0 (24, finite, |x0_i| <= settings.state_bound) at a finite time t, to convergence (up to
 * settings.max_iterations). u_guess: N x 24 finite initial controls, or NULL for zero joint velocities and, per
 * step, the stance GRFs nearest the eq. (4) reference that balance gravity with zero moment about the CoM (contact
 * points from the foothold reference). */
HKD_API hkd_status hkd_mpc_init(const hkd_model* model, hkd_mpc* mpc, const double* x0, double t,
                        const hkd_problem* problem, const double* u_guess, hkd_solve_info* info);
/* One MPC update (Sec. V-B) from the measured state (checked as x0 of init) at a finite time t >= the previous
 * plan's time (1e-9 s of slack): shift the plan by
 * round((t - t_prev) / dt) steps, warm-start with eq. (11), reuse the multipliers, reset sigma, and run
 * settings.replan_iterations DDP iterations (an AL update after each). The problem describes the new horizon. */
HKD_API hkd_status hkd_mpc_replan(const hkd_model* model, hkd_mpc* mpc, const double* x, double t,
                          const hkd_problem* problem, hkd_solve_info* info);
/* Change the MPC switches (eq. 11 warm start, multiplier reuse) between calls; each flag 0 or 1, else
 * HKD_ERR_INVALID_SETTINGS and nothing changes. */
HKD_API hkd_status hkd_mpc_set_switches(const hkd_model* model, hkd_mpc* mpc, int use_feedback_warm_start,
                                int reuse_multipliers);

/* The published plan (pointers stay valid for the solver's lifetime; contents change on the next success).
 * X: (N+1) x 24, U: N x 24, K: N x (24 x 24, column-major, K[i + 24 j] = du_i / dx_j), k_ff: N x 24,
 * lambda_td: N x 4 touchdown multipliers (nonzero only where a touchdown ends step k). */
typedef struct hkd_plan {
  int N;
  double dt;
  double t0;               /* time of node 0 */
  const int* contacts;     /* (N+1) x 4 schedule the plan was solved for */
  const double* X;
  const double* U;
  const double* K;
  const double* k_ff;
  const double* lambda_td;
  const double* Vx0;       /* value gradient at node 0 (24): d(optimal merit)/d x0 at convergence */
} hkd_plan;

HKD_API hkd_status hkd_mpc_get_plan(const hkd_model* model, const hkd_mpc* mpc, hkd_plan* plan);
/* Settings the solver was created with. */
HKD_API const hkd_settings* hkd_mpc_settings(const hkd_mpc* mpc);

#ifdef __cplusplus
}
#endif
#endif /* HKD_MPC_H */
