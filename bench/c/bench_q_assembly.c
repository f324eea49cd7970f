/* bench_q_assembly: the per-step Q-function four ways on one point (trot mode, FR + RL in stance):
 *   hand       hkd_step_derivatives + hkd_q_assembly (hand-written sparse kernels over runtime patterns)
 *   gen_rt     one CasADi-generated function with the contact status as a runtime input
 *   gen_mode   the same, specialised to the trot mode (straight-line code)
 *   model      the model's q_function_1001: CasADi derivatives + the Mako kernel over the mode's fixed patterns
 * Each is timed back to back and "in a sweep", i.e. with another function (a rollout step) called before each call,
 * as the factorisation is between two Q-functions in a backward sweep: code that does not fit the instruction cache
 * then runs cold. Every call is timed on its own, so each figure includes two clock reads (some 40 ns). Prints
 * "<key> <value>" lines: microseconds per call (best of 7 interleaved batches) and the largest relative difference
 * of each Q from the hand one. Built and run by codegen/q_study.py (it generates Q_RT, Q_MODE). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hkd_internal.h" /* the runtime's internals: built with -Iruntime_c/src */

#if !defined(HKD_MODEL_FN) || !defined(Q_RT) || !defined(Q_MODE)
#error "define HKD_MODEL_FN, Q_RT and Q_MODE (see codegen/q_study.py)"
#endif
#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)
const hkd_model* HKD_MODEL_FN(void);
int Q_RT(const double** arg, double** res, int* iw, double* w, int mem);
int Q_MODE(const double** arg, double** res, int* iw, double* w, int mem);
const int* CAT(Q_RT, _sparsity_out)(int i);
const int* CAT(Q_MODE, _sparsity_out)(int i);
typedef int (*q_fn)(const double**, double**, int*, double*, int);
typedef const int* (*sp_fn)(int);

enum { NTRIL = NX * (NX + 1) / 2, NOUT = 5 };
static const double stance[NL] = {1, 0, 0, 1};

static double rnd(unsigned* seed) {
  *seed = *seed * 1103515245u + 12345u;
  return (double)((*seed >> 8) & 0xffff) / 65536.0 - 0.5;
}

/* Dense column-major copy of a generated output from its nonzeros. */
static void densify(sp_fn sp, int i, const double* nz, double* out) {
  const int* p = sp(i);
  const int nrow = p[0], ncol = p[1];
  for (int e = 0; e < nrow * ncol; ++e) out[e] = 0.0;
  if (p[2] == 1) {
    for (int e = 0; e < nrow * ncol; ++e) out[e] = nz[e];
    return;
  }
  const int* colind = p + 2;
  const int* row = colind + ncol + 1;
  for (int c = 0; c < ncol; ++c)
    for (int e = colind[c]; e < colind[c + 1]; ++e) out[row[e] + nrow * c] = nz[e];
}

static double rel(double a, double b) { return fabs(a - b) / fmax(1.0, fabs(b)); }

/* Largest relative difference of the generated blocks from the hand ones, over what the runtime computes:
 * Qx, Qxx on and below the diagonal, and the kept controls' rows of Qu, Quu, Qux. */
static double compare(const hkd_mpc* mpc, double (*dense)[NXX]) {
  const int* act = mpc->active;
  double worst = 0.0;
  for (int i = 0; i < NX; ++i) worst = fmax(worst, rel(dense[0][i], mpc->Qx[i]));

  for (int c = 0; c < NX; ++c)
    for (int i = c; i < NX; ++i) worst = fmax(worst, rel(dense[2][i + NX * c], mpc->Qxx[i + NX * c]));
  for (int a = 0; a < mpc->n_active; ++a) {
    worst = fmax(worst, rel(dense[1][act[a]], mpc->R[NRS * a + QU_COL]));
    for (int c = 0; c < NX; ++c) worst = fmax(worst, rel(dense[4][act[a] + NU * c], mpc->R[NRS * a + c]));
    for (int a2 = 0; a2 < mpc->n_active; ++a2) { /* generated Quu is the lower triangle: row >= column */
      const int hi = act[a] > act[a2] ? act[a] : act[a2], lo = act[a] + act[a2] - hi;
      worst = fmax(worst, rel(dense[3][hi + NU * lo], mpc->Quu[a + mpc->n_active * a2]));
    }
  }
  return worst;
}

