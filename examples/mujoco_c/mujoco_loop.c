/* mujoco_loop: the whole controller in C on MuJoCo's C API, no Python at run time. One robot model, the HS-DDP
 * runtime and hkd_controller (runtime_c/include/hkd_controller.h) drive the robot's MJCF in MuJoCo at 1 kHz physics,
 * a 500 Hz leg tick and a replan every 10 ms, and print the metrics and where the time went.
 *
 * The configuration and the motion come from a header written by `hkd export-c` (make example-mujoco writes
 * build/examples/a1_trot_fast.h: sim/controller.toml scaled for A1 and sim/motions/trot_fast.toml):
 *   cc -std=c99 -I runtime_c/include -I generated -I build/examples -I <mujoco>/include -DEXPORT_HEADER=\"a1_trot_fast.h\"
 *      -DROBOT_MODEL=a1_model mujoco_loop.c build/a1/liba1_hkd.a build/libhkd_runtime.a -L<mujoco> -l:libmujoco.so.4.0.0 -lm
 *   ./mujoco_loop robots/a1/a1.xml [seconds]
 * The sensing (ground-truth state, foot forces from the contacts) is sim/closed_loop.py's. Exit status 0 when the
 * robot did not fall and every step succeeded. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#include EXPORT_HEADER

const hkd_model* ROBOT_MODEL(void);

#define FALL_HEIGHT_FRACTION 0.4 /* of the standing CoM height: below it the robot has fallen (as sim/) */
#define FALL_ATTITUDE 1.2        /* rad of roll or pitch */
#define PI 3.14159265358979323846

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct robot_ids {
  int qpos[12], dof[12], motor[12], foot_body[4], free_qpos, free_dof, floor, trunk_weld;
} robot_ids;

static int find(const mjModel* m, int type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) fprintf(stderr, "mujoco_loop: the MJCF has no %s named %s\n", type == mjOBJ_JOINT ? "joint" : "object",
                      name);
  return id;
}

static int lookup(const mjModel* m, robot_ids* ids) {
  const int free = find(m, mjOBJ_JOINT, "floating_base");
  if (free < 0) return -1;
  ids->free_qpos = m->jnt_qposadr[free];
  ids->free_dof = m->jnt_dofadr[free];
  ids->trunk_weld = m->body_weldid[m->jnt_bodyid[free]];
  ids->floor = find(m, mjOBJ_GEOM, "floor");
  for (int n = 0; n < 12; ++n) {
    char motor[128];
    const int j = find(m, mjOBJ_JOINT, export_joints[n]);
    snprintf(motor, sizeof motor, "%s_motor", export_joints[n]);
    const int a = find(m, mjOBJ_ACTUATOR, motor);
    if (j < 0 || a < 0) return -1;
    ids->qpos[n] = m->jnt_qposadr[j];
    ids->dof[n] = m->jnt_dofadr[j];
    ids->motor[n] = a;
  }
  for (int f = 0; f < 4; ++f)
    if ((ids->foot_body[f] = find(m, mjOBJ_BODY, export_feet[f])) < 0) return -1;
  return ids->floor < 0 ? -1 : 0;
}

/* R = Rz(yaw) Ry(pitch) Rx(roll), column-major. */
static void euler_to_rotation(const double* th, double* R) {
  const double cr = cos(th[0]), sr = sin(th[0]), cp = cos(th[1]), sp = sin(th[1]), cy = cos(th[2]), sy = sin(th[2]);
  const double rm[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                        sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                        -sp,     cp * sr,                cp * cr};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R[i + 3 * j] = rm[3 * i + j];
}

/* The HKD body state from the free joint (sim/estimation.py, GroundTruth), with a continuous yaw. */
static void ground_truth(const hkd_model* model, const mjData* d, const robot_ids* ids, double* yaw, hkd_sensors* s) {
  double R[9]; /* row-major */
  mju_quat2Mat(R, d->qpos + ids->free_qpos + 3);
  double th[3] = {atan2(R[7], R[8]), -asin(R[6] < -1 ? -1 : R[6] > 1 ? 1 : R[6]), atan2(R[3], R[0])};
  const double wrapped = fmod(th[2] - *yaw + PI, 2 * PI);
  th[2] = *yaw + (wrapped < 0 ? wrapped + 2 * PI : wrapped) - PI;
  *yaw = th[2];
  const double* c = model->com_in_trunk;
  const double* om = d->qvel + ids->free_dof + 3; /* body frame */
  const double cross[3] = {om[1] * c[2] - om[2] * c[1], om[2] * c[0] - om[0] * c[2], om[0] * c[1] - om[1] * c[0]};
  for (int i = 0; i < 3; ++i) {
    s->body[i] = th[i];
    s->body[3 + i] = d->qpos[ids->free_qpos + i] + R[3 * i] * c[0] + R[3 * i + 1] * c[1] + R[3 * i + 2] * c[2];
    s->body[6 + i] = om[i];
    s->body[9 + i] = d->qvel[ids->free_dof + i] + R[3 * i] * cross[0] + R[3 * i + 1] * cross[1] + R[3 * i + 2] * cross[2];
  }
  euler_to_rotation(th, s->R);
}

