/* hkd_controller.c: the controller's configuration, memory and motion (the gait schedule of sim/gaits.py). */
#include <stdint.h>
#include <string.h>

#include "hkd_controller_internal.h"

enum { ALIGN = 64 };

static size_t round_up(size_t n) { return (n + ALIGN - 1) / ALIGN * ALIGN; }

void hkd_controller_config_default(const hkd_model* model, hkd_controller_config* config) {
  if (!config) return;
  memset(config, 0, sizeof *config);
  config->swing_height = HKD_DEFAULT_SWING_HEIGHT;
  for (int i = 0; i < 3; ++i) {
    config->kp_joint[i] = HKD_DEFAULT_KP_JOINT;
    config->kd_joint[i] = HKD_DEFAULT_KD_JOINT;
    config->kd_stance_joint[i] = HKD_DEFAULT_KD_STANCE_JOINT;
    config->kp_landing[i] = HKD_DEFAULT_KP_LANDING;
    config->kd_landing[i] = HKD_DEFAULT_KD_LANDING;
  }
  if (model) {
    memcpy(config->ik_lower, model->q_lower, sizeof config->ik_lower);
    memcpy(config->ik_upper, model->q_upper, sizeof config->ik_upper);
  }
  config->use_ddp_gain = HKD_DEFAULT_USE_DDP_GAIN;
  config->ground = HKD_DEFAULT_CONTROLLER_GROUND;
  config->N = HKD_DEFAULT_N;
  config->dt = HKD_DEFAULT_DT;
  config->max_lead = HKD_DEFAULT_MAX_LEAD;
  config->raibert_feedback = HKD_DEFAULT_RAIBERT_FEEDBACK;
  config->leg_dt = HKD_DEFAULT_LEG_DT;
  config->whole_body_com = HKD_DEFAULT_WHOLE_BODY_COM;
}

static int nonnegative_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!(isfinite(v[i]) && v[i] >= 0.0)) return 0;
  return 1;
}

static int config_valid(const hkd_controller_config* c) {
  if (!nonnegative_finite(&c->swing_height, 1) || !nonnegative_finite(c->kp_joint, 3) ||
      !nonnegative_finite(c->kd_joint, 3) || !nonnegative_finite(c->kd_stance_joint, 3) ||
      !nonnegative_finite(c->kp_landing, 3) || !nonnegative_finite(c->kd_landing, 3) || !isfinite(c->ground))
    return 0;
  if (c->use_ddp_gain != 0 && c->use_ddp_gain != 1) return 0;
  if (c->raibert_feedback != 0 && c->raibert_feedback != 1) return 0;
  if (c->whole_body_com != 0 && c->whole_body_com != 1) return 0;
  if (c->estimate_state < HKD_ESTIMATE_OFF || c->estimate_state > HKD_ESTIMATE_KF_ENCODERS) return 0;
  if (c->N < 1 || c->N > HKD_MAX_HORIZON || !(isfinite(c->dt) && c->dt > 0.0 && c->dt <= HKD_MAX_DT)) return 0;
  if (!nonnegative_finite(&c->max_lead, 1) || !nonnegative_finite(c->w, HKD_NW) ||
      !nonnegative_finite(c->w_terminal, HKD_NWT))
    return 0;
  if (!(isfinite(c->leg_dt) && c->leg_dt > 0.0 && c->leg_dt <= c->dt)) return 0;
  const double ratio = c->dt / c->leg_dt; /* a replan every whole number of leg ticks */
  if (fabs(ratio - nearbyint(ratio)) > 1e-9 * ratio) return 0;
  for (int i = 0; i < 12; ++i)
    if (!(isfinite(c->ik_lower[i]) && isfinite(c->ik_upper[i]) && c->ik_lower[i] <= c->ik_upper[i])) return 0;
  return 1;
}

