/* snapshot_metadata.c - the snapshot's metadata groups, as SWIFT writes
 * them, with swiftsph's values (docs/swiftsph/snapshots.md lists them and
 * which reader uses what).
 *
 * Where a group describes physics that swiftsph does not have (cosmology,
 * subgrid models, recording triggers) it is still written, with the values
 * SWIFT writes for a run without that physics: readers open these groups
 * unconditionally. */
#define _POSIX_C_SOURCE 200809L

#include "io/snapshot_internal.h"

#include "io/build_info.h"

#include <fftw3.h>
#include <metis.h>
#include <mpi.h>
#include <quicksched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const char PERIODIC_PARAMETER[] = "InitialConditions:periodic";

/* SWIFT's names of its particle types and the aliases it links to their
 * groups (GasParticles -> PartType0). */
static const char *const type_names[SNAPSHOT_PARTICLE_TYPES] = {
    "Gas", "DM", "DMBackground", "Sink", "Stars", "BH", "Neutrino"};

const char *snapshot_type_name(int type) {
  return type >= 0 && type < SNAPSHOT_PARTICLE_TYPES ? type_names[type] : "";
}

/* ---- Header ----------------------------------------------------------------- */

/* Each group's count under its type, 0 for the others.  Gadget's
 * convention: NumPart_Total holds the low 32 bits of each count and
 * NumPart_Total_HighWord the rest; TotalNumberOfParticles (SWIFT's) all. */
static void write_particle_counts(struct h5_status *s, hid_t header,
                                  const struct io_particle_group *groups, int count) {
  enum { TYPES = SNAPSHOT_PARTICLE_TYPES };
  long long total[TYPES] = {0};
  unsigned low[TYPES] = {0}, high[TYPES] = {0};
  int can_have[TYPES] = {0};
  for (int i = 0; i < count; i++) {
    const int type = groups[i].type;
    total[type] = groups[i].count;
    low[type] = (unsigned)(groups[i].count & 0xffffffffLL);
    high[type] = (unsigned)(groups[i].count >> 32);
    can_have[type] = 1;
  }
  h5u_write_numbers(s, header, "NumPart_ThisFile", H5T_STD_I64LE, H5T_NATIVE_LLONG, total,
                    TYPES);
  h5u_write_numbers(s, header, "NumPart_Total", H5T_STD_U32LE, H5T_NATIVE_UINT, low, TYPES);
  h5u_write_numbers(s, header, "NumPart_Total_HighWord", H5T_STD_U32LE, H5T_NATIVE_UINT,
                    high, TYPES);
  h5u_write_numbers(s, header, "TotalNumberOfParticles", H5T_STD_I64LE, H5T_NATIVE_LLONG,
                    total, TYPES);
  h5u_write_numbers(s, header, "CanHaveTypes", H5T_STD_I32LE, H5T_NATIVE_INT, can_have,
                    TYPES);
}

/* In the form swiftsimio parses ("%H:%M:%S %Y-%m-%d %Z"), in UTC so that it
 * does not depend on the machine's time zone. */
static void write_snapshot_date(struct h5_status *s, hid_t header) {
  char date[64] = "";
  const time_t now = time(NULL);
  struct tm utc;
  if (gmtime_r(&now, &utc)) strftime(date, sizeof date, "%H:%M:%S %Y-%m-%d UTC", &utc);
  h5u_write_string(s, header, "SnapshotDate", date);
}

/* The machine the file was written on. */
static void write_system(struct h5_status *s, hid_t header) {
  char host[256] = "";
  if (gethostname(host, sizeof host - 1) != 0) snprintf(host, sizeof host, "unknown");
  h5u_write_string(s, header, "System", host);
}

