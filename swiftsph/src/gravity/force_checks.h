/* force_checks.h - the code's gravity against exact direct summation.
 *
 * With --gravity-force-checks N the engine calls force_checks_run after a
 * step's forces: every gpart whose id is a multiple of N gets its exact
 * acceleration and potential by summing over all gparts (O(N_checked N),
 * in parallel), and the file gravity_checks_step%04lld.txt lists them
 * beside the code's a_grav and potential; the summary gives the error
 * percentiles for the log (docs/swiftsph/force_checks.md;
 * swiftsph/analysis/force_errors.py plots the files).
 *
 * "Exact" is the force law the code approximates: each pair softened by
 * gravity/softening.h with the larger support of the two; in a periodic
 * cube each pair's nearest image, softened, plus the Ewald correction
 * (gravity/ewald.h) for all other images and the removed mean density.  A
 * particle's own softened self-potential is left out, as in gpart.potential;
 * in a periodic box its interaction with its own images, -G m c_phi(0), is
 * kept (it is part of the periodic system's potential). */
#ifndef SWIFTSPH_FORCE_CHECKS_H
#define SWIFTSPH_FORCE_CHECKS_H

#include <stddef.h>

#include "error.h"
#include "gravity/ewald.h"
#include "gravity/gpart.h"
#include "gravity/gravity_props.h"

/* The error percentiles of one check.  Percentiles interpolate linearly
 * between order statistics (numpy's default): the p-th of n sorted values
 * sits at position p / 100 (n - 1). */
struct force_check_summary {
  long long step;
  double time;
  size_t checked;          /* particles checked */
  double a_median, a_p90, a_p99;  /* of |a - a_exact| / |a_exact| */
  /* The potential's error |phi - phi_exact| divided by |phi_exact| in an
   * open box (potential_relative = 1); in a periodic box the potential
   * changes sign (its mean is zero), so divided by the rms of phi_exact
   * over the checked particles instead (potential_relative = 0). */
  int potential_relative;
  double phi_median, phi_p90, phi_p99;
};

/* The indices in g[0..count) of the gparts with id % every == 0, in array
 * order, into a new array *which (free() it; NULL when none) of *n entries.
 * every >= 1.  Returns 0, or -1 with e filled. */
int force_checks_select(const struct gpart *g, size_t count, long long every,
                        size_t **which, size_t *n, struct sph_error *e);

/* The exact acceleration a_exact[q] and potential phi_exact[q] (internal
 * units, with gp->G) of gpart which[q], q < n_which, summed over all count
 * gparts with `threads` (>= 1) pthreads.  Periodic (gp->periodic): box must
 * be a cube (box[0] = box[1] = box[2]) and ewald a table; open: ewald is
 * ignored (pass NULL).  Each particle's sum runs in one thread in array
 * order, so the result does not depend on `threads`.  Returns 0, or -1
 * with e filled. */
int force_checks_exact(const struct gpart *g, size_t count,
                       const struct gravity_props *gp, const double box[3],
                       const struct ewald_table *ewald, const size_t *which,
                       size_t n_which, int threads, double (*a_exact)[3],
                       double *phi_exact, struct sph_error *e);

/* The whole check: selects by id % every, computes the exact forces
 * (force_checks_exact), writes the text file `path` (header, then one row
 * per checked gpart: id, x, y, z, exact a, code a, exact potential, code
 * potential, |a - a_exact| / |a_exact|) through path.tmp renamed when
 * complete, and fills *out.  step and time go into the header and *out.
 * With no gpart selected the file has the header only and out->checked is
 * 0.  Returns 0, or -1 with e filled (nothing is left under `path` then). */
int force_checks_run(const struct gpart *g, size_t count,
                     const struct gravity_props *gp, const double box[3],
                     const struct ewald_table *ewald, long long every,
                     int threads, const char *path, long long step,
                     double time, struct force_check_summary *out,
                     struct sph_error *e);

/* The summary as one line without a newline, e.g. "gravity force checks
 * step 12: 1000 particles, |a - a_exact|/|a_exact| median 3.1e-04, 90%
 * 1.2e-03, 99% 4.5e-03; |phi - phi_exact|/|phi_exact| median ...", into
 * buf (truncated to size - 1 characters).  Returns buf. */
char *force_checks_format(const struct force_check_summary *s, char *buf,
                          size_t size);

#endif
