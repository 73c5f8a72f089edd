/* ic_read.c - the IC reader (see ic_read.h).
 *
 * ic_read checks that the file exists and is HDF5, reads the Header (box,
 * particle counts per type, mass table), then for each type the file holds
 * (gas, dark matter) reads its group's datasets straight into arrays after
 * checking each dataset's type and shape (HDF5 converts float to double,
 * int32 to int64 and so on while reading), converts to internal units when
 * the file has a Units group, and checks every particle's values.  The
 * arrays belong to the reader until everything has passed and are then
 * handed to the caller's struct; any failure frees them. */
#define _POSIX_C_SOURCE 200809L

#include "io/ic_read.h"

#include "io/hdf5_util.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* Room for the per-type arrays of the Header (Gadget has 6 types, SWIFT 7). */
enum { MAX_TYPES = 16 };

/* The Header's indices of the types read. */
enum { GAS_TYPE = 0, DARK_MATTER_TYPE = 1 };

/* The exponents (enum unit_base order) of the quantities read. */
static const float LENGTH[UNIT_BASE_COUNT] = {0, 1, 0, 0, 0};
static const float VELOCITY[UNIT_BASE_COUNT] = {0, 1, -1, 0, 0};
static const float MASS[UNIT_BASE_COUNT] = {1, 0, 0, 0, 0};
static const float SPECIFIC_ENERGY[UNIT_BASE_COUNT] = {0, 2, -2, 0, 0};

/* One particle type of the file and the datasets every type has. */
struct particle_type {
  const char *group;  /* "PartType0", "PartType1" */
  int type;           /* its index in the Header's arrays */
  long long count;    /* from the Header; 0: the group is not read */
  double table_mass;  /* MassTable[type], 0 when absent */
  long long first_id; /* the ID of particle 0 when the file has no IDs */
  double *positions;
  float *velocities;
  float *masses;
  long long *ids;
};

struct ic_reader {
  struct h5_status s;
  hid_t file;
  double box[3];
  struct particle_type gas, dark_matter;
  float *internal_energies; /* gas only */
  float *smoothing_lengths; /* gas only; NULL when the file has none */
  int converted;            /* values were converted from the file's Units */
};

/* One dataset of a particle group: its name, values per particle, the type
 * it is read as, and whether it must be there and must hold integers. */
struct dataset_spec {
  const char *name;
  int components;
  hid_t memory_type;
  int required;
  int integers_only;
};

/* ---- The file and its Header ---------------------------------------------- */

static int check_file(struct ic_reader *r) {
  struct stat st;
  if (stat(r->s.path, &st) != 0) return h5u_fail(&r->s, "%s", strerror(errno));
  if (S_ISDIR(st.st_mode)) return h5u_fail(&r->s, "is a directory");
  if (H5Fis_hdf5(r->s.path) <= 0) return h5u_fail(&r->s, "not an HDF5 file");
  return 0;
}

static hid_t open_group(struct ic_reader *r, const char *name) {
  if (H5Lexists(r->file, name, H5P_DEFAULT) <= 0) {
    h5u_fail(&r->s, "no group %s", name);
    return H5I_INVALID_HID;
  }
  hid_t group = H5Gopen2(r->file, name, H5P_DEFAULT);
  if (group < 0) h5u_fail(&r->s, "%s is not a group", name);
  return group;
}

/* Reads attribute `name` of group `where` (at most max values); returns its
 * number of values, 0 when it is absent, -1 (recorded) when unreadable. */
static int read_numbers(struct ic_reader *r, hid_t group, const char *where,
                        const char *name, hid_t type, void *out, int max) {
  const int n = h5u_read_numbers(group, name, type, out, max);
  if (n < 0) return h5u_fail(&r->s, "%s/%s is not a number or cannot be read", where, name);
  if (n > max)
    return h5u_fail(&r->s, "%s/%s has %d values, more than the %d expected", where, name, n,
                    max);
  return n;
}

static int read_box(struct ic_reader *r, hid_t header) {
  double values[3];
  const int n = read_numbers(r, header, "Header", "BoxSize", H5T_NATIVE_DOUBLE, values, 3);
  if (n < 0) return -1;
  if (n == 0) return h5u_fail(&r->s, "no attribute Header/BoxSize");
  if (n != 1 && n != 3)
    return h5u_fail(&r->s, "Header/BoxSize has %d values; 1 or 3 expected", n);
  for (int axis = 0; axis < 3; axis++) {
    r->box[axis] = values[n == 1 ? 0 : axis];
    if (!isfinite(r->box[axis]) || r->box[axis] <= 0.0)
      return h5u_fail(&r->s, "Header/BoxSize[%d] is %g; it must be finite and positive",
                      axis, r->box[axis]);
  }
  return 0;
}

