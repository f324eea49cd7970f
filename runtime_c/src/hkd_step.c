/* hkd_step.c: the whole controller of paper Fig. 3 in one call per leg tick (the loop of sim/closed_loop.py):
 * touchdown clock -> schedule -> HKD state -> reference generator + HS-DDP replan (every dt) -> eq. (5) stance forces
 * and swing targets -> leg torques. */
#include <string.h>

#include "hkd_controller_internal.h"

/* The HKD state x (24): the body estimate; y_j the foot of a leg in stance in the horizon's first step (`contact`,
 * hkd_first_step_contact), or the leg's joints, except that a leg in swing both then and in the plan keeps the
 * plan's y_j: it is the MPC's own foothold-planning state, while the real leg follows the leg controller's lifted
 * Bezier (feeding that back made every replan lower the body). */
void hkd_model_state(const hkd_sensors* s, const int* contact, const hkd_plan* plan, double t, double* x) {
  memcpy(x, s->body, HKD_NB * sizeof(double));
  for (int j = 0; j < HKD_NLEG; ++j)
    memcpy(x + HKD_X_FEET + 3 * j, contact[j] ? s->feet + 3 * j : s->q + 3 * j, 3 * sizeof(double));
  if (!plan) return;
  const double r = nearbyint((t - plan->t0) / plan->dt);
  const int k = !(r > 0.0) ? 0 : r > plan->N ? plan->N : (int)r;
  for (int j = 0; j < HKD_NLEG; ++j)
    if (!contact[j] && !plan->contacts[HKD_NLEG * k + j])
      memcpy(x + HKD_X_FEET + 3 * j, plan->X + HKD_NX * k + HKD_X_FEET + 3 * j, 3 * sizeof(double));
}

/* The contact of the horizon's first step from t, which the solver reads x's y_j by. The schedule samples each step
 * at its middle, so a switch within half a step of t makes it differ from the contact at t: built by that, x handed
 * the solver a lifting foot's world position as joint angles (a Mini Cheetah landing then planned a roll). */
void hkd_first_step_contact(const hkd_model* model, const hkd_controller* c, double t, int* contact) {
  if (hkd_controller_schedule(model, c, t, 1, c->config.dt, contact) != HKD_SUCCESS)
    hkd_controller_contact(model, c, t, contact); /* t is finite here (hkd_step_begin); dt was checked at creation */
}

hkd_status hkd_step_check(const hkd_model* model, const hkd_controller* c, const hkd_mpc* mpc,
                          const hkd_sensors* s) {
  const hkd_settings* st = hkd_mpc_settings(mpc);
  if (!st || st->N != c->config.N || st->dt != c->config.dt) return HKD_ERR_INVALID_SETTINGS;
  if (model != c->model) return HKD_ERR_MODEL_MISMATCH;
  const int mode = c->config.estimate_state;
  if (mode != HKD_ESTIMATE_OFF && !c->estimate_started) return HKD_ERR_NOT_INITIALIZED;
  if (!hkd_all_finite(s->q, 12) || !hkd_all_finite(s->dq, 12) || !hkd_all_finite(s->foot_force, 4))
    return HKD_ERR_NONFINITE_INPUT;
  if (mode == HKD_ESTIMATE_OFF) /* the estimate is the caller's */
    return hkd_all_finite(s->body, 12) && hkd_all_finite(s->R, 9) && hkd_all_finite(s->feet, 12)
               ? HKD_SUCCESS : HKD_ERR_NONFINITE_INPUT;
  if (!hkd_all_finite(s->attitude, 3) || !hkd_all_finite(s->body_rate, 3) || !hkd_all_finite(s->accel_world, 3))
    return HKD_ERR_NONFINITE_INPUT;
  if (mode == HKD_ESTIMATE_KF && (!hkd_all_finite(s->foot_position, 12) || !hkd_all_finite(s->foot_velocity, 12)))
    return HKD_ERR_NONFINITE_INPUT;
  return HKD_SUCCESS;
}

