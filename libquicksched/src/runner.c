/*
 * runner.c - one run of the graph: reset the counters, seed the queues with
 * the tasks that wait for nothing, and let every thread loop over
 * "take the heaviest lockable task (own queue first, then steal), run it,
 * release its dependants" until all tasks are done.
 *
 * Completion is detected without a shared counter that every task touches:
 * each thread counts the tasks it finished and the dynamic tasks it added,
 * and only idle threads add those counts up.  A thread publishes its count
 * of finished tasks (on a cache line of its own) only when it is idle, so
 * that idle threads polling the counts never pull a line that a busy
 * thread writes per task.  That is enough: while a thread is busy, the run
 * is not over, and a sum that misses its latest tasks only says so.
 *
 * A task that becomes ready goes (unless a resource it locks or uses names
 * an owner) to the queue of the thread that finished its last dependency,
 * except, with several threads, when the thread that finished its FIRST
 * dependency has a queue lighter by far (qs_queue_lighter): then it goes
 * there.  Where threads share out a graph whose tasks depend on their
 * neighbours, as in a stencil, the thread that finishes a dependency last
 * at the border between two shares is the one lagging behind, so the plain
 * rule hands it more and more of the border until the other runs dry and
 * steals, which fragments the shares (a quarter of a 2-thread stencil's
 * dependencies crossed threads so).  Handing border tasks to the thread
 * that is ahead when it runs short keeps the shares whole and balanced,
 * while graphs whose dependencies cross shares anyway (an FFT's
 * butterflies) are not made to push most tasks to another thread's queue.
 */
#include "internal.h"

#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* The initial-exec model makes this a plain %fs-relative load instead of a
 * call to __tls_get_addr on every access from the shared library. */
static _Thread_local struct qs_thread *tls_thread __attribute__((tls_model("initial-exec")));

int qsched_thread_id(void) { return tls_thread ? tls_thread->id : -1; }

struct qs_thread *qs_current_thread(const struct qsched *s) {
  return tls_thread && tls_thread->sched == s ? tls_thread : NULL;
}

int64_t qs_now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* ---- releasing tasks ------------------------------------------------------ */

static int preferred_queue(struct qsched *s, const struct qs_task *t, int fallback) {
  int q = QSCHED_OWNER_NONE;
  if (t->nr_locks)
    q = atomic_load_explicit(&s->res[qs_locks(t)[0]].owner, memory_order_relaxed);
  else if (t->nr_uses)
    q = atomic_load_explicit(&s->res[qs_uses(t)[0]].owner, memory_order_relaxed);
  return q == QSCHED_OWNER_NONE ? fallback : q;
}

/* The overflow list, for ready tasks that no queue had memory for: a ready
 * task's wait field is free until the next run, so it links the list,
 * encoded as -(next + 2) <= -1 - negative, so that qsched_addunlock still
 * sees the task as started. */
static void set_overflow_next(struct qsched *s, int id, int next) {
  atomic_store_explicit(&qs_task(s, id)->wait, -(next + 2), memory_order_relaxed);
}

static int overflow_next(const struct qsched *s, int id) {
  return -atomic_load_explicit(&qs_task(s, id)->wait, memory_order_relaxed) - 2;
}

static void park_overflow(struct qsched *s, int id) {
  qs_spin_lock(&s->overflow_lock);
  set_overflow_next(s, id, s->overflow_head);
  s->overflow_head = id;
  atomic_fetch_add(&s->nr_overflow, 1);
  qs_spin_unlock(&s->overflow_lock);
}

static int pop_overflow(struct qsched *s) {
  if (atomic_load_explicit(&s->nr_overflow, memory_order_relaxed) == 0) return -1;
  qs_spin_lock(&s->overflow_lock);
  int prev = -1, id = s->overflow_head;
  while (id >= 0 && !qs_task_trylock(s, qs_task(s, id))) {
    prev = id;
    id = overflow_next(s, id);
  }
  if (id >= 0) {
    int next = overflow_next(s, id);
    if (prev < 0)
      s->overflow_head = next;
    else
      set_overflow_next(s, prev, next);
    atomic_fetch_sub(&s->nr_overflow, 1);
  }
  qs_spin_unlock(&s->overflow_lock);
  return id;
}

static void push(struct qsched *s, int q, int id, const struct qs_task *t) {
  if (qs_queue_push(&s->queues[q], id, t) != QSCHED_OK) park_overflow(s, id);
}

