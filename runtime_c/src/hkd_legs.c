/* hkd_legs.c: the plan follower (sim/hkd_mpc.py) and the leg controller (sim/legs.py, paper Sec. III-B). */
#include <string.h>

#include "hkd_controller_internal.h"

/* --- small 3-vector and 3x3 helpers (column-major) ------------------------------------------------------------ */

/* y = R^T v */
static void rotate_back(const double* R, const double* v, double* y) {
  for (int i = 0; i < 3; ++i) y[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
}

/* x = (J^T J + damping I)^-1 J^T r for a 3x3 J (column-major), by Cholesky of the SPD normal matrix. */
void hkd_damped_solve(const double* J, const double* r, double damping, double* x) {
  double A[9], b[3];
  for (int i = 0; i < 3; ++i) {
    b[i] = J[3 * i] * r[0] + J[3 * i + 1] * r[1] + J[3 * i + 2] * r[2];
    for (int k = 0; k < 3; ++k)
      A[i + 3 * k] = J[3 * i] * J[3 * k] + J[3 * i + 1] * J[3 * k + 1] + J[3 * i + 2] * J[3 * k + 2];
    A[i + 3 * i] += damping;
  }
  /* A = L L^T, lower factor in place */
  const double l00 = sqrt(A[0]);
  const double l10 = A[1] / l00, l20 = A[2] / l00;
  const double l11 = sqrt(A[4] - l10 * l10);
  const double l21 = (A[5] - l20 * l10) / l11;
  const double l22 = sqrt(A[8] - l20 * l20 - l21 * l21);
  const double y0 = b[0] / l00, y1 = (b[1] - l10 * y0) / l11, y2 = (b[2] - l20 * y0 - l21 * y1) / l22;
  x[2] = y2 / l22;
  x[1] = (y1 - l21 * x[2]) / l11;
  x[0] = (y0 - l10 * x[1] - l20 * x[2]) / l00;
}


/* The foot of every leg relative to its abad joint, body axes (12), and the Jacobians J (4 x 3x3 column-major:
 * J[9 j + r + 3 i] = d p_j,r / d q_j,i), through the generated leg_kinematics. */
static int leg_kinematics(const hkd_controller* c, const double* q, double* p, double* J) {
  const double* in[1] = {q};
  double* out[2] = {p, J}; /* J: 3 x 12 column-major, column 3 j + i = d p_j / d q_j,i: the same numbers */
  return hkd_controller_eval(c, &c->leg_work, HKD_FN_LEG_KINEMATICS, in, out);
}

/* The joint accelerations qdd (12) that keep every foot at rest in the world while the body accelerates as the
 * stance forces lambda (12, world) push it, a = sum(lambda) / m - g (the trunk's rotation left out):
 * J qdd = -R^T a - Jdot qd, Jdot qd the second difference of the foot along qd (sim/legs.py, stance_acceleration).
 * p, J: leg_kinematics at q. */
static int stance_acceleration(const hkd_controller* c, const hkd_leg_sensors* m, const double* lambda,
                               const double* p, const double* J, double* qdd) {
  const double h = HKD_JDOT_STEP;
  double a_world[3] = {0.0, 0.0, 0.0}, a[3], q_ahead[12], q_behind[12], ahead[12], behind[12], Jx[36];
  for (int j = 0; j < HKD_NLEG; ++j)
    for (int i = 0; i < 3; ++i) a_world[i] += lambda[3 * j + i] / c->model->mass;
  a_world[2] -= HKD_GRAVITY;
  rotate_back(m->R, a_world, a);
  for (int n = 0; n < 12; ++n) {
    q_ahead[n] = m->q[n] + h * m->dq[n];
    q_behind[n] = m->q[n] - h * m->dq[n];
  }
  if (leg_kinematics(c, q_ahead, ahead, Jx) != 0 || leg_kinematics(c, q_behind, behind, Jx) != 0) return -1;
  for (int j = 0; j < HKD_NLEG; ++j) {
    double rhs[3];
    for (int i = 0; i < 3; ++i) {
      const int n = 3 * j + i;
      rhs[i] = -a[i] - (ahead[n] - 2.0 * p[n] + behind[n]) / (h * h);
    }
    hkd_damped_solve(J + 9 * j, rhs, HKD_RATE_DAMPING * HKD_RATE_DAMPING, qdd + 3 * j);
  }
  return 0;
}

/* --- plan follower ------------------------------------------------------------------------------------------- */

static int plan_valid(const hkd_plan* p) {
  return p->N >= 1 && p->N <= HKD_MAX_HORIZON && isfinite(p->dt) && p->dt > 0.0 && isfinite(p->t0) && p->contacts &&
         p->X && p->U && p->K;
}

/* The plan's step at time t: floor((t - t0) / dt) within [0, N - 1]. */
static int plan_node(const hkd_plan* p, double t) {
  const double s = (t - p->t0) / p->dt;
  if (!(s > 0.0)) return 0;
  return s >= p->N - 1 ? p->N - 1 : (int)s;
}

hkd_status hkd_controller_stance_forces(const hkd_model* model, const hkd_controller* controller,
                                        const hkd_plan* plan, double t, const double* body, double* lambda) {
  if (!model || !controller || !plan || !body || !lambda) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  if (!plan_valid(plan)) return HKD_ERR_NOT_INITIALIZED;
  if (!isfinite(t) || !hkd_all_finite(body, HKD_NB)) return HKD_ERR_NONFINITE_INPUT;
  const int k = plan_node(plan, t);
  const double* u = plan->U + HKD_NU * k;
  const double* K = plan->K + HKD_NU * HKD_NX * k; /* K[i + 24 j] = d u_i / d x_j */
  /* x*(t): the plan's state at t, not at its step's start. The plan holds u over the step and integrates x with
   * explicit Euler, so between nodes k and k + 1 its state is linear in t; against x_k alone the body's own
   * progress through the step read as a deviation, and the gain took back up to a third of a push's force. */
  double along = (t - plan->t0) / plan->dt - k;
  along = along < 0.0 ? 0.0 : (along > 1.0 ? 1.0 : along);
  double x[HKD_X_FEET];
  for (int j = 0; j < HKD_X_FEET; ++j)
    x[j] = (1.0 - along) * plan->X[HKD_NX * k + j] + along * plan->X[HKD_NX * (k + 1) + j];
  for (int i = 0; i < 12; ++i) {
    double v = u[HKD_U_GRF + i];
    if (controller->config.use_ddp_gain)
      for (int j = 0; j < HKD_X_FEET; ++j) v += K[HKD_U_GRF + i + HKD_NU * j] * (body[j] - x[j]);
    lambda[i] = v;
  }
  return HKD_SUCCESS;
}

/* The Raibert foothold of leg j's hip for a touchdown lead s after t, beyond the horizon (sim/reference.py,
 * touchdown_target): the hip moved on by the commanded velocity, + v_ref T / 2 + sqrt(h / g) (v - v_ref). */
static void touchdown_target(const hkd_controller* c, int j, double t, const double* x, double lead, double* p) {
  const hkd_segment* s = &c->segments[hkd_controller_segment_index(c, t)];
  const double cy = cos(x[2]), sy = sin(x[2]);
  const double v_ref[2] = {cy * s->vx - sy * s->vy, sy * s->vx + cy * s->vy};
  const double* nominal = c->nominal + 3 * j;
  const double hip[2] = {x[3] + cy * nominal[0] - sy * nominal[1] + v_ref[0] * lead,
                         x[4] + sy * nominal[0] + cy * nominal[1] + v_ref[1] * lead};
  const double stance = hkd_controller_stance_time(c, t);
  const double height = x[5] - c->config.ground;
  const double gain = sqrt((height > 0.0 ? height : 0.0) / HKD_GRAVITY);
  for (int a = 0; a < 2; ++a) p[a] = hip[a] + 0.5 * stance * v_ref[a] + gain * (x[9 + a] - v_ref[a]);
  p[2] = c->config.ground + c->model->foot_radius;
}

hkd_status hkd_controller_swing_targets(const hkd_model* model, const hkd_controller* controller,
                                        const hkd_plan* plan, double t, const double* x, double* targets,
                                        double* remaining) {
  if (!model || !controller || !plan || !x || !targets || !remaining) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  if (!plan_valid(plan)) return HKD_ERR_NOT_INITIALIZED;
  if (!isfinite(t) || !hkd_all_finite(x, HKD_NX)) return HKD_ERR_NONFINITE_INPUT;
  const int N = plan->N, node = plan_node(plan, t);
  for (int j = 0; j < HKD_NLEG; ++j) {
    int k_td = -1; /* the first step >= node at whose end leg j touches down */
    for (int k = node; k < N && k_td < 0; ++k)
      if (plan->contacts[HKD_NLEG * k + j] == 0 && plan->contacts[HKD_NLEG * (k + 1) + j] == 1) k_td = k;
    if (k_td >= 0) {
      memcpy(targets + 3 * j, plan->X + HKD_NX * (k_td + 1) + HKD_X_FEET + 3 * j, 3 * sizeof(double));
      remaining[j] = plan->t0 + (k_td + 1) * plan->dt - t;
    } else {
      remaining[j] = (N - node) * plan->dt;
      touchdown_target(controller, j, t, x, remaining[j], targets + 3 * j);
    }
  }
  return HKD_SUCCESS;
}

/* --- leg controller ------------------------------------------------------------------------------------------- */

/* The cubic from p0 to p1 (3) that starts and ends at rest, at phase s (sim/legs.py, rest_to_rest). */
static void rest_to_rest(const double* p0, const double* p1, double s, double duration, double* pos, double* vel) {
  s = hkd_clip(s, 0.0, 1.0);
  const double b = 3 * s * s - 2 * s * s * s, db = (6 * s - 6 * s * s) / duration;
  for (int a = 0; a < 3; ++a) {
    pos[a] = p0[a] + (p1[a] - p0[a]) * b;
    vel[a] = (p1[a] - p0[a]) * db;
  }
}

/* Cubic Bezier foot path from p0 to p1 at phase s (sim/legs.py, bezier_swing): horizontally control points
 * (p0, p0, p1, p1), the rest-to-rest cubic; vertically two cubic halves up to `height` above the higher end point
 * at s = 1/2. */
static void bezier_swing(const double* p0, const double* p1, double s, double height, double duration, double* pos,
                         double* vel) {
  s = hkd_clip(s, 0.0, 1.0);
  rest_to_rest(p0, p1, s, duration, pos, vel);
  const double top = (p0[2] > p1[2] ? p0[2] : p1[2]) + height;
  const double u = s < 0.5 ? 2 * s : 2 * s - 1;
  const double z0 = s < 0.5 ? p0[2] : top, z1 = s < 0.5 ? top : p1[2];
  pos[2] = z0 + (z1 - z0) * (3 * u * u - 2 * u * u * u);
  vel[2] = (z1 - z0) * (6 * u - 6 * u * u) * (2.0 / duration);
}

/* The offset e and velocity de (relative to the body, body axes) a jump's swing adds over its last
 * HKD_TOUCHDOWN_MATCH_TIME T, so the foot comes to rest in the world as it touches down (sim/legs.py,
 * touchdown_match): e(u) = -v_m u (1 - u / T)^2, u = `left`, v_m = -R^T v_td with v_td the body's ballistic velocity
 * at the touchdown. Zero outside (0, T). */
static void touchdown_match(const hkd_leg_sensors* m, double left, double* e, double* de) {
  for (int a = 0; a < 3; ++a) e[a] = de[a] = 0.0;
  if (!(left > 0.0 && left < HKD_TOUCHDOWN_MATCH_TIME)) return;
  const double* b = m->body;
  const double v_td[3] = {b[HKD_X_VELOCITY], b[HKD_X_VELOCITY + 1], b[HKD_X_VELOCITY + 2] - HKD_GRAVITY * left};
  double v_match[3];
  rotate_back(m->R, v_td, v_match);
  const double r = left / HKD_TOUCHDOWN_MATCH_TIME;
  for (int a = 0; a < 3; ++a) {
    v_match[a] = -v_match[a];
    e[a] = -v_match[a] * left * (1.0 - r) * (1.0 - r);
    de[a] = v_match[a] * (1.0 - r) * (1.0 - 3.0 * r);
  }
}

/* The touchdown target relative to leg j's abad joint (body axes) as the body will be at the touchdown, `left` s
 * from now (sim/legs.py, landing_pose): moved on at its measured horizontal velocity, its CoM at the flight's
 * touchdown height (`touchdown_offset` above standing) over the ground under the target, the attitude as now. */
static void landing_pose(const hkd_model* model, int j, const hkd_leg_sensors* m, const double* target, double left,
                         double touchdown_offset, double trunk_above_com, double* r) {
  const double* b = m->body;
  const double ground = target[2] - model->foot_radius;
  const double d[3] = {target[0] - (b[HKD_X_POSITION] + b[HKD_X_VELOCITY] * left),
                       target[1] - (b[HKD_X_POSITION + 1] + b[HKD_X_VELOCITY + 1] * left),
                       target[2] - (ground + hkd_standing_com_height(model) + touchdown_offset + trunk_above_com)};
  rotate_back(m->R, d, r);
  for (int a = 0; a < 3; ++a) r[a] -= model->hip_positions[3 * j + a];
}

static hkd_status check_leg_inputs(const hkd_leg_sensors* m, const double* lambda, const double* targets,
                                   const double* swing_times) {
  if (!isfinite(m->t) || !hkd_all_finite(m->body, 12) || !hkd_all_finite(m->R, 9) || !hkd_all_finite(m->feet, 12) ||
      !hkd_all_finite(m->q, 12) || !hkd_all_finite(m->dq, 12) || !hkd_all_finite(lambda, 12) ||
      !hkd_all_finite(targets, 12) || !hkd_all_finite(swing_times, 4))
    return HKD_ERR_NONFINITE_INPUT;
  if (!hkd_all_flags(m->contact, 4) || !hkd_all_flags(m->touching, 4)) return HKD_ERR_BAD_SCHEDULE;
  return HKD_SUCCESS;
}

/* A foot at the world point p moving at the world velocity v, relative to leg j's abad joint (r, body axes) and to
 * the body (w, body axes), with the body's rotation: w = R^T (v - v_body) - omega x R^T (p - p_body). */
static void world_point(const hkd_controller* c, int j, const hkd_leg_sensors* m, const double* p, const double* v,
                        double* r, double* w) {
  const double* omega = m->body + HKD_X_OMEGA;
  double d[3], dv[3];
  for (int a = 0; a < 3; ++a) {
    d[a] = p[a] - m->body[HKD_X_POSITION + a];
    dv[a] = v[a] - m->body[HKD_X_VELOCITY + a];
  }
  rotate_back(m->R, d, r);
  rotate_back(m->R, dv, w);
  w[0] -= omega[1] * r[2] - omega[2] * r[1];
  w[1] -= omega[2] * r[0] - omega[0] * r[2];
  w[2] -= omega[0] * r[1] - omega[1] * r[0];
  for (int a = 0; a < 3; ++a) r[a] -= c->model->hip_positions[3 * j + a];
}

/* One swing leg's desired foot this tick, relative to its abad joint, and its velocity relative to the body (body
 * axes, angular motion neglected but for a held foot); or 0 when it holds a jump's early landing (tau set here).
 * `jump`: every leg lifts off now; `foot`: the foot relative to its abad joint now (body axes). */
static int swing_leg(const hkd_controller* c, hkd_leg_state* st, int j, const hkd_leg_sensors* m, int any_contact,
                     int jump, const double* foot, const double* target, double swing_time, double trunk_above_com,
                     double* tau, double* r_des, double* v_rel) {
  const hkd_controller_config* cfg = &c->config;
  hkd_swing* sw = &st->swing[j];
  const double* q = m->q + 3 * j;
  if (st->was_stance[j]) { /* liftoff */
    sw->t_lift = m->t;
    memcpy(sw->p_lift, m->feet + 3 * j, sizeof sw->p_lift);
    memcpy(sw->q_des, q, sizeof sw->q_des);
    memcpy(sw->target, m->feet + 3 * j, sizeof sw->target);
    sw->duration = swing_time > HKD_MIN_SWING_TIME ? swing_time : HKD_MIN_SWING_TIME;
    sw->landed = sw->held = 0;
    sw->jump = jump;
    { /* a jump lands where its flight touches down: the flight segment it lifts off into */
      const hkd_segment* seg = &c->segments[hkd_controller_segment_index(c, m->t)];
      sw->touchdown_offset = jump && seg->kind == HKD_SEGMENT_FLIGHT ? seg->touchdown_offset : 0.0;
    }
    memcpy(sw->r_lift, foot, sizeof sw->r_lift);
    st->was_stance[j] = 0;
  }
  /* an early landing: the foot bears load in the second half of its swing. It waits for the schedule to switch it
   * to stance: after a jump's take-off (no leg in stance) it holds its joints, so the body does not drop onto limp
   * legs; in any other gait the foot holds the world point where it met the ground (holding the joints, or going
   * on along the Bezier, dragged it forward over the ground and braked the body; sim/legs.py) */
  const int early = m->touching[j] && (m->t - sw->t_lift) > HKD_EARLY_LANDING_PHASE * sw->duration;
  if (early && sw->jump && !any_contact && !sw->landed) {
    sw->landed = 1;
    memcpy(sw->q_hold, q, sizeof sw->q_hold);
  }
  if (early && !sw->jump && !sw->held) {
    sw->held = 1;
    memcpy(sw->p_hold, m->feet + 3 * j, sizeof sw->p_hold);
  }
  if (sw->landed) {
    for (int i = 0; i < 3; ++i)
      tau[3 * j + i] = cfg->kp_landing[i] * (sw->q_hold[i] - q[i]) - cfg->kd_landing[i] * m->dq[3 * j + i];
    return 0;
  }
  memcpy(sw->target, target, sizeof sw->target);
  const double s = (m->t - sw->t_lift) / sw->duration;
  if (sw->jump) {
    const double left = sw->t_lift + sw->duration - m->t;
    double land[3];
    landing_pose(c->model, j, m, sw->target, left > 0.0 ? left : 0.0, sw->touchdown_offset, trunk_above_com, land);
    /* after a jump's take-off the foot moves in the body frame, from its lift-off pose to the landing pose
     * (sim/legs.py, swing_path): a world-fixed start held the feet on the ground while the body rose */
    rest_to_rest(sw->r_lift, land, s, sw->duration, r_des, v_rel);
    double e[3], de[3];
    touchdown_match(m, left > 0.0 ? left : 0.0, e, de);
    for (int a = 0; a < 3; ++a) {
      r_des[a] += e[a];
      v_rel[a] += de[a];
    }
    return 1;
  }
  double p_des[3], v_des[3], d[3], dv[3];
  if (sw->held) { /* at rest where it met the ground: relative to the body it moves at -v - omega x r, exactly */
    const double zero[3] = {0.0, 0.0, 0.0};
    world_point(c, j, m, sw->p_hold, zero, r_des, v_rel);
    return 1;
  }
  bezier_swing(sw->p_lift, sw->target, s, cfg->swing_height, sw->duration, p_des, v_des);
  for (int a = 0; a < 3; ++a) {
    d[a] = p_des[a] - m->body[HKD_X_POSITION + a];
    dv[a] = v_des[a] - m->body[HKD_X_VELOCITY + a];
  }
  rotate_back(m->R, d, r_des);
  for (int a = 0; a < 3; ++a) r_des[a] -= c->model->hip_positions[3 * j + a];
  rotate_back(m->R, dv, v_rel);
  return 1;
}

hkd_status hkd_controller_leg_torques(const hkd_model* model, hkd_controller* controller,
                                      const hkd_leg_sensors* sensors, const double* lambda, const double* targets,
                                      const double* swing_times, double* tau) {
  if (!model || !controller || !sensors || !lambda || !targets || !swing_times || !tau) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  const hkd_status checked = check_leg_inputs(sensors, lambda, targets, swing_times);
  if (checked != HKD_SUCCESS) return checked;
  const hkd_leg_sensors* m = sensors;
  const hkd_controller_config* cfg = &controller->config;
  hkd_leg_state st = controller->legs; /* committed only on success */
  double p[12], J[36], out[12];
  if (leg_kinematics(controller, m->q, p, J) != 0) return HKD_ERR_MODEL_EVAL;
  /* stance, every leg: tau = -J^T R^T lambda - kd dq */
  for (int j = 0; j < HKD_NLEG; ++j) {
    double f[3];
    rotate_back(m->R, lambda + 3 * j, f);
    for (int i = 0; i < 3; ++i) {
      const double* col = J + 9 * j + 3 * i;
      out[3 * j + i] = -(col[0] * f[0] + col[1] * f[1] + col[2] * f[2]) - cfg->kd_stance_joint[i] * m->dq[3 * j + i];
    }
  }
  /* the rotors' reflected inertia: + armature qdd, or the stroke's joint accelerations eat part of the push (Mini
   * Cheetah's leap delivered 89 % of the plan's vertical impulse without it) */
  int rotors = 0;
  for (int n = 0; n < 12; ++n) rotors |= model->armature[n] > 0.0;
  if (rotors) {
    double qdd[12];
    if (stance_acceleration(controller, m, lambda, p, J, qdd) != 0) return HKD_ERR_MODEL_EVAL;
    for (int n = 0; n < 12; ++n) out[n] += model->armature[n] * qdd[n];
  }
  const int any_contact = m->contact[0] || m->contact[1] || m->contact[2] || m->contact[3];
  const int jump = !any_contact && st.was_stance[0] && st.was_stance[1] && st.was_stance[2] && st.was_stance[3];
  /* in a jump's flight, the trunk point's height above the whole robot's CoM as the legs stand now: the clock times
   * the touchdown by the CoM, and the landing pose places the feet from the trunk point (sim/legs.py) */
  int flying = jump;
  for (int j = 0; j < HKD_NLEG; ++j) flying |= st.swing[j].jump && !m->contact[j];
  double trunk_above_com = 0.0;
  if (cfg->whole_body_com && flying) {
    double offset[3], offset_q[36];
    const double* args[1] = {m->q};
    double* res[2] = {offset, offset_q};
    if (hkd_controller_eval(controller, &controller->leg_work, HKD_FN_COM_OFFSET, args, res) != 0)
      return HKD_ERR_MODEL_EVAL;
    trunk_above_com = -(m->R[2] * offset[0] + m->R[5] * offset[1] + m->R[8] * offset[2]);
  }
  int swinging[HKD_NLEG] = {0, 0, 0, 0}, n_swing = 0;
  double r_des[12], v_rel[12];
  for (int j = 0; j < HKD_NLEG; ++j) {
    if (m->contact[j]) {
      hkd_swing* sw = &st.swing[j];
      if (!st.was_stance[j]) { /* the stance begins: a jump's foot still in the air reaches down (sim/legs.py) */
        sw->reaching = sw->jump && !sw->landed && !m->touching[j];
        sw->reach_time = 0.0;
        memcpy(sw->p_reach, m->feet + 3 * j, sizeof sw->p_reach);
      }
      st.was_stance[j] = 1;
      /* it has arrived when it senses the ground or its foot is down at its target's height */
      const int down = m->feet[3 * j + 2] <= sw->target[2] + HKD_REACH_TOLERANCE;
      if (sw->reaching && (m->touching[j] || down || sw->reach_time >= HKD_MAX_REACH)) sw->reaching = 0;
      if (!sw->reaching) continue;
      sw->reach_time += cfg->leg_dt;
      const double p_down[3] = {sw->p_reach[0], sw->p_reach[1], sw->p_reach[2] - HKD_REACH_SPEED * sw->reach_time};
      const double v_down[3] = {0.0, 0.0, -HKD_REACH_SPEED};
      world_point(controller, j, m, p_down, v_down, r_des + 3 * j, v_rel + 3 * j);
      swinging[j] = 1;
      ++n_swing;
      continue;
    }
    swinging[j] = swing_leg(controller, &st, j, m, any_contact, jump, p + 3 * j, targets + 3 * j, swing_times[j],
                            trunk_above_com, out, r_des + 3 * j, v_rel + 3 * j);
    n_swing += swinging[j];
  }
  if (n_swing > 0) {
    /* inverse kinematics of the swing legs: one damped Newton step per tick from the last solution (at 500 Hz the
     * target moves < 1 mm per tick), in the hip frame */
    double q_des[12], pk[12], Jk[36];
    memcpy(q_des, m->q, sizeof q_des);
    for (int j = 0; j < HKD_NLEG; ++j)
      if (swinging[j]) memcpy(q_des + 3 * j, st.swing[j].q_des, 3 * sizeof(double));
    if (leg_kinematics(controller, q_des, pk, Jk) != 0) return HKD_ERR_MODEL_EVAL;
    for (int j = 0; j < HKD_NLEG; ++j) {
      if (!swinging[j]) continue;
      double r[3], step[3], dq_des[3];
      for (int a = 0; a < 3; ++a) r[a] = r_des[3 * j + a] - pk[3 * j + a];
      hkd_damped_solve(Jk + 9 * j, r, HKD_IK_DAMPING, step);
      hkd_trust_region(step, HKD_IK_MAX_STEP); /* a target that jumps asked for 1 rad in one tick */
      /* desired joint rates from the foot velocity relative to the body, damped: near the straight leg an undamped
       * solve asks for huge rates */
      hkd_damped_solve(J + 9 * j, v_rel + 3 * j, HKD_RATE_DAMPING * HKD_RATE_DAMPING, dq_des);
      hkd_swing* sw = &st.swing[j];
      for (int i = 0; i < 3; ++i) {
        const int n = 3 * j + i;
        sw->q_des[i] = hkd_clip(q_des[n] + step[i], cfg->ik_lower[n], cfg->ik_upper[n]);
        out[n] = cfg->kp_joint[i] * (sw->q_des[i] - m->q[n]) + cfg->kd_joint[i] * (dq_des[i] - m->dq[n]);
      }
    }
  }
  for (int n = 0; n < 12; ++n) tau[n] = hkd_clip(out[n], -model->tau_max[n], model->tau_max[n]);
  controller->legs = st;
  return HKD_SUCCESS;
}
