/* Contact-mode study harness (templates/mode_bench.c.mako): times each listed function, inputs at a fixed point. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
% for f in functions:
int ${f}(const double** arg, double** res, int* iw, double* w, int mem);
% endfor

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void) {
  static double in[8][576], out[8][576], w[8192];
  static int iw[512];
  const double* arg[8];
  double* res[8];
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 576; ++k) in[i][k] = 0.05 + 0.01 * (double)((k * 7 + i) % 13);
    in[i][0] = 0.01;
    arg[i] = in[i];
    res[i] = out[i];
  }
% for f in functions:
  {
    double t0 = now_s();
    for (long r = 0; r < ${reps}; ++r) ${f}(arg, res, iw, w, 0);
    printf("${f} %.5f\n", (now_s() - t0) / ${reps}.0 * 1e6);
  }
% endfor
  return 0;
}
