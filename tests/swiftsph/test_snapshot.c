/* test_snapshot.c - tests of the snapshot writer (io/snapshot.h) and of the
 * unit functions it relies on (io/units.h).
 *
 * The particles live in arrays of structs with padding, as the
 * application's do, so every field is handed over with a stride: gas
 * (PartType0) and dark matter (PartType1), each type alone or both.  Each
 * snapshot is read back with the plain HDF5 C API (not the module's own
 * helpers) and compared value by value: datasets, their types, unit
 * exponents and conversion factors, every metadata attribute, and the form
 * the readers need (numbers as 1-D arrays, strings fixed-length).  The
 * failure tests look at the directory afterwards: a failed write must leave
 * neither a file under the final name nor a temporary, and an older file
 * must survive untouched.  A failure in the middle of writing is provoked
 * honestly, with RLIMIT_FSIZE: the kernel refuses writes past the limit.
 *
 * `test_snapshot --write PATH` only writes the demonstration snapshot (the
 * gas and dark-matter lattices below) that readers_check.py opens with
 * swiftsimio, yt and pynbody, `--write-dm-only PATH` the same without the
 * gas; readers_check.py knows the same formulas. */
#define _POSIX_C_SOURCE 200809L

#include "io/build_info.h"
#include "io/snapshot.h"
#include "io/units.h"
#include "io_test_support.h"

#include <hdf5.h>
#include <math.h>
#include <quicksched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

/* ---- The particles ---------------------------------------------------------- */

struct test_particle {
  double x[3];
  float v[3];
  float mass, h, u, rho;
  long long id;
  float x_float[3]; /* the position once more, for Coordinates given as float */
  char padding[4];
};

/* A dark-matter particle, laid out differently from the gas on purpose. */
struct test_dm_particle {
  long long id;
  float mass;
  double x[3];
  float softening, potential;
  float v[3];
};

enum { LATTICE = 7, PARTICLES = LATTICE * LATTICE * LATTICE };
enum { DM_LATTICE = 5, DM_PARTICLES = DM_LATTICE * DM_LATTICE * DM_LATTICE };
/* More than two of snapshot.c's blocks of 65536 particles. */
enum { MANY_PARTICLES = 150000 };

static const double BOX[3] = {2.0, 3.0, 4.0};
/* 1e10 solar masses, kpc, Gyr. */
static const struct unit_system TEST_UNITS = {1.98841e43, 3.0856775814913673e21, 3.15576e16,
                                              1.0, 1.0};

/* Particle i of a 7 x 7 x 7 lattice filling BOX (layers continue past the
 * box for i >= 343). */
static void fill_particle(struct test_particle *p, long long i) {
  const long long ix = i % LATTICE, iy = i / LATTICE % LATTICE,
                  iz = i / (LATTICE * LATTICE);
  const long long index[3] = {ix, iy, iz};
  for (int axis = 0; axis < 3; axis++) {
    p->x[axis] = (index[axis] + 0.5) * BOX[axis] / LATTICE;
    p->x_float[axis] = (float)p->x[axis];
  }
  p->v[0] = 0.5f * ix;
  p->v[1] = -0.25f * iy;
  p->v[2] = 1.0f + iz;
  p->mass = 1.0f + 0.01f * i;
  p->h = 0.3f + 0.001f * i;
  p->u = 2.0f + 0.5f * i;
  p->rho = 10.0f + 0.5f * i;
  p->id = 1000 + 3 * i;
}

/* Dark-matter particle i of a 5 x 5 x 5 lattice filling BOX, shifted by a
 * quarter cell from the cell centres. */
static void fill_dm_particle(struct test_dm_particle *p, long long i) {
  const long long index[3] = {i % DM_LATTICE, i / DM_LATTICE % DM_LATTICE,
                              i / (DM_LATTICE * DM_LATTICE)};
  for (int axis = 0; axis < 3; axis++) {
    p->x[axis] = (index[axis] + 0.25) * BOX[axis] / DM_LATTICE;
    p->v[axis] = 0.1f * (float)(axis + 1) * (float)index[axis];
  }
  p->mass = 5.0f + 0.02f * i;
  p->softening = 0.05f;
  p->potential = -3.0f - 0.01f * i;
  p->id = 50000 + 7 * i;
}

static void *allocate_or_exit(size_t count, size_t size) {
  void *p = calloc(count ? count : 1, size);
  if (!p) {
    perror("calloc");
    exit(2);
  }
  return p;
}

static struct test_dm_particle *make_dm_particles(long long n) {
  struct test_dm_particle *p = allocate_or_exit((size_t)n, sizeof *p);
  for (long long i = 0; i < n; i++)
    fill_dm_particle(&p[i], i);
  return p;
}

static struct test_particle *make_particles(long long n) {
  struct test_particle *p = allocate_or_exit((size_t)n, sizeof *p);
  for (long long i = 0; i < n; i++)
    fill_particle(&p[i], i);
  return p;
}

/* ---- What is written ---------------------------------------------------------- */

enum { FIELDS = 7, DM_FIELDS = 6 };

/* The expected stored form of a field: its type in the file ('d' double,
 * 'f' float, 'l' int64) and unit expression. */
struct stored_form {
  const char *name;
  char type;
  const char *expression;
};

/* Those of make_fields's fields, in its order. */
static const struct stored_form stored[FIELDS] = {
    {"Coordinates", 'd', "a U_L [ cm ]"},
    {"Velocities", 'f', "U_L U_t^-1 [ cm s^-1 ]"},
    {"Masses", 'f', "U_M [ g ]"},
    {"SmoothingLengths", 'f', "a U_L [ cm ]"},
    {"InternalEnergies", 'f', "a^-2 U_L^2 U_t^-2 [ cm^2 s^-2 ]"},
    {"Densities", 'f', "a^-3 U_M U_L^-3 [ g cm^-3 ]"},
    {"ParticleIDs", 'l', "[ - ]"},
};

/* Those of make_dm_fields's fields, in its order. */
static const struct stored_form dm_stored[DM_FIELDS] = {
    {"Coordinates", 'd', "a U_L [ cm ]"},
    {"Velocities", 'f', "U_L U_t^-1 [ cm s^-1 ]"},
    {"Masses", 'f', "U_M [ g ]"},
    {"ParticleIDs", 'l', "[ - ]"},
    {"Softenings", 'f', "a U_L [ cm ]"},
    {"Potentials", 'f', "a^-1 U_L^2 U_t^-2 [ cm^2 s^-2 ]"},
};

