/* engine.h - the state of a run and the step loop.
 *
 * The engine owns the space, the scheme's constants, the time line and the
 * scheduler.  engine_step advances the particles active at the current time
 * by running the step's task graph (step_graph.c declares it); outputs
 * (snapshots, statistics, time-step lines, task dumps) happen between
 * steps. */
#ifndef SWIFTSPH_ENGINE_H
#define SWIFTSPH_ENGINE_H

#include <stdatomic.h>
#include <stdio.h>

#include "error.h"
#include "domain/domain.h"
#include "gravity/gravity_props.h"
#include "hydro/ghost.h"
#include "hydro/hydro_props.h"
#include "space/interact.h"
#include "space/space.h"
#include "engine/step_graph.h"
#include "engine/task_costs.h"
#include "timeline/timeline.h"

struct engine_outputs {
  char basename[512];       /* Snapshots:basename, with the subdir */
  double snapshot_first, snapshot_delta;
  double statistics_delta;
  int task_dump_every;      /* -y: dump every N steps (0: never) */
  char dir[512];            /* where text outputs go */
  double last_progress;     /* wall seconds of the last progress line */
  double last_step_time;    /* the previous step's time (timesteps.txt) */
};

struct engine {
  struct space space;
  struct domain dom;        /* the MPI ranks and who owns which top cell */
  struct hydro_props hydro;
  struct gravity_props grav;
  struct pm_mesh *mesh;     /* periodic self-gravity's long range, or NULL */
  struct timeline tl;
  int with_hydro, with_gravity; /* the physics of the run: a module that is
                                   off has no tasks, fields or memory */
  double dt_min, dt_max;
  int nr_threads;
  struct qsched *sched;
  struct step_graph graph;
  struct task_costs costs;  /* measured task times, for the priorities */
  struct particle_cache *caches; /* one per thread */

  integertime_t ti_current;
  long long step;
  int cells_stale;          /* rebuild the cells before the next step */
  unsigned step_props;      /* this step's STEP_PROP_* bits (outputs.h) */

  /* Filled by tasks during a step (atomics: several threads add). */
  atomic_llong updates;     /* gas particles updated */
  atomic_llong g_updates;   /* gparts updated */
  atomic_int bin_min, bin_max; /* new time bins of the updated particles */
  atomic_int dt_too_small;  /* a particle's step fell below dt_min */
  struct ghost_stats ghost; /* summed under ghost_lock */
  float dx_max_at_start;    /* largest drift since the rebuild, before this
                               step's drifts (the drift tasks update the
                               cells' values while ghosts read this) */
  atomic_flag ghost_lock;
  double dt_bad;            /* the offending step, for the message */

  /* Gravity's force checks (--gravity-force-checks N: 0 for none) */
  long long force_checks_every;
  struct ewald_table *ewald; /* periodic boxes' exact forces, or NULL */

  /* Outputs */
  struct engine_outputs out;
  int next_snapshot;        /* index of the next snapshot */
  double last_snapshot_time;
  int next_statistics;
  FILE *timesteps, *statistics;
  double wall_start;
  const void *run_info;     /* opaque to the engine: passed to the writer */
  int (*write_snapshot)(struct engine *e, int index, double time,
                        struct sph_error *err);
};

/* Prepares the first step: builds the cells.  Particles must be in
 * e->space with x, v, m, u, h and ids set, and with gravity every gpart's
 * x, v_full, mass, epsilon, id, type and links. */
int engine_init(struct engine *e, struct sph_error *err);

/* Runs one step; returns 1 while the run goes on, 0 at the end, -1 on error
 * (err says which). */
int engine_step(struct engine *e, struct sph_error *err);

/* Predicts the particles of top cell T to ti and updates its largest
 * drifts since the last sort and since the rebuild, and its h_max. */
void engine_drift_top(struct engine *e, struct cell *T, integertime_t ti);

/* Predicts every particle of this rank to ti (for outputs). */
void engine_drift_all(struct engine *e, integertime_t ti);

void engine_free(struct engine *e);

#endif
