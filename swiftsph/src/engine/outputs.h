/* outputs.h - what a run writes between steps: the per-step line on stdout
 * and in timesteps.txt, statistics.txt, snapshots (through the engine's
 * write_snapshot callback) and task dumps. */
#ifndef SWIFTSPH_OUTPUTS_H
#define SWIFTSPH_OUTPUTS_H

#include "engine/engine.h"

struct conserved {
  double mass, kinetic, internal, potential, entropy;
  double com[3], momentum[3], angular_momentum[3];
};

/* Seconds on a monotonic clock. */
double outputs_wall_clock(void);

/* Opens timesteps.txt and statistics.txt in e->out.dir and writes their
 * headers (fails naming the file). */
int outputs_open(struct engine *e, struct sph_error *err);

/* After the step at e->ti_current (next: the next step's time): the step
 * line, then every statistics line and snapshot due in [now, next), each
 * after predicting the particles to its time. */
int outputs_after_step(struct engine *e, integertime_t next, double wall_ms,
                       struct sph_error *err);

/* Totals over all particles (gas and dark matter) at their predicted
 * state; the potential energy is half the sum of m phi over the gparts,
 * each phi from the particle's last force step. */
void outputs_conserved(const struct engine *e, struct conserved *c);

void outputs_close(struct engine *e);

#endif
