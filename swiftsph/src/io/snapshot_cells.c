/* snapshot_cells.c - the particles' cell order and the Cells group, which
 * swiftsimio.mask and pynbody's take_region read to load only the cells
 * that overlap a region.
 *
 * At write time each particle's cell is computed from its Coordinates (the
 * caller's arrays stay as they are): a counting sort gives the rows of
 * each cell, in the caller's order within the cell.  swiftsph's own cells
 * hold particles by where they were at the last rebuild, and particles
 * drift out of them between rebuilds; a snapshot sorted by the positions
 * it stores keeps every particle inside its cell (only a particle outside
 * the whole grid, in an open box, counts in the nearest cell, and its
 * cell's MinPositions/MaxPositions cover it). */
#include "io/snapshot_internal.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int snapshot_check_cells(struct h5_status *s, const struct snapshot_cells *grid) {
  long long cells = 1;
  for (int d = 0; d < 3; d++) {
    if (grid->cdim[d] < 1)
      return h5u_fail(s, "the cell grid has %d cells along axis %d", grid->cdim[d], d);
    if (!isfinite(grid->width[d]) || grid->width[d] <= 0.0)
      return h5u_fail(s, "the cell width along axis %d is %g", d, grid->width[d]);
    if (!isfinite(grid->origin[d]))
      return h5u_fail(s, "the cell grid's origin[%d] is %g", d, grid->origin[d]);
    cells *= grid->cdim[d];
    if (cells > INT_MAX)
      return h5u_fail(s, "the cell grid has more than %d cells", INT_MAX);
  }
  return 0;
}

static int cell_count(const struct snapshot_cells *grid) {
  return grid->cdim[0] * grid->cdim[1] * grid->cdim[2];
}

/* Particle i's stored position (Coordinates are float or double). */
static void position(const struct io_field *coordinates, long long i, double x[3]) {
  const char *p = (const char *)coordinates->data + (size_t)i * coordinates->stride;
  if (coordinates->type == IO_DOUBLE) {
    memcpy(x, p, 3 * sizeof *x);
    return;
  }
  float xf[3];
  memcpy(xf, p, sizeof xf);
  for (int d = 0; d < 3; d++)
    x[d] = xf[d];
}

/* The cell x falls in, the nearest one when x is outside the grid (or not a
 * number: the writer does not judge the caller's values). */
static int cell_of(const struct snapshot_cells *grid, const double x[3]) {
  int index[3];
  for (int d = 0; d < 3; d++) {
    const double f = floor((x[d] - grid->origin[d]) / grid->width[d]);
    index[d] = !(f >= 0.0) ? 0 : f >= grid->cdim[d] ? grid->cdim[d] - 1 : (int)f;
  }
  return (index[0] * grid->cdim[1] + index[1]) * grid->cdim[2] + index[2];
}

/* The lower corner of cell c. */
static void cell_corner(const struct snapshot_cells *grid, int c, double corner[3]) {
  const int index[3] = {c / (grid->cdim[1] * grid->cdim[2]),
                        c / grid->cdim[2] % grid->cdim[1], c % grid->cdim[2]};
  for (int d = 0; d < 3; d++)
    corner[d] = grid->origin[d] + index[d] * grid->width[d];
}

static int allocate_index(struct cell_index *ci, int nr_cells, long long rows) {
  ci->nr_cells = nr_cells;
  ci->order = malloc((size_t)(rows > 0 ? rows : 1) * sizeof *ci->order);
  ci->counts = calloc((size_t)nr_cells, sizeof *ci->counts);
  ci->offsets = calloc((size_t)nr_cells, sizeof *ci->offsets);
  ci->min = malloc((size_t)nr_cells * sizeof *ci->min);
  ci->max = malloc((size_t)nr_cells * sizeof *ci->max);
  return ci->order && ci->counts && ci->offsets && ci->min && ci->max ? 0 : -1;
}

/* Each cell's count and the bounds of its particles. */
static void count_and_bound(const struct snapshot_cells *grid, const struct io_field *x,
                            long long rows, struct cell_index *ci) {
  for (int c = 0; c < ci->nr_cells; c++) {
    for (int d = 0; d < 3; d++) {
      ci->min[c][d] = HUGE_VAL;
      ci->max[c][d] = -HUGE_VAL;
    }
  }
  for (long long i = 0; i < rows; i++) {
    double p[3];
    position(x, i, p);
    const int c = cell_of(grid, p);
    ci->counts[c]++;
    for (int d = 0; d < 3; d++) {
      ci->min[c][d] = fmin(ci->min[c][d], p[d]);
      ci->max[c][d] = fmax(ci->max[c][d], p[d]);
    }
  }
}

/* An empty cell's bounds are its own, so that readers that take the wider
 * of a cell and its particles' bounds see just the cell. */
static void bound_empty_cells(const struct snapshot_cells *grid, struct cell_index *ci) {
  for (int c = 0; c < ci->nr_cells; c++) {
    if (ci->counts[c] > 0) continue;
    cell_corner(grid, c, ci->min[c]);
    for (int d = 0; d < 3; d++)
      ci->max[c][d] = ci->min[c][d] + grid->width[d];
  }
}

