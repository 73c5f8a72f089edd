/* snapshot.h - writes swiftsph's snapshots: HDF5 files in SWIFT's layout, so
 * that swiftsimio, yt, pynbody and SWIFT's own analysis scripts open them
 * with their units, and swiftsimio and pynbody can load a region of one.
 *
 * The writer knows nothing of swiftsph's particle structs: the caller hands
 * one group per particle type written (SWIFT's PartType0 gas, PartType1
 * dark matter, ...), each a table of fields; a field is a pointer to the
 * first particle's value and the stride in bytes to the next particle's, so
 * that the table can point into an array of structs.  Given the top-level
 * cell grid, the writer stores each group's particles cell by cell (without
 * reordering the caller's arrays) and indexes them in the Cells group.  The
 * layout (groups, attributes, unit exponents) is described in
 * docs/swiftsph/snapshots.md. */
#ifndef SWIFTSPH_IO_SNAPSHOT_H
#define SWIFTSPH_IO_SNAPSHOT_H

#include "error.h"
#include "io/units.h"

#include <stddef.h>

/* The C type of one component of a field's value; stored in the file as the
 * same type (little endian), except that Coordinates are always stored as
 * double. */
enum io_type {
  IO_FLOAT,  /* float */
  IO_DOUBLE, /* double */
  IO_INT64   /* int64_t (long long) */
};

/* One dataset of a particle group. */
struct io_field {
  const char *name;        /* dataset name, e.g. "Coordinates" (no '/') */
  const char *description; /* its Description attribute; NULL writes "" */
  enum io_type type;
  int components; /* 1 (a scalar per particle) or 3 (a vector) */
  /* Particle i's value (its `components` values one after the other) starts
   * at (const char *)data + i * stride. */
  const void *data;
  size_t stride;
  /* Exponents of the base units, indexed by enum unit_base (U_M, U_L, U_t,
   * U_I, U_T): a density is {1, -3, 0, 0, 0}. */
  float exponents[UNIT_BASE_COUNT];
  /* The power of the scale factor a that turns the stored value into a
   * physical one (SWIFT's "a-scale exponent": 1 for Coordinates and
   * SmoothingLengths, -3 for Densities, 0 for most).  swiftsph runs are not
   * cosmological (a = 1), so it only informs the readers. */
  float a_exponent;
};

/* A named value: a string when text is not NULL, otherwise `number`. */
struct io_attribute {
  const char *name;
  const char *text;
  double number;
};

/* SWIFT's particle types: 0 gas, 1 dark matter, 2 background dark matter,
 * 3 sinks, 4 stars, 5 black holes, 6 neutrinos.  The Header's per-type
 * arrays have this many elements. */
enum { SNAPSHOT_PARTICLE_TYPES = 7 };

/* The particles of one type: written as group PartType<type>, with one
 * dataset of `count` rows per field. */
struct io_particle_group {
  int type;       /* 0 .. SNAPSHOT_PARTICLE_TYPES - 1 */
  long long count; /* >= 0 */
  const struct io_field *fields;
  int field_count;
};

/* SWIFT's name of each particle type ("Gas", "DM", ... as in the Header's
 * PartTypeNames), for type 0 .. SNAPSHOT_PARTICLE_TYPES - 1. */
const char *snapshot_type_name(int type);

/* The top-level cell grid that the particles are written in the order of:
 * cell (i, j, k) spans origin + (i, j, k) * width to one width more, and is
 * cell number (i * cdim[1] + j) * cdim[2] + k of the Cells group. */
struct snapshot_cells {
  int cdim[3];      /* cells per axis, each >= 1 */
  double origin[3]; /* lower corner of cell (0, 0, 0), finite */
  double width[3];  /* each finite and > 0 */
};

/* SWIFT's engine policies that a swiftsph run can have, by their bit in
 * SWIFT's list (the Policy group holds all of SWIFT's, 0 unless set). */
enum snapshot_policy {
  SNAPSHOT_POLICY_STEAL = 1u << 1,                  /* "steal" */
  SNAPSHOT_POLICY_HYDRO = 1u << 7,                  /* "hydro" */
  SNAPSHOT_POLICY_SELF_GRAVITY = 1u << 8,           /* "self gravity" */
  SNAPSHOT_POLICY_RECONSTRUCT_MULTIPOLES = 1u << 12, /* "reconstruct multi-poles" */
  SNAPSHOT_POLICY_TIME_STEP_LIMITER = 1u << 21,     /* "time-step limiter" */
};

/* A physical constant: written in PhysicalConstants/CGS as `cgs` and in
 * PhysicalConstants/InternalUnits converted with its unit exponents. */