static int segment_valid(const hkd_segment* s) {
  const double values[] = {s->duration, s->height_offset, s->vx, s->vy, s->yaw_rate, s->apex, s->distance,
                           s->touchdown_offset, s->landing_acceleration};
  if (!hkd_all_finite(values, (int)(sizeof values / sizeof values[0])) || !(s->duration > 0.0)) return 0;
  if (s->landing_acceleration < 0.0) return 0;
  switch (s->kind) {
    case HKD_SEGMENT_PERIODIC:
      return isfinite(s->period) && s->period > 0.0 && isfinite(s->duty) && hkd_all_finite(s->offsets, 4);
    case HKD_SEGMENT_FIXED:
      return hkd_all_flags(s->contact, 4);
    case HKD_SEGMENT_FLIGHT:
      return 1;
    default:
      return 0;
  }
}

/* The block: the struct, then segments, starts, phase_starts, the reference's arrays and the CasADi work arrays,
 * each 64-byte aligned. */
typedef struct layout {
  size_t segments, starts, phase_starts, q_stance, dz, vz, vx, body, q_work, q_before, J_work, jumping, node_segment;
  size_t step_contacts, step_refs;
  size_t arg[2], res[2], iwork[2], work[2], total;
} layout;

static layout plan_layout(const hkd_model* m, int n, int N) {
  layout l;
  const size_t nodes = (size_t)N + 1, d = sizeof(double);
  l.segments = round_up(sizeof(hkd_controller));
  l.starts = l.segments + round_up(sizeof(hkd_segment) * (size_t)n);
  l.phase_starts = l.starts + round_up(d * (size_t)n);
  l.q_stance = l.phase_starts + round_up(d * (size_t)n);
  l.dz = l.q_stance + round_up(d * 12 * nodes);
  l.vz = l.dz + round_up(d * nodes);
  l.vx = l.vz + round_up(d * nodes);
  l.body = l.vx + round_up(d * nodes);
  l.q_work = l.body + round_up(d * HKD_NB * nodes);
  l.q_before = l.q_work + round_up(d * 12 * nodes);
  l.J_work = l.q_before + round_up(d * 12 * nodes);
  l.jumping = l.J_work + round_up(d * 36 * nodes);
  l.node_segment = l.jumping + round_up(sizeof(int) * nodes);
  l.step_contacts = l.node_segment + round_up(sizeof(int) * nodes);
  l.step_refs = l.step_contacts + round_up(sizeof(int) * HKD_NLEG * nodes);
  size_t at = l.step_refs + round_up(d * HKD_NREF * nodes);
  for (int side = 0; side < 2; ++side) { /* the leg side's work set, then the planning side's */
    l.arg[side] = at;
    l.res[side] = l.arg[side] + round_up(sizeof(double*) * (size_t)(m->max_sz_arg + 1));
    l.iwork[side] = l.res[side] + round_up(sizeof(double*) * (size_t)(m->max_sz_res + 1));
    l.work[side] = l.iwork[side] + round_up(sizeof(int) * (size_t)(m->max_sz_iw + 1));
    at = l.work[side] + round_up(d * (size_t)(m->max_sz_w + 1));
  }
  l.total = at + ALIGN; /* + alignment slack */
  return l;
}

static int model_usable(const hkd_model* m) {
  return m->max_sz_arg >= 2 && m->max_sz_res >= 2 && m->max_sz_iw >= 0 && m->max_sz_w >= 0 &&
         m->max_sz_arg < (1 << 20) && m->max_sz_res < (1 << 20) && m->max_sz_iw < (1 << 24) &&
         m->max_sz_w < (1 << 24) && m->fn[HKD_FN_LEG_KINEMATICS].eval && m->fn[HKD_FN_FOOT_POSITIONS].eval &&
         m->fn[HKD_FN_FOOT_KINEMATICS].eval && m->fn[HKD_FN_COM_OFFSET].eval;
}

size_t hkd_controller_memory_size(const hkd_model* model, const hkd_controller_config* config, int n_segments) {
  if (!model || !config || !config_valid(config) || !model_usable(model) || n_segments < 1 ||
      n_segments > HKD_MAX_SEGMENTS)
    return 0;
  return plan_layout(model, n_segments, config->N).total;
}

