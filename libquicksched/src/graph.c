/*
 * graph.c - adding tasks and their edges (locks, uses, unlocks).
 *
 * Outside a run, edges are appended to flat (task, x) lists in O(1) and
 * turned into per-task arrays by prepare.c; no locks are taken, so building
 * costs a few nanoseconds per call (the API is not meant to be called from
 * several threads at once outside a run).
 *
 * Inside a run, a running task may add tasks: they are "pending" and owned
 * by the calling thread until the creating task returns, when
 * qs_commit_dynamic gives them their arrays and weights and releases them.
 * Their dependencies may only point to tasks created later by the same task
 * or to tasks that are not yet ready, which rules out cycles by construction.
 */
#include "internal.h"

#include <limits.h>
#include <string.h>

static pthread_mutex_t dynamic_id_lock = PTHREAD_MUTEX_INITIALIZER;

/* Copy size bytes (at most QS_INLINE_PAYLOAD) to dst: the sizes of an int
 * and of a pointer as fixed-size copies, which compile to one move. */
static inline void copy_small(unsigned char *dst, const void *src, size_t size) {
  if (size == 8)
    memcpy(dst, src, 8);
  else if (size == 4)
    memcpy(dst, src, 4);
  else
    memcpy(dst, src, size);
}

/* *big_copy: a copy in a of a payload too large for the task itself, or
 * NULL for one the task keeps; QSCHED_ERR_NOMEM when a has no room. */
static int copy_big_payload(struct qs_arena *a, const void *data, size_t size,
                            void **big_copy) {
  *big_copy = NULL;
  if (size <= QS_INLINE_PAYLOAD) return QSCHED_OK;
  if (!(*big_copy = qs_arena_alloc(a, size))) return QSCHED_ERR_NOMEM;
  memcpy(*big_copy, data, size);
  return QSCHED_OK;
}

/* Task id gets its fields and its payload: in itself when small, else
 * big_copy (copy_big_payload's). */
static inline struct qs_task *init_task(struct qsched *s, int id, int type, unsigned int flags,
                                        const void *data, size_t size, void *big_copy,
                                        int64_t cost) {
  struct qs_task *t = qs_task(s, id);
  t->payload.ptr = big_copy;
  if (size && size <= QS_INLINE_PAYLOAD) {
    copy_small(t->payload.bytes, data, size);
    flags |= QS_TASK_INLINE;
  }
  t->type = type;
  t->flags = flags;
  atomic_init(&t->wait, 0);
  t->wait_init = 0;
  t->nr_unlocks = t->nr_locks = t->nr_uses = 0;
  t->thread = -1;
  atomic_init(&t->first_queue, -1);
  t->weight = cost;
  t->edges = NULL;
  qs_aux(s, id)->cost = cost;
  return t;
}

/* Static task id (whose slot exists) is filled in and counted. */
static inline qsched_task_t add_static_task_at(struct qsched *s, int id, int type,
                                               unsigned int flags, const void *data,
                                               size_t size, void *big_copy, int64_t cost) {
  init_task(s, id, type, flags, data, size, big_copy, cost);
  s->nr_static = id + 1;
  atomic_store_explicit(&s->nr_tasks, id + 1, memory_order_relaxed);
  s->graph_dirty = true;
  if (qs_is_comm_type(type)) s->nr_comm++;
  return id;
}

/* A task with a payload for the arena, or the first of a storage segment:
 * out of line, so that the common case saves no registers for these calls. */
static __attribute__((noinline)) qsched_task_t add_static_task_slow(
    struct qsched *s, int id, int type, unsigned int flags, const void *data, size_t size,
    int64_t cost) {
  void *big_copy;
  if (qs_ensure_task_slot(s, id) != QSCHED_OK ||
      copy_big_payload(&s->data, data, size, &big_copy) != QSCHED_OK)
    return QSCHED_ERR_NOMEM;
  return add_static_task_at(s, id, type, flags, data, size, big_copy, cost);
}

