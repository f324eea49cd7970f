/* hkd_ddp.c: HS-DDP iterations (paper Sec. V-A): rollout, backward sweep across resets, line search, AL update. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <string.h>
#include <time.h>

#include "hkd_internal.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int hkd_eval(hkd_mpc* d, hkd_function_id id, const double* const* in, double* const* out) {
  const hkd_function* f = &d->model->fn[id];
  const int* const* sp = d->sparsity[id];
  for (int i = 0; i < f->n_in; ++i) d->arg[i] = in[i];
  for (int i = 0; i < f->n_out; ++i) d->res[i] = (sp[i] && out[i]) ? d->nz + d->nz_off[id][i] : out[i];
  const int st = f->eval(d->arg, d->res, d->iw, d->cw, 0);
  if (st) return st;
  for (int i = 0; i < f->n_out; ++i) { /* scatter: nonzeros into the dense column-major target */
    if (!sp[i] || !out[i]) continue;
    const int nrow = sp[i][0], ncol = sp[i][1];
    const int* colind = sp[i] + 2;
    const int* row = colind + ncol + 1;
    const double* nz = d->nz + d->nz_off[id][i];
    double* o = out[i];
    for (int c = 0; c < ncol; ++c)
      for (int e = colind[c]; e < colind[c + 1]; ++e) o[row[e] + nrow * c] = nz[e];
  }
  return 0;
}

/* Nonzeros of A and B in each of the 16 contact modes (a stance leg's foot position enters the moment, a swing
 * leg's does not), from random points: an entry that is not identically zero in a mode is numerically zero at a
 * random point with probability 0, and three points are probed per mode. */
hkd_status hkd_probe_patterns(hkd_mpc* d) {
  double x[NX], u[NU], s[NL], dt = d->set.dt;
  unsigned seed = 12345u;
  for (int m = 0; m < HKD_NMODE; ++m) {
    unsigned char ma[NXX], mb[NXX];
    memset(ma, 0, sizeof ma);
    memset(mb, 0, sizeof mb);
    for (int i = 0; i < NX; ++i) ma[i + NX * i] = 1; /* Euler step: A = I + dt df/dx */
    for (int j = 0; j < NL; ++j) s[j] = (m >> j) & 1;
    for (int rep = 0; rep < 3; ++rep) {
      for (int i = 0; i < NX; ++i) {
        seed = seed * 1103515245u + 12345u;
        x[i] = 0.1 + 0.8 * (double)((seed >> 8) & 0xffff) / 65536.0;
        seed = seed * 1103515245u + 12345u;
        u[i] = 0.1 + 0.8 * (double)((seed >> 8) & 0xffff) / 65536.0;
      }
      const double* in[4] = {x, u, s, &dt};
      double* out[3] = {d->xtmp, d->A, d->B};
      if (hkd_eval(d, HKD_FN_STEP_DERIVATIVES, in, out)) return HKD_ERR_MODEL_EVAL;
      for (int i = 0; i < NXX; ++i) {
        if (d->A[i] != 0.0) ma[i] = 1;
        if (d->B[i] != 0.0) mb[i] = 1;
      }
    }
    if (!d->set.sparse_kernels) { /* dense variant, for the benchmark comparison */
      memset(ma, 1, sizeof ma);
      memset(mb, 1, sizeof mb);
    }
    hkd_pattern* p[2] = {&d->pa[m], &d->pb[m]};
    const unsigned char* mk[2] = {ma, mb};
    for (int t = 0; t < 2; ++t) {
      int n = 0;
      for (int c = 0; c < NX; ++c) {
        p[t]->col_start[c] = n;
        for (int r = 0; r < NX; ++r)
          if (mk[t][r + NX * c]) p[t]->row[n++] = r;
      }
      p[t]->col_start[NX] = n;
      p[t]->nnz = n;
    }
  }
  return HKD_SUCCESS;
}

/* Index of a contact status (4 flags) among the 16 modes: bit j set when leg j is in stance. */
static int contact_mode(const double* s) {
  int mode = 0;
  for (int j = 0; j < NL; ++j) mode |= (s[j] != 0.0) << j;
  return mode;
}