/* The counting sort's second pass: offsets, then each particle's row. */
static int place_rows(const struct snapshot_cells *grid, const struct io_field *x,
                      long long rows, struct cell_index *ci) {
  long long *next = malloc((size_t)ci->nr_cells * sizeof *next);
  if (!next) return -1;
  long long offset = 0;
  for (int c = 0; c < ci->nr_cells; c++) {
    ci->offsets[c] = next[c] = offset;
    offset += ci->counts[c];
  }
  for (long long i = 0; i < rows; i++) {
    double p[3];
    position(x, i, p);
    ci->order[next[cell_of(grid, p)]++] = i;
  }
  free(next);
  return 0;
}

int cell_index_build(struct h5_status *s, const struct snapshot_cells *grid,
                     const struct io_particle_group *g, struct cell_index *ci) {
  const struct io_field *x = snapshot_coordinates(g);
  char name[16];
  if (allocate_index(ci, cell_count(grid), g->count) < 0)
    return h5u_fail(s, "out of memory for the cell order of %lld %s particles", g->count,
                    snapshot_group_name(g->type, name, sizeof name));
  count_and_bound(grid, x, g->count, ci);
  bound_empty_cells(grid, ci);
  if (place_rows(grid, x, g->count, ci) < 0)
    return h5u_fail(s, "out of memory sorting %s by cell",
                    snapshot_group_name(g->type, name, sizeof name));
  return 0;
}

void cell_index_free_order(struct cell_index *ci) {
  free(ci->order);
  ci->order = NULL;
}

void cell_index_free(struct cell_index *ci) {
  cell_index_free_order(ci);
  free(ci->counts);
  free(ci->offsets);
  free(ci->min);
  free(ci->max);
  *ci = (struct cell_index){0};
}

/* ---- The Cells group ------------------------------------------------------- */

static void write_grid(struct h5_status *s, hid_t cells,
                       const struct snapshot_cells *grid) {
  const int nr_cells = cell_count(grid);
  double (*centres)[3] = malloc((size_t)nr_cells * sizeof *centres);
  if (!centres) {
    h5u_fail(s, "out of memory for %d cell centres", nr_cells);
    return;
  }
  for (int c = 0; c < nr_cells; c++) {
    cell_corner(grid, c, centres[c]);
    for (int d = 0; d < 3; d++)
      centres[c][d] += 0.5 * grid->width[d];
  }
  h5u_write_dataset(s, cells, "Centres", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, centres,
                    nr_cells, 3);
  free(centres);
  hid_t meta = h5u_create_group(s, cells, "Meta-data");
  if (meta < 0) return;
  h5u_write_numbers(s, meta, "dimension", H5T_STD_I32LE, H5T_NATIVE_INT, grid->cdim, 3);
  h5u_write_numbers(s, meta, "size", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, grid->width, 3);
  h5u_write_int(s, meta, "nr_cells", nr_cells);
  H5Gclose(meta);
}

/* The subgroups of Cells that hold one dataset per particle type. */
enum { COUNTS, OFFSETS, FILES, MIN_POSITIONS, MAX_POSITIONS, PER_TYPE_GROUPS };
static const char *const per_type_names[PER_TYPE_GROUPS] = {
    "Counts", "OffsetsInFile", "Files", "MinPositions", "MaxPositions"};

/* One type's datasets of the subgroups: a single-file snapshot's cells all
 * lie in file 0. */
static void write_type(struct h5_status *s, const hid_t sub[PER_TYPE_GROUPS], int type,
                       const struct cell_index *ci) {
  char name[16];
  snapshot_group_name(type, name, sizeof name);
  int *files = calloc((size_t)ci->nr_cells, sizeof *files);
  if (!files) {
    h5u_fail(s, "out of memory for the cells' files");
    return;
  }
  h5u_write_dataset(s, sub[COUNTS], name, H5T_STD_I64LE, H5T_NATIVE_LLONG, ci->counts,
                    ci->nr_cells, 1);
  h5u_write_dataset(s, sub[OFFSETS], name, H5T_STD_I64LE, H5T_NATIVE_LLONG, ci->offsets,
                    ci->nr_cells, 1);
  h5u_write_dataset(s, sub[FILES], name, H5T_STD_I32LE, H5T_NATIVE_INT, files,
                    ci->nr_cells, 1);
  h5u_write_dataset(s, sub[MIN_POSITIONS], name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ci->min,
                    ci->nr_cells, 3);
  h5u_write_dataset(s, sub[MAX_POSITIONS], name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ci->max,
                    ci->nr_cells, 3);
  free(files);
}

void snapshot_write_cells(struct h5_status *s, hid_t file,
                          const struct snapshot_cells *grid,
                          const struct io_particle_group *groups,
                          const struct cell_index *indices, int group_count) {
  hid_t cells = h5u_create_group(s, file, "Cells");
  if (cells < 0) return;
  write_grid(s, cells, grid);
  hid_t sub[PER_TYPE_GROUPS];
  for (int k = 0; k < PER_TYPE_GROUPS; k++)
    sub[k] = h5u_create_group(s, cells, per_type_names[k]);
  for (int i = 0; i < group_count && !s->failed; i++)
    write_type(s, sub, groups[i].type, &indices[i]);
  for (int k = 0; k < PER_TYPE_GROUPS; k++) {
    if (sub[k] >= 0) H5Gclose(sub[k]);
  }
  H5Gclose(cells);
}
