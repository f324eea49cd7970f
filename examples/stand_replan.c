/* stand_replan: the smallest C program on the installed library. Links libhkd_runtime.a and one robot's model
 * (A1 by default; -DROBOT_MODEL=mini_cheetah_model for another), solves a standing problem from a state 3 cm
 * below the standing height, then replans ten times along its own plan, printing cost and solve time.
 *
 *   make install PREFIX=/opt/hkd
 *   cc -std=c99 stand_replan.c -I/opt/hkd/include/hkd /opt/hkd/lib/liba1_hkd.a /opt/hkd/lib/libhkd_runtime.a -lm
 *
 * Exit status 0 when every solve succeeded and the plan rose back towards the standing height. */
#include <stdio.h>
#include <string.h>

#include "hkd_mpc.h"

#ifndef ROBOT_MODEL
#define ROBOT_MODEL a1_model
#endif
const hkd_model* ROBOT_MODEL(void);

enum { N = HKD_DEFAULT_N, NODES = HKD_DEFAULT_N + 1 };

static int contacts[NODES * HKD_NLEG];
static double refs[NODES * HKD_NREF], x[HKD_NX];
static double w[HKD_NW], w_terminal[HKD_NWT];

/* Foot-sphere centres of the standing pose relative to the CoM, through the model's generated foot_positions. */
static int standing_feet(const hkd_model* m, double feet[12]) {
  static double work[4096];
  static int iwork[256];
  const double base[6] = {0, 0, 0, 0, 0, 0};
  const double* arg[8] = {base, m->q_default};
  double* res[8] = {feet};
  if (m->max_sz_w > 4096 || m->max_sz_iw > 256) return -1;
  return m->fn[HKD_FN_FOOT_POSITIONS].eval(arg, res, iwork, work, 0);
}

/* This example's weights: tracking of the body (height most), light regularisation elsewhere. */
static void example_weights(void) {
  for (int i = 0; i < 12; ++i) w[HKD_W_BODY + i] = w_terminal[HKD_WT_BODY + i] = 1.0;
  w[HKD_W_BODY + HKD_X_POSITION + 2] = 30.0;
  w_terminal[HKD_WT_BODY + HKD_X_POSITION + 2] = 300.0;
  for (int i = 0; i < 3; ++i) {
    w[HKD_W_JOINT + i] = w_terminal[HKD_WT_JOINT + i] = 0.2;
    w[HKD_W_FOOTHOLD + i] = 50.0, w_terminal[HKD_WT_FOOTHOLD + i] = 500.0;
    w[HKD_W_GRF + i] = 1e-3;
    w[HKD_W_JOINT_VELOCITY + i] = 0.1;
  }
  w[HKD_W_INACTIVE] = 1e-3;
}

int main(void) {
  const hkd_model* m = ROBOT_MODEL();
  double feet[12];
  if (standing_feet(m, feet) != 0) return 1;
  const double height = m->standing_height + m->com_in_trunk[2];
  for (int k = 0; k < NODES; ++k) {
    double* r = refs + HKD_NREF * k;
    r[HKD_REF_BODY + HKD_X_POSITION + 2] = height;
    for (int i = 0; i < 12; ++i) {
      contacts[k * HKD_NLEG + i / 3] = 1;
      r[HKD_REF_JOINT + i] = m->q_default[i];
      r[HKD_REF_FOOTHOLD + i] = feet[i]; /* p_f - p */
      if (i % 3 == 2) r[HKD_REF_GRF + i] = m->mass * 9.81 / HKD_NLEG; /* eq. (4) */
    }
  }
  x[HKD_X_POSITION + 2] = height - 0.03; /* the CoM 3 cm low, the feet on the ground */
  for (int i = 0; i < 12; ++i) x[HKD_X_FEET + i] = feet[i] + (i % 3 == 2 ? height : 0.0);
  example_weights();

  hkd_settings settings;
  hkd_settings_default(&settings);
  hkd_mpc* mpc = NULL;
  hkd_status st = hkd_mpc_new(m, &settings, &mpc);
  if (st != HKD_SUCCESS) {
    fprintf(stderr, "hkd_mpc_new: %s\n", hkd_status_message(st));
    return 1;
  }
  const hkd_problem problem = {NODES, contacts, refs, w, w_terminal};
  hkd_solve_info info;
  hkd_plan plan;
  st = hkd_mpc_init(m, mpc, x, 0.0, &problem, NULL, &info);
  printf("%s: init %s, %d iterations, cost %.4f, %.3f ms\n", m->name, hkd_status_message(st), info.iterations,
         info.cost, info.solve_time * 1e3);
  int ok = st == HKD_SUCCESS || st == HKD_MAX_ITERATIONS;
  for (int step = 1; ok && step <= 10; ++step) {
    hkd_mpc_get_plan(m, mpc, &plan);
    memcpy(x, plan.X + HKD_NX, sizeof x); /* the plan's next state: as if the robot followed it */
    st = hkd_mpc_replan(m, mpc, x, settings.dt * step, &problem, &info);
    ok = st == HKD_SUCCESS;
    printf("  replan %2d: %s, cost %.4f, %.3f ms\n", step, hkd_status_message(st), info.cost, info.solve_time * 1e3);
  }
  hkd_mpc_get_plan(m, mpc, &plan);
  const double z_end = plan.X[N * HKD_NX + HKD_X_POSITION + 2];
  printf("planned CoM height after the horizon: %.4f m (standing %.4f m)\n", z_end, height);
  hkd_mpc_free(mpc);
  return ok && z_end > height - 0.01 ? 0 : 1;
}
