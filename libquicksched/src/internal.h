/*
 * internal.h - the scheduler's private data structures, shared by the files
 * of libquicksched/src (one file per concept: storage, graph building,
 * preparation, resources, queues, the runner, the thread pool, timing, MPI).
 *
 * Data flow of a run: the graph is built as flat edge lists (graph.c);
 * prepare.c turns them into per-task arrays, checks for cycles and computes
 * critical-path weights; runner.c seeds the queues (queue.c) with the tasks
 * that wait for nothing, and every thread then repeatedly takes the heaviest
 * task whose locks it can get (resource.c), runs it, and releases its
 * dependants.  Tasks live in a segmented array so that their addresses never
 * move, which lets running tasks add tasks while other threads read them.
 */
#ifndef QS_INTERNAL_H
#define QS_INTERNAL_H

/* clock_gettime, sched_yield and pthreads under strict C11 */
#define _POSIX_C_SOURCE 200809L

#include "quicksched.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define QS_CACHE_LINE 64

/* ---- storage.c: growable arrays, arenas, segmented arrays --------------- */

/* A growable array of ints (edge lists, id lists). */
struct qs_ivec {
  int *v;
  int n, cap;
};
int qs_ivec_push(struct qs_ivec *a, int x);
int qs_ivec_reserve(struct qs_ivec *a, int cap);
void qs_ivec_free(struct qs_ivec *a);
/* qs_ivec_push2 when the array is full: grow it, then append. */
int qs_ivec_grow_push2(struct qs_ivec *a, int x, int y);

/* Append the pair (x, y); QSCHED_ERR_NOMEM when the array cannot grow.
 * Inline, with the growing out of line: building appends a pair per edge. */
static inline int qs_ivec_push2(struct qs_ivec *a, int x, int y) {
  int n = a->n;
  if (n > a->cap - 2) return qs_ivec_grow_push2(a, x, y);
  int *v = a->v;
  v[n] = x;
  v[n + 1] = y;
  a->n = n + 2;
  return QSCHED_OK;
}

/* A bump allocator over a list of chunks that are never moved or freed until
 * the arena is; rewinding keeps the chunks for reuse. */
struct qs_arena_chunk;
struct qs_arena {
  struct qs_arena_chunk *first, *current;
};
void *qs_arena_alloc(struct qs_arena *a, size_t size); /* 16-byte aligned */
void qs_arena_rewind(struct qs_arena *a);
void qs_arena_free(struct qs_arena *a);

/* An array whose elements never move: it is made of segments, allocated
 * on first use, so growing it (even from several threads at once) never
 * invalidates a pointer to an element.  Element i belongs to segment
 * b = qs_seg_bit(i), the top bit of i + QS_SEG_BASE: segment b holds 2^b
 * elements (the first QS_SEG_BASE = 2^QS_SEG_BASE_LOG, then doubling).
 * origin[b] is, as an integer, the address element -QS_SEG_BASE would have
 * if segment b stretched back that far, so that element i lies at
 * origin[b] + (i + QS_SEG_BASE) * elem_size: finding it costs a bit scan, a
 * load, a shift and an add.  Segments start on a cache line, so that
 * 64-byte elements have one line each. */
#define QS_SEG_BASE_LOG 10
#define QS_SEG_BITS 32 /* i + QS_SEG_BASE < 2^32 for every int i >= 0 */
struct qs_segarray {
  _Atomic(uintptr_t) origin[QS_SEG_BITS];
  _Atomic(void *) block[QS_SEG_BITS]; /* what was allocated, NULL until then */
  size_t elem_size;
  pthread_mutex_t grow_lock;
};
int qs_segarray_init(struct qs_segarray *a, size_t elem_size);
void qs_segarray_free(struct qs_segarray *a);
int qs_segarray_grow(struct qs_segarray *a, int index); /* QSCHED_OK or NOMEM */

/* 63 - clz written as clz ^ 63, which compilers turn into one bit scan. */
static inline unsigned int qs_top_bit(unsigned long long j) {
  return (unsigned int)__builtin_clzll(j) ^ 63u;
}
static inline int qs_seg_bit(int index) {
  return (int)qs_top_bit((unsigned long long)index + (1ull << QS_SEG_BASE_LOG));
}

