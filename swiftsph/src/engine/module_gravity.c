/* module_gravity.c - self-gravity's part of a step: the fast multipole
 * method on the cell octree (gravity/gravity_tasks.h), with a periodic
 * box's long range from the particle mesh (gravity/pm_mesh.h).
 *
 * Before the step's graph is built (before_graph), whenever a gpart is
 * active: every top cell with gparts is drifted and its multipoles made
 * (P2M, M2M) - in a graph of its own, one multipole task per top cell on
 * the scheduler's threads - and, in a periodic box, the mesh is solved.
 * The step's graph is then built from these multipoles, so every opening
 * decision it takes is the one its tasks take.  Per top cell T with active
 * gparts:
 *
 *   drift(T) -> self and pair tasks in T, long_range(T) -> down(T) -> kick2(T)
 *   drift(T) -> mesh(T) -> kick2(T)                    (periodic boxes)
 *
 * - Two top cells interact by pair tasks when their multipoles are not
 *   accepted (gravity_top_pair_kind), by one M2L in each active one's
 *   long-range task when they are, or not at all in a periodic box beyond
 *   the tree's cut-off.  A pair or self interaction of cells with more than
 *   GRAVITY_TASK_SPLIT gparts becomes its children's (as hydro's do), so
 *   that no task holds a large share of the step; a pair task on smaller
 *   cells walks both trees (M2L where accepted, P2P in the leaves).
 * - self, pair, long_range and mesh write their cells' gparts and local
 *   fields: they lock the cells' gravity resources, which form the octree
 *   down to the task level (a task on a parent excludes those on its
 *   children).  The hydro resources are others: hydro and gravity tasks on
 *   one cell run at the same time.
 * - Every gravity task waits for its cells' drifts, which by then find
 *   the particles where before_graph put them: they only ready the gas
 *   for hydro's loops.
 * - On several MPI ranks (domain/proxy_gravity.c): only the local top
 *   cells are built, drifted and get self, long-range, mesh and down
 *   tasks; before_graph then shares every top cell's tensors and brings
 *   the gparts of the foreign cells that local pair tasks meet, so that
 *   the graph is built from the trees one process has; the mesh's density
 *   is summed over the ranks before its solve. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/engine.h"
#include "engine/physics_module.h"
#include "engine/runner.h"
#include "engine/task_types.h"
#include "gravity/force_checks.h"
#include "gravity/gravity_tasks.h"
#include "gravity/pm_mesh.h"

static int enabled(const struct engine *e) { return e->with_gravity; }

static int prepare_cells(struct engine *e, struct sph_error *err) {
  return gravity_tensors_alloc(&e->space, err);
}

static void release_cells(struct engine *e) { gravity_tensors_free(&e->space); }

static int any_active(const struct engine *e) {
  for (int t = 0; t < e->space.nr_top; t++)
    if (cell_is_active_gravity(&e->space.top[t], e->ti_current)) return 1;
  return 0;
}

/* Every local top cell with gparts, as soon as one gpart is active, and
 * the foreign ones that local pair tasks meet. */
static void mark_touched(const struct engine *e, char *touched) {
  if (!any_active(e)) return;
  const struct space *s = &e->space;
  for (int t = 0; t < s->nr_top; t++) {
    const struct cell *T = &s->top[t];
    if (T->local)
      touched[t] |= T->grav.count > 0;
    else
      touched[t] |= domain_gparts_here(&e->dom, t);
  }
}

/* A cell whose interactions are split into its children's tasks: one
 * task on a cell this large would hold its resource - and all tasks of
 * the cells it conflicts with - for too long (a Plummer sphere's central
 * top cell held 60% of a step's work; the scaling model's bound at 2
 * threads was 0.83).  Below, one task walks the tree. */
#define GRAVITY_TASK_SPLIT 4000

static int splits(const struct cell *c) {
  return c->split && c->grav.count > GRAVITY_TASK_SPLIT;
}