static int finite_bounded(const double* v, int n, double bound) {
  for (int i = 0; i < n; ++i)
    if (!(fabs(v[i]) <= bound)) return 0; /* false for NaN too */
  return 1;
}

/* Objective and AL merit of t from its stored states, controls and residuals. */
void hkd_merit(hkd_mpc* d, hkd_traj* t) {
  double al = 0.0, viol = 0.0;
  for (int k = 0; k < d->N; ++k)
    for (int j = 0; j < NL; ++j)
      if (d->td[NL * k + j]) {
        double h = t->h[NL * k + j];
        al += d->lam[NL * k + j] * h + 0.5 * d->sig[NL * k + j] * h * h;
        if (fabs(h) > viol) viol = fabs(h);
      }
  t->merit = t->cost + al;
  t->max_violation = viol;
}

/* Forward pass: u_k = ubar_k + alpha kff_k + K_k (x_k - xbar_k) around ref (eq. 11 when alpha = 0), rolled out
 * through the hybrid dynamics; fills t's states, pre-reset states, residuals, cost and merit. ref may be t
 * itself only with alpha = 0 and no feedback (a plain rollout of t->U). */
hkd_status hkd_rollout(hkd_mpc* d, hkd_traj* t, const hkd_traj* ref, double alpha, int use_kff) {
  const int N = d->N;
  double dt = d->set.dt, cost = 0.0, dx[NX];
  double* Xo = t->X;
  for (int k = 0; k < N; ++k) {
    const double* x = Xo + NX * k;
    double* u = t->U + NU * k;
    const double* s = d->s + NL * k;
    if (ref != t) {
      const double* Kk = d->K + NUX * k;
      for (int i = 0; i < NX; ++i) dx[i] = x[i] - ref->X[NX * k + i];
      for (int i = 0; i < NU; ++i) u[i] = ref->U[NU * k + i] + (use_kff ? alpha * d->kff[NU * k + i] : 0.0);
      for (int j = 0; j < NX; ++j) {
        double v = dx[j];
        if (v == 0.0) continue;
        const double* col = Kk + NU * j;
        for (int i = 0; i < NU; ++i) u[i] += col[i] * v;
      }
    }
    double* xpre = t->Xpre + NX * k;
    if (d->gen_stage) { /* x+ and the stage cost in one call, specialised to the step's contact mode */
      const int mode = contact_mode(s);
      const double* in[7] = {x, u, d->refs + HKD_NREF * k, d->w, &dt, &d->set.barrier_eps, &d->set.barrier_delta};
      double* out[2] = {xpre, d->l1};
      if (hkd_eval(d, (hkd_function_id)(HKD_FN_STAGE_0000 + mode), in, out)) return HKD_ERR_MODEL_EVAL;
      cost += d->l1[0];
    } else { /* values only: the derivatives are evaluated once per iteration, in the backward sweep */
      const double* in[4] = {x, u, s, &dt};
      double* out[1] = {xpre};
      if (hkd_eval(d, HKD_FN_STEP, in, out)) return HKD_ERR_MODEL_EVAL;
      const double* inl[6] = {x, u, s, d->refs + HKD_NREF * k, d->w, &dt};
      double* outl[6] = {d->l1, NULL, NULL, NULL, NULL, NULL};
      if (hkd_eval(d, HKD_FN_RUNNING_COST, inl, outl)) return HKD_ERR_MODEL_EVAL;
      cost += d->l1[0];
      for (int j = 0; j < NL; ++j) { /* GRF barrier of the stance legs (swing legs have none) */
        if (s[j] == 0.0) continue;
        const double* inb[3] = {u + 3 * j, &d->set.barrier_eps, &d->set.barrier_delta};
        double* outb[3] = {d->l1, NULL, NULL};
        if (hkd_eval(d, HKD_FN_GRF_BARRIER_LEG, inb, outb)) return HKD_ERR_MODEL_EVAL;
        cost += dt * d->l1[0];
      }
    }
    int any_td = 0;
    for (int j = 0; j < NL; ++j) {
      t->h[NL * k + j] = 0.0;
      any_td |= d->td[NL * k + j];
    }
    if (any_td) {
      double h[NL];
      const double* in[2] = {xpre, &d->set.ground};
      double* out[2] = {h, NULL};
      if (hkd_eval(d, HKD_FN_TOUCHDOWN_CONSTRAINT, in, out)) return HKD_ERR_MODEL_EVAL;
      for (int j = 0; j < NL; ++j)
        if (d->td[NL * k + j]) t->h[NL * k + j] = h[j];
    }
    double* xn = Xo + NX * (k + 1);
    if (d->sw[k]) {
      const double* in[3] = {xpre, s, s + NL};
      double* out[2] = {xn, NULL};
      if (hkd_eval(d, HKD_FN_RESET_MAP, in, out)) return HKD_ERR_MODEL_EVAL;
    } else {
      memcpy(xn, xpre, sizeof(double) * NX);
    }
    if (!finite_bounded(xn, NX, d->set.state_bound) || !finite_bounded(u, NU, 1e12)) return HKD_ERR_DIVERGED;
  }
  {
    const double* in[4] = {Xo + NX * N, d->s + NL * N, d->refs + HKD_NREF * N, d->wt};
    double* out[3] = {d->l1, NULL, NULL};
    if (hkd_eval(d, HKD_FN_TERMINAL_COST, in, out)) return HKD_ERR_MODEL_EVAL;
    cost += d->l1[0];
  }
  if (!isfinite(cost)) return HKD_ERR_DIVERGED;
  t->cost = cost;
  hkd_merit(d, t);
  return HKD_SUCCESS;
}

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
long hkd_q_assembly(hkd_mpc* d, int k) {
  const int mode = contact_mode(d->s + NL * k);
  const hkd_pattern *pa = &d->pa[mode], *pb = &d->pb[mode];
  const int nua = d->nua;
  const int* act = d->active + nua * k;
  const double* restrict A = d->A;
  const double* restrict B = d->B;
  const double* restrict vx = d->vx;
  const double* restrict vxx = d->vxx;
  double* restrict M = d->M;
  double* restrict MT = d->MT;
  double* restrict VB = d->VB;
  double* restrict Qxx = d->Qxx;
  double* restrict R = d->R;
  const double dt = d->set.dt;
  long fl = 0;

  /* Qx = lx + A^T vx; M = vxx A over the nonzeros of A (vxx symmetric: column r = row r); MT = M^T, whose
   * column r is row r of M. */
  memcpy(d->Qx, d->lx, sizeof(double) * NX);
  sparse_tmv(pa, A, vx, d->Qx);
  for (int c = 0; c < NX; ++c) {
    double* restrict mc = M + NX * c;
    memset(mc, 0, sizeof(double) * NX);
    for (int e = pa->col_start[c]; e < pa->col_start[c + 1]; ++e) {
      const int r = pa->row[e];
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
    const double* restrict lc = d->lxx + NX * c;
    for (int i = i0; i < NX; ++i) qc[i] = lc[i];
    for (int e = pa->col_start[c]; e < pa->col_start[c + 1]; ++e) {
      const int r = pa->row[e];
      const double a = A[r + NX * c];
      const double* restrict mr = MT + NX * r;
      for (int i = i0; i < NX; ++i) qc[i] += mr[i] * a;
    }
    fl += 2L * (NX - i0) * (pa->col_start[c + 1] - pa->col_start[c]);
  }
  fl += 2L * NX * pa->nnz + 2L * pa->nnz;

  /* Reduced control blocks over the nonzeros of the kept columns of B:
   * row a of R = [lux[a, :] + sum_r B[r, a] M[r, :] | lu[a] + B[:, a]^T vx], VB[:, a] = vxx B[:, a],
   * Quu = luu + dt buu + B^T VB (lower, mirrored). */
  int nnzb = 0;
  for (int a = 0; a < nua; ++a) {
    const int ca = act[a];
    double* restrict ra = R + NRS * a;
    double* restrict vb = VB + NX * a;
    double qu = d->lu[ca];
    if (d->lux_zero)
      memset(ra, 0, sizeof(double) * NX);
    else
      for (int c = 0; c < NX; ++c) ra[c] = d->lux[ca + NU * c];
    memset(vb, 0, sizeof(double) * NX);
    for (int e = pb->col_start[ca]; e < pb->col_start[ca + 1]; ++e) {
      const int r = pb->row[e];
      const double b = B[r + NX * ca];
      const double* restrict mr = MT + NX * r;
      const double* restrict vr = vxx + NX * r;
      qu += b * vx[r];
      for (int c = 0; c < NX; ++c) ra[c] += b * mr[c];
      for (int i = 0; i < NX; ++i) vb[i] += vr[i] * b;
    }
    ra[QU_COL] = qu;
    for (int c = QU_COL + 1; c < NRS; ++c) ra[c] = 0.0;
    d->Qu[a] = qu;
    nnzb += pb->col_start[ca + 1] - pb->col_start[ca];
  }
  for (int a2 = 0; a2 < nua; ++a2) {
    const int c2 = act[a2];
    const double* restrict vb = VB + NX * a2;
    for (int a1 = a2; a1 < nua; ++a1) {
      const int c1 = act[a1];
      double acc = d->luu[c1 + NU * c2] + dt * d->buu[c1 + NU * c2];
      for (int e = pb->col_start[c1]; e < pb->col_start[c1 + 1]; ++e) acc += B[pb->row[e] + NX * c1] * vb[pb->row[e]];
      d->Quu[a1 + nua * a2] = acc;
      d->Quu[a2 + nua * a1] = acc;
    }
  }
  fl += 2L * NX * nnzb * 2 + 2L * nnzb + (long)nua * nnzb;
  return fl;
}

/* Upper triangle of a symmetric 24x24 block from its lower one. */
static void mirror_lower(double* V) {
  for (int c = 0; c < NX; ++c)
    for (int r = c + 1; r < NX; ++r) V[c + NX * r] = V[r + NX * c];
}

/* Q-function of step k from the model's generated q_function of the step's contact mode (derivatives and
 * assembly in one call, straight into the runtime's blocks: Qx, Qxx, R = [Qux | Qu | 0] rows, Quu). */
static hkd_status q_generated(hkd_mpc* d, int k, long* fl) {
  const int mode = contact_mode(d->s + NL * k);
  const double dt = d->set.dt;
  const double* in[9] = {d->nom.X + NX * k, d->nom.U + NU * k, d->refs + HKD_NREF * k, d->w, &dt,
                         &d->set.barrier_eps, &d->set.barrier_delta, d->vx, d->vxx};
  double* out[4] = {d->Qx, d->Qxx, d->R, d->Quu};
  if (hkd_eval(d, (hkd_function_id)(HKD_FN_Q_FUNCTION_0000 + mode), in, out)) return HKD_ERR_MODEL_EVAL;
  for (int a = 0; a < d->nua; ++a) d->Qu[a] = d->R[NRS * a + QU_COL];
  *fl = d->model->q_flops[mode];
  return HKD_SUCCESS;
}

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

/* Factor the Q-function of step k (from hkd_q_assembly or q_generated) and write K_k, kff_k and the value at node
 * k into (Vx, Vxx). Returns -1 when Quu + mu I is not positive definite. Only the lower triangle of Qxx is used, and
 * Vxx is valid on and below the diagonal (mirrored for the hand kernels, which read whole columns). */
static inline int factor_core(hkd_mpc* d, int k, long fl, const int nua) {
  const int* act = d->active + nua * k;
  const double* restrict Qxx = d->Qxx;
  double* restrict R = d->R;

  /* Factor Quu + mu I = L L^T (Levenberg-Marquardt). An indefinite Quu (the exact AL Hessian can make it so)
   * raises mu for this step only and refactors; the Q-function is not reassembled and the sweep goes on. */
  double* restrict L = d->L;
  double mu = d->reg;
  for (;;) {
    memcpy(L, d->Quu, sizeof(double) * nua * nua);
    for (int a = 0; a < nua; ++a) L[a + nua * a] += mu;
    if (!hkd_cholesky(nua, L)) break;
    mu = fmax(mu * d->set.reg_increase, d->set.reg_floor);
    ++d->reg_retries;
    if (mu > d->set.reg_max) return -1;
  }
  if (mu > d->reg_step_max) d->reg_step_max = mu;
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
  double* restrict Vx = d->Vx;
  double* restrict Vxx = d->Vxx;
  memcpy(Vx, d->Qx, sizeof(double) * NX);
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
  if (!d->gen_q) mirror_lower(Vxx); /* the hand kernels read whole columns; q_function only the lower part */
  /* Back substitution L^T X = W gives Quu^-1 [Qux | Qu]; then kff, K and the expected change d1 = k^T Qu,
   * d2 = k^T Quu k (unregularised Quu). */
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
  for (int a = 0; a < nua; ++a) d->kr[a] = -R[NRS * a + QU_COL];
  for (int a1 = 0; a1 < nua; ++a1) {
    d->d1 += d->kr[a1] * d->Qu[a1];
    double q = 0.0;
    for (int a2 = 0; a2 < nua; ++a2) q += d->Quu[a1 + nua * a2] * d->kr[a2];
    d->d2 += d->kr[a1] * q;
  }
  fl += nua * nua * nua / 3 + 2L * nua * nua * (NX + 1) + 2L * nua * NX + 2L * nua * nua;

  /* Scatter the reduced gains into the full control space. The rows of controls inactive at step k are already 0:
   * init clears K, and replan's shift keeps only rows of legs whose status is unchanged (whose inactive rows were 0
   * in the previous plan) and clears the others; tests/test_mpc.py checks it. */
  double* kff = d->kff + NU * k;
  double* K = d->K + NUX * k;
  memset(kff, 0, sizeof(double) * NU);
  for (int a = 0; a < nua; ++a) {
    const double* ra = R + NRS * a;
    kff[act[a]] = d->kr[a];
    for (int c = 0; c < NX; ++c) K[act[a] + NU * c] = -ra[c];
  }
  d->flops += fl;
  return 0;
}

/* The usual case, 12 kept controls, with the size known to the compiler: the triangular loops are unrolled, so
 * their changing trip counts cost no branch mispredictions. */
static int factor_step(hkd_mpc* d, int k, long fl) {
  return d->nua == NUA ? factor_core(d, k, fl, NUA) : factor_core(d, k, fl, d->nua);
}

/* One step of the backward sweep with the hand kernels: given the value (vx, vxx) at x_pre_k (after reset and AL
 * terms) and the step derivatives, assemble, factor, and write the gains and the value at node k. */
int hkd_backward_step(hkd_mpc* d, int k) { return factor_step(d, k, hkd_q_assembly(d, k)); }

/* Evaluate every derivative of step k at the nominal trajectory into the scratch blocks. */
hkd_status hkd_step_derivatives(hkd_mpc* d, int k) {
  const double dt = d->set.dt;
  const double *x = d->nom.X + NX * k, *u = d->nom.U + NU * k, *s = d->s + NL * k;
  {
    const double* in[4] = {x, u, s, &dt};
    double* out[3] = {d->xtmp, d->A, d->B};
    if (hkd_eval(d, HKD_FN_STEP_DERIVATIVES, in, out)) return HKD_ERR_MODEL_EVAL;
  }
  {
    const double* in[6] = {x, u, s, d->refs + HKD_NREF * k, d->w, &dt};
    double* out[6] = {d->l1, d->lx, d->lu, d->lxx, d->luu, d->lux};
    if (hkd_eval(d, HKD_FN_RUNNING_COST, in, out)) return HKD_ERR_MODEL_EVAL;
  }
  /* GRF barrier of each stance leg (scaled by dt, as in the objective): gradient added into lu; the Hessian goes
   * to the leg's 3x3 block of buu (every block rewritten, zero for swing legs), which hkd_q_assembly adds to luu
   * (luu is a sparse target and keeps its own pattern). */
  for (int j = 0; j < NL; ++j) {
    double bl[3], h3[9] = {0.0};
    if (s[j] != 0.0) {
      const double* in[3] = {u + 3 * j, &d->set.barrier_eps, &d->set.barrier_delta};
      double* out[3] = {d->l1 + 1, bl, h3};
      if (hkd_eval(d, HKD_FN_GRF_BARRIER_LEG, in, out)) return HKD_ERR_MODEL_EVAL;
      for (int i = 0; i < 3; ++i) d->lu[3 * j + i] += dt * bl[i];
    }
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) d->buu[(3 * j + r) + NU * (3 * j + c)] = h3[r + 3 * c];
  }
  return HKD_SUCCESS;
}

