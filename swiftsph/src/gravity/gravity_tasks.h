/* gravity_tasks.h - the cell-level work of the tree-gravity force loop.
 *
 * The engine runs these as scheduler tasks, concurrently on different
 * cells, ordered per step as
 *
 *   multipoles_build(T) for every top cell T
 *     -> self(T), pair(Ti, Tj) (kind PAIR), long_range(T)
 *     -> down(T) for the active T,
 *
 * with the pair tasks of one cell serialised by the cells' resources.
 * The data flow: multipoles_build drifts nothing; it resets the active
 * gparts' accumulators (keeping |a| as a_grav_prev for the adaptive
 * criterion), builds every cell's multipole bottom-up (P2M, M2M) and
 * clears the local fields.  The self, pair and long-range tasks add
 * particle-particle forces to the gparts (P2P) and multipole fields to the
 * cells' local fields (M2L); down carries each local field to the leaves
 * (L2L) and onto the particles (L2P).  Each function writes only the
 * subtrees it is given (no globals, no statics) and allocates nothing.
 * Results are accelerations and potentials in internal units, times G;
 * in a periodic box only the tree's short-range share (truncation.h).
 * The method and its formulas: docs/swiftsph/gravity.md. */
#ifndef SWIFTSPH_GRAVITY_TASKS_H
#define SWIFTSPH_GRAVITY_TASKS_H

#include "error.h"
#include "gravity/gravity_props.h"
#include "gravity/multipole.h"
#include "space/space.h"

/* Gives every cell of every top cell's subtree its struct gravity_tensors
 * (c->grav.tensors; one block per top cell).  Call after each rebuild, and
 * gravity_tensors_free before the next one frees the cells.  Fails on
 * out-of-memory (nothing is then left allocated). */
int gravity_tensors_alloc(struct space *s, struct sph_error *e);

/* Frees what gravity_tensors_alloc gave and sets the pointers to NULL. */
void gravity_tensors_free(struct space *s);

/* Once T's gparts are drifted to now: for each active gpart sets
 * a_grav_prev = |a_grav| (the last step's total, tree + mesh) and zeroes
 * a_grav and potential; builds the multipoles of T's subtree (P2M at the
 * leaves, M2M above, r_max exact); records each cell's active count,
 * smallest a_grav_prev and its gparts' bounding box; clears the local
 * fields.  Writes only T's subtree. */
void gravity_multipoles_build(const struct gravity_props *gp, struct cell *T,
                              integertime_t now);

/* The same below T only, for a foreign top cell's gparts as its owner
 * sent them (already reset: only counted): T's own tensors are left as
 * they are (shared by its owner, other tasks read them meanwhile). */
void gravity_multipoles_build_below(struct cell *T, integertime_t now);

/* Whether two top cells of widths wi and wj whose centres are dx apart
 * (nearest periodic image) may need each other's particles, i.e. their
 * multipoles may fail the geometric criterion (theta_cr) while their
 * particles stay in them (and drift half a diagonal more before the next
 * rebuild), within a periodic box's cut-off.  The MPI domains copy the
 * particles of such foreign cells (domain/exchange.c); two cells of
 * different ranks beyond this reach always meet by their multipoles. */
int gravity_cells_may_pair(const struct gravity_props *gp, const double dx[3],
                           const double wi[3], const double wj[3]);

enum gravity_top_kind {
  GRAVITY_TOP_NONE,      /* no interaction (empty, or the mesh's alone) */
  GRAVITY_TOP_PAIR,      /* a pair task walks both trees */
  GRAVITY_TOP_LONG_RANGE /* one M2L between the top multipoles */
};

/* How distinct top cells ci and cj interact this step (symmetric in ci,
 * cj): NONE when either has no mass or, with gp->periodic, their
 * particles are all farther apart than r_cut_max r_s (the same test as the
 * walks'); LONG_RANGE when
 * their top multipoles pass gravity_mac_accept, or when they are top cells
 * of different MPI ranks beyond gravity_cells_may_pair's reach; else PAIR.  Sets shift to
 * what is added to cj's positions to bring its nearest periodic image next
 * to ci (zero unless s->periodic).  Reads only what multipoles_build wrote,
 * so it answers the same all step; call it after both are built. */
enum gravity_top_kind gravity_top_pair_kind(const struct gravity_props *gp,
                                            const struct space *s,
                                            const struct cell *ci,
                                            const struct cell *cj,
                                            double shift[3]);

/* All interactions among the gparts of c's subtree, received by its active
 * gparts and cells: the progeny's pairs walked as in gravity_pair, P2P in
 * the leaves.  Writes only c's subtree. */
void gravity_self(const struct gravity_props *gp, struct cell *c,
                  integertime_t now);

/* All interactions between the subtrees of ci and cj (cj's positions plus
 * shift): a pair of cells that passes gravity_mac_accept gets one M2L into
 * the local fields (mutual when both are active), otherwise the larger cell
 * (by r_max) is opened, down to P2P between leaves.  Only active gparts
 * and cells receive; with gp->periodic the kernels are truncated, P2P
 * pairs farther apart than r_cut_max r_s get nothing, and sub-pairs whose
 * particles are all that far apart (by the bounding boxes of their
 * particles and by their r_max spheres) are skipped.  Writes only the two
 * subtrees. */
void gravity_pair(const struct gravity_props *gp, struct cell *ci,
                  struct cell *cj, const double shift[3], integertime_t now);

/* For every top cell cj whose kind with T is LONG_RANGE: one M2L from cj's
 * top multipole into T's top local field (nothing if T is inactive).
 * Writes only T's top tensors. */
void gravity_long_range(const struct gravity_props *gp, const struct space *s,
                        struct cell *T, integertime_t now);

/* L2L of the local fields down T's subtree into its active cells and L2P
 * into its active gparts (adds G times the field's acceleration and
 * potential).  Writes only T's subtree. */
void gravity_down(const struct gravity_props *gp, struct cell *T,
                  integertime_t now);

/* The gravity time step sqrt(2 eta epsilon / |a_grav|) of g (HUGE_VAL
 * when a_grav = 0). */
double gravity_timestep(const struct gravity_props *gp, const struct gpart *g);

#endif