/* HDF5's file type for a code of `stored` (type ids are not constants). */
static hid_t file_type_of(char code) {
  return code == 'd' ? H5T_IEEE_F64LE : code == 'f' ? H5T_IEEE_F32LE : H5T_STD_I64LE;
}

static void make_fields(const struct test_particle *p, struct io_field f[FIELDS]) {
  const size_t stride = sizeof *p;
  const struct io_field fields[FIELDS] = {
      {"Coordinates",
       "Co-moving positions",
       IO_DOUBLE,
       3,
       p->x,
       stride,
       {0, 1, 0, 0, 0},
       1},
      {"Velocities", "Peculiar velocities", IO_FLOAT, 3, p->v, stride, {0, 1, -1, 0, 0}, 0},
      {"Masses", "Masses", IO_FLOAT, 1, &p->mass, stride, {1, 0, 0, 0, 0}, 0},
      {"SmoothingLengths",
       "Smoothing lengths",
       IO_FLOAT,
       1,
       &p->h,
       stride,
       {0, 1, 0, 0, 0},
       1},
      {"InternalEnergies",
       "Specific internal energies",
       IO_FLOAT,
       1,
       &p->u,
       stride,
       {0, 2, -2, 0, 0},
       -2},
      {"Densities", "Densities", IO_FLOAT, 1, &p->rho, stride, {1, -3, 0, 0, 0}, -3},
      {"ParticleIDs", "Unique IDs", IO_INT64, 1, &p->id, stride, {0, 0, 0, 0, 0}, 0},
  };
  memcpy(f, fields, sizeof fields);
}

static void make_dm_fields(const struct test_dm_particle *p, struct io_field f[DM_FIELDS]) {
  const size_t stride = sizeof *p;
  const struct io_field fields[DM_FIELDS] = {
      {"Coordinates", "Positions", IO_DOUBLE, 3, p->x, stride, {0, 1, 0, 0, 0}, 1},
      {"Velocities", "Velocities", IO_FLOAT, 3, p->v, stride, {0, 1, -1, 0, 0}, 0},
      {"Masses", "Masses", IO_FLOAT, 1, &p->mass, stride, {1, 0, 0, 0, 0}, 0},
      {"ParticleIDs", "IDs", IO_INT64, 1, &p->id, stride, {0, 0, 0, 0, 0}, 0},
      {"Softenings", "Softenings", IO_FLOAT, 1, &p->softening, stride, {0, 1, 0, 0, 0}, 1},
      {"Potentials", "Potentials", IO_FLOAT, 1, &p->potential, stride, {0, 2, -2, 0, 0},
       -1},
  };
  memcpy(f, fields, sizeof fields);
}

static const struct io_attribute HYDRO[] = {
    {"Scheme", "Minimal SPH", 0},
    {"Kernel function", "Cubic spline", 0},
    {"Adiabatic index", NULL, 5.0 / 3.0},
    {"Kernel eta", NULL, 1.2348},
    {"Dimension", NULL, 3},
    {"CFL parameter", NULL, 0.1},
    {"Kernel target N_ngb", NULL, 48.0},
};
static const struct io_attribute PARAMETERS[] = {
    {"Snapshots:basename", "snap", 0},
    {"Hydro:CFL_condition", NULL, 0.1},
    {"TimeIntegration:dt_max", NULL, 1.0 / 3.0},
    /* Replaced by "1" from the header: yt parses it with int(). */
    {"InitialConditions:periodic", "yes", 0},
};

static const struct io_attribute GRAVITY[] = {
    {"Opening angle", NULL, 0.5},
    {"MAC", "geometric", 0},
};

static const struct io_attribute UNUSED_PARAMETERS[] = {
    {"Gravity:eta", NULL, 0.025},
};

/* G (cm^3 g^-1 s^-2) and the Boltzmann constant (erg/K). */
static const struct io_constant CONSTANTS[] = {
    {"newton_G", 6.67430e-8, {-1, 3, -2, 0, 0}},
    {"boltzmann_k", 1.380649e-16, {1, 2, -2, 0, -1}},
};

static const double TIME_BASE = 0x1p-50;
static const double INITIAL_MASS[SNAPSHOT_PARTICLE_TYPES] = {1.5, 2.5};

/* 2 x 3 x 4 cells of side 1 fill BOX. */
static const struct snapshot_cells GRID = {{2, 3, 4}, {0, 0, 0}, {1, 1, 1}};

/* The header of a run with hydro, and with self gravity when gravity. */
static struct snapshot_header make_header(int gravity, double time) {
  struct snapshot_header h = {
      .time = time,
      .time_base = TIME_BASE,
      .periodic = 1,
      .units = &TEST_UNITS,
      .policies = SNAPSHOT_POLICY_STEAL | SNAPSHOT_POLICY_HYDRO |
                  (gravity ? SNAPSHOT_POLICY_SELF_GRAVITY : 0u),
      .hydro_scheme = HYDRO,
      .hydro_scheme_count = sizeof HYDRO / sizeof HYDRO[0],
      .gravity_scheme = GRAVITY,
      .gravity_scheme_count = sizeof GRAVITY / sizeof GRAVITY[0],
      .parameters = PARAMETERS,
      .parameter_count = sizeof PARAMETERS / sizeof PARAMETERS[0],
      .unused_parameters = UNUSED_PARAMETERS,
      .unused_parameter_count = sizeof UNUSED_PARAMETERS / sizeof UNUSED_PARAMETERS[0],
      .constants = CONSTANTS,
      .constant_count = sizeof CONSTANTS / sizeof CONSTANTS[0],
      .run_name = "io test run",
  };
  memcpy(h.box, BOX, sizeof h.box);
  memcpy(h.initial_mass, INITIAL_MASS, sizeof h.initial_mass);
  return h;
}

/* The particle counts of a snapshot: gas and dark matter. */
struct counts {
  long long gas, dm;
};

/* Writes c.gas lattice gas particles and c.dm dark-matter ones with all
 * their fields, each type only when it has particles (a run without gas
 * has no hydro); returns snapshot_write's result. */
