/* cell.h - one cell of swiftsph's adaptive octree.
 *
 * The top level is a uniform grid of cells at least as wide as the largest
 * kernel support, so that every gas particle's neighbours lie in its own
 * cell or the 26 around it.  A cell with more than Scheduler:cell_split_size
 * particles (gas or gravity) is split into 8.  A cell's particles are
 * contiguous slices of the space's arrays, its children's slices sub-slices
 * of it.
 *
 * Each physics module has its own part of a cell, with its own particles,
 * resource (lock) and per-cell tasks, so that hydro and gravity tasks on
 * one cell run at the same time - they write different fields:
 * - hydro: the gas slice, the sorts, h_max; hydro's recursion stops where
 *   the children would be narrower than their particles' supports
 *   (hydro.split), and its self tasks live on those task leaves;
 * - gravity: the gpart slice, the multipole and local field tensors
 *   (gravity/multipole.h); its recursion goes down to the leaves.
 * Top-level cells own the per-cell tasks of a step (the integrator's drift,
 * kicks and time step, hydro's sort, ghost and limiter, gravity's
 * long-range, mesh and down tasks), which act on the whole subtree. */
#ifndef SWIFTSPH_CELL_H
#define SWIFTSPH_CELL_H

#include <quicksched.h>

#include "gravity/gpart.h"
#include "hydro/part.h"

/* The 13 directions of the pair tasks' sorts: the 26 neighbour offsets
 * folded in opposite pairs. */
#define SORT_DIRECTIONS 13

struct sort_entry {
  float d; /* position along the direction, relative to the cell's corner */
  int i;   /* index in the cell's slice */
};

struct gravity_tensors; /* gravity/multipole.h */

struct cell_hydro {
  struct part *parts;
  struct xpart *xparts;
  int count;
  integertime_t ti_end_min;  /* earliest step end of its gas */
  int split;                 /* hydro's recursion goes on into the progeny */
  int task_leaf;             /* self tasks live here */
  float h_max;               /* largest h of its particles */
  float dx_max_sort;         /* top cells: largest drift since the sort */
  int sorted;                /* top cells: the sorts exist (since rebuild) */
  unsigned sort_mask;        /* directions its pair tasks need */
  struct sort_entry *sort;   /* count entries per direction in sort_mask */
  qsched_res_t res;
  /* top cells: hydro's per-cell tasks (-1 when the step has none) */
  qsched_task_t t_sort, t_ghost, t_limiter;
};

struct cell_gravity {
  struct gpart *parts;
  int count;
  integertime_t ti_end_min;  /* earliest step end of its gparts */
  struct gravity_tensors *tensors; /* NULL without gravity */
  qsched_res_t res;
  /* top cells: gravity's per-cell tasks (-1 when the step has none) */
  qsched_task_t t_long_range, t_mesh, t_down;
};

struct cell {
  double loc[3];   /* lower corner */
  double width[3]; /* a periodic box need not be a cube: neither are cells */
  int depth;
  int split;       /* has progeny */
  struct cell *progeny[8];
  struct cell *top;

  integertime_t ti_end_min;  /* earliest step end of its particles (gas and
                                gravity) */
  int owner;       /* top cells: the MPI rank that owns the particles */
  int local;       /* top cells: owned by this rank; a foreign top cell
                      holds copies of its owner's particles when it is
                      next to a local one (domain/domain.h), or none */
  integertime_t ti_drift;    /* top cells: time the particles are at */
  float dx_max;              /* top cells: largest drift since rebuild */

  struct cell_hydro hydro;
  struct cell_gravity grav;
  /* top cells: the integrator's per-cell tasks */
  qsched_task_t t_drift, t_kick2, t_timestep, t_kick1;
};

/* Whether some particle of c (of any kind; gas; gravity) ends its step
 * now. */
static inline int cell_is_active(const struct cell *c, integertime_t now) {
  return c->ti_end_min == now;
}
static inline int cell_is_active_hydro(const struct cell *c, integertime_t now) {
  return c->hydro.ti_end_min == now;
}
static inline int cell_is_active_gravity(const struct cell *c,
                                         integertime_t now) {
  return c->grav.ti_end_min == now;
}

/* Whether c may have active gas (or gparts) when a step's graph is
 * built.  A local
 * cell knows; the cells below a foreign top cell hold the step ends of the
 * particles last received, which may be old, so they follow their top
 * cell's, which the ranks share every step: a task too many finds no
 * active particle and does nothing. */
static inline int cell_may_be_active_hydro(const struct cell *c,
                                           integertime_t now) {
  return cell_is_active_hydro(c->top->local ? c : c->top, now);
}
static inline int cell_may_be_active_gravity(const struct cell *c,
                                             integertime_t now) {
  return cell_is_active_gravity(c->top->local ? c : c->top, now);
}

/* The sorted entries of direction sid (which must be in c->sort_mask). */
static inline struct sort_entry *cell_sort(const struct cell *c, int sid) {
  int slot = __builtin_popcount(c->hydro.sort_mask & ((1u << sid) - 1u));
  return c->hydro.sort + (size_t)slot * c->hydro.count;
}

/* The smallest width of a cell of c's subtree: down to hydro's levels
 * (hydro_levels != 0) or to the leaves. */
double cell_smallest_width(const struct cell *c, int hydro_levels);

/* The unit vector of direction sid: offsets (a,b,c) of the 26 neighbours
 * with index (a+1)*9+(b+1)*3+(c+1) < 13. */
void sort_direction(int sid, float axis[3]);

/* The direction and orientation of the pair (ci, cj) whose centres differ by
 * `offset` cell widths in each axis (each -1, 0 or 1, not all 0): returns
 * sid, and sets *flip when cj lies on the negative side (the pair is then
 * processed as (cj, ci)). */
int sort_direction_of_offset(const int offset[3], int *flip);

/* Sorts the particles of every cell below (and including) top cell T whose
 * sort_mask is not empty, along each direction of its mask - unless the
 * existing sorts are still good: pair loops widen their windows by the
 * drifts since the sort (dx_max_sort), so T is only sorted again once its
 * particles moved more than a tenth of its smallest cell. */
void cell_sort_top(struct cell *T);

#endif