/* Index's segment exists, or is allocated now: QSCHED_OK or QSCHED_ERR_NOMEM. */
static inline int qs_segarray_ensure(struct qs_segarray *a, int index) {
  if (index >= 0 && atomic_load_explicit(&a->block[qs_seg_bit(index)], memory_order_acquire))
    return QSCHED_OK;
  return qs_segarray_grow(a, index);
}

/* Element index of a, whose size callers give as a constant (a shift). */
static inline char *qs_segarray_at(const struct qs_segarray *a, int index, size_t elem_size) {
  unsigned long long j = (unsigned long long)index + (1ull << QS_SEG_BASE_LOG);
  uintptr_t origin = atomic_load_explicit(&a->origin[qs_top_bit(j)], memory_order_acquire);
  return (char *)(origin + j * elem_size);
}

/* Segments are the same in every segmented array: index's segment starts
 * at qs_seg_start(index), and qs_seg_end(index, n) is the end of that
 * segment or n, whichever comes first.  Elements of one segment are
 * contiguous, so loops over many elements find one per segment. */
static inline int qs_seg_start(int index) {
  return (int)((1ll << qs_seg_bit(index)) - (1ll << QS_SEG_BASE_LOG));
}
static inline int qs_seg_end(int index, int n) {
  long long end = (2ll << qs_seg_bit(index)) - (1ll << QS_SEG_BASE_LOG);
  return end < n ? (int)end : n;
}

/* ---- tasks and resources ------------------------------------------------ */

enum qs_task_state_flags {
  QS_TASK_SKIP = QSCHED_TASK_SKIP,
  QS_TASK_DYNAMIC = 1u << 8, /* added during a run */
  QS_TASK_PENDING = 1u << 9, /* dynamic and not yet committed by its creator */
  QS_TASK_INLINE = 1u << 10, /* its payload lies in payload.bytes */
};

struct qs_thread;

/* One cache line (segments are aligned): everything a run touches, and
 * nothing else, so that no two tasks share a line.  Its cost and timings
 * live apart (struct qs_aux). */
struct qs_task {
  int type;
  unsigned int flags;
  atomic_int wait; /* unfinished dependencies in the current run */
  int wait_init;   /* dependencies at the start of a run */
  int nr_unlocks, nr_locks, nr_uses;
  /* Who ran it in the last run (-1: nobody); while the task is pending, the
   * thread whose running task created it. */
  int thread;
  /* The queue of the thread that finished the first of its dependencies,
   * in this run or (read before it is written) an earlier one; -1 before
   * any.  A relaxed atomic: see released_to in runner.c. */
  atomic_int first_queue;
  /* cost + the heaviest weight among the tasks it unlocks; while pending,
   * the task's index in its creator's pending list. */
  int64_t weight;
  int *edges; /* its unlocks, then its locks, then its uses */
  /* A payload of up to 8 bytes (the commonest: an index or a pointer) is
   * kept in the task, on the line a run reads anyway, and costs no
   * allocation; a larger one lies in an arena.  NULL ptr: no payload. */
  union {
    void *ptr;
    _Alignas(8) unsigned char bytes[8];
  } payload;
} __attribute__((aligned(QS_CACHE_LINE)));
_Static_assert(sizeof(struct qs_task) == QS_CACHE_LINE, "a task is one cache line");

/* The largest payload kept in the task itself. */
#define QS_INLINE_PAYLOAD sizeof(((struct qs_task *)0)->payload.bytes)

/* The task's copy of its payload, as qsched_addtask documents it. */
static inline void *qs_task_data(const struct qs_task *t) {
  return t->flags & QS_TASK_INLINE ? (void *)t->payload.bytes : t->payload.ptr;
}

static inline int *qs_unlocks(const struct qs_task *t) { return t->edges; }
static inline int *qs_locks(const struct qs_task *t) { return t->edges + t->nr_unlocks; }
static inline int *qs_uses(const struct qs_task *t) {
  return t->edges + t->nr_unlocks + t->nr_locks;
}

/* What runs do not read of a task: its cost, and (with timers) when it
 * started and ended, in ns from the start of the run. */
struct qs_aux {
  int64_t tic, toc;
  int64_t cost;
};