static int write_particles(const char *path, struct counts c, double time,
                           const struct snapshot_cells *grid, struct sph_error *e) {
  struct test_particle *gas = make_particles(c.gas);
  struct test_dm_particle *dm = make_dm_particles(c.dm);
  struct io_field gas_fields[FIELDS], dm_fields[DM_FIELDS];
  make_fields(gas, gas_fields);
  make_dm_fields(dm, dm_fields);
  struct io_particle_group groups[2];
  int count = 0;
  if (c.gas > 0) groups[count++] = (struct io_particle_group){0, c.gas, gas_fields, FIELDS};
  if (c.dm > 0) groups[count++] = (struct io_particle_group){1, c.dm, dm_fields, DM_FIELDS};
  struct snapshot_header h = make_header(c.dm > 0, time);
  h.cells = grid;
  if (c.gas == 0) {
    h.policies &= ~(unsigned)SNAPSHOT_POLICY_HYDRO;
    h.hydro_scheme_count = 0;
  }
  const int status = snapshot_write(path, &h, groups, count, e);
  free(dm);
  free(gas);
  return status;
}

/* Writes n gas particles only. */
static int write_lattice(const char *path, long long n, double time, struct sph_error *e) {
  return write_particles(path, (struct counts){n, 0}, time, NULL, e);
}

/* ---- Reading back with the plain HDF5 API ------------------------------------- */

static void check_double(hid_t file, const char *object, const char *name, double want) {
  double got = NAN;
  CHECK(io_read_numbers(file, object, name, H5T_NATIVE_DOUBLE, &got, 1) == 0);
  io_check_close(got, want, 1e-12, __FILE__, __LINE__, name);
}

static void check_int(hid_t file, const char *object, const char *name, long long want) {
  long long got = -12345;
  CHECK(io_read_numbers(file, object, name, H5T_NATIVE_LLONG, &got, 1) == 0);
  if (got != want) fprintf(stderr, "%s/%s is %lld, want %lld\n", object, name, got, want);
  CHECK(got == want);
}

/* Reads string attribute object/name, which must be a fixed-length string. */
static const char *read_string(hid_t file, const char *object, const char *name, char *out,
                               size_t size) {
  snprintf(out, size, "(unreadable)");
  hid_t attr = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) {
    snprintf(out, size, "(no attribute %s/%s)", object, name);
    return out;
  }
  hid_t type = H5Aget_type(attr);
  const size_t length = H5Tget_size(type);
  CHECK(H5Tget_class(type) == H5T_STRING);
  CHECK(H5Tis_variable_str(type) == 0);
  if (H5Tget_class(type) == H5T_STRING && !H5Tis_variable_str(type) && length < size) {
    memset(out, 0, size);
    H5Aread(attr, type, out);
  }
  H5Tclose(type);
  H5Aclose(attr);
  return out;
}

static void check_string(hid_t file, const char *object, const char *name,
                         const char *want) {
  char got[512];
  io_check_text(read_string(file, object, name, got, sizeof got), want, __FILE__, __LINE__,
                name);
}

static int has_file_type(hid_t file, const char *path, hid_t want) {
  hid_t dataset = H5Dopen2(file, path, H5P_DEFAULT);
  hid_t type = dataset < 0 ? -1 : H5Dget_type(dataset);
  const int same = type >= 0 && H5Tequal(type, want) > 0;
  if (type >= 0) H5Tclose(type);
  if (dataset >= 0) H5Dclose(dataset);
  return same;
}

/* ---- Checks of a written file ------------------------------------------------- */

/* Each type's count in the Header's per-type arrays. */
static void check_header_counts(hid_t file, struct counts c) {
  const char *names[4] = {"NumPart_ThisFile", "NumPart_Total", "TotalNumberOfParticles",
                          "CanHaveTypes"};
  long long counts[4][7] = {{0}}, high[7] = {1};
  for (int k = 0; k < 4; k++)
    CHECK(io_read_numbers(file, "Header", names[k], H5T_NATIVE_LLONG, counts[k], 7) == 0);
  CHECK(io_read_numbers(file, "Header", "NumPart_Total_HighWord", H5T_NATIVE_LLONG, high,
                        7) == 0);
  const long long want[7] = {c.gas, c.dm};
  for (int type = 0; type < 7; type++) {
    for (int k = 0; k < 3; k++)
      CHECK(counts[k][type] == want[type]);
    CHECK(high[type] == 0);
    CHECK(counts[3][type] == (want[type] > 0));
  }
}

/* Per-type tables of doubles: masses are datasets (MassTable 0), the
 * initial means are the caller's, the gas holds energies, no shift. */
static void check_header_tables(hid_t file) {
  double mass_table[7] = {1}, initial[7] = {0}, entropy_flags[7] = {1}, shift[3] = {1};
  CHECK(io_read_numbers(file, "Header", "MassTable", H5T_NATIVE_DOUBLE, mass_table, 7) ==
        0);
  CHECK(io_read_numbers(file, "Header", "InitialMassTable", H5T_NATIVE_DOUBLE, initial, 7) ==
        0);
  CHECK(io_read_numbers(file, "Header", "Flag_Entropy_ICs", H5T_NATIVE_DOUBLE, entropy_flags,
                        7) == 0);
  CHECK(io_read_numbers(file, "Header", "Shift", H5T_NATIVE_DOUBLE, shift, 3) == 0);
  for (int type = 0; type < 7; type++)
    CHECK(mass_table[type] == 0.0 && initial[type] == INITIAL_MASS[type] &&
          entropy_flags[type] == 0.0);
  CHECK(shift[0] == 0.0 && shift[1] == 0.0 && shift[2] == 0.0);
}

/* Header/PartTypeNames: SWIFT's seven names as fixed-length strings. */
static void check_type_names(hid_t file) {
  static const char *const want[7] = {"Gas", "DM", "DMBackground", "Sink",
                                      "Stars", "BH", "Neutrino"};
  check_int(file, "Header", "NumPartTypes", 7);
  hid_t dataset = H5Dopen2(file, "Header/PartTypeNames", H5P_DEFAULT);
  CHECK(dataset >= 0);
  if (dataset < 0) return;
  hid_t type = H5Dget_type(dataset);
  const size_t width = H5Tget_size(type);
  char names[7 * 64] = {0};
  CHECK(H5Tget_class(type) == H5T_STRING && !H5Tis_variable_str(type) && width <= 64);
  if (width <= 64 && H5Dread(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, names) >= 0) {
    for (int t = 0; t < 7; t++)
      CHECK_TEXT(names + t * width, want[t]);
  }
  H5Tclose(type);
  H5Dclose(dataset);
}

