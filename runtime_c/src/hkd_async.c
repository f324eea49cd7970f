/* hkd_async.c: the two-thread mode. The MPC thread runs the planning side of hkd_controller_step (references and
 * the solve); the leg loop runs the leg side (clock, state, stance forces, swing, torques) and never blocks on it:
 * requests go through a mutex the leg loop only try-locks, plans come back through a triple buffer of three plan
 * copies whose "ready" index the two sides exchange atomically (GCC/Clang __atomic builtins). */
#define _POSIX_C_SOURCE 200112L
#include <pthread.h>
#include <stdint.h>
#include <string.h>

#include "hkd_controller_internal.h"

#if !defined(__GNUC__)
#error "hkd_async.c needs the GCC/Clang __atomic builtins"
#endif

enum { ALIGN = 64, FRESH = 4 }; /* ready = buffer index | FRESH when the MPC thread published a plan not yet taken */

typedef struct plan_buffer {
  hkd_plan plan; /* points into the arrays below */
  int* contacts;
  double *X, *U, *K;
} plan_buffer;

struct hkd_async {
  const hkd_model* model;
  hkd_controller* controller;
  hkd_mpc* mpc;
  pthread_t thread;
  pthread_mutex_t lock; /* guards the request and the facts */
  pthread_cond_t wake;
  int started, stop;
  /* request, leg -> MPC (under lock) */
  int has_request;
  double request_t, request_x[HKD_NX];
  /* facts of the last finished solve, MPC -> leg (under lock) */
  hkd_commands facts;
  int failed_replans;
  /* plans, MPC -> leg: buffers[front] is the leg loop's, buffers[back] the MPC thread's, `ready` shared */
  plan_buffer buffers[3];
  int front, back, ready;
  int front_valid, pending;  /* leg side: a plan is in use; a due request could not be posted yet */
  hkd_commands last_facts;   /* leg side: the facts as last read */
};

static size_t round_up(size_t n) { return (n + ALIGN - 1) / ALIGN * ALIGN; }

static size_t plan_bytes(int N) {
  const size_t n = (size_t)N;
  return round_up(sizeof(int) * HKD_NLEG * (n + 1)) + round_up(sizeof(double) * HKD_NX * (n + 1)) +
         round_up(sizeof(double) * HKD_NU * n) + round_up(sizeof(double) * HKD_NU * HKD_NX * n);
}

size_t hkd_async_memory_size(const hkd_model* model, const hkd_controller* controller) {
  if (!model || !controller || model != controller->model) return 0;
  return round_up(sizeof(hkd_async)) + 3 * plan_bytes(controller->config.N) + ALIGN;
}

/* Copy the solver's published plan into buffer b. */
static void copy_plan(const hkd_plan* p, plan_buffer* b) {
  const size_t N = (size_t)p->N;
  memcpy(b->contacts, p->contacts, sizeof(int) * HKD_NLEG * (N + 1));
  memcpy(b->X, p->X, sizeof(double) * HKD_NX * (N + 1));
  memcpy(b->U, p->U, sizeof(double) * HKD_NU * N);
  memcpy(b->K, p->K, sizeof(double) * HKD_NU * HKD_NX * N);
  b->plan.N = p->N;
  b->plan.dt = p->dt;
  b->plan.t0 = p->t0;
}

static void* mpc_thread(void* arg) {
  hkd_async* a = (hkd_async*)arg;
  pthread_mutex_lock(&a->lock);
  for (;;) {
    while (!a->has_request && !a->stop) pthread_cond_wait(&a->wake, &a->lock);
    if (a->stop) break;
    double x[HKD_NX];
    const double t = a->request_t;
    memcpy(x, a->request_x, sizeof x);
    a->has_request = 0;
    pthread_mutex_unlock(&a->lock);

    hkd_commands facts;
    memset(&facts, 0, sizeof facts);
    const hkd_status st = hkd_step_replan(a->model, a->controller, a->mpc, t, x, &facts);
    hkd_plan p;
    if ((st == HKD_SUCCESS || st == HKD_MAX_ITERATIONS) && hkd_mpc_get_plan(a->model, a->mpc, &p) == HKD_SUCCESS) {
      copy_plan(&p, &a->buffers[a->back]);
      a->back = __atomic_exchange_n(&a->ready, a->back | FRESH, __ATOMIC_ACQ_REL) & 3; /* publish */
    }
    pthread_mutex_lock(&a->lock);
    a->facts = facts;
    a->failed_replans = a->controller->failed_replans;
  }
  pthread_mutex_unlock(&a->lock);
  return NULL;
}