hkd_status hkd_controller_start_estimate(hkd_controller* controller, const double* p, const double* v) {
  if (!controller) return HKD_ERR_NULL_ARGUMENT;
  const hkd_status st = hkd_estimator_reset(&controller->estimator, controller->config.leg_dt, p, v);
  controller->estimate_started = st == HKD_SUCCESS;
  return st;
}

const hkd_estimator* hkd_controller_estimator(const hkd_controller* controller) {
  return controller ? &controller->estimator : NULL;
}

/* config.estimate_state: the Kalman filter on the sensors' IMU and kinematics with this tick's contacts; the
 * estimate into the sensors' body and R (a copy the step uses), and the world feet as the estimate places them,
 * p + (foot - CoM): a robot knows its feet only relative to its body, and true feet beside an estimated body would
 * give the MPC wrong lever arms (A1's trot pitched to 0.39 rad so, against 0.07 on ground truth). With
 * HKD_ESTIMATE_KF_ENCODERS the kinematics come from the encoders. */
static hkd_status kalman_estimate(const hkd_model* model, hkd_controller* c, const hkd_commands* out,
                                  hkd_sensors* s) {
  const int mode = c->config.estimate_state;
  if (mode == HKD_ESTIMATE_OFF) return HKD_SUCCESS;
  hkd_estimator_input in;
  memcpy(in.attitude, s->attitude, sizeof in.attitude);
  memcpy(in.body_rate, s->body_rate, sizeof in.body_rate);
  memcpy(in.accel_world, s->accel_world, sizeof in.accel_world);
  if (mode == HKD_ESTIMATE_KF_ENCODERS) {
    const double* args[4] = {s->attitude, s->body_rate, s->q, s->dq};
    double* res[2] = {in.foot_position, in.foot_velocity};
    if (hkd_controller_eval(c, &c->leg_work, HKD_FN_FOOT_KINEMATICS, args, res) != 0) return HKD_ERR_MODEL_EVAL;
    if (!hkd_all_finite(in.foot_position, 12) || !hkd_all_finite(in.foot_velocity, 12))
      return HKD_ERR_NONFINITE_INPUT;
  } else {
    memcpy(in.foot_position, s->foot_position, sizeof in.foot_position);
    memcpy(in.foot_velocity, s->foot_velocity, sizeof in.foot_velocity);
  }
  memcpy(in.contact, out->contact, sizeof in.contact);
  memcpy(in.touching, out->touching, sizeof in.touching);
  const hkd_status st = hkd_estimator_update(model, &c->estimator, &in, s->body, s->R);
  if (st == HKD_SUCCESS)
    for (int k = 0; k < 12; ++k) s->feet[k] = s->body[3 + k % 3] + in.foot_position[k];
  return st;
}

/* config.whole_body_com: the estimate's body point (the trunk point where the whole robot's CoM is in the standing
 * pose) moved to the whole robot's CoM as the legs move it, c(q) from the links' masses (the generated com_offset,
 * body axes): p += R c, v += R (omega x c + c_q dq). After a take-off only the CoM is ballistic, and in a push the
 * trunk outruns it. The world feet stay where they are; the body's R and omega are the trunk's. The inputs are
 * checked by the caller (the step checks its sensors, the public function below its arguments). */
