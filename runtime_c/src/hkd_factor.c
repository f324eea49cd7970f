/* hkd_factor.c: the factorisation step of the backward sweep (paper Sec. V-A): Cholesky of the regularised Quu,
 * the gains K_k and kff_k of the kept controls, the expected change, and the value (Vx, Vxx) at node k. */
#include <math.h>
#include <string.h>

#include "hkd_internal.h"

/* V[ib .. ib+4nb, cb .. cb+4] = Q - sum_a w_a[ib ..] w_a[cb ..]^T over the rows w_a of R (stride NRS): one tile of
 * the value update Vxx = Qxx - W^T W (Sec. V-A), with 4 nb x 4 sums held in registers while the nua rows stream
 * past. A diagonal tile (ib == cb) also fills, and reads Q, a little above the diagonal; those entries are unused. */
static inline void syrk_tile(const double* restrict R, int nua, const double* restrict Q, double* restrict V, int ib,
                             int cb, int nb) {
  double acc[4][12] = {{0.0}};
  const int nr = 4 * nb;
  for (int a = 0; a < nua; ++a) {
    const double* restrict w = R + NRS * a;
    for (int c = 0; c < 4; ++c) {
      const double wc = w[cb + c];
      for (int r = 0; r < nr; ++r) acc[c][r] += w[ib + r] * wc;
    }
  }
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < nr; ++r) V[ib + r + NX * (cb + c)] = Q[ib + r + NX * (cb + c)] - acc[c][r];
}

/* Factor the Q-function of step k (from hkd_q_assembly or the generated q_function) and write K_k, kff_k and the
 * value at node k into (Vx, Vxx). Returns -1 when Quu + mu I is not positive definite. Only the lower triangle of Qxx
 * is used, and Vxx is valid on and below the diagonal (mirrored for the hand kernels, which read whole columns). */