struct qs_res {
  atomic_int lock;  /* 1 while a task holds it */
  atomic_int hold;  /* number of locked resources below it */
  atomic_int owner; /* queue that should run its tasks, or QSCHED_OWNER_NONE */
  int parent;
};

/* ---- queue.c: one priority queue per thread ------------------------------ */

struct qs_queue_entry {
  int64_t weight;
  int task;
  int nr_locks; /* the task's, so that a lockless task is taken unseen */
};

/* A queue's entries are a max-heap on weight, entries[0 .. nr_heap-1], and
 * a stack of entries that all weigh level_weight, growing down from
 * entries[cap-1] (nr_level of them): pushes of one weight, which graphs made
 * of steps (a stencil's) or of alike tasks produce in long runs, cost no
 * sifting there.  The heaviest task is the heap's root or the stack's top. */
struct qs_queue {
  atomic_bool lock;
  bool single_thread; /* this run has one thread: the lock is not needed */
  atomic_int count;   /* nr_heap + nr_level, read without the lock */
  int cap;
  int nr_heap, nr_level;
  int64_t level_weight;
  struct qs_queue_entry *entries;
  /* The number of bits of count (0 when empty, 1 for one task, 2 for two
   * or three, 3 for four to seven...), for other threads: whether there is
   * anything to steal, and which of two queues holds at most about half as
   * many tasks.  On a line of its own and written only when it changes, so
   * that threads reading it do not pull the line that the owner writes for
   * every task it queues or takes. */
  _Alignas(QS_CACHE_LINE) atomic_int load;
} __attribute__((aligned(QS_CACHE_LINE)));

int qs_queue_init(struct qs_queue *q, int cap);
void qs_queue_free(struct qs_queue *q);
void qs_queue_clear(struct qs_queue *q, bool single_thread);
/* Push a ready task; QSCHED_ERR_NOMEM when the heap cannot grow. */
int qs_queue_push(struct qs_queue *q, int id, const struct qs_task *t);
/* Pop the first task in heap order whose locks could be taken (they are
 * then held), or -1: the heaviest if it is lockable.  Tasks whose resources
 * are busy are passed over, never waited for. */
int qs_queue_pop(struct qsched *s, struct qs_queue *q);
/* The same for another thread's queue, but -1 at once when the queue holds
 * fewer than min_count (1 or 2) tasks. */
int qs_queue_steal(struct qsched *s, struct qs_queue *q, int min_count);
/* Whether q holds at most about half as many tasks as other (fewer bits). */
static inline bool qs_queue_lighter(const struct qs_queue *q, const struct qs_queue *other) {
  return atomic_load_explicit(&q->load, memory_order_relaxed) <
         atomic_load_explicit(&other->load, memory_order_relaxed);
}
/* Task id (t, which locks nothing) is ready for q's thread, which wants a
 * task to run: returns id when it weighs at least as much as every task in
 * q (or q cannot grow), else pushes it and pops as above, under one taking
 * of the lock. */
int qs_queue_push_pop(struct qsched *s, struct qs_queue *q, int id, const struct qs_task *t);

/* A test-and-test-and-set spin lock: waiters spin on a plain load, so the
 * holder's cache line is not pulled away from it by every attempt. */
void qs_spin_lock(atomic_bool *lock);
void qs_spin_unlock(atomic_bool *lock);
/* Wait a little, longer after each failed round (round = 0, 1, ...). */
void qs_back_off(int round);

/* ---- resource.c: hierarchical locks -------------------------------------- */

/* Take all of a task's locks, or none of them; never blocks. */
bool qs_task_trylock(struct qsched *s, const struct qs_task *t);
void qs_task_unlock(struct qsched *s, const struct qs_task *t);
/* Drop repeated resources and those below another resource of the list (the
 * ancestor's lock covers them, and locking both would never succeed).
 * Returns the new length. */
int qs_locks_simplify(const struct qsched *s, int *locks, int n);

/* ---- per-thread state ----------------------------------------------------- */

