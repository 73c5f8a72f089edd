/* ic_read.h - reads initial conditions: the gas (PartType0) and the dark
 * matter (PartType1) of a single-file HDF5 IC file in SWIFT's or Gadget's
 * layout.  A file may hold either type or both; it must hold one.
 *
 * Accepted (details and the messages in docs/swiftsph/snapshots.md):
 *   Header: BoxSize (1 or 3 numbers), NumPart_Total (+ NumPart_Total_HighWord)
 *           or NumPart_ThisFile (element 0 gas, 1 dark matter; the other
 *           types must be 0), optionally MassTable, NumFilesPerSnapshot
 *           (must be 1) and Flag_Entropy_ICs (must be 0);
 *   PartType0 (when NumPart[0] > 0): Coordinates (N x 3, float or double),
 *           Velocities (N x 3), Masses (N; may be absent when MassTable[0]
 *           > 0), InternalEnergy (N), optionally SmoothingLength (N) and
 *           ParticleIDs (N integers, any width or sign; absent: numbered
 *           1..N);
 *   PartType1 (when NumPart[1] > 0): Coordinates, Velocities, Masses (may
 *           be absent when MassTable[1] > 0), optionally ParticleIDs
 *           (absent: numbered N+1..N+M after the gas).  Softenings and any
 *           other dataset are not read: a dark-matter particle's softening
 *           is the run's (Gravity:max_physical_DM_softening), as in SWIFT.
 * A file with a `Units` group (SWIFT style) is converted from those units to
 * the caller's internal units; without one, values are taken as internal
 * units already. */
#ifndef SWIFTSPH_IO_IC_READ_H
#define SWIFTSPH_IO_IC_READ_H

#include "error.h"
#include "io/units.h"

/* The dark-matter particles of an IC file, in internal units.  Arrays hold
 * `count` values (3 per particle for positions and velocities); all are
 * NULL when count is 0. */
struct ic_dark_matter {
  long long count;
  double *positions;
  float *velocities;
  float *masses;
  long long *ids;
};

/* The particles of an IC file, in internal units.  The gas arrays hold
 * `count` values (3 per particle for positions and velocities; all NULL
 * when the file has no gas), the dark matter is in dark_matter.  Every
 * array is owned by the struct: release them with ic_free. */
struct ic_particles {
  long long count; /* gas particles */
  double box[3];
  double *positions;
  float *velocities;
  float *masses;
  float *internal_energies;
  float *smoothing_lengths; /* NULL when the file has none */
  long long *ids;
  int has_smoothing_lengths;
  struct ic_dark_matter dark_matter;
};

/* Reads the gas and dark-matter particles of IC file `path` into out,
 * converted to the units `internal`.
 *
 * When periodic is non-zero, every coordinate must lie in [0, BoxSize) of
 * its axis (after conversion).  Every particle must have a finite position
 * and velocity and a finite mass > 0; a gas particle also a finite internal
 * energy >= 0 and, when present, a finite smoothing length >= 0.
 *
 * Returns 0 on success.  Otherwise (a missing file, a file that is not HDF5,
 * a missing group, attribute or required dataset, a wrong shape, a dataset
 * length that disagrees with NumPart, neither gas nor dark matter, particles
 * of another type, a bad value, bad internal or file units, no memory) fills
 * e with one line naming the file and the dataset (PartType0/... or
 * PartType1/...), or the particle index within its type (and ID), axis and
 * value, leaves out empty (all zero) and returns -1.  HDF5's own error
 * printing is off during the call.
 * As the process's first HDF5 call it also switches off HDF5's clean-up at
 * exit (see h5u_enter in hdf5_util.h for why). */
int ic_read(const char *path, int periodic, const struct unit_system *internal,
            struct ic_particles *out, struct sph_error *e);

/* Frees the arrays of ic, the dark matter's included (NULL pointers are
 * fine), and zeroes it; ic may be NULL. */
void ic_free(struct ic_particles *ic);

#endif