hkd_status hkd_async_create(const hkd_model* model, hkd_controller* controller, hkd_mpc* mpc, void* buffer,
                            size_t size, hkd_async** out) {
  if (!model || !controller || !mpc || !buffer || !out) return HKD_ERR_NULL_ARGUMENT;
  if (model != controller->model) return HKD_ERR_MODEL_MISMATCH;
  const hkd_settings* st = hkd_mpc_settings(mpc);
  if (!st || st->N != controller->config.N || st->dt != controller->config.dt) return HKD_ERR_INVALID_SETTINGS;
  if (size < hkd_async_memory_size(model, controller)) return HKD_ERR_BUFFER_TOO_SMALL;
  char* base = (char*)(((uintptr_t)buffer + ALIGN - 1) / ALIGN * ALIGN);
  hkd_async* a = (hkd_async*)base;
  memset(a, 0, sizeof *a);
  a->model = model;
  a->controller = controller;
  a->mpc = mpc;
  const size_t N = (size_t)controller->config.N;
  char* at = base + round_up(sizeof(hkd_async));
  for (int i = 0; i < 3; ++i) {
    plan_buffer* b = &a->buffers[i];
    b->contacts = (int*)at;
    at += round_up(sizeof(int) * HKD_NLEG * (N + 1));
    b->X = (double*)at;
    at += round_up(sizeof(double) * HKD_NX * (N + 1));
    b->U = (double*)at;
    at += round_up(sizeof(double) * HKD_NU * N);
    b->K = (double*)at;
    at += round_up(sizeof(double) * HKD_NU * HKD_NX * N);
    b->plan.contacts = b->contacts;
    b->plan.X = b->X;
    b->plan.U = b->U;
    b->plan.K = b->K;
  }
  a->front = 0;
  a->ready = 1;
  a->back = 2;
  hkd_controller_restart(controller);
  if (pthread_mutex_init(&a->lock, NULL) != 0) return HKD_ERR_OUT_OF_MEMORY;
  if (pthread_cond_init(&a->wake, NULL) != 0) {
    pthread_mutex_destroy(&a->lock);
    return HKD_ERR_OUT_OF_MEMORY;
  }
  if (pthread_create(&a->thread, NULL, mpc_thread, a) != 0) {
    pthread_cond_destroy(&a->wake);
    pthread_mutex_destroy(&a->lock);
    return HKD_ERR_OUT_OF_MEMORY;
  }
  a->started = 1;
  *out = a;
  return HKD_SUCCESS;
}

void hkd_async_stop(hkd_async* a) {
  if (!a || !a->started) return;
  pthread_mutex_lock(&a->lock);
  a->stop = 1;
  pthread_cond_signal(&a->wake);
  pthread_mutex_unlock(&a->lock);
  pthread_join(a->thread, NULL);
  pthread_cond_destroy(&a->wake);
  pthread_mutex_destroy(&a->lock);
  a->started = 0;
}

/* Post a replan request without waiting: 0 if the lock was busy (the caller retries next tick). Reads the facts of
 * the last finished solve while it holds the lock. */
static int post_request(hkd_async* a, double t, const double* x) {
  if (pthread_mutex_trylock(&a->lock) != 0) return 0;
  a->request_t = t;
  memcpy(a->request_x, x, sizeof a->request_x);
  a->has_request = 1;
  a->last_facts = a->facts;
  a->last_facts.failed_replans = a->failed_replans;
  pthread_cond_signal(&a->wake);
  pthread_mutex_unlock(&a->lock);
  return 1;
}

hkd_status hkd_controller_step_async(const hkd_model* model, hkd_async* a, const hkd_sensors* sensors,
                                     hkd_commands* commands) {
  if (!model || !a || !sensors || !commands) return HKD_ERR_NULL_ARGUMENT;
  if (!a->started) return HKD_ERR_NOT_INITIALIZED;
  hkd_controller* c = a->controller;
  const hkd_status checked = hkd_step_check(model, c, a->mpc, sensors);
  if (checked != HKD_SUCCESS) return checked;
  if (__atomic_load_n(&a->ready, __ATOMIC_ACQUIRE) & FRESH) { /* take the newest plan */
    a->front = __atomic_exchange_n(&a->ready, a->front, __ATOMIC_ACQ_REL) & 3;
    a->front_valid = 1;
  }
  hkd_commands out;
  memset(&out, 0, sizeof out);
  const double t = hkd_step_begin(model, c, sensors, &out);
  hkd_sensors measured = *sensors;
  double leg_body[12];
  const hkd_status estimated = hkd_step_estimate(model, c, &out, &measured, leg_body);
  if (estimated != HKD_SUCCESS) return estimated;
  sensors = &measured;
  const hkd_plan* plan = a->front_valid ? &a->buffers[a->front].plan : NULL;
  double x[HKD_NX];
  int first[HKD_NLEG];
  hkd_first_step_contact(model, c, t, first);
  hkd_model_state(sensors, first, plan, t, x);
  if (hkd_step_replan_due(c) || a->pending) {
    const int posted = post_request(a, t, x);
    a->pending = !posted;
    out.replanned = posted;
  }
  if (!plan) return HKD_ERR_NOT_INITIALIZED; /* tick 0 again next call: its request repeats until a plan is there */
  const hkd_status st = hkd_step_finish(model, c, plan, t, sensors, leg_body, x, &out);
  if (st != HKD_SUCCESS) return st;
  out.solve_status = a->last_facts.solve_status;
  out.iterations = a->last_facts.iterations;
  out.solve_time = a->last_facts.solve_time;
  out.cost = a->last_facts.cost;
  out.max_violation = a->last_facts.max_violation;
  out.failed_replans = a->last_facts.failed_replans;
  *commands = out;
  return HKD_SUCCESS;
}