static void check_header(hid_t file, struct counts c, double time) {
  double box[3] = {0};
  CHECK(io_read_numbers(file, "Header", "BoxSize", H5T_NATIVE_DOUBLE, box, 3) == 0);
  for (int axis = 0; axis < 3; axis++)
    CHECK(box[axis] == BOX[axis]);
  check_header_counts(file, c);
  check_header_tables(file);
  check_type_names(file);
  check_int(file, "Header", "NumFilesPerSnapshot", 1);
  check_int(file, "Header", "ThisFile", 0);
  check_int(file, "Header", "Virtual", 0);
  check_int(file, "Header", "Dimension", 3);
  check_double(file, "Header", "Time", time);
  check_double(file, "Header", "TimeBase_dt", TIME_BASE);
  check_double(file, "Header", "TimeBase_dloga", 0.0);
  check_double(file, "Header", "Redshift", 0.0);
  check_double(file, "Header", "Scale-factor", 1.0);
  check_string(file, "Header", "Code", "SWIFT");
  check_string(file, "Header", "RunName", "io test run");
  check_string(file, "Header", "OutputType", "FullVolume");
  check_string(file, "Header", "SelectOutput", "Default");
  char text[300], host[256] = "";
  CHECK_CONTAINS(read_string(file, "Header", "SnapshotDate", text, sizeof text), " UTC");
  gethostname(host, sizeof host - 1);
  check_string(file, "Header", "System", host);
}

/* The build's description (io/build_info.h) and the libraries'. */
static void check_code(hid_t file) {
  const struct build_info *b = build_info();
  check_string(file, "Code", "Code", "SWIFT");
  check_string(file, "Code", "Program", "swiftsph");
  check_string(file, "Code", "Code Version", b->version);
  check_string(file, "Code", "Git Revision", b->git_revision);
  check_string(file, "Code", "Git Branch", b->git_branch);
  check_string(file, "Code", "Git Date", b->git_date);
  check_string(file, "Code", "Compiler Name", b->compiler_name);
  check_string(file, "Code", "Compiler Version", b->compiler_version);
  check_string(file, "Code", "CFLAGS", b->cflags);
  check_string(file, "Code", "Configuration options", b->configuration);
  check_string(file, "Code", "libquicksched version", qsched_version());
  char text[300];
  CHECK_CONTAINS(read_string(file, "Code", "MPI library", text, sizeof text), "MPI");
  CHECK_CONTAINS(read_string(file, "Code", "METIS library version", text, sizeof text),
                 "5.");
  CHECK_CONTAINS(read_string(file, "Code", "FFTW library version", text, sizeof text),
                 "fftw-3");
  CHECK_CONTAINS(read_string(file, "Code", "HDF5 library version", text, sizeof text),
                 "1.");
  CHECK_CONTAINS(read_string(file, "Code", "Program description", text, sizeof text),
                 "not SWIFT");
}

/* All of SWIFT's 31 policies, 1 for those of make_header. */
static void check_policies(hid_t file, struct counts c) {
  H5O_info_t info;
  CHECK(H5Oget_info_by_name(file, "Policy", &info, H5P_DEFAULT) >= 0 &&
        info.num_attrs == 31);
  check_int(file, "Policy", "steal", 1);
  check_int(file, "Policy", "hydro", c.gas > 0);
  check_int(file, "Policy", "self gravity", c.dm > 0);
  check_int(file, "Policy", "cosmological integration", 0);
  check_int(file, "Policy", "reconstruct multi-poles", 0);
  check_int(file, "Policy", "time-step limiter", 0);
  check_int(file, "Policy", "no_io", 0);
}

/* A run without cosmology: SWIFT's full set of the model's attributes. */
static void check_cosmology(hid_t file) {
  H5O_info_t info;
  CHECK(H5Oget_info_by_name(file, "Cosmology", &info, H5P_DEFAULT) >= 0 &&
        info.num_attrs == 39);
  check_int(file, "Cosmology", "Cosmological run", 0);
  check_double(file, "Cosmology", "Scale-factor", 1.0);
  check_double(file, "Cosmology", "Redshift", 0.0);
  check_double(file, "Cosmology", "h", 1.0);
  check_double(file, "Cosmology", "w", -1.0);
  check_double(file, "Cosmology", "Omega_m", 0.0);
  check_double(file, "Cosmology", "H0 [internal units]", 0.0);
}

/* CGS as given, InternalUnits converted: G in kpc^3 / (1e10 Msun Gyr^2). */
static void check_constants(hid_t file) {
  check_double(file, "PhysicalConstants/CGS", "newton_G", 6.67430e-8);
  const double length = TEST_UNITS.length_cgs, mass = TEST_UNITS.mass_cgs,
               t = TEST_UNITS.time_cgs;
  check_double(file, "PhysicalConstants/InternalUnits", "newton_G",
               6.67430e-8 * mass * t * t / (length * length * length));
  check_double(file, "PhysicalConstants/InternalUnits", "boltzmann_k",
               1.380649e-16 * t * t / (mass * length * length));
}

/* The groups a run without that physics still has (readers open them). */
static void check_empty_physics(hid_t file) {
  H5G_info_t group;
  H5O_info_t object;
  CHECK(H5Gget_info_by_name(file, "RecordingTriggers", &group, H5P_DEFAULT) >= 0 &&
        group.nlinks == 0);
  CHECK(H5Oget_info_by_name(file, "RecordingTriggers", &object, H5P_DEFAULT) >= 0 &&
        object.num_attrs == 0);
  CHECK(H5Gget_info_by_name(file, "SubgridScheme", &group, H5P_DEFAULT) >= 0 &&
        group.nlinks == 1);
  CHECK(H5Lexists(file, "SubgridScheme/NamedColumns", H5P_DEFAULT) > 0);
  check_string(file, "SubgridScheme", "Cooling Model", "None");
}

/* Each particle group's counts and its SWIFT alias (a soft link). */
static void check_group_links(hid_t file, const char *group, const char *alias,
                              long long count, int fields) {
  char target[64] = "";
  H5L_info_t link;
  CHECK(H5Lget_info(file, alias, &link, H5P_DEFAULT) >= 0 && link.type == H5L_TYPE_SOFT);
  CHECK(H5Lget_val(file, alias, target, sizeof target, H5P_DEFAULT) >= 0);
  CHECK(target[0] == '/' && strcmp(target + 1, group) == 0);
  check_int(file, group, "NumberOfParticles", count);
  check_int(file, group, "TotalNumberOfParticles", count);
  check_int(file, group, "NumberOfFields", fields);
}