struct qs_thread {
  /* Written only by this thread, summed by idle ones: kept on their own
   * line, and done only published when this thread is idle (runner.c). */
  atomic_llong done;  /* tasks finished (or skipped) by this thread */
  atomic_llong added; /* dynamic tasks this thread committed */
  char pad[QS_CACHE_LINE - 2 * sizeof(atomic_llong)];
  long long finished; /* tasks finished, of which done is a copy */
  /* A ready task bound for this thread's queue and locking nothing, kept
   * out of the queue to be run next (or -1), and the task itself. */
  int next;
  const struct qs_task *next_task;
  int id;
  int queue;
  uint32_t rng;
  struct qsched *sched;
  struct qs_ivec ready_stack; /* skipped tasks being passed through */
  /* Dynamic tasks created by the task this thread is running, and their
   * edges as (index in pend_tasks, x) pairs. */
  struct qs_ivec pend_tasks;
  struct qs_ivec pend_locks, pend_uses, pend_unlocks;
  struct qs_arena arena; /* data and edge arrays of dynamic tasks */
} __attribute__((aligned(QS_CACHE_LINE)));

/* ---- the scheduler ------------------------------------------------------- */

struct qs_pool {
  pthread_t *threads;
  int nr_threads; /* workers started (not counting the caller) */
  pthread_mutex_t lock;
  pthread_cond_t wake, finished;
  unsigned long generation; /* bumped for each run and for shutdown */
  int nr_active;            /* workers taking part in the current run */
  int nr_finished;
  bool shutdown;
};

struct qsched {
  unsigned int flags;
  int nr_queues;
  struct qs_queue *queues;

  struct qs_segarray tasks;
  struct qs_segarray aux;   /* struct qs_aux per task, same ids */
  atomic_int task_slots;    /* ids below this have their slots in both */
  int nr_static;          /* tasks added outside runs */
  atomic_int nr_tasks;    /* nr_static plus the dynamic ones of the last run */
  struct qs_arena data;   /* payloads of static tasks */

  struct qs_res *res;
  int nr_res, cap_res;

  /* static edges as (task, x) pairs, turned into per-task arrays by prepare */
  struct qs_ivec dep_pairs, lock_pairs, use_pairs;
  int *edge_store; /* the per-task arrays, in one block */
  size_t edge_store_cap;
  struct qs_ivec roots; /* tasks that wait for nothing */
  struct qs_ivec order; /* a topological order of the static tasks */
  bool graph_dirty;     /* edges or tasks changed since the last prepare */
  bool deps_forward;    /* every dependency goes to a higher id: ids are
                           a topological order, no sort needed */
  bool weights_dirty;   /* costs changed since the last prepare */
  int nr_comm;          /* MPI send/recv tasks */

  /* the current run */
  atomic_bool running;
  qsched_fun fun;
  void *ctx;
  int nr_threads;
  bool single_thread; /* nr_threads == 1: no atomic read-modify-writes */
  struct qs_thread *threads;
  int nr_thread_states;
  int64_t t0_ns;
  atomic_int run_error;
  /* Ready tasks no queue had memory for, linked through their wait fields
   * (see runner.c), so that parking a task never needs memory. */
  atomic_bool overflow_lock;
  int overflow_head;
  atomic_int nr_overflow;

  struct qs_pool pool;
  void *comm; /* comm.c's state, NULL without MPI tasks */
};

static inline struct qs_task *qs_task(const struct qsched *s, int id) {
  return (struct qs_task *)qs_segarray_at(&s->tasks, id, sizeof(struct qs_task));
}

static inline struct qs_aux *qs_aux(const struct qsched *s, int id) {
  return (struct qs_aux *)qs_segarray_at(&s->aux, id, sizeof(struct qs_aux));
}

/* ---- edges.c ------------------------------------------------------------- */

/* Counting sort of three lists of (index, value) pairs - unlocks, locks,
 * uses - for indices 0 .. n-1 into one store, each index's three groups in
 * a row.  Scratch holds 4 ints per index: qs_count_edges counts the groups
 * of index i in scratch[4i .. 4i+2] and, with waits, the pairs whose VALUE
 * is i (a task's dependencies, for the static graph) in scratch[4i+3].
 * Then every index, in order, gets its place with qs_place_edges, and
 * qs_fill_edges fills the store. */
