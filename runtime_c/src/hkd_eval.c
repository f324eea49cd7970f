/* hkd_eval.c: the generated model seen from the solver: checks of the model table, calls of its functions (sparse
 * outputs scattered into dense blocks) and the sparsity of A and B per contact mode. */
#include <limits.h>
#include <string.h>

#include "hkd_internal.h"

/* The per-mode functions (q_function_<mode>, stage_<mode>) are optional: without them the general ones serve. */
static int in_mode_range(int f, int first) { return f >= first && f < first + HKD_NMODE; }

int hkd_model_has_all_modes(const hkd_model* m, int first) {
  for (int i = 0; i < HKD_NMODE; ++i)
    if (!m->fn[first + i].eval) return 0;
  return 1;
}

int hkd_model_patterns(const hkd_model* m, hkd_mpc* mpc) {
  int most = 0;
  /* the layout takes max_sz_* + 1 entries of each work array */
  if (m->max_sz_arg < 0 || m->max_sz_res < 0 || m->max_sz_iw < 0 || m->max_sz_w < 0 || m->max_sz_arg == INT_MAX ||
      m->max_sz_res == INT_MAX || m->max_sz_iw == INT_MAX || m->max_sz_w == INT_MAX)
    return -1;
  for (int f = 0; f < HKD_FN_COUNT; ++f) {
    const hkd_function* fn = &m->fn[f];
    if (!fn->eval && (in_mode_range(f, HKD_FN_Q_FUNCTION_0000) || in_mode_range(f, HKD_FN_STAGE_0000))) continue;
    if (!fn->eval || fn->n_out < 0 || fn->n_out > MAXOUT || fn->n_in < 0 || fn->n_in > m->max_sz_arg ||
        fn->n_out > m->max_sz_res)
      return -1;
    int total = 0;
    for (int i = 0; i < MAXOUT; ++i) {
      const int* sp = (fn->sparsity_out && i < fn->n_out) ? fn->sparsity_out(i) : NULL;
      if (sp && sp[2] == 1) sp = NULL; /* CasADi's marker of a dense pattern */
      if (sp) {
        const int nrow = sp[0], ncol = sp[1];
        if (nrow < 1 || ncol < 1 || (long long)nrow * ncol > NXX) return -1;
        const int* colind = sp + 2;
        const int* row = sp + 3 + ncol;
        if (colind[0] != 0 || colind[ncol] > nrow * ncol) return -1;
        for (int c = 0; c < ncol; ++c)
          if (colind[c + 1] < colind[c]) return -1;
        for (int k = 0; k < colind[ncol]; ++k)
          if (row[k] < 0 || row[k] >= nrow) return -1;
      }
      if (mpc) {
        mpc->sparsity[f][i] = sp;
        mpc->nonzeros_offset[f][i] = total;
      }
      if (sp) total += sp[2 + sp[1]];
    }
    if (total > most) most = total;
  }
  return most;
}

int hkd_eval(hkd_mpc* mpc, hkd_function_id id, const double* const* in, double* const* out) {
  const hkd_function* f = &mpc->model->fn[id];
  const int* const* sp = mpc->sparsity[id];
  for (int i = 0; i < f->n_in; ++i) mpc->casadi_arg[i] = in[i];
  for (int i = 0; i < f->n_out; ++i)
    mpc->casadi_res[i] = (sp[i] && out[i]) ? mpc->nonzeros + mpc->nonzeros_offset[id][i] : out[i];
  const int st = f->eval(mpc->casadi_arg, mpc->casadi_res, mpc->casadi_iwork, mpc->casadi_work, 0);
  if (st) return st;
  for (int i = 0; i < f->n_out; ++i) { /* scatter: nonzeros into the dense column-major target */
    if (!sp[i] || !out[i]) continue;
    const int nrow = sp[i][0], ncol = sp[i][1];
    const int* colind = sp[i] + 2;
    const int* row = colind + ncol + 1;
    const double* nz = mpc->nonzeros + mpc->nonzeros_offset[id][i];
    double* o = out[i];
    for (int c = 0; c < ncol; ++c)
      for (int e = colind[c]; e < colind[c + 1]; ++e) o[row[e] + nrow * c] = nz[e];
  }
  return 0;
}

/* Nonzeros of A and B in each of the 16 contact modes (a stance leg's foot position enters the moment, a swing
 * leg's does not), from random points: an entry that is not identically zero in a mode is numerically zero at a
 * random point with probability 0, and three points are probed per mode. */
hkd_status hkd_probe_patterns(hkd_mpc* mpc) {
  double x[NX], u[NU], s[NL], dt = mpc->settings.dt;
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
      double* out[3] = {mpc->xtmp, mpc->A, mpc->B};
      if (hkd_eval(mpc, HKD_FN_STEP_DERIVATIVES, in, out)) return HKD_ERR_MODEL_EVAL;
      for (int i = 0; i < NXX; ++i) {
        if (mpc->A[i] != 0.0) ma[i] = 1;
        if (mpc->B[i] != 0.0) mb[i] = 1;
      }
    }
    if (!mpc->settings.variant.sparse_kernels) { /* dense variant, for the benchmark comparison */
      memset(ma, 1, sizeof ma);
      memset(mb, 1, sizeof mb);
    }
    hkd_pattern* p[2] = {&mpc->pattern_A[m], &mpc->pattern_B[m]};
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
