/* hkd_controller.h: the controller of paper Fig. 3 around the HS-DDP solver, in C: the gait schedule of a motion,
 * the touchdown clock, the state estimator, the reference generator (Sec. III-A), the plan follower (stance forces
 * of eq. 5, swing touchdown targets), the 500 Hz leg controller (Sec. III-B), all of it in one call per leg tick
 * (hkd_controller_step), and a two-thread mode with the MPC in its own thread.
 *
 * Same conventions as hkd_mpc.h: every call takes the generated model (`const hkd_model*`) and the controller data
 * (`hkd_controller*`); memory is sized once by hkd_controller_create (hkd_controller_new: one malloc); no call
 * allocates, prints or exits; errors are hkd_status codes and leave the controller as it was. Leg order FR, FL, RR,
 * RL; matrices column-major; world frame z up.
 *
 * hkd_controller_step takes a state estimate, or runs the Kalman filter itself (config.estimate_state). sim/ runs it
 * in MuJoCo and keeps the Python implementations as its test oracles (tests/test_controller_c.py).
 */
#ifndef HKD_CONTROLLER_H
#define HKD_CONTROLLER_H

#include <stddef.h>

#include "hkd_mpc.h"

#ifdef __cplusplus
extern "C" {
#endif

/* --- defaults (the reference robot of sim/controller.toml, Unitree A1; sim/config.py scales them per robot) ----- */
#define HKD_DEFAULT_SWING_HEIGHT 0.08   /* m, apex of the swing Bezier above the higher of liftoff and touchdown */
#define HKD_DEFAULT_KP_JOINT 30.0       /* swing joint PD, N m / rad */
#define HKD_DEFAULT_KD_JOINT 1.0        /* N m s / rad */
#define HKD_DEFAULT_KD_STANCE_JOINT 0.0 /* stance joint damping, N m s / rad */
#define HKD_DEFAULT_KP_LANDING 45.0     /* early landing: hold the joints at first contact, N m / rad */
#define HKD_DEFAULT_KD_LANDING 1.5      /* N m s / rad */
#define HKD_DEFAULT_USE_DDP_GAIN 1      /* stance forces with the DDP gain on the body state, eq. (5) */
#define HKD_TOUCHDOWN_MATCH_TIME 0.04   /* s: a jump's feet slow to rest in the world over its last 40 ms */
#define HKD_REACH_SPEED 0.5             /* m/s: a jump's leg whose stance begins in the air reaches down so */
#define HKD_MAX_REACH 0.01              /* s: ... until it senses the ground, for at most this long */
#define HKD_REACH_TOLERANCE 0.002       /* m: a reaching foot this close above its target's height is down */
#define HKD_DEFAULT_CONTROLLER_GROUND 0.0 /* m, flat ground height */
#define HKD_DEFAULT_MAX_LEAD 0.1        /* m, largest lead of the commanded position over the measured one */
#define HKD_DEFAULT_RAIBERT_FEEDBACK 1  /* the Raibert foothold's velocity-feedback term */
#define HKD_DEFAULT_LEG_DT 0.002        /* s: the leg controller's period (500 Hz); a replan every dt / leg_dt ticks */
#define HKD_DEFAULT_WHOLE_BODY_COM 1    /* 1: the HKD body point is the whole robot's CoM as the legs move it */

/* Numerical constants of the leg controller (the same as sim/legs.py's). */
#define HKD_RATE_DAMPING 0.01           /* m/rad: damped foot-velocity-to-joint-rate solve near the straight leg */
#define HKD_JDOT_STEP 1e-3              /* s: step of the second difference that gives a stance leg's Jdot qd */
#define HKD_IK_DAMPING 1e-6             /* m^2: damped Newton step of the swing inverse kinematics */
#define HKD_MIN_SWING_TIME 0.02         /* s: shortest swing the Bezier is stretched over */
#define HKD_EARLY_LANDING_PHASE 0.5     /* a swing foot touching down after this fraction of its swing has landed */
#define HKD_DEFAULT_STANCE_TIME 0.2     /* s: Raibert stance time of a gait without one (stand, flight) */
#define HKD_TIME_SLACK 1e-9             /* s: a segment begins at its start time up to this */
#define HKD_PHASE_SLACK 1e-9            /* phase-based contact: stance while phase < duty - this */
#define HKD_MAX_SEGMENTS 10000          /* most segments of one motion */
/* Jumps (sim/jumps.py, sim/ballistics.py) */
#define HKD_LOWEST_FRACTION 0.78        /* a landing reference stays above this fraction of the standing height */
#define HKD_MIN_STROKE 0.02             /* s: shortest push stroke or landing deceleration */
#define HKD_DIP_FALL_FRACTION 0.5       /* of g: the fastest a push's dip falls (the feet stay loaded) */
#define HKD_IK_ITERATIONS 6             /* Newton steps of the reference's first IK, from the standing pose */
#define HKD_IK_MAX_STEP 0.3             /* rad: largest joint change per IK Newton step (a trust region) */
/* Touchdown events (sim/touchdown.py) */
#define HKD_CONTACT_FORCE_FRACTION 0.1  /* of m g / 4: a foot with more normal force bears load */
#define HKD_MAX_LATE 0.1                /* s: the longest a landing waits for its touchdown */
#define HKD_MAX_EARLY 0.15              /* s: a touchdown this much before the flight's end is a landing */
#define HKD_MAX_RETIME 0.1              /* s: the largest shift of a flight's end by the ballistic estimate */
#define HKD_MAX_EARLY_TAKEOFF 0.05      /* s: feet off the ground this much before a flight's start are a take-off */

/* One segment of a motion (sim/gaits.py, Segment and its Gait): laid end to end from t = 0, the last continuing
 * after its end. A flight's apex and distance are resolved (ballistics) before it reaches C. */
typedef enum hkd_segment_kind {
  HKD_SEGMENT_PERIODIC = 0, /* phase-based gait: leg j in stance while ((t - t_phase) / period + offset_j) mod 1 <
                               duty (duty >= 1: all stance, duty <= 0: all swing) */
  HKD_SEGMENT_FIXED = 1,    /* fixed contact for the whole segment (jump push, diagonal hops) */
  HKD_SEGMENT_FLIGHT = 2    /* all four legs in the air */
} hkd_segment_kind;

typedef struct hkd_segment {
  int kind;                 /* hkd_segment_kind */
  int contact[4];           /* HKD_SEGMENT_FIXED: the contact flags (0/1) */
  double period, duty;      /* HKD_SEGMENT_PERIODIC: s (> 0), stance fraction */
  double offsets[4];        /* HKD_SEGMENT_PERIODIC: phase offset of each leg */
  double duration;          /* s, > 0 */
  double height_offset;     /* CoM height relative to standing, m */
  double vx, vy, yaw_rate;  /* commanded velocities (body heading), m/s, rad/s */
  double apex, distance;    /* HKD_SEGMENT_FLIGHT: CoM apex over standing, horizontal travel, m (0 otherwise) */
  double touchdown_offset;  /* HKD_SEGMENT_FLIGHT: CoM height offset at its touchdown, m (0: the standing height;
                             * higher where its landing needs the stroke, sim/jump_check.py absorbing_touchdowns) */
  double landing_acceleration; /* HKD_SEGMENT_FLIGHT: the largest upward CoM acceleration its landing's rise may ask,
                                * m/s^2, >= 0 (0: no limit; sim/jump_check.py, landing_acceleration) */
} hkd_segment;

/* --- state estimator (sim/estimation.py, KalmanEstimator) --------------------------------------------------------- */
/* A linear Kalman filter on s = [p, v, b, f_1 .. f_4] (21): CoM position and velocity (world), the accelerometer
 * bias, the feet (world); attitude and body rate are the IMU's. Process: p' = v, v' = a - b; a stance foot drifts by
 * HKD_FOOT_STANCE_DRIFT, a swing foot is free. Per leg: f_j - p = the kinematic foot position; for a trusted stance
 * foot also -v = its kinematic velocity and f_j,z = the ground. Trust ramps from 0 to 1 over HKD_TRUST_RAMP s of a
 * foot both scheduled and sensed on the ground; the measurement noise grows by 1 + HKD_UNTRUSTED (1 - trust). */
#define HKD_KF_NOISE_ATTITUDE 2e-3  /* rad */
#define HKD_KF_NOISE_ACCEL 0.05     /* m/s^2 */
#define HKD_KF_NOISE_KIN_POS 3e-3   /* m */
#define HKD_KF_NOISE_KIN_VEL 0.05   /* m/s */
#define HKD_KF_BIAS_MAX 0.1         /* m/s^2: the prior on the accelerometer bias */
#define HKD_FOOT_STANCE_DRIFT 1e-3  /* m / sqrt(s) */
#define HKD_FOOT_SWING_DRIFT 10.0   /* m / sqrt(s) */
#define HKD_BIAS_DRIFT 1e-3         /* m/s^2 / sqrt(s) */
#define HKD_UNTRUSTED 1e3
#define HKD_TRUST_RAMP 0.02         /* s */

enum { HKD_KF_NS = 21 };

/* The filter's state; a plain struct (no allocation), set up by hkd_estimator_reset. */
typedef struct hkd_estimator {
  double dt;                /* s, the update period */
  double s[HKD_KF_NS];      /* [p, v, b, f_1 .. f_4] */
  double P[HKD_KF_NS * HKD_KF_NS]; /* covariance, column-major */
  double in_contact_for[4]; /* s each foot has been both scheduled and sensed on the ground */
  int feet_set;             /* the feet were placed by the first update */
} hkd_estimator;

/* One update's measurements. */
typedef struct hkd_estimator_input {
  double attitude[3];       /* roll, pitch, yaw (the IMU's attitude estimate) */
  double body_rate[3];      /* gyro, body frame */
  double accel_world[3];    /* CoM acceleration, world frame, gravity removed (with the sensor's bias) */
  double foot_position[12]; /* (4x3) foot - CoM, world, from the leg kinematics */
  double foot_velocity[12]; /* (4x3) foot velocity - CoM velocity, world */
  int contact[4];           /* scheduled contact (0/1) */
  int touching[4];          /* sensed contact (0/1) */
} hkd_estimator_input;

/* Where hkd_controller_step's state estimate comes from (config.estimate_state). */
typedef enum hkd_estimate_mode {
  HKD_ESTIMATE_OFF = 0,      /* hkd_sensors.body and R are the caller's estimate */
  HKD_ESTIMATE_KF = 1,       /* the Kalman filter on the sensors' IMU and the caller's foot kinematics
                                (hkd_sensors.foot_position, foot_velocity); the world feet are the estimate's,
                                p + foot_position (hkd_sensors.feet is ignored) */
  HKD_ESTIMATE_KF_ENCODERS = 2 /* the Kalman filter on the IMU and the joint encoders: the step computes the foot
                                  kinematics from attitude, body_rate, q and dq (the generated foot_kinematics) and
                                  the world feet from its estimate; hkd_sensors.feet, foot_position and foot_velocity
                                  are ignored. What a robot has: IMU, encoders, foot force. */
} hkd_estimate_mode;

/* The controller's configuration; hkd_controller_config_default fills it for a model. */
typedef struct hkd_controller_config {
  double swing_height;      /* m (HKD_DEFAULT_SWING_HEIGHT) */
  double kp_joint[3], kd_joint[3];   /* swing joint PD per joint (abad, hip, knee) */
  double kd_stance_joint[3];         /* stance joint damping */
  double kp_landing[3], kd_landing[3]; /* early-landing hold */
  double ik_lower[12], ik_upper[12]; /* (4x3) joint limits of the swing IK: the model's, with the knee kept on its
                                        standing side of straight (sim/legs.py, knee_branch_limits) */
  int use_ddp_gain;         /* 0/1 (HKD_DEFAULT_USE_DDP_GAIN) */
  double ground;            /* m (HKD_DEFAULT_CONTROLLER_GROUND) */
  int N;                    /* reference horizon steps, as the solver's (HKD_DEFAULT_N) */
  double dt;                /* s, as the solver's (HKD_DEFAULT_DT) */
  double max_lead;          /* m (HKD_DEFAULT_MAX_LEAD) */
  int raibert_feedback;     /* 0/1 (HKD_DEFAULT_RAIBERT_FEEDBACK) */
  double leg_dt;            /* s, hkd_controller_step's period (HKD_DEFAULT_LEG_DT); dt must be a multiple */
  double w[HKD_NW];         /* the MPC's running weights (hkd_model.h layout; 0 by default: give sim/controller.toml's) */
  double w_terminal[HKD_NWT]; /* its terminal weights */
  int estimate_state;       /* hkd_estimate_mode (HKD_ESTIMATE_OFF) */
  int whole_body_com;       /* 0/1 (HKD_DEFAULT_WHOLE_BODY_COM): the step moves the estimate's body point, the trunk
                               point where the CoM is when standing, to the whole robot's CoM, by the generated
                               com_offset(q); hkd_commands.body is then that CoM state */
} hkd_controller_config;

/* What a robot's main loop gives hkd_controller_step at each leg tick. */
typedef struct hkd_sensors {
  double body[12];          /* state estimate [theta, p, omega (body), v] */
  double R[9];              /* world-from-body rotation of the estimate, column-major */
  double feet[12];          /* (4x3) foot-sphere centres, world (HKD_ESTIMATE_OFF only) */
  double q[12], dq[12];     /* joint angles, rates */
  double foot_force[4];     /* normal force on each foot, N (a foot sensor; contact above
                               HKD_CONTACT_FORCE_FRACTION of m g / 4) */
  /* with config.estimate_state (body and R are then ignored, and come back in hkd_commands): */
  double attitude[3];       /* roll, pitch, yaw of the IMU's attitude estimate */
  double body_rate[3];      /* gyro, body frame */
  double accel_world[3];    /* CoM acceleration, world, gravity removed */
  double foot_position[12]; /* (4x3) foot - CoM, world, from the leg kinematics (HKD_ESTIMATE_KF only) */
  double foot_velocity[12]; /* (4x3) foot velocity - CoM velocity, world (HKD_ESTIMATE_KF only) */
} hkd_sensors;

/* What hkd_controller_step gives back. */
typedef struct hkd_commands {
  double tau[12];           /* joint torques, within the model's limits */
  double motion_time;       /* s, the motion's clock after the touchdown events */
  int contact[4];           /* scheduled contact at motion_time */
  int touching[4];          /* sensed contact */
  int event;                /* hkd_touchdown_event of this tick */
  double event_shift;       /* s, its shift of the motion time */
  int replanned;            /* 1 if this step ran a replan */
  int solve_status;         /* hkd_status of the last replan */
  int iterations;           /* its DDP iterations */
  double solve_time, cost, max_violation; /* its wall time (s), cost and touchdown violation (m) */
  int failed_replans;       /* consecutive failed replans (the plan in use is older) */
  double plan_age;          /* s from the plan in use's first node to motion_time */
  double body[12];          /* the state estimate the step used (config.estimate_state), else the sensors' */
} hkd_commands;

/* What the leg controller reads at one tick. */
typedef struct hkd_leg_sensors {
  double t;                 /* motion time, s */
  double body[12];          /* state estimate [theta, p, omega (body), v] */
  double R[9];              /* world-from-body rotation of the estimate, column-major */
  double feet[12];          /* (4x3) foot-sphere centres, world */
  double q[12], dq[12];     /* joint angles, rates */
  int contact[4];           /* scheduled contact (0/1) */
  int touching[4];          /* sensed contact (0/1) after the last physics step */
} hkd_leg_sensors;

typedef struct hkd_controller hkd_controller;

/* Defaults for `model`: the HKD_DEFAULT_* gains and the model's joint limits as the IK limits. */
HKD_API void hkd_controller_config_default(const hkd_model* model, hkd_controller_config* config);
/* Bytes for one controller with a motion of n_segments (0 if the arguments are invalid). */
HKD_API size_t hkd_controller_memory_size(const hkd_model* model, const hkd_controller_config* config,
                                          int n_segments);
/* Lay a controller out in a caller buffer (any address); the segments are checked and copied:
 * HKD_ERR_BAD_MOTION names nothing but refuses a kind, flag, period or duration out of range. */
HKD_API hkd_status hkd_controller_create(const hkd_model* model, const hkd_controller_config* config,
                                         const hkd_segment* segments, int n_segments, void* buffer, size_t size,
                                         hkd_controller** out);
HKD_API hkd_status hkd_controller_new(const hkd_model* model, const hkd_controller_config* config,
                                      const hkd_segment* segments, int n_segments, hkd_controller** out);
HKD_API void hkd_controller_free(hkd_controller* controller);

/* --- gait schedule (sim/gaits.py, Motion) ------------------------------------------------------------------------ */
/* Index of the segment active at motion time t (the first before 0, the last after the end). */
HKD_API int hkd_controller_segment_index(const hkd_controller* controller, double t);
/* Scheduled contact (4 flags) at time t. */
HKD_API hkd_status hkd_controller_contact(const hkd_model* model, const hkd_controller* controller, double t,
                                          int* contact);
/* contacts: n_nodes x 4 flags of the steps t0 + k dt, each sampled at its middle. */
HKD_API hkd_status hkd_controller_schedule(const hkd_model* model, const hkd_controller* controller, double t0,
                                           int n_nodes, double dt, int* contacts);
/* Nominal stance time (s) of the gait at t, for the Raibert foothold. */
HKD_API double hkd_controller_stance_time(const hkd_controller* controller, double t);
/* (4x3) the foot-sphere centres of the standing pose relative to the CoM, centred under it (the reference's
 * nominal footholds). */
HKD_API const double* hkd_controller_nominal_footholds(const hkd_controller* controller);

/* --- plan follower (sim/hkd_mpc.py) ------------------------------------------------------------------------------ */
/* lambda (12, world) = lambda*_k + K_lambda,B,k (x_B - x*_B(t)) (eq. 5) at the plan's step k of time t, with
 * x*_B(t) the plan's body state at t (linear between nodes k and k + 1, as explicit Euler integrates it); without
 * the gain when config.use_ddp_gain is 0. body: the body estimate (12). */
HKD_API hkd_status hkd_controller_stance_forces(const hkd_model* model, const hkd_controller* controller,
                                                const hkd_plan* plan, double t, const double* body, double* lambda);
/* targets (4x3): each leg's foothold at its next touchdown inside the plan (the post-reset state), beyond it the
 * Raibert foothold of its hip at the horizon's end; remaining (4): s until that touchdown. x: the HKD state (24). */
HKD_API hkd_status hkd_controller_swing_targets(const hkd_model* model, const hkd_controller* controller,
                                                const hkd_plan* plan, double t, const double* x, double* targets,
                                                double* remaining);

/* --- touchdown events (sim/touchdown.py): the motion's clock follows what the robot senses ----------------------- */
typedef enum hkd_touchdown_event {
  HKD_EVENT_NONE = 0,
  HKD_EVENT_EARLY_TOUCHDOWN = 1, /* a foot bears load while the CoM falls in a flight: the landing starts now */
  HKD_EVENT_LATE_TOUCHDOWN = 2,  /* the landing is due but no foot bears load yet: the clock waits (<= MAX_LATE) */
  HKD_EVENT_EARLY_TAKEOFF = 3    /* no foot bears load while the CoM rises in a flight's push: the flight starts */
} hkd_touchdown_event;

/* Advance the motion time by dt (s) with the measured body state (12) and sensed contact (4 flags): in a flight
 * each tick re-times its end from the measured free fall (never backwards, at most HKD_MAX_RETIME each way); an
 * early or late touchdown re-times the landing, an early take-off the flight's start. Writes the new motion time,
 * the event of this tick and its shift of the motion time (s). The clock starts at 0 at create. */
HKD_API hkd_status hkd_controller_clock_update(const hkd_model* model, hkd_controller* controller, double dt,
                                               const double* body, const int* touching, double* motion_time,
                                               int* event, double* shift);
/* 1 per foot whose normal force (4, N) exceeds HKD_CONTACT_FORCE_FRACTION of its share of m g (a force sensor). */
HKD_API hkd_status hkd_controller_sensed_contact(const hkd_model* model, const double* normal_force, int* touching);

/* --- reference generator (sim/reference.py, Sec. III-A) -------------------------------------------------------- */
/* The horizon from t0 for the measured HKD state x (24): contacts (N+1) x 4 and refs (N+1) x HKD_NREF:
 * - body: per segment its height and velocities, except around a flight, whose push, ballistic arc and landing
 *   follow from physics (sim/jumps.py), the height integrated as the plan's explicit Euler step does; yaw from the
 *   measured one; x, y from the commanded position (at most max_lead ahead of the measured one);
 * - swing joints at the standing pose; stance footholds from the Raibert heuristic (a stance leg keeps its foot);
 * - GRFs: eq. (4) plus in a jump the force its reference accelerates with;
 * - stance torque maps J^T R^T at the IK of each foothold (warm-started from the last call).
 * Call once per replan in time order; an earlier t0 restarts the commanded position and the IK. */
HKD_API hkd_status hkd_controller_references(const hkd_model* model, hkd_controller* controller, double t0,
                                             const double* x, int* contacts, double* refs);

/* --- the whole controller, one call per leg tick (sim/closed_loop.py's loop) -------------------------------------- */
/* One leg tick: the touchdown clock (from the previous tick's body and this tick's foot forces), the schedule, the
 * HKD state (a swing leg's y from the plan in use), a replan with `mpc` every dt / leg_dt ticks (the first one
 * hkd_mpc_init, to convergence; mpc must have the controller's N and dt), the stance forces, swing targets and
 * the leg torques. A failed replan keeps the plan in use (commands report it); a failed first solve, or an input
 * error, returns its status with commands untouched. */
HKD_API hkd_status hkd_controller_step(const hkd_model* model, hkd_controller* controller, hkd_mpc* mpc,
                                       const hkd_sensors* sensors, hkd_commands* commands);
/* The references (N+1) x HKD_NREF and contacts (N+1) x 4 of hkd_controller_step's last replan (for logs). */
HKD_API const double* hkd_controller_step_references(const hkd_controller* controller);
HKD_API const int* hkd_controller_step_contacts(const hkd_controller* controller);
/* body [theta, p, omega (body axes), v] (12) with its point moved from the trunk point (where the whole robot's CoM
 * is when standing) to the whole robot's CoM at joint angles q and rates dq (12 each), R world-from-body (9,
 * column-major): p += R c(q), v += R (omega x c + dc/dq dq), by the generated com_offset. What hkd_controller_step
 * does with config.whole_body_com. It uses the leg thread's workspace: call it from that thread (as the step). */
HKD_API hkd_status hkd_controller_whole_body_com(const hkd_model* model, const hkd_controller* controller,
                                                 const double* R, const double* q, const double* dq, double* body);
/* With config.estimate_state: start the controller's Kalman filter from CoM position p and velocity v (3 each);
 * until then hkd_controller_step returns HKD_ERR_NOT_INITIALIZED. */
HKD_API hkd_status hkd_controller_start_estimate(hkd_controller* controller, const double* p, const double* v);
/* The filter hkd_controller_step runs (its state, for logs and tests). */
HKD_API const hkd_estimator* hkd_controller_estimator(const hkd_controller* controller);
/* Restart the motion from t = 0 (clock, references, legs, plan); the solver is re-initialised at the next step. */
HKD_API void hkd_controller_restart(hkd_controller* controller);

/* --- state estimator (functions) ------------------------------------------------------------------------------ */
/* Start from CoM position p (3) and velocity v (3), zero bias; the feet are placed at the first update. */
HKD_API hkd_status hkd_estimator_reset(hkd_estimator* estimator, double dt, const double* p, const double* v);
/* Predict over dt and update; body (12) = [attitude, p, body rate, v], R (9, column-major) from the attitude. On an
 * error the estimator and the outputs are unchanged. */
HKD_API hkd_status hkd_estimator_update(const hkd_model* model, hkd_estimator* estimator,
                                        const hkd_estimator_input* input, double* body, double* R);

/* --- two-thread mode: the MPC in its own thread ------------------------------------------------------------------ */
/* hkd_async runs the reference generator and the solver in a thread of its own (POSIX threads); the leg loop calls
 * hkd_controller_step_async at the leg rate and never waits for it: a replan that is due is posted to the thread
 * (the newest request replaces one not yet taken), and each new plan reaches the leg loop through a lock-free
 * triple buffer. commands.plan_age says how old the plan in use is; commands.replanned marks a posted request and
 * the solve facts are those of the last finished replan. The controller and the solver belong to the hkd_async
 * until hkd_async_free (no other call on them meanwhile). Until the first plan arrives, the step returns
 * HKD_ERR_NOT_INITIALIZED and the motion has not started (its clock stays at 0). */
typedef struct hkd_async hkd_async;
/* Bytes for the two-thread mode of a controller of horizon N (0 if invalid). */
HKD_API size_t hkd_async_memory_size(const hkd_model* model, const hkd_controller* controller);
/* In a caller buffer of hkd_async_memory_size() bytes (any address; the library's one allocation stays in
 * hkd_alloc.c, so that linking the solver alone needs no -pthread); starts the MPC thread (HKD_ERR_OUT_OF_MEMORY if
 * it cannot be started). Link with -pthread. */
HKD_API hkd_status hkd_async_create(const hkd_model* model, hkd_controller* controller, hkd_mpc* mpc, void* buffer,
                                    size_t size, hkd_async** out);
/* Stops and joins the MPC thread (after its current solve); the buffer is then the caller's again. */
HKD_API void hkd_async_stop(hkd_async* async);
HKD_API hkd_status hkd_controller_step_async(const hkd_model* model, hkd_async* async, const hkd_sensors* sensors,
                                             hkd_commands* commands);

/* --- leg controller (sim/legs.py, Sec. III-B) -------------------------------------------------------------------- */
/* Joint torques tau (12) at one leg tick: stance tau = -J^T R^T lambda - kd dq; swing: a cubic Bezier from the
 * liftoff point to targets (4x3) over swing_times (4, the duration of a swing that starts now), IK through the
 * generated leg_kinematics and joint PD; an early landing holds its joints; clipped to the model's torque limits.
 * Keeps each swing's state; on an error tau and that state are untouched. */
HKD_API hkd_status hkd_controller_leg_torques(const hkd_model* model, hkd_controller* controller,
                                              const hkd_leg_sensors* sensors, const double* lambda,
                                              const double* targets, const double* swing_times, double* tau);
/* Forget the swing states (every leg in stance, as at create). */
HKD_API void hkd_controller_reset_legs(hkd_controller* controller);
/* Forget the reference's commanded position and IK warm start (as at create). */
HKD_API void hkd_controller_reset_references(hkd_controller* controller);

#ifdef __cplusplus
}
#endif
#endif /* HKD_CONTROLLER_H */
