/* space.c - building the top-level grid and the octrees below it.
 *
 * A rebuild (1) wraps positions into the periodic box, or takes the
 * particles' extent as an open box, (2) chooses the top grid so a cell is at
 * least SPACE_REBUILD_MARGIN times the largest kernel support, capped at
 * Scheduler:max_top_level_cells per side and, with gravity, at about
 * SPACE_GRAVITY_TOP_PARTICLES gparts per cell, (3) orders the particles by top
 * cell with a counting sort, and (4) splits each cell into octants while it
 * holds more than Scheduler:cell_split_size particles and the octants stay
 * SPACE_REBUILD_MARGIN times wider than its particles' supports.  The
 * margin lets smoothing lengths grow and particles drift for a while before
 * the next rebuild (space_needs_rebuild decides when). */
#include "space/space.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "domain/domain.h"

#define MAX_DEPTH 24
#define CELL_BLOCK 512

struct cell_block {
  struct cell cells[CELL_BLOCK];
  int used;
  struct cell_block *next;
};

static struct cell *new_cell(struct space *s) {
  if (!s->blocks || s->blocks->used == CELL_BLOCK) {
    struct cell_block *b = calloc(1, sizeof *b);
    if (!b) return NULL;
    b->next = s->blocks;
    s->blocks = b;
  }
  s->nr_cells++;
  return &s->blocks->cells[s->blocks->used++];
}

static void free_sorts(struct cell *c, void *ctx) {
  (void)ctx;
  free(c->hydro.sort);
  c->hydro.sort = NULL;
}

void space_free_cells(struct space *s) {
  for (int i = 0; i < s->nr_top; i++) cell_visit(&s->top[i], free_sorts, NULL);
  free(s->top);
  s->top = NULL;
  s->nr_top = 0;
  while (s->blocks) {
    struct cell_block *next = s->blocks->next;
    free(s->blocks);
    s->blocks = next;
  }
  s->nr_cells = 0;
  free(s->foreign_parts);
  free(s->foreign_xparts);
  free(s->foreign_gparts);
  s->foreign_parts = NULL;
  s->foreign_xparts = NULL;
  s->foreign_gparts = NULL;
  s->nr_foreign = s->nr_foreign_gparts = 0;
}

void cell_visit(struct cell *c, void (*fn)(struct cell *, void *), void *ctx) {
  fn(c, ctx);
  if (c->split)
    for (int k = 0; k < 8; k++) cell_visit(c->progeny[k], fn, ctx);
}

struct cell *space_top_cell(const struct space *s, int i, int j, int k) {
  i = (i + s->cdim[0]) % s->cdim[0];
  j = (j + s->cdim[1]) % s->cdim[1];
  k = (k + s->cdim[2]) % s->cdim[2];
  return &s->top[(i * s->cdim[1] + j) * s->cdim[2] + k];
}

struct cell *space_top_neighbour(const struct space *s, int i, int j, int k,
                                 const int o[3], double shift[3]) {
  int n[3] = {i + o[0], j + o[1], k + o[2]};
  for (int d = 0; d < 3; d++)
    if (!s->periodic && (n[d] < 0 || n[d] >= s->cdim[d])) return NULL;
  const struct cell *ci = space_top_cell(s, i, j, k);
  struct cell *cj = space_top_cell(s, n[0], n[1], n[2]);
  for (int d = 0; d < 3; d++)
    shift[d] = ci->loc[d] + o[d] * ci->width[d] - cj->loc[d];
  return cj;
}

void space_wrap_position(const struct space *s, double x[3]) {
  for (int d = 0; d < 3; d++) {
    double rel = x[d] - s->origin[d];
    if (rel < 0 || rel >= s->dim[d]) {
      rel -= floor(rel / s->dim[d]) * s->dim[d];
      if (rel >= s->dim[d]) rel = 0; /* -tiny wraps to dim: round */
      x[d] = s->origin[d] + rel;
    }
  }
}

static void extend_bounds(const double *x, double lo[3], double hi[3]) {
  for (int d = 0; d < 3; d++) {
    lo[d] = fmin(lo[d], x[d]);
    hi[d] = fmax(hi[d], x[d]);
  }
}

