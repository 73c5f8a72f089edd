/* module_gravity.c - self-gravity's part of a step: the fast multipole
 * method on the cell octree (gravity/gravity_tasks.h), with a periodic
 * box's long range from the particle mesh (gravity/pm_mesh.h).
 *
 * Per top-level cell T with gravity particles:
 *
 *   multipole(T) -> self(T), pair(T, T') -> down(T)
 *   every multipole -> multipoles_done -> long_range(T) -> down(T)
 *   mesh(T)                                  (periodic boxes)
 *
 * - multipole(T) is the entry (after the drift): P2M and M2M over T's
 *   tree, for every top cell with gparts whenever any gravity is active,
 *   since far cells act through their multipoles; down(T) and mesh(T) are
 *   the exits (before kick2), on T with active gparts.
 * - Two top cells interact by a pair task when their multipoles are not
 *   accepted (gravity_top_pair_kind: the task walks both trees), by one
 *   M2L in each active one's long-range task when they are, or not at all
 *   in a periodic box beyond the tree's cut-off.  Since the long-range
 *   task reads every top multipole, one empty task gathers the multipole
 *   tasks instead of an edge per pair of cells.
 * - self, pair, long_range and mesh write their top cells' gparts and
 *   local fields: they lock the cells' gravity resources, one per top cell
 *   (the tree walks stay inside a task).  The hydro resources are others:
 *   hydro and gravity tasks on one cell run at the same time.
 * - The mesh is solved before the graph runs (before_run: all particles
 *   drifted, CIC, FFTW's threads), each mesh(T) only interpolates. */
#include <stdio.h>
#include <stdlib.h>

#include "engine/engine.h"
#include "engine/physics_module.h"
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

/* Every top cell with gparts, as soon as one gpart is active. */
static void mark_touched(const struct engine *e, char *touched) {
  if (!any_active(e)) return;
  for (int t = 0; t < e->space.nr_top; t++)
    if (e->space.top[t].grav.count) touched[t] = 1;
}

static int add_resources(struct engine *e, struct cell *T, int owner) {
  T->grav.res = T->grav.count ? qsched_addres(e->sched, owner, QSCHED_RES_NONE)
                              : -1;
  return T->grav.count && T->grav.res < 0 ? -1 : 0;
}

static int add_cell_tasks(struct engine *e, struct cell *T, int touched,
                          struct module_ends *ends) {
  struct cell_gravity *g = &T->grav;
  const int has = touched && g->count > 0;
  const int active = has && cell_is_active_gravity(T, e->ti_current);
  if (graph_add_cell_task(e, has, TASK_GRAV_MULTIPOLE, T, &g->t_multipole) ||
      graph_add_cell_task(e, active, TASK_GRAV_LONG_RANGE, T, &g->t_long_range) ||
      graph_add_cell_task(e, active && e->mesh, TASK_GRAV_MESH, T, &g->t_mesh) ||
      graph_add_cell_task(e, active, TASK_GRAV_DOWN, T, &g->t_down))
    return -1;
  ends->entry[0] = g->t_multipole;
  ends->exit[0] = g->t_down;
  ends->exit[1] = g->t_mesh;
  if (!active) return 0;
  qsched_task_t self = graph_add_task(e, TASK_GRAV_SELF, T, NULL, 0, NULL);
  return self < 0 || graph_lock(e, self, g->res) ||
         graph_lock(e, g->t_long_range, g->res) ||
         (g->t_mesh >= 0 && graph_lock(e, g->t_mesh, g->res)) ||
         graph_depend(e, g->t_multipole, self) ||
         graph_depend(e, self, g->t_down) ||
         graph_depend(e, g->t_long_range, g->t_down);
}

static int add_pair(struct engine *e, struct cell *ci, struct cell *cj,
                    const double shift[3]) {
  qsched_task_t t = graph_add_task(e, TASK_GRAV_PAIR, ci, cj, 0, shift);
  return t < 0 || graph_lock(e, t, ci->grav.res) ||
         graph_lock(e, t, cj->grav.res) ||
         graph_depend(e, ci->grav.t_multipole, t) ||
         graph_depend(e, cj->grav.t_multipole, t) ||
         graph_depend(e, t, ci->grav.t_down) || graph_depend(e, t, cj->grav.t_down);
}

/* The pair tasks between top cells, and the gathering of the multipoles
 * for the long-range tasks. */
static int add_interactions(struct engine *e) {
  struct space *s = &e->space;
  const integertime_t now = e->ti_current;
  if (!any_active(e)) return 0;
  qsched_task_t done = graph_add_task(e, TASK_GRAV_MULTIPOLES_DONE, &s->top[0],
                                      NULL, 0, NULL);
  if (done < 0) return -1;
  for (int i = 0; i < s->nr_top; i++) {
    struct cell *ci = &s->top[i];
    if (!ci->grav.count) continue;
    if (graph_depend(e, ci->grav.t_multipole, done) ||
        graph_depend(e, done, ci->grav.t_long_range))
      return -1;
    for (int j = i + 1; j < s->nr_top; j++) {
      struct cell *cj = &s->top[j];
      if (!cj->grav.count ||
          (!cell_is_active_gravity(ci, now) && !cell_is_active_gravity(cj, now)))
        continue;
      double shift[3];
      if (gravity_top_pair_kind(&e->grav, s, ci, cj, shift) == GRAVITY_TOP_PAIR &&
          add_pair(e, ci, cj, shift))
        return -1;
    }
  }
  return 0;
}

/* The mesh's solve: every gpart at the current time, then the FFTs. */
static int before_run(struct engine *e, struct sph_error *err) {
  if (!e->mesh || !any_active(e)) return 0;
  engine_drift_all(e, e->ti_current);
  return pm_mesh_compute(e->mesh, e->space.gparts, e->space.nr_gparts, err);
}

/* --gravity-force-checks N: on a step where every gpart is active, the
 * exact forces of every N-th gpart by ID against the code's. */
static int after_run(struct engine *e, struct sph_error *err) {
  if (e->force_checks_every <= 0) return 0;
  const struct space *s = &e->space;
  for (size_t i = 0; i < s->nr_gparts; i++)
    if (!gpart_is_active(&s->gparts[i], e->ti_current)) return 0;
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
    .before_run = before_run,
    .after_run = after_run,
};

/* ---- what gravity's tasks do (the rows of task_types.h) ---- */

void gravity_task_multipole(struct engine *e, const struct task_args *a) {
  gravity_multipoles_build(&e->grav, a->ci, e->ti_current);
}

void gravity_task_multipoles_done(struct engine *e, const struct task_args *a) {
  (void)e;
  (void)a;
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
