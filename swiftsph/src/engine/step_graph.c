/* step_graph.c - the step's task graph, from the enabled physics modules.
 *
 * Per top-level cell T, the integrator's chain with each module between
 * the drift and the second kick (physics_module.h):
 *
 *   drift(T) -> hydro: sort -> density self/pair -> ghost -> force self/pair
 *                      -> limiter (or end_force)
 *            -> gravity: self/pair/long-range -> down, mesh
 *            -> kick2(T) -> timestep(T) -> kick1(T)
 *
 * module_hydro.c and module_gravity.c declare their tasks, dependencies and
 * locks; this file only runs through the modules the run enables, gives
 * each touched top cell its resources, and wires every module's entry and
 * exit tasks to the integrator's.  Each step's graph holds only the work of
 * that step: the cells that a module marks as touched (active, or read by
 * an active one) get a drift, the active ones their kicks and time step.
 * Individual time steps make most steps small, and a graph of the active
 * tasks costs less to build than a full one costs to run through skipped
 * tasks.  Each task's priority cost is its measured time at its last run
 * (task_costs.c), or the table's estimate (task_types.h). */
#include <stdlib.h>
#include <string.h>

#include "engine/engine.h"
#include "engine/physics_module.h"
#include "engine/task_types.h"

static const struct physics_module *const modules[] = {&module_hydro,
                                                      &module_gravity};
#define MODULE_COUNT ((int)(sizeof modules / sizeof modules[0]))

static int record(struct step_graph *g, qsched_task_t id, int type,
                  struct cell *ci, struct cell *cj, int sid) {
  if (g->count == g->capacity) {
    int cap = g->capacity ? 2 * g->capacity : 1024;
    struct graph_task *t = realloc(g->tasks, cap * sizeof *t);
    if (!t) return -1;
    g->tasks = t;
    g->capacity = cap;
  }
  g->tasks[g->count++] = (struct graph_task){id, type, ci, cj, sid};
  return 0;
}

qsched_task_t graph_add_task(struct engine *e, int type, struct cell *ci,
                             struct cell *cj, int sid, const double *shift) {
  struct task_args a = {ci, cj, sid, {0, 0, 0}};
  if (shift) memcpy(a.shift, shift, sizeof a.shift);
  float cost = task_costs_get(&e->costs, type, ci, cj);
  if (cost <= 0) cost = task_type(type)->estimate(ci, cj);
  qsched_task_t t = qsched_addtask(e->sched, type, QSCHED_TASK_NONE, &a,
                                   sizeof a, (int64_t)cost + 1);
  if (t < 0 || record(&e->graph, t, type, ci, cj, sid)) return -1;
  return t;
}

int graph_depend(struct engine *e, qsched_task_t before, qsched_task_t after) {
  if (before < 0 || after < 0) return 0; /* the row does not exist */
  return qsched_addunlock(e->sched, before, after) == QSCHED_OK ? 0 : -1;
}

int graph_lock(struct engine *e, qsched_task_t t, qsched_res_t res) {
  return qsched_addlock(e->sched, t, res) == QSCHED_OK ? 0 : -1;
}

int graph_add_cell_task(struct engine *e, int needed, int type, struct cell *T,
                        qsched_task_t *id) {
  *id = needed ? graph_add_task(e, type, T, NULL, 0, NULL) : -1;
  return needed && *id < 0 ? -1 : 0;
}

int step_graph_prepare_cells(struct engine *e, struct sph_error *err) {
  task_costs_clear(&e->costs);
  for (int m = 0; m < MODULE_COUNT; m++)
    if (modules[m]->enabled(e) && modules[m]->prepare_cells &&
        modules[m]->prepare_cells(e, err))
      return -1;
  return 0;
}

/* The integrator's chain of T and every enabled module's tasks on T,
 * wired between its drift and kick2.  A foreign top cell's drift is the
 * arrival of its particles from their owner (domain/proxy.c). */