static void check_metadata(hid_t file, struct counts c) {
  const char *unit_groups[2] = {"Units", "InternalCodeUnits"};
  for (int g = 0; g < 2; g++) {
    for (int b = 0; b < UNIT_BASE_COUNT; b++)
      check_double(file, unit_groups[g], units_attribute_name(b),
                   units_base_cgs(&TEST_UNITS, b));
  }
  check_code(file);
  check_policies(file, c);
  check_cosmology(file);
  check_constants(file);
  check_empty_physics(file);
  check_string(file, "Parameters", "InitialConditions:periodic", "1");
  check_string(file, "Parameters", "Snapshots:basename", "snap");
  check_string(file, "Parameters", "Hydro:CFL_condition", "0.1");
  check_string(file, "Parameters", "TimeIntegration:dt_max", "0.33333333333333331");
  check_string(file, "UnusedParameters", "Gravity:eta", "0.025");
  /* GravityScheme only with gravity; HydroScheme always (yt needs it). */
  CHECK(H5Lexists(file, "HydroScheme", H5P_DEFAULT) > 0);
  CHECK(H5Lexists(file, "GravityScheme", H5P_DEFAULT) == (c.dm > 0));
  if (c.gas > 0) {
    check_string(file, "HydroScheme", "Scheme", "Minimal SPH");
    check_string(file, "HydroScheme", "Kernel function", "Cubic spline");
    check_double(file, "HydroScheme", "Adiabatic index", 5.0 / 3.0);
    check_double(file, "HydroScheme", "Dimension", 3);
    check_group_links(file, "PartType0", "GasParticles", c.gas, FIELDS);
  }
  if (c.dm > 0) {
    check_double(file, "GravityScheme", "Opening angle", 0.5);
    check_string(file, "GravityScheme", "MAC", "geometric");
    check_group_links(file, "PartType1", "DMParticles", c.dm, DM_FIELDS);
  }
}

/* The per-dataset attributes of field f of `group` (as written), whose
 * stored form is `form`. */
static void check_field_attributes(hid_t file, const char *group, const struct io_field *f,
                                   const struct stored_form *form) {
  static const char *const exponent_names[UNIT_BASE_COUNT] = {
      "U_M exponent", "U_L exponent", "U_t exponent", "U_I exponent", "U_T exponent"};
  char path[64];
  snprintf(path, sizeof path, "%s/%s", group, f->name);
  io_check_text(f->name, form->name, __FILE__, __LINE__, "field name");
  for (int b = 0; b < UNIT_BASE_COUNT; b++)
    check_double(file, path, exponent_names[b], f->exponents[b]);
  check_double(file, path, "a-scale exponent", f->a_exponent);
  check_double(file, path, "h-scale exponent", 0.0);
  double cgs = 1.0;
  for (int b = 0; b < UNIT_BASE_COUNT; b++)
    cgs *= pow(units_base_cgs(&TEST_UNITS, b), f->exponents[b]);
  check_double(file, path,
               "Conversion factor to CGS (not including cosmological corrections)", cgs);
  check_double(file, path,
               "Conversion factor to physical CGS (including cosmological corrections)",
               cgs);
  check_string(file, path, "Expression for physical CGS units", form->expression);
  check_string(file, path, "Description", f->description);
  check_int(file, path, "Is Compressed", 0);
  check_string(file, path, "Lossy compression filter", "None");
  check_int(file, path, "Value stored as physical", 0);
  check_int(file, path, "Property can be converted to comoving", 1);
  CHECK(has_file_type(file, path, file_type_of(form->type)));
}

/* Every value of every field of n lattice particles. */
static void check_values(hid_t file, long long n) {
  struct test_particle *want = make_particles(n);
  double *x = malloc(3 * (size_t)n * sizeof *x);
  float *v = malloc(3 * (size_t)n * sizeof *v),
        *scalars = malloc((size_t)n * sizeof *scalars);
  long long *ids = malloc((size_t)n * sizeof *ids);
  CHECK(io_read_dataset(file, "PartType0/Coordinates", H5T_NATIVE_DOUBLE, x, n, 3) == 0);
  CHECK(io_read_dataset(file, "PartType0/Velocities", H5T_NATIVE_FLOAT, v, n, 3) == 0);
  CHECK(io_read_dataset(file, "PartType0/ParticleIDs", H5T_NATIVE_LLONG, ids, n, 1) == 0);
  long long wrong = 0;
  for (long long i = 0; i < n; i++) {
    for (int axis = 0; axis < 3; axis++)
      wrong += x[3 * i + axis] != want[i].x[axis] || v[3 * i + axis] != want[i].v[axis];
    wrong += ids[i] != want[i].id;
  }
  const size_t offsets[4] = {
      offsetof(struct test_particle, mass), offsetof(struct test_particle, h),
      offsetof(struct test_particle, u), offsetof(struct test_particle, rho)};
  const char *names[4] = {"PartType0/Masses", "PartType0/SmoothingLengths",
                          "PartType0/InternalEnergies", "PartType0/Densities"};
  for (int k = 0; k < 4; k++) {
    CHECK(io_read_dataset(file, names[k], H5T_NATIVE_FLOAT, scalars, n, 1) == 0);
    for (long long i = 0; i < n; i++)
      wrong += scalars[i] != *(const float *)((const char *)&want[i] + offsets[k]);
  }
  if (wrong) fprintf(stderr, "%lld values differ from what was written\n", wrong);
  CHECK(wrong == 0);
  free(ids), free(scalars), free(v), free(x), free(want);
}

/* Every value of every PartType1 field of n dark-matter particles. */
static void check_dm_values(hid_t file, long long n) {
  struct test_dm_particle *want = make_dm_particles(n);
  double *x = allocate_or_exit(3 * (size_t)n, sizeof *x);
  float *v = allocate_or_exit(3 * (size_t)n, sizeof *v),
        *scalars = allocate_or_exit((size_t)n, sizeof *scalars);
  long long *ids = allocate_or_exit((size_t)n, sizeof *ids);
  CHECK(io_read_dataset(file, "PartType1/Coordinates", H5T_NATIVE_DOUBLE, x, n, 3) == 0);
  CHECK(io_read_dataset(file, "PartType1/Velocities", H5T_NATIVE_FLOAT, v, n, 3) == 0);
  CHECK(io_read_dataset(file, "PartType1/ParticleIDs", H5T_NATIVE_LLONG, ids, n, 1) == 0);
  long long wrong = 0;
  for (long long i = 0; i < n; i++) {
    for (int axis = 0; axis < 3; axis++)
      wrong += x[3 * i + axis] != want[i].x[axis] || v[3 * i + axis] != want[i].v[axis];
    wrong += ids[i] != want[i].id;
  }
  const size_t offsets[3] = {offsetof(struct test_dm_particle, mass),
                             offsetof(struct test_dm_particle, softening),
                             offsetof(struct test_dm_particle, potential)};
  const char *names[3] = {"PartType1/Masses", "PartType1/Softenings",
                          "PartType1/Potentials"};
  for (int k = 0; k < 3; k++) {
    CHECK(io_read_dataset(file, names[k], H5T_NATIVE_FLOAT, scalars, n, 1) == 0);
    for (long long i = 0; i < n; i++)
      wrong += scalars[i] != *(const float *)((const char *)&want[i] + offsets[k]);
  }
  if (wrong)
    fprintf(stderr, "%lld dark-matter values differ from what was written\n", wrong);
  CHECK(wrong == 0);
  free(ids), free(scalars), free(v), free(x), free(want);
}