static int add_resources_below(struct engine *e, struct cell *c,
                               qsched_res_t parent, int owner) {
  c->grav.res = qsched_addres(e->sched, owner, parent);
  if (c->grav.res < 0) return -1;
  if (splits(c))
    for (int k = 0; k < 8; k++)
      if (add_resources_below(e, c->progeny[k], c->grav.res, owner)) return -1;
  return 0;
}

static int add_resources(struct engine *e, struct cell *T, int owner) {
  return T->grav.count ? add_resources_below(e, T, QSCHED_RES_NONE, owner) : 0;
}

static int active(const struct engine *e, const struct cell *c) {
  return c->grav.count && cell_may_be_active_gravity(c, e->ti_current);
}

/* The drift a gravity task on top cell T waits for: none for a foreign
 * one, whose gparts came before the graph. */
static qsched_task_t drift_of(const struct cell *T) {
  return T->local ? T->t_drift : -1;
}

/* One task of `type` on c (and cj), locking their resources, between the
 * drifts and the down tasks of their top cells. */
static int add_interaction_task(struct engine *e, int type, struct cell *ci,
                                struct cell *cj, const double *shift) {
  qsched_task_t t = graph_add_task(e, type, ci, cj, 0, shift);
  if (t < 0 || graph_lock(e, t, ci->grav.res) ||
      graph_depend(e, drift_of(ci->top), t) ||
      graph_depend(e, t, ci->top->grav.t_down))
    return -1;
  return cj && (graph_lock(e, t, cj->grav.res) ||
                graph_depend(e, drift_of(cj->top), t) ||
                graph_depend(e, t, cj->top->grav.t_down));
}

/* The interactions between ci and cj (distinct cells, at least one
 * active): nothing beyond the periodic cut-off, nothing for two top cells
 * whose multipoles are accepted (their long-range tasks do it), the
 * children's pairs when the cells are not accepted and large, else one
 * pair task. */
/* Whether c's active gparts are this rank's to give forces to. */
static int local_sink(const struct engine *e, const struct cell *c) {
  return c->top->local && active(e, c);
}

static int add_pairs(struct engine *e, struct cell *ci, struct cell *cj) {
  if (!ci->grav.count || !cj->grav.count || (!local_sink(e, ci) && !local_sink(e, cj)))
    return 0;
  double shift[3];
  enum gravity_top_kind kind = gravity_top_pair_kind(&e->grav, &e->space, ci, cj, shift);
  if (kind == GRAVITY_TOP_NONE ||
      (kind == GRAVITY_TOP_LONG_RANGE && ci->top == ci && cj->top == cj))
    return 0;
  if (kind == GRAVITY_TOP_PAIR && (splits(ci) || splits(cj))) {
    struct cell *big = splits(ci) && (!splits(cj) || ci->grav.count >= cj->grav.count)
                           ? ci
                           : cj;
    struct cell *other = big == ci ? cj : ci;
    for (int k = 0; k < 8; k++)
      if (add_pairs(e, big->progeny[k], other)) return -1;
    return 0;
  }
  return add_interaction_task(e, TASK_GRAV_PAIR, ci, cj, shift);
}

/* The interactions within c: its children's and their pairs' when c is
 * large, else one self task. */
static int add_selfs(struct engine *e, struct cell *c) {
  if (!active(e, c)) return 0;
  if (!splits(c)) return add_interaction_task(e, TASK_GRAV_SELF, c, NULL, NULL);
  for (int k = 0; k < 8; k++)
    if (add_selfs(e, c->progeny[k])) return -1;
  for (int k = 0; k < 8; k++)
    for (int l = k + 1; l < 8; l++)
      if (add_pairs(e, c->progeny[k], c->progeny[l])) return -1;
  return 0;
}