/* counts[type] plus high[type] as its high 32 bits (Gadget's convention),
 * into *total; a negative count or a high word that would overflow is an
 * error. */
static int combine_count(struct ic_reader *r, const char *name, int type,
                         const long long *counts, const long long *high,
                         long long *total) {
  if (counts[type] < 0)
    return h5u_fail(&r->s, "Header/%s[%d] is %lld", name, type, counts[type]);
  if (high[type] < 0 || high[type] >= (1LL << 31))
    return h5u_fail(&r->s, "Header/NumPart_Total_HighWord[%d] is %lld", type, high[type]);
  *total = counts[type] + high[type] * (1LL << 32);
  return 0;
}

/* NumPart_Total (with NumPart_Total_HighWord) or else NumPart_ThisFile:
 * the counts of gas and dark matter.  Other types are refused rather than
 * dropped: their mass would silently be missing from the run. */
static int read_particle_counts(struct ic_reader *r, hid_t header) {
  long long counts[MAX_TYPES] = {0}, high[MAX_TYPES] = {0}, total[MAX_TYPES] = {0};
  const char *name = "NumPart_Total";
  int n = read_numbers(r, header, "Header", name, H5T_NATIVE_LLONG, counts, MAX_TYPES);
  if (n > 0 && read_numbers(r, header, "Header", "NumPart_Total_HighWord", H5T_NATIVE_LLONG,
                            high, MAX_TYPES) < 0)
    return -1;
  if (n == 0) {
    name = "NumPart_ThisFile";
    n = read_numbers(r, header, "Header", name, H5T_NATIVE_LLONG, counts, MAX_TYPES);
  }
  if (n < 0) return -1;
  if (n == 0)
    return h5u_fail(&r->s, "no attribute Header/NumPart_Total or NumPart_ThisFile");
  for (int type = 0; type < n; type++) {
    if (combine_count(r, name, type, counts, high, &total[type]) < 0) return -1;
    if (type > DARK_MATTER_TYPE && total[type] != 0)
      return h5u_fail(&r->s,
                      "Header/%s[%d] is %lld: swiftsph reads only gas (PartType0) and "
                      "dark matter (PartType1)",
                      name, type, total[type]);
  }
  r->gas.count = total[GAS_TYPE];
  r->dark_matter.count = total[DARK_MATTER_TYPE];
  if (r->gas.count == 0 && r->dark_matter.count == 0)
    return h5u_fail(&r->s,
                    "Header/%s is 0 for types 0 and 1: no gas (PartType0) and no dark "
                    "matter (PartType1) particles",
                    name);
  return 0;
}

/* Multi-file ICs and entropy instead of internal energy are not read; both
 * attributes are optional. */
static int check_header_flags(struct ic_reader *r, hid_t header) {
  long long files = 1, entropy[MAX_TYPES] = {0};
  if (read_numbers(r, header, "Header", "NumFilesPerSnapshot", H5T_NATIVE_LLONG, &files,
                   1) < 0 ||
      read_numbers(r, header, "Header", "Flag_Entropy_ICs", H5T_NATIVE_LLONG, entropy,
                   MAX_TYPES) < 0)
    return -1;
  if (files != 1)
    return h5u_fail(
        &r->s, "Header/NumFilesPerSnapshot is %lld; only single-file ICs are read", files);
  if (r->gas.count > 0 && entropy[GAS_TYPE] != 0)
    return h5u_fail(&r->s,
                    "Header/Flag_Entropy_ICs[0] is %lld: the file holds entropies, "
                    "swiftsph reads internal energies",
                    entropy[GAS_TYPE]);
  return 0;
}

static int read_mass_table(struct ic_reader *r, hid_t header) {
  double table[MAX_TYPES] = {0};
  if (read_numbers(r, header, "Header", "MassTable", H5T_NATIVE_DOUBLE, table, MAX_TYPES) <
      0)
    return -1;
  r->gas.table_mass = table[GAS_TYPE];
  r->dark_matter.table_mass = table[DARK_MATTER_TYPE];
  return 0;
}

