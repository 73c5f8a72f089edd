/* space.c - building the top-level grid and the octrees below it.
 *
 * A rebuild (1) wraps positions into the periodic box, or takes the
 * particles' extent as an open box, (2) chooses the top grid so a cell is at
 * least SPACE_REBUILD_MARGIN times the largest kernel support, capped at
 * Scheduler:max_top_level_cells per side, (3) orders the particles by top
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
  free(c->sort);
  c->sort = NULL;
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

static void wrap_or_bound(struct space *s) {
  if (s->periodic) {
    for (size_t p = 0; p < s->nr_parts; p++)
      for (int d = 0; d < 3; d++) {
        double *x = &s->parts[p].x[d];
        double rel = *x - s->origin[d];
        if (rel < 0 || rel >= s->dim[d]) {
          rel -= floor(rel / s->dim[d]) * s->dim[d];
          if (rel >= s->dim[d]) rel = 0; /* -tiny wraps to dim: round */
          *x = s->origin[d] + rel;
        }
      }
    return;
  }
  double lo[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, hi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
  for (size_t p = 0; p < s->nr_parts; p++)
    for (int d = 0; d < 3; d++) {
      lo[d] = fmin(lo[d], s->parts[p].x[d]);
      hi[d] = fmax(hi[d], s->parts[p].x[d]);
    }
  for (int d = 0; d < 3; d++) {
    double extent = fmax(hi[d] - lo[d], 1e-10 * (fabs(lo[d]) + 1));
    s->origin[d] = lo[d] - 1e-6 * extent;
    s->dim[d] = extent * (1 + 2e-6);
  }
}

static float max_h(const struct part *p, size_t n) {
  float h = 0;
  for (size_t i = 0; i < n; i++) h = fmaxf(h, p[i].h);
  return h;
}

static int choose_top_grid(struct space *s, struct sph_error *e) {
  double support = SPACE_REBUILD_MARGIN * s->kernel_gamma * max_h(s->parts, s->nr_parts);
  for (int d = 0; d < 3; d++) {
    double n = support > 0 ? floor(s->dim[d] / support) : s->max_top_cells;
    n = fmin(n, s->max_top_cells);
    s->cdim[d] = n < 1 ? 1 : (int)n;
    if (s->periodic && s->cdim[d] < SPACE_MIN_PERIODIC_CELLS)
      return sph_fail(e,
                      "largest kernel support %g is too large for the "
                      "periodic box: axis %d of length %g needs at least %d "
                      "cells of %g (reduce SPH:h_max or use more particles)",
                      support / SPACE_REBUILD_MARGIN, d, s->dim[d],
                      SPACE_MIN_PERIODIC_CELLS, support);
  }
  return 0;
}

/* Reorders parts/xparts [0, n) by key (0 .. nr_keys-1), returning the start
 * of each key's run in first[0 .. nr_keys] (first[nr_keys] = n). */
static int counting_sort(struct part *parts, struct xpart *xparts, size_t n,
                         const int *key, int nr_keys, size_t *first) {
  struct part *p_tmp = malloc(n * sizeof *p_tmp);
  struct xpart *xp_tmp = malloc(n * sizeof *xp_tmp);
  if (!p_tmp || !xp_tmp) {
    free(p_tmp);
    free(xp_tmp);
    return -1;
  }
  memset(first, 0, (nr_keys + 1) * sizeof *first);
  for (size_t i = 0; i < n; i++) first[key[i] + 1]++;
  for (int k = 0; k < nr_keys; k++) first[k + 1] += first[k];
  size_t *next = malloc(nr_keys * sizeof *next);
  if (!next) {
    free(p_tmp);
    free(xp_tmp);
    return -1;
  }
  memcpy(next, first, nr_keys * sizeof *next);
  for (size_t i = 0; i < n; i++) {
    size_t to = next[key[i]]++;
    p_tmp[to] = parts[i];
    xp_tmp[to] = xparts[i];
  }
  memcpy(parts, p_tmp, n * sizeof *parts);
  memcpy(xparts, xp_tmp, n * sizeof *xparts);
  free(next);
  free(p_tmp);
  free(xp_tmp);
  return 0;
}

static int grid_index(const struct space *s, const double *x, const double *w) {
  int idx[3];
  for (int d = 0; d < 3; d++) {
    idx[d] = (int)((x[d] - s->origin[d]) / w[d]);
    if (idx[d] >= s->cdim[d]) idx[d] = s->cdim[d] - 1;
    if (idx[d] < 0) idx[d] = 0;
  }
  return (idx[0] * s->cdim[1] + idx[1]) * s->cdim[2] + idx[2];
}

