/*
 * comm.c - MPI send and receive tasks.
 *
 * A comm task is an ordinary task (dependencies, locks, uses) whose "work"
 * is posting MPI_Isend or MPI_Irecv once it is ready.  It then stays
 * outstanding, its locks held, while threads go on with other tasks; idle
 * threads, and every thread after each task, test the outstanding requests
 * (MPI_Testsome, one thread at a time, never waiting for the lock) and
 * complete the tasks whose messages are done, releasing their dependants.
 * No thread ever blocks in MPI, and there is no barrier.
 *
 * With MPI_THREAD_MULTIPLE, messages are posted concurrently by whichever
 * thread runs the task; with MPI_THREAD_SERIALIZED every MPI call is made
 * under one mutex.  Lower levels work with a single thread only.
 */
#include "internal.h"

#include <stdlib.h>

#if QSCHED_HAVE_MPI

struct comm_spec {
  void *buf;
  int count;
  MPI_Datatype type;
  int peer, tag;
  MPI_Comm comm;
};

struct comm_state {
  pthread_mutex_t lock; /* the request list; every MPI call when serialized */
  bool multiple;
  int cap, n;
  MPI_Request *requests;
  int *tasks;
  int *indices;
  atomic_int outstanding;
};

static qsched_task_t add_comm(struct qsched *s, int type, void *buf, int count,
                              MPI_Datatype dtype, int peer, int tag, MPI_Comm comm,
                              int64_t cost) {
  if (!s || count < 0 || (count > 0 && !buf)) return QSCHED_ERR_INVAL;
  if (atomic_load(&s->running)) return QSCHED_ERR_RUNNING;
  struct comm_spec spec = {buf, count, dtype, peer, tag, comm};
  return qs_addtask_any(s, type, 0, &spec, sizeof spec, cost);
}

qsched_task_t qsched_addsend(struct qsched *s, const void *buf, int count,
                             MPI_Datatype type, int dest, int tag, MPI_Comm comm,
                             int64_t cost) {
  return add_comm(s, QSCHED_TYPE_SEND, (void *)buf, count, type, dest, tag, comm, cost);
}

qsched_task_t qsched_addrecv(struct qsched *s, void *buf, int count, MPI_Datatype type,
                             int source, int tag, MPI_Comm comm, int64_t cost) {
  return add_comm(s, QSCHED_TYPE_RECV, buf, count, type, source, tag, comm, cost);
}

static struct comm_state *state(const struct qsched *s) { return s->comm; }

static int grow_state(struct comm_state *c, int cap) {
  if (cap <= c->cap) return QSCHED_OK;
  MPI_Request *r = realloc(c->requests, sizeof(*r) * (size_t)cap);
  if (r) c->requests = r;
  int *t = realloc(c->tasks, sizeof(int) * (size_t)cap);
  if (t) c->tasks = t;
  int *i = realloc(c->indices, sizeof(int) * (size_t)cap);
  if (i) c->indices = i;
  if (!r || !t || !i) return QSCHED_ERR_NOMEM;
  c->cap = cap;
  return QSCHED_OK;
}

int qs_comm_prepare(struct qsched *s, int nr_threads) {
  if (s->nr_comm == 0) return QSCHED_OK;
  int initialized = 0, finalized = 0, level = MPI_THREAD_SINGLE;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (!initialized || finalized) return QSCHED_ERR_MPI;
  MPI_Query_thread(&level);
  if (nr_threads > 1 && level < MPI_THREAD_SERIALIZED) return QSCHED_ERR_MPI;
  if (!s->comm) {
    struct comm_state *c = calloc(1, sizeof(*c));
    if (!c) return QSCHED_ERR_NOMEM;
    if (pthread_mutex_init(&c->lock, NULL)) {
      free(c);
      return QSCHED_ERR_NOMEM;
    }
    s->comm = c;
  }
  struct comm_state *c = state(s);
  c->multiple = level == MPI_THREAD_MULTIPLE;
  c->n = 0;
  atomic_store(&c->outstanding, 0);
  return grow_state(c, s->nr_comm);
}