static int read_header(struct ic_reader *r) {
  hid_t header = open_group(r, "Header");
  if (header < 0) return -1;
  const int status = read_box(r, header) < 0 || read_particle_counts(r, header) < 0 ||
                             check_header_flags(r, header) < 0 ||
                             read_mass_table(r, header) < 0
                         ? -1
                         : 0;
  H5Gclose(header);
  /* IDs the file does not give continue after the gas's 1..N. */
  r->dark_matter.first_id = r->gas.count + 1;
  return status;
}

/* ---- The datasets of a particle group --------------------------------------- */

static int allocate(struct ic_reader *r, struct particle_type *t) {
  if ((unsigned long long)t->count > SIZE_MAX / (3 * sizeof(double)))
    return h5u_fail(&r->s, "%s: %lld particles do not fit in memory", t->group, t->count);
  const size_t n = (size_t)t->count;
  t->positions = malloc(3 * n * sizeof *t->positions);
  t->velocities = malloc(3 * n * sizeof *t->velocities);
  t->masses = malloc(n * sizeof *t->masses);
  t->ids = malloc(n * sizeof *t->ids);
  if (!t->positions || !t->velocities || !t->masses || !t->ids)
    return h5u_fail(&r->s, "no memory for %lld particles of %s", t->count, t->group);
  return 0;
}

static int check_type(struct ic_reader *r, const struct particle_type *t, hid_t dataset,
                      const struct dataset_spec *spec) {
  hid_t type = H5Dget_type(dataset);
  const H5T_class_t type_class = type < 0 ? H5T_NO_CLASS : H5Tget_class(type);
  if (type >= 0) H5Tclose(type);
  if (type_class == H5T_INTEGER || (type_class == H5T_FLOAT && !spec->integers_only))
    return 0;
  return h5u_fail(&r->s, "%s/%s does not hold %s", t->group, spec->name,
                  spec->integers_only ? "integers" : "numbers");
}

/* "(100, 3)" for a 100 x 3 dataset. */
static const char *describe_shape(int rank, const hsize_t *dims, char *buf, size_t size) {
  size_t used = (size_t)snprintf(buf, size, "(");
  for (int d = 0; d < rank && used < size; d++)
    used += (size_t)snprintf(buf + used, size - used, "%s%llu", d ? ", " : "",
                             (unsigned long long)dims[d]);
  if (used < size) snprintf(buf + used, size - used, ")");
  return buf;
}

static int check_shape(struct ic_reader *r, const struct particle_type *t, hid_t dataset,
                       const struct dataset_spec *spec) {
  hsize_t dims[H5S_MAX_RANK] = {0};
  hid_t space = H5Dget_space(dataset);
  const int rank = space < 0 ? -1 : H5Sget_simple_extent_dims(space, dims, NULL);
  if (space >= 0) H5Sclose(space);
  if (rank < 0)
    return h5u_fail(&r->s, "cannot read the shape of %s/%s", t->group, spec->name);
  const int wanted_rank = spec->components == 1 ? 1 : 2;
  if (rank != wanted_rank || (rank == 2 && dims[1] != (hsize_t)spec->components)) {
    char shape[128];
    return h5u_fail(&r->s, "%s/%s has shape %s; %s expected", t->group, spec->name,
                    describe_shape(rank, dims, shape, sizeof shape),
                    wanted_rank == 2 ? "(N, 3)" : "(N)");
  }
  if (dims[0] != (hsize_t)t->count)
    return h5u_fail(&r->s, "%s/%s has %llu rows but the Header says %lld particles",
                    t->group, spec->name, (unsigned long long)dims[0], t->count);
  return 0;
}

/* Reads one dataset of `group` (t's) into out.  Returns 1 when read, 0 when
 * the dataset is absent and not required, -1 (recorded) otherwise. */