static hkd_status move_to_whole_body_com(const hkd_controller* controller, const double* R, const double* q,
                                         const double* dq, double* body) {
  double offset[3], offset_q[36]; /* c (3), dc/dq (3x12, column-major) */
  const double* args[1] = {q};
  double* res[2] = {offset, offset_q};
  if (hkd_controller_eval(controller, &controller->leg_work, HKD_FN_COM_OFFSET, args, res) != 0)
    return HKD_ERR_MODEL_EVAL;
  const double* omega = body + 6;
  double rate[3] = {omega[1] * offset[2] - omega[2] * offset[1], omega[2] * offset[0] - omega[0] * offset[2],
                    omega[0] * offset[1] - omega[1] * offset[0]}; /* omega x c + c_q dq, body axes */
  for (int k = 0; k < 12; ++k)
    for (int i = 0; i < 3; ++i) rate[i] += offset_q[i + 3 * k] * dq[k];
  double moved[12]; /* written back only when finite: on an error body stays as it was */
  memcpy(moved, body, sizeof moved);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      moved[3 + i] += R[i + 3 * k] * offset[k];
      moved[9 + i] += R[i + 3 * k] * rate[k];
    }
  if (!hkd_all_finite(moved, 12)) return HKD_ERR_NONFINITE_INPUT;
  memcpy(body, moved, sizeof moved);
  return HKD_SUCCESS;
}

hkd_status hkd_controller_whole_body_com(const hkd_model* model, const hkd_controller* controller, const double* R,
                                         const double* q, const double* dq, double* body) {
  if (!model || !controller || !R || !q || !dq || !body) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  if (!hkd_all_finite(R, 9) || !hkd_all_finite(q, 12) || !hkd_all_finite(dq, 12) || !hkd_all_finite(body, 12))
    return HKD_ERR_NONFINITE_INPUT;
  return move_to_whole_body_com(controller, R, q, dq, body);
}

hkd_status hkd_step_estimate(const hkd_model* model, hkd_controller* c, const hkd_commands* out, hkd_sensors* s,
                             double* leg_body) {
  hkd_status st = kalman_estimate(model, c, out, s);
  memcpy(leg_body, s->body, 12 * sizeof(double));
  if (st == HKD_SUCCESS && c->config.whole_body_com) st = move_to_whole_body_com(c, s->R, s->q, s->dq, s->body);
  return st;
}

double hkd_step_begin(const hkd_model* model, hkd_controller* c, const hkd_sensors* sensors, hkd_commands* out) {
  hkd_controller_sensed_contact(model, sensors->foot_force, out->touching);
  double t = c->clock_time;
  if (c->tick > 0)
    hkd_controller_clock_update(model, c, c->config.leg_dt, c->last_body, out->touching, &t, &out->event,
                                &out->event_shift);
  hkd_controller_contact(model, c, t + HKD_TIME_SLACK, out->contact);
  return t;
}

int hkd_step_replan_due(const hkd_controller* c) {
  return c->tick % (long)nearbyint(c->config.dt / c->config.leg_dt) == 0;
}

hkd_status hkd_step_replan(const hkd_model* model, hkd_controller* c, hkd_mpc* mpc, double t, const double* x,
                           hkd_commands* out) {
  hkd_status st = hkd_controller_references(model, c, t, x, c->step_contacts, c->step_refs);
  if (st == HKD_SUCCESS) {
    const hkd_problem p = {c->config.N + 1, c->step_contacts, c->step_refs, c->config.w, c->config.w_terminal};
    hkd_solve_info info;
    memset(&info, 0, sizeof info);
    st = c->has_plan ? hkd_mpc_replan(model, mpc, x, t, &p, &info) : hkd_mpc_init(model, mpc, x, t, &p, NULL, &info);
    out->iterations = info.iterations;
    out->solve_time = info.solve_time;
    out->cost = info.cost;
    out->max_violation = info.max_violation;
  }
  out->replanned = 1;
  out->solve_status = st;
  if (st == HKD_SUCCESS || st == HKD_MAX_ITERATIONS) {
    c->has_plan = 1;
    c->failed_replans = 0;
  } else if (c->has_plan) {
    ++c->failed_replans;
  }
  return st;
}