/* Each attribute's form: a fixed-length string or a 1-D array of numbers. */
static herr_t check_attribute_form(hid_t loc, const char *name, const H5A_info_t *info,
                                   void *count) {
  (void)info;
  hid_t attr = H5Aopen(loc, name, H5P_DEFAULT);
  hid_t type = H5Aget_type(attr), space = H5Aget_space(attr);
  const int ok = H5Tget_class(type) == H5T_STRING ? H5Tis_variable_str(type) == 0
                                                  : H5Sget_simple_extent_ndims(space) == 1;
  if (!ok) fprintf(stderr, "attribute %s has the wrong form\n", name);
  CHECK(ok);
  H5Sclose(space), H5Tclose(type), H5Aclose(attr);
  ++*(int *)count;
  return 0;
}

static int check_forms_of(hid_t file, const char *object) {
  int count = 0;
  hid_t o = H5Oopen(file, object, H5P_DEFAULT);
  CHECK(o >= 0);
  if (o >= 0)
    H5Aiterate2(o, H5_INDEX_NAME, H5_ITER_INC, NULL, check_attribute_form, &count);
  if (o >= 0) H5Oclose(o);
  return count;
}

/* The attributes of every dataset of `group`, whose forms are given. */
static int check_group_forms(hid_t file, const char *group, const struct stored_form *forms,
                             int count) {
  int attributes = 0;
  for (int f = 0; f < count; f++) {
    char path[64];
    snprintf(path, sizeof path, "%s/%s", group, forms[f].name);
    attributes += check_forms_of(file, path);
  }
  return attributes;
}

static void check_all_forms(hid_t file, struct counts c) {
  const char *groups[] = {"Header",
                          "Units",
                          "InternalCodeUnits",
                          "Cosmology",
                          "Policy",
                          "Parameters",
                          "UnusedParameters",
                          "HydroScheme",
                          "Code",
                          "SubgridScheme",
                          "PhysicalConstants/CGS",
                          "PhysicalConstants/InternalUnits",
                          "PartType0",
                          "PartType1"};
  int count = 0;
  for (size_t g = 0; g < sizeof groups / sizeof groups[0]; g++) {
    if (H5Lexists(file, groups[g], H5P_DEFAULT) > 0)
      count += check_forms_of(file, groups[g]);
  }
  if (c.gas > 0) count += check_group_forms(file, "PartType0", stored, FIELDS);
  if (c.dm > 0)
    count += check_forms_of(file, "GravityScheme") +
             check_group_forms(file, "PartType1", dm_stored, DM_FIELDS);
  CHECK(count > 100);
  /* The 9 groups above that are always there, UnusedParameters,
   * PhysicalConstants, RecordingTriggers, a particle group and its alias
   * per type, and GravityScheme with the dark matter; no Cells group
   * without a grid. */
  H5G_info_t root;
  CHECK(H5Gget_info(file, &root) >= 0 &&
        root.nlinks == 12 + 2 * (hsize_t)(c.gas > 0) + 3 * (hsize_t)(c.dm > 0));
  CHECK(H5Lexists(file, "Cells", H5P_DEFAULT) == 0);
}

static void check_snapshot(const char *path, struct counts c, double time) {
  hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  CHECK(file >= 0);
  if (file < 0) return;
  const struct test_particle p0 = {0};
  const struct test_dm_particle dm0 = {0};
  struct io_field fields[FIELDS], dm_fields[DM_FIELDS];
  make_fields(&p0, fields);
  make_dm_fields(&dm0, dm_fields);
  check_header(file, c, time);
  check_metadata(file, c);
  for (int f = 0; f < FIELDS && c.gas > 0; f++)
    check_field_attributes(file, "PartType0", &fields[f], &stored[f]);
  for (int f = 0; f < DM_FIELDS && c.dm > 0; f++)
    check_field_attributes(file, "PartType1", &dm_fields[f], &dm_stored[f]);
  CHECK(H5Lexists(file, "PartType0", H5P_DEFAULT) == (c.gas > 0));
  CHECK(H5Lexists(file, "PartType1", H5P_DEFAULT) == (c.dm > 0));
  check_all_forms(file, c);
  if (c.gas > 0) check_values(file, c.gas);
  if (c.dm > 0) check_dm_values(file, c.dm);
  H5Fclose(file);
}

/* The Time attribute of a snapshot, NAN when it cannot be read. */
static double snapshot_time(const char *path) {
  double time = NAN;
  hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file >= 0) io_read_numbers(file, "Header", "Time", H5T_NATIVE_DOUBLE, &time, 1);
  if (file >= 0) H5Fclose(file);
  return time;
}

/* ---- The tests ---------------------------------------------------------------- */

static void test_units(void) {
  const float density[UNIT_BASE_COUNT] = {1, -3, 0, 0, 0};
  const float velocity[UNIT_BASE_COUNT] = {0, 1, -1, 0, 0};
  CHECK_CLOSE(units_cgs_factor(&TEST_UNITS, density),
              1.98841e43 / pow(3.0856775814913673e21, 3), 1e-14);
  const struct unit_system mpc_myr = {1.98841e43, 3.0856775814913673e24, 3.15576e13, 1, 1};
  /* kpc/Gyr in Mpc/Myr: 1e-3 / 1e-3. */
  CHECK_CLOSE(units_conversion_factor(&TEST_UNITS, &mpc_myr, velocity), 1e-6, 1e-12);
  CHECK_CLOSE(units_conversion_factor(&mpc_myr, &TEST_UNITS, density), 1e-9, 1e-12);
  CHECK_TEXT(units_attribute_name(UNIT_TIME), "Unit time in cgs (U_t)");
  struct sph_error e = {""};
  const struct unit_system bad = {1, 0, 1, 1, 1};
  CHECK(units_check(&TEST_UNITS, "test", &e) == 0);
  CHECK(units_check(&bad, "bad units", &e) == -1);
  CHECK_CONTAINS(e.msg, "bad units: the length unit is 0");
}

