/* test_snapshot_cells.c - tests of the snapshot writer's cell order and
 * Cells group (io/snapshot.h, snapshot_cells.c), which swiftsimio.mask and
 * pynbody's take_region read.
 *
 * The particles are placed by construction: each in a cell drawn at random
 * (some cells left empty), at a random point inside it, a few outside the
 * grid on either side (as in an open box after drifting), on a grid that is
 * neither cubic nor at the origin.  The file is read back with the plain
 * HDF5 API and checked against what the construction says: rows grouped by
 * cell in the grid's order and in the caller's order within a cell, every
 * dataset permuted alike, each cell's count, offset, file and particle
 * bounds (the cell's own bounds when empty, widened by a particle outside),
 * the centres and the grid's Meta-data; and without a grid, no Cells group
 * and the caller's order. */
#define _POSIX_C_SOURCE 200809L

#include "io/snapshot.h"
#include "io_test_support.h"

#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct snapshot_cells GRID = {{3, 2, 4}, {-1.0, 0.5, 2.0}, {0.5, 1.0, 0.25}};
enum { CELLS = 3 * 2 * 4 };
static const struct unit_system UNITS = {1, 1, 1, 1, 1};

enum { GAS = 200, DM = 50 };

struct gas_particle {
  double x[3];
  float mass;
  long long id;
  int cell; /* where the construction put it */
};

struct dm_particle {
  float x[3]; /* float Coordinates */
  long long id;
  int cell;
};

/* A small LCG: the same particles on every run. */
static double uniform(unsigned long long *state) {
  *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*state >> 11) / 9007199254740992.0;
}

/* A cell at random, never one of those with c % 5 == 3 (left empty). */
static int random_cell(unsigned long long *state) {
  int c;
  do {
    c = (int)(uniform(state) * CELLS) % CELLS;
  } while (c % 5 == 3);
  return c;
}

static void cell_index(int c, int index[3]) {
  index[0] = c / (GRID.cdim[1] * GRID.cdim[2]);
  index[1] = c / GRID.cdim[2] % GRID.cdim[1];
  index[2] = c % GRID.cdim[2];
}

/* A point well inside cell c. */
static void point_in(int c, unsigned long long *state, double x[3]) {
  int index[3];
  cell_index(c, index);
  for (int d = 0; d < 3; d++)
    x[d] = GRID.origin[d] + (index[d] + 0.1 + 0.8 * uniform(state)) * GRID.width[d];
}

/* Gas particle 0 lies below the grid on every axis (cell 0), particle 1
 * beyond it on every axis (the last cell); the others inside. */
static void make_gas(struct gas_particle *p) {
  unsigned long long state = 12345;
  for (int i = 0; i < GAS; i++) {
    p[i].cell = random_cell(&state);
    point_in(p[i].cell, &state, p[i].x);
    p[i].mass = 1.0f + (float)i;
    p[i].id = 7 * i + 3;
  }
  for (int d = 0; d < 3; d++) {
    p[0].x[d] = GRID.origin[d] - 0.5 * GRID.width[d];
    p[1].x[d] = GRID.origin[d] + (GRID.cdim[d] + 2) * GRID.width[d];
  }
  p[0].cell = 0;
  p[1].cell = CELLS - 1;
}

static void make_dm(struct dm_particle *p) {
  unsigned long long state = 999;
  for (int i = 0; i < DM; i++) {
    double x[3];
    p[i].cell = random_cell(&state);
    point_in(p[i].cell, &state, x);
    for (int d = 0; d < 3; d++)
      p[i].x[d] = (float)x[d];
    p[i].id = 100000 + i;
  }
}

static int write_both(const char *path, const struct gas_particle *gas,
                      const struct dm_particle *dm, const struct snapshot_cells *grid) {
  const struct io_field gas_fields[3] = {
      {"Coordinates", "", IO_DOUBLE, 3, gas->x, sizeof *gas, {0, 1, 0, 0, 0}, 1},
      {"Masses", "", IO_FLOAT, 1, &gas->mass, sizeof *gas, {1, 0, 0, 0, 0}, 0},
      {"ParticleIDs", "", IO_INT64, 1, &gas->id, sizeof *gas, {0}, 0}};
  const struct io_field dm_fields[2] = {
      {"Coordinates", "", IO_FLOAT, 3, dm->x, sizeof *dm, {0, 1, 0, 0, 0}, 1},
      {"ParticleIDs", "", IO_INT64, 1, &dm->id, sizeof *dm, {0}, 0}};
  const struct io_particle_group groups[2] = {{0, GAS, gas_fields, 3},
                                              {1, DM, dm_fields, 2}};
  struct snapshot_header h = {.box = {1.5, 2.0, 1.0}, .units = &UNITS, .cells = grid};
  struct sph_error e = {""};
  const int rc = snapshot_write(path, &h, groups, 2, &e);
  if (rc) fprintf(stderr, "unexpected error: %s\n", e.msg);
  return rc;
}