/* Feet, joints and the feet's normal forces (sim/contacts.py); 1 if the trunk touches the floor. */
static int sense(const mjModel* m, const mjData* d, const robot_ids* ids, hkd_sensors* s) {
  for (int f = 0; f < 4; ++f) memcpy(s->feet + 3 * f, d->xpos + 3 * ids->foot_body[f], 3 * sizeof(double));
  for (int n = 0; n < 12; ++n) {
    s->q[n] = d->qpos[ids->qpos[n]];
    s->dq[n] = d->qvel[ids->dof[n]];
  }
  int trunk = 0;
  memset(s->foot_force, 0, sizeof s->foot_force);
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact* con = &d->contact[i];
    const int g = con->geom[0] == ids->floor ? con->geom[1] : con->geom[1] == ids->floor ? con->geom[0] : -1;
    if (g < 0) continue;
    const int b = m->geom_bodyid[g];
    int foot = -1;
    for (int f = 0; f < 4; ++f)
      if (ids->foot_body[f] == b) foot = f;
    if (foot >= 0 && con->efc_address >= 0)
      s->foot_force[foot] += d->efc_force[con->efc_address]; /* elliptic cone: the first row is the normal */
    else if (foot < 0 && m->body_weldid[b] == ids->trunk_weld)
      trunk = 1;
  }
  return trunk;
}

