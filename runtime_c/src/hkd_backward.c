/* hkd_backward.c: the backward sweep of HS-DDP across the resets (paper Sec. V-A): step derivatives at the
 * nominal, the value through the reset map and the touchdown AL terms, the Q-function (hand-written sparse kernels
 * or the model's generated q_function_<mode>), and the sweep itself; the factorisation is in hkd_factor.c. */
#include <string.h>

#include "hkd_internal.h"

/* out (n) += M^T v over the pattern of M (24 x ncol): out_c += sum_r M[r,c] v[r]. */
static void sparse_tmv(const hkd_pattern* p, const double* M, const double* v, double* out) {
  for (int c = 0; c < NX; ++c) {
    double acc = 0.0;
    for (int e = p->col_start[c]; e < p->col_start[c + 1]; ++e) acc += M[p->row[e] + NX * c] * v[p->row[e]];
    out[c] += acc;
  }
}

/* Q-function of step k (Sec. V-A) from the step derivatives and the value (vx, vxx) at x_pre_k, over the nua
 * controls kept at step k: Qx, Qxx (on and below the diagonal, from the 4-aligned row at or above it), Quu (nua x
 * nua) and R (nua x NRS, row-major) = [Qux | Qu | 0], so that each control's row is one contiguous, aligned vector.
 * Shapes: A, B, lxx, luu, lux, buu 24x24 column-major. Returns the flops it spent. */
long hkd_q_assembly(hkd_mpc* mpc, int k) {
  const int mode = hkd_contact_mode(mpc->s + NL * k);
  const hkd_pattern *pattern_A = &mpc->pattern_A[mode], *pattern_B = &mpc->pattern_B[mode];
  const int nua = mpc->n_active;
  const int* act = mpc->active + nua * k;
  const double* restrict A = mpc->A;
  const double* restrict B = mpc->B;
  const double* restrict vx = mpc->vx;
  const double* restrict vxx = mpc->vxx;
  double* restrict M = mpc->M;
  double* restrict MT = mpc->MT;
  double* restrict VB = mpc->VB;
  double* restrict Qxx = mpc->Qxx;
  double* restrict R = mpc->R;
  const double dt = mpc->settings.dt;
  long fl = 0;

  /* Qx = lx + A^T vx; M = vxx A over the nonzeros of A (vxx symmetric: column r = row r); MT = M^T, whose
   * column r is row r of M. */
  memcpy(mpc->Qx, mpc->lx, sizeof(double) * NX);
  sparse_tmv(pattern_A, A, vx, mpc->Qx);
  for (int c = 0; c < NX; ++c) {
    double* restrict mc = M + NX * c;
    memset(mc, 0, sizeof(double) * NX);
    for (int e = pattern_A->col_start[c]; e < pattern_A->col_start[c + 1]; ++e) {
      const int r = pattern_A->row[e];
      const double a = A[r + NX * c];
      const double* restrict vr = vxx + NX * r;
      for (int i = 0; i < NX; ++i) mc[i] += vr[i] * a;
    }
  }
  for (int c = 0; c < NX; ++c)
    for (int r = 0; r < NX; ++r) MT[c + NX * r] = M[r + NX * c];
  /* Qxx[:, c] = lxx[:, c] + sum_r MT[:, r] A[r, c] (= A^T vxx A), lower part. */
  for (int c = 0; c < NX; ++c) {
    const int i0 = c & ~3;
    double* restrict qc = Qxx + NX * c;
    const double* restrict lc = mpc->lxx + NX * c;
    for (int i = i0; i < NX; ++i) qc[i] = lc[i];
    for (int e = pattern_A->col_start[c]; e < pattern_A->col_start[c + 1]; ++e) {
      const int r = pattern_A->row[e];
      const double a = A[r + NX * c];
      const double* restrict mr = MT + NX * r;
      for (int i = i0; i < NX; ++i) qc[i] += mr[i] * a;
    }
    fl += 2L * (NX - i0) * (pattern_A->col_start[c + 1] - pattern_A->col_start[c]);
  }
  fl += 2L * NX * pattern_A->nnz + 2L * pattern_A->nnz;

  /* Reduced control blocks over the nonzeros of the kept columns of B:
   * row a of R = [lux[a, :] + sum_r B[r, a] M[r, :] | lu[a] + B[:, a]^T vx], VB[:, a] = vxx B[:, a],
   * Quu = luu + dt buu + B^T VB (lower, mirrored). */
  int nnzb = 0;
  for (int a = 0; a < nua; ++a) {
    const int ca = act[a];
    double* restrict ra = R + NRS * a;
    double* restrict vb = VB + NX * a;
    double qu = mpc->lu[ca];
    if (mpc->lux_zero)
      memset(ra, 0, sizeof(double) * NX);
    else
      for (int c = 0; c < NX; ++c) ra[c] = mpc->lux[ca + NU * c];
    memset(vb, 0, sizeof(double) * NX);
    for (int e = pattern_B->col_start[ca]; e < pattern_B->col_start[ca + 1]; ++e) {
      const int r = pattern_B->row[e];
      const double b = B[r + NX * ca];
      const double* restrict mr = MT + NX * r;
      const double* restrict vr = vxx + NX * r;
      qu += b * vx[r];
      for (int c = 0; c < NX; ++c) ra[c] += b * mr[c];
      for (int i = 0; i < NX; ++i) vb[i] += vr[i] * b;
    }
    ra[QU_COL] = qu;
    for (int c = QU_COL + 1; c < NRS; ++c) ra[c] = 0.0;
    mpc->Qu[a] = qu;
    nnzb += pattern_B->col_start[ca + 1] - pattern_B->col_start[ca];
  }
  for (int a2 = 0; a2 < nua; ++a2) {
    const int c2 = act[a2];
    const double* restrict vb = VB + NX * a2;
    for (int a1 = a2; a1 < nua; ++a1) {
      const int c1 = act[a1];
      double acc = mpc->luu[c1 + NU * c2] + dt * mpc->buu[c1 + NU * c2];
      for (int e = pattern_B->col_start[c1]; e < pattern_B->col_start[c1 + 1]; ++e)
        acc += B[pattern_B->row[e] + NX * c1] * vb[pattern_B->row[e]];
      mpc->Quu[a1 + nua * a2] = acc;
      mpc->Quu[a2 + nua * a1] = acc;
    }
  }
  fl += 2L * NX * nnzb * 2 + 2L * nnzb + (long)nua * nnzb;
  return fl;
}

