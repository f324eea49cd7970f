/* hkd_linalg.c: the few dense kernels the backward sweep needs (n <= 24, column-major). */
#include <math.h>

#include "hkd_internal.h"

int hkd_cholesky(int n, double* a) {
  for (int j = 0; j < n; ++j) {
    double d = a[j + n * j];
    for (int k = 0; k < j; ++k) d -= a[j + n * k] * a[j + n * k];
    if (!(d > 0.0) || !isfinite(d)) return -1; /* also catches NaN */
    d = sqrt(d);
    a[j + n * j] = d;
    const double inv = 1.0 / d; /* one division per column, not per entry */
    for (int i = j + 1; i < n; ++i) {
      double v = a[i + n * j];
      for (int k = 0; k < j; ++k) v -= a[i + n * k] * a[j + n * k];
      a[i + n * j] = v * inv;
    }
    for (int i = 0; i < j; ++i) a[i + n * j] = 0.0; /* keep the upper triangle clean */
  }
  return 0;
}