static void test_round_trip(const char *dir) {
  char path[4096];
  struct sph_error e = {""};
  io_join(path, sizeof path, dir, "snap_0000.hdf5");
  CHECK(write_lattice(path, PARTICLES, 0.5, &e) == 0);
  if (e.msg[0]) fprintf(stderr, "unexpected error: %s\n", e.msg);
  check_snapshot(path, (struct counts){PARTICLES, 0}, 0.5);
  CHECK(io_count_entries(dir, 1) == 1); /* no temporary left */
  remove(path);
}

/* Gas and dark matter in one file; then dark matter alone (a gravity-only
 * run: no PartType0, no HydroScheme, Policy hydro 0). */
static void test_particle_types(const char *dir) {
  const struct counts cases[2] = {{PARTICLES, DM_PARTICLES}, {0, DM_PARTICLES}};
  for (int k = 0; k < 2; k++) {
    char path[4096];
    struct sph_error e = {""};
    io_join(path, sizeof path, dir, "types.hdf5");
    CHECK(write_particles(path, cases[k], 0.75, NULL, &e) == 0);
    if (e.msg[0]) fprintf(stderr, "unexpected error: %s\n", e.msg);
    check_snapshot(path, cases[k], 0.75);
    CHECK(io_count_entries(dir, 1) == 1);
    remove(path);
  }
}

/* A bare file name is written into the current directory. */
static void test_bare_name(const char *dir) {
  char old_dir[4096];
  struct sph_error e = {""};
  CHECK(getcwd(old_dir, sizeof old_dir) != NULL);
  CHECK(chdir(dir) == 0);
  CHECK(write_lattice("bare.hdf5", PARTICLES, 0.25, &e) == 0);
  if (e.msg[0]) fprintf(stderr, "unexpected error: %s\n", e.msg);
  CHECK(snapshot_time("bare.hdf5") == 0.25);
  CHECK(io_count_entries(".", 1) == 1);
  remove("bare.hdf5");
  CHECK(chdir(old_dir) == 0);
}

static void test_float_coordinates(const char *dir) {
  char path[4096];
  struct sph_error e = {""};
  struct test_particle *p = make_particles(PARTICLES);
  struct io_field fields[FIELDS];
  make_fields(p, fields);
  fields[0].type = IO_FLOAT;
  fields[0].data = p->x_float;
  const struct snapshot_header h = make_header(0, 0.0);
  const struct io_particle_group gas = {0, PARTICLES, fields, FIELDS};
  CHECK(snapshot_write(io_join(path, sizeof path, dir, "float.hdf5"), &h, &gas, 1, &e) ==
        0);
  hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  double *x = malloc(3 * PARTICLES * sizeof *x);
  CHECK(has_file_type(file, "PartType0/Coordinates", H5T_IEEE_F64LE));
  CHECK(io_read_dataset(file, "PartType0/Coordinates", H5T_NATIVE_DOUBLE, x, PARTICLES,
                        3) == 0);
  int wrong = 0;
  for (int i = 0; i < 3 * PARTICLES; i++)
    wrong += x[i] != (double)p[i / 3].x_float[i % 3];
  CHECK(wrong == 0);
  H5Fclose(file);
  free(x), free(p);
  remove(path);
}

static void test_many_blocks(const char *dir) {
  char path[4096];
  struct sph_error e = {""};
  io_join(path, sizeof path, dir, "many.hdf5");
  CHECK(write_lattice(path, MANY_PARTICLES, 1.0, &e) == 0);
  hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  check_values(file, MANY_PARTICLES);
  H5Fclose(file);
  remove(path);
}

/* A write that must fail before creating anything, with a message holding
 * `part`. */
static void expect_groups_rejected(const char *dir, const struct snapshot_header *h,
                                   const struct io_particle_group *groups, int count,
                                   const char *part) {
  char path[4096];
  struct sph_error e = {""};
  io_join(path, sizeof path, dir, "rejected.hdf5");
  CHECK(snapshot_write(path, h, groups, count, &e) == -1);
  CHECK_CONTAINS(e.msg, path);
  CHECK_CONTAINS(e.msg, part);
  CHECK(strchr(e.msg, '\n') == NULL);
  CHECK(io_count_entries(dir, 0) == 0);
}

/* expect_groups_rejected for a gas group of PARTICLES with these fields. */
static void expect_rejected(const char *dir, const struct snapshot_header *h,
                            const struct io_field *fields, int count, const char *part) {
  const struct io_particle_group gas = {0, PARTICLES, fields, count};
  expect_groups_rejected(dir, h, &gas, 1, part);
}

/* Groups that are wrong as a whole: no group, a type out of range or twice,
 * a negative count, a dark-matter group without Coordinates. */
static void test_bad_groups(const char *dir) {
  struct test_particle *p = make_particles(PARTICLES);
  struct test_dm_particle *dm = make_dm_particles(DM_PARTICLES);
  struct io_field f[FIELDS], dm_f[DM_FIELDS];
  make_fields(p, f);
  make_dm_fields(dm, dm_f);
  const struct snapshot_header h = make_header(1, 0.0);
  struct io_particle_group g[2] = {{0, PARTICLES, f, FIELDS},
                                   {1, DM_PARTICLES, dm_f, DM_FIELDS}};
  expect_groups_rejected(dir, &h, g, 0, "no particle groups given");
  g[1].type = 7;
  expect_groups_rejected(dir, &h, g, 2, "particle type 7 given (0 to 6 allowed)");
  g[1].type = 0;
  expect_groups_rejected(dir, &h, g, 2, "particle type 0 is given twice");
  g[1] = (struct io_particle_group){1, -3, dm_f, DM_FIELDS};
  expect_groups_rejected(dir, &h, g, 2, "PartType1: -3 particles");
  g[1] = (struct io_particle_group){1, DM_PARTICLES, dm_f + 1, DM_FIELDS - 1};
  expect_groups_rejected(dir, &h, g, 2, "PartType1: no Coordinates field given");
  dm_f[4].stride = 2;
  g[1] = (struct io_particle_group){1, DM_PARTICLES, dm_f, DM_FIELDS};
  expect_groups_rejected(dir, &h, g, 2, "PartType1: field Softenings has stride 2");
  free(dm);
  free(p);
}

