/* hkd_controller_internal.h: the controller's data, shared by its translation units (not installed). */
#ifndef HKD_CONTROLLER_INTERNAL_H
#define HKD_CONTROLLER_INTERNAL_H

#include <math.h>

#include "hkd_controller.h"

/* One leg's swing, from its liftoff (sim/legs.py, SwingState). */
typedef struct hkd_swing {
  double t_lift;      /* s, motion time of the liftoff */
  double p_lift[3];   /* foot at liftoff, world */
  double q_des[3];    /* the IK's last joint angles (warm start of the next tick) */
  double target[3];   /* touchdown target, world */
  double duration;    /* s */
  int landed;         /* a jump's swing touched the ground before its scheduled touchdown: the joints hold */
  double q_hold[3];   /* joints held since that early landing */
  int held;           /* any other swing touched down early: the foot holds its world touchdown point */
  double p_hold[3];   /* that point, world */
  int jump;           /* began with all four legs lifting at once: a jump's take-off (the body-frame flight swing) */
  double touchdown_offset; /* a jump's: its flight's CoM height offset at the touchdown, m (the landing pose) */
  int reaching;       /* a jump's leg scheduled in stance before its foot met the ground: it reaches down */
  double reach_time;  /* s it has reached for */
  double p_reach[3];  /* the foot when its stance began, world */
  double r_lift[3];   /* foot at liftoff relative to its abad joint, body axes */
} hkd_swing;

/* What the leg controller carries from tick to tick. */
typedef struct hkd_leg_state {
  hkd_swing swing[HKD_NLEG];
  int was_stance[HKD_NLEG];
} hkd_leg_state;

/* Work arrays of a generated-function call. */
typedef struct hkd_casadi_work {
  const double** arg;
  double** res;
  int* iwork;
  double* work;
} hkd_casadi_work;

/* What the reference generator carries from replan to replan. */
typedef struct hkd_reference_state {
  int has_command;       /* p_command holds the commanded position at t_command */
  double p_command[2], t_command;
  int has_stance_ik;     /* q_stance holds the IK angles of the horizon at t_stance */
  double t_stance;
} hkd_reference_state;

struct hkd_controller {
  const hkd_model* model;
  hkd_controller_config config;
  int n_segments;
  hkd_segment* segments; /* n_segments, copied at create */
  double* starts;        /* n_segments: start time of each segment */
  double* phase_starts;  /* n_segments: phase origin of a periodic gait (the previous segment's if it continues) */
  double nominal[12];    /* (4x3) nominal footholds relative to the CoM */
  hkd_leg_state legs;
  hkd_reference_state reference;
  double clock_time;     /* the motion time (sim/touchdown.py, MotionClock) */
  /* hkd_controller_step */
  long tick;             /* leg ticks since the start */
  int has_plan;          /* the solver holds a plan of this run */
  int failed_replans;
  double last_body[HKD_NB];
  hkd_estimator estimator; /* config.estimate_state: the step's Kalman filter */
  int estimate_started;
  int* step_contacts;    /* (N+1) x 4 */
  double* step_refs;     /* (N+1) x HKD_NREF */
  double clock_waited;   /* s the current landing has waited for its touchdown */
  int clock_loaded_segment; /* 1 + the segment in which a foot last sensed contact (0: none yet) */
  double* q_stance;      /* (N+1) x 12: the last horizon's IK angles (the next one's warm start) */
  /* reference scratch, (N+1) rows each */
  double *dz, *vz, *vx, *body, *q_work, *q_before, *J_work;
  int *jumping, *node_segment;
  /* calls of the generated functions: one work set for the leg side (leg controller), one for the planning side
   * (reference generator), so that the two-thread mode (hkd_async) runs them at once */
  hkd_casadi_work leg_work, plan_work;
  void* owned;           /* set by hkd_controller_new */
};

