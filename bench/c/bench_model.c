/* bench_model: time every generated function of one robot through its dispatch table.
 * Build: make bench (links build/<robot>/lib<robot>_hkd.a, -DHKD_MODEL_FN=<robot>_model).
 * Prints one line per function: "<symbol> <microseconds per call>". Inputs are a fixed, non-special point. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "hkd_model.h"

#ifndef HKD_MODEL_FN
#error "define HKD_MODEL_FN, e.g. -DHKD_MODEL_FN=a1_model"
#endif
const hkd_model* HKD_MODEL_FN(void);

enum { MAX_IO = 12, MAX_BLOCK = 24 * 24, MAX_W = 1 << 16 };

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char** argv) {
  const hkd_model* m = HKD_MODEL_FN();
  long reps = argc > 1 ? atol(argv[1]) : 20000;
  static double in[MAX_IO][MAX_BLOCK], out[MAX_IO][MAX_BLOCK];
  static double w[MAX_W];
  static int iw[256];
  const double* arg[MAX_IO];
  double* res[MAX_IO];
  if (m->max_sz_w > MAX_W || m->max_sz_iw > 256 || m->max_sz_arg > MAX_IO || m->max_sz_res > MAX_IO) return 2;
  for (int i = 0; i < MAX_IO; ++i) {
    for (int k = 0; k < MAX_BLOCK; ++k) in[i][k] = 0.05 + 0.01 * (double)((k * 7 + i) % 13);
    in[i][0] = 0.01; /* dt, eps, ground: small positive scalars */
    arg[i] = in[i];
    res[i] = out[i];
  }
  for (int f = 0; f < HKD_FN_COUNT; ++f) {
    const hkd_function* fn = &m->fn[f];
    double t0 = now_s();
    for (long r = 0; r < reps; ++r) fn->eval(arg, res, iw, w, 0);
    double us = (now_s() - t0) / (double)reps * 1e6;
    printf("%s %.4f\n", fn->name, us);
  }
  return 0;
}