/* ---- What the file must hold ------------------------------------------------ */

/* Rows of n particles of the given cells: by cell, then by index. */
static void expected_order(const int *cells, int n, int *order, long long counts[CELLS]) {
  memset(counts, 0, CELLS * sizeof *counts);
  int r = 0;
  for (int c = 0; c < CELLS; c++) {
    for (int i = 0; i < n; i++) {
      if (cells[i] == c) order[r++] = i;
    }
    for (int i = 0; i < n; i++)
      counts[c] += cells[i] == c;
  }
}

/* Counts, OffsetsInFile and Files of one type. */
static void check_counts(hid_t file, const char *type, const long long want[CELLS]) {
  char path[64];
  long long counts[CELLS], offsets[CELLS];
  int files[CELLS];
  snprintf(path, sizeof path, "Cells/Counts/%s", type);
  CHECK(io_read_dataset(file, path, H5T_NATIVE_LLONG, counts, CELLS, 1) == 0);
  snprintf(path, sizeof path, "Cells/OffsetsInFile/%s", type);
  CHECK(io_read_dataset(file, path, H5T_NATIVE_LLONG, offsets, CELLS, 1) == 0);
  snprintf(path, sizeof path, "Cells/Files/%s", type);
  CHECK(io_read_dataset(file, path, H5T_NATIVE_INT, files, CELLS, 1) == 0);
  long long offset = 0;
  for (int c = 0; c < CELLS; c++) {
    CHECK(counts[c] == want[c] && offsets[c] == offset && files[c] == 0);
    offset += want[c];
  }
}

/* MinPositions/MaxPositions of one type against the positions x (3 per
 * particle) of the cells given. */
static void check_bounds(hid_t file, const char *type, const double *x, const int *cells,
                         int n) {
  double min[CELLS][3], max[CELLS][3], centres[CELLS][3];
  char path[64];
  snprintf(path, sizeof path, "Cells/MinPositions/%s", type);
  CHECK(io_read_dataset(file, path, H5T_NATIVE_DOUBLE, min, CELLS, 3) == 0);
  snprintf(path, sizeof path, "Cells/MaxPositions/%s", type);
  CHECK(io_read_dataset(file, path, H5T_NATIVE_DOUBLE, max, CELLS, 3) == 0);
  CHECK(io_read_dataset(file, "Cells/Centres", H5T_NATIVE_DOUBLE, centres, CELLS, 3) == 0);
  for (int c = 0; c < CELLS; c++) {
    for (int d = 0; d < 3; d++) {
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      for (int i = 0; i < n; i++) {
        if (cells[i] != c) continue;
        lo = fmin(lo, x[3 * i + d]);
        hi = fmax(hi, x[3 * i + d]);
      }
      if (lo > hi) { /* empty: the cell itself */
        lo = centres[c][d] - 0.5 * GRID.width[d];
        hi = centres[c][d] + 0.5 * GRID.width[d];
      }
      CHECK_CLOSE(min[c][d], lo, 1e-15);
      CHECK_CLOSE(max[c][d], hi, 1e-15);
    }
  }
}

static void check_grid(hid_t file) {
  int dimension[3] = {0}, nr_cells = 0;
  double size[3] = {0}, centres[CELLS][3];
  CHECK(io_read_numbers(file, "Cells/Meta-data", "dimension", H5T_NATIVE_INT, dimension,
                        3) == 0);
  CHECK(io_read_numbers(file, "Cells/Meta-data", "size", H5T_NATIVE_DOUBLE, size, 3) == 0);
  CHECK(io_read_numbers(file, "Cells/Meta-data", "nr_cells", H5T_NATIVE_INT, &nr_cells,
                        1) == 0);
  CHECK(nr_cells == CELLS);
  CHECK(io_read_dataset(file, "Cells/Centres", H5T_NATIVE_DOUBLE, centres, CELLS, 3) == 0);
  for (int d = 0; d < 3; d++)
    CHECK(dimension[d] == GRID.cdim[d] && size[d] == GRID.width[d]);
  for (int c = 0; c < CELLS; c++) {
    int index[3];
    cell_index(c, index);
    for (int d = 0; d < 3; d++)
      CHECK_CLOSE(centres[c][d], GRID.origin[d] + (index[d] + 0.5) * GRID.width[d], 1e-15);
  }
}

