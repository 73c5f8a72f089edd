/* outputs.h - what a run writes between steps: the per-step line on stdout
 * and in timesteps.txt, statistics.txt (statistics.h), snapshots (through
 * the engine's write_snapshot callback) and task dumps. */
#ifndef SWIFTSPH_OUTPUTS_H
#define SWIFTSPH_OUTPUTS_H

#include "engine/engine.h"
#include "io/units.h"

/* SWIFT's step-property bits (timesteps.txt's Props) that swiftsph sets,
 * with SWIFT's values; they gather in engine.step_props during a step. */
enum step_property {
  STEP_PROP_REBUILD = 1 << 0,    /* the cells were rebuilt before the step */
  STEP_PROP_STATISTICS = 1 << 3, /* a statistics line was written after it */
  STEP_PROP_SNAPSHOT = 1 << 4    /* a snapshot of the schedule, likewise */
};

/* How long a step took, in milliseconds. */
struct step_timing {
  double wall_ms; /* the step's graph built and run, its results gathered */
  double run_ms;  /* the task graph's run alone (for the dead time) */
};

/* Seconds on a monotonic clock. */
double outputs_wall_clock(void);

/* Opens timesteps.txt and statistics.txt in e->out.dir and writes their
 * headers, statistics.txt's with the units of the run's internal unit
 * system (fails naming the file). */
int outputs_open(struct engine *e, const struct unit_system *units,
                 struct sph_error *err);

/* After the step at e->ti_current (next: the next step's time): every
 * statistics line and snapshot due in [now, next), each after predicting
 * the particles to its time, then the step's line. */
int outputs_after_step(struct engine *e, integertime_t next,
                       const struct step_timing *timing, struct sph_error *err);

void outputs_close(struct engine *e);

#endif
