/* test_ic_read.c - tests of the IC reader (io/ic_read.h) on the files that
 * io_make_ics.py writes (a ctest fixture runs it first; the directory is
 * compiled in as IC_DIR or given as the first argument).
 *
 * The Gadget and SWIFT files must come back with exactly the values the
 * script wrote (the SWIFT ones converted from their Units group to the
 * internal units below, by factors worked out by hand): gas only, dark
 * matter (PartType1) only, and both; each bad file must be refused with one
 * line naming the file and the dataset, particle, axis or value at fault,
 * and leave the output empty. */
#include "io/ic_read.h"
#include "io_test_support.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#ifndef IC_DIR
#define IC_DIR "."
#endif

static const char *ic_dir = IC_DIR;

/* Mpc, 2e43 g, 1e16 s: io_make_ics.py's SWIFT file is in kpc, 2e33 g and
 * 1e15 s, so lengths scale by 1e-3, masses by 1e-10, velocities by 1e-2,
 * specific energies by 1e-4. */
static const struct unit_system INTERNAL = {2e43, 3.0856775814913673e24, 1e16, 1.0, 1.0};

static const char *ic_path(const char *name) {
  static char path[4096];
  return io_join(path, sizeof path, ic_dir, name);
}

static int has_no_dark_matter(const struct ic_particles *ic) {
  const struct ic_dark_matter *dm = &ic->dark_matter;
  return dm->count == 0 && !dm->positions && !dm->velocities && !dm->masses && !dm->ids;
}

static int has_no_gas(const struct ic_particles *ic) {
  return ic->count == 0 && !ic->positions && !ic->velocities && !ic->masses &&
         !ic->internal_energies && !ic->smoothing_lengths && !ic->ids;
}

static int is_empty(const struct ic_particles *ic) {
  return has_no_gas(ic) && has_no_dark_matter(ic);
}

static void test_gadget(void) {
  struct ic_particles ic;
  struct sph_error e = {""};
  CHECK(ic_read(ic_path("gadget.hdf5"), 1, &INTERNAL, &ic, &e) == 0);
  if (e.msg[0]) fprintf(stderr, "unexpected error: %s\n", e.msg);
  CHECK(ic.count == 64);
  CHECK(has_no_dark_matter(&ic));
  for (int axis = 0; axis < 3; axis++)
    CHECK(ic.box[axis] == 1.0);
  CHECK(!ic.has_smoothing_lengths && !ic.smoothing_lengths);
  int wrong = 0;
  for (long long i = 0; i < ic.count && ic.positions; i++) {
    const double x[3] = {(i % 4 + 0.5) / 4, (i / 4 % 4 + 0.5) / 4, (i / 16 + 0.5) / 4};
    const float v[3] = {(float)(0.01 * i), (float)(-0.02 * i), 0.5f};
    for (int axis = 0; axis < 3; axis++)
      wrong +=
          ic.positions[3 * i + axis] != x[axis] || ic.velocities[3 * i + axis] != v[axis];
    wrong += ic.masses[i] != 0.25f; /* from MassTable[0] */
    wrong += ic.internal_energies[i] != (float)(1.5 + 0.1 * i);
    wrong += ic.ids[i] != 1000 + i;
  }
  CHECK(wrong == 0);
  ic_free(&ic);
  CHECK(is_empty(&ic));
}

static void test_swift(void) {
  struct ic_particles ic;
  struct sph_error e = {""};
  CHECK(ic_read(ic_path("swift.hdf5"), 1, &INTERNAL, &ic, &e) == 0);
  if (e.msg[0]) fprintf(stderr, "unexpected error: %s\n", e.msg);
  CHECK(ic.count == 27);
  CHECK(has_no_dark_matter(&ic));
  CHECK_CLOSE(ic.box[0], 3.0, 1e-12);
  CHECK_CLOSE(ic.box[1], 2.0, 1e-12);
  CHECK_CLOSE(ic.box[2], 1.0, 1e-12);
  CHECK(ic.has_smoothing_lengths && ic.smoothing_lengths);
  for (long long i = 0; i < ic.count && ic.smoothing_lengths; i++) {
    const double x[3] = {(i % 3 + 0.5), (i / 3 % 3 + 0.5) * 2 / 3, (i / 9 + 0.5) / 3};
    const double v[3] = {1.0 * i, -0.5, 0.1};
    for (int axis = 0; axis < 3; axis++) {
      CHECK_CLOSE(ic.positions[3 * i + axis], x[axis], 1e-12);
      CHECK_CLOSE(ic.velocities[3 * i + axis], v[axis], 1e-6);
    }
    CHECK_CLOSE(ic.masses[i], 1.0 + i, 1e-6);
    CHECK_CLOSE(ic.internal_energies[i], i + 1.0, 1e-6);
    CHECK_CLOSE(ic.smoothing_lengths[i], 0.5 + 0.001 * i, 1e-6);
    CHECK(ic.ids[i] == (1LL << 40) + i);
  }
  ic_free(&ic);
}

