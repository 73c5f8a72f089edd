/* space.h - the particles and the cells that hold them.
 *
 * space_rebuild sorts the particles into a top-level grid and splits the
 * grid's cells into octrees; it runs at start-up and whenever particles
 * have moved or grown far enough that the cells no longer guarantee that
 * all neighbours are in adjacent cells (space_needs_rebuild). */
#ifndef SWIFTSPH_SPACE_H
#define SWIFTSPH_SPACE_H

#include <stddef.h>

#include "error.h"
#include "space/cell.h"

struct space {
  double dim[3];      /* box size; for open boxes the particles' extent */
  double origin[3];   /* lower corner of the box */
  int periodic;
  struct part *parts;     /* gas (NULL in a gravity-only run) */
  struct xpart *xparts;
  size_t nr_parts;
  /* copies of the particles of the foreign top cells next to this
   * rank's (domain/domain.h; NULL on one rank) */
  struct part *foreign_parts;
  struct xpart *foreign_xparts;
  size_t nr_foreign;
  struct gpart *foreign_gparts;
  size_t nr_foreign_gparts;
  struct gpart *gparts;   /* every massive particle when gravity is on:
                             one per gas particle (gpart.part links it)
                             and the dark matter (NULL without gravity) */
  size_t nr_gparts;

  int split_size;     /* Scheduler:cell_split_size */
  int grav_split_size; /* Scheduler:cell_split_size_gravity */
  int max_top_cells;  /* Scheduler:max_top_level_cells, per side */
  float kernel_gamma; /* support / h */

  int cdim[3];
  struct cell *top;   /* cdim[0] * cdim[1] * cdim[2] top-level cells */
  int nr_top;
  struct cell_block *blocks; /* storage of the progeny */
  int nr_cells;       /* all cells, top and progeny */
  int max_depth;
};

/* The width of a cell over the largest kernel support it must hold (see
 * space.c), and the fewest cells a periodic axis may have. */
#define SPACE_REBUILD_MARGIN 1.1
#define SPACE_MIN_PERIODIC_CELLS 3

/* Gravity's tree is rebuilt once a top cell's particles have drifted more
 * than this fraction of its smallest leaf: the multipoles follow the
 * particles (they are made from them every step), so the forces stay right
 * after any drift, but the cells' r_max grow and the walk opens more
 * cells. */
#define SPACE_GRAVITY_REBUILD_DRIFT 0.5

/* With gravity the top grid has at most about this many gparts per cell
 * on average: the top cells' pair and long-range decisions cost the square
 * of their number each step (all pairs are examined), while the tree below
 * a top cell walks its own interactions.  A uniform sphere of 4096 gparts
 * on the default 12^3 grid ran 50 times slower per step than on 3^3. */
#define SPACE_GRAVITY_TOP_PARTICLES 1000

struct domain;

/* Sorts the particles into cells (reordering parts and xparts), wrapping
 * positions into a periodic box first.  On several ranks the grid is the
 * same on all of them (its bounds and supports are reduced), and the
 * domain moves the particles to their cells' owners and copies the
 * proxies (domain_distribute).  Fails (with a message naming the
 * smoothing length) when a periodic box is too small for 3 cells of the
 * largest support per side, and on out-of-memory.  Collective. */
int space_rebuild(struct space *s, struct domain *d, struct sph_error *e);

/* The index of the top cell that holds position x. */
int space_top_index(const struct space *s, const double x[3]);

/* Brings x into [origin, origin + dim) of a periodic box (particles drift
 * out of it between rebuilds; outputs show them inside). */
void space_wrap_position(const struct space *s, double x[3]);

/* Whether this rank's cells must be rebuilt before the next step: some
 * particle's support plus twice dx_max (the largest drift since the
 * rebuild, over all ranks) exceeds the width of the cells its tasks live
 * on, or gravity particles drifted too far (SPACE_GRAVITY_REBUILD_DRIFT). */
int space_needs_rebuild(const struct space *s, float dx_max);

/* Recomputes h_max of c and every cell below from the particles' h: the
 * pair loops' windows depend on it, so whatever changes h (drift, ghost)
 * calls this before the next loop reads the cells. */
float cell_update_h_max(struct cell *c);

/* Recomputes ti_end_min of c and every cell below from the particles' step
 * ends (after time steps change them); returns c's. */
integertime_t cell_update_ti_end_min(struct cell *c);

/* The same for the gas's hydro.ti_end_min alone (a foreign cell's gas
 * arrives while its gparts may still be arriving). */
void cell_update_hydro_ti_end_min(struct cell *c);

/* Frees the cells and the foreign particles (not the local ones). */
void space_free_cells(struct space *s);

/* The top cell at grid index (i, j, k), each wrapped periodically. */
struct cell *space_top_cell(const struct space *s, int i, int j, int k);

/* The top cell at offset o (each -1, 0 or 1) from grid index (i, j, k), or
 * NULL outside an open box; shift is set to what brings its positions next
 * to (i, j, k)'s in a periodic box. */
struct cell *space_top_neighbour(const struct space *s, int i, int j, int k,
                                 const int o[3], double shift[3]);

/* Visits every cell of the subtree of c, parents before children. */
void cell_visit(struct cell *c, void (*fn)(struct cell *, void *), void *ctx);

#endif