/* Q-function of step k from the model's generated q_function of the step's contact mode (derivatives and
 * assembly in one call, straight into the runtime's blocks: Qx, Qxx, R = [Qux | Qu | 0] rows, Quu). */
static hkd_status q_generated(hkd_mpc* mpc, int k, long* fl) {
  const int mode = hkd_contact_mode(mpc->s + NL * k);
  const double dt = mpc->settings.dt;
  const double* in[9] = {mpc->nominal.X + NX * k, mpc->nominal.U + NU * k, mpc->refs + HKD_NREF * k, mpc->weights,
                         &dt, &mpc->settings.barrier_eps, &mpc->settings.barrier_delta, mpc->vx, mpc->vxx};
  double* out[4] = {mpc->Qx, mpc->Qxx, mpc->R, mpc->Quu};
  if (hkd_eval(mpc, (hkd_function_id)(HKD_FN_Q_FUNCTION_0000 + mode), in, out)) return HKD_ERR_MODEL_EVAL;
  for (int a = 0; a < mpc->n_active; ++a) mpc->Qu[a] = mpc->R[NRS * a + QU_COL];
  *fl = mpc->model->q_flops[mode];
  return HKD_SUCCESS;
}

/* One step of the backward sweep with the hand kernels: given the value (vx, vxx) at x_pre_k (after reset and AL
 * terms) and the step derivatives, assemble, factor, and write the gains and the value at node k. */
int hkd_backward_step(hkd_mpc* mpc, int k) { return hkd_factor_step(mpc, k, hkd_q_assembly(mpc, k)); }

