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
  int landed;         /* touched the ground before its scheduled touchdown */
  double q_hold[3];   /* joints held since that early landing */
} hkd_swing;

/* What the leg controller carries from tick to tick. */
typedef struct hkd_leg_state {
  hkd_swing swing[HKD_NLEG];
  int was_stance[HKD_NLEG];
} hkd_leg_state;

struct hkd_controller {
  const hkd_model* model;
  hkd_controller_config config;
  int n_segments;
  hkd_segment* segments; /* n_segments, copied at create */
  double* starts;        /* n_segments: start time of each segment */
  double* phase_starts;  /* n_segments: phase origin of a periodic gait (the previous segment's if it continues) */
  double nominal[12];    /* (4x3) nominal footholds relative to the CoM */
  hkd_leg_state legs;
  /* calls of the generated functions */
  const double** casadi_arg;
  double** casadi_res;
  int* casadi_iwork;
  double* casadi_work;
  void* owned;           /* set by hkd_controller_new */
};

/* Calls the model's generated function id (dense inputs and outputs); 0 on success. */
int hkd_controller_eval(const hkd_controller* c, hkd_function_id id, const double* const* in, double* const* out);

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
