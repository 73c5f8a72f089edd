/* proxy.c - a step's messages between ranks, as tasks of the step's graph
 * (Schaller et al. 2016, section 3: communication as tasks).
 *
 * A foreign top cell F takes part in a step when one of this rank's
 * hydro tasks meets it: a pair (T, F) with T local, both with gas and one
 * of them active.  Its owner decides the same from the same facts (the
 * counts of both cells, held by both ranks since each is the other's
 * proxy, and the cells' step ends, reduced every step), so each message
 * has exactly one send and one receive:
 *
 *   owner:    drift(T) [packs] -> send_xv(T, r)      ghost(T) [packs] -> send_rho(T, r)
 *   rank r:   recv_xv(F) -> unpack_xv(F) -> sort(F) -> density pairs
 *             recv_rho(F), density pairs, ghosts of F's local neighbours
 *             -> unpack_rho(F) -> force pairs
 *
 * The positions come straight into F's slice (nothing reads it before
 * their unpack); the densities go through a buffer, since this rank's
 * density tasks write F's copy until they end.  A message is the cell's
 * whole slice of struct part in its owner's order, which the proxy shares
 * (exchange.c).  Sends and receives are libquicksched's MPI tasks: posted
 * when their dependencies end and completed while other tasks run. */
#include <stdlib.h>
#include <string.h>

#include "domain/messages.h"
#include "engine/physics_module.h"
#include "engine/task_types.h"

enum { SEND_XV = 1, SEND_RHO = 2 };

/* Whether a hydro pair task joins top cells a and b this step. */
static int pair_works(const struct engine *e, const struct cell *a,
                      const struct cell *b) {
  return a->hydro.count && b->hydro.count &&
         (cell_is_active_hydro(a, e->ti_current) ||
          cell_is_active_hydro(b, e->ti_current));
}

/* Calls fn(ctx, N) for the 26 neighbours N of top cell T that exist. */
static void for_neighbours(const struct engine *e, const struct cell *T,
                           void (*fn)(void *ctx, const struct cell *N),
                           void *ctx) {
  const struct space *s = &e->space;
  const int c = top_index(e, T), n1 = s->cdim[1], n2 = s->cdim[2];
  const int i = c / (n1 * n2), j = (c / n2) % n1, k = c % n2;
  for (int o = 0; o < 27; o++) {
    if (o == 13) continue; /* T itself */
    const int off[3] = {o / 9 - 1, (o / 3) % 3 - 1, o % 3 - 1};
    double shift[3];
    const struct cell *N = space_top_neighbour(s, i, j, k, off, shift);
    if (N && N != T) fn(ctx, N);
  }
}

/* ---- the receiving side ---- */

struct local_pair {
  const struct engine *e;
  const struct cell *T;
  int found;
};

static void note_local_pair(void *ctx, const struct cell *N) {
  struct local_pair *l = ctx;
  l->found |= N->local && pair_works(l->e, l->T, N);
}

int domain_add_foreign_cell_tasks(struct engine *e, struct cell *T, int touched) {
  struct domain *d = &e->dom;
  T->t_drift = T->t_kick2 = T->t_timestep = T->t_kick1 = -1;
  /* touched by some module; the gas comes when hydro's tasks need it */
  struct local_pair l = {e, T, 0};
  if (touched && e->with_hydro) for_neighbours(e, T, note_local_pair, &l);
  if (!l.found) return 0;
  const int c = top_index(e, T);
  qsched_task_t recv =
      qsched_addrecv(e->sched, T->hydro.parts, T->hydro.count, d->part_type,
                     T->owner, message_tag(c, KIND_XV), d->comm, MESSAGE_PRIORITY);
  T->t_drift = graph_add_task(e, TASK_UNPACK_XV, T, NULL, 0, NULL);
  return recv < 0 || T->t_drift < 0 || graph_depend(e, recv, T->t_drift);
}

struct ghost_deps {
  struct engine *e;
  qsched_task_t unpack;
  int rc;
};

static void after_local_ghost(void *ctx, const struct cell *N) {
  struct ghost_deps *g = ctx;
  if (N->local && !g->rc) g->rc = graph_depend(g->e, N->hydro.t_ghost, g->unpack);
}

/* F's densities: active F only (its owner ran its ghost), touched here. */
static int add_density_receive(struct engine *e, struct cell *F) {
  struct domain *d = &e->dom;
  if (F->t_drift < 0 || !cell_is_active_hydro(F, e->ti_current)) return 0;
  const int c = top_index(e, F);
  struct domain_buffer *b = domain_buffer_ensure(&d->rho, e->space.nr_top, c,
                                   (size_t)F->hydro.count * sizeof(struct part));
  if (!b) return -1;
  qsched_task_t recv =
      qsched_addrecv(e->sched, b->data, F->hydro.count, d->part_type, F->owner,
                     message_tag(c, KIND_RHO), d->comm, MESSAGE_PRIORITY);
  F->hydro.t_ghost = graph_add_task(e, TASK_UNPACK_RHO, F, NULL, 0, NULL);
  if (recv < 0 || F->hydro.t_ghost < 0 || graph_depend(e, recv, F->hydro.t_ghost))
    return -1;
  /* the local ghosts next to F read its positions while they redo
   * densities: the unpack, which rewrites F's particles, waits for them */
  struct ghost_deps g = {e, F->hydro.t_ghost, 0};
  for_neighbours(e, F, after_local_ghost, &g);
  return g.rc;
}

