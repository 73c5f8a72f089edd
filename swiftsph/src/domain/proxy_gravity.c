/* proxy_gravity.c - gravity's messages between ranks.
 *
 * Each step with active gparts, after the local multipoles are built
 * (module_gravity.c's before_graph), every rank gets every top cell's
 * top-level tensors (domain_share_top_tensors): the long-range tasks take
 * far cells' multipoles from them, and the pair kinds of top cells
 * (gravity_top_pair_kind) come out the same on every rank.  When local
 * pair tasks meet a foreign top cell F (their top multipoles fail the
 * criterion, the local one active), F's owner sends F's gparts, and
 * this rank receives them straight into F's proxy slice; the unpack then
 * builds F's multipoles below its top (the top's came with the others)
 * and makes F a source only: a pair across ranks runs on both, each
 * computing the forces on its own cell.
 * This happens in a graph of its own before the step's graph is built
 * (domain_exchange_gparts), since the step's gravity tasks are chosen
 * from the multipoles of the cells they meet, foreign ones too - the
 * split of a large pair into its children's tasks among them - and so
 * come out as one process chooses them:
 *
 *   owner:  [multipoles(F)] -> allgather of top tensors -> send_gparts(F, r)
 *   rank r:                                   recv_gparts(F) -> unpack_gparts(F)
 *
 * A cell whose particles are too far for any rank to copy meets foreign
 * cells by its multipole only (gravity_cells_may_pair), so a pair kind
 * never asks for particles that are not here. */
#include <stdlib.h>
#include <string.h>

#include "domain/messages.h"
#include "engine/physics_module.h"
#include "engine/runner.h"
#include "engine/task_types.h"
#include "gravity/gravity_tasks.h"

int domain_share_top_tensors(struct engine *e, struct sph_error *err) {
  struct domain *d = &e->dom;
  struct space *s = &e->space;
  if (d->nr_ranks == 1) return 0;
  const int size = (int)sizeof(struct gravity_tensors);
  int *counts = calloc(2 * (size_t)d->nr_ranks, sizeof *counts);
  int *order = malloc((size_t)s->nr_top * sizeof *order);
  struct gravity_tensors *mine = malloc(((size_t)s->nr_top + 1) * sizeof *mine);
  struct gravity_tensors *all = malloc(((size_t)s->nr_top + 1) * sizeof *all);
  int rc = counts && order && mine && all ? 0 : -1;
  if (domain_agree(d, rc, err)) goto out;
  /* rank by rank, each rank's cells in index order */
  int *displ = counts + d->nr_ranks, n = 0, at = 0;
  for (int c = 0; c < s->nr_top; c++) counts[s->top[c].owner]++;
  for (int r = 0; r < d->nr_ranks; r++) {
    displ[r] = at * size;
    at += counts[r];
    counts[r] *= size;
  }
  at = 0; /* order[c]: where cell c's tensors land in `all` */
  for (int r = 0; r < d->nr_ranks; r++)
    for (int c = 0; c < s->nr_top; c++)
      if (s->top[c].owner == r) order[c] = at++;
  for (int c = 0; c < s->nr_top; c++)
    if (s->top[c].local) mine[n++] = *s->top[c].grav.tensors;
  rc = MPI_Allgatherv(mine, n * size, MPI_BYTE, all, counts, displ, MPI_BYTE,
                      d->comm) == MPI_SUCCESS ? 0 : -1;
  for (int c = 0; c < s->nr_top && !rc; c++)
    if (!s->top[c].local) *s->top[c].grav.tensors = all[order[c]];
  if (rc) sph_fail(err, "MPI: cannot share the top multipoles");
out:
  free(counts);
  free(order);
  free(mine);
  free(all);
  return rc;
}

static int active(const struct engine *e, const struct cell *T) {
  return T->grav.count && cell_is_active_gravity(T, e->ti_current);
}