struct io_constant {
  const char *name; /* SWIFT's name where SWIFT has the constant */
  double cgs;       /* finite */
  float exponents[UNIT_BASE_COUNT];
};

/* What the snapshot's metadata groups hold. */
struct snapshot_header {
  double box[3];       /* BoxSize, internal units, each finite and > 0 */
  double time;         /* simulation time, internal units */
  double time_base;    /* Header/TimeBase_dt: the time line's tick (>= 0) */
  int periodic;        /* 0 or 1: written as Parameters/InitialConditions:periodic */
  const struct unit_system *units; /* the internal units the values are in */
  /* SNAPSHOT_POLICY_* bits of the run.  GravityScheme is written only with
   * self gravity; HydroScheme always (yt opens it even in a file without
   * gas), empty when hydro_scheme_count is 0. */
  unsigned policies;
  /* Header/InitialMassTable: each type's mean particle mass at the start
   * (0 for a type without particles). */
  double initial_mass[SNAPSHOT_PARTICLE_TYPES];
  /* NULL: the particles are written in the caller's order and there is no
   * Cells group (initial-conditions files). */
  const struct snapshot_cells *cells;
  /* Written as attributes of group HydroScheme, numbers as 1-element double
   * arrays.  swiftsimio reads "Adiabatic index", "Scheme", "Kernel function",
   * "Kernel eta", "Kernel target N_ngb", "CFL parameter", "Dimension"... */
  const struct io_attribute *hydro_scheme;
  int hydro_scheme_count;
  /* Attributes of group GravityScheme, in the same form (softenings, opening
   * criterion, mesh...). */
  const struct io_attribute *gravity_scheme;
  int gravity_scheme_count;
  /* The run-time parameters, "Section:key" -> value, written as string
   * attributes of group Parameters (numbers formatted in the shortest form
   * that reads back to the same double). */
  const struct io_attribute *parameters;
  int parameter_count;
  /* Group UnusedParameters, in the same form: parameters given to the run
   * that it did not use. */
  const struct io_attribute *unused_parameters;
  int unused_parameter_count;
  /* Group PhysicalConstants. */
  const struct io_constant *constants;
  int constant_count;
  const char *run_name; /* Header RunName; NULL writes "" */
};

/* Writes a snapshot of h and of the group_count particle groups to `path`.
 *
 * At least one group must be given, each type at most once; groups are
 * written as given (a group of 0 particles has empty datasets: callers leave
 * out the types they have none of), each also under SWIFT's alias
 * (GasParticles, DMParticles, ...), with its NumberOfParticles,
 * TotalNumberOfParticles and NumberOfFields.  The Header's NumPart_ThisFile,
 * NumPart_Total (+ _HighWord), TotalNumberOfParticles and CanHaveTypes
 * count the groups' particles per type (0 for the types not given);
 * MassTable is all zeros, masses being per-particle datasets.
 *
 * In each group one field must be "Coordinates" with 3 components of
 * IO_FLOAT or IO_DOUBLE; it is stored as double whatever its type.  pynbody
 * also needs "ParticleIDs" and yt's SPH fields want "Masses" and
 * "SmoothingLengths" (see docs/swiftsph/snapshots.md for the usual names).
 * Parameters/InitialConditions:periodic is always written from h->periodic
 * as "0" or "1" (yt parses it with int()); an entry of that name in
 * h->parameters is skipped.
 *
 * With h->cells, each group's rows are its particles sorted by the grid cell
 * their Coordinates fall in (those outside the grid count in the nearest
 * cell), in the caller's order within a cell, and the Cells group holds,
 * per type, each cell's count, offset, file (0) and the bounds of its
 * particles (MinPositions, MaxPositions: a particle that drifted out of its
 * cell widens them).
 *
 * The file is first written as `<dir>/.<name>.tmp` (converting the fields
 * to contiguous buffers a block of particles at a time, never the whole
 * array at once), closed, fsync'ed and only then renamed over `path`
 * (atomic_file.h), so a crash or an error never leaves a truncated file
 * under the final name and an existing `path` is replaced only by a
 * complete file.
 *
 * Returns 0 on success.  On failure (bad header, grid, groups or fields, a
 * directory that does not exist or is not writable, any HDF5 or file-system
 * step failing) removes the temporary, leaves `path` as it was, fills e
 * with one line naming the path, the group and the failing step or value,
 * and returns -1.  Nothing is
 * printed: HDF5's own error printing is off during the call.
 * As the process's first HDF5 call it also switches off HDF5's clean-up at
 * exit (see h5u_enter in hdf5_util.h for why). */
int snapshot_write(const char *path, const struct snapshot_header *h,
                   const struct io_particle_group *groups, int group_count,
                   struct sph_error *e);

#endif
