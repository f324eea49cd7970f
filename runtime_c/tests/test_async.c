/* test_async: the two-thread mode (hkd_async) of hkd_controller.h, plain (make test-c, prints the leg loop's worst
 * step) and under ThreadSanitizer (make test-tsan). One robot (-DHKD_MODEL_FN=a1_model) standing where the plan
 * starts: 1 s of leg ticks at 500 Hz in real time while the MPC thread replans; the first plan arrives, every later
 * step succeeds with torques within the limits, new plans keep arriving (at least MIN_PLANS, whatever the machine's
 * speed: a solve takes about 1 ms, 10 under TSan) and stopping joins the thread. Exit status 0 when every check
 * passes. Timings are printed, not checked (bench figures). */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hkd_controller.h"

const hkd_model* HKD_MODEL_FN(void);

#define MIN_PLANS 10 /* new plans in the 1 s of ticks */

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

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_until(double t) {
  const double dt = t - now_s();
  if (dt <= 0) return;
  struct timespec ts = {(time_t)dt, (long)((dt - (double)(time_t)dt) * 1e9)};
  nanosleep(&ts, NULL);
}

int main(void) {
  const hkd_model* m = HKD_MODEL_FN();
  hkd_controller_config cfg;
  hkd_controller_config_default(m, &cfg);
  for (int i = 0; i < 12; ++i) cfg.w[i] = cfg.w_terminal[i] = 1.0;
  for (int i = 12; i < HKD_NW; ++i) cfg.w[i] = 1e-3;
  hkd_segment stand;
  memset(&stand, 0, sizeof stand);
  stand.kind = HKD_SEGMENT_PERIODIC;
  stand.period = stand.duty = 1.0;
  stand.duration = 5.0;
  hkd_controller* c = NULL;
  hkd_mpc* mpc = NULL;
  hkd_settings settings;
  hkd_settings_default(&settings);
  CHECK(hkd_controller_new(m, &cfg, &stand, 1, &c) == HKD_SUCCESS, "controller");
  CHECK(hkd_mpc_new(m, &settings, &mpc) == HKD_SUCCESS, "solver");
  if (!c || !mpc) return 1;
  const size_t size = hkd_async_memory_size(m, c);
  void* buffer = malloc(size);
  hkd_async* a = NULL;
  CHECK(hkd_async_create(m, c, mpc, buffer, size - 64, &a) == HKD_ERR_BUFFER_TOO_SMALL, "small buffer");
  CHECK(hkd_async_create(m, c, mpc, buffer, size, &a) == HKD_SUCCESS, "create");
  if (!a) return 1;

  hkd_sensors s;
  memset(&s, 0, sizeof s);
  s.body[5] = m->standing_height + m->com_in_trunk[2];
  s.R[0] = s.R[4] = s.R[8] = 1.0;
  const double* nominal = hkd_controller_nominal_footholds(c);
  for (int j = 0; j < 4; ++j) {
    for (int k = 0; k < 3; ++k) s.feet[3 * j + k] = s.body[3 + k] + nominal[3 * j + k];
    s.foot_force[j] = m->mass * HKD_GRAVITY / 4;
  }
  memcpy(s.q, m->q_default, sizeof s.q);
  hkd_commands cmd;
  memset(&cmd, 0, sizeof cmd);
  /* the first plan: steps return HKD_ERR_NOT_INITIALIZED (and the motion waits) until it arrives */
  int waited = 0;
  hkd_status st = HKD_ERR_NOT_INITIALIZED;
  const double give_up = now_s() + 30.0;
  while ((st = hkd_controller_step_async(m, a, &s, &cmd)) == HKD_ERR_NOT_INITIALIZED && now_s() < give_up) {
    ++waited;
    sleep_until(now_s() + 0.002);
  }
  CHECK(st == HKD_SUCCESS, "first plan: %s after %d waits", hkd_status_message(st), waited);
  CHECK(cmd.motion_time == 0.0, "the motion started before its first plan: %g", cmd.motion_time);

  double worst = 0.0, oldest = 0.0, total = 0.0;
  int requests = 0, steps = 0, plans = 0;
  double plan_t0 = -1.0;
  const double start = now_s();
  for (int tick = 1; tick < 500; ++tick) {
    sleep_until(start + 0.002 * tick);
    const double t0 = now_s();
    st = hkd_controller_step_async(m, a, &s, &cmd);
    const double dt = now_s() - t0;
    CHECK(st == HKD_SUCCESS, "tick %d: %s", tick, hkd_status_message(st));
    total += dt;
    ++steps;
    if (dt > worst) worst = dt;
    if (cmd.plan_age > oldest) oldest = cmd.plan_age;
    const double t0_in_use = cmd.motion_time - cmd.plan_age;
    plans += fabs(t0_in_use - plan_t0) > 1e-9;
    plan_t0 = t0_in_use;
    requests += cmd.replanned;
    for (int n = 0; n < 12; ++n) CHECK(isfinite(cmd.tau[n]) && fabs(cmd.tau[n]) <= m->tau_max[n], "tau %g", cmd.tau[n]);
  }
  CHECK(requests >= 90, "replan requests %d of 100 due", requests);
  CHECK(plans >= MIN_PLANS, "%d new plans in 1 s", plans);
  CHECK(cmd.solve_status == HKD_SUCCESS, "last solve: %s", hkd_status_message(cmd.solve_status));
  CHECK(fabs(cmd.motion_time - 0.002 * 499) < 1e-9, "motion time %g", cmd.motion_time);
  hkd_async_stop(a);
  hkd_async_stop(a); /* idempotent */
  CHECK(hkd_controller_step_async(m, a, &s, &cmd) == HKD_ERR_NOT_INITIALIZED, "step after stop");
  free(buffer);
  hkd_mpc_free(mpc);
  hkd_controller_free(c);
  printf("%s two-thread mode: %s (%d failures); leg step mean %.1f us, worst %.1f us over %d steps while replans "
         "ran; %d new plans, the plan in use at most %.1f ms old\n",
         m->name, failures ? "FAILED" : "ok", failures, 1e6 * total / steps, 1e6 * worst, steps, plans, 1e3 * oldest);
  return failures ? 1 : 0;
}