static void test_bad_input(const char *dir) {
  struct test_particle *p = make_particles(PARTICLES);
  struct io_field f[FIELDS];
  struct snapshot_header h = make_header(0, 0.0);
  make_fields(p, f);
  expect_rejected(dir, &h, f + 1, FIELDS - 1, "PartType0: no Coordinates field");
  f[3].components = 2;
  expect_rejected(dir, &h, f, FIELDS, "PartType0: field SmoothingLengths has 2 components");
  make_fields(p, f);
  f[2].name = "Velocities";
  expect_rejected(dir, &h, f, FIELDS, "field Velocities is given twice");
  make_fields(p, f);
  f[0].type = IO_INT64;
  expect_rejected(dir, &h, f, FIELDS, "Coordinates must have 3 float or double");
  make_fields(p, f);
  f[1].stride = 4;
  expect_rejected(dir, &h, f, FIELDS, "field Velocities has stride 4");
  make_fields(p, f);
  f[4].data = NULL;
  expect_rejected(dir, &h, f, FIELDS, "field InternalEnergies has no data");
  h.box[1] = -1.0;
  expect_rejected(dir, &h, f, FIELDS, "BoxSize[1] is -1");
  h = make_header(0, 0.0);
  h.units = NULL;
  expect_rejected(dir, &h, f, FIELDS, "no unit system");
  free(p);
}

/* A header whose new parts are wrong: policy bits SWIFT's list has but
 * swiftsph cannot set, a time base, an initial mass, a constant, a grid. */
static void test_bad_description(const char *dir) {
  struct test_particle *p = make_particles(PARTICLES);
  struct io_field f[FIELDS];
  make_fields(p, f);
  struct snapshot_header h = make_header(0, 0.0);
  h.policies |= 1u << 10; /* cosmological integration */
  expect_rejected(dir, &h, f, FIELDS, "unknown policy bits 0x400");
  h = make_header(0, 0.0);
  h.time_base = -1.0;
  expect_rejected(dir, &h, f, FIELDS, "the time base is -1");
  h = make_header(0, 0.0);
  h.initial_mass[3] = NAN;
  expect_rejected(dir, &h, f, FIELDS, "InitialMassTable[3] is nan");
  h = make_header(0, 0.0);
  const struct io_constant bad_constant = {"G", INFINITY, {0}};
  h.constants = &bad_constant;
  h.constant_count = 1;
  expect_rejected(dir, &h, f, FIELDS, "physical constant G is inf");
  struct snapshot_cells grid = GRID;
  h = make_header(0, 0.0);
  h.cells = &grid;
  grid.cdim[2] = 0;
  expect_rejected(dir, &h, f, FIELDS, "the cell grid has 0 cells along axis 2");
  grid = GRID;
  grid.width[0] = -1.0;
  expect_rejected(dir, &h, f, FIELDS, "the cell width along axis 0 is -1");
  grid = GRID;
  grid.cdim[0] = grid.cdim[1] = grid.cdim[2] = 2000;
  expect_rejected(dir, &h, f, FIELDS, "the cell grid has more than");
  free(p);
}

static void test_missing_directory(const char *dir) {
  char path[4096];
  struct sph_error e = {""};
  io_join(path, sizeof path, dir, "missing/snap.hdf5");
  CHECK(write_lattice(path, PARTICLES, 0.0, &e) == -1);
  CHECK_CONTAINS(e.msg, path);
  CHECK_CONTAINS(e.msg, "No such file or directory");
  CHECK(io_count_entries(dir, 0) == 0);
}

/* A file-size limit far below the snapshot's size makes the kernel refuse
 * the writes half-way (SIGXFSZ ignored, so write() fails with EFBIG). */
static int write_with_size_limit(const char *path, rlim_t limit, struct sph_error *e) {
  struct rlimit saved;
  getrlimit(RLIMIT_FSIZE, &saved);
  struct rlimit small = saved;
  small.rlim_cur = limit;
  void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
  CHECK(setrlimit(RLIMIT_FSIZE, &small) == 0);
  const int status = write_lattice(path, MANY_PARTICLES, 2.0, e);
  CHECK(setrlimit(RLIMIT_FSIZE, &saved) == 0);
  signal(SIGXFSZ, old_handler);
  return status;
}

static void test_failure_keeps_old_file(const char *dir) {
  char path[4096];
  struct sph_error e = {""};
  io_join(path, sizeof path, dir, "snap.hdf5");
  CHECK(write_lattice(path, PARTICLES, 1.0, &e) == 0);
  CHECK(write_with_size_limit(path, 256 * 1024, &e) == -1);
  CHECK_CONTAINS(e.msg, path);
  CHECK_CONTAINS(e.msg, "File too large"); /* EFBIG, from the failed write() */
  CHECK(strchr(e.msg, '\n') == NULL);
  CHECK(snapshot_time(path) == 1.0);    /* the old file, intact */
  CHECK(io_count_entries(dir, 1) == 1); /* and no temporary */
  CHECK(write_lattice(path, PARTICLES, 3.0, &e) == 0);
  CHECK(snapshot_time(path) == 3.0);
  check_snapshot(path, (struct counts){PARTICLES, 0}, 3.0);
  CHECK(io_count_entries(dir, 1) == 1);
  remove(path);
}

/* The demonstration snapshot: both lattices, or only the dark matter, in
 * the order of GRID's cells (readers_check.py loads regions of it). */
static int write_demo(const char *path, int with_gas) {
  struct sph_error e = {""};
  const struct counts c = {with_gas ? PARTICLES : 0, DM_PARTICLES};
  if (write_particles(path, c, 0.5, &GRID, &e) == 0) return 0;
  fprintf(stderr, "test_snapshot: %s\n", e.msg);
  return 1;
}

int main(int argc, char **argv) {
  if (argc == 3 && strcmp(argv[1], "--write") == 0) return write_demo(argv[2], 1);
  if (argc == 3 && strcmp(argv[1], "--write-dm-only") == 0) return write_demo(argv[2], 0);
  char dir[4096];
  io_make_scratch_dir(dir, sizeof dir);
  test_units();
  test_bad_input(dir);
  test_bad_description(dir);
  test_bad_groups(dir);
  test_missing_directory(dir);
  test_round_trip(dir);
  test_particle_types(dir);
  test_bare_name(dir);
  test_float_coordinates(dir);
  test_many_blocks(dir);
  test_failure_keeps_old_file(dir);
  io_remove_scratch_dir(dir);
  return io_test_status();
}