void qs_count_edges(int n, const struct qs_ivec *unlocks, const struct qs_ivec *locks,
                    const struct qs_ivec *uses, bool waits, int *scratch);
/* Task t (of index i, e = scratch + 4i) gets its edge array at offset in
 * store and its counts; e[0] becomes its cursor.  Returns the next offset. */
static inline int qs_place_edges(struct qs_task *t, int *store, int *e, int offset) {
  t->edges = store + offset;
  t->nr_unlocks = e[0];
  t->nr_locks = e[1];
  t->nr_uses = e[2];
  int next = offset + e[0] + e[1] + e[2];
  e[0] = offset;
  return next;
}
void qs_fill_edges(const struct qs_ivec *unlocks, const struct qs_ivec *locks,
                   const struct qs_ivec *uses, int *store, int *scratch);
/* t's locks as qs_locks_simplify leaves them (the uses move up behind), once
 * its edges are filled. */
void qs_simplify_task_locks(const struct qsched *s, struct qs_task *t);
/* cost + heaviest, saturating: measured costs summed along long paths must
 * not wrap. */
static inline int64_t qs_weight_of(int64_t cost, int64_t heaviest) {
  return cost > INT64_MAX - heaviest ? INT64_MAX : cost + heaviest;
}
/* The weight of task id (t): its cost + the heaviest weight of the tasks
 * it unlocks, whose weights must be known. */
int64_t qs_weight(const struct qsched *s, int id, const struct qs_task *t);
/* Make sure task id's slots exist in both segmented arrays (the slow part
 * of qs_ensure_task_slot). */
int qs_grow_task_slots(struct qsched *s, int id);
static inline int qs_ensure_task_slot(struct qsched *s, int id) {
  if (id < atomic_load_explicit(&s->task_slots, memory_order_acquire)) return QSCHED_OK;
  return qs_grow_task_slots(s, id);
}

/* ---- graph.c ------------------------------------------------------------- */

/* Add a task with the given type (negative types are the library's own). */
qsched_task_t qs_addtask_any(struct qsched *s, int type, unsigned int flags,
                             const void *data, size_t size, int64_t cost);
/* The creator of dynamic tasks has returned: give them their edge arrays and
 * weights and release those that wait for nothing. */
void qs_commit_dynamic(struct qsched *s, struct qs_thread *th);
/* Forget the dynamic tasks of the last run. */
void qs_drop_dynamic(struct qsched *s);

/* ---- prepare.c ----------------------------------------------------------- */

int qs_prepare(struct qsched *s);

/* ---- runner.c ------------------------------------------------------------ */

void qs_worker_loop(struct qsched *s, struct qs_thread *th);
/* Task id finished (or was skipped): free its locks, release dependants. */
void qs_complete(struct qsched *s, struct qs_thread *th, int id, bool held_locks);
/* Task id waits for nothing any more: queue it (or pass it through). */
void qs_make_ready(struct qsched *s, struct qs_thread *th, int id);
int64_t qs_now_ns(void);
struct qs_thread *qs_current_thread(const struct qsched *s);

/* ---- pool.c -------------------------------------------------------------- */

int qs_pool_init(struct qs_pool *p);
/* Start workers until there are nr_workers of them. */
int qs_pool_grow(struct qsched *s, int nr_workers);
/* Run qs_worker_loop on workers 1 .. nr_threads-1. */
void qs_pool_start_run(struct qsched *s, int nr_threads);
void qs_pool_wait_run(struct qsched *s);
void qs_pool_destroy(struct qs_pool *p);

/* ---- comm.c (MPI tasks; inert without MPI) ------------------------------- */

static inline bool qs_is_comm_type(int type) {
  return type == QSCHED_TYPE_SEND || type == QSCHED_TYPE_RECV;
}
int qs_comm_prepare(struct qsched *s, int nr_threads); /* before a run */
/* Post the message of a ready comm task whose locks are held. */
void qs_comm_start(struct qsched *s, struct qs_thread *th, int t);
/* Complete comm tasks whose messages are done; true if any. */
bool qs_comm_poll(struct qsched *s, struct qs_thread *th);
bool qs_comm_outstanding(const struct qsched *s); /* only when s->comm */
void qs_comm_free(struct qsched *s);

#endif /* QS_INTERNAL_H */
