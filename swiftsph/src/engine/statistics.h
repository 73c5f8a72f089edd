/* statistics.h - the run's conserved totals and statistics.txt, in the
 * layout of SWIFT's file (docs/swiftsph/usage.md lists the columns). */
#ifndef SWIFTSPH_STATISTICS_H
#define SWIFTSPH_STATISTICS_H

#include <stdio.h>

#include "engine/engine.h"
#include "io/units.h"

struct conserved {
  double mass;             /* gas and dark matter */
  double gas_mass, dark_matter_mass;
  double kinetic, internal, potential, entropy;
  double com[3], momentum[3], angular_momentum[3];
};

/* Totals over all particles (gas and dark matter, of every rank:
 * collective) at their predicted
 * state; the potential energy is half the sum of m phi over the gparts,
 * each phi from the particle's last force step; the entropy is the gas's
 * sum of m P / rho^gamma. */
void statistics_conserved(const struct engine *e, struct conserved *c);

/* The header of statistics.txt: every column's number, meaning and unit
 * (in cgs, for some also in Msun, yr, pc; values in the units u), then the
 * column numbers and labels.  gamma: the gas's adiabatic index (the
 * entropy's unit depends on it). */
void statistics_write_header(FILE *f, const struct unit_system *u, double gamma);

/* One line of statistics.txt: the totals c at `time`, written during
 * `step`. */
void statistics_write_line(FILE *f, long long step, double time,
                           const struct conserved *c);

#endif