static int add_cell_tasks(struct engine *e, struct cell *T, int touched,
                          struct module_ends *ends) {
  struct cell_gravity *g = &T->grav;
  const int is_active = touched && active(e, T) && T->local;
  if (graph_add_cell_task(e, is_active, TASK_GRAV_LONG_RANGE, T, &g->t_long_range) ||
      graph_add_cell_task(e, is_active && e->mesh, TASK_GRAV_MESH, T, &g->t_mesh) ||
      graph_add_cell_task(e, is_active, TASK_GRAV_DOWN, T, &g->t_down))
    return -1;
  ends->entry[0] = g->t_long_range;
  ends->entry[1] = g->t_mesh;
  ends->exit[0] = g->t_down;
  ends->exit[1] = g->t_mesh;
  return is_active &&
         (graph_lock(e, g->t_long_range, g->res) ||
          (g->t_mesh >= 0 && graph_lock(e, g->t_mesh, g->res)) ||
          graph_depend(e, g->t_long_range, g->t_down));
}

/* The self and pair tasks of the step: the selfs of the local top cells,
 * the pairs with a local active cell (add_pairs). */
static int add_interactions(struct engine *e) {
  struct space *s = &e->space;
  for (int i = 0; i < s->nr_top; i++) {
    if (s->top[i].local && add_selfs(e, &s->top[i])) return -1;
    for (int j = i + 1; j < s->nr_top; j++)
      if (add_pairs(e, &s->top[i], &s->top[j])) return -1;
  }
  return 0;
}

/* Every top cell's multipoles at the current time, on the scheduler's
 * threads, then the mesh's solve (CIC, then FFTW's threads). */
static int before_graph(struct engine *e, struct sph_error *err) {
  if (!any_active(e)) return 0;
  qsched_reset(e->sched);
  e->graph.count = 0;
  for (int t = 0; t < e->space.nr_top; t++)
    if (e->space.top[t].grav.count && e->space.top[t].local &&
        graph_add_task(e, TASK_GRAV_MULTIPOLE, &e->space.top[t], NULL, 0, NULL) < 0)
      return sph_fail(err, "out of memory for the multipole tasks");
  int rc = qsched_run(e->sched, e->nr_threads, runner_run_task, e);
  if (rc != QSCHED_OK)
    return sph_fail(err, "step %lld: scheduler error: %s", e->step,
                    qsched_strerror(rc));
  step_graph_record_costs(e);
  if (domain_share_top_tensors(e, err) || domain_exchange_gparts(e, err)) return -1;
  if (!e->mesh) return 0;
  /* every rank's gparts on the density, then the solve on each */
  size_t n;
  double *density = pm_mesh_density(e->mesh, &n);
  if (domain_agree(&e->dom, pm_mesh_assign(e->mesh, e->space.gparts,
                                           e->space.nr_gparts, err), err))
    return -1;
  if (domain_sum_doubles(&e->dom, density, (int)n))
    return sph_fail(err, "MPI: cannot sum the mesh's density");
  pm_mesh_solve(e->mesh);
  return 0;
}

/* --gravity-force-checks N: on a step where every gpart was active (each
 * has started a new step now), the exact forces of every N-th gpart by ID
 * against the code's. */
static int after_run(struct engine *e, struct sph_error *err) {
  if (e->force_checks_every <= 0) return 0;
  const struct space *s = &e->space;
  for (size_t i = 0; i < s->nr_gparts; i++)
    if (s->gparts[i].ti_begin != e->ti_current) return 0;
  char path[1100];
  snprintf(path, sizeof path, "%s/gravity_checks_step%04lld.txt", e->out.dir,
           e->step);
  struct force_check_summary sum;
  if (force_checks_run(s->gparts, s->nr_gparts, &e->grav, s->dim, e->ewald,
                       e->force_checks_every, e->nr_threads, path, e->step,
                       timeline_time(&e->tl, e->ti_current), &sum, err))
    return -1;
  char line[512];
  printf("[swiftsph] %s\n", force_checks_format(&sum, line, sizeof line));
  return 0;
}

const struct physics_module module_gravity = {
    .name = "gravity",
    .enabled = enabled,
    .prepare_cells = prepare_cells,
    .release_cells = release_cells,
    .mark_touched = mark_touched,
    .add_resources = add_resources,
    .add_cell_tasks = add_cell_tasks,
    .add_interactions = add_interactions,
    .before_graph = before_graph,
    .after_run = after_run,
};

