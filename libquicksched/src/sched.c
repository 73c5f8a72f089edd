/*
 * sched.c - the scheduler's lifetime (create, reset, destroy), resources,
 * and the per-task setters and getters used between runs.
 */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

#define QS_KNOWN_FLAGS (QSCHED_FLAG_TIMERS | QSCHED_FLAG_MEASURED_COSTS)

struct qsched *qsched_create(int nr_queues, unsigned int flags) {
  if (nr_queues < 1 || (flags & ~(unsigned int)QS_KNOWN_FLAGS)) return NULL;
  if (flags & QSCHED_FLAG_MEASURED_COSTS) flags |= QSCHED_FLAG_TIMERS;
  struct qsched *s = calloc(1, sizeof(*s));
  if (!s) return NULL;
  s->flags = flags;
  s->nr_queues = nr_queues;
  s->queues = aligned_alloc(QS_CACHE_LINE, sizeof(struct qs_queue) * (size_t)nr_queues);
  if (!s->queues) goto fail_queues;
  for (int q = 0; q < nr_queues; q++) {
    if (qs_queue_init(&s->queues[q], 64) != QSCHED_OK) {
      while (q-- > 0) qs_queue_free(&s->queues[q]);
      goto fail_init;
    }
  }
  if (qs_segarray_init(&s->tasks, sizeof(struct qs_task)) != QSCHED_OK) goto fail_tasks;
  if (qs_segarray_init(&s->aux, sizeof(struct qs_aux)) != QSCHED_OK) goto fail_aux;
  if (qs_pool_init(&s->pool) != QSCHED_OK) goto fail_pool;
  atomic_init(&s->nr_tasks, 0);
  atomic_init(&s->task_slots, 0);
  s->deps_forward = true;
  atomic_init(&s->running, false);
  atomic_init(&s->run_error, QSCHED_OK);
  atomic_init(&s->nr_overflow, 0);
  atomic_init(&s->overflow_lock, false);
  s->graph_dirty = true;
  return s;

fail_pool:
  qs_segarray_free(&s->aux);
fail_aux:
  qs_segarray_free(&s->tasks);
fail_tasks:
  for (int q = 0; q < nr_queues; q++) qs_queue_free(&s->queues[q]);
fail_init:
  free(s->queues);
fail_queues:
  free(s);
  return NULL;
}

static void free_thread_states(struct qsched *s) {
  for (int i = 0; i < s->nr_thread_states; i++) {
    struct qs_thread *th = &s->threads[i];
    qs_ivec_free(&th->ready_stack);
    qs_ivec_free(&th->pend_tasks);
    qs_ivec_free(&th->pend_locks);
    qs_ivec_free(&th->pend_uses);
    qs_ivec_free(&th->pend_unlocks);
    qs_arena_free(&th->arena);
  }
  free(s->threads);
}

void qsched_destroy(struct qsched *s) {
  if (!s) return;
  qs_pool_destroy(&s->pool);
  qs_comm_free(s);
  free_thread_states(s);
  for (int q = 0; q < s->nr_queues; q++) qs_queue_free(&s->queues[q]);
  free(s->queues);
  qs_segarray_free(&s->tasks);
  qs_segarray_free(&s->aux);
  qs_arena_free(&s->data);
  free(s->res);
  qs_ivec_free(&s->dep_pairs);
  qs_ivec_free(&s->lock_pairs);
  qs_ivec_free(&s->use_pairs);
  qs_ivec_free(&s->roots);
  qs_ivec_free(&s->order);
  free(s->edge_store);
  free(s);
}

void qsched_reset(struct qsched *s) {
  if (!s || atomic_load(&s->running)) return;
  s->nr_static = 0;
  atomic_store(&s->nr_tasks, 0);
  s->nr_res = 0;
  s->nr_comm = 0;
  s->dep_pairs.n = s->lock_pairs.n = s->use_pairs.n = 0;
  qs_arena_rewind(&s->data);
  s->graph_dirty = true;
  s->deps_forward = true;
}

/* Resources are fixed during a run: running tasks may only add tasks. */
qsched_res_t qsched_addres(struct qsched *s, int owner, qsched_res_t parent) {
  if (!s) return QSCHED_ERR_INVAL;
  if (atomic_load(&s->running)) return QSCHED_ERR_RUNNING;
  if (owner != QSCHED_OWNER_NONE && (owner < 0 || owner >= s->nr_queues))
    return QSCHED_ERR_INVAL;
  if (parent != QSCHED_RES_NONE && (parent < 0 || parent >= s->nr_res))
    return QSCHED_ERR_RES;
  if (s->nr_res == s->cap_res) {
    int cap = s->cap_res ? 2 * s->cap_res : 64;
    struct qs_res *r = realloc(s->res, sizeof(*r) * (size_t)cap);
    if (!r) return QSCHED_ERR_NOMEM;
    s->res = r;
    s->cap_res = cap;
  }
  struct qs_res *r = &s->res[s->nr_res];
  atomic_init(&r->lock, 0);
  atomic_init(&r->hold, 0);
  atomic_init(&r->owner, owner);
  r->parent = parent;
  qs_drop_dynamic(s);
  return s->nr_res++;
}

int qsched_nr_tasks(const struct qsched *s) {
  return s ? atomic_load(&((struct qsched *)s)->nr_tasks) : QSCHED_ERR_INVAL;
}

int qsched_nr_resources(const struct qsched *s) {
  return s ? s->nr_res : QSCHED_ERR_INVAL;
}

/* Whether task t exists and may be changed between runs. */
static int check_static_task(struct qsched *s, qsched_task_t t) {
  if (!s) return QSCHED_ERR_INVAL;
  if (atomic_load(&s->running)) return QSCHED_ERR_RUNNING;
  if (t < 0 || t >= s->nr_static) return QSCHED_ERR_TASK;
  return QSCHED_OK;
}

int qsched_task_setskip(struct qsched *s, qsched_task_t t, int skip) {
  int err = check_static_task(s, t);
  if (err != QSCHED_OK) return err;
  struct qs_task *task = qs_task(s, t);
  if (skip)
    task->flags |= QS_TASK_SKIP;
  else
    task->flags &= ~(unsigned int)QS_TASK_SKIP;
  return QSCHED_OK;
}

int qsched_task_setcost(struct qsched *s, qsched_task_t t, int64_t cost) {
  int err = check_static_task(s, t);
  if (err != QSCHED_OK) return err;
  if (cost < 0) return QSCHED_ERR_INVAL;
  struct qs_aux *aux = qs_aux(s, t);
  if (aux->cost != cost) {
    aux->cost = cost;
    s->weights_dirty = true;
  }
  return QSCHED_OK;
}

void *qsched_task_data(struct qsched *s, qsched_task_t t) {
  if (!s || t < 0 || t >= atomic_load(&s->nr_tasks)) return NULL;
  return qs_task_data(qs_task(s, t));
}