static inline qsched_task_t add_static_task(struct qsched *s, int type, unsigned int flags,
                                            const void *data, size_t size, int64_t cost) {
  qs_drop_dynamic(s);
  int id = s->nr_static;
  if (id == INT_MAX) return QSCHED_ERR_NOMEM;
  if (size > QS_INLINE_PAYLOAD || id >= atomic_load_explicit(&s->task_slots, memory_order_acquire))
    return add_static_task_slow(s, id, type, flags, data, size, cost);
  return add_static_task_at(s, id, type, flags, data, size, NULL, cost);
}

static qsched_task_t add_dynamic_task(struct qsched *s, struct qs_thread *th, int type,
                                      unsigned int flags, const void *data,
                                      size_t size, int64_t cost) {
  void *big_copy;
  if (copy_big_payload(&th->arena, data, size, &big_copy) != QSCHED_OK)
    return QSCHED_ERR_NOMEM;
  if (qs_ivec_reserve(&th->pend_tasks, th->pend_tasks.n + 1) != QSCHED_OK)
    return QSCHED_ERR_NOMEM;
  pthread_mutex_lock(&dynamic_id_lock);
  int id = atomic_load(&s->nr_tasks);
  int err = id == INT_MAX ? QSCHED_ERR_NOMEM : qs_ensure_task_slot(s, id);
  if (err == QSCHED_OK) atomic_store(&s->nr_tasks, id + 1);
  pthread_mutex_unlock(&dynamic_id_lock);
  if (err != QSCHED_OK) return err;
  struct qs_task *t = init_task(s, id, type, flags | QS_TASK_DYNAMIC | QS_TASK_PENDING, data,
                                size, big_copy, cost);
  t->thread = th->id;
  t->weight = th->pend_tasks.n;
  qs_ivec_push(&th->pend_tasks, id);
  return id;
}

/* During a run, only a running task may add tasks (not MPI ones).  Not
 * inlined, like add_running_unlock below. */
static __attribute__((noinline)) qsched_task_t add_running_task(struct qsched *s, int type,
                                                                unsigned int flags,
                                                                const void *data, size_t size,
                                                                int64_t cost) {
  struct qs_thread *th = qs_current_thread(s);
  if (!th || qs_is_comm_type(type)) return QSCHED_ERR_RUNNING;
  return add_dynamic_task(s, th, type, flags, data, size, cost);
}

static inline qsched_task_t add_task(struct qsched *s, int type, unsigned int flags,
                                     const void *data, size_t size, int64_t cost) {
  if (!s || cost < 0 || (flags & ~(unsigned int)QSCHED_TASK_SKIP) || (size && !data))
    return QSCHED_ERR_INVAL;
  if (atomic_load(&s->running)) return add_running_task(s, type, flags, data, size, cost);
  return add_static_task(s, type, flags, data, size, cost);
}

qsched_task_t qs_addtask_any(struct qsched *s, int type, unsigned int flags,
                             const void *data, size_t size, int64_t cost) {
  return add_task(s, type, flags, data, size, cost);
}

qsched_task_t qsched_addtask(struct qsched *s, int type, unsigned int flags,
                             const void *data, size_t data_size, int64_t cost) {
  if (type < 0) return QSCHED_ERR_INVAL;
  return add_task(s, type, flags, data, data_size, cost);
}

static bool is_own_pending(const struct qs_task *task, const struct qs_thread *th) {
  return (task->flags & QS_TASK_PENDING) && task->thread == th->id;
}

/* During a run: is t a pending task created by the task running on th?
 * Sets *index to its place in th's pending list. */
static int check_own_pending(struct qsched *s, struct qs_thread *th, qsched_task_t t,
                             int *index) {
  if (t < 0 || t >= atomic_load(&s->nr_tasks)) return QSCHED_ERR_TASK;
  const struct qs_task *task = qs_task(s, t);
  if (!is_own_pending(task, th)) return QSCHED_ERR_RUNNING;
  *index = (int)task->weight;
  return QSCHED_OK;
}

