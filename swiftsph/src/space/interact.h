/* interact.h - the self and pair loops of the density and force tasks.
 *
 * A self task interacts the particles of one cell with each other, a pair
 * task those of two touching cells of equal size.  Only active particles
 * (ti_end == now) gather; inactive ones are read as neighbours.  Pair loops
 * use the cells' sorts along the pair's direction sid (ci -> cj), with
 * shift added to cj's positions to bring it next to ci in a periodic box. */
#ifndef SWIFTSPH_INTERACT_H
#define SWIFTSPH_INTERACT_H

#include "hydro/hydro_props.h"
#include "space/cell.h"

/* One cell's positions as floats relative to a reference corner, with
 * their supports, in the order a loop visits them: the inner loops then
 * read contiguous arrays (and can be vectorised).  One per thread, large
 * enough for the biggest cell. */
struct particle_cache {
  float *x, *y, *z, *H;
  float *d;    /* sort key (pair loops) */
  float *r2;   /* scratch: squared distances of the candidates */
  int *hits;   /* scratch: candidates within reach */
  struct part **p;
  int capacity;
};

/* Makes room for n particles; -1 when out of memory. */
int particle_cache_reserve(struct particle_cache *c, int n);
void particle_cache_free(struct particle_cache *c);

void interact_density_self(const struct hydro_props *hp, struct cell *c,
                           integertime_t now, struct particle_cache *cache);
void interact_density_pair(const struct hydro_props *hp, struct cell *ci,
                           struct cell *cj, int sid, const double shift[3],
                           integertime_t now, struct particle_cache *cache);
void interact_force_self(const struct hydro_props *hp, struct cell *c,
                         integertime_t now, struct particle_cache *cache);
void interact_force_pair(const struct hydro_props *hp, struct cell *ci,
                         struct cell *cj, int sid, const double shift[3],
                         integertime_t now, struct particle_cache *cache);

/* A neighbour seen from one particle: the ghost's few recomputed
 * densities loop over such a list instead of the cells. */
struct neighbour {
  float dx[3]; /* x_i - x_j */
  float r2;
  float mass;
  float u;
  float v[3];
};

struct neighbour_list {
  struct neighbour *items;
  int count, capacity;
};

/* Appends to l every particle of c's subtree (positions shifted by shift)
 * within R of x, skipping cells whose box is farther than R.  Returns -1
 * when the list cannot grow. */
int interact_collect_neighbours(const struct cell *c, const double x[3],
                                const double shift[3], float R,
                                struct neighbour_list *l);

/* Recomputes p's density sums at its current h from a list collected with a
 * radius of at least its support. */
void interact_density_from_list(const struct hydro_props *hp, struct part *p,
                                const struct neighbour_list *l);

#endif
