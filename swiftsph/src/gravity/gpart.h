/* gpart.h - what swiftsph stores per gravity particle.
 *
 * Every massive particle has a gpart: dark matter (and any collisionless
 * particle read as PartType1) has only a gpart, a gas particle has a part
 * (hydro/part.h) and a gpart linked to it.  Gravity's tasks read and write
 * gparts only, so they never touch hydro's fields and hydro's never touch
 * these: the two physics can run on one cell at the same time.
 *
 * The time line: a dark-matter gpart is integrated on its own (ti_begin,
 * ti_end, time_bin, and the kicked velocity v_full); a gas gpart follows its
 * part - the integrator copies the part's step into it, drifts it to the
 * part's position, and kicks the part with a_grav.  So gravity's tasks see
 * one kind of particle whatever its type.  The array is ordered by cell
 * after every rebuild, like the parts; the links are indices, repaired by
 * the rebuild. */
#ifndef SWIFTSPH_GPART_H
#define SWIFTSPH_GPART_H

#include "hydro/part.h"

enum gpart_type { GPART_GAS = 0, GPART_DARK_MATTER = 1 };

struct gpart {
  double x[3];        /* position at the current time */
  float v_full[3];    /* velocity integrated by the kicks (dark matter; gas
                         gparts: the part's v_full, copied by the kicks) */
  float a_grav[3];    /* tree + mesh acceleration of the last force loop */
  float potential;    /* specific potential of the last force loop (tree +
                         mesh, without the particle's own softened
                         self-potential) */
  float mass;
  float epsilon;      /* Plummer-equivalent softening length; the softened
                         kernel reaches to 3 epsilon (gravity/softening.h) */
  float a_grav_prev;  /* |a_grav| of the previous force loop: the adaptive
                         opening criterion's accuracy scale (0 before the
                         first, which uses the geometric criterion) */
  float x_diff_rebuild[3]; /* displacement since the last rebuild */
  long long id;       /* dark matter: the ParticleID; gas: the part's id */
  long long part;     /* gas: index of its part in the space's arrays;
                         dark matter: -1 */
  integertime_t ti_begin, ti_end, ti_kick;
  signed char time_bin;
  signed char type;   /* enum gpart_type */
};

static inline int gpart_is_active(const struct gpart *g, integertime_t now) {
  return g->ti_end == now;
}

#endif