static int cell_split(struct space *s, struct cell *c) {
  c->h_max = max_h(c->parts, c->count);
  double child_w_min = 0.5 * fmin(c->width[0], fmin(c->width[1], c->width[2]));
  int can_split = c->count > s->split_size && c->depth < MAX_DEPTH &&
                  child_w_min >= SPACE_REBUILD_MARGIN * s->kernel_gamma * c->h_max;
  if (!can_split) return 0;

  int *key = malloc(c->count * sizeof *key);
  size_t first[9];
  if (!key) return -1;
  for (int i = 0; i < c->count; i++) {
    const double *x = c->parts[i].x;
    key[i] = 0;
    for (int d = 0; d < 3; d++)
      if (x[d] >= c->loc[d] + 0.5 * c->width[d]) key[i] |= 4 >> d;
  }
  int rc = counting_sort(c->parts, c->xparts, c->count, key, 8, first);
  free(key);
  if (rc) return -1;

  c->split = 1;
  for (int k = 0; k < 8; k++) {
    struct cell *child = new_cell(s);
    if (!child) return -1;
    for (int d = 0; d < 3; d++) {
      child->width[d] = 0.5 * c->width[d];
      child->loc[d] = c->loc[d] + ((k & (4 >> d)) ? child->width[d] : 0);
    }
    child->parts = c->parts + first[k];
    child->xparts = c->xparts + first[k];
    child->count = (int)(first[k + 1] - first[k]);
    child->depth = c->depth + 1;
    child->top = c->top;
    if (child->depth > s->max_depth) s->max_depth = child->depth;
    c->progeny[k] = child;
    if (cell_split(s, child)) return -1;
  }
  return 0;
}

static int build_top_cells(struct space *s) {
  s->nr_top = s->cdim[0] * s->cdim[1] * s->cdim[2];
  s->top = calloc(s->nr_top, sizeof *s->top);
  int *key = malloc((s->nr_parts ? s->nr_parts : 1) * sizeof *key);
  size_t *first = malloc((s->nr_top + 1) * sizeof *first);
  int rc = -1;
  if (!s->top || !key || !first) goto out;
  double w[3];
  for (int d = 0; d < 3; d++) w[d] = s->dim[d] / s->cdim[d];
  for (size_t p = 0; p < s->nr_parts; p++) key[p] = grid_index(s, s->parts[p].x, w);
  if (counting_sort(s->parts, s->xparts, s->nr_parts, key, s->nr_top, first)) goto out;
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
        c->parts = s->parts + first[id];
        c->xparts = s->xparts + first[id];
        c->count = (int)(first[id + 1] - first[id]);
        c->top = c;
      }
  rc = 0;
out:
  free(key);
  free(first);
  return rc;
}

int space_rebuild(struct space *s, struct sph_error *e) {
  space_free_cells(s);
  wrap_or_bound(s);
  if (choose_top_grid(s, e)) return -1;
  s->max_depth = 0;
  if (build_top_cells(s)) return sph_fail(e, "out of memory building cells");
  s->nr_cells = s->nr_top;
  for (int i = 0; i < s->nr_top; i++)
    if (cell_split(s, &s->top[i]))
      return sph_fail(e, "out of memory splitting cells");
  for (size_t p = 0; p < s->nr_parts; p++) {
    memset(s->xparts[p].x_diff_rebuild, 0, sizeof s->xparts[p].x_diff_rebuild);
    memset(s->xparts[p].x_diff_sort, 0, sizeof s->xparts[p].x_diff_sort);
  }
  return 0;
}

integertime_t cell_update_ti_end_min(struct cell *c) {
  integertime_t m = INT64_MAX;
  if (c->split) {
    for (int k = 0; k < 8; k++) {
      integertime_t mk = cell_update_ti_end_min(c->progeny[k]);
      m = mk < m ? mk : m;
    }
  } else {
    for (int i = 0; i < c->count; i++)
      m = c->parts[i].ti_end < m ? c->parts[i].ti_end : m;
  }
  c->ti_end_min = m;
  return m;
}

float cell_update_h_max(struct cell *c) {
  if (c->split) {
    c->h_max = 0;
    for (int k = 0; k < 8; k++)
      c->h_max = fmaxf(c->h_max, cell_update_h_max(c->progeny[k]));
  } else {
    c->h_max = max_h(c->parts, c->count);
  }
  return c->h_max;
}

static int leaf_violates(const struct cell *c, float gamma, float dx_max) {
  if (!c->task_leaf) {
    if (c->split)
      for (int k = 0; k < 8; k++)
        if (leaf_violates(c->progeny[k], gamma, dx_max)) return 1;
    return 0;
  }
  double w = fmin(c->width[0], fmin(c->width[1], c->width[2]));
  return gamma * c->h_max + 2 * dx_max > w;
}

int space_needs_rebuild(const struct space *s) {
  float dx_max = 0;
  for (int i = 0; i < s->nr_top; i++) dx_max = fmaxf(dx_max, s->top[i].dx_max);
  for (int i = 0; i < s->nr_top; i++)
    if (leaf_violates(&s->top[i], s->kernel_gamma, dx_max)) return 1;
  return 0;
}