static void write_type_names(struct h5_status *s, hid_t header) {
  enum { WIDTH = 32 };
  char names[SNAPSHOT_PARTICLE_TYPES][WIDTH] = {{0}};
  for (int type = 0; type < SNAPSHOT_PARTICLE_TYPES; type++)
    snprintf(names[type], WIDTH, "%s", type_names[type]);
  h5u_write_int(s, header, "NumPartTypes", SNAPSHOT_PARTICLE_TYPES);
  h5u_write_text_dataset(s, header, "PartTypeNames", names[0], SNAPSHOT_PARTICLE_TYPES,
                         WIDTH);
}

/* The time line: swiftsph's runs are not cosmological, so their tick is in
 * time (TimeBase_dt) and the scale factor stays 1. */
static void write_time(struct h5_status *s, hid_t header, const struct snapshot_header *h) {
  h5u_write_double(s, header, "Time", h->time);
  h5u_write_double(s, header, "Redshift", 0.0);
  h5u_write_double(s, header, "Scale-factor", 1.0);
  h5u_write_double(s, header, "TimeBase_dt", h->time_base);
  h5u_write_double(s, header, "TimeBase_dloga", 0.0);
}

/* One file holds everything: no sub-files, no virtual file over them. */
static void write_file_layout(struct h5_status *s, hid_t header) {
  h5u_write_int(s, header, "NumFilesPerSnapshot", 1);
  h5u_write_int(s, header, "ThisFile", 0);
  h5u_write_int(s, header, "Virtual", 0);
  h5u_write_string(s, header, "OutputType", "FullVolume");
  /* SWIFT's name of the output selection in use: swiftsph has none. */
  h5u_write_string(s, header, "SelectOutput", "Default");
}