/* Evaluate every derivative of step k at the nominal trajectory into the scratch blocks. */
hkd_status hkd_step_derivatives(hkd_mpc* mpc, int k) {
  const double dt = mpc->settings.dt;
  const double *x = mpc->nominal.X + NX * k, *u = mpc->nominal.U + NU * k, *s = mpc->s + NL * k;
  {
    const double* in[4] = {x, u, s, &dt};
    double* out[3] = {mpc->xtmp, mpc->A, mpc->B};
    if (hkd_eval(mpc, HKD_FN_STEP_DERIVATIVES, in, out)) return HKD_ERR_MODEL_EVAL;
  }
  {
    const double* in[6] = {x, u, s, mpc->refs + HKD_NREF * k, mpc->weights, &dt};
    double* out[6] = {mpc->scalar_out, mpc->lx, mpc->lu, mpc->lxx, mpc->luu, mpc->lux};
    if (hkd_eval(mpc, HKD_FN_RUNNING_COST, in, out)) return HKD_ERR_MODEL_EVAL;
  }
  /* GRF barrier of each stance leg (scaled by dt, as in the objective): gradient added into lu; the Hessian goes
   * to the leg's 3x3 block of buu (every block rewritten, zero for swing legs), which hkd_q_assembly adds to luu
   * (luu is a sparse target and keeps its own pattern). */
  for (int j = 0; j < NL; ++j) {
    double bl[3], h3[9] = {0.0};
    if (s[j] != 0.0) {
      const double* in[3] = {u + HKD_U_GRF + 3 * j, &mpc->settings.barrier_eps, &mpc->settings.barrier_delta};
      double* out[3] = {mpc->scalar_out + 1, bl, h3};
      if (hkd_eval(mpc, HKD_FN_GRF_BARRIER_LEG, in, out)) return HKD_ERR_MODEL_EVAL;
      for (int i = 0; i < 3; ++i) mpc->lu[HKD_U_GRF + 3 * j + i] += dt * bl[i];
    }
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) mpc->buu[(HKD_U_GRF + 3 * j + r) + NU * (HKD_U_GRF + 3 * j + c)] = h3[r + 3 * c];
  }
  return HKD_SUCCESS;
}

/* Value (vx, vxx) at x_pre_k from the value (Vx, Vxx) at node k+1: through the reset map (first order,
 * G = P^T G', H = P^T H' P; Sec. V-A) and the touchdown AL terms: gradient (lambda + sigma h) h_x, Hessian
 * sigma h_x^T h_x (Gauss-Newton, positive semidefinite like the rest of the iLQR model) plus, only with
 * settings.exact_touchdown_hessian, sum (lambda + sigma h) h_xx, which can make Quu indefinite. */