static int wrap_or_bound(struct space *s, const struct domain *dom) {
  if (s->periodic) {
    for (size_t p = 0; p < s->nr_parts; p++) space_wrap_position(s, s->parts[p].x);
    for (size_t g = 0; g < s->nr_gparts; g++) space_wrap_position(s, s->gparts[g].x);
    return 0;
  }
  double lo[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, hi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
  for (size_t p = 0; p < s->nr_parts; p++) extend_bounds(s->parts[p].x, lo, hi);
  for (size_t g = 0; g < s->nr_gparts; g++) extend_bounds(s->gparts[g].x, lo, hi);
  if (domain_min_doubles(dom, lo, 3) || domain_max_doubles(dom, hi, 3)) return -1;
  for (int d = 0; d < 3; d++) {
    double extent = fmax(hi[d] - lo[d], 1e-10 * (fabs(lo[d]) + 1));
    s->origin[d] = lo[d] - 1e-6 * extent;
    s->dim[d] = extent * (1 + 2e-6);
  }
  return 0;
}

static float max_h(const struct part *p, size_t n) {
  float h = 0;
  for (size_t i = 0; i < n; i++) h = fmaxf(h, p[i].h);
  return h;
}

/* The most top cells per side gravity wants: about
 * SPACE_GRAVITY_TOP_PARTICLES gparts per top cell (see space.h), at least
 * the periodic minimum; no limit without gravity. */
static double gravity_top_cells(double nr_gparts, int periodic) {
  if (!nr_gparts) return HUGE_VAL;
  double n = floor(cbrt(nr_gparts / SPACE_GRAVITY_TOP_PARTICLES));
  return fmax(n, periodic ? SPACE_MIN_PERIODIC_CELLS : 1);
}

/* The grid from every rank's particles: the largest support and the
 * number of gparts are reduced over the ranks. */
/* At least one top cell per rank: the axis of the widest cells gets one
 * more until there are as many cells as ranks (a gravity-only run of few
 * particles has a grid of one cell otherwise), as long as the cells stay
 * wider than the largest kernel support. */
static int one_cell_per_rank(struct space *s, int nr_ranks, double support,
                             struct sph_error *e) {
  while ((long long)s->cdim[0] * s->cdim[1] * s->cdim[2] < nr_ranks) {
    int d = 0;
    for (int k = 1; k < 3; k++)
      if (s->dim[k] / s->cdim[k] > s->dim[d] / s->cdim[d]) d = k;
    if (s->dim[d] / (s->cdim[d] + 1) < support)
      return sph_fail(e, "%d MPI ranks need as many top cells, but the largest "
                      "kernel support %g allows only %d x %d x %d: use fewer "
                      "ranks", nr_ranks, support / SPACE_REBUILD_MARGIN,
                      s->cdim[0], s->cdim[1], s->cdim[2]);
    s->cdim[d]++;
  }
  return 0;
}

static int choose_top_grid(struct space *s, const struct domain *dom,
                           struct sph_error *e) {
  double global[2] = {max_h(s->parts, s->nr_parts), (double)s->nr_gparts};
  if (domain_max_doubles(dom, global, 1) || domain_sum_doubles(dom, global + 1, 1))
    return sph_fail(e, "MPI: cannot reduce the particles' extent");
  double support = SPACE_REBUILD_MARGIN * s->kernel_gamma * global[0];
  for (int d = 0; d < 3; d++) {
    double n = support > 0 ? floor(s->dim[d] / support) : s->max_top_cells;
    n = fmin(fmin(n, s->max_top_cells), gravity_top_cells(global[1], s->periodic));
    s->cdim[d] = n < 1 ? 1 : (int)n;
    if (s->periodic && s->cdim[d] < SPACE_MIN_PERIODIC_CELLS)
      return sph_fail(e,
                      "largest kernel support %g is too large for the "
                      "periodic box: axis %d of length %g needs at least %d "
                      "cells of %g (reduce SPH:h_max or use more particles)",
                      support / SPACE_REBUILD_MARGIN, d, s->dim[d],
                      SPACE_MIN_PERIODIC_CELLS, support);
  }
  return one_cell_per_rank(s, dom->nr_ranks, support, e);
}

/* Reorders the n elements of `size` bytes at base by key (0 .. nr_keys-1),
 * stably, returning the start of each key's run in first[0 .. nr_keys]
 * (first[nr_keys] = n).  Stability is what keeps the gas and its gparts
 * in step: a gas particle and its gpart have the same position, hence the
 * same keys at every level, so after the same sorts the k-th gas gpart is
 * still the k-th gas particle's (repair_links). */
static int counting_sort(void *base, size_t size, size_t n, const int *key,
                         int nr_keys, size_t *first) {
  memset(first, 0, (nr_keys + 1) * sizeof *first);
  if (n == 0) return 0;
  char *tmp = malloc(n * size);
  size_t *next = malloc(nr_keys * sizeof *next);
  if (!tmp || !next) {
    free(tmp);
    free(next);
    return -1;
  }
  for (size_t i = 0; i < n; i++) first[key[i] + 1]++;
  for (int k = 0; k < nr_keys; k++) first[k + 1] += first[k];
  memcpy(next, first, nr_keys * sizeof *next);
  for (size_t i = 0; i < n; i++)
    memcpy(tmp + next[key[i]]++ * size, (char *)base + i * size, size);
  memcpy(base, tmp, n * size);
  free(next);
  free(tmp);
  return 0;
}

/* The gas (parts and xparts by the same keys) and the gparts of one slice
 * sorted by key; first/gfirst get each key's start. */
static int sort_slices(struct part *parts, struct xpart *xparts, size_t n,
                       const int *key, size_t *first, struct gpart *gparts,
                       size_t gn, const int *gkey, size_t *gfirst, int nr_keys) {
  return counting_sort(parts, sizeof *parts, n, key, nr_keys, first) ||
         counting_sort(xparts, sizeof *xparts, n, key, nr_keys, first) ||
         counting_sort(gparts, sizeof *gparts, gn, gkey, nr_keys, gfirst);
}

/* After the sorts: the k-th gas gpart belongs to the k-th gas particle
 * (see counting_sort). */
static void repair_links(struct space *s) {
  long long k = 0;
  for (size_t g = 0; g < s->nr_gparts; g++) {
    if (s->gparts[g].type != GPART_GAS) continue;
    s->gparts[g].part = k;
    s->xparts[k].gpart = (long long)g;
    k++;
  }
}

int space_top_index(const struct space *s, const double x[3]) {
  int idx[3];
  for (int d = 0; d < 3; d++) {
    idx[d] = (int)((x[d] - s->origin[d]) / (s->dim[d] / s->cdim[d]));
    if (idx[d] >= s->cdim[d]) idx[d] = s->cdim[d] - 1;
    if (idx[d] < 0) idx[d] = 0;
  }
  return (idx[0] * s->cdim[1] + idx[1]) * s->cdim[2] + idx[2];
}

/* Octant keys (bit 4 >> d set in the upper half of axis d) of n positions
 * at stride bytes from x0. */
static void octant_keys(const struct cell *c, const char *x0, size_t stride,
                        int n, int *key) {
  for (int i = 0; i < n; i++) {
    const double *x = (const double *)(x0 + i * stride);
    key[i] = 0;
    for (int d = 0; d < 3; d++)
      if (x[d] >= c->loc[d] + 0.5 * c->width[d]) key[i] |= 4 >> d;
  }
}

static int sort_into_octants(struct cell *c, size_t first[9], size_t gfirst[9]) {
  const int n = c->hydro.count, gn = c->grav.count;
  int *key = malloc((size_t)(n + gn + 1) * sizeof *key);
  if (!key) return -1;
  if (n)
    octant_keys(c, (const char *)c->hydro.parts[0].x, sizeof(struct part), n,
                key);
  if (gn)
    octant_keys(c, (const char *)c->grav.parts[0].x, sizeof(struct gpart), gn,
                key + n);
  int rc = sort_slices(c->hydro.parts, c->hydro.xparts, n, key, first,
                       c->grav.parts, gn, key + n, gfirst, 8);
  free(key);
  return rc;
}

/* Splits c while hydro or gravity wants it (see the file's comment). */
static int cell_split(struct space *s, struct cell *c) {
  c->hydro.h_max = max_h(c->hydro.parts, c->hydro.count);
  double child_w_min = 0.5 * fmin(c->width[0], fmin(c->width[1], c->width[2]));
  int hydro_split = c->hydro.count > s->split_size && c->depth < MAX_DEPTH &&
                    child_w_min >= SPACE_REBUILD_MARGIN * s->kernel_gamma * c->hydro.h_max;
  int gravity_split = c->grav.count > s->grav_split_size && c->depth < MAX_DEPTH;
  if (!hydro_split && !gravity_split) return 0;

  size_t first[9], gfirst[9] = {0};
  if (sort_into_octants(c, first, gfirst)) return -1;
  c->split = 1;
  c->hydro.split = hydro_split;
  for (int k = 0; k < 8; k++) {
    struct cell *child = new_cell(s);
    if (!child) return -1;
    for (int d = 0; d < 3; d++) {
      child->width[d] = 0.5 * c->width[d];
      child->loc[d] = c->loc[d] + ((k & (4 >> d)) ? child->width[d] : 0);
    }
    /* a run without gas (or gravity) has NULL arrays: no offsets there */
    child->hydro.parts = c->hydro.parts ? c->hydro.parts + first[k] : NULL;
    child->hydro.xparts = c->hydro.xparts ? c->hydro.xparts + first[k] : NULL;
    child->hydro.count = (int)(first[k + 1] - first[k]);
    child->grav.parts = c->grav.parts ? c->grav.parts + gfirst[k] : NULL;
    child->grav.count = (int)(gfirst[k + 1] - gfirst[k]);
    child->depth = c->depth + 1;
    child->top = c->top;
    if (child->depth > s->max_depth) s->max_depth = child->depth;
    c->progeny[k] = child;
    if (cell_split(s, child)) return -1;
  }
  return 0;
}

/* The gas of parts/xparts (n) ordered by top cell, first[] each cell's
 * start. */
static int sort_by_top(const struct space *s, struct part *parts,
                       struct xpart *xparts, size_t n, size_t *first) {
  int *key = malloc((n + 1) * sizeof *key);
  if (!key) return -1;
  for (size_t p = 0; p < n; p++) key[p] = space_top_index(s, parts[p].x);
  int rc = counting_sort(parts, sizeof *parts, n, key, s->nr_top, first) ||
           counting_sort(xparts, sizeof *xparts, n, key, s->nr_top, first);
  free(key);
  return rc;
}

/* The top cells over this rank's particles and, for the foreign cells,
 * the proxies' copies (domain/domain.h); owner NULL: one rank. */
/* The gparts (n) ordered by top cell, first[] each cell's start. */
static int sort_gparts_by_top(const struct space *s, struct gpart *gparts, size_t n,
                              size_t *first) {
  int *key = malloc((n + 1) * sizeof *key);
  if (!key) return -1;
  for (size_t g = 0; g < n; g++) key[g] = space_top_index(s, gparts[g].x);
  int rc = counting_sort(gparts, sizeof *gparts, n, key, s->nr_top, first);
  free(key);
  return rc;
}

static int build_top_cells(struct space *s, const int *owner, int rank) {
  s->nr_top = s->cdim[0] * s->cdim[1] * s->cdim[2];
  s->top = calloc(s->nr_top, sizeof *s->top);
  size_t *first = malloc((s->nr_top + 1) * sizeof *first);
  size_t *ffirst = malloc((s->nr_top + 1) * sizeof *ffirst);
  size_t *gfirst = malloc((s->nr_top + 1) * sizeof *gfirst);
  size_t *fgfirst = malloc((s->nr_top + 1) * sizeof *fgfirst);
  int rc = -1;
  if (!s->top || !first || !ffirst || !gfirst || !fgfirst) goto out;
  double w[3];
  for (int d = 0; d < 3; d++) w[d] = s->dim[d] / s->cdim[d];
  if (sort_by_top(s, s->parts, s->xparts, s->nr_parts, first) ||
      sort_by_top(s, s->foreign_parts, s->foreign_xparts, s->nr_foreign, ffirst) ||
      sort_gparts_by_top(s, s->gparts, s->nr_gparts, gfirst) ||
      sort_gparts_by_top(s, s->foreign_gparts, s->nr_foreign_gparts, fgfirst))
    goto out;
  for (int i = 0; i < s->cdim[0]; i++)
    for (int j = 0; j < s->cdim[1]; j++)
      for (int k = 0; k < s->cdim[2]; k++) {
        int id = (i * s->cdim[1] + j) * s->cdim[2] + k;
        struct cell *c = &s->top[id];
        int ijk[3] = {i, j, k};
        for (int d = 0; d < 3; d++) {
          c->width[d] = w[d];
          c->loc[d] = s->origin[d] + ijk[d] * w[d];
        }
        c->owner = owner ? owner[id] : 0;
        c->local = c->owner == rank;
        struct part *parts = c->local ? s->parts : s->foreign_parts;
        struct xpart *xparts = c->local ? s->xparts : s->foreign_xparts;
        const size_t *f = c->local ? first : ffirst;
        c->hydro.parts = parts ? parts + f[id] : NULL;
        c->hydro.xparts = xparts ? xparts + f[id] : NULL;
        c->hydro.count = (int)(f[id + 1] - f[id]);
        struct gpart *gparts = c->local ? s->gparts : s->foreign_gparts;
        const size_t *g = c->local ? gfirst : fgfirst;
        c->grav.parts = gparts ? gparts + g[id] : NULL;
        c->grav.count = (int)(g[id + 1] - g[id]);
        c->top = c;
      }
  rc = 0;
out:
  free(first);
  free(ffirst);
  free(gfirst);
  free(fgfirst);
  return rc;
}

int space_rebuild(struct space *s, struct domain *d, struct sph_error *e) {
  space_free_cells(s);
  if (wrap_or_bound(s, d)) return sph_fail(e, "MPI: cannot reduce the particles' extent");
  if (choose_top_grid(s, d, e)) return -1;
  s->nr_top = s->cdim[0] * s->cdim[1] * s->cdim[2]; /* no cells yet */
  if (domain_distribute(d, s, e)) {
    s->nr_top = 0;
    return -1;
  }
  s->max_depth = 0;
  if (build_top_cells(s, d->nr_ranks > 1 ? d->owner : NULL, d->rank))
    return sph_fail(e, "out of memory building cells");
  s->nr_cells = s->nr_top;
  for (int i = 0; i < s->nr_top; i++)
    if (cell_split(s, &s->top[i]))
      return sph_fail(e, "out of memory splitting cells");
  repair_links(s);
  for (size_t p = 0; p < s->nr_parts; p++) {
    memset(s->xparts[p].x_diff_rebuild, 0, sizeof s->xparts[p].x_diff_rebuild);
    memset(s->xparts[p].x_diff_sort, 0, sizeof s->xparts[p].x_diff_sort);
  }
  for (size_t g = 0; g < s->nr_gparts; g++)
    memset(s->gparts[g].x_diff_rebuild, 0, sizeof s->gparts[g].x_diff_rebuild);
  if (domain_note_cells(d, s)) return sph_fail(e, "out of memory noting the cells");
  return 0;
}

integertime_t cell_update_ti_end_min(struct cell *c) {
  integertime_t hydro = INT64_MAX, grav = INT64_MAX;
  if (c->split) {
    for (int k = 0; k < 8; k++) {
      struct cell *child = c->progeny[k];
      cell_update_ti_end_min(child);
      hydro = child->hydro.ti_end_min < hydro ? child->hydro.ti_end_min : hydro;
      grav = child->grav.ti_end_min < grav ? child->grav.ti_end_min : grav;
    }
  } else {
    for (int i = 0; i < c->hydro.count; i++)
      hydro = c->hydro.parts[i].ti_end < hydro ? c->hydro.parts[i].ti_end : hydro;
    for (int i = 0; i < c->grav.count; i++)
      grav = c->grav.parts[i].ti_end < grav ? c->grav.parts[i].ti_end : grav;
  }
  c->hydro.ti_end_min = hydro;
  c->grav.ti_end_min = grav;
  c->ti_end_min = hydro < grav ? hydro : grav;
  return c->ti_end_min;
}

void cell_update_hydro_ti_end_min(struct cell *c) {
  integertime_t hydro = INT64_MAX;
  if (c->split) {
    for (int k = 0; k < 8; k++) {
      cell_update_hydro_ti_end_min(c->progeny[k]);
      if (c->progeny[k]->hydro.ti_end_min < hydro) hydro = c->progeny[k]->hydro.ti_end_min;
    }
  } else {
    for (int i = 0; i < c->hydro.count; i++)
      if (c->hydro.parts[i].ti_end < hydro) hydro = c->hydro.parts[i].ti_end;
  }
  c->hydro.ti_end_min = hydro;
}

float cell_update_h_max(struct cell *c) {
  if (c->split) {
    c->hydro.h_max = 0;
    for (int k = 0; k < 8; k++)
      c->hydro.h_max = fmaxf(c->hydro.h_max, cell_update_h_max(c->progeny[k]));
  } else {
    c->hydro.h_max = max_h(c->hydro.parts, c->hydro.count);
  }
  return c->hydro.h_max;
}

double cell_smallest_width(const struct cell *c, int hydro_levels) {
  double w = fmin(c->width[0], fmin(c->width[1], c->width[2]));
  if (hydro_levels ? c->hydro.split : c->split)
    for (int k = 0; k < 8; k++)
      w = fmin(w, cell_smallest_width(c->progeny[k], hydro_levels));
  return w;
}

static int leaf_violates(const struct cell *c, float gamma, float dx_max) {
  if (!c->hydro.task_leaf) {
    if (c->hydro.split)
      for (int k = 0; k < 8; k++)
        if (leaf_violates(c->progeny[k], gamma, dx_max)) return 1;
    return 0;
  }
  double w = fmin(c->width[0], fmin(c->width[1], c->width[2]));
  return gamma * c->hydro.h_max + 2 * dx_max > w;
}

int space_needs_rebuild(const struct space *s, float dx_max) {
  for (int i = 0; i < s->nr_top; i++) {
    const struct cell *T = &s->top[i];
    if (!T->local) continue;
    if (leaf_violates(T, s->kernel_gamma, dx_max)) return 1;
    if (T->grav.count &&
        T->dx_max > SPACE_GRAVITY_REBUILD_DRIFT * cell_smallest_width(T, 0))
      return 1;
  }
  return 0;
}
