/*
 * test_api.c - unit tests of every public function of libquicksched except
 * the MPI ones, held against the contract in quicksched.h.
 *
 * Each test_* function builds a small graph, runs it and compares what
 * happened with what the header promises, including the error code of every
 * kind of bad input.  Tasks record themselves in a global "recorder": a run
 * count per slot and the start and end of each execution as values of one
 * atomic sequence counter, so "B ran after A" is rec.end[A] < rec.start[B]
 * and "A and B never overlapped" is one of the two orders.  CHECK() prints
 * file:line and the failed expression and counts failures (it may be used
 * inside tasks); main returns 1 if any check failed.  A watchdog alarm turns
 * a hung test into a failure that names the test.
 */
#define _POSIX_C_SOURCE 200809L

#include <quicksched.h>

#include <inttypes.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* ---- Checks ---------------------------------------------------------------- */

static atomic_int nr_failures;
static const char *volatile current_test = "(none)";

static void check_at(int ok, const char *file, int line, const char *expr) {
  if (!ok) {
    fprintf(stderr, "%s:%d: [%s] check failed: %s\n", file, line, current_test, expr);
    atomic_fetch_add(&nr_failures, 1);
  }
}

static void check_eq_at(long long got, long long want, const char *file, int line,
                        const char *expr) {
  if (got != want) {
    fprintf(stderr, "%s:%d: [%s] check failed: %s (got %lld, want %lld)\n", file, line,
            current_test, expr, got, want);
    atomic_fetch_add(&nr_failures, 1);
  }
}

#define CHECK(e) check_at(!!(e), __FILE__, __LINE__, #e)
#define CHECK_EQ(got, want) \
  check_eq_at((long long)(got), (long long)(want), __FILE__, __LINE__, #got " == " #want)

/* True for one of the documented error codes. */
static int is_error(int rc) { return rc <= QSCHED_ERR_INVAL && rc >= QSCHED_ERR_NOTSUP; }

#define WATCHDOG_SECONDS 120

static void on_watchdog(int sig) {
  static const char msg[] = "test_api: watchdog expired (a run hung) in test ";
  const char *name = current_test;
  (void)sig;
  if (write(STDERR_FILENO, msg, sizeof msg - 1) < 0 ||
      write(STDERR_FILENO, name, strlen(name)) < 0 || write(STDERR_FILENO, "\n", 1) < 0)
    _exit(2);
  _exit(2);
}

/* ---- Recorder ---------------------------------------------------------------- */

#define MAX_SLOTS 4096

/* What tasks did: indexed by a "slot" that each task carries as its data. */
struct recorder {
  atomic_long clock;
  atomic_int runs[MAX_SLOTS];
  long start[MAX_SLOTS];
  long end[MAX_SLOTS];
  int thread[MAX_SLOTS];
  int nr_threads;   /* of the current run, to check qsched_thread_id() */
  long spin_ns;     /* how long each recorded task busy-waits */
  pthread_t caller; /* the thread that called qsched_run */
};

static struct recorder rec;

static long now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1000000000L + ts.tv_nsec;
}

static void spin_for(long ns) {
  long until = now_ns() + ns;
  while (now_ns() < until) {
  }
}

static void sleep_for(long ns) {
  struct timespec ts = {ns / 1000000000L, ns % 1000000000L};
  nanosleep(&ts, NULL);
}

static void rec_reset(int nr_threads, long spin_ns) {
  atomic_store(&rec.clock, 0);
  for (int i = 0; i < MAX_SLOTS; i++) {
    atomic_store(&rec.runs[i], 0);
    rec.start[i] = rec.end[i] = -1;
    rec.thread[i] = -2;
  }
  rec.nr_threads = nr_threads;
  rec.spin_ns = spin_ns;
  rec.caller = pthread_self();
}

/* The first half of a recorded execution; checks qsched_thread_id(). */
static void rec_enter(int slot) {
  int tid = qsched_thread_id();
  CHECK(slot >= 0 && slot < MAX_SLOTS);
  CHECK(tid >= 0 && tid < rec.nr_threads);
  CHECK((tid == 0) == (pthread_equal(pthread_self(), rec.caller) != 0));
  atomic_fetch_add(&rec.runs[slot], 1);
  rec.start[slot] = atomic_fetch_add(&rec.clock, 1);
  rec.thread[slot] = tid;
  if (rec.spin_ns > 0) spin_for(rec.spin_ns);
}

static void rec_leave(int slot) { rec.end[slot] = atomic_fetch_add(&rec.clock, 1); }

static int slot_of(const void *data) {
  int slot;
  memcpy(&slot, data, sizeof slot);
  return slot;
}

/* The plain task function: records the execution of the slot in its data. */
static void record_fun(void *ctx, int type, void *data) {
  (void)ctx;
  (void)type;
  int slot = slot_of(data);
  rec_enter(slot);
  rec_leave(slot);
}

static qsched_task_t add_slot_task(struct qsched *s, int slot, unsigned int flags,
                                   int64_t cost) {
  qsched_task_t t = qsched_addtask(s, 0, flags, &slot, sizeof slot, cost);
  CHECK(t >= 0);
  return t;
}

static int run_rec(struct qsched *s, int nr_threads, qsched_fun fun, void *ctx) {
  rec_reset(nr_threads, rec.spin_ns);
  int rc = qsched_run(s, nr_threads, fun, ctx);
  CHECK_EQ(qsched_thread_id(), -1);
  return rc;
}

static int ran_once(int slot) { return atomic_load(&rec.runs[slot]) == 1; }

static int ran_before(int a, int b) {
  return ran_once(a) && ran_once(b) && rec.end[a] < rec.start[b];
}

static int overlapped(int a, int b) {
  return rec.start[a] < rec.end[b] && rec.start[b] < rec.end[a];
}

static int total_runs(void) {
  int n = 0;
  for (int i = 0; i < MAX_SLOTS; i++) n += atomic_load(&rec.runs[i]);
  return n;
}

static struct qsched *create_ok(int nr_queues, unsigned int flags) {
  struct qsched *s = qsched_create(nr_queues, flags);
  CHECK(s != NULL);
  if (s == NULL) {
    fprintf(stderr, "cannot go on without a scheduler\n");
    exit(1);
  }
  return s;
}

/* ---- Errors, version, lifetime -------------------------------------------------- */

static void test_version(void) {
  char want[64];
  const char *v = qsched_version();
  CHECK(v != NULL);
  snprintf(want, sizeof want, "%d.%d.%d", QSCHED_VERSION_MAJOR, QSCHED_VERSION_MINOR,
           QSCHED_VERSION_PATCH);
  CHECK(v != NULL && strcmp(v, want) == 0);
  CHECK(v != NULL && strcmp(v, "1.0.0") == 0);
}

static void test_strerror(void) {
  static const int unknown[] = {1, 2, -12, -100, 12345, INT_MIN, INT_MAX};
  for (int err = QSCHED_OK; err >= QSCHED_ERR_NOTSUP; err--) {
    const char *msg = qsched_strerror(err);
    CHECK(msg != NULL && msg[0] != '\0');
  }
  for (size_t i = 0; i < sizeof unknown / sizeof unknown[0]; i++) {
    const char *msg = qsched_strerror(unknown[i]);
    CHECK(msg != NULL && msg[0] != '\0');
  }
}

static void test_create_destroy(void) {
  static const unsigned int good_flags[] = {
      QSCHED_FLAG_NONE, QSCHED_FLAG_TIMERS, QSCHED_FLAG_MEASURED_COSTS,
      QSCHED_FLAG_TIMERS | QSCHED_FLAG_MEASURED_COSTS};
  CHECK(qsched_create(0, QSCHED_FLAG_NONE) == NULL);
  CHECK(qsched_create(-1, QSCHED_FLAG_NONE) == NULL);
  CHECK(qsched_create(INT_MIN, QSCHED_FLAG_NONE) == NULL);
  CHECK(qsched_create(1, 1u << 2) == NULL);
  CHECK(qsched_create(1, 1u << 31) == NULL);
  CHECK(qsched_create(1, QSCHED_FLAG_TIMERS | (1u << 5)) == NULL);
  for (size_t i = 0; i < sizeof good_flags / sizeof good_flags[0]; i++) {
    struct qsched *s = qsched_create(1 + (int)i, good_flags[i]);
    CHECK(s != NULL);
    CHECK_EQ(qsched_nr_tasks(s), 0);
    CHECK_EQ(qsched_nr_resources(s), 0);
    qsched_destroy(s);
  }
  qsched_destroy(NULL);
}