void domain_task_unpack_xv(struct engine *e, const struct task_args *a) {
  struct cell *T = a->ci;
  T->ti_drift = e->ti_current;
  T->hydro.sorted = 0; /* the owner's drift moved them: sort afresh */
  cell_update_h_max(T);
  cell_update_hydro_ti_end_min(T);
}

void domain_task_unpack_rho(struct engine *e, const struct task_args *a) {
  struct cell *T = a->ci;
  memcpy(T->hydro.parts, e->dom.rho[top_index(e, T)].data,
         (size_t)T->hydro.count * sizeof *T->hydro.parts);
  cell_update_h_max(T);
}

/* ---- the sending side ---- */

struct needs {
  const struct engine *e;
  const struct cell *T;
  unsigned char *rank_needs; /* per rank */
};

static void note_need(void *ctx, const struct cell *N) {
  struct needs *n = ctx;
  if (!N->local && pair_works(n->e, n->T, N)) n->rank_needs[N->owner] = 1;
}

static int add_sends(struct engine *e, struct cell *T, unsigned char *rank_needs) {
  struct domain *d = &e->dom;
  const int c = top_index(e, T);
  memset(rank_needs, 0, (size_t)d->nr_ranks);
  struct needs n = {e, T, rank_needs};
  for_neighbours(e, T, note_need, &n);
  const size_t bytes = (size_t)T->hydro.count * sizeof(struct part);
  const int active = cell_is_active_hydro(T, e->ti_current);
  for (int r = 0; r < d->nr_ranks; r++) {
    if (!rank_needs[r]) continue;
    struct domain_buffer *xv = domain_buffer_ensure(&d->xv, e->space.nr_top, c, bytes);
    struct domain_buffer *rho = active ? domain_buffer_ensure(&d->rho, e->space.nr_top, c, bytes) : NULL;
    if (!xv || (active && !rho)) return -1;
    d->step_sends[c] |= SEND_XV | (active ? SEND_RHO : 0);
    d->messages += active ? 2 : 1;
    d->bytes_sent += (long long)bytes * (active ? 2 : 1);
    qsched_task_t s = qsched_addsend(e->sched, xv->data, T->hydro.count,
                                     d->part_type, r, message_tag(c, KIND_XV), d->comm,
                                     MESSAGE_PRIORITY);
    if (s < 0 || graph_depend(e, T->t_drift, s)) return -1;
    if (!active) continue;
    s = qsched_addsend(e->sched, rho->data, T->hydro.count, d->part_type, r,
                       message_tag(c, KIND_RHO), d->comm, MESSAGE_PRIORITY);
    if (s < 0 || graph_depend(e, T->hydro.t_ghost, s)) return -1;
  }
  return 0;
}

int domain_add_comm_tasks(struct engine *e) {
  struct domain *d = &e->dom;
  if (d->nr_ranks == 1) return 0;
  const int nr_top = e->space.nr_top;
  unsigned char *rank_needs = malloc((size_t)d->nr_ranks);
  if (!d->step_sends) d->step_sends = malloc((size_t)nr_top);
  if (!rank_needs || !d->step_sends) {
    free(rank_needs);
    return -1;
  }
  memset(d->step_sends, 0, (size_t)nr_top);
  int rc = 0;
  for (int c = 0; c < nr_top && !rc; c++) {
    struct cell *T = &e->space.top[c];
    rc = T->local ? (T->hydro.count ? add_sends(e, T, rank_needs) : 0)
                  : add_density_receive(e, T);
  }
  free(rank_needs);
  return rc;
}

static void pack(struct engine *e, struct cell *T, int bit,
                 struct domain_buffer *set) {
  const int c = top_index(e, T);
  if (e->dom.nr_ranks == 1 || !(e->dom.step_sends[c] & bit)) return;
  memcpy(set[c].data, T->hydro.parts, (size_t)T->hydro.count * sizeof *T->hydro.parts);
}

void domain_pack_xv(struct engine *e, struct cell *T) {
  pack(e, T, SEND_XV, e->dom.xv);
}

void domain_pack_rho(struct engine *e, struct cell *T) {
  pack(e, T, SEND_RHO, e->dom.rho);
}

struct domain_buffer *domain_buffer_ensure(struct domain_buffer **set, int nr_top,
                                           int c, size_t bytes) {
  if (!*set && !(*set = calloc((size_t)nr_top, sizeof **set))) return NULL;
  struct domain_buffer *b = &(*set)[c];
  if (b->bytes < bytes) {
    void *data = realloc(b->data, bytes);
    if (!data) return NULL;
    b->data = data;
    b->bytes = bytes;
  }
  return b;
}

static void free_set(struct domain_buffer **set, int n) {
  for (int c = 0; *set && c < n; c++) free((*set)[c].data);
  free(*set);
  *set = NULL;
}

void domain_free_buffers(struct domain *d) {
  free_set(&d->xv, d->nr_owned);
  free_set(&d->rho, d->nr_owned);
  free(d->step_sends);
  free(d->gparts_here);
  d->step_sends = NULL;
  d->gparts_here = NULL;
}
