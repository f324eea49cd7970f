/* hkd_linalg.c: the few dense kernels the backward sweep needs (n <= 24, column-major). */
#include <float.h>
#include <math.h>

#include "hkd_internal.h"

/* Right-looking: after column j is scaled, the trailing lower triangle is updated column by column, so every
 * inner loop runs down a contiguous column. Only the lower triangle is read and written. 1/sqrt(d) is formed as
 * sqrt(d) * (1/d): the square root and the division run in parallel, which shortens the column-to-column chain. */
static inline int cholesky(int n, double* restrict a) {
  for (int j = 0; j < n; ++j) {
    double* cj = a + n * j;
    const double d = cj[j];
    if (!(d >= DBL_MIN) || !isfinite(d)) return -1; /* also NaN, and a pivot so small that 1/d would overflow */
    const double s = sqrt(d), inv = s * (1.0 / d);
    cj[j] = s;
    for (int i = j + 1; i < n; ++i) cj[i] *= inv;
    for (int k = j + 1; k < n; ++k) {
      const double l = cj[k];
      double* ck = a + n * k;
      for (int i = k; i < n; ++i) ck[i] -= cj[i] * l;
    }
  }
  return 0;
}

/* The sweep's case, n = 12 (the kept controls), with the size known to the compiler: it unrolls the short loops. */
int hkd_cholesky(int n, double* a) { return n == NUA ? cholesky(NUA, a) : cholesky(n, a); }