hkd_status hkd_step_finish(const hkd_model* model, hkd_controller* c, const hkd_plan* plan, double t,
                           const hkd_sensors* sensors, const double* leg_body, const double* x, hkd_commands* out) {
  double lambda[12], targets[12], remaining[4];
  hkd_status st = hkd_controller_stance_forces(model, c, plan, t, sensors->body, lambda);
  if (st == HKD_SUCCESS) st = hkd_controller_swing_targets(model, c, plan, t, x, targets, remaining);
  if (st != HKD_SUCCESS) return st;
  hkd_leg_sensors legs;
  legs.t = t;
  memcpy(legs.body, leg_body, sizeof legs.body);
  memcpy(legs.R, sensors->R, sizeof legs.R);
  memcpy(legs.feet, sensors->feet, sizeof legs.feet);
  memcpy(legs.q, sensors->q, sizeof legs.q);
  memcpy(legs.dq, sensors->dq, sizeof legs.dq);
  memcpy(legs.contact, out->contact, sizeof legs.contact);
  memcpy(legs.touching, out->touching, sizeof legs.touching);
  st = hkd_controller_leg_torques(model, c, &legs, lambda, targets, remaining, out->tau);
  if (st != HKD_SUCCESS) return st;
  out->motion_time = t;
  out->plan_age = t - plan->t0;
  memcpy(out->body, sensors->body, sizeof out->body);
  memcpy(c->last_body, sensors->body, sizeof c->last_body);
  ++c->tick;
  return HKD_SUCCESS;
}

hkd_status hkd_controller_step(const hkd_model* model, hkd_controller* controller, hkd_mpc* mpc,
                               const hkd_sensors* sensors, hkd_commands* commands) {
  if (!model || !controller || !mpc || !sensors || !commands) return HKD_ERR_NULL_ARGUMENT;
  hkd_controller* c = controller;
  const hkd_status checked = hkd_step_check(model, c, mpc, sensors);
  if (checked != HKD_SUCCESS) return checked;
  hkd_commands out;
  memset(&out, 0, sizeof out);
  out.solve_status = commands->solve_status;
  const double t = hkd_step_begin(model, c, sensors, &out);
  hkd_sensors measured = *sensors; /* with config.estimate_state its body and R become the estimate */
  double leg_body[12];
  const hkd_status estimated = hkd_step_estimate(model, c, &out, &measured, leg_body);
  if (estimated != HKD_SUCCESS) return estimated;
  sensors = &measured;
  hkd_plan plan;
  const int have_plan = c->has_plan && hkd_mpc_get_plan(model, mpc, &plan) == HKD_SUCCESS;
  double x[HKD_NX];
  int first[HKD_NLEG];
  hkd_first_step_contact(model, c, t, first);
  hkd_model_state(sensors, first, have_plan ? &plan : NULL, t, x);
  if (hkd_step_replan_due(c)) {
    const hkd_status st = hkd_step_replan(model, c, mpc, t, x, &out);
    if (!c->has_plan) return st; /* no plan to run on: the first solve failed */
  }
  if (hkd_mpc_get_plan(model, mpc, &plan) != HKD_SUCCESS) return HKD_ERR_NOT_INITIALIZED;
  const hkd_status st = hkd_step_finish(model, c, &plan, t, sensors, leg_body, x, &out);
  if (st != HKD_SUCCESS) return st;
  out.failed_replans = c->failed_replans;
  *commands = out;
  return HKD_SUCCESS;
}

void hkd_controller_restart(hkd_controller* controller) {
  if (!controller) return;
  hkd_controller_reset_legs(controller);
  hkd_controller_reset_references(controller);
  controller->clock_time = controller->clock_waited = 0.0;
  controller->clock_loaded_segment = 0;
  controller->tick = 0;
  controller->has_plan = 0;
  controller->estimate_started = 0;
  controller->failed_replans = 0;
}

const double* hkd_controller_step_references(const hkd_controller* controller) {
  return controller ? controller->step_refs : NULL;
}

const int* hkd_controller_step_contacts(const hkd_controller* controller) {
  return controller ? controller->step_contacts : NULL;
}
