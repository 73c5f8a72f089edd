/* repartition.c - when the ranks' loads drift apart, a new partition
 * from what the tasks cost (SWIFT's DomainDecomposition:trigger and
 * repartition_type).
 *
 * Every step adds each task's time to the cells it acts on.  After a
 * step that updated at least minfrac of the particles, the ranks compare
 * the time their tasks took since the last repartition: when (max - min)
 * / mean exceeds trigger (or, when trigger is 2 or more, once that many
 * steps have passed), those times become the weights of a METIS
 * partition at the next rebuild, which is brought forward to the next
 * step.  Times over all steps, not one: with individual time steps most
 * steps update a few cells (a blast's shell), and a partition balanced for
 * the full steps alone can leave them all to one rank.  A task's time goes
 * to the top cells it acts on (half to each of a pair's) and a pair's to
 * the edge between them, each rank adding what its own tasks took on its
 * own cells; a pair across two ranks runs on both, and each adds half. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "domain/domain.h"
#include "domain/partition.h"
#include "engine/engine.h"

/* The grid offset (each -1, 0 or 1) from top cell a to its neighbour b,
 * through the periodic boundary where they meet across it. */
static void offset_between(const struct space *s, int a, int b, int o[3]) {
  const int n1 = s->cdim[1], n2 = s->cdim[2];
  const int ia[3] = {a / (n1 * n2), (a / n2) % n1, a % n2};
  const int ib[3] = {b / (n1 * n2), (b / n2) % n1, b % n2};
  for (int d = 0; d < 3; d++) {
    o[d] = ib[d] - ia[d];
    if (o[d] > 1) o[d] -= s->cdim[d];
    if (o[d] < -1) o[d] += s->cdim[d];
  }
}

/* This rank's share of the step's task times, per top cell and per edge. */
static void add_task_times(const struct engine *e, double *cell, double *edge) {
  const struct space *s = &e->space;
  for (int n = 0; n < e->graph.count; n++) {
    const struct graph_task *t = &e->graph.tasks[n];
    int64_t start, end;
    int thread;
    if (qsched_task_timing(e->sched, t->id, &start, &end, &thread) != QSCHED_OK ||
        thread < 0)
      continue;
    const double time = (double)(end - start);
    const struct cell *a = t->ci->top, *b = t->cj ? t->cj->top : a;
    if (a == b) {
      if (a->local) cell[a - s->top] += time;
      continue;
    }
    const int local = a->local + b->local;
    if (a->local) cell[a - s->top] += time / 2;
    if (b->local) cell[b - s->top] += time / 2;
    int o[3];
    offset_between(s, (int)(a - s->top), (int)(b - s->top), o);
    edge[(a - s->top) * PARTITION_NEIGHBOURS + partition_neighbour_index(o)] +=
        time * local / 2;
  }
}

/* The time this rank's tasks took in the step. */
static double busy_time(const struct engine *e) {
  double busy = 0;
  for (int n = 0; n < e->graph.count; n++) {
    int64_t start, end;
    int thread;
    if (qsched_task_timing(e->sched, e->graph.tasks[n].id, &start, &end, &thread) ==
            QSCHED_OK &&
        thread >= 0)
      busy += (double)(end - start);
  }
  return busy;
}

/* Whether the step's loads call for a new partition (the same answer on
 * every rank: it comes from reduced values). */
/* This rank's task times since the last repartition, per cell and
 * edge, and in all: restarted when the grid changes. */
static int accumulate(struct engine *e) {
  struct domain *d = &e->dom;
  const int nr_top = e->space.nr_top;
  if (d->acc_cells != nr_top) {
    free(d->acc_cell);
    free(d->acc_pair);
    d->acc_cell = calloc((size_t)nr_top, sizeof *d->acc_cell);
    d->acc_pair = calloc((size_t)nr_top * PARTITION_NEIGHBOURS, sizeof *d->acc_pair);
    d->acc_busy = 0;
    d->acc_cells = d->acc_cell && d->acc_pair ? nr_top : 0;
    if (!d->acc_cells) return -1;
  }
  add_task_times(e, d->acc_cell, d->acc_pair);
  d->acc_busy += busy_time(e);
  return 0;
}

/* Whether the loads since the last repartition call for a new one (the
 * same answer on every rank: it comes from reduced values). */
static int unbalanced(struct engine *e, int *result) {
  struct domain *d = &e->dom;
  *result = 0;
  /* a step that updated few particles says little of the others' costs:
   * the decision waits for one that updated most */
  if (atomic_load(&e->updates) < d->minfrac * (double)d->total_parts) return 0;
  if (d->trigger >= 2) {
    *result = e->step - d->last_repartition >= (long long)d->trigger;
    return 0;
  }
  double extremes[2] = {d->acc_busy, -d->acc_busy}, sum = d->acc_busy;
  if (domain_max_doubles(d, extremes, 2) || domain_sum_doubles(d, &sum, 1))
    return -1;
  const double mean = sum / d->nr_ranks;
  d->last_balance = mean > 0 ? (extremes[0] + extremes[1]) / mean : 0;
  *result = d->last_balance > d->trigger;
  return 0;
}

int domain_check_balance(struct engine *e, struct sph_error *err) {
  struct domain *d = &e->dom;
  if (d->nr_ranks == 1 || d->repartition == DOMAIN_REPARTITION_NONE) return 0;
  if (domain_agree(d, accumulate(e), err)) return -1;
  if (e->step - d->last_repartition < 2) return 0;
  int due;
  if (unbalanced(e, &due))
    return sph_fail(err, "MPI: cannot compare the ranks' loads");
  if (!due) return 0;
  /* the weights: every rank's times since the last repartition */
  const int nr_top = e->space.nr_top;
  free(d->cell_cost);
  free(d->pair_cost);
  d->cell_cost = malloc((size_t)nr_top * sizeof *d->cell_cost);
  d->pair_cost = malloc((size_t)nr_top * PARTITION_NEIGHBOURS * sizeof *d->pair_cost);
  if (domain_agree(d, d->cell_cost && d->pair_cost ? 0 : -1, err)) return -1;
  memcpy(d->cell_cost, d->acc_cell, (size_t)nr_top * sizeof *d->cell_cost);
  memcpy(d->pair_cost, d->acc_pair,
         (size_t)nr_top * PARTITION_NEIGHBOURS * sizeof *d->pair_cost);
  if (domain_sum_doubles(d, d->cell_cost, nr_top) ||
      domain_sum_doubles(d, d->pair_cost, nr_top * PARTITION_NEIGHBOURS))
    return sph_fail(err, "MPI: cannot sum the cells' costs");
  d->last_repartition = e->step;
  d->acc_cells = 0; /* the next period starts afresh */
  /* a partition the granularity of the cells cannot better (a dense
   * cluster in one cell) would only cost a rebuild */
  const int changes = domain_plan_repartition(d, &e->space, err);
  if (changes <= 0) return changes;
  d->repartition_due = 1;
  if (d->rank == 0) {
    if (d->trigger >= 2)
      printf("[swiftsph] step %lld: repartitioning (every %g steps)\n", e->step,
             d->trigger);
    else
      printf("[swiftsph] step %lld: the ranks' task times since the last "
             "repartition differ by %.3f of their mean (trigger %g): "
             "repartitioning\n", e->step, d->last_balance, d->trigger);
  }
  return 0;
}