static void check_gas(hid_t file, const struct gas_particle *p) {
  int cells[GAS], order[GAS];
  long long counts[CELLS], ids[GAS];
  double x[GAS][3], positions[GAS * 3];
  float masses[GAS];
  for (int i = 0; i < GAS; i++) {
    cells[i] = p[i].cell;
    memcpy(&positions[3 * i], p[i].x, sizeof p[i].x);
  }
  expected_order(cells, GAS, order, counts);
  CHECK(io_read_dataset(file, "PartType0/ParticleIDs", H5T_NATIVE_LLONG, ids, GAS, 1) == 0);
  CHECK(io_read_dataset(file, "PartType0/Coordinates", H5T_NATIVE_DOUBLE, x, GAS, 3) == 0);
  CHECK(io_read_dataset(file, "PartType0/Masses", H5T_NATIVE_FLOAT, masses, GAS, 1) == 0);
  int wrong = 0;
  for (int r = 0; r < GAS; r++) {
    const struct gas_particle *want = &p[order[r]];
    wrong += ids[r] != want->id || masses[r] != want->mass ||
             memcmp(x[r], want->x, sizeof want->x) != 0;
  }
  if (wrong) fprintf(stderr, "%d gas rows are not in cell order\n", wrong);
  CHECK(wrong == 0);
  check_counts(file, "PartType0", counts);
  check_bounds(file, "PartType0", positions, cells, GAS);
}

static void check_dm(hid_t file, const struct dm_particle *p) {
  int cells[DM], order[DM];
  long long counts[CELLS], ids[DM];
  double positions[DM * 3];
  for (int i = 0; i < DM; i++) {
    cells[i] = p[i].cell;
    for (int d = 0; d < 3; d++)
      positions[3 * i + d] = p[i].x[d];
  }
  expected_order(cells, DM, order, counts);
  CHECK(io_read_dataset(file, "PartType1/ParticleIDs", H5T_NATIVE_LLONG, ids, DM, 1) == 0);
  int wrong = 0;
  for (int r = 0; r < DM; r++)
    wrong += ids[r] != p[order[r]].id;
  CHECK(wrong == 0);
  check_counts(file, "PartType1", counts);
  check_bounds(file, "PartType1", positions, cells, DM);
}

/* ---- The tests ---------------------------------------------------------------- */

static void test_cell_order(const char *dir, const struct gas_particle *gas,
                            const struct dm_particle *dm) {
  char path[4096];
  io_join(path, sizeof path, dir, "cells.hdf5");
  CHECK(write_both(path, gas, dm, &GRID) == 0);
  hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  CHECK(file >= 0);
  if (file < 0) return;
  check_grid(file);
  check_gas(file, gas);
  check_dm(file, dm);
  H5Fclose(file);
  remove(path);
}

/* Without a grid (IC files): the caller's order and no Cells group. */
static void test_no_grid(const char *dir, const struct gas_particle *gas,
                         const struct dm_particle *dm) {
  char path[4096];
  io_join(path, sizeof path, dir, "plain.hdf5");
  CHECK(write_both(path, gas, dm, NULL) == 0);
  hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  long long ids[GAS];
  CHECK(H5Lexists(file, "Cells", H5P_DEFAULT) == 0);
  CHECK(io_read_dataset(file, "PartType0/ParticleIDs", H5T_NATIVE_LLONG, ids, GAS, 1) == 0);
  for (int i = 0; i < GAS; i++)
    CHECK(ids[i] == gas[i].id);
  H5Fclose(file);
  remove(path);
}

int main(void) {
  char dir[4096];
  io_make_scratch_dir(dir, sizeof dir);
  struct gas_particle *gas = calloc(GAS, sizeof *gas);
  struct dm_particle *dm = calloc(DM, sizeof *dm);
  if (!gas || !dm) return 2;
  make_gas(gas);
  make_dm(dm);
  test_cell_order(dir, gas, dm);
  test_no_grid(dir, gas, dm);
  free(dm);
  free(gas);
  io_remove_scratch_dir(dir);
  return io_test_status();
}
