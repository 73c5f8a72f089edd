/* task_types.h - the one table of swiftsph's task types.
 *
 * Every task type of a step is a row: its name (task dumps, the timing
 * table, the plots), its scope (what it acts on), the function that runs
 * it and the estimate of its cost before it has been measured.  The
 * scheduler's callback (runner.c), the cost records (task_costs.c) and the
 * task dumps all read this table; each physics module's file
 * (module_integrator.c, module_hydro.c, module_gravity.c) provides its rows'
 * functions.  Numbers are stable: new types go at the end (the task-dump
 * plot script knows them by number, swiftsph/tools/plot_tasks.py). */
#ifndef SWIFTSPH_TASK_TYPES_H
#define SWIFTSPH_TASK_TYPES_H

struct engine;
struct cell;
struct task_args;

enum task_type {
  /* the integrator */
  TASK_DRIFT,
  /* hydrodynamics */
  TASK_SORT,
  TASK_DENSITY_SELF,
  TASK_DENSITY_PAIR,
  TASK_GHOST,
  TASK_FORCE_SELF,
  TASK_FORCE_PAIR,
  TASK_LIMITER,
  /* the integrator */
  TASK_KICK2,
  TASK_TIMESTEP,
  TASK_KICK1,
  /* hydrodynamics: the end of a top cell's forces when there is no limiter */
  TASK_HYDRO_END_FORCE,
  /* self-gravity */
  TASK_GRAV_MULTIPOLE, /* before the step's graph, in one of its own */
  TASK_GRAV_SELF,
  TASK_GRAV_PAIR,
  TASK_GRAV_LONG_RANGE,
  TASK_GRAV_MESH,
  TASK_GRAV_DOWN,
  /* MPI: a foreign cell's particles (after its owner's drift) and its
   * densities (after its owner's ghost) made usable on this rank */
  TASK_UNPACK_XV,
  TASK_UNPACK_RHO,
  /* MPI: a foreign cell's gparts (after its owner's drift): its multipoles */
  TASK_UNPACK_GPARTS,
  TASK_TYPE_COUNT
};

enum task_scope {
  TASK_SCOPE_CELL,       /* one top cell's subtree */
  TASK_SCOPE_SELF,       /* the particles of one cell with each other */
  TASK_SCOPE_PAIR,       /* two cells' particles with each other */
  TASK_SCOPE_LONG_RANGE, /* one cell with (far) cells of the whole space */
  TASK_SCOPE_COMM        /* communication between ranks */
};

struct task_type_info {
  const char *name;
  enum task_scope scope;
  void (*run)(struct engine *e, const struct task_args *a);
  /* first-use cost (roughly nanoseconds) of a task on ci (and cj) */
  float (*estimate)(const struct cell *ci, const struct cell *cj);
};

/* The row of task type `type` (0 <= type < TASK_TYPE_COUNT). */
const struct task_type_info *task_type(int type);

/* "drift", "sort", "density_self", ... ("unknown" out of range). */
const char *task_type_name(int type);

#endif
