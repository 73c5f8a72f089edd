/* physics_module.h - how a physics module plugs into the step's graph.
 *
 * The step graph (step_graph.c) knows no physics: it asks each enabled
 * module for its part of a step and wires the modules to the integrator's
 * per-cell chain
 *
 *   drift(T) -> [each module's entry ... exit](T) -> kick2(T) -> timestep(T)
 *            -> kick1(T)
 *
 * so kick2 waits for the end of every module's forces.  A module declares
 * its per-cell tasks and its interactions in its own file
 * (module_hydro.c, module_gravity.c; the integrator's chain is
 * module_integrator.c) and keeps its own part of each cell (cell.h):
 * its resources, sorts or multipoles.  A module that is off adds nothing -
 * no task, resource or memory. */
#ifndef SWIFTSPH_PHYSICS_MODULE_H
#define SWIFTSPH_PHYSICS_MODULE_H

#include <quicksched.h>

#include "error.h"
#include "space/cell.h"

struct engine;
struct task_args;

/* A module's first and last tasks on one top cell (-1: none). */
struct module_ends {
  qsched_task_t entry[2], exit[2];
};

struct physics_module {
  const char *name;
  int (*enabled)(const struct engine *e);
  /* After every rebuild of the cells: marks, allocates (may be NULL). */
  int (*prepare_cells)(struct engine *e, struct sph_error *err);
  /* Before the cells are rebuilt or freed: frees what prepare_cells made
   * (may be NULL). */
  void (*release_cells)(struct engine *e);
  /* Marks touched[t] for the top cells whose per-cell tasks (drift
   * included) this step needs. */
  void (*mark_touched)(const struct engine *e, char *touched);
  /* Adds the resources of top cell T's subtree, queue `owner`. */
  int (*add_resources)(struct engine *e, struct cell *T, int owner);
  /* Adds T's per-cell tasks (T touched or not) and reports its ends. */
  int (*add_cell_tasks)(struct engine *e, struct cell *T, int touched,
                        struct module_ends *ends);
  /* Adds the step's interactions between cells. */
  int (*add_interactions)(struct engine *e);
  /* Work before the step's graph is built (may be NULL); it may run
   * graphs of its own on the scheduler. */
  int (*before_graph)(struct engine *e, struct sph_error *err);
  /* Work after the graph ran (may be NULL). */
  int (*after_run)(struct engine *e, struct sph_error *err);
};

/* The enabled modules' hooks, in the modules' order (step_graph.c). */
void modules_release_cells(struct engine *e);
int modules_after_run(struct engine *e, struct sph_error *err);

extern const struct physics_module module_hydro, module_gravity;

/* The integrator's task functions (module_integrator.c). */
void integrator_drift(struct engine *e, const struct task_args *a);
void integrator_kick2(struct engine *e, const struct task_args *a);
void integrator_timestep(struct engine *e, const struct task_args *a);
void integrator_kick1(struct engine *e, const struct task_args *a);
/* Integrates a gas particle's v_full and u_full over dt with its hydro and
 * (with gravity) gravity accelerations; the limiter redoes kicks with it. */
void integrator_kick_gas(struct engine *e, struct part *p, struct xpart *xp,
                         double dt);
/* Copies a gas particle's step into its gpart (after the time step or the
 * limiter changed it). */
void integrator_sync_gpart(struct engine *e, const struct part *p,
                           const struct xpart *xp);

/* Hydro's task functions (module_hydro.c). */
void hydro_task_sort(struct engine *e, const struct task_args *a);
void hydro_task_density_self(struct engine *e, const struct task_args *a);
void hydro_task_density_pair(struct engine *e, const struct task_args *a);
void hydro_task_ghost(struct engine *e, const struct task_args *a);
void hydro_task_force_self(struct engine *e, const struct task_args *a);
void hydro_task_force_pair(struct engine *e, const struct task_args *a);
void hydro_task_limiter(struct engine *e, const struct task_args *a);
void hydro_task_end_force(struct engine *e, const struct task_args *a);

/* Gravity's task functions (module_gravity.c). */
void gravity_task_multipole(struct engine *e, const struct task_args *a);
void gravity_task_self(struct engine *e, const struct task_args *a);
void gravity_task_pair(struct engine *e, const struct task_args *a);
void gravity_task_long_range(struct engine *e, const struct task_args *a);
void gravity_task_mesh(struct engine *e, const struct task_args *a);
void gravity_task_down(struct engine *e, const struct task_args *a);

/* A snapshot at tick ti (every particle drifted there) holds the
 * gravitational accelerations and potentials of those positions: unless
 * every gpart's last force step was at ti, gravity_snapshot_begin keeps a
 * copy of the gparts in *saved and evaluates the forces of all of them
 * (serially: snapshots are rare); gravity_snapshot_end puts the copy back,
 * so the run goes on exactly as without the snapshot. */
int gravity_snapshot_begin(struct engine *e, integertime_t ti, struct gpart **saved,
                           struct sph_error *err);
void gravity_snapshot_end(struct engine *e, struct gpart *saved);

/* Helpers of the step graph that every module uses (step_graph.c). */
qsched_task_t graph_add_task(struct engine *e, int type, struct cell *ci,
                             struct cell *cj, int sid, const double *shift);
int graph_depend(struct engine *e, qsched_task_t before, qsched_task_t after);
int graph_lock(struct engine *e, qsched_task_t t, qsched_res_t res);
/* Adds a per-cell task when `needed`; *id = -1 otherwise. */
int graph_add_cell_task(struct engine *e, int needed, int type, struct cell *T,
                        qsched_task_t *id);

#endif