/* Value (vx, vxx) at x_pre_k from the value (Vx, Vxx) at node k+1: through the reset map (first order,
 * G = P^T G', H = P^T H' P; Sec. V-A) and the touchdown AL terms: gradient (lambda + sigma h) h_x, Hessian
 * sigma h_x^T h_x (Gauss-Newton, positive semidefinite like the rest of the iLQR model) plus, only with
 * settings.exact_touchdown_hessian, sum (lambda + sigma h) h_xx, which can make Quu indefinite. */
static hkd_status value_before_switch(hkd_mpc* d, int k) {
  const double* s = d->s + NL * k;
  const double* xpre = d->nom.Xpre + NX * k;
  if (d->sw[k]) {
    if (d->gen_q) mirror_lower(d->Vxx); /* the products below read whole columns */
    const double* in[3] = {xpre, s, s + NL};
    double* out[2] = {d->xtmp, d->P};
    if (hkd_eval(d, HKD_FN_RESET_MAP, in, out)) return HKD_ERR_MODEL_EVAL;
    /* P is the identity except the rows of the switching legs: multiply by its nonzeros only.
     * vx = P^T Vx, M = Vxx P, vxx = P^T Vxx P = M^T P (Vxx symmetric). */
    const double* restrict P = d->P;
    const double* restrict V = d->Vxx;
    double* restrict M = d->M;
    double* restrict MT = d->MT;
    long nnz = 0;
    for (int c = 0; c < NX; ++c) {
      double acc = 0.0;
      double* restrict mc = M + NX * c;
      memset(mc, 0, sizeof(double) * NX);
      for (int r = 0; r < NX; ++r) {
        const double pv = P[r + NX * c];
        if (pv == 0.0) continue;
        ++nnz;
        acc += pv * d->Vx[r];
        const double* restrict vr = V + NX * r;
        for (int i = 0; i < NX; ++i) mc[i] += vr[i] * pv;
      }
      d->vx[c] = acc;
    }
    for (int c = 0; c < NX; ++c)
      for (int r = 0; r < NX; ++r) MT[c + NX * r] = M[r + NX * c];
    for (int c = 0; c < NX; ++c) {
      double* restrict vc = d->vxx + NX * c;
      memset(vc, 0, sizeof(double) * NX);
      for (int r = 0; r < NX; ++r) {
        const double pv = P[r + NX * c];
        if (pv == 0.0) continue;
        const double* restrict mr = MT + NX * r;
        for (int i = 0; i < NX; ++i) vc[i] += mr[i] * pv;
      }
    }
    d->flops += 4L * NX * nnz + 2L * nnz;
  } else {
    double* t = d->vx; /* no reset: the value passes unchanged, so swap the buffers instead of copying */
    d->vx = d->Vx;
    d->Vx = t;
    t = d->vxx;
    d->vxx = d->Vxx;
    d->Vxx = t;
  }
  double wgt[NL];
  int any = 0;
  for (int j = 0; j < NL; ++j) {
    wgt[j] = 0.0;
    if (d->td[NL * k + j]) {
      wgt[j] = d->lam[NL * k + j] + d->sig[NL * k + j] * d->nom.h[NL * k + j];
      any = 1;
    }
  }
  if (any) {
    double h[NL];
    const double* in[2] = {xpre, &d->set.ground};
    double* out[2] = {h, d->hx};
    if (hkd_eval(d, HKD_FN_TOUCHDOWN_CONSTRAINT, in, out)) return HKD_ERR_MODEL_EVAL;
    if (d->set.exact_touchdown_hessian) {
      const double* inh[2] = {xpre, wgt};
      double* outh[1] = {d->hxx};
      if (hkd_eval(d, HKD_FN_TOUCHDOWN_HESSIAN, inh, outh)) return HKD_ERR_MODEL_EVAL;
      for (int i = 0; i < NXX; ++i) d->vxx[i] += d->hxx[i];
    }
    for (int j = 0; j < NL; ++j) {
      if (!d->td[NL * k + j]) continue;
      const double sg = d->sig[NL * k + j];
      for (int c = 0; c < NX; ++c) {
        const double hc = d->hx[j + NL * c];
        d->vx[c] += wgt[j] * hc;
        for (int r = 0; r < NX; ++r) d->vxx[r + NX * c] += sg * d->hx[j + NL * r] * hc;
      }
    }
  }
  return HKD_SUCCESS;
}