/* hkd_jumps.c: one node of the jump profile (sim/jumps.py, jump_profile) at time t in segment i, whose push keeps
 * its take-off velocity for `hold` s: the height offset, vertical and forward velocity; returns 1 when the node is
 * part of a jump (else the outputs are the segment's commands and 0). lowest: the landing's lowest offset. */
int hkd_jump_profile(const hkd_controller* c, double t, int i, double lowest, double hold, double* dz, double* vz,
                     double* vx);
/* vz0 of a flight of `duration` from the offset `takeoff` that touches down at the offset `touchdown`. */
double hkd_takeoff_velocity(double duration, double takeoff, double touchdown);

/* hkd_step.c: the pieces of hkd_controller_step, shared with the two-thread mode (hkd_async.c). */
/* The input checks of a step with solver mpc. */
hkd_status hkd_step_check(const hkd_model* model, const hkd_controller* c, const hkd_mpc* mpc, const hkd_sensors* s);
/* Leg side, first: sensed contact, the clock (ticks after the first), the scheduled contact into out; the motion time. */
double hkd_step_begin(const hkd_model* model, hkd_controller* c, const hkd_sensors* sensors, hkd_commands* out);
/* config.estimate_state: the Kalman filter's estimate into s->body and s->R (with out's contacts); that body, the
 * trunk point, into leg_body (12) for the leg controller; with config.whole_body_com s->body then moves to the whole
 * robot's CoM, the point of the MPC, the reference generator and the clock. */
hkd_status hkd_step_estimate(const hkd_model* model, hkd_controller* c, const hkd_commands* out, hkd_sensors* s,
                             double* leg_body);
/* The HKD state x (24) from the sensors, the contact and the plan in use (NULL: none yet). */
void hkd_first_step_contact(const hkd_model* model, const hkd_controller* c, double t, int* contact);
void hkd_model_state(const hkd_sensors* s, const int* contact, const hkd_plan* plan, double t, double* x);
/* 1 when this tick replans (every dt / leg_dt ticks). */
int hkd_step_replan_due(const hkd_controller* c);
/* Planning side: references and a solve (init the first time) from x at motion time t; its facts into out. */
hkd_status hkd_step_replan(const hkd_model* model, hkd_controller* c, hkd_mpc* mpc, double t, const double* x,
                           hkd_commands* out);
/* Leg side, last: stance forces (eq. 5 feedback on sensors->body), swing targets and torques (the legs on leg_body,
 * the trunk point) from plan into out; the tick is done. */
hkd_status hkd_step_finish(const hkd_model* model, hkd_controller* c, const hkd_plan* plan, double t,
                           const hkd_sensors* sensors, const double* leg_body, const double* x, hkd_commands* out);

/* x = (J^T J + damping I)^-1 J^T r for a 3x3 J (column-major) (hkd_legs.c). */
void hkd_damped_solve(const double* J, const double* r, double damping, double* x);

/* Calls the model's generated function id (dense inputs and outputs) with the work set w; 0 on success. */
int hkd_controller_eval(const hkd_controller* c, const hkd_casadi_work* w, hkd_function_id id, const double* const* in,
                        double* const* out);

/* CoM height of the standing pose: the trunk's standing height plus the CoM's offset in the trunk frame. */
static inline double hkd_standing_com_height(const hkd_model* m) { return m->standing_height + m->com_in_trunk[2]; }

static inline double hkd_clip(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* Scale a joint step (3) to at most `largest` rad per joint (the IKs' trust region). */
static inline void hkd_trust_region(double* step, double largest) {
  double m = 0.0;
  for (int a = 0; a < 3; ++a) m = fabs(step[a]) > m ? fabs(step[a]) : m;
  if (m > largest)
    for (int a = 0; a < 3; ++a) step[a] *= largest / m;
}

/* 1 if all n values are finite. */
static inline int hkd_all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* 1 if all n flags are 0 or 1. */
static inline int hkd_all_flags(const int* v, int n) {
  for (int i = 0; i < n; ++i)
    if (v[i] != 0 && v[i] != 1) return 0;
  return 1;
}

#endif /* HKD_CONTROLLER_INTERNAL_H */