/* Gadget's way: MassTable[1] instead of Masses, float32 Coordinates, int32
 * IDs; its Softenings are not read. */
static void test_dark_matter_only(void) {
  struct ic_particles ic;
  struct sph_error e = {""};
  CHECK(ic_read(ic_path("dm_only.hdf5"), 1, &INTERNAL, &ic, &e) == 0);
  if (e.msg[0]) fprintf(stderr, "unexpected error: %s\n", e.msg);
  CHECK(has_no_gas(&ic));
  const struct ic_dark_matter *dm = &ic.dark_matter;
  CHECK(dm->count == 27);
  for (int axis = 0; axis < 3; axis++)
    CHECK(ic.box[axis] == 2.0);
  int wrong = 0;
  for (long long i = 0; i < dm->count && dm->positions; i++) {
    const long long index[3] = {i % 3, i / 3 % 3, i / 9};
    const float v[3] = {0.1f, (float)(-0.01 * i), 0.0f};
    for (int axis = 0; axis < 3; axis++)
      wrong += dm->positions[3 * i + axis] !=
                   (double)(float)((index[axis] + 0.5) * 2 / 3) ||
               dm->velocities[3 * i + axis] != v[axis];
    wrong += dm->masses[i] != 0.5f || dm->ids[i] != 7000 + i;
  }
  CHECK(wrong == 0);
  ic_free(&ic);
  CHECK(is_empty(&ic));
}

/* SWIFT's way, both types, converted like swift.hdf5; the dark matter has
 * no IDs, so it is numbered after the gas's 8. */
static void test_gas_and_dark_matter(void) {
  struct ic_particles ic;
  struct sph_error e = {""};
  CHECK(ic_read(ic_path("gas_and_dm.hdf5"), 1, &INTERNAL, &ic, &e) == 0);
  if (e.msg[0]) fprintf(stderr, "unexpected error: %s\n", e.msg);
  CHECK(ic.count == 8 && ic.positions && ic.internal_energies);
  CHECK_CLOSE(ic.box[1], 4.0, 1e-12);
  for (long long i = 0; i < ic.count && ic.masses; i++) {
    CHECK_CLOSE(ic.masses[i], 1.0, 1e-6);
    CHECK(ic.ids[i] == i + 1);
  }
  const struct ic_dark_matter *dm = &ic.dark_matter;
  CHECK(dm->count == 64 && dm->positions);
  for (long long i = 0; i < dm->count && dm->positions; i++) {
    const long long index[3] = {i % 4, i / 4 % 4, i / 16};
    const double v[3] = {1.0 * i, 0.5, 0.0};
    for (int axis = 0; axis < 3; axis++) {
      CHECK_CLOSE(dm->positions[3 * i + axis], index[axis] + 0.5 + 0.1, 1e-12);
      if (v[axis] != 0.0) CHECK_CLOSE(dm->velocities[3 * i + axis], v[axis], 1e-6);
    }
    CHECK(dm->velocities[3 * i + 2] == 0.0f);
    CHECK_CLOSE(dm->masses[i], 5.0 * (1 + i), 1e-6);
    CHECK(dm->ids[i] == 9 + i);
  }
  ic_free(&ic);
  CHECK(is_empty(&ic));
}

/* Reading `name` must fail with a one-line message holding the path and
 * each of the NULL-terminated parts, and leave the output empty. */
static void expect_refused(const char *name, int periodic, const char *const *parts) {
  struct ic_particles ic;
  struct sph_error e = {""};
  const char *path = ic_path(name);
  CHECK(ic_read(path, periodic, &INTERNAL, &ic, &e) == -1);
  CHECK(is_empty(&ic));
  CHECK_CONTAINS(e.msg, path);
  for (int k = 0; parts[k]; k++)
    CHECK_CONTAINS(e.msg, parts[k]);
  CHECK(strchr(e.msg, '\n') == NULL);
  printf("%s: %s\n", name, e.msg);
}

#define REFUSED(name, ...) expect_refused(name, 1, (const char *const[]){__VA_ARGS__, NULL})