static hkd_status value_before_switch(hkd_mpc* mpc, int k) {
  const double* s = mpc->s + NL * k;
  const double* xpre = mpc->nominal.Xpre + NX * k;
  if (mpc->switches[k]) {
    if (mpc->generated_q) hkd_mirror_lower(mpc->Vxx); /* the products below read whole columns */
    const double* in[3] = {xpre, s, s + NL};
    double* out[2] = {mpc->xtmp, mpc->P};
    if (hkd_eval(mpc, HKD_FN_RESET_MAP, in, out)) return HKD_ERR_MODEL_EVAL;
    /* P is the identity except the rows of the switching legs: multiply by its nonzeros only.
     * vx = P^T Vx, M = Vxx P, vxx = P^T Vxx P = M^T P (Vxx symmetric). */
    const double* restrict P = mpc->P;
    const double* restrict V = mpc->Vxx;
    double* restrict M = mpc->M;
    double* restrict MT = mpc->MT;
    long nnz = 0;
    for (int c = 0; c < NX; ++c) {
      double acc = 0.0;
      double* restrict mc = M + NX * c;
      memset(mc, 0, sizeof(double) * NX);
      for (int r = 0; r < NX; ++r) {
        const double pv = P[r + NX * c];
        if (pv == 0.0) continue;
        ++nnz;
        acc += pv * mpc->Vx[r];
        const double* restrict vr = V + NX * r;
        for (int i = 0; i < NX; ++i) mc[i] += vr[i] * pv;
      }
      mpc->vx[c] = acc;
    }
    for (int c = 0; c < NX; ++c)
      for (int r = 0; r < NX; ++r) MT[c + NX * r] = M[r + NX * c];
    for (int c = 0; c < NX; ++c) {
      double* restrict vc = mpc->vxx + NX * c;
      memset(vc, 0, sizeof(double) * NX);
      for (int r = 0; r < NX; ++r) {
        const double pv = P[r + NX * c];
        if (pv == 0.0) continue;
        const double* restrict mr = MT + NX * r;
        for (int i = 0; i < NX; ++i) vc[i] += mr[i] * pv;
      }
    }
    mpc->flops += 4L * NX * nnz + 2L * nnz;
  } else {
    double* t = mpc->vx; /* no reset: the value passes unchanged, so swap the buffers instead of copying */
    mpc->vx = mpc->Vx;
    mpc->Vx = t;
    t = mpc->vxx;
    mpc->vxx = mpc->Vxx;
    mpc->Vxx = t;
  }
  double wgt[NL];
  int any = 0;
  for (int j = 0; j < NL; ++j) {
    wgt[j] = 0.0;
    if (mpc->touchdown[NL * k + j]) {
      wgt[j] = mpc->multiplier[NL * k + j] + mpc->penalty[NL * k + j] * mpc->nominal.h[NL * k + j];
      any = 1;
    }
  }
  if (any) {
    double h[NL];
    const double* in[2] = {xpre, &mpc->settings.ground};
    double* out[2] = {h, mpc->hx};
    if (hkd_eval(mpc, HKD_FN_TOUCHDOWN_CONSTRAINT, in, out)) return HKD_ERR_MODEL_EVAL;
    if (mpc->settings.exact_touchdown_hessian) {
      const double* inh[2] = {xpre, wgt};
      double* outh[1] = {mpc->hxx};
      if (hkd_eval(mpc, HKD_FN_TOUCHDOWN_HESSIAN, inh, outh)) return HKD_ERR_MODEL_EVAL;
      for (int i = 0; i < NXX; ++i) mpc->vxx[i] += mpc->hxx[i];
    }
    for (int j = 0; j < NL; ++j) {
      if (!mpc->touchdown[NL * k + j]) continue;
      const double sg = mpc->penalty[NL * k + j];
      for (int c = 0; c < NX; ++c) {
        const double hc = mpc->hx[j + NL * c];
        mpc->vx[c] += wgt[j] * hc;
        for (int r = 0; r < NX; ++r) mpc->vxx[r + NX * c] += sg * mpc->hx[j + NL * r] * hc;
      }
    }
  }
  return HKD_SUCCESS;
}

/* Backward sweep (Sec. V-A) around the nominal, from the terminal cost to node 0. */
hkd_status hkd_backward_sweep(hkd_mpc* mpc, double* t_deriv) {
  const int N = mpc->N;
  double t_derivatives = 0.0;
  mpc->expected_linear = mpc->expected_quadratic = 0.0;
  mpc->flops = 0;
  mpc->regularization_step_max = 0.0;
  { /* terminal value (Vxx is a scratch block: clear it for the sparse lxx) */
    memset(mpc->Vxx, 0, sizeof(double) * NXX);
    const double* in[4] = {mpc->nominal.X + NX * N, mpc->s + NL * N, mpc->refs + HKD_NREF * N,
                           mpc->terminal_weights};
    double* out[3] = {mpc->scalar_out, mpc->Vx, mpc->Vxx};
    if (hkd_eval(mpc, HKD_FN_TERMINAL_COST, in, out)) return HKD_ERR_MODEL_EVAL;
  }
  for (int k = N - 1; k >= 0; --k) {
    double t0 = hkd_now_s();
    long fl = 0;
    hkd_status st = mpc->generated_q ? HKD_SUCCESS : hkd_step_derivatives(mpc, k);
    if (st == HKD_SUCCESS) st = value_before_switch(mpc, k);
    if (st == HKD_SUCCESS && mpc->generated_q) st = q_generated(mpc, k, &fl); /* timed with the derivatives */
    t_derivatives += hkd_now_s() - t0;
    if (st != HKD_SUCCESS) {
      *t_deriv += t_derivatives;
      return st;
    }
    if (!mpc->generated_q) fl = hkd_q_assembly(mpc, k);
    if (hkd_factor_step(mpc, k, fl)) {
      *t_deriv += t_derivatives;
      return HKD_ERR_REGULARIZATION;
    }
  }
  *t_deriv += t_derivatives;
  if (!hkd_finite_bounded(mpc->Vx, NX, HKD_VALUE_BOUND) || !(mpc->expected_linear == mpc->expected_linear))
    return HKD_ERR_DIVERGED;
  memcpy(mpc->Vx0, mpc->Vx, sizeof(double) * NX);
  return HKD_SUCCESS;
}