/* A task that locks nothing, ready for th's own queue, becomes the one th
 * runs next if it is heavier than the one kept so far, which is queued
 * instead (else it is queued itself): get_task then pushes it and pops in
 * one go, or runs it at once when it is the heaviest (a chain of tasks
 * never touches the queue). */
static void keep_next(struct qsched *s, struct qs_thread *th, int id, const struct qs_task *t) {
  if (th->next >= 0) {
    if (th->next_task->weight >= t->weight) {
      push(s, th->queue, id, t);
      return;
    }
    push(s, th->queue, th->next, th->next_task);
  }
  th->next = id;
  th->next_task = t;
}

static void enqueue(struct qsched *s, struct qs_thread *th, int id, const struct qs_task *t,
                    int fallback_queue) {
  int q = preferred_queue(s, t, fallback_queue);
  if (q == th->queue && t->nr_locks == 0)
    keep_next(s, th, id, t);
  else
    push(s, q, id, t);
}

static void complete_task(struct qsched *s, struct qs_thread *th, const struct qs_task *t,
                          bool held_locks);

/* Skipped tasks are completed on the spot; an explicit stack instead of
 * recursion keeps long chains of them from overflowing the C stack. */
static void pass_through_skipped(struct qsched *s, struct qs_thread *th) {
  while (th->ready_stack.n > 0) {
    int id = th->ready_stack.v[--th->ready_stack.n];
    complete_task(s, th, qs_task(s, id), false);
  }
}

/* A skipped task t (id) is ready: on the stack with it; the outermost call
 * empties the stack. */
static void pass_through(struct qsched *s, struct qs_thread *th, int id, const struct qs_task *t) {
  bool outermost = th->ready_stack.n == 0;
  if (qs_ivec_push(&th->ready_stack, id) != QSCHED_OK) {
    atomic_store(&s->run_error, QSCHED_ERR_NOMEM);
    complete_task(s, th, t, false);
    return;
  }
  if (outermost) pass_through_skipped(s, th);
}

static void make_ready_slow(struct qsched *s, struct qs_thread *th, int id,
                            const struct qs_task *t, int queue) {
  if (t->flags & QS_TASK_SKIP)
    pass_through(s, th, id, t);
  else
    enqueue(s, th, id, t, queue);
}

/* Inline, the commonest case: a task with no resources, for th's queue,
 * when th keeps no task yet. */
static inline void make_ready_to(struct qsched *s, struct qs_thread *th, int id,
                                 const struct qs_task *t, int queue) {
  if (queue == th->queue && th->next < 0 && !(t->flags & QS_TASK_SKIP) &&
      t->nr_locks == 0 && t->nr_uses == 0) {
    th->next = id;
    th->next_task = t;
  } else {
    make_ready_slow(s, th, id, t, queue);
  }
}

void qs_make_ready(struct qsched *s, struct qs_thread *th, int id) {
  make_ready_to(s, th, id, qs_task(s, id), th->queue);
}

/* One thread: the counters need no atomic read-modify-writes. */
static void release_alone(struct qsched *s, struct qs_thread *th, const struct qs_task *t) {
  const int *unlocks = qs_unlocks(t);
  for (int k = 0; k < t->nr_unlocks; k++) {
    struct qs_task *u = qs_task(s, unlocks[k]);
    int before = atomic_load_explicit(&u->wait, memory_order_relaxed);
    atomic_store_explicit(&u->wait, before - 1, memory_order_relaxed);
    if (before == 1) make_ready_to(s, th, unlocks[k], u, th->queue);
  }
}

/* The queue for u, ready on th: th's, or that of the thread that finished
 * u's first dependency if that queue is the lighter by far (see the top of
 * this file).  That thread writes first_queue after its decrement, so th
 * may read it too early and find an older run's queue (or -1): only
 * placement depends on it. */
static int released_to(const struct qsched *s, const struct qs_thread *th,
                       const struct qs_task *u) {
  int first = u->wait_init > 1 ? atomic_load_explicit(&u->first_queue, memory_order_relaxed) : -1;
  if (first >= 0 && first != th->queue &&
      qs_queue_lighter(&s->queues[first], &s->queues[th->queue]))
    return first;
  return th->queue;
}

static void release_shared(struct qsched *s, struct qs_thread *th, const struct qs_task *t) {
  const int *unlocks = qs_unlocks(t);
  for (int k = 0; k < t->nr_unlocks; k++) {
    struct qs_task *u = qs_task(s, unlocks[k]);
    int before = atomic_fetch_sub_explicit(&u->wait, 1, memory_order_acq_rel);
    if (before == 1)
      make_ready_to(s, th, unlocks[k], u, released_to(s, th, u));
    else if (before == u->wait_init)
      atomic_store_explicit(&u->first_queue, th->queue, memory_order_relaxed);
  }
}