static void test_bad_files(void) {
  REFUSED("does_not_exist.hdf5", "No such file or directory");
  REFUSED("bad_not_hdf5.hdf5", "not an HDF5 file");
  REFUSED("bad_no_header.hdf5", "no group Header");
  REFUSED("bad_no_boxsize.hdf5", "no attribute Header/BoxSize");
  REFUSED("bad_no_parttype0.hdf5", "no group PartType0");
  REFUSED("bad_zero_particles.hdf5", "Header/NumPart_Total is 0 for types 0 and 1",
          "no gas (PartType0) and no dark matter (PartType1)");
  REFUSED("bad_missing_velocities.hdf5", "no dataset PartType0/Velocities");
  REFUSED("bad_length_mismatch.hdf5", "PartType0/InternalEnergy has 7 rows",
          "Header says 8 particles");
  REFUSED("bad_shape.hdf5", "PartType0/Coordinates has shape (8, 2)", "(N, 3) expected");
  REFUSED("bad_negative_mass.hdf5", "particle 3 (ID 4)", "PartType0/Masses is -1",
          "finite and > 0");
  REFUSED("bad_negative_smoothing.hdf5", "particle 4 (ID 5)",
          "PartType0/SmoothingLength is -0.1;");
  REFUSED("bad_negative_energy.hdf5", "particle 6 (ID 7)",
          "PartType0/InternalEnergy is -2");
  REFUSED("bad_nan_velocity.hdf5", "particle 1 (ID 2)", "PartType0/Velocities[2] is nan");
  REFUSED("bad_outside_box.hdf5", "particle 5 (ID 6)",
          "PartType0/Coordinates[1] (y) is 1.5", "outside [0, 1) of the periodic box");
  REFUSED("bad_float_ids.hdf5", "PartType0/ParticleIDs does not hold integers");
  REFUSED("bad_no_masses.hdf5", "no dataset PartType0/Masses", "MassTable[0]");
  REFUSED("bad_entropy_flag.hdf5", "Header/Flag_Entropy_ICs[0] is 1");
  REFUSED("bad_units_without_time.hdf5", "no attribute Units/Unit time in cgs (U_t)");
}

static void test_bad_dark_matter(void) {
  REFUSED("bad_dm_no_masses.hdf5", "no dataset PartType1/Masses",
          "Header/MassTable[1] is 0 or absent");
  REFUSED("bad_dm_shape.hdf5", "PartType1/Coordinates has shape (5, 4)", "(N, 3) expected");
  REFUSED("bad_dm_velocities_rows.hdf5", "PartType1/Velocities has 6 rows",
          "Header says 5 particles");
  REFUSED("bad_dm_negative_mass.hdf5", "particle 2 (ID 102): PartType1/Masses is -1",
          "finite and > 0");
  REFUSED("bad_dm_outside_box.hdf5", "particle 4 (ID 104): PartType1/Coordinates[2] (z)",
          "outside [0, 1) of the periodic box");
  REFUSED("bad_dm_float_ids.hdf5", "PartType1/ParticleIDs does not hold integers");
  REFUSED("bad_dm_no_group.hdf5", "no group PartType1");
  REFUSED("bad_other_type.hdf5", "Header/NumPart_Total[4] is 3",
          "reads only gas (PartType0) and dark matter (PartType1)");
}

/* Outside the box is only an error in a periodic run. */
static void test_open_box(void) {
  struct ic_particles ic;
  struct sph_error e = {""};
  CHECK(ic_read(ic_path("bad_outside_box.hdf5"), 0, &INTERNAL, &ic, &e) == 0);
  CHECK(ic.count == 8 && ic.positions && ic.positions[3 * 5 + 1] == 1.5);
  ic_free(&ic);
}

static void test_bad_arguments(void) {
  struct ic_particles ic;
  struct sph_error e = {""};
  const struct unit_system no_time = {1, 1, 0, 1, 1};
  CHECK(ic_read(ic_path("gadget.hdf5"), 1, &no_time, &ic, &e) == -1);
  CHECK_CONTAINS(e.msg, "the time unit is 0");
  CHECK(is_empty(&ic));
  CHECK(ic_read(ic_path("gadget.hdf5"), 1, NULL, &ic, &e) == -1);
  CHECK_CONTAINS(e.msg, "no internal unit system");
  ic_free(NULL);
}

int main(int argc, char **argv) {
  if (argc > 1) ic_dir = argv[1];
  test_gadget();
  test_swift();
  test_dark_matter_only();
  test_gas_and_dark_matter();
  test_bad_files();
  test_bad_dark_matter();
  test_open_box();
  test_bad_arguments();
  return io_test_status();
}