/* Shared by addlock and adduse: record the pair (t, r) in the static list or
 * in the calling thread's pending list. */
static int add_resource_edge(struct qsched *s, qsched_task_t t, qsched_res_t r,
                             struct qs_ivec *static_pairs, size_t pending_offset) {
  if (!s) return QSCHED_ERR_INVAL;
  if (!atomic_load(&s->running)) {
    if (t < 0 || t >= s->nr_static) return QSCHED_ERR_TASK;
    if (r < 0 || r >= s->nr_res) return QSCHED_ERR_RES;
    qs_drop_dynamic(s);
    s->graph_dirty = true;
    return qs_ivec_push2(static_pairs, t, r);
  }
  struct qs_thread *th = qs_current_thread(s);
  if (!th) return QSCHED_ERR_RUNNING;
  int index;
  int err = check_own_pending(s, th, t, &index);
  if (err != QSCHED_OK) return err;
  if (r < 0 || r >= s->nr_res) return QSCHED_ERR_RES;
  struct qs_ivec *pairs = (struct qs_ivec *)((char *)th + pending_offset);
  return qs_ivec_push2(pairs, index, r);
}

int qsched_addlock(struct qsched *s, qsched_task_t t, qsched_res_t r) {
  return add_resource_edge(s, t, r, s ? &s->lock_pairs : NULL,
                           offsetof(struct qs_thread, pend_locks));
}

int qsched_adduse(struct qsched *s, qsched_task_t t, qsched_res_t r) {
  return add_resource_edge(s, t, r, s ? &s->use_pairs : NULL,
                           offsetof(struct qs_thread, pend_uses));
}

/* A running task adds "before -> after" where before is its own new task. */
static int add_dynamic_unlock(struct qsched *s, struct qs_thread *th,
                              qsched_task_t before, qsched_task_t after) {
  int index;
  int err = check_own_pending(s, th, before, &index);
  if (err != QSCHED_OK) return err;
  if (after < 0 || after >= atomic_load(&s->nr_tasks)) return QSCHED_ERR_TASK;
  struct qs_task *a = qs_task(s, after);
  if (a->flags & QS_TASK_PENDING) {
    if (!is_own_pending(a, th)) return QSCHED_ERR_RUNNING;
    if (after <= before) return QSCHED_ERR_INVAL; /* keeps the new tasks acyclic */
    if (qs_ivec_push2(&th->pend_unlocks, index, after) != QSCHED_OK)
      return QSCHED_ERR_NOMEM;
    a->wait_init++;
    return QSCHED_OK;
  }
  if (qs_ivec_reserve(&th->pend_unlocks, th->pend_unlocks.n + 2) != QSCHED_OK)
    return QSCHED_ERR_NOMEM;
  /* A task that still waits for something cannot become ready meanwhile, so
   * one more dependency is safe; one that waits for nothing has started. */
  int w = atomic_load(&a->wait);
  do {
    if (w <= 0) return QSCHED_ERR_STARTED;
  } while (!atomic_compare_exchange_weak(&a->wait, &w, w + 1));
  return qs_ivec_push2(&th->pend_unlocks, index, after);
}

/* During a run, only a running task may add dependencies, to its new tasks.
 * Not inlined, so that qsched_addunlock saves no registers for it. */
static __attribute__((noinline)) int add_running_unlock(struct qsched *s, qsched_task_t before,
                                                        qsched_task_t after) {
  struct qs_thread *th = qs_current_thread(s);
  return th ? add_dynamic_unlock(s, th, before, after) : QSCHED_ERR_RUNNING;
}

/* Called once per edge: the common case stays short (unsigned comparisons
 * catch negative ids too; the uncommon cases are calls at the end). */
int qsched_addunlock(struct qsched *s, qsched_task_t before, qsched_task_t after) {
  if (!s) return QSCHED_ERR_INVAL;
  if (atomic_load(&s->running)) return add_running_unlock(s, before, after);
  if ((unsigned)before >= (unsigned)s->nr_static || (unsigned)after >= (unsigned)s->nr_static)
    return QSCHED_ERR_TASK;
  qs_drop_dynamic(s);
  s->graph_dirty = true;
  if (before >= after) s->deps_forward = false;
  return qs_ivec_push2(&s->dep_pairs, before, after);
}

