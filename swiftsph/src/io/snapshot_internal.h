/* snapshot_internal.h - what the snapshot writer's files share:
 * snapshot.c checks the input and writes the file and its particle
 * datasets, snapshot_metadata.c the metadata groups, snapshot_cells.c the
 * cell order of the particles and the Cells group.  Not part of the io
 * module's interface (snapshot.h is). */
#ifndef SWIFTSPH_IO_SNAPSHOT_INTERNAL_H
#define SWIFTSPH_IO_SNAPSHOT_INTERNAL_H

#include "io/hdf5_util.h"
#include "io/snapshot.h"

#include <stddef.h>

/* "PartType1" for type 1 (type must be a valid one); buf has room for 16. */
const char *snapshot_group_name(int type, char *buf, size_t size);

/* The bytes of one component of a value of the type. */
size_t snapshot_component_size(enum io_type type);

/* The group's Coordinates field (check_group made sure it has one). */
const struct io_field *snapshot_coordinates(const struct io_particle_group *g);

/* Writes every metadata group (Header, Units, Code, Policy, ...) of h and
 * the groups, and the aliases of the particle groups. */
void snapshot_write_metadata(struct h5_status *s, hid_t file,
                             const struct snapshot_header *h,
                             const struct io_particle_group *groups, int group_count);

/* One particle group's place in the cell grid. */
struct cell_index {
  int nr_cells;
  long long *order;            /* file row r holds the caller's particle order[r] */
  long long *counts, *offsets; /* per cell: its particles' rows */
  double (*min)[3], (*max)[3]; /* per cell: the bounds of its particles, the
                                  cell's own bounds when it has none */
};

/* Refuses a grid with an axis of no cell, a width that is not finite and
 * positive, an origin that is not finite, or more cells than an int holds. */
int snapshot_check_cells(struct h5_status *s, const struct snapshot_cells *grid);

/* Sorts g's particles by cell into ci (allocated here, freed by
 * cell_index_free).  Returns 0, or -1 with s failed (out of memory). */
int cell_index_build(struct h5_status *s, const struct snapshot_cells *grid,
                     const struct io_particle_group *g, struct cell_index *ci);

/* Frees ci's order alone (once the group's datasets are written) or all. */
void cell_index_free_order(struct cell_index *ci);
void cell_index_free(struct cell_index *ci);

/* Writes the Cells group: the grid's centres and Meta-data, and per group
 * (with its index in indices[i]) Counts, OffsetsInFile, Files,
 * MinPositions and MaxPositions. */
void snapshot_write_cells(struct h5_status *s, hid_t file,
                          const struct snapshot_cells *grid,
                          const struct io_particle_group *groups,
                          const struct cell_index *indices, int group_count);

#endif