/* ---- what gravity's tasks do (the rows of task_types.h) ---- */

void gravity_task_multipole(struct engine *e, const struct task_args *a) {
  engine_drift_top(e, a->ci, e->ti_current);
  gravity_multipoles_build(&e->grav, a->ci, e->ti_current);
}

void gravity_task_self(struct engine *e, const struct task_args *a) {
  gravity_self(&e->grav, a->ci, e->ti_current);
}

void gravity_task_pair(struct engine *e, const struct task_args *a) {
  gravity_pair(&e->grav, a->ci, a->cj, a->shift, e->ti_current);
}

void gravity_task_long_range(struct engine *e, const struct task_args *a) {
  gravity_long_range(&e->grav, &e->space, a->ci, e->ti_current);
}

void gravity_task_mesh(struct engine *e, const struct task_args *a) {
  pm_mesh_interpolate(e->mesh, a->ci->grav.parts, a->ci->grav.count,
                      e->ti_current);
}

void gravity_task_down(struct engine *e, const struct task_args *a) {
  gravity_down(&e->grav, a->ci, e->ti_current);
}

/* ---- forces at a snapshot's positions ---- */

/* Every gpart's acceleration and potential at tick ti (the particles are
 * drifted there), by one serial force evaluation in which all are active:
 * the tree's calls in the order the tasks run them, then the mesh. */
static int forces_at(struct engine *e, integertime_t ti, struct sph_error *err) {
  struct space *s = &e->space;
  const struct gravity_props *gp = &e->grav;
  for (size_t i = 0; i < s->nr_gparts; i++) s->gparts[i].ti_end = ti;
  for (int t = 0; t < s->nr_top; t++) {
    cell_update_ti_end_min(&s->top[t]);
    gravity_multipoles_build(gp, &s->top[t], ti);
  }
  if (e->mesh && pm_mesh_compute(e->mesh, s->gparts, s->nr_gparts, err)) return -1;
  for (int i = 0; i < s->nr_top; i++) {
    struct cell *ci = &s->top[i];
    if (!ci->grav.count) continue;
    gravity_self(gp, ci, ti);
    for (int j = i + 1; j < s->nr_top; j++) {
      double shift[3];
      if (gravity_top_pair_kind(gp, s, ci, &s->top[j], shift) == GRAVITY_TOP_PAIR)
        gravity_pair(gp, ci, &s->top[j], shift, ti);
    }
  }
  for (int t = 0; t < s->nr_top; t++) {
    struct cell *T = &s->top[t];
    if (!T->grav.count) continue;
    gravity_long_range(gp, s, T, ti);
    if (e->mesh) pm_mesh_interpolate(e->mesh, T->grav.parts, T->grav.count, ti);
    gravity_down(gp, T, ti);
  }
  return 0;
}

int gravity_snapshot_begin(struct engine *e, integertime_t ti, struct gpart **saved,
                           struct sph_error *err) {
  const struct space *s = &e->space;
  *saved = NULL;
  /* On several ranks: each gpart's last force step, as SWIFT's
   * snapshots hold (a serial evaluation would need every rank's gparts). */
  if (e->dom.nr_ranks > 1) return 0;
  int fresh = 1; /* every gpart's last force step was at ti */
  for (size_t i = 0; i < s->nr_gparts && fresh; i++)
    fresh = s->gparts[i].ti_begin == ti;
  if (fresh) return 0;
  *saved = malloc(s->nr_gparts * sizeof **saved);
  if (!*saved)
    return sph_fail(err, "out of memory for the snapshot's gravity at t=%g",
                    timeline_time(&e->tl, ti));
  memcpy(*saved, s->gparts, s->nr_gparts * sizeof **saved);
  return forces_at(e, ti, err);
}

void gravity_snapshot_end(struct engine *e, struct gpart *saved) {
  struct space *s = &e->space;
  if (!saved) return;
  memcpy(s->gparts, saved, s->nr_gparts * sizeof *saved);
  free(saved);
  for (int t = 0; t < s->nr_top; t++) cell_update_ti_end_min(&s->top[t]);
}