static int read_dataset(struct ic_reader *r, const struct particle_type *t, hid_t group,
                        const struct dataset_spec *spec, void *out) {
  if (H5Lexists(group, spec->name, H5P_DEFAULT) <= 0)
    return spec->required ? h5u_fail(&r->s, "no dataset %s/%s", t->group, spec->name) : 0;
  hid_t dataset = H5Dopen2(group, spec->name, H5P_DEFAULT);
  if (dataset < 0) return h5u_fail(&r->s, "%s/%s is not a dataset", t->group, spec->name);
  int status = check_type(r, t, dataset, spec) < 0 || check_shape(r, t, dataset, spec) < 0
                   ? -1
                   : 1;
  if (status > 0 &&
      H5Dread(dataset, spec->memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
    status = h5u_fail(&r->s, "cannot read %s/%s", t->group, spec->name);
  H5Dclose(dataset);
  return status;
}

/* Masses from the dataset or, when it is absent, Gadget's MassTable entry
 * of the type. */
static int read_masses(struct ic_reader *r, struct particle_type *t, hid_t group) {
  const struct dataset_spec masses = {"Masses", 1, H5T_NATIVE_FLOAT, 0, 0};
  const int found = read_dataset(r, t, group, &masses, t->masses);
  if (found != 0) return found < 0 ? -1 : 0;
  if (t->table_mass == 0.0)
    return h5u_fail(&r->s, "no dataset %s/Masses and Header/MassTable[%d] is 0 or absent",
                    t->group, t->type);
  for (long long i = 0; i < t->count; i++)
    t->masses[i] = (float)t->table_mass;
  return 0;
}

static int read_ids(struct ic_reader *r, struct particle_type *t, hid_t group) {
  const struct dataset_spec ids = {"ParticleIDs", 1, H5T_NATIVE_LLONG, 0, 1};
  const int found = read_dataset(r, t, group, &ids, t->ids);
  if (found != 0) return found < 0 ? -1 : 0;
  for (long long i = 0; i < t->count; i++)
    t->ids[i] = t->first_id + i;
  return 0;
}

/* What every type has: Coordinates, Velocities, Masses, ParticleIDs. */
static int read_common(struct ic_reader *r, struct particle_type *t, hid_t group) {
  const struct dataset_spec coordinates = {"Coordinates", 3, H5T_NATIVE_DOUBLE, 1, 0};
  const struct dataset_spec velocities = {"Velocities", 3, H5T_NATIVE_FLOAT, 1, 0};
  if (allocate(r, t) < 0 || read_dataset(r, t, group, &coordinates, t->positions) < 0 ||
      read_dataset(r, t, group, &velocities, t->velocities) < 0 ||
      read_masses(r, t, group) < 0)
    return -1;
  return read_ids(r, t, group);
}

/* The gas's InternalEnergy and, when there, SmoothingLength. */
static int read_gas_extras(struct ic_reader *r, hid_t group) {
  const struct dataset_spec energies = {"InternalEnergy", 1, H5T_NATIVE_FLOAT, 1, 0};
  const struct dataset_spec smoothing = {"SmoothingLength", 1, H5T_NATIVE_FLOAT, 1, 0};
  const size_t n = (size_t)r->gas.count;
  const int has_smoothing = H5Lexists(group, smoothing.name, H5P_DEFAULT) > 0;
  r->internal_energies = malloc(n * sizeof *r->internal_energies);
  if (has_smoothing) r->smoothing_lengths = malloc(n * sizeof *r->smoothing_lengths);
  if (!r->internal_energies || (has_smoothing && !r->smoothing_lengths))
    return h5u_fail(&r->s, "no memory for %lld particles of %s", r->gas.count,
                    r->gas.group);
  if (read_dataset(r, &r->gas, group, &energies, r->internal_energies) < 0 ||
      (has_smoothing &&
       read_dataset(r, &r->gas, group, &smoothing, r->smoothing_lengths) < 0))
    return -1;
  return 0;
}

/* Reads t's group, when the Header says it has particles. */
static int read_particle_type(struct ic_reader *r, struct particle_type *t) {
  if (t->count == 0) return 0;
  hid_t group = open_group(r, t->group);
  if (group < 0) return -1;
  int status = read_common(r, t, group);
  if (status == 0 && t == &r->gas) status = read_gas_extras(r, group);
  H5Gclose(group);
  return status;
}

/* ---- Units ----------------------------------------------------------------- */

/* The file's Units group, if it has one (*found says). */
static int read_file_units(struct ic_reader *r, struct unit_system *units, int *found) {
  *found = H5Lexists(r->file, "Units", H5P_DEFAULT) > 0;
  if (!*found) return 0;
  hid_t group = open_group(r, "Units");
  if (group < 0) return -1;
  double cgs[UNIT_BASE_COUNT];
  int status = 0;
  for (int b = 0; b < UNIT_BASE_COUNT && status == 0; b++) {
    const char *name = units_attribute_name(b);
    const int n = read_numbers(r, group, "Units", name, H5T_NATIVE_DOUBLE, &cgs[b], 1);
    if (n == 0) status = h5u_fail(&r->s, "no attribute Units/%s", name);
    if (n < 0) status = -1;
  }
  H5Gclose(group);
  if (status < 0) return -1;
  *units = (struct unit_system){cgs[0], cgs[1], cgs[2], cgs[3], cgs[4]};
  struct sph_error units_error;
  if (units_check(units, "Units group", &units_error) < 0)
    return h5u_fail(&r->s, "%s", units_error.msg);
  return 0;
}

static void scale_doubles(double *values, size_t n, double factor) {
  for (size_t i = 0; i < n; i++)
    values[i] *= factor;
}

static void scale_floats(float *values, size_t n, double factor) {
  for (size_t i = 0; i < n; i++)
    values[i] = (float)(values[i] * factor);
}

static void convert_type(struct particle_type *t, const struct unit_system *from,
                         const struct unit_system *to) {
  const size_t n = (size_t)t->count;
  scale_doubles(t->positions, 3 * n, units_conversion_factor(from, to, LENGTH));
  scale_floats(t->velocities, 3 * n, units_conversion_factor(from, to, VELOCITY));
  scale_floats(t->masses, n, units_conversion_factor(from, to, MASS));
}

static int convert_units(struct ic_reader *r, const struct unit_system *internal) {
  struct unit_system file_units;
  int found = 0;
  if (read_file_units(r, &file_units, &found) < 0) return -1;
  if (!found) return 0;
  const size_t n = (size_t)r->gas.count;
  const double length = units_conversion_factor(&file_units, internal, LENGTH);
  scale_doubles(r->box, 3, length);
  convert_type(&r->gas, &file_units, internal);
  convert_type(&r->dark_matter, &file_units, internal);
  if (r->internal_energies)
    scale_floats(r->internal_energies, n,
                 units_conversion_factor(&file_units, internal, SPECIFIC_ENERGY));
  if (r->smoothing_lengths) scale_floats(r->smoothing_lengths, n, length);
  r->converted = 1;
  return 0;
}

/* ---- Checking the values --------------------------------------------------- */

enum bound { FINITE, NON_NEGATIVE, POSITIVE };

static int check_value(struct ic_reader *r, const struct particle_type *t, long long i,
                       const char *dataset, int component, double value, enum bound bound) {
  static const char *const rules[] = {"finite", "finite and >= 0", "finite and > 0"};
  const int ok = isfinite(value) && (bound == FINITE || value > 0.0 ||
                                     (bound == NON_NEGATIVE && value == 0.0));
  if (ok) return 0;
  char index[16] = "";
  if (component >= 0) snprintf(index, sizeof index, "[%d]", component);
  return h5u_fail(&r->s, "particle %lld (ID %lld): %s/%s%s is %g%s; it must be %s", i,
                  t->ids[i], t->group, dataset, index, value,
                  r->converted ? " (in internal units)" : "", rules[bound]);
}

static int check_inside_box(struct ic_reader *r, const struct particle_type *t, long long i,
                            int axis) {
  const double x = t->positions[3 * i + axis];
  if (x >= 0.0 && x < r->box[axis]) return 0;
  return h5u_fail(&r->s,
                  "particle %lld (ID %lld): %s/Coordinates[%d] (%c) is %.17g%s, "
                  "outside [0, %.17g) of the periodic box",
                  i, t->ids[i], t->group, axis, "xyz"[axis], x,
                  r->converted ? " (in internal units)" : "", r->box[axis]);
}

/* What every type's particle i must satisfy. */
static int check_common(struct ic_reader *r, const struct particle_type *t, long long i,
                        int periodic) {
  for (int axis = 0; axis < 3; axis++) {
    if (check_value(r, t, i, "Coordinates", axis, t->positions[3 * i + axis], FINITE) < 0 ||
        check_value(r, t, i, "Velocities", axis, t->velocities[3 * i + axis], FINITE) < 0 ||
        (periodic && check_inside_box(r, t, i, axis) < 0))
      return -1;
  }
  return check_value(r, t, i, "Masses", -1, t->masses[i], POSITIVE);
}

static int check_gas_extras(struct ic_reader *r, long long i) {
  if (check_value(r, &r->gas, i, "InternalEnergy", -1, r->internal_energies[i],
                  NON_NEGATIVE) < 0)
    return -1;
  if (r->smoothing_lengths)
    return check_value(r, &r->gas, i, "SmoothingLength", -1, r->smoothing_lengths[i],
                       NON_NEGATIVE);
  return 0;
}

static int check_values(struct ic_reader *r, int periodic) {
  for (long long i = 0; i < r->gas.count; i++) {
    if (check_common(r, &r->gas, i, periodic) < 0 || check_gas_extras(r, i) < 0) return -1;
  }
  for (long long i = 0; i < r->dark_matter.count; i++) {
    if (check_common(r, &r->dark_matter, i, periodic) < 0) return -1;
  }
  return 0;
}

/* ---- Handing over or freeing the arrays ------------------------------------ */

static void free_type(struct particle_type *t) {
  free(t->positions);
  free(t->velocities);
  free(t->masses);
  free(t->ids);
}

static void free_reader(struct ic_reader *r) {
  free_type(&r->gas);
  free_type(&r->dark_matter);
  free(r->internal_energies);
  free(r->smoothing_lengths);
}

/* Moves the arrays of a reader that has read and checked everything into
 * out (which then owns them). */
static void hand_over(const struct ic_reader *r, struct ic_particles *out) {
  out->count = r->gas.count;
  memcpy(out->box, r->box, sizeof out->box);
  out->positions = r->gas.positions;
  out->velocities = r->gas.velocities;
  out->masses = r->gas.masses;
  out->internal_energies = r->internal_energies;
  out->smoothing_lengths = r->smoothing_lengths;
  out->ids = r->gas.ids;
  out->has_smoothing_lengths = r->smoothing_lengths != NULL;
  out->dark_matter = (struct ic_dark_matter){
      .count = r->dark_matter.count,
      .positions = r->dark_matter.positions,
      .velocities = r->dark_matter.velocities,
      .masses = r->dark_matter.masses,
      .ids = r->dark_matter.ids,
  };
}

/* ---- ic_read ---------------------------------------------------------------- */

static int read_file(struct ic_reader *r, int periodic,
                     const struct unit_system *internal) {
  if (read_header(r) < 0 || read_particle_type(r, &r->gas) < 0 ||
      read_particle_type(r, &r->dark_matter) < 0 || convert_units(r, internal) < 0)
    return -1;
  return check_values(r, periodic);
}

int ic_read(const char *path, int periodic, const struct unit_system *internal,
            struct ic_particles *out, struct sph_error *e) {
  struct ic_reader r = {
      .s = {.kind = "IC file", .path = path ? path : "", .e = e},
      .file = H5I_INVALID_HID,
      .gas = {.group = "PartType0", .type = GAS_TYPE, .first_id = 1},
      .dark_matter = {.group = "PartType1", .type = DARK_MATTER_TYPE},
  };
  if (!out) return h5u_fail(&r.s, "no ic_particles to read into");
  memset(out, 0, sizeof *out);
  if (!*r.s.path) return h5u_fail(&r.s, "no path given");
  struct sph_error units_error;
  if (!internal) return h5u_fail(&r.s, "no internal unit system given");
  if (units_check(internal, "internal units", &units_error) < 0)
    return h5u_fail(&r.s, "%s", units_error.msg);
  struct h5u_saved saved;
  h5u_enter(&saved);
  int status = check_file(&r);
  if (status == 0) {
    r.file = H5Fopen(r.s.path, H5F_ACC_RDONLY, H5P_DEFAULT);
    status = r.file < 0 ? h5u_fail(&r.s, "HDF5 cannot open it")
                        : read_file(&r, periodic, internal);
  }
  if (r.file >= 0) H5Fclose(r.file);
  h5u_leave(&saved);
  if (status < 0)
    free_reader(&r);
  else
    hand_over(&r, out);
  return status;
}

void ic_free(struct ic_particles *ic) {
  if (!ic) return;
  free(ic->positions);
  free(ic->velocities);
  free(ic->masses);
  free(ic->internal_energies);
  free(ic->smoothing_lengths);
  free(ic->ids);
  free(ic->dark_matter.positions);
  free(ic->dark_matter.velocities);
  free(ic->dark_matter.masses);
  free(ic->dark_matter.ids);
  memset(ic, 0, sizeof *ic);
}