static double commanded_vx(double t) {
  double start = 0.0;
  for (int i = 0; i < EXPORT_N_SEGMENTS; ++i) {
    if (t < start + export_segments[i].duration || i + 1 == EXPORT_N_SEGMENTS) return export_segments[i].vx;
    start += export_segments[i].duration;
  }
  return 0.0;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s ROBOT.xml [SECONDS]  (the MJCF of %s, e.g. robots/%s/%s)\n", argv[0], EXPORT_ROBOT,
            EXPORT_ROBOT, EXPORT_MJCF);
    return 2;
  }
  const double duration = argc > 2 ? atof(argv[2]) : EXPORT_DURATION;
  char error[1000] = "";
  mjModel* m = mj_loadXML(argv[1], NULL, error, sizeof error);
  if (!m) {
    fprintf(stderr, "mujoco_loop: %s: %s\n", argv[1], error);
    return 2;
  }
  m->opt.timestep = EXPORT_PHYSICS_DT;
  m->opt.cone = mjCONE_ELLIPTIC; /* as sim/closed_loop.py: no creep of stance feet */
  m->opt.impratio = 10.0;
  /* as sim/plant.py: MuJoCo's default contact time constant (0.02 s) let light feet sink centimetres */
  for (int g = 0; g < m->ngeom; ++g) m->geom_solref[mjNREF * g] = EXPORT_CONTACT_TIME_CONSTANT;
  mjData* d = mj_makeData(m);
  robot_ids ids;
  if (!(duration > 0.0) || lookup(m, &ids) != 0) return 2;

  const hkd_model* model = ROBOT_MODEL();
  hkd_controller_config cfg;
  hkd_controller_config_default(model, &cfg);
  export_config(&cfg);
  hkd_settings settings;
  hkd_settings_default(&settings);
  export_settings(&settings);
  hkd_controller* ctrl = NULL;
  hkd_mpc* mpc = NULL;
  hkd_status st = hkd_controller_new(model, &cfg, export_segments, EXPORT_N_SEGMENTS, &ctrl);
  if (st == HKD_SUCCESS) st = hkd_mpc_new(model, &settings, &mpc);
  if (st != HKD_SUCCESS) {
    fprintf(stderr, "mujoco_loop: %s\n", hkd_status_message(st));
    return 1;
  }
  /* standing at the nominal pose: the trunk placed so its CoM point is at the standing height */
  const double h0 = model->standing_height + model->com_in_trunk[2];
  for (int i = 0; i < 3; ++i) d->qpos[ids.free_qpos + i] = (i == 2 ? h0 : 0.0) - model->com_in_trunk[i];
  d->qpos[ids.free_qpos + 3] = 1.0;
  for (int n = 0; n < 12; ++n) d->qpos[ids.qpos[n]] = model->q_default[n];
  mj_forward(m, d);

  const int physics_per_tick = (int)lround(cfg.leg_dt / EXPORT_PHYSICS_DT);
  const long ticks = lround(duration / cfg.leg_dt);
  hkd_sensors s;
  hkd_commands cmd;
  memset(&s, 0, sizeof s);
  memset(&cmd, 0, sizeof cmd);
  double yaw = 0.0, t_physics = 0.0, t_replan = 0.0, t_steps = 0.0, worst_step = 0.0, err2 = 0.0, min_height = 1e9;
  double worst_replan = 0.0;
  long plain_steps = 0, failed = 0, tick = 0, replans = 0;
  double fell = -1.0;
  int trunk = 0;
  for (int f = 0; f < 4; ++f) s.foot_force[f] = model->mass * HKD_GRAVITY / 4; /* the run starts standing */
  const double wall0 = now_s();
  for (; tick < ticks; ++tick) {
    ground_truth(model, d, &ids, &yaw, &s);
    for (int f = 0; f < 4; ++f) memcpy(s.feet + 3 * f, d->xpos + 3 * ids.foot_body[f], 3 * sizeof(double));
    for (int n = 0; n < 12; ++n) {
      s.q[n] = d->qpos[ids.qpos[n]];
      s.dq[n] = d->qvel[ids.dof[n]];
    }
    const double t0 = now_s();
    st = hkd_controller_step(model, ctrl, mpc, &s, &cmd);
    const double dt_step = now_s() - t0;
    if (st != HKD_SUCCESS) {
      fprintf(stderr, "mujoco_loop: step at %.3f s: %s\n", tick * cfg.leg_dt, hkd_status_message(st));
      return 1;
    }
    if (cmd.replanned) {
      ++replans;
      t_replan += cmd.solve_time;
      if (cmd.solve_time > worst_replan) worst_replan = cmd.solve_time;
      failed += !(cmd.solve_status == HKD_SUCCESS || cmd.solve_status == HKD_MAX_ITERATIONS);
    } else {
      t_steps += dt_step;
      ++plain_steps;
      if (dt_step > worst_step) worst_step = dt_step;
    }
    for (int n = 0; n < 12; ++n) d->ctrl[ids.motor[n]] = cmd.tau[n];
    const double t1 = now_s();
    for (int k = 0; k < physics_per_tick; ++k) mj_step(m, d);
    t_physics += now_s() - t1;
    trunk = sense(m, d, &ids, &s);
    const double t = (tick + 1) * cfg.leg_dt, z = s.body[5];
    const double vx = cos(s.body[2]) * s.body[9] + sin(s.body[2]) * s.body[10]; /* heading velocity, last tick */
    err2 += (vx - commanded_vx(cmd.motion_time)) * (vx - commanded_vx(cmd.motion_time));
    if (z < min_height) min_height = z;
    if (trunk || z < FALL_HEIGHT_FRACTION * h0 || fabs(s.body[0]) > FALL_ATTITUDE || fabs(s.body[1]) > FALL_ATTITUDE) {
      fell = t;
      ++tick;
      break;
    }
  }
  const double wall = now_s() - wall0, sim_time = tick * cfg.leg_dt;
  const double bound = sim_time / (t_physics + t_replan);
  printf("%s / %s in MuJoCo %s, %.2f s simulated: %s\n", EXPORT_ROBOT, EXPORT_MOTION, mj_versionString(), sim_time,
         fell < 0 ? "no fall" : "FELL");
  if (fell >= 0) printf("  fell at %.3f s%s\n", fell, trunk ? " (trunk contact)" : "");
  printf("  forward velocity RMS error %.3f m/s, lowest CoM %.3f m (standing %.3f)\n", sqrt(err2 / (double)tick),
         min_height, h0);
  printf("  replans %ld (%ld failed): mean %.3f ms, worst %.3f ms\n", replans, failed, 1e3 * t_replan / (double)replans,
         1e3 * worst_replan);
  printf("  hkd_controller_step without a replan: mean %.2f us, worst %.2f us (%ld steps)\n",
         1e6 * t_steps / (double)plain_steps, 1e6 * worst_step, plain_steps);
  printf("  real-time factor %.2f; physics + replans alone allow %.2f: %.0f %% of that bound "
         "(physics %.3f s, replans %.3f s, the rest %.3f s of %.3f s wall)\n",
         sim_time / wall, bound, 100.0 * (sim_time / wall) / bound, t_physics, t_replan, wall - t_physics - t_replan,
         wall);
  hkd_mpc_free(mpc);
  hkd_controller_free(ctrl);
  mj_deleteData(d);
  mj_deleteModel(m);
  return fell < 0 && failed == 0 ? 0 : 1;
}