int hkd_controller_eval(const hkd_controller* c, const hkd_casadi_work* w, hkd_function_id id, const double* const* in,
                        double* const* out) {
  const hkd_function* f = &c->model->fn[id];
  for (int i = 0; i < f->n_in; ++i) w->arg[i] = in[i];
  for (int i = 0; i < f->n_out; ++i) w->res[i] = out[i];
  return f->eval(w->arg, w->res, w->iwork, w->work, 0);
}

/* Same periodic gait as the segment before: its phase continues (sim/gaits.py, Motion). */
static int same_periodic_gait(const hkd_segment* a, const hkd_segment* b) {
  if (a->kind != HKD_SEGMENT_PERIODIC || b->kind != HKD_SEGMENT_PERIODIC) return 0;
  if (a->period != b->period || a->duty != b->duty) return 0;
  for (int j = 0; j < 4; ++j)
    if (a->offsets[j] != b->offsets[j]) return 0;
  return 1;
}

static hkd_status nominal_footholds(hkd_controller* c) {
  const double base[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const double* in[2] = {base, c->model->q_default};
  double* out[1] = {c->nominal};
  if (hkd_controller_eval(c, &c->plan_work, HKD_FN_FOOT_POSITIONS, in, out) != 0) return HKD_ERR_MODEL_EVAL;
  for (int a = 0; a < 2; ++a) { /* centre the pattern under the CoM: equal eq. (4) GRFs then give no moment */
    double mean = 0.0;
    for (int j = 0; j < HKD_NLEG; ++j) mean += c->nominal[3 * j + a];
    mean /= HKD_NLEG;
    for (int j = 0; j < HKD_NLEG; ++j) c->nominal[3 * j + a] -= mean;
  }
  return HKD_SUCCESS;
}

hkd_status hkd_controller_create(const hkd_model* model, const hkd_controller_config* config,
                                 const hkd_segment* segments, int n_segments, void* buffer, size_t size,
                                 hkd_controller** out) {
  if (!model || !config || !segments || !buffer || !out) return HKD_ERR_NULL_ARGUMENT;
  if (!model_usable(model)) return HKD_ERR_INVALID_MODEL;
  if (!config_valid(config)) return HKD_ERR_INVALID_SETTINGS;
  if (n_segments < 1 || n_segments > HKD_MAX_SEGMENTS) return HKD_ERR_BAD_MOTION;
  for (int i = 0; i < n_segments; ++i)
    if (!segment_valid(&segments[i])) return HKD_ERR_BAD_MOTION;
  const layout l = plan_layout(model, n_segments, config->N);
  if (size < l.total) return HKD_ERR_BUFFER_TOO_SMALL;
  char* base = (char*)(((uintptr_t)buffer + ALIGN - 1) / ALIGN * ALIGN);
  memset(base, 0, l.total - ALIGN);
  hkd_controller* c = (hkd_controller*)base;
  c->model = model;
  c->config = *config;
  c->n_segments = n_segments;
  c->segments = (hkd_segment*)(base + l.segments);
  c->starts = (double*)(base + l.starts);
  c->phase_starts = (double*)(base + l.phase_starts);
  c->q_stance = (double*)(base + l.q_stance);
  c->dz = (double*)(base + l.dz);
  c->vz = (double*)(base + l.vz);
  c->vx = (double*)(base + l.vx);
  c->body = (double*)(base + l.body);
  c->q_work = (double*)(base + l.q_work);
  c->q_before = (double*)(base + l.q_before);
  c->J_work = (double*)(base + l.J_work);
  c->jumping = (int*)(base + l.jumping);
  c->node_segment = (int*)(base + l.node_segment);
  c->step_contacts = (int*)(base + l.step_contacts);
  c->step_refs = (double*)(base + l.step_refs);
  hkd_casadi_work* sets[2] = {&c->leg_work, &c->plan_work};
  for (int side = 0; side < 2; ++side) {
    sets[side]->arg = (const double**)(base + l.arg[side]);
    sets[side]->res = (double**)(base + l.res[side]);
    sets[side]->iwork = (int*)(base + l.iwork[side]);
    sets[side]->work = (double*)(base + l.work[side]);
  }
  memcpy(c->segments, segments, sizeof(hkd_segment) * (size_t)n_segments);
  double t = 0.0;
  for (int i = 0; i < n_segments; ++i) {
    c->starts[i] = t;
    c->phase_starts[i] = (i > 0 && same_periodic_gait(&segments[i - 1], &segments[i])) ? c->phase_starts[i - 1] : t;
    t += segments[i].duration;
  }
  hkd_controller_reset_legs(c);
  const hkd_status st = nominal_footholds(c);
  if (st != HKD_SUCCESS) return st;
  *out = c;
  return HKD_SUCCESS;
}

void hkd_controller_reset_references(hkd_controller* controller) {
  if (controller) memset(&controller->reference, 0, sizeof controller->reference);
}

void hkd_controller_reset_legs(hkd_controller* controller) {
  if (!controller) return;
  memset(&controller->legs, 0, sizeof controller->legs);
  for (int j = 0; j < HKD_NLEG; ++j) {
    controller->legs.was_stance[j] = 1;
    controller->legs.swing[j].duration = HKD_DEFAULT_STANCE_TIME;
  }
}

int hkd_controller_segment_index(const hkd_controller* controller, double t) {
  if (!controller) return 0;
  /* the number of starts <= t + slack, less one (bisect_right), within [0, n - 1]; NaN gives 0 */
  int lo = 0, hi = controller->n_segments;
  const double x = t + HKD_TIME_SLACK;
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (controller->starts[mid] <= x)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo > 0 ? lo - 1 : 0;
}

/* The contact flags of segment i at time t (its phase origin subtracted here). */
static void segment_contact(const hkd_controller* c, int i, double t, int* contact) {
  const hkd_segment* s = &c->segments[i];
  for (int j = 0; j < HKD_NLEG; ++j) {
    if (s->kind == HKD_SEGMENT_FIXED) {
      contact[j] = s->contact[j];
    } else if (s->kind == HKD_SEGMENT_FLIGHT || s->duty <= 0.0) {
      contact[j] = 0;
    } else if (s->duty >= 1.0) {
      contact[j] = 1;
    } else {
      double phase = fmod((t - c->phase_starts[i]) / s->period + s->offsets[j], 1.0);
      if (phase < 0.0) phase += 1.0;
      contact[j] = phase < s->duty - HKD_PHASE_SLACK;
    }
  }
}

hkd_status hkd_controller_contact(const hkd_model* model, const hkd_controller* controller, double t,
                                  int* contact) {
  if (!model || !controller || !contact) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  if (!isfinite(t)) return HKD_ERR_NONFINITE_INPUT;
  segment_contact(controller, hkd_controller_segment_index(controller, t), t, contact);
  return HKD_SUCCESS;
}

hkd_status hkd_controller_schedule(const hkd_model* model, const hkd_controller* controller, double t0,
                                   int n_nodes, double dt, int* contacts) {
  if (!model || !controller || !contacts) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  if (!isfinite(t0) || !isfinite(dt)) return HKD_ERR_NONFINITE_INPUT;
  if (n_nodes < 1 || n_nodes > HKD_MAX_HORIZON + 1 || !(dt > 0.0) || dt > HKD_MAX_DT) return HKD_ERR_INVALID_SETTINGS;
  for (int k = 0; k < n_nodes; ++k) {
    const double t = t0 + (k + 0.5) * dt; /* mid-step */
    segment_contact(controller, hkd_controller_segment_index(controller, t), t, contacts + HKD_NLEG * k);
  }
  return HKD_SUCCESS;
}

double hkd_controller_stance_time(const hkd_controller* controller, double t) {
  if (!controller) return HKD_DEFAULT_STANCE_TIME;
  const hkd_segment* s = &controller->segments[hkd_controller_segment_index(controller, t)];
  if (s->kind != HKD_SEGMENT_PERIODIC) return s->duration;
  return (s->duty > 0.0 && s->duty < 1.0) ? s->duty * s->period : HKD_DEFAULT_STANCE_TIME;
}

const double* hkd_controller_nominal_footholds(const hkd_controller* controller) {
  return controller ? controller->nominal : NULL;
}