static int post(const struct qs_task *t, MPI_Request *req) {
  const struct comm_spec *m = qs_task_data(t);
  int rc = t->type == QSCHED_TYPE_SEND
               ? MPI_Isend(m->buf, m->count, m->type, m->peer, m->tag, m->comm, req)
               : MPI_Irecv(m->buf, m->count, m->type, m->peer, m->tag, m->comm, req);
  return rc == MPI_SUCCESS ? QSCHED_OK : QSCHED_ERR_MPI;
}

void qs_comm_start(struct qsched *s, struct qs_thread *th, int id) {
  struct comm_state *c = state(s);
  struct qs_task *t = qs_task(s, id);
  struct qs_aux *times = s->flags & QSCHED_FLAG_TIMERS ? qs_aux(s, id) : NULL;
  if (times) times->tic = qs_now_ns() - s->t0_ns;
  MPI_Request req = MPI_REQUEST_NULL;
  int err = QSCHED_OK;
  if (c->multiple) err = post(t, &req);
  pthread_mutex_lock(&c->lock);
  if (!c->multiple) err = post(t, &req);
  if (err == QSCHED_OK) {
    c->requests[c->n] = req;
    c->tasks[c->n] = id;
    c->n++;
    atomic_fetch_add(&c->outstanding, 1);
  }
  pthread_mutex_unlock(&c->lock);
  if (err != QSCHED_OK) {
    /* Complete it anyway so the run ends; qsched_run reports the error. */
    atomic_store(&s->run_error, err);
    if (times) times->toc = times->tic;
    qs_complete(s, th, id, true);
  }
}

bool qs_comm_outstanding(const struct qsched *s) {
  const struct comm_state *c = state(s);
  return c && atomic_load_explicit(&((struct comm_state *)c)->outstanding,
                                   memory_order_relaxed) > 0;
}

/* Drop the finished requests from the list, keeping the others in order. */
static void compact(struct comm_state *c) {
  int kept = 0;
  for (int i = 0; i < c->n; i++) {
    if (c->requests[i] == MPI_REQUEST_NULL) continue;
    c->requests[kept] = c->requests[i];
    c->tasks[kept] = c->tasks[i];
    kept++;
  }
  c->n = kept;
}

bool qs_comm_poll(struct qsched *s, struct qs_thread *th) {
  struct comm_state *c = state(s);
  if (pthread_mutex_trylock(&c->lock) != 0) return false;
  int finished = 0;
  if (c->n > 0 &&
      MPI_Testsome(c->n, c->requests, &finished, c->indices, MPI_STATUSES_IGNORE) != MPI_SUCCESS) {
    /* With MPI_ERRORS_RETURN the requests may never complete: give up on
     * all of them so that the run ends, and report the error. */
    atomic_store(&s->run_error, QSCHED_ERR_MPI);
    for (int k = 0; k < c->n; k++) {
      c->indices[k] = k;
      c->requests[k] = MPI_REQUEST_NULL;
    }
    finished = c->n;
  }
  if (finished == MPI_UNDEFINED) finished = 0;
  for (int k = 0; k < finished; k++) {
    int id = c->tasks[c->indices[k]];
    if (s->flags & QSCHED_FLAG_TIMERS) qs_aux(s, id)->toc = qs_now_ns() - s->t0_ns;
    atomic_fetch_sub(&c->outstanding, 1);
    /* Completing under the lock is safe: it only touches queues. */
    qs_complete(s, th, id, true);
  }
  if (finished > 0) compact(c);
  pthread_mutex_unlock(&c->lock);
  return finished > 0;
}

void qs_comm_free(struct qsched *s) {
  struct comm_state *c = state(s);
  if (!c) return;
  pthread_mutex_destroy(&c->lock);
  free(c->requests);
  free(c->tasks);
  free(c->indices);
  free(c);
  s->comm = NULL;
}

#else /* without MPI there are no comm tasks: these are never reached */

int qs_comm_prepare(struct qsched *s, int nr_threads) {
  (void)nr_threads;
  return s->nr_comm ? QSCHED_ERR_NOTSUP : QSCHED_OK;
}
void qs_comm_start(struct qsched *s, struct qs_thread *th, int id) { qs_complete(s, th, id, true); }
bool qs_comm_poll(struct qsched *s, struct qs_thread *th) {
  (void)s;
  (void)th;
  return false;
}
bool qs_comm_outstanding(const struct qsched *s) {
  (void)s;
  return false;
}
void qs_comm_free(struct qsched *s) { (void)s; }

#endif
