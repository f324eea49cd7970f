/* hkd_constants.h: default values of the solver settings and the bounds they are checked against (included by
 * hkd_mpc.h). hkd_settings_default fills an hkd_settings with exactly these; the field documentation is in
 * hkd_mpc.h. */
#ifndef HKD_CONSTANTS_H
#define HKD_CONSTANTS_H

/* --- hkd_settings ------------------------------------------------------------------------------------------------ */
#define HKD_DEFAULT_N 50                        /* horizon steps */
#define HKD_DEFAULT_DT 0.01                     /* step, s */
#define HKD_DEFAULT_GROUND 0.0                  /* ground height of the touchdown constraint, m */
#define HKD_DEFAULT_BARRIER_EPS 0.01            /* GRF barrier weight */
#define HKD_DEFAULT_BARRIER_DELTA 0.1           /* relaxation threshold of the GRF barrier, N */
#define HKD_DEFAULT_MAX_ITERATIONS 100          /* DDP iterations of init, as in the paper */
#define HKD_DEFAULT_REPLAN_ITERATIONS 3         /* DDP iterations per replan */
#define HKD_DEFAULT_COST_TOLERANCE 1e-6         /* relative merit change of the inner stop */
#define HKD_DEFAULT_AL_INNER_TOLERANCE 1e-4     /* the inner stop's tolerance while a touchdown is violated */
#define HKD_DEFAULT_CONSTRAINT_TOLERANCE 1e-3   /* outer stop: max touchdown |h|, m */
#define HKD_DEFAULT_SIGMA_INIT 50.0             /* AL penalty at start and after each replan's reset */
#define HKD_DEFAULT_SIGMA_GROWTH 5.0            /* AL penalty factor while |h| stays large */
#define HKD_DEFAULT_SIGMA_MAX 1e5               /* AL penalty cap */
#define HKD_DEFAULT_PENALTY_THRESHOLD 0.01      /* |h| above which the penalty grows, m */
#define HKD_DEFAULT_REG_INIT 0.0                /* Levenberg-Marquardt mu at the first iteration */
#define HKD_DEFAULT_REG_MIN 1e-6                /* mu below this snaps to 0 */
#define HKD_DEFAULT_REG_FLOOR 1e-3              /* first nonzero mu after a failed factorisation */
#define HKD_DEFAULT_REG_MAX 1e8                 /* largest mu before giving up */
#define HKD_DEFAULT_REG_INCREASE 4.0            /* mu factor on failure */
#define HKD_DEFAULT_REG_DECREASE 20.0           /* mu divisor on success */
#define HKD_DEFAULT_LS_SHRINK 0.5               /* line-search step factor */
#define HKD_DEFAULT_LS_MIN_STEP 1e-4            /* smallest line-search step tried */
#define HKD_DEFAULT_LS_ARMIJO 0.01              /* Armijo fraction of the expected change */
#define HKD_DEFAULT_STATE_BOUND 1e4             /* |x_i| above this counts as divergence */
#define HKD_DEFAULT_EXACT_TOUCHDOWN_HESSIAN 0   /* 0: Gauss-Newton touchdown Hessian */
#define HKD_DEFAULT_USE_FEEDBACK_WARM_START 1   /* replan warm start with the feedback gains, eq. (11) */
#define HKD_DEFAULT_REUSE_MULTIPLIERS 1         /* replan keeps the touchdown multipliers */

/* --- hkd_solver_variant (hkd_settings.variant) ------------------------------------------------------------------- */
#define HKD_DEFAULT_ELIMINATE_INACTIVE 1        /* drop the controls without effect in the mode from the sweep */
#define HKD_DEFAULT_SPARSE_KERNELS 1            /* products over the structural nonzeros of A and B */
#define HKD_DEFAULT_GENERATED_Q_FUNCTION 1      /* Q-functions from the model's generated q_function_<mode> */

/* --- settings validation ------------------------------------------------------------------------------------------ */
/* hkd_settings are checked against these by hkd_mpc_memory_size, hkd_mpc_create and hkd_mpc_new (the full rules are
 * in docs/c-api.md). They keep every loop of a solve finite and every intermediate finite; the defaults are far
 * inside them. */
#define HKD_MAX_HORIZON 100000                  /* largest N accepted */
#define HKD_MAX_DT 1.0                          /* largest dt, s (N dt <= 1e5 s: t0 + N dt never overflows) */
#define HKD_MAX_ITERATIONS_LIMIT 100000         /* largest max_iterations and replan_iterations */
#define HKD_MAX_STATE_BOUND 1e8                 /* largest state_bound (squares of states stay far from overflow) */
#define HKD_MAX_PENALTY 1e12                    /* largest sigma_init and sigma_max (the multiplier updates stay
                                                   finite) */
#define HKD_MAX_LINE_SEARCH_STEPS 1000          /* most step lengths one line search may try:
                                                   1 + log(ls_min_step) / log(ls_shrink) */
#define HKD_MAX_REGULARIZATION_STEPS 1000       /* most raises of mu from reg_floor to reg_max:
                                                   log(reg_max / reg_floor) / log(reg_increase) */

#endif /* HKD_CONSTANTS_H */