/* The same comparison for a Q-function in the runtime's layout (the model's q_function_<mode>). */
static double compare_runtime_layout(const hkd_mpc* mpc, const double* Qx, const double* Qxx, const double* R,
                                     const double* Quu) {
  double worst = 0.0;
  for (int i = 0; i < NX; ++i) worst = fmax(worst, rel(Qx[i], mpc->Qx[i]));
  for (int c = 0; c < NX; ++c)
    for (int i = c; i < NX; ++i) worst = fmax(worst, rel(Qxx[i + NX * c], mpc->Qxx[i + NX * c]));
  for (int a = 0; a < mpc->n_active; ++a) {
    for (int c = 0; c <= NX; ++c) worst = fmax(worst, rel(R[c + HKD_QROW * a], mpc->R[NRS * a + c]));
    for (int a2 = 0; a2 < mpc->n_active; ++a2)
      worst = fmax(worst, rel(Quu[a + NUA * a2], mpc->Quu[a + mpc->n_active * a2]));
  }
  return worst;
}

int main(int argc, char** argv) {
  const long reps = argc > 1 ? atol(argv[1]) : 20000;
  const hkd_model* m = HKD_MODEL_FN();
  hkd_settings settings;
  hkd_settings_default(&settings);
  hkd_mpc* mpc = NULL;
  if (hkd_mpc_new(m, &settings, &mpc) != HKD_SUCCESS) return 2;

  /* one plausible point: standing height, stance feet under the hips, swing legs at the default pose */
  unsigned seed = 7u;
  double* x = mpc->nominal.X;
  double* u = mpc->nominal.U;
  for (int i = 0; i < NX; ++i) x[i] = 0.1 * rnd(&seed);
  x[HKD_X_POSITION + 2] = m->standing_height;
  for (int j = 0; j < NL; ++j)
    for (int i = 0; i < 3; ++i) {
      x[HKD_X_FEET + 3 * j + i] =
          stance[j] ? m->hip_positions[3 * j + i] + 0.02 * rnd(&seed) : m->q_default[3 * j + i];
      u[HKD_U_GRF + 3 * j + i] = stance[j] ? (i == 2 ? 0.5 * m->mass * 9.81 : 2.0 * rnd(&seed)) : 0.0;
      u[HKD_U_JOINT_VELOCITY + 3 * j + i] = stance[j] ? 0.0 : rnd(&seed);
    }
  for (int j = 0; j < NL; ++j) {
    mpc->s[j] = stance[j];
    if (stance[j]) x[HKD_X_FEET + 3 * j + 2] = 0.02;
    for (int i = 0; i < 3; ++i)
      mpc->active[3 * j + i] = (stance[j] ? HKD_U_GRF + 3 * j : HKD_U_JOINT_VELOCITY + 3 * j) + i;
  }
  for (int i = 0; i < HKD_NREF; ++i) mpc->refs[i] = 0.1 * rnd(&seed);
  for (int i = 0; i < HKD_NW; ++i) mpc->weights[i] = 1.0 + rnd(&seed);
  static double vtril[NTRIL];
  for (int i = 0; i < NX; ++i) mpc->vx[i] = rnd(&seed);
  for (int c = 0, t = 0; c < NX; ++c)
    for (int r = c; r < NX; ++r, ++t) {
      const double v = (r == c ? 10.0 : 0.0) + rnd(&seed);
      mpc->vxx[r + NX * c] = mpc->vxx[c + NX * r] = v;
      vtril[t] = v;
    }

  /* generated paths: same inputs (the specialised one has no s) */
  static double nz[NOUT][NXX], dense[NOUT][NXX], work[1 << 16];
  static int iw[1 << 10];
  const double dt = settings.dt, eps = settings.barrier_eps, delta = settings.barrier_delta;
  const double* args_rt[10] = {x, u, mpc->s, mpc->refs, mpc->weights, &dt, &eps, &delta, mpc->vx, vtril};
  const double* args_mode[9] = {x, u, mpc->refs, mpc->weights, &dt, &eps, &delta, mpc->vx, vtril};
  double* res[NOUT];
  for (int i = 0; i < NOUT; ++i) res[i] = nz[i];
  const q_fn fns[2] = {Q_RT, Q_MODE};
  const sp_fn sps[2] = {CAT(Q_RT, _sparsity_out), CAT(Q_MODE, _sparsity_out)};
  const double** args[2] = {args_rt, args_mode};
  const char* names[2] = {"rt", "mode"};

  /* the model's q_function of the trot mode, in the runtime's layout (R rows [Qux | Qu | 0], lower vxx read) */
  const hkd_function* qm = &m->fn[HKD_FN_Q_FUNCTION_0000 + 9]; /* mode 9 = FR (bit 0) + RL (bit 3) */
  static double mQx[NX], mQxx[NXX], mR[HKD_QROW * NUA], mQuu[NUA * NUA];
  double* mres[4] = {mQx, mQxx, mR, mQuu};
  const double* margs[9] = {x, u, mpc->refs, mpc->weights, &dt, &eps, &delta, mpc->vx, mpc->vxx};
  /* "another function": one rollout step of the other trot mode */
  const hkd_function* other = &m->fn[HKD_FN_STAGE_0000 + 6];
  static double xo[NX], lo[1];
  double* ores[2] = {xo, lo};

  /* batches interleaved, so that a slow spell of the machine hits all alike; best batch each.
   * index: 0 gen_rt, 1 gen_mode, 2 hand, 3 model; + 4: the same with the other function in between */
  double best[8];
  for (int i = 0; i < 8; ++i) best[i] = 1e9;
  for (int b = 0; b < 7; ++b) {
    for (int sweep = 0; sweep < 2; ++sweep) {
      double t = 0.0;
      for (long r = 0; r < reps; ++r) {
        if (sweep && other->eval(args_mode, ores, iw, work, 0)) return 4;
        const double t0 = hkd_now_s();
        if (hkd_step_derivatives(mpc, 0) != HKD_SUCCESS) return 3;
        hkd_q_assembly(mpc, 0);
        t += hkd_now_s() - t0;
      }
      best[2 + 4 * sweep] = fmin(best[2 + 4 * sweep], t / (double)reps);
      for (int f = 0; f < 3; ++f) {
        t = 0.0;
        for (long r = 0; r < reps; ++r) {
          if (sweep && other->eval(args_mode, ores, iw, work, 0)) return 4;
          const double t0 = hkd_now_s();
          const int st = f < 2 ? fns[f](args[f], res, iw, work, 0) : qm->eval(margs, mres, iw, work, 0);
          t += hkd_now_s() - t0;
          if (st) return 4;
        }
        const int slot = (f < 2 ? f : 3) + 4 * sweep;
        best[slot] = fmin(best[slot], t / (double)reps);
      }
    }
  }
  for (int f = 0; f < 2; ++f) {
    if (fns[f](args[f], res, iw, work, 0)) return 4;
    for (int i = 0; i < NOUT; ++i) densify(sps[f], i, nz[i], dense[i]);
    printf("gen_%s_us %.4f\ngen_%s_sweep_us %.4f\ndiff_%s %.3e\n", names[f], best[f] * 1e6, names[f],
           best[f + 4] * 1e6, names[f], compare(mpc, dense));
  }
  printf("hand_us %.4f\nhand_sweep_us %.4f\n", best[2] * 1e6, best[6] * 1e6);
  if (qm->eval(margs, mres, iw, work, 0)) return 4;
  printf("model_us %.4f\nmodel_sweep_us %.4f\ndiff_model %.3e\n", best[3] * 1e6, best[7] * 1e6,
         compare_runtime_layout(mpc, mQx, mQxx, mR, mQuu));
  /* the runtime's pieces on their own (derivatives already in place): assembly, and the whole backward step;
   * the value buffers are restored before every step so each call sees the same input */
  double best_qa = 1e9, best_step = 1e9;
  static double vx0[NX], vxx0[NXX];
  for (int i = 0; i < NX; ++i) vx0[i] = mpc->vx[i];
  for (int i = 0; i < NXX; ++i) vxx0[i] = mpc->vxx[i];
  for (int b = 0; b < 7; ++b) {
    double t0 = hkd_now_s();
    for (long r = 0; r < reps; ++r) hkd_q_assembly(mpc, 0);
    best_qa = fmin(best_qa, (hkd_now_s() - t0) / (double)reps);
    t0 = hkd_now_s();
    for (long r = 0; r < reps; ++r) {
      memcpy(mpc->vx, vx0, sizeof vx0);
      memcpy(mpc->vxx, vxx0, sizeof vxx0);
      if (hkd_backward_step(mpc, 0)) return 5;
    }
    best_step = fmin(best_step, (hkd_now_s() - t0) / (double)reps);
  }
  printf("assembly_us %.4f\nbackward_step_us %.4f\n", best_qa * 1e6, best_step * 1e6);
  hkd_mpc_free(mpc);
  return 0;
}