void qs_drop_dynamic(struct qsched *s) {
  if (atomic_load_explicit(&s->nr_tasks, memory_order_relaxed) > s->nr_static)
    atomic_store(&s->nr_tasks, s->nr_static);
}

/* ---- committing a running task's new tasks ------------------------------- */

/* Out of memory for the new tasks' edges: they cannot be ordered, so they
 * are skipped, the dependencies they added to older tasks are withdrawn, and
 * the run reports the error. */
static void abandon_pending(struct qsched *s, struct qs_thread *th) {
  atomic_store(&s->run_error, QSCHED_ERR_NOMEM);
  for (int i = 0; i < th->pend_tasks.n; i++) {
    struct qs_task *t = qs_task(s, th->pend_tasks.v[i]);
    t->flags |= QS_TASK_SKIP;
    t->wait_init = 0;
  }
  for (int i = 0; i < th->pend_unlocks.n; i += 2) {
    int after = th->pend_unlocks.v[i + 1];
    struct qs_task *a = qs_task(s, after);
    if (!(a->flags & QS_TASK_PENDING) && atomic_fetch_sub(&a->wait, 1) == 1)
      qs_make_ready(s, th, after);
  }
}

/* Lay out the edges of the pending tasks in the thread's arena.  False when
 * out of memory. */
static bool build_pending_edges(struct qsched *s, struct qs_thread *th) {
  int n = th->pend_tasks.n;
  size_t total = (size_t)(th->pend_locks.n + th->pend_uses.n + th->pend_unlocks.n) / 2;
  int *store = qs_arena_alloc(&th->arena, (total + 4 * (size_t)n) * sizeof(int));
  if (!store) return false;
  int *scratch = store + total, offset = 0;
  qs_count_edges(n, &th->pend_unlocks, &th->pend_locks, &th->pend_uses, false, scratch);
  for (int i = 0; i < n; i++) {
    struct qs_task *t = qs_task(s, th->pend_tasks.v[i]);
    offset = qs_place_edges(t, store, scratch + 4 * (size_t)i, offset);
  }
  qs_fill_edges(&th->pend_unlocks, &th->pend_locks, &th->pend_uses, store, scratch);
  for (int i = 0; th->pend_locks.n && i < n; i++) {
    struct qs_task *t = qs_task(s, th->pend_tasks.v[i]);
    if (t->nr_locks > 1) qs_simplify_task_locks(s, t);
  }
  return true;
}

void qs_commit_dynamic(struct qsched *s, struct qs_thread *th) {
  const struct qs_ivec *tasks = &th->pend_tasks;
  int n = tasks->n;
  if (n == 0) return;
  if (!build_pending_edges(s, th)) abandon_pending(s, th);
  /* Creation order is a topological order of the new tasks (edges between
   * them point forwards), so one backward sweep yields their weights. */
  for (int i = n - 1; i >= 0; i--) {
    struct qs_task *t = qs_task(s, tasks->v[i]);
    t->weight = qs_weight(s, tasks->v[i], t);
    t->flags &= ~(unsigned int)QS_TASK_PENDING;
    t->thread = -1;
    atomic_store_explicit(&t->wait, t->wait_init, memory_order_relaxed);
  }
  /* Count them before any can finish, so that no idle thread concludes the
   * run is over while they are outstanding. */
  atomic_fetch_add_explicit(&th->added, n, memory_order_seq_cst);
  for (int i = 0; i < n; i++) {
    if (qs_task(s, tasks->v[i])->wait_init == 0) qs_make_ready(s, th, tasks->v[i]);
  }
  th->pend_locks.n = th->pend_uses.n = th->pend_unlocks.n = 0;
  th->pend_tasks.n = 0;
}