static void write_header_group(struct h5_status *s, hid_t file,
                               const struct snapshot_header *h,
                               const struct io_particle_group *groups, int group_count) {
  hid_t header = h5u_create_group(s, file, "Header");
  if (header < 0) return;
  const double mass_table[SNAPSHOT_PARTICLE_TYPES] = {0};
  const unsigned entropy_flags[SNAPSHOT_PARTICLE_TYPES] = {0};
  const double shift[3] = {0}; /* swiftsph never shifts the initial conditions */
  h5u_write_numbers(s, header, "BoxSize", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, h->box, 3);
  h5u_write_int(s, header, "Dimension", 3);
  write_time(s, header, h);
  /* yt picks its SWIFT reader (not its GADGET one) by this attribute. */
  h5u_write_string(s, header, "Code", "SWIFT");
  h5u_write_string(s, header, "RunName", h->run_name);
  write_system(s, header);
  write_snapshot_date(s, header);
  h5u_write_numbers(s, header, "Shift", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, shift, 3);
  write_particle_counts(s, header, groups, group_count);
  h5u_write_numbers(s, header, "MassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, mass_table,
                    SNAPSHOT_PARTICLE_TYPES);
  h5u_write_numbers(s, header, "InitialMassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                    h->initial_mass, SNAPSHOT_PARTICLE_TYPES);
  /* The gas carries internal energies, not entropies. */
  h5u_write_numbers(s, header, "Flag_Entropy_ICs", H5T_STD_U32LE, H5T_NATIVE_UINT,
                    entropy_flags, SNAPSHOT_PARTICLE_TYPES);
  write_file_layout(s, header);
  write_type_names(s, header);
  H5Gclose(header);
}

/* ---- Units, Code ------------------------------------------------------------- */

static void write_units_group(struct h5_status *s, hid_t file, const char *name,
                              const struct unit_system *u) {
  hid_t group = h5u_create_group(s, file, name);
  if (group < 0) return;
  for (int b = 0; b < UNIT_BASE_COUNT; b++)
    h5u_write_double(s, group, units_attribute_name(b), units_base_cgs(u, b));
  H5Gclose(group);
}

/* The first line of MPI_Get_library_version, as SWIFT writes it. */
static void mpi_library(char *text, size_t size) {
  char version[MPI_MAX_LIBRARY_VERSION_STRING];
  int length = 0;
  MPI_Get_library_version(version, &length);
  version[strcspn(version, "\n")] = '\0';
  snprintf(text, size, "%s", version);
}

/* The libraries linked in, in SWIFT's names. */
static void write_libraries(struct h5_status *s, hid_t code) {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  char hdf5_version[32];
  snprintf(hdf5_version, sizeof hdf5_version, "%u.%u.%u", major, minor, release);
  h5u_write_string(s, code, "HDF5 library version", hdf5_version);
  h5u_write_string(s, code, "FFTW library version", fftw_version);
  h5u_write_string(s, code, "libquicksched version", qsched_version());
  char text[MPI_MAX_LIBRARY_VERSION_STRING];
  mpi_library(text, sizeof text);
  h5u_write_string(s, code, "MPI library", text);
  snprintf(text, sizeof text, "%d.%d.%d", METIS_VER_MAJOR, METIS_VER_MINOR,
           METIS_VER_SUBMINOR);
  h5u_write_string(s, code, "METIS library version", text);
}

/* swiftsimio refuses a file whose Code/Code is not "SWIFT", and SWIFT's
 * scripts print Git Revision: the file says SWIFT because it follows
 * SWIFT's layout, Program and Program description say who wrote it, and
 * every other attribute describes swiftsph's own build. */
static void write_code_group(struct h5_status *s, hid_t file) {
  hid_t code = h5u_create_group(s, file, "Code");
  if (code < 0) return;
  const struct build_info *b = build_info();
  h5u_write_string(s, code, "Code", "SWIFT");
  h5u_write_string(s, code, "Program", "swiftsph");
  h5u_write_string(s, code, "Program description",
                   "swiftsph, not SWIFT: SPH and gravity on the libquicksched task "
                   "library, writing SWIFT's snapshot layout");
  h5u_write_string(s, code, "Code Version", b->version);
  h5u_write_string(s, code, "Git Revision", b->git_revision);
  h5u_write_string(s, code, "Git Branch", b->git_branch);
  h5u_write_string(s, code, "Git Date", b->git_date);
  h5u_write_string(s, code, "Compiler Name", b->compiler_name);
  h5u_write_string(s, code, "Compiler Version", b->compiler_version);
  h5u_write_string(s, code, "CFLAGS", b->cflags);
  h5u_write_string(s, code, "Configuration options", b->configuration);
  write_libraries(s, code);
  H5Gclose(code);
}

/* ---- Cosmology, Policy --------------------------------------------------------- */

/* SWIFT's cosmological model attributes, with the values SWIFT writes when
 * there is no cosmology: a = 1 throughout, no expansion (every density,
 * rate and age 0), h = 1 and w = -1 so that factors of them are neutral.
 * "Cosmological run" 0 is what the readers go by. */
static void write_cosmology_group(struct h5_status *s, hid_t file) {
  static const char *const zeros[] = {
      "Critical density [internal units]",
      "Critical density at redshift zero [internal units]",
      "H [internal units]",
      "H0 [internal units]",
      "Hubble time [internal units]",
      "Lookback time [internal units]",
      "Mean baryonic density [internal units]",
      "Mean matter density [internal units]",
      "N_eff",
      "N_ur",
      "Omega_b",
      "Omega_cdm",
      "Omega_g",
      "Omega_k",
      "Omega_lambda",
      "Omega_m",
      "Omega_nu",
      "Omega_nu_0",
      "Omega_r",
      "Omega_ur",
      "Redshift",
      "T_CMB_0 [K]",
      "T_CMB_0 [internal units]",
      "T_nu_0 [eV]",
      "T_nu_0 [internal units]",
      "Universe age [internal units]",
      "Virial overdensity (BN98)",
      "deg_nu_tot",
      "time_beg [internal units]",
      "time_end [internal units]",
      "w_0",
      "w_a"};
  static const char *const ones[] = {"Scale-factor", "a_beg", "a_end", "h"};
  hid_t cosmology = h5u_create_group(s, file, "Cosmology");
  if (cosmology < 0) return;
  h5u_write_int(s, cosmology, "Cosmological run", 0);
  h5u_write_int(s, cosmology, "N_nu", 0);
  for (size_t i = 0; i < sizeof zeros / sizeof zeros[0]; i++)
    h5u_write_double(s, cosmology, zeros[i], 0.0);
  for (size_t i = 0; i < sizeof ones / sizeof ones[0]; i++)
    h5u_write_double(s, cosmology, ones[i], 1.0);
  h5u_write_double(s, cosmology, "w", -1.0);
  H5Gclose(cosmology);
}

/* SWIFT's engine policies in the order of their bits; pynbody and yt read
 * "cosmological integration" (without it pynbody takes the file for
 * GADGET's, with GADGET's units). */
static const char *const policy_names[] = {
    "rand",         "steal",
    "keep",         "block",
    "cpu tight",    "mpi",
    "numa affinity", "hydro",
    "self gravity", "external gravity",
    "cosmological integration", "drift everything",
    "reconstruct multi-poles", "temperature",
    "cooling",      "stars",
    "structure finding", "star formation",
    "feedback",     "black holes",
    "fof search",   "time-step limiter",
    "time-step sync", "csds",
    "line of sight", "sink",
    "rt",           "power spectra",
    "moving mesh",  "moving mesh hydro",
    "no_io"};

static void write_policy_group(struct h5_status *s, hid_t file, unsigned policies) {
  hid_t policy = h5u_create_group(s, file, "Policy");
  if (policy < 0) return;
  for (unsigned bit = 0; bit < sizeof policy_names / sizeof policy_names[0]; bit++)
    h5u_write_int(s, policy, policy_names[bit], (policies >> bit) & 1u);
  H5Gclose(policy);
}

/* ---- Parameters, constants ------------------------------------------------------ */

/* The shortest of %.15g and %.17g that reads back as the same double. */
static const char *format_number(double x, char *buf, size_t size) {
  snprintf(buf, size, "%.15g", x);
  if (strtod(buf, NULL) != x) snprintf(buf, size, "%.17g", x);
  return buf;
}

/* Parameters as strings, numbers formatted to read back exactly. */
static void write_parameter_list(struct h5_status *s, hid_t group,
                                 const struct io_attribute *list, int count) {
  for (int i = 0; i < count; i++) {
    const struct io_attribute *p = &list[i];
    char number[32];
    if (strcmp(p->name, PERIODIC_PARAMETER) == 0) continue; /* see below */
    h5u_write_string(s, group, p->name,
                     p->text ? p->text : format_number(p->number, number, sizeof number));
  }
}

static void write_parameters_groups(struct h5_status *s, hid_t file,
                                    const struct snapshot_header *h) {
  hid_t used = h5u_create_group(s, file, "Parameters");
  if (used < 0) return;
  write_parameter_list(s, used, h->parameters, h->parameter_count);
  /* Always, as "0" or "1": yt needs it and parses it with int(). */
  h5u_write_string(s, used, PERIODIC_PARAMETER, h->periodic ? "1" : "0");
  H5Gclose(used);
  hid_t unused = h5u_create_group(s, file, "UnusedParameters");
  if (unused < 0) return;
  write_parameter_list(s, unused, h->unused_parameters, h->unused_parameter_count);
  H5Gclose(unused);
}

static void write_constants_group(struct h5_status *s, hid_t file,
                                  const struct snapshot_header *h) {
  hid_t constants = h5u_create_group(s, file, "PhysicalConstants");
  if (constants < 0) return;
  hid_t cgs = h5u_create_group(s, constants, "CGS");
  hid_t internal = h5u_create_group(s, constants, "InternalUnits");
  for (int i = 0; i < h->constant_count; i++) {
    const struct io_constant *c = &h->constants[i];
    h5u_write_double(s, cgs, c->name, c->cgs);
    h5u_write_double(s, internal, c->name,
                     c->cgs / units_cgs_factor(h->units, c->exponents));
  }
  if (internal >= 0) H5Gclose(internal);
  if (cgs >= 0) H5Gclose(cgs);
  H5Gclose(constants);
}

/* ---- Scheme groups ---------------------------------------------------------------- */

/* A group whose attributes are the given list, numbers as doubles. */
static void write_attribute_group(struct h5_status *s, hid_t file, const char *name,
                                  const struct io_attribute *list, int count) {
  hid_t group = h5u_create_group(s, file, name);
  if (group < 0) return;
  for (int i = 0; i < count; i++) {
    if (list[i].text)
      h5u_write_string(s, group, list[i].name, list[i].text);
    else
      h5u_write_double(s, group, list[i].name, list[i].number);
  }
  H5Gclose(group);
}

/* swiftsph has none of SWIFT's subgrid models. */
static void write_subgrid_group(struct h5_status *s, hid_t file) {
  static const char *const models[] = {"Chemistry Model", "Cooling Model", "Entropy floor",
                                       "Feedback Model", "Tracers"};
  hid_t subgrid = h5u_create_group(s, file, "SubgridScheme");
  if (subgrid < 0) return;
  for (size_t i = 0; i < sizeof models / sizeof models[0]; i++)
    h5u_write_string(s, subgrid, models[i], "None");
  hid_t columns = h5u_create_group(s, subgrid, "NamedColumns");
  if (columns >= 0) H5Gclose(columns);
  H5Gclose(subgrid);
}

/* SWIFT's snapshot triggers: swiftsph has none, so the group is empty. */
static void write_recording_triggers(struct h5_status *s, hid_t file) {
  hid_t triggers = h5u_create_group(s, file, "RecordingTriggers");
  if (triggers >= 0) H5Gclose(triggers);
}

/* ---- Aliases ------------------------------------------------------------------------- */

/* SWIFT's soft links GasParticles -> /PartType0, DMParticles -> /PartType1,
 * ... for the groups written (a link may precede its target). */
static void write_aliases(struct h5_status *s, hid_t file,
                          const struct io_particle_group *groups, int count) {
  for (int i = 0; i < count && !s->failed; i++) {
    char target[32], alias[64];
    snprintf(target, sizeof target, "/PartType%d", groups[i].type);
    snprintf(alias, sizeof alias, "%sParticles", type_names[groups[i].type]);
    if (H5Lcreate_soft(target, file, alias, H5P_DEFAULT, H5P_DEFAULT) < 0)
      h5u_fail(s, "cannot link %s to %s", alias, target);
  }
}

void snapshot_write_metadata(struct h5_status *s, hid_t file,
                             const struct snapshot_header *h,
                             const struct io_particle_group *groups, int group_count) {
  write_header_group(s, file, h, groups, group_count);
  /* Values are stored in the internal units, so both groups are the same. */
  write_units_group(s, file, "Units", h->units);
  write_units_group(s, file, "InternalCodeUnits", h->units);
  write_code_group(s, file);
  write_cosmology_group(s, file);
  write_policy_group(s, file, h->policies);
  write_parameters_groups(s, file, h);
  write_constants_group(s, file, h);
  write_recording_triggers(s, file);
  /* yt reads HydroScheme even from a file without gas. */
  write_attribute_group(s, file, "HydroScheme", h->hydro_scheme, h->hydro_scheme_count);
  if (h->policies & SNAPSHOT_POLICY_SELF_GRAVITY)
    write_attribute_group(s, file, "GravityScheme", h->gravity_scheme,
                          h->gravity_scheme_count);
  write_subgrid_group(s, file);
  write_aliases(s, file, groups, group_count);
}