/* Every function given a NULL scheduler fails cleanly with QSCHED_ERR_INVAL. */
static void test_null_scheduler(void) {
  int slot = 0;
  CHECK_EQ(qsched_addres(NULL, QSCHED_OWNER_NONE, QSCHED_RES_NONE), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(NULL, 0, 0, &slot, sizeof slot, 1), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addlock(NULL, 0, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_adduse(NULL, 0, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addunlock(NULL, 0, 1), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_task_setskip(NULL, 0, 1), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_task_setcost(NULL, 0, 1), QSCHED_ERR_INVAL);
  CHECK(qsched_task_data(NULL, 0) == NULL);
  CHECK_EQ(qsched_nr_tasks(NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_nr_resources(NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_run(NULL, 1, record_fun, NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_task_timing(NULL, 0, NULL, NULL, NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_write_timings(NULL, "/tmp/qsched-test-never-written"), QSCHED_ERR_INVAL);
  qsched_reset(NULL);
}

/* ---- Building the graph ------------------------------------------------------- */

static void test_addres(void) {
  struct qsched *s = create_ok(3, QSCHED_FLAG_NONE);
  CHECK_EQ(qsched_addres(s, QSCHED_OWNER_NONE, QSCHED_RES_NONE), 0);
  CHECK_EQ(qsched_addres(s, 0, 0), 1);
  CHECK_EQ(qsched_addres(s, 2, 1), 2);
  CHECK_EQ(qsched_addres(s, 1, QSCHED_RES_NONE), 3);
  CHECK_EQ(qsched_addres(s, QSCHED_OWNER_NONE, 5), QSCHED_ERR_RES);
  CHECK_EQ(qsched_addres(s, QSCHED_OWNER_NONE, 4), QSCHED_ERR_RES);
  CHECK_EQ(qsched_addres(s, QSCHED_OWNER_NONE, -2), QSCHED_ERR_RES);
  CHECK_EQ(qsched_addres(s, QSCHED_OWNER_NONE, INT_MIN), QSCHED_ERR_RES);
  CHECK_EQ(qsched_addres(s, 3, QSCHED_RES_NONE), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addres(s, -2, QSCHED_RES_NONE), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addres(s, INT_MAX, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_nr_resources(s), 4);
  CHECK_EQ(qsched_addres(s, 2, 3), 4);
  CHECK_EQ(qsched_nr_resources(s), 5);
  CHECK_EQ(qsched_nr_tasks(s), 0);
  qsched_destroy(s);
}

static void test_addtask_args(void) {
  struct qsched *s = create_ok(1, QSCHED_FLAG_NONE);
  int slot = 7;
  CHECK_EQ(qsched_addtask(s, 0, QSCHED_TASK_NONE, &slot, sizeof slot, 0), 0);
  CHECK_EQ(qsched_addtask(s, INT_MAX, QSCHED_TASK_SKIP, NULL, 0, INT64_MAX), 1);
  CHECK_EQ(qsched_addtask(s, 3, QSCHED_TASK_NONE, &slot, 0, 5), 2);
  CHECK_EQ(qsched_addtask(s, -1, 0, &slot, sizeof slot, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(s, INT_MIN, 0, &slot, sizeof slot, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(s, QSCHED_TYPE_SEND, 0, &slot, sizeof slot, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(s, QSCHED_TYPE_RECV, 0, &slot, sizeof slot, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(s, 0, 1u << 1, &slot, sizeof slot, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(s, 0, 1u << 31, &slot, sizeof slot, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(s, 0, 0, &slot, sizeof slot, -1), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(s, 0, 0, &slot, sizeof slot, INT64_MIN), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addtask(s, 0, 0, NULL, 8, 0), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_nr_tasks(s), 3);
  CHECK_EQ(qsched_addtask(s, 0, 0, NULL, 0, 0), 3);
  CHECK_EQ(qsched_nr_tasks(s), 4);
  CHECK_EQ(qsched_nr_resources(s), 0);
  qsched_destroy(s);
}

/* A pattern that differs per size and per byte. */
static unsigned char pattern_byte(size_t size, size_t i) {
  return (unsigned char)(size * 31u + i * 7u + 1u);
}

static int has_pattern(const unsigned char *p, size_t size) {
  for (size_t i = 0; i < size; i++)
    if (p[i] != pattern_byte(size, i)) return 0;
  return 1;
}

/* Both sides of the 8 bytes kept inside a task, and arena sizes. */
static const size_t data_sizes[] = {1, 3, 4, 7, 8, 9, 16, 17, 33, 100, 4096, 65536};
#define NR_DATA_SIZES (sizeof data_sizes / sizeof data_sizes[0])

/* The alignment qsched_addtask promises: for any object of that size. */
static int aligned_for(const void *p, size_t size) {
  return (uintptr_t)p % (size <= 8 ? 8 : 16) == 0;
}

struct data_ctx {
  struct qsched *s;
  qsched_task_t ids[NR_DATA_SIZES + 1];
  atomic_int seen;
};

/* Type is the index into data_sizes (NR_DATA_SIZES for the empty task). */
static void data_fun(void *ctx, int type, void *data) {
  struct data_ctx *dc = ctx;
  CHECK(type >= 0 && type <= (int)NR_DATA_SIZES);
  if (type < 0 || type > (int)NR_DATA_SIZES) return;
  CHECK(data == qsched_task_data(dc->s, dc->ids[type]));
  if (type == (int)NR_DATA_SIZES) {
    CHECK(data == NULL);
  } else {
    CHECK(data != NULL && aligned_for(data, data_sizes[type]));
    CHECK(data != NULL && has_pattern(data, data_sizes[type]));
  }
  atomic_fetch_add(&dc->seen, 1);
}

/* addtask copies the data into aligned storage: changing or freeing
 * the original afterwards does not matter; tasks get the copy. */
static void test_task_data_copy(void) {
  static struct data_ctx dc;
  dc.s = create_ok(2, QSCHED_FLAG_NONE);
  for (size_t k = 0; k < NR_DATA_SIZES; k++) {
    size_t size = data_sizes[k];
    unsigned char *orig = malloc(size);
    CHECK(orig != NULL);
    if (orig == NULL) return;
    for (size_t i = 0; i < size; i++) orig[i] = pattern_byte(size, i);
    dc.ids[k] = qsched_addtask(dc.s, (int)k, 0, orig, size, 1);
    CHECK(dc.ids[k] >= 0);
    memset(orig, 0, size);
    unsigned char *copy = qsched_task_data(dc.s, dc.ids[k]);
    CHECK(copy != NULL && copy != orig);
    CHECK(copy != NULL && aligned_for(copy, size));
    CHECK(copy != NULL && has_pattern(copy, size));
    free(orig);
  }
  dc.ids[NR_DATA_SIZES] = qsched_addtask(dc.s, (int)NR_DATA_SIZES, 0, NULL, 0, 1);
  CHECK(dc.ids[NR_DATA_SIZES] >= 0);
  CHECK(qsched_task_data(dc.s, dc.ids[NR_DATA_SIZES]) == NULL);
  CHECK(qsched_task_data(dc.s, -1) == NULL);
  CHECK(qsched_task_data(dc.s, qsched_nr_tasks(dc.s)) == NULL);
  CHECK(qsched_task_data(dc.s, INT_MAX) == NULL);
  for (int round = 0; round < 2; round++) {
    atomic_store(&dc.seen, 0);
    CHECK_EQ(qsched_run(dc.s, 2, data_fun, &dc), QSCHED_OK);
    CHECK_EQ(atomic_load(&dc.seen), (int)NR_DATA_SIZES + 1);
  }
  qsched_destroy(dc.s);
}

static void test_lock_use_args(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  qsched_res_t r = qsched_addres(s, 1, QSCHED_RES_NONE);
  qsched_task_t t = add_slot_task(s, 0, 0, 1);
  CHECK_EQ(qsched_addlock(s, t, r), QSCHED_OK);
  CHECK_EQ(qsched_adduse(s, t, r), QSCHED_OK);
  CHECK_EQ(qsched_addlock(s, -1, r), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_addlock(s, t + 1, r), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_addlock(s, INT_MAX, r), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_addlock(s, t, -1), QSCHED_ERR_RES);
  CHECK_EQ(qsched_addlock(s, t, r + 1), QSCHED_ERR_RES);
  CHECK_EQ(qsched_addlock(s, t, INT_MIN), QSCHED_ERR_RES);
  CHECK_EQ(qsched_adduse(s, -1, r), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_adduse(s, t + 1, r), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_adduse(s, t, -1), QSCHED_ERR_RES);
  CHECK_EQ(qsched_adduse(s, t, r + 1), QSCHED_ERR_RES);
  rec.spin_ns = 0;
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK(ran_once(0));
  qsched_destroy(s);
}

static void test_unlock_args(void) {
  struct qsched *s = create_ok(1, QSCHED_FLAG_NONE);
  qsched_task_t a = add_slot_task(s, 0, 0, 1);
  qsched_task_t b = add_slot_task(s, 1, 0, 1);
  CHECK_EQ(qsched_addunlock(s, a, b), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, -1, b), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_addunlock(s, a, -1), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_addunlock(s, 2, b), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_addunlock(s, a, 2), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_addunlock(s, INT_MIN, INT_MAX), QSCHED_ERR_TASK);
  rec.spin_ns = 0;
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(0, 1));
  qsched_destroy(s);
}

/* ---- Dependencies, cycles, re-runs ---------------------------------------------- */

/* A chain, a diamond, a fan-out/fan-in and a duplicated edge, on 4 threads,
 * twice.  Task ids are created out of dependency order on purpose. */
static void test_dependencies(void) {
  enum { CHAIN = 20, FAN = 30 };
  struct qsched *s = create_ok(4, QSCHED_FLAG_NONE);
  qsched_task_t chain[CHAIN], fan[FAN + 2];
  for (int i = CHAIN - 1; i >= 0; i--) chain[i] = add_slot_task(s, i, 0, 1);
  for (int i = 1; i < CHAIN; i++) CHECK_EQ(qsched_addunlock(s, chain[i - 1], chain[i]), 0);
  for (int i = 0; i < FAN + 2; i++) fan[i] = add_slot_task(s, CHAIN + i, 0, 1);
  for (int i = 1; i <= FAN; i++) {
    CHECK_EQ(qsched_addunlock(s, fan[0], fan[i]), QSCHED_OK);
    CHECK_EQ(qsched_addunlock(s, fan[i], fan[FAN + 1]), QSCHED_OK);
  }
  CHECK_EQ(qsched_addunlock(s, fan[0], fan[FAN + 1]), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, fan[0], fan[FAN + 1]), QSCHED_OK);
  rec.spin_ns = 20000;
  for (int round = 0; round < 2; round++) {
    CHECK_EQ(run_rec(s, 4, record_fun, NULL), QSCHED_OK);
    for (int i = 1; i < CHAIN; i++) CHECK(ran_before(i - 1, i));
    for (int i = 1; i <= FAN; i++) {
      CHECK(ran_before(CHAIN, CHAIN + i));
      CHECK(ran_before(CHAIN + i, CHAIN + FAN + 1));
    }
    CHECK_EQ(total_runs(), CHAIN + FAN + 2);
  }
  rec.spin_ns = 0;
  qsched_destroy(s);
}

/* Adds task slots 0..n-1 with edges i -> i+1; closing it into a ring when
 * ring is set.  Also adds independent tasks, which must not run either. */
static void build_ring(struct qsched *s, int n, int ring) {
  for (int i = 0; i < n; i++) add_slot_task(s, i, 0, 1);
  for (int i = 0; i + 1 < n; i++) CHECK_EQ(qsched_addunlock(s, i, i + 1), QSCHED_OK);
  if (ring) CHECK_EQ(qsched_addunlock(s, n - 1, 0), QSCHED_OK);
  for (int i = 0; i < 5; i++) add_slot_task(s, n + i, 0, 1);
}

/* qsched_run returns QSCHED_ERR_CYCLE before running anything, every time. */
static void expect_cycle(struct qsched *s) {
  int nr_tasks = qsched_nr_tasks(s);
  for (int threads = 1; threads <= 3; threads += 2) {
    CHECK_EQ(run_rec(s, threads, record_fun, NULL), QSCHED_ERR_CYCLE);
    CHECK_EQ(total_runs(), 0);
  }
  CHECK_EQ(qsched_nr_tasks(s), nr_tasks);
}

static void test_cycles(void) {
  struct qsched *s = create_ok(3, QSCHED_FLAG_NONE);
  rec.spin_ns = 0;

  add_slot_task(s, 0, 0, 1);
  add_slot_task(s, 1, 0, 1);
  int rc = qsched_addunlock(s, 0, 0);
  CHECK(rc == QSCHED_OK || rc == QSCHED_ERR_CYCLE);
  if (rc == QSCHED_OK) expect_cycle(s);

  qsched_reset(s);
  build_ring(s, 2, 1);
  expect_cycle(s);

  qsched_reset(s);
  build_ring(s, 100, 1);
  expect_cycle(s);

  /* A ring through a skipped task is still a cycle. */
  qsched_reset(s);
  build_ring(s, 3, 1);
  CHECK_EQ(qsched_task_setskip(s, 1, 1), QSCHED_OK);
  expect_cycle(s);

  /* The same graphs without the closing edge run. */
  qsched_reset(s);
  build_ring(s, 100, 0);
  CHECK_EQ(run_rec(s, 3, record_fun, NULL), QSCHED_OK);
  CHECK_EQ(total_runs(), 105);
  qsched_destroy(s);
}

static void test_rerun(void) {
  enum { N = 50 };
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  qsched_res_t r = qsched_addres(s, QSCHED_OWNER_NONE, QSCHED_RES_NONE);
  for (int i = 0; i < N; i++) {
    add_slot_task(s, i, 0, i);
    if (i % 3 == 0) CHECK_EQ(qsched_addlock(s, i, r), QSCHED_OK);
    if (i >= 5) CHECK_EQ(qsched_addunlock(s, i - 5, i), QSCHED_OK);
  }
  rec.spin_ns = 1000;
  for (int round = 0; round < 5; round++) {
    CHECK_EQ(run_rec(s, 1 + round % 3, record_fun, NULL), QSCHED_OK);
    for (int i = 0; i < N; i++) CHECK(ran_once(i));
    for (int i = 5; i < N; i++) CHECK(ran_before(i - 5, i));
    CHECK_EQ(qsched_nr_tasks(s), N);
  }
  rec.spin_ns = 0;
  qsched_destroy(s);
}

/* Tasks, edges and locks added after a run count in the next one; so does a
 * cycle closed after a run. */
static void test_graph_changes(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  qsched_res_t r = qsched_addres(s, QSCHED_OWNER_NONE, QSCHED_RES_NONE);
  for (int i = 0; i < 3; i++) add_slot_task(s, i, 0, 1);
  CHECK_EQ(qsched_addunlock(s, 0, 1), QSCHED_OK);
  rec.spin_ns = 20000;
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(0, 1) && ran_once(2));

  CHECK_EQ(qsched_addunlock(s, 1, 2), QSCHED_OK);
  add_slot_task(s, 3, 0, 1);
  CHECK_EQ(qsched_addunlock(s, 3, 0), QSCHED_OK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(3, 0) && ran_before(0, 1) && ran_before(1, 2));

  qsched_res_t child = qsched_addres(s, QSCHED_OWNER_NONE, r);
  add_slot_task(s, 4, 0, 1);
  add_slot_task(s, 5, 0, 1);
  CHECK_EQ(qsched_addlock(s, 4, r), QSCHED_OK);
  CHECK_EQ(qsched_addlock(s, 5, child), QSCHED_OK);
  for (int round = 0; round < 3; round++) {
    CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
    CHECK(ran_once(4) && ran_once(5) && !overlapped(4, 5));
    CHECK_EQ(total_runs(), 6);
  }

  CHECK_EQ(qsched_addunlock(s, 2, 3), QSCHED_OK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_ERR_CYCLE);
  CHECK_EQ(total_runs(), 0);
  rec.spin_ns = 0;
  qsched_destroy(s);
}

/* Tasks of a chain check that they run in order: counter == their index. */
struct chain_ctx {
  atomic_int next;
  atomic_int out_of_order;
};

static void chain_fun(void *ctx, int type, void *data) {
  struct chain_ctx *cc = ctx;
  (void)type;
  if (atomic_fetch_add(&cc->next, 1) != slot_of(data)) atomic_fetch_add(&cc->out_of_order, 1);
}

/* A chain of 200000 tasks under a resource chain as deep: nothing may
 * recurse along them.  Closing the chain into a ring gives a cycle. */
static void test_long_chain(void) {
  enum { N = 200000 };
  static struct chain_ctx cc;
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  for (int i = 0; i < N; i++) {
    CHECK_EQ(qsched_addres(s, QSCHED_OWNER_NONE, i - 1), i);
    CHECK_EQ(qsched_addtask(s, 0, 0, &i, sizeof i, 1), i);
    if (i > 0) CHECK_EQ(qsched_addunlock(s, i - 1, i), QSCHED_OK);
  }
  CHECK_EQ(qsched_addlock(s, 0, N - 1), QSCHED_OK);
  CHECK_EQ(qsched_addlock(s, N - 1, 0), QSCHED_OK);
  for (int round = 0; round < 2; round++) {
    atomic_store(&cc.next, 0);
    atomic_store(&cc.out_of_order, 0);
    CHECK_EQ(qsched_run(s, 2, chain_fun, &cc), QSCHED_OK);
    CHECK_EQ(atomic_load(&cc.next), N);
    CHECK_EQ(atomic_load(&cc.out_of_order), 0);
  }
  CHECK_EQ(qsched_addunlock(s, N - 1, 0), QSCHED_OK);
  atomic_store(&cc.next, 0);
  CHECK_EQ(qsched_run(s, 2, chain_fun, &cc), QSCHED_ERR_CYCLE);
  CHECK_EQ(atomic_load(&cc.next), 0);
  qsched_destroy(s);
}

static void reset_inside_fun(void *ctx, int type, void *data) {
  (void)type;
  int slot = slot_of(data);
  rec_enter(slot);
  qsched_reset(ctx);
  rec_leave(slot);
}

static void test_reset(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_TIMERS);
  for (int i = 0; i < 4; i++) qsched_addres(s, QSCHED_OWNER_NONE, i - 1);
  for (int i = 0; i < 10; i++) add_slot_task(s, i, 0, 1);
  CHECK_EQ(qsched_addunlock(s, 0, 1), QSCHED_OK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  qsched_reset(s);
  CHECK_EQ(qsched_nr_tasks(s), 0);
  CHECK_EQ(qsched_nr_resources(s), 0);
  CHECK(qsched_task_data(s, 0) == NULL);
  CHECK_EQ(qsched_task_timing(s, 0, NULL, NULL, NULL), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_addunlock(s, 0, 1), QSCHED_ERR_TASK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK_EQ(total_runs(), 0);

  CHECK_EQ(qsched_addres(s, QSCHED_OWNER_NONE, QSCHED_RES_NONE), 0);
  CHECK_EQ(add_slot_task(s, 100, 0, 1), 0);
  CHECK_EQ(add_slot_task(s, 101, 0, 1), 1);
  CHECK_EQ(qsched_addlock(s, 0, 1), QSCHED_ERR_RES);
  CHECK_EQ(qsched_addlock(s, 1, 0), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, 1, 0), QSCHED_OK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK_EQ(total_runs(), 2);
  CHECK(ran_before(101, 100));

  /* From inside a task, reset does nothing. */
  qsched_reset(s);
  for (int i = 0; i < 6; i++) CHECK_EQ(qsched_addtask(s, 0, 0, &i, sizeof i, 1), i);
  for (int round = 0; round < 2; round++) {
    CHECK_EQ(run_rec(s, 2, reset_inside_fun, s), QSCHED_OK);
    CHECK_EQ(total_runs(), 6);
    CHECK_EQ(qsched_nr_tasks(s), 6);
  }
  qsched_destroy(s);
}

/* ---- Skipping, costs and priorities ---------------------------------------------- */

static void test_skip(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  /* 0 -> 1(skip) -> 2(skip by flag) -> 3, and 4(skip) alone. */
  add_slot_task(s, 0, 0, 1);
  add_slot_task(s, 1, 0, 1);
  add_slot_task(s, 2, QSCHED_TASK_SKIP, 1);
  add_slot_task(s, 3, 0, 1);
  add_slot_task(s, 4, QSCHED_TASK_SKIP, 1);
  for (int i = 0; i < 3; i++) CHECK_EQ(qsched_addunlock(s, i, i + 1), QSCHED_OK);
  CHECK_EQ(qsched_task_setskip(s, 1, 5), QSCHED_OK);
  CHECK_EQ(qsched_task_setskip(s, -1, 1), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_task_setskip(s, 5, 1), QSCHED_ERR_TASK);
  rec.spin_ns = 20000;
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(0, 3));
  CHECK_EQ(total_runs(), 2);

  CHECK_EQ(qsched_task_setskip(s, 1, 0), QSCHED_OK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(0, 1) && ran_before(1, 3));
  CHECK_EQ(total_runs(), 3);

  CHECK_EQ(qsched_task_setskip(s, 2, 0), QSCHED_OK);
  CHECK_EQ(qsched_task_setskip(s, 4, 0), QSCHED_OK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(0, 1) && ran_before(1, 2) && ran_before(2, 3) && ran_once(4));

  for (int i = 0; i < 5; i++) CHECK_EQ(qsched_task_setskip(s, i, 1), QSCHED_OK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  CHECK_EQ(total_runs(), 0);
  rec.spin_ns = 0;
  qsched_destroy(s);
}

/* On one thread with one queue the ready task with the highest critical-path
 * weight (its cost plus the heaviest chain of dependants) runs first. */
static void test_setcost_priorities(void) {
  struct qsched *s = create_ok(1, QSCHED_FLAG_NONE);
  rec.spin_ns = 0;
  add_slot_task(s, 0, 0, 10);
  add_slot_task(s, 1, 0, 20);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(1, 0));
  CHECK_EQ(qsched_task_setcost(s, 0, 30), QSCHED_OK);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(0, 1));
  CHECK_EQ(qsched_task_setcost(s, 0, -1), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_task_setcost(s, 0, INT64_MIN), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_task_setcost(s, 2, 1), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_task_setcost(s, -1, 1), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_task_setcost(s, 0, 0), QSCHED_OK);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(1, 0));

  /* Task (and slot) 0 of cost 25 against the chain 1 -> 2 -> 3 of cost 10
   * each, whose head weighs 30; then 35 against 30. */
  qsched_reset(s);
  add_slot_task(s, 0, 0, 25);
  for (int i = 1; i <= 3; i++) add_slot_task(s, i, 0, 10);
  CHECK_EQ(qsched_addunlock(s, 1, 2), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, 2, 3), QSCHED_OK);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(1, 0));
  CHECK_EQ(qsched_task_setcost(s, 0, 35), QSCHED_OK);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK(ran_before(0, 1));
  qsched_destroy(s);
}

/* The first n tasks to start were slots[0], slots[1], ... in this order. */
static int ran_first(const int *slots, int n) {
  for (int i = 0; i < n; i++) {
    int earlier = 0;
    for (int k = 0; k < MAX_SLOTS; k++)
      earlier += atomic_load(&rec.runs[k]) > 0 && rec.start[k] < rec.start[slots[i]];
    if (earlier != i) return 0;
  }
  return 1;
}

/* Priorities hold for tasks far apart, in different segments of the
 * scheduler's task storage (ids 0 .. 1023, 1024 .. 3071, 3072 ...), along
 * dependencies that point to higher ids (no sort needed) and to lower ones
 * (sorted), and after costs change.  One thread and one queue: the ready
 * task with the highest weight runs first, the others (cost 5) after these,
 * which are added with cost 1 and given theirs later. */
static void test_priorities_across_segments(void) {
  enum { N = 4000 };
  struct qsched *s = create_ok(1, QSCHED_FLAG_NONE);
  rec.spin_ns = 0;
  for (int i = 0; i < N; i++) {
    int in_chain = i == 0 || i == 1500 || i == 3500 || i == 3999 || i == 2000 || i == 5;
    add_slot_task(s, i, 0, in_chain ? 1 : 5);
  }
  /* Forwards: 0 -> 1500 -> 3500, 110 each (weights 330, 220, 110). */
  const int fwd[] = {0, 1500, 3500};
  for (int i = 0; i < 3; i++) CHECK_EQ(qsched_task_setcost(s, fwd[i], 110), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, 0, 1500), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, 1500, 3500), QSCHED_OK);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK(ran_first(fwd, 3));
  /* Backwards: 3999 -> 2000 -> 5, 200 each (600, 400, 200). */
  const int bwd[] = {3999, 2000, 5};
  for (int i = 0; i < 3; i++) CHECK_EQ(qsched_task_setcost(s, bwd[i], 200), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, 3999, 2000), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, 2000, 5), QSCHED_OK);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  const int both[] = {3999, 2000, 0, 1500, 5, 3500};
  CHECK(ran_first(both, 6));
  /* Only a cost changes: 3500 weighs 1000, so 0 weighs 1220. */
  CHECK_EQ(qsched_task_setcost(s, 3500, 1000), QSCHED_OK);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  const int changed[] = {0, 1500, 3500, 3999, 2000, 5};
  CHECK(ran_first(changed, 6));
  CHECK_EQ(total_runs(), N);
  qsched_destroy(s);
}

/* Costs may be as large as INT64_MAX: weights must not overflow (UBSan). */
static void test_large_costs(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  rec.spin_ns = 0;
  for (int i = 0; i < 6; i++) add_slot_task(s, i, 0, INT64_MAX - i);
  for (int i = 0; i + 1 < 5; i++) CHECK_EQ(qsched_addunlock(s, i, i + 1), QSCHED_OK);
  CHECK_EQ(qsched_task_setcost(s, 5, INT64_MAX), QSCHED_OK);
  CHECK_EQ(run_rec(s, 2, record_fun, NULL), QSCHED_OK);
  for (int i = 0; i + 1 < 5; i++) CHECK(ran_before(i, i + 1));
  CHECK(ran_once(5));
  qsched_destroy(s);
}

/* Task 0 declares a high cost but is quick, task 1 declares none but sleeps.
 * Measured costs turn the priorities around for the next run: whichever
 * task measured longer runs first. */
static void sleepy_fun(void *ctx, int type, void *data) {
  (void)ctx;
  (void)type;
  int slot = slot_of(data);
  rec_enter(slot);
  if (slot == 1) sleep_for(5000000);
  rec_leave(slot);
}

static int64_t measured_ns(const struct qsched *s, qsched_task_t t) {
  int64_t start = -1, end = -1;
  CHECK_EQ(qsched_task_timing(s, t, &start, &end, NULL), QSCHED_OK);
  return end - start;
}

static void test_measured_costs(void) {
  static const unsigned int flags[] = {QSCHED_FLAG_TIMERS, QSCHED_FLAG_MEASURED_COSTS};
  rec.spin_ns = 0;
  for (int k = 0; k < 2; k++) {
    struct qsched *s = create_ok(1, flags[k]);
    int measured = flags[k] & QSCHED_FLAG_MEASURED_COSTS;
    add_slot_task(s, 0, 0, 1000);
    add_slot_task(s, 1, 0, 0);
    CHECK_EQ(run_rec(s, 1, sleepy_fun, NULL), QSCHED_OK);
    CHECK(ran_before(0, 1));
    int64_t quick = measured_ns(s, 0), slow = measured_ns(s, 1);
    CHECK(slow >= 4000000);
    CHECK(quick >= 0);
    CHECK_EQ(run_rec(s, 1, sleepy_fun, NULL), QSCHED_OK);
    CHECK(measured && slow > quick ? ran_before(1, 0) : ran_before(0, 1));
    qsched_destroy(s);
  }
}

/* ---- Threads ----------------------------------------------------------------- */

static void *thread_id_probe(void *arg) {
  *(int *)arg = qsched_thread_id();
  return NULL;
}

/* Another thread, even one started from inside a task, is outside any run. */
static int thread_id_of_new_thread(void) {
  pthread_t th;
  int id = -2;
  CHECK_EQ(pthread_create(&th, NULL, thread_id_probe, &id), 0);
  CHECK_EQ(pthread_join(th, NULL), 0);
  return id;
}

static void probe_fun(void *ctx, int type, void *data) {
  (void)ctx;
  (void)type;
  int slot = slot_of(data);
  rec_enter(slot);
  if (slot == 0) CHECK_EQ(thread_id_of_new_thread(), -1);
  rec_leave(slot);
}

static void run_all_threads(struct qsched *s, int nr_tasks, int nr_threads) {
  CHECK_EQ(run_rec(s, nr_threads, probe_fun, NULL), QSCHED_OK);
  for (int i = 0; i < nr_tasks; i++) CHECK(ran_once(i));
}

static void test_thread_id(void) {
  enum { N = 64 };
  CHECK_EQ(qsched_thread_id(), -1);
  CHECK_EQ(thread_id_of_new_thread(), -1);
  struct qsched *s = create_ok(4, QSCHED_FLAG_NONE);
  for (int q = 0; q < 4; q++) qsched_addres(s, q, QSCHED_RES_NONE);
  for (int i = 0; i < N; i++) {
    add_slot_task(s, i, 0, 1);
    CHECK_EQ(qsched_adduse(s, i, i % 4), QSCHED_OK);
  }
  rec.spin_ns = 20000;
  static const int threads[] = {1, 3, 4, 2, 1, 8};
  for (size_t k = 0; k < sizeof threads / sizeof threads[0]; k++)
    run_all_threads(s, N, threads[k]);
  CHECK_EQ(qsched_thread_id(), -1);
  qsched_destroy(s);

  /* More threads than queues. */
  s = create_ok(1, QSCHED_FLAG_NONE);
  qsched_addres(s, 0, QSCHED_RES_NONE);
  for (int i = 0; i < N; i++) {
    add_slot_task(s, i, 0, 1);
    CHECK_EQ(i % 2 ? qsched_addlock(s, i, 0) : qsched_adduse(s, i, 0), QSCHED_OK);
  }
  run_all_threads(s, N, 4);
  rec.spin_ns = 0;
  qsched_destroy(s);
}

/* Worker threads are created once and kept: every thread that runs a task
 * takes a number the first time (a thread-local mark), so over several runs
 * on 2 threads at most 2 numbers are ever taken.  Threads created anew for
 * each run would take more (a thread that gets no task is simply not
 * counted, so a slow start cannot make this fail). */
static _Thread_local int thread_number;
static atomic_int threads_seen;

static void mark_thread(void *ctx, int type, void *data) {
  (void)ctx;
  (void)type;
  (void)data;
  if (thread_number == 0) thread_number = atomic_fetch_add(&threads_seen, 1) + 1;
  spin_for(20000); /* long enough that both threads get tasks */
}

static void test_threads_reused(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  for (int i = 0; i < 64; i++) CHECK(qsched_addtask(s, 0, 0, NULL, 0, 1) >= 0);
  for (int run = 1; run <= 8; run++) CHECK_EQ(qsched_run(s, 2, mark_thread, NULL), QSCHED_OK);
  CHECK(atomic_load(&threads_seen) >= 1 && atomic_load(&threads_seen) <= 2);
  qsched_destroy(s);
}

/* A thread that is not one of the run's may not change the graph or start
 * another run while the run goes on. */
struct foreign_call {
  struct qsched *s;
  int run_rc, addres_rc, addtask_rc, thread_id;
};

static void *foreign_thread(void *arg) {
  struct foreign_call *fc = arg;
  int slot = 99;
  fc->thread_id = qsched_thread_id();
  fc->run_rc = qsched_run(fc->s, 1, record_fun, NULL);
  fc->addres_rc = qsched_addres(fc->s, QSCHED_OWNER_NONE, QSCHED_RES_NONE);
  fc->addtask_rc = qsched_addtask(fc->s, 0, 0, &slot, sizeof slot, 1);
  return NULL;
}

static void foreign_fun(void *ctx, int type, void *data) {
  struct foreign_call fc = {.s = ctx};
  pthread_t th;
  (void)type;
  rec_enter(slot_of(data));
  CHECK_EQ(pthread_create(&th, NULL, foreign_thread, &fc), 0);
  CHECK_EQ(pthread_join(th, NULL), 0);
  CHECK_EQ(fc.thread_id, -1);
  CHECK_EQ(fc.run_rc, QSCHED_ERR_RUNNING);
  CHECK_EQ(fc.addres_rc, QSCHED_ERR_RUNNING);
  CHECK(is_error(fc.addtask_rc));
  rec_leave(slot_of(data));
}

static void test_foreign_thread(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  add_slot_task(s, 0, 0, 1);
  add_slot_task(s, 1, 0, 1);
  for (int threads = 1; threads <= 2; threads++) {
    CHECK_EQ(run_rec(s, threads, foreign_fun, s), QSCHED_OK);
    CHECK_EQ(total_runs(), 2);
    CHECK_EQ(qsched_nr_tasks(s), 2);
    CHECK_EQ(qsched_nr_resources(s), 0);
  }
  qsched_destroy(s);
}

/* Two schedulers run at the same time from two threads, each a chain whose
 * tasks all lock one resource; neither sees the other's threads or tasks. */
struct parallel_run {
  struct qsched *s;
  struct chain_ctx cc;
  int rc;
};

static void parallel_fun(void *ctx, int type, void *data) {
  struct chain_ctx *cc = ctx;
  int tid = qsched_thread_id();
  CHECK(tid >= 0 && tid < 3);
  chain_fun(cc, type, data);
}

static void *parallel_thread(void *arg) {
  struct parallel_run *pr = arg;
  pr->rc = qsched_run(pr->s, 3, parallel_fun, &pr->cc);
  return NULL;
}

static void test_two_schedulers(void) {
  enum { N = 3000 };
  static struct parallel_run pr[2];
  pthread_t th[2];
  for (int k = 0; k < 2; k++) {
    pr[k].s = create_ok(3, QSCHED_FLAG_NONE);
    qsched_addres(pr[k].s, k, QSCHED_RES_NONE);
    for (int i = 0; i < N; i++) {
      CHECK_EQ(qsched_addtask(pr[k].s, k, 0, &i, sizeof i, 1), i);
      CHECK_EQ(qsched_addlock(pr[k].s, i, 0), QSCHED_OK);
      if (i > 0) CHECK_EQ(qsched_addunlock(pr[k].s, i - 1, i), QSCHED_OK);
    }
  }
  for (int round = 0; round < 3; round++) {
    for (int k = 0; k < 2; k++) {
      atomic_store(&pr[k].cc.next, 0);
      atomic_store(&pr[k].cc.out_of_order, 0);
      CHECK_EQ(pthread_create(&th[k], NULL, parallel_thread, &pr[k]), 0);
    }
    for (int k = 0; k < 2; k++) {
      CHECK_EQ(pthread_join(th[k], NULL), 0);
      CHECK_EQ(pr[k].rc, QSCHED_OK);
      CHECK_EQ(atomic_load(&pr[k].cc.next), N);
      CHECK_EQ(atomic_load(&pr[k].cc.out_of_order), 0);
    }
  }
  for (int k = 0; k < 2; k++) qsched_destroy(pr[k].s);
}

static void test_run_args(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  add_slot_task(s, 0, 0, 1);
  CHECK_EQ(run_rec(s, 0, record_fun, NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(run_rec(s, -1, record_fun, NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(run_rec(s, INT_MIN, record_fun, NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(total_runs(), 0);
  CHECK_EQ(qsched_run(s, 1, NULL, NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK(ran_once(0));
  qsched_destroy(s);

  s = create_ok(1, QSCHED_FLAG_NONE);
  CHECK_EQ(run_rec(s, 3, record_fun, NULL), QSCHED_OK);
  qsched_destroy(s);
}

/* ---- Locks ---------------------------------------------------------------------- */

/* A resource tree: 0 root; 1, 2 its children; 3, 4 under 1; 5 under 2; 6 a
 * separate root.  related[a][b]: a and b are equal or ancestor/descendant. */
static const int tree_parent[7] = {QSCHED_RES_NONE, 0, 0, 1, 1, 2, QSCHED_RES_NONE};

static int is_ancestor_or_self(int a, int b) {
  for (; b != QSCHED_RES_NONE; b = tree_parent[b])
    if (a == b) return 1;
  return 0;
}

static int related(int a, int b) { return is_ancestor_or_self(a, b) || is_ancestor_or_self(b, a); }

static void test_locks_exclusive(void) {
  enum { N = 120, NR_RES = 7 };
  struct qsched *s = create_ok(3, QSCHED_FLAG_NONE);
  int lock_of[N];
  for (int r = 0; r < NR_RES; r++) CHECK_EQ(qsched_addres(s, r % 3, tree_parent[r]), r);
  for (int i = 0; i < N; i++) {
    lock_of[i] = (i * 5 + i / 7) % NR_RES;
    add_slot_task(s, i, 0, i % 4);
    CHECK_EQ(qsched_addlock(s, i, lock_of[i]), QSCHED_OK);
    CHECK_EQ(qsched_adduse(s, i, (i + 1) % NR_RES), QSCHED_OK);
  }
  rec.spin_ns = 30000;
  for (int round = 0; round < 3; round++) {
    CHECK_EQ(run_rec(s, 4, record_fun, NULL), QSCHED_OK);
    int bad = 0;
    for (int a = 0; a < N; a++) {
      CHECK(ran_once(a));
      for (int b = a + 1; b < N; b++)
        bad += related(lock_of[a], lock_of[b]) && overlapped(a, b);
    }
    CHECK_EQ(bad, 0);
  }
  rec.spin_ns = 0;
  qsched_destroy(s);
}

/* A task may lock a resource together with its descendant, or twice: it must
 * still run (it cannot conflict with itself). */
static void test_lock_self_overlap(void) {
  struct qsched *s = create_ok(2, QSCHED_FLAG_NONE);
  for (int r = 0; r < 7; r++) qsched_addres(s, QSCHED_OWNER_NONE, tree_parent[r]);
  add_slot_task(s, 0, 0, 1);
  CHECK_EQ(qsched_addlock(s, 0, 0), QSCHED_OK);
  CHECK_EQ(qsched_addlock(s, 0, 3), QSCHED_OK);
  add_slot_task(s, 1, 0, 1);
  CHECK_EQ(qsched_addlock(s, 1, 5), QSCHED_OK);
  CHECK_EQ(qsched_addlock(s, 1, 2), QSCHED_OK);
  add_slot_task(s, 2, 0, 1);
  CHECK_EQ(qsched_addlock(s, 2, 6), QSCHED_OK);
  int rc = qsched_addlock(s, 2, 6);
  CHECK(rc == QSCHED_OK || is_error(rc));
  rec.spin_ns = 1000;
  for (int threads = 1; threads <= 2; threads++) {
    CHECK_EQ(run_rec(s, threads, record_fun, NULL), QSCHED_OK);
    CHECK(ran_once(0) && ran_once(1) && ran_once(2));
    CHECK(!overlapped(0, 1));
  }
  rec.spin_ns = 0;
  qsched_destroy(s);
}

/* ---- Timings ------------------------------------------------------------------ */

static void test_timing_notsup(void) {
  struct qsched *s = create_ok(1, QSCHED_FLAG_NONE);
  int64_t start, end;
  int thread;
  add_slot_task(s, 0, 0, 1);
  CHECK_EQ(run_rec(s, 1, record_fun, NULL), QSCHED_OK);
  CHECK_EQ(qsched_task_timing(s, 0, &start, &end, &thread), QSCHED_ERR_NOTSUP);
  CHECK_EQ(qsched_write_timings(s, "/tmp/qsched-test-notsup-never-written"),
           QSCHED_ERR_NOTSUP);
  struct stat st;
  CHECK(stat("/tmp/qsched-test-notsup-never-written", &st) != 0);
  qsched_destroy(s);
}

/* Tasks 0..9 sleep 1 ms each in a chain 0 -> 1 -> ... -> 4 and five free
 * ones; 10 and 11 are skipped.  Returns the run's wall time in ns. */
#define TIMED_TASKS 12
#define TIMED_SLEEP_NS 1000000L

static void timed_fun(void *ctx, int type, void *data) {
  (void)ctx;
  (void)type;
  int slot = slot_of(data);
  rec_enter(slot);
  sleep_for(TIMED_SLEEP_NS);
  rec_leave(slot);
}

static long build_and_run_timed(struct qsched *s, int nr_threads) {
  for (int i = 0; i < TIMED_TASKS; i++)
    qsched_addtask(s, 100 + i, i >= 10 ? QSCHED_TASK_SKIP : 0, &i, sizeof i, 1);
  for (int i = 0; i < 4; i++) CHECK_EQ(qsched_addunlock(s, i, i + 1), QSCHED_OK);
  long before = now_ns();
  CHECK_EQ(run_rec(s, nr_threads, timed_fun, NULL), QSCHED_OK);
  return now_ns() - before;
}

static void test_timings_values(void) {
  struct qsched *s = create_ok(3, QSCHED_FLAG_TIMERS);
  long wall = build_and_run_timed(s, 3);
  int64_t start[TIMED_TASKS], end[TIMED_TASKS];
  int thread[TIMED_TASKS];
  for (int i = 0; i < TIMED_TASKS; i++) {
    start[i] = end[i] = -7;
    thread[i] = -7;
    CHECK_EQ(qsched_task_timing(s, i, &start[i], &end[i], &thread[i]), QSCHED_OK);
  }
  for (int i = 0; i < 10; i++) {
    CHECK(start[i] >= 0 && start[i] <= end[i]);
    CHECK(end[i] - start[i] >= TIMED_SLEEP_NS * 9 / 10);
    CHECK(end[i] <= wall + 1000000);
    CHECK_EQ(thread[i], rec.thread[i]);
  }
  for (int i = 0; i < 4; i++) CHECK(end[i] <= start[i + 1]);
  for (int i = 10; i < TIMED_TASKS; i++) {
    CHECK_EQ(thread[i], -1);
    CHECK_EQ(start[i], 0);
    CHECK_EQ(end[i], 0);
  }
  CHECK_EQ(qsched_task_timing(s, 0, NULL, NULL, NULL), QSCHED_OK);
  CHECK_EQ(qsched_task_timing(s, 0, NULL, &end[0], NULL), QSCHED_OK);
  CHECK_EQ(qsched_task_timing(s, -1, NULL, NULL, NULL), QSCHED_ERR_TASK);
  CHECK_EQ(qsched_task_timing(s, TIMED_TASKS, NULL, NULL, NULL), QSCHED_ERR_TASK);
  qsched_destroy(s);
}

/* One parsed line of a timings file. */
struct timing_line {
  int task, type, thread;
  int64_t start, end;
};

/* Parses the timings file at path into lines[] (at most max); returns the
 * number of lines, or -1 if a non-comment line does not parse. */
static int read_timings(const char *path, struct timing_line *lines, int max) {
  char buf[512];
  int n = 0;
  FILE *f = fopen(path, "r");
  CHECK(f != NULL);
  if (f == NULL) return -1;
  while (fgets(buf, sizeof buf, f) != NULL) {
    struct timing_line l;
    char extra;
    if (buf[0] == '#') continue;
    int got = sscanf(buf, "%d %d %d %" SCNd64 " %" SCNd64 " %c", &l.task, &l.type, &l.thread,
                     &l.start, &l.end, &extra);
    if (got != 5 || n == max) {
      fprintf(stderr, "bad timings line: %s", buf);
      n = -1;
      break;
    }
    lines[n++] = l;
  }
  fclose(f);
  return n;
}

static void check_timing_line(const struct qsched *s, const struct timing_line *l) {
  int64_t start, end;
  int thread;
  CHECK(l->task >= 0 && l->task < 10);
  CHECK_EQ(qsched_task_timing(s, l->task, &start, &end, &thread), QSCHED_OK);
  CHECK_EQ(l->type, 100 + l->task);
  CHECK_EQ(l->thread, thread);
  CHECK(l->thread >= 0 && l->thread < 2);
  CHECK_EQ(l->start, start);
  CHECK_EQ(l->end, end);
  CHECK(l->start <= l->end);
}

static void check_timings_file(const struct qsched *s, const char *path) {
  struct timing_line lines[TIMED_TASKS + 1];
  int seen[TIMED_TASKS] = {0};
  int n = read_timings(path, lines, TIMED_TASKS + 1);
  CHECK_EQ(n, 10);
  for (int i = 0; i < n; i++) {
    check_timing_line(s, &lines[i]);
    if (lines[i].task >= 0 && lines[i].task < TIMED_TASKS) seen[lines[i].task]++;
  }
  for (int i = 0; i < 10; i++) CHECK_EQ(seen[i], 1);
}

static void test_write_timings(void) {
  char dir[] = "/tmp/qsched-test-XXXXXX", path[256], tmp[300], bad[300], dir_tmp[300];
  struct stat st;
  CHECK(mkdtemp(dir) != NULL);
  snprintf(path, sizeof path, "%s/timings.txt", dir);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  snprintf(bad, sizeof bad, "%s/no/such/dir/timings.txt", dir);
  snprintf(dir_tmp, sizeof dir_tmp, "%s.tmp", dir);

  struct qsched *s = create_ok(2, QSCHED_FLAG_TIMERS);
  build_and_run_timed(s, 2);
  for (int round = 0; round < 2; round++) {
    CHECK_EQ(qsched_write_timings(s, path), QSCHED_OK);
    CHECK(stat(tmp, &st) != 0);
    check_timings_file(s, path);
  }
  CHECK_EQ(qsched_write_timings(s, bad), QSCHED_ERR_IO);
  CHECK_EQ(qsched_write_timings(s, dir), QSCHED_ERR_IO);
  CHECK_EQ(qsched_write_timings(s, NULL), QSCHED_ERR_INVAL);
  CHECK(stat(path, &st) == 0 && S_ISREG(st.st_mode));
  qsched_destroy(s);
  CHECK_EQ(unlink(path), 0);
  unlink(dir_tmp);
  CHECK_EQ(rmdir(dir), 0);
}

/* The graph file holds exactly what was built: resources with parents, and
 * tasks with type, cost, skip flag, simplified locks, uses and unlocks. */
static void test_write_graph(void) {
  char dir[] = "/tmp/qsched-test-XXXXXX", path[256], line[512];
  CHECK(mkdtemp(dir) != NULL);
  snprintf(path, sizeof path, "%s/graph.txt", dir);
  struct qsched *s = create_ok(1, QSCHED_FLAG_NONE);
  qsched_res_t root = qsched_addres(s, QSCHED_OWNER_NONE, QSCHED_RES_NONE);
  qsched_res_t child = qsched_addres(s, 0, root);
  qsched_task_t a = qsched_addtask(s, 5, 0, NULL, 0, 1200);
  qsched_task_t b = qsched_addtask(s, 6, QSCHED_TASK_SKIP, NULL, 0, 7);
  qsched_task_t c = qsched_addtask(s, 7, 0, NULL, 0, 0);
  CHECK_EQ(qsched_addlock(s, a, child), QSCHED_OK);
  CHECK_EQ(qsched_addlock(s, a, root), QSCHED_OK); /* covers child: child is dropped */
  CHECK_EQ(qsched_adduse(s, b, child), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, a, b), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(s, a, c), QSCHED_OK);
  CHECK_EQ(qsched_write_graph(s, path), QSCHED_OK);
  static const char *const expected[] = {
      "res 0 -1",
      "res 1 0",
      "task 0 5 1200 0 locks 1 0 uses 0 unlocks 2 1 2",
      "task 1 6 7 1 locks 0 uses 1 1 unlocks 0",
      "task 2 7 0 0 locks 0 uses 0 unlocks 0",
  };
  FILE *f = fopen(path, "r");
  CHECK(f != NULL);
  int n = 0, comments = 0;
  while (f && fgets(line, sizeof line, f)) {
    line[strcspn(line, "\n")] = '\0';
    if (line[0] == '#') {
      comments++;
      continue;
    }
    CHECK(n < 5 && strcmp(line, expected[n]) == 0);
    n++;
  }
  if (f) fclose(f);
  CHECK_EQ(n, 5);
  CHECK_EQ(comments, 2);
  CHECK_EQ(qsched_write_graph(NULL, path), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_write_graph(s, NULL), QSCHED_ERR_INVAL);
  CHECK_EQ(qsched_addunlock(s, c, a), QSCHED_OK);
  CHECK_EQ(qsched_write_graph(s, path), QSCHED_ERR_CYCLE);
  qsched_destroy(s);
  CHECK_EQ(unlink(path), 0);
  CHECK_EQ(rmdir(dir), 0);
}

/* ---- Tasks added from inside a run ----------------------------------------------- */

enum { DYN_RECORD, DYN_PARENT, DYN_STARTED, DYN_FORBIDDEN, DYN_NESTED, DYN_MANY };

struct dyn_ctx {
  struct qsched *s;
  qsched_task_t z, r, q, p;     /* static tasks, see the tests */
  qsched_res_t res;
  int nr_static;
};

static qsched_task_t add_dyn(struct dyn_ctx *dc, int type, int slot, unsigned int flags) {
  qsched_task_t t = qsched_addtask(dc->s, type, flags, &slot, sizeof slot, 1);
  CHECK(t >= 0);
  return t;
}

/* Creates 10 -> 11 -> 12(skipped) -> 13 -> q; 10 locks res, 11 uses it;
 * then a skipped task whose payload is too large for the task itself. */
static void dyn_parent(struct dyn_ctx *dc) {
  qsched_task_t d[4];
  for (int i = 0; i < 4; i++) d[i] = add_dyn(dc, DYN_RECORD, 10 + i, i == 2 ? QSCHED_TASK_SKIP : 0);
  for (int i = 0; i < 3; i++) CHECK_EQ(qsched_addunlock(dc->s, d[i], d[i + 1]), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(dc->s, d[3], dc->q), QSCHED_OK);
  CHECK_EQ(qsched_addlock(dc->s, d[0], dc->res), QSCHED_OK);
  CHECK_EQ(qsched_adduse(dc->s, d[1], dc->res), QSCHED_OK);
  CHECK_EQ(qsched_nr_tasks(dc->s), dc->nr_static + 4);
  int *copy = qsched_task_data(dc->s, d[1]);
  CHECK(copy != NULL && *copy == 11);
  /* A payload too large for the task itself goes to the thread's arena. */
  double big[5] = {1, 2, 3, 4, 5};
  qsched_task_t b = qsched_addtask(dc->s, DYN_RECORD, QSCHED_TASK_SKIP, big, sizeof big, 1);
  CHECK(b >= 0);
  double *big_copy = qsched_task_data(dc->s, b);
  CHECK(big_copy != NULL && big_copy != big && (uintptr_t)big_copy % 16 == 0);
  CHECK(big_copy != NULL && big_copy[0] == 1 && big_copy[4] == 5);
}

/* after already ready (r), running (p itself) or done (z): STARTED. */
static void dyn_started(struct dyn_ctx *dc) {
  qsched_task_t d = add_dyn(dc, DYN_RECORD, 10, 0);
  CHECK_EQ(qsched_addunlock(dc->s, d, dc->r), QSCHED_ERR_STARTED);
  CHECK_EQ(qsched_addunlock(dc->s, d, dc->p), QSCHED_ERR_STARTED);
  CHECK_EQ(qsched_addunlock(dc->s, d, dc->z), QSCHED_ERR_STARTED);
  CHECK(is_error(qsched_addunlock(dc->s, d, d)));
  CHECK(is_error(qsched_addunlock(dc->s, dc->z, d)));
  CHECK(is_error(qsched_addlock(dc->s, dc->r, dc->res)));
  CHECK(is_error(qsched_adduse(dc->s, dc->r, dc->res)));
  CHECK_EQ(qsched_addlock(dc->s, d, -1), QSCHED_ERR_RES);
  CHECK_EQ(qsched_addtask(dc->s, -1, 0, NULL, 0, 1), QSCHED_ERR_INVAL);
}

/* Calls that are not allowed from inside a run. */
static void dyn_forbidden(struct dyn_ctx *dc) {
  CHECK_EQ(qsched_run(dc->s, 1, record_fun, NULL), QSCHED_ERR_RUNNING);
  CHECK_EQ(qsched_run(dc->s, 2, record_fun, NULL), QSCHED_ERR_RUNNING);
  CHECK_EQ(qsched_addres(dc->s, QSCHED_OWNER_NONE, QSCHED_RES_NONE), QSCHED_ERR_RUNNING);
  qsched_reset(dc->s);
}

/* The static task creates slot 10, and each dynamic one the next slot, up
 * to slot 14. */
static void dyn_nested(struct dyn_ctx *dc, int slot) {
  if (slot < 14) add_dyn(dc, DYN_NESTED, slot < 10 ? 10 : slot + 1, 0);
}

/* Creates 2000 tasks with 64 bytes of data each (slot 100 + i, then a
 * pattern), then checks that its own data survived the growth. */
static void dyn_many(struct dyn_ctx *dc, const int *data) {
  unsigned char buf[64];
  for (int i = 0; i < 2000; i++) {
    int slot = 100 + i;
    memcpy(buf, &slot, sizeof slot);
    for (size_t k = sizeof slot; k < sizeof buf; k++) buf[k] = (unsigned char)(slot + k);
    CHECK(qsched_addtask(dc->s, DYN_RECORD, 0, buf, sizeof buf, 1) >= 0);
  }
  CHECK_EQ(*data, 0);
}

static void dyn_fun(void *ctx, int type, void *data) {
  struct dyn_ctx *dc = ctx;
  int slot = slot_of(data);
  rec_enter(slot);
  switch (type) {
    case DYN_PARENT: dyn_parent(dc); break;
    case DYN_STARTED: dyn_started(dc); break;
    case DYN_FORBIDDEN: dyn_forbidden(dc); break;
    case DYN_NESTED: dyn_nested(dc, slot); break;
    case DYN_MANY: dyn_many(dc, data); break;
    default: break;
  }
  if (slot >= 100) {
    const unsigned char *p = data;
    for (size_t k = sizeof slot; k < 64; k++) CHECK(p[k] == (unsigned char)(slot + k));
  }
  rec_leave(slot);
}

/* Static p(0) -> q(1), t(2) locking res like dynamic task 10.  p creates
 * 10 -> 11 -> 12(skipped) -> 13 -> q, and a skipped task with a large
 * payload. */
static void test_dynamic_children(void) {
  static struct dyn_ctx dc;
  dc.s = create_ok(3, QSCHED_FLAG_NONE);
  dc.res = qsched_addres(dc.s, 1, QSCHED_RES_NONE);
  dc.p = add_dyn(&dc, DYN_PARENT, 0, 0);
  dc.q = add_dyn(&dc, DYN_RECORD, 1, 0);
  qsched_task_t t = add_dyn(&dc, DYN_RECORD, 2, 0);
  CHECK_EQ(qsched_addlock(dc.s, t, dc.res), QSCHED_OK);
  CHECK_EQ(qsched_addunlock(dc.s, dc.p, dc.q), QSCHED_OK);
  dc.nr_static = 3;
  rec.spin_ns = 20000;
  for (int threads = 1; threads <= 3; threads++) {
    CHECK_EQ(run_rec(dc.s, threads, dyn_fun, &dc), QSCHED_OK);
    CHECK(ran_before(0, 10) && ran_before(10, 11) && ran_before(11, 13));
    CHECK(ran_before(13, 1) && ran_once(2) && !overlapped(2, 10));
    CHECK_EQ(total_runs(), 6);
    /* The 5 tasks p created keep their ids until the graph changes or runs. */
    CHECK_EQ(qsched_nr_tasks(dc.s), 3 + 5);
    CHECK(qsched_task_data(dc.s, 3) != NULL);
    CHECK(qsched_task_data(dc.s, 3 + 5) == NULL);
  }
  /* Adding a task outside a run drops them: the new id follows the static ones. */
  CHECK_EQ(add_dyn(&dc, DYN_RECORD, 3, 0), 3);
  CHECK_EQ(qsched_nr_tasks(dc.s), 4);
  rec.spin_ns = 0;
  qsched_destroy(dc.s);
}

/* Static z(0) -> p(1), r(2) free.  p may not make anything wait for z, r or
 * itself, nor change tasks it did not create. */
static void test_dynamic_started(void) {
  static struct dyn_ctx dc;
  dc.s = create_ok(2, QSCHED_FLAG_NONE);
  dc.res = qsched_addres(dc.s, QSCHED_OWNER_NONE, QSCHED_RES_NONE);
  dc.z = add_dyn(&dc, DYN_RECORD, 0, 0);
  dc.p = add_dyn(&dc, DYN_STARTED, 1, 0);
  dc.r = add_dyn(&dc, DYN_RECORD, 2, 0);
  CHECK_EQ(qsched_addunlock(dc.s, dc.z, dc.p), QSCHED_OK);
  for (int threads = 1; threads <= 2; threads++) {
    CHECK_EQ(run_rec(dc.s, threads, dyn_fun, &dc), QSCHED_OK);
    CHECK(ran_before(0, 1) && ran_once(2) && ran_before(1, 10));
    CHECK_EQ(total_runs(), 4);
  }
  qsched_destroy(dc.s);
}

static void test_dynamic_forbidden(void) {
  static struct dyn_ctx dc;
  dc.s = create_ok(2, QSCHED_FLAG_NONE);
  qsched_addres(dc.s, QSCHED_OWNER_NONE, QSCHED_RES_NONE);
  for (int i = 0; i < 8; i++) add_dyn(&dc, DYN_FORBIDDEN, i, 0);
  rec.spin_ns = 10000;
  for (int round = 0; round < 2; round++) {
    CHECK_EQ(run_rec(dc.s, 2, dyn_fun, &dc), QSCHED_OK);
    CHECK_EQ(total_runs(), 8);
    CHECK_EQ(qsched_nr_tasks(dc.s), 8);
    CHECK_EQ(qsched_nr_resources(dc.s), 1);
  }
  rec.spin_ns = 0;
  qsched_destroy(dc.s);
}

static void test_dynamic_nested_and_many(void) {
  static struct dyn_ctx dc;
  dc.s = create_ok(2, QSCHED_FLAG_NONE);
  add_dyn(&dc, DYN_MANY, 0, 0);
  add_dyn(&dc, DYN_NESTED, 1, 0);
  for (int threads = 1; threads <= 2; threads++) {
    CHECK_EQ(run_rec(dc.s, threads, dyn_fun, &dc), QSCHED_OK);
    CHECK(ran_before(1, 10));
    for (int i = 10; i < 14; i++) CHECK(ran_before(i, i + 1));
    for (int i = 100; i < 2100; i++) CHECK(ran_before(0, i));
    CHECK_EQ(total_runs(), 2 + 5 + 2000);
    CHECK_EQ(qsched_nr_tasks(dc.s), 2 + 5 + 2000); /* kept until the next run */
  }
  qsched_destroy(dc.s);
}

/* Timings after a run with dynamic tasks: the static tasks are all there. */
static void test_dynamic_timings(void) {
  static struct dyn_ctx dc;
  char dir[] = "/tmp/qsched-test-XXXXXX", path[256];
  struct timing_line lines[64];
  int seen[4] = {0};
  CHECK(mkdtemp(dir) != NULL);
  snprintf(path, sizeof path, "%s/timings.txt", dir);
  dc.s = create_ok(2, QSCHED_FLAG_TIMERS);
  dc.res = qsched_addres(dc.s, QSCHED_OWNER_NONE, QSCHED_RES_NONE);
  dc.p = add_dyn(&dc, DYN_PARENT, 0, 0);
  dc.q = add_dyn(&dc, DYN_RECORD, 1, 0);
  add_dyn(&dc, DYN_RECORD, 2, 0);
  CHECK_EQ(qsched_addunlock(dc.s, dc.p, dc.q), QSCHED_OK);
  dc.nr_static = 3;
  CHECK_EQ(run_rec(dc.s, 2, dyn_fun, &dc), QSCHED_OK);
  CHECK_EQ(qsched_write_timings(dc.s, path), QSCHED_OK);
  int n = read_timings(path, lines, 64);
  CHECK(n >= 3);
  for (int i = 0; i < n; i++) {
    CHECK(lines[i].thread >= 0 && lines[i].thread < 2 && lines[i].start <= lines[i].end);
    if (lines[i].task >= 0 && lines[i].task < 3) seen[lines[i].task]++;
  }
  CHECK(seen[0] == 1 && seen[1] == 1 && seen[2] == 1);
  qsched_destroy(dc.s);
  CHECK_EQ(unlink(path), 0);
  CHECK_EQ(rmdir(dir), 0);
}

/* ---- Main --------------------------------------------------------------------- */

struct test {
  const char *name;
  void (*fun)(void);
};

static const struct test tests[] = {
    {"version", test_version},
    {"strerror", test_strerror},
    {"create_destroy", test_create_destroy},
    {"null_scheduler", test_null_scheduler},
    {"addres", test_addres},
    {"addtask_args", test_addtask_args},
    {"task_data_copy", test_task_data_copy},
    {"lock_use_args", test_lock_use_args},
    {"unlock_args", test_unlock_args},
    {"dependencies", test_dependencies},
    {"cycles", test_cycles},
    {"rerun", test_rerun},
    {"graph_changes", test_graph_changes},
    {"long_chain", test_long_chain},
    {"reset", test_reset},
    {"skip", test_skip},
    {"setcost_priorities", test_setcost_priorities},
    {"priorities_across_segments", test_priorities_across_segments},
    {"large_costs", test_large_costs},
    {"measured_costs", test_measured_costs},
    {"thread_id", test_thread_id},
    {"threads_reused", test_threads_reused},
    {"foreign_thread", test_foreign_thread},
    {"two_schedulers", test_two_schedulers},
    {"run_args", test_run_args},
    {"locks_exclusive", test_locks_exclusive},
    {"lock_self_overlap", test_lock_self_overlap},
    {"timing_notsup", test_timing_notsup},
    {"timings_values", test_timings_values},
    {"write_timings", test_write_timings},
    {"write_graph", test_write_graph},
    {"dynamic_children", test_dynamic_children},
    {"dynamic_started", test_dynamic_started},
    {"dynamic_forbidden", test_dynamic_forbidden},
    {"dynamic_nested_and_many", test_dynamic_nested_and_many},
    {"dynamic_timings", test_dynamic_timings},
};

int main(void) {
  signal(SIGALRM, on_watchdog);
  for (size_t i = 0; i < sizeof tests / sizeof tests[0]; i++) {
    int before = atomic_load(&nr_failures);
    current_test = tests[i].name;
    alarm(WATCHDOG_SECONDS);
    tests[i].fun();
    printf("%-26s %s\n", tests[i].name, atomic_load(&nr_failures) == before ? "ok" : "FAILED");
    fflush(stdout);
  }
  alarm(0);
  int failed = atomic_load(&nr_failures);
  printf("test_api: %d failed check%s\n", failed, failed == 1 ? "" : "s");
  return failed ? 1 : 0;
}
