/* physics_support.h - what the physics tests of swiftsph share.
 *
 * - Counted checks: PHYS_CHECK prints file:line and a formatted reason and
 *   counts a failure; main returns phys_status().
 * - Worst-error trackers: a test feeds every (got, want, scale) comparison
 *   of one quantity to a struct phys_worst and then reports the largest
 *   |got - want| / scale against its bound, so each run prints the
 *   measured margin, not only pass or fail.
 * - Engines built by hand around a particle array (phys_engine_start):
 *   the real space_rebuild, task graph and engine_step, with the scheme's
 *   constants set to the program's defaults and the outputs sent nowhere.
 * - Scene runs through the program's own set-up (app_load_parameters and
 *   app_setup with --scene and -P values), as the swiftsph program runs.
 * - Particles ordered by id, to compare two runs particle by particle. */
#ifndef SWIFTSPH_TESTS_PHYSICS_SUPPORT_H
#define SWIFTSPH_TESTS_PHYSICS_SUPPORT_H

#include <stddef.h>

#include "app/app.h"
#include "engine/engine.h"
#include "scenes/placement.h"

/* Counts a failure (printing file:line and the formatted reason) unless
 * ok; returns ok. */
int phys_check(int ok, const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
#define PHYS_CHECK(ok, ...) phys_check((ok) != 0, __FILE__, __LINE__, __VA_ARGS__)

/* 0 when no check failed, 1 otherwise (the test's exit status). */
int phys_status(void);

/* The largest |got - want| / scale seen for one quantity, and where. */
struct phys_worst {
  const char *what;
  double ratio;
  double got, want, scale;
  long long id;
  long long count;
};

/* A tracker named `what` with nothing seen yet. */
struct phys_worst phys_worst_make(const char *what);

/* Adds one comparison (scale > 0; a NaN got or want counts as infinite). */
void phys_worst_add(struct phys_worst *w, double got, double want,
                    double scale, long long id);

/* Prints the worst ratio with its particle and checks it is <= bound. */
void phys_worst_check(const struct phys_worst *w, double bound);

/* The scheme's constants at the program's defaults (the parameter table
 * of app/parameter_table.c, read as the program reads it: app_hydro_props),
 * with kernel `kernel` and no energy floor.  Aborts the test on an unknown
 * kernel. */
void phys_hydro_defaults(struct hydro_props *hp, const char *kernel);

/* How a hand-built engine lays out its periodic cubic box. */
struct phys_layout {
  double box;        /* side of the periodic box, origin 0 */
  int split_size;    /* Scheduler:cell_split_size */
  int max_top_cells; /* Scheduler:max_top_level_cells */
  int threads;
};

/* Builds *e around parts[0 .. n) (malloc'ed; the engine owns them from now
 * on), with x, v, mass, u, h and id set: zeroes *e, fills the space, a
 * time line from 0 to 1 with dt_max 1e-2, and outputs that go to
 * /dev/null and are never due, then runs engine_init.  Aborts the test if
 * that fails. */
void phys_engine_start(struct engine *e, const struct hydro_props *hp,
                       struct part *parts, size_t n,
                       const struct phys_layout *layout);

/* Frees what phys_engine_start built, the particles included. */
void phys_engine_stop(struct engine *e);

/* Runs one engine_step and returns its result: 1 while the run goes on, 0
 * at the end.  Aborts the test with the message if the step fails. */
int phys_engine_step(struct engine *e);

/* Sets up *run as `swiftsph --scene scene -t threads -P o[0] -P o[1] ...`
 * does, in the current directory, with snapshots moved past the end so
 * none is written.  Aborts the test if the set-up fails. */
void phys_scene_start(struct app_run *run, const char *scene, int threads,
                      const char *const *overrides, int count);

/* Frees what phys_scene_start built (app_free). */
void phys_scene_stop(struct app_run *run);

/* A malloc'ed copy of the space's particles ordered by id. */
struct part *phys_parts_by_id(const struct space *s);

/* Uniform random numbers in [lo, hi) from scenes/placement.h's generator. */
double phys_uniform(struct rng *r, double lo, double hi);

#endif