static void complete_task(struct qsched *s, struct qs_thread *th, const struct qs_task *t,
                          bool held_locks) {
  if (held_locks && t->nr_locks) qs_task_unlock(s, t);
  if (s->single_thread)
    release_alone(s, th, t);
  else
    release_shared(s, th, t);
  th->finished++;
}

void qs_complete(struct qsched *s, struct qs_thread *th, int id, bool held_locks) {
  complete_task(s, th, qs_task(s, id), held_locks);
}

/* ---- the worker loop ------------------------------------------------------- */

static uint32_t next_random(struct qs_thread *th) {
  uint32_t x = th->rng;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  return th->rng = x;
}

/* A thief that has only just run dry leaves a victim its last task: the
 * victim is probably about to take it itself (a chain of tasks would
 * otherwise bounce between threads at every step).  After this many idle
 * rounds (a few microseconds, see qs_back_off) it takes even the last one. */
#define QS_PATIENT_ROUNDS 6

static int steal(struct qsched *s, struct qs_thread *th, int idle_rounds) {
  int nq = s->nr_queues;
  int min_count = idle_rounds < QS_PATIENT_ROUNDS ? 2 : 1;
  int start = (int)(next_random(th) % (uint32_t)nq);
  for (int k = 0; k < nq; k++) {
    int q = (start + k) % nq;
    if (q == th->queue) continue;
    int id = qs_queue_steal(s, &s->queues[q], min_count);
    if (id >= 0) return id;
  }
  return -1;
}

/* A task to run (its id, and the task in *task), or -1. */
static int get_task(struct qsched *s, struct qs_thread *th, int idle_rounds,
                    struct qs_task **task) {
  struct qs_queue *own = &s->queues[th->queue];
  int id;
  if (th->next >= 0) {
    id = qs_queue_push_pop(s, own, th->next, th->next_task);
    th->next = -1;
  } else {
    id = qs_queue_pop(s, own);
  }
  if (id < 0) id = pop_overflow(s);
  if (id < 0 && s->nr_queues > 1) id = steal(s, th, idle_rounds);
  if (id < 0) return -1;
  /* Resources follow the thread that last locked them. */
  const struct qs_task *t = *task = qs_task(s, id);
  const int *locks = qs_locks(t);
  for (int i = 0; i < t->nr_locks; i++)
    atomic_store_explicit(&s->res[locks[i]].owner, th->queue, memory_order_relaxed);
  return id;
}

static void execute(struct qsched *s, struct qs_thread *th, int id, struct qs_task *t) {
  t->thread = th->id;
  if (qs_is_comm_type(t->type)) {
    qs_comm_start(s, th, id);
    return;
  }
  struct qs_aux *times = s->flags & QSCHED_FLAG_TIMERS ? qs_aux(s, id) : NULL;
  if (times) times->tic = qs_now_ns() - s->t0_ns;
  s->fun(s->ctx, t->type, qs_task_data(t));
  if (times) times->toc = qs_now_ns() - s->t0_ns;
  if (th->pend_tasks.n) qs_commit_dynamic(s, th);
  complete_task(s, th, t, true);
}

static bool all_done(struct qsched *s) {
  long long done = 0, added = 0;
  for (int i = 0; i < s->nr_threads; i++)
    done += atomic_load_explicit(&s->threads[i].done, memory_order_acquire);
  for (int i = 0; i < s->nr_threads; i++)
    added += atomic_load_explicit(&s->threads[i].added, memory_order_acquire);
  return done == s->nr_static + added;
}

void qs_worker_loop(struct qsched *s, struct qs_thread *th) {
  struct qs_thread *outer = tls_thread; /* a task may run another scheduler */
  tls_thread = th;
  int idle = 0;
  for (;;) {
    struct qs_task *t;
    int id = get_task(s, th, idle, &t);
    if (id >= 0) {
      execute(s, th, id, t);
      if (s->comm && qs_comm_outstanding(s)) qs_comm_poll(s, th);
      idle = 0;
      continue;
    }
    if (s->comm && qs_comm_outstanding(s) && qs_comm_poll(s, th)) {
      idle = 0;
      continue;
    }
    atomic_store_explicit(&th->done, th->finished, memory_order_release);
    if (all_done(s)) break;
    qs_back_off(idle++);
  }
  tls_thread = outer;
}