int domain_gravity_needs(const struct engine *e, const struct cell *sink,
                         const struct cell *source) {
  double shift[3];
  return sink != source && source->grav.count && active(e, sink) &&
         gravity_top_pair_kind(&e->grav, &e->space, sink, source, shift) ==
             GRAVITY_TOP_PAIR;
}

/* Foreign top cell T, whose gparts local pair tasks need: the receive
 * straight into its slice, then the unpack. */
static int add_receive(struct engine *e, struct cell *T) {
  struct domain *d = &e->dom;
  const int c = top_index(e, T);
  qsched_task_t recv =
      qsched_addrecv(e->sched, T->grav.parts, T->grav.count, d->gpart_type, T->owner,
                     message_tag(c, KIND_GPARTS), d->comm, MESSAGE_PRIORITY);
  qsched_task_t unpack = graph_add_task(e, TASK_UNPACK_GPARTS, T, NULL, 0, NULL);
  return recv < 0 || unpack < 0 || graph_depend(e, recv, unpack);
}

/* A foreign cell is a source only: its forces are its owner's to
 * compute.  No gpart or cell of it counts as active here, so the walks
 * give it nothing (the opening criterion keeps its a_prev_min: the
 * decisions stay one process's). */
static void as_source(struct cell *c) {
  c->grav.tensors->nr_active = 0;
  for (int i = 0; i < c->grav.count; i++) c->grav.parts[i].ti_end = -1;
  for (int k = 0; c->split && k < 8; k++) as_source(c->progeny[k]);
}

void domain_task_unpack_gparts(struct engine *e, const struct task_args *a) {
  gravity_multipoles_build_below(a->ci, e->ti_current);
  as_source(a->ci);
}

/* The sends of local top cell T's gparts to every rank whose pair tasks
 * need them. */
static int add_sends(struct engine *e, struct cell *T) {
  struct domain *d = &e->dom;
  struct space *s = &e->space;
  const int c = top_index(e, T);
  for (int r = 0; r < d->nr_ranks; r++) {
    if (r == d->rank) continue;
    int needed = 0;
    for (int f = 0; f < s->nr_top && !needed; f++)
      needed = s->top[f].owner == r && domain_gravity_needs(e, &s->top[f], T);
    if (!needed) continue;
    qsched_task_t send = qsched_addsend(e->sched, T->grav.parts, T->grav.count,
                                        d->gpart_type, r, message_tag(c, KIND_GPARTS),
                                        d->comm, MESSAGE_PRIORITY);
    if (send < 0) return -1;
    d->messages++;
    d->bytes_sent += (long long)T->grav.count * (long long)sizeof *T->grav.parts;
  }
  return 0;
}

int domain_exchange_gparts(struct engine *e, struct sph_error *err) {
  struct space *s = &e->space;
  if (e->dom.nr_ranks == 1) return 0;
  struct domain *d = &e->dom;
  if (!d->gparts_here) d->gparts_here = malloc((size_t)s->nr_top);
  if (!d->gparts_here) return sph_fail(err, "out of memory for the gparts' messages");
  memset(d->gparts_here, 0, (size_t)s->nr_top);
  qsched_reset(e->sched);
  e->graph.count = 0;
  int rc = 0;
  for (int c = 0; c < s->nr_top && !rc; c++) {
    struct cell *T = &s->top[c];
    if (T->local) {
      rc = T->grav.count ? add_sends(e, T) : 0;
      continue;
    }
    for (int l = 0; l < s->nr_top && !d->gparts_here[c]; l++)
      d->gparts_here[c] = s->top[l].local && domain_gravity_needs(e, &s->top[l], T);
    if (d->gparts_here[c]) rc = add_receive(e, T);
  }
  if (rc) return sph_fail(err, "out of memory for the gparts' messages");
  rc = qsched_run(e->sched, e->nr_threads, runner_run_task, e);
  if (rc != QSCHED_OK)
    return sph_fail(err, "step %lld: the gparts' messages: %s", e->step,
                    qsched_strerror(rc));
  step_graph_record_costs(e);
  return 0;
}