/* Backward sweep (Sec. V-A) around the nominal, from the terminal cost to node 0. */
hkd_status backward_sweep(hkd_mpc* d, double* t_deriv) {
  const int N = d->N;
  double td = 0.0;
  d->d1 = d->d2 = 0.0;
  d->flops = 0;
  d->reg_step_max = 0.0;
  { /* terminal value (Vxx is a scratch block: clear it for the sparse lxx) */
    memset(d->Vxx, 0, sizeof(double) * NXX);
    const double* in[4] = {d->nom.X + NX * N, d->s + NL * N, d->refs + HKD_NREF * N, d->wt};
    double* out[3] = {d->l1, d->Vx, d->Vxx};
    if (hkd_eval(d, HKD_FN_TERMINAL_COST, in, out)) return HKD_ERR_MODEL_EVAL;
  }
  for (int k = N - 1; k >= 0; --k) {
    double t0 = now_s();
    long fl = 0;
    hkd_status st = d->gen_q ? HKD_SUCCESS : hkd_step_derivatives(d, k);
    if (st == HKD_SUCCESS) st = value_before_switch(d, k);
    if (st == HKD_SUCCESS && d->gen_q) st = q_generated(d, k, &fl); /* timed with the derivatives */
    td += now_s() - t0;
    if (st != HKD_SUCCESS) {
      *t_deriv += td;
      return st;
    }
    if (!d->gen_q) fl = hkd_q_assembly(d, k);
    if (factor_step(d, k, fl)) {
      *t_deriv += td;
      return HKD_ERR_REGULARIZATION;
    }
  }
  *t_deriv += td;
  if (!finite_bounded(d->Vx, NX, 1e300) || !(d->d1 == d->d1)) return HKD_ERR_DIVERGED;
  memcpy(d->Vx0, d->Vx, sizeof(double) * NX);
  return HKD_SUCCESS;
}