static int add_cell_tasks(struct engine *e, struct cell *T, int touched) {
  const int active = cell_is_active(T, e->ti_current);
  if (!T->local) {
    if (domain_add_foreign_cell_tasks(e, T, touched)) return -1;
  } else if (graph_add_cell_task(e, touched, TASK_DRIFT, T, &T->t_drift) ||
      graph_add_cell_task(e, active, TASK_KICK2, T, &T->t_kick2) ||
      graph_add_cell_task(e, active, TASK_TIMESTEP, T, &T->t_timestep) ||
      graph_add_cell_task(e, active, TASK_KICK1, T, &T->t_kick1) ||
      graph_depend(e, T->t_drift, T->t_kick2) ||
      graph_depend(e, T->t_kick2, T->t_timestep) ||
      graph_depend(e, T->t_timestep, T->t_kick1))
    return -1;
  for (int m = 0; m < MODULE_COUNT; m++) {
    if (!modules[m]->enabled(e)) continue;
    struct module_ends ends = {{-1, -1}, {-1, -1}};
    if (modules[m]->add_cell_tasks(e, T, touched, &ends)) return -1;
    for (int k = 0; k < 2; k++)
      if (graph_depend(e, T->t_drift, ends.entry[k]) ||
          graph_depend(e, ends.exit[k], T->t_kick2))
        return -1;
  }
  return 0;
}

int step_graph_build(struct engine *e, struct sph_error *err) {
  struct space *s = &e->space;
  for (int m = 0; m < MODULE_COUNT; m++)
    if (modules[m]->enabled(e) && modules[m]->before_graph &&
        modules[m]->before_graph(e, err))
      return -1;
  char *touched = calloc(s->nr_top ? s->nr_top : 1, 1);
  if (!touched) return sph_fail(err, "out of memory for the task graph");
  for (int m = 0; m < MODULE_COUNT; m++)
    if (modules[m]->enabled(e)) modules[m]->mark_touched(e, touched);
  qsched_reset(e->sched);
  e->graph.count = 0;
  int rc = 0;
  for (int t = 0; t < s->nr_top && !rc; t++) {
    /* owners in blocks of consecutive cells: neighbours share a queue;
     * only the touched cells take part in this step's tasks */
    int owner = (int)((long long)t * e->nr_threads / s->nr_top);
    for (int m = 0; m < MODULE_COUNT && touched[t] && !rc; m++)
      if (modules[m]->enabled(e))
        rc = modules[m]->add_resources(e, &s->top[t], owner);
    if (!rc) rc = add_cell_tasks(e, &s->top[t], touched[t]);
  }
  free(touched);
  if (!rc) rc = domain_add_comm_tasks(e);
  for (int m = 0; m < MODULE_COUNT && !rc; m++)
    if (modules[m]->enabled(e)) rc = modules[m]->add_interactions(e);
  return rc ? sph_fail(err, "cannot build the task graph (out of memory)") : 0;
}

void modules_release_cells(struct engine *e) {
  for (int m = 0; m < MODULE_COUNT; m++)
    if (modules[m]->enabled(e) && modules[m]->release_cells)
      modules[m]->release_cells(e);
}

int modules_after_run(struct engine *e, struct sph_error *err) {
  for (int m = 0; m < MODULE_COUNT; m++)
    if (modules[m]->enabled(e) && modules[m]->after_run &&
        modules[m]->after_run(e, err))
      return -1;
  return 0;
}

void step_graph_record_costs(struct engine *e) {
  for (int n = 0; n < e->graph.count; n++) {
    const struct graph_task *t = &e->graph.tasks[n];
    int64_t start, end;
    int thread;
    if (qsched_task_timing(e->sched, t->id, &start, &end, &thread) == QSCHED_OK)
      task_costs_set(&e->costs, t->type, t->ci, t->cj, (float)(end - start));
  }
}

void step_graph_free(struct step_graph *g) {
  free(g->tasks);
  g->tasks = NULL;
  g->count = g->capacity = 0;
}