static inline int factor_core(hkd_mpc* mpc, int k, long fl, const int nua) {
  const int* act = mpc->active + nua * k;
  const double* restrict Qxx = mpc->Qxx;
  double* restrict R = mpc->R;

  /* Factor Quu + mu I = L L^T (Levenberg-Marquardt). An indefinite Quu (the exact AL Hessian can make it so)
   * raises mu for this step only and refactors; the Q-function is not reassembled and the sweep goes on. */
  double* restrict L = mpc->L;
  double mu = mpc->regularization;
  for (;;) {
    memcpy(L, mpc->Quu, sizeof(double) * nua * nua);
    for (int a = 0; a < nua; ++a) L[a + nua * a] += mu;
    if (!hkd_cholesky(nua, L)) break;
    mu = fmax(mu * mpc->settings.reg_increase, mpc->settings.reg_floor);
    ++mpc->regularization_retries;
    if (mu > mpc->settings.reg_max) return -1;
  }
  if (mu > mpc->regularization_step_max) mpc->regularization_step_max = mu;
  /* W = L^-1 R, row by row (forward substitution over whole aligned rows). */
HKD_UNROLL_12
  for (int i = 0; i < nua; ++i) {
    double* restrict ri = R + NRS * i;
    double acc[NRS]; /* the row stays in registers while the earlier rows are subtracted */
    for (int c = 0; c < NRS; ++c) acc[c] = ri[c];
HKD_UNROLL_12
    for (int k2 = 0; k2 < i; ++k2) {
      const double l = L[i + nua * k2];
      const double* restrict rk = R + NRS * k2;
      for (int c = 0; c < NRS; ++c) acc[c] -= l * rk[c];
    }
    const double inv = 1.0 / L[i + nua * i];
    for (int c = 0; c < NRS; ++c) ri[c] = acc[c] * inv;
  }
  /* Value at node k: Vx = Qx - W_x^T w_u, Vxx = Qxx - W_x^T W_x (= Qx + Qux^T k, Qxx + Qux^T K). */
  double* restrict Vx = mpc->Vx;
  double* restrict Vxx = mpc->Vxx;
  memcpy(Vx, mpc->Qx, sizeof(double) * NX);
  /* 4-column tiles of 4, 8 or 12 rows on and below the diagonal, summed in registers */
  for (int cb = 0; cb < NX; cb += 4) {
    const int rows = NX - cb;
    switch (rows) {
      case 24: syrk_tile(R, nua, Qxx, Vxx, cb, cb, 3); syrk_tile(R, nua, Qxx, Vxx, cb + 12, cb, 3); break;
      case 20: syrk_tile(R, nua, Qxx, Vxx, cb, cb, 3); syrk_tile(R, nua, Qxx, Vxx, cb + 12, cb, 2); break;
      case 16: syrk_tile(R, nua, Qxx, Vxx, cb, cb, 2); syrk_tile(R, nua, Qxx, Vxx, cb + 8, cb, 2); break;
      case 12: syrk_tile(R, nua, Qxx, Vxx, cb, cb, 3); break;
      case 8: syrk_tile(R, nua, Qxx, Vxx, cb, cb, 2); break;
      default: syrk_tile(R, nua, Qxx, Vxx, cb, cb, 1); break;
    }
    fl += 2L * nua * 4 * rows;
  }
  for (int a = 0; a < nua; ++a) {
    const double* restrict wa = R + NRS * a;
    const double wu = wa[QU_COL];
    for (int c = 0; c < NX; ++c) Vx[c] -= wa[c] * wu;
  }
  if (!mpc->generated_q) hkd_mirror_lower(Vxx); /* the hand kernels read whole columns, q_function the lower part */
  /* Back substitution L^T X = W gives Quu^-1 [Qux | Qu]; then kff, K and the expected change
   * expected_linear = k^T Qu, expected_quadratic = k^T Quu k (unregularised Quu). */
HKD_UNROLL_12
  for (int i = nua - 1; i >= 0; --i) {
    double* restrict ri = R + NRS * i;
    double acc[NRS];
    for (int c = 0; c < NRS; ++c) acc[c] = ri[c];
HKD_UNROLL_12
    for (int k2 = i + 1; k2 < nua; ++k2) {
      const double l = L[k2 + nua * i];
      const double* restrict rk = R + NRS * k2;
      for (int c = 0; c < NRS; ++c) acc[c] -= l * rk[c];
    }
    const double inv = 1.0 / L[i + nua * i];
    for (int c = 0; c < NRS; ++c) ri[c] = acc[c] * inv;
  }
  for (int a = 0; a < nua; ++a) mpc->step_kff[a] = -R[NRS * a + QU_COL];
  for (int a1 = 0; a1 < nua; ++a1) {
    mpc->expected_linear += mpc->step_kff[a1] * mpc->Qu[a1];
    double q = 0.0;
    for (int a2 = 0; a2 < nua; ++a2) q += mpc->Quu[a1 + nua * a2] * mpc->step_kff[a2];
    mpc->expected_quadratic += mpc->step_kff[a1] * q;
  }
  fl += nua * nua * nua / 3 + 2L * nua * nua * (NX + 1) + 2L * nua * NX + 2L * nua * nua;

  /* Scatter the reduced gains into the full control space. The rows of controls inactive at step k are already 0:
   * init clears K, and replan's shift keeps only rows of legs whose status is unchanged (whose inactive rows were 0
   * in the previous plan) and clears the others; tests/test_mpc.py checks it. */
  double* kff = mpc->kff + NU * k;
  double* K = mpc->K + NUX * k;
  memset(kff, 0, sizeof(double) * NU);
  for (int a = 0; a < nua; ++a) {
    const double* ra = R + NRS * a;
    kff[act[a]] = mpc->step_kff[a];
    for (int c = 0; c < NX; ++c) K[act[a] + NU * c] = -ra[c];
  }
  mpc->flops += fl;
  return 0;
}

/* The usual case, 12 kept controls, with the size known to the compiler: the triangular loops are unrolled, so
 * their changing trip counts cost no branch mispredictions. */
int hkd_factor_step(hkd_mpc* mpc, int k, long fl) {
  return mpc->n_active == NUA ? factor_core(mpc, k, fl, NUA) : factor_core(mpc, k, fl, mpc->n_active);
}