/* Backtracking line search on the AL merit with the expected-decrease (Armijo) test. On acceptance the candidate
 * becomes the nominal. */
hkd_status hkd_line_search(hkd_mpc* d, int* accepted, double* t_forward) {
  double t0 = now_s();
  *accepted = 0;
  memcpy(d->cand.X, d->nom.X, sizeof(double) * NX); /* same initial state */
  for (double alpha = 1.0; alpha >= d->set.ls_min_step; alpha *= d->set.ls_shrink) {
    hkd_status st = hkd_rollout(d, &d->cand, &d->nom, alpha, 1);
    if (st == HKD_ERR_MODEL_EVAL) return st;
    if (st != HKD_SUCCESS) continue; /* diverged at this step length: shorten */
    const double expected = alpha * d->d1 + 0.5 * alpha * alpha * d->d2;
    const double change = d->cand.merit - d->nom.merit;
    if (change <= d->set.ls_armijo * expected || (expected > -1e-12 && change <= 1e-12)) {
      hkd_traj tmp = d->nom;
      d->nom = d->cand;
      d->cand = tmp;
      *accepted = 1;
      break;
    }
  }
  *t_forward += now_s() - t0;
  return HKD_SUCCESS;
}

/* Multiplier and penalty update for every touchdown: lambda += sigma h; sigma *= growth while |h| is large. */
void hkd_al_update(hkd_mpc* d) {
  for (int i = 0; i < d->N * NL; ++i) {
    if (!d->td[i]) continue;
    const double h = d->nom.h[i];
    d->lam[i] += d->sig[i] * h;
    if (fabs(h) > d->set.penalty_threshold) d->sig[i] = fmin(d->sig[i] * d->set.sigma_growth, d->set.sigma_max);
  }
  hkd_merit(d, &d->nom);
}