/* ---- qsched_run ------------------------------------------------------------ */

static int ensure_thread_states(struct qsched *s, int n) {
  if (n <= s->nr_thread_states) return QSCHED_OK;
  struct qs_thread *th = aligned_alloc(QS_CACHE_LINE, sizeof(*th) * (size_t)n);
  if (!th) return QSCHED_ERR_NOMEM;
  if (s->nr_thread_states) memcpy(th, s->threads, sizeof(*th) * (size_t)s->nr_thread_states);
  memset(th + s->nr_thread_states, 0, sizeof(*th) * (size_t)(n - s->nr_thread_states));
  free(s->threads);
  s->threads = th;
  s->nr_thread_states = n;
  return QSCHED_OK;
}

static void reset_tasks(struct qsched *s) {
  int n = s->nr_static;
  for (int i = 0, end; i < n; i = end) {
    end = qs_seg_end(i, n);
    struct qs_task *t = qs_task(s, i);
    for (int id = i; id < end; id++, t++) {
      atomic_store_explicit(&t->wait, t->wait_init, memory_order_relaxed);
      t->thread = -1;
    }
  }
}

static void reset_run_state(struct qsched *s, int nr_threads) {
  reset_tasks(s);
  s->single_thread = nr_threads == 1;
  for (int q = 0; q < s->nr_queues; q++) qs_queue_clear(&s->queues[q], s->single_thread);
  s->overflow_head = -1;
  atomic_store(&s->nr_overflow, 0);
  for (int i = 0; i < nr_threads; i++) {
    struct qs_thread *th = &s->threads[i];
    atomic_store(&th->done, 0);
    atomic_store(&th->added, 0);
    th->finished = 0;
    th->next = -1;
    th->id = i;
    th->queue = i % s->nr_queues;
    th->rng = 2654435761u * (uint32_t)(i + 1);
    th->sched = s;
    th->ready_stack.n = th->pend_tasks.n = 0;
    th->pend_locks.n = th->pend_uses.n = th->pend_unlocks.n = 0;
    qs_arena_rewind(&th->arena);
  }
  s->nr_threads = nr_threads;
  atomic_store(&s->run_error, QSCHED_OK);
}

/* Tasks that wait for nothing are shared out over the queues in contiguous
 * blocks of ids, unless their resources name an owner: tasks added next to
 * each other tend to share data, so a block keeps that data on one thread. */
static void seed_roots(struct qsched *s) {
  struct qs_thread *th = &s->threads[0];
  long n = s->roots.n;
  for (long i = 0; i < n; i++) {
    int id = s->roots.v[i];
    make_ready_to(s, th, id, qs_task(s, id), (int)(i * s->nr_queues / n));
  }
}

static void adopt_measured_costs(struct qsched *s) {
  for (int i = 0; i < s->nr_static; i++) {
    if (qs_task(s, i)->thread < 0) continue;
    struct qs_aux *a = qs_aux(s, i);
    int64_t cost = a->toc > a->tic ? a->toc - a->tic : 0;
    if (cost != a->cost) s->weights_dirty = true;
    a->cost = cost;
  }
}

int qsched_run(struct qsched *s, int nr_threads, qsched_fun fun, void *ctx) {
  if (!s || !fun || nr_threads < 1) return QSCHED_ERR_INVAL;
  /* Claiming the flag first also turns away a second concurrent caller. */
  if (atomic_exchange(&s->running, true)) return QSCHED_ERR_RUNNING;
  qs_drop_dynamic(s);
  int err = qs_prepare(s);
  if (err == QSCHED_OK) err = ensure_thread_states(s, nr_threads);
  if (err == QSCHED_OK) err = qs_comm_prepare(s, nr_threads);
  if (err == QSCHED_OK) err = qs_pool_grow(s, nr_threads - 1);
  if (err != QSCHED_OK) {
    atomic_store(&s->running, false);
    return err;
  }

  reset_run_state(s, nr_threads);
  s->fun = fun;
  s->ctx = ctx;
  s->t0_ns = qs_now_ns();
  seed_roots(s);
  qs_pool_start_run(s, nr_threads);
  qs_worker_loop(s, &s->threads[0]);
  qs_pool_wait_run(s);
  atomic_store(&s->running, false);
  if (s->flags & QSCHED_FLAG_MEASURED_COSTS) adopt_measured_costs(s);
  return atomic_load(&s->run_error);
}
