/* snapshot.c - the snapshot writer (see snapshot.h and
 * docs/swiftsph/snapshots.md).
 *
 * snapshot_write checks the caller's header and particle groups, writes the
 * whole file under a temporary name in the target directory (metadata
 * groups first, with the Header counting each group's particles under its
 * type; then for each particle group its PartType<n> group with one dataset
 * per field, gathered from the strided caller data into a buffer of
 * ROWS_PER_BLOCK particles at a time),
 * closes and fsyncs it, and renames it over the final name: rename() within
 * a directory is atomic, so readers see either the old file or the complete
 * new one. */
#define _POSIX_C_SOURCE 200809L

#include "io/snapshot.h"

#include "io/hdf5_util.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* Particles converted per block: 64 Ki rows of 3 doubles are 1.5 MiB. */
enum { ROWS_PER_BLOCK = 1 << 16 };

enum { MAX_PATH = 4096 };

static const char COORDINATES[] = "Coordinates";
static const char PERIODIC_PARAMETER[] = "InitialConditions:periodic";

/* Symbols of the base units, as SWIFT names them, and their cgs units. */
static const char *const unit_symbols[UNIT_BASE_COUNT] = {"U_M", "U_L", "U_t", "U_I",
                                                          "U_T"};
static const char *const cgs_symbols[UNIT_BASE_COUNT] = {"g", "cm", "s", "A", "K"};

/* ---- Checking the caller's input ------------------------------------------ */

static size_t component_size(enum io_type type) {
  switch (type) {
  case IO_FLOAT: return sizeof(float);
  case IO_DOUBLE: return sizeof(double);
  case IO_INT64: return sizeof(int64_t);
  }
  return 0;
}

static int check_attributes(struct h5_status *s, const char *group,
                            const struct io_attribute *list, int count) {
  if (count < 0 || (count > 0 && !list))
    return h5u_fail(s, "%d %s attributes given without a list", count, group);
  for (int i = 0; i < count; i++) {
    if (!list[i].name || !*list[i].name)
      return h5u_fail(s, "%s attribute %d has no name", group, i);
  }
  return 0;
}

static int check_header(struct h5_status *s, const struct snapshot_header *h) {
  if (!h) return h5u_fail(s, "no header given");
  if (!h->units) return h5u_fail(s, "the header has no unit system");
  struct sph_error units_error;
  if (units_check(h->units, "the header's unit system", &units_error) < 0)
    return h5u_fail(s, "%s", units_error.msg);
  for (int axis = 0; axis < 3; axis++) {
    if (!isfinite(h->box[axis]) || h->box[axis] <= 0.0)
      return h5u_fail(s, "BoxSize[%d] is %g; it must be finite and positive", axis,
                      h->box[axis]);
  }
  if (!isfinite(h->time)) return h5u_fail(s, "the time is %g", h->time);
  if (check_attributes(s, "HydroScheme", h->hydro_scheme, h->hydro_scheme_count) < 0 ||
      check_attributes(s, "GravityScheme", h->gravity_scheme, h->gravity_scheme_count) < 0)
    return -1;
  return check_attributes(s, "Parameters", h->parameters, h->parameter_count);
}

/* "PartType1" for type 1 (type must be a valid one). */
static const char *group_name(int type, char *buf, size_t size) {
  snprintf(buf, size, "PartType%d", type);
  return buf;
}

/* Field f of the particle group named `group`, which has `rows` particles. */
static int check_field(struct h5_status *s, const char *group, const struct io_field *f,
                       long long rows) {
  if (!f->name || !*f->name || strchr(f->name, '/'))
    return h5u_fail(s, "%s: field name '%s' is empty or has a '/'", group,
                    f->name ? f->name : "(null)");
  if (component_size(f->type) == 0)
    return h5u_fail(s, "%s: field %s has unknown type %d", group, f->name, (int)f->type);
  if (f->components != 1 && f->components != 3)
    return h5u_fail(s, "%s: field %s has %d components (1 or 3 allowed)", group, f->name,
                    f->components);
  if (rows > 0 && !f->data) return h5u_fail(s, "%s: field %s has no data", group, f->name);
  if (rows > 0 && f->stride < (size_t)f->components * component_size(f->type))
    return h5u_fail(s, "%s: field %s has stride %zu, less than its value's %zu bytes",
                    group, f->name, f->stride,
                    (size_t)f->components * component_size(f->type));
  if (strcmp(f->name, COORDINATES) == 0 && (f->components != 3 || f->type == IO_INT64))
    return h5u_fail(s, "%s: field %s must have 3 float or double components", group,
                    COORDINATES);
  return 0;
}

static int check_group(struct h5_status *s, const struct io_particle_group *g) {
  char group[16];
  if (g->type < 0 || g->type >= SNAPSHOT_PARTICLE_TYPES)
    return h5u_fail(s, "particle type %d given (0 to %d allowed)", g->type,
                    SNAPSHOT_PARTICLE_TYPES - 1);
  group_name(g->type, group, sizeof group);
  if (g->count < 0) return h5u_fail(s, "%s: %lld particles", group, g->count);
  if (g->field_count < 0 || (g->field_count > 0 && !g->fields))
    return h5u_fail(s, "%s: %d fields given without a table", group, g->field_count);
  int has_coordinates = 0;
  for (int i = 0; i < g->field_count; i++) {
    const struct io_field *f = &g->fields[i];
    if (check_field(s, group, f, g->count) < 0) return -1;
    for (int j = 0; j < i; j++) {
      if (strcmp(f->name, g->fields[j].name) == 0)
        return h5u_fail(s, "%s: field %s is given twice", group, f->name);
    }
    has_coordinates |= strcmp(f->name, COORDINATES) == 0;
  }
  if (!has_coordinates) return h5u_fail(s, "%s: no %s field given", group, COORDINATES);
  return 0;
}

static int check_groups(struct h5_status *s, const struct io_particle_group *groups,
                        int count) {
  if (count <= 0 || !groups) return h5u_fail(s, "no particle groups given");
  for (int i = 0; i < count; i++) {
    if (check_group(s, &groups[i]) < 0) return -1;
    for (int j = 0; j < i; j++) {
      if (groups[i].type == groups[j].type)
        return h5u_fail(s, "particle type %d is given twice", groups[i].type);
    }
  }
  return 0;
}

/* ---- Paths: the temporary file and the directory -------------------------- */

/* `<dir>/.<name>.tmp` for path `<dir>/<name>`; the directory into dir
 * ("." when path has none). */
static int split_path(struct h5_status *s, char *tmp, char *dir) {
  const char *slash = strrchr(s->path, '/');
  const char *name = slash ? slash + 1 : s->path;
  if (!*name) return h5u_fail(s, "the path names a directory, not a file");
  const int dir_length = slash ? (int)(slash - s->path) + 1 : 0;
  if (snprintf(tmp, MAX_PATH, "%.*s.%s.tmp", dir_length, s->path, name) >= MAX_PATH)
    return h5u_fail(s, "the path is too long");
  if (dir_length)
    snprintf(dir, MAX_PATH, "%.*s", dir_length, s->path);
  else
    snprintf(dir, MAX_PATH, ".");
  return 0;
}

static int check_directory(struct h5_status *s, const char *dir) {
  if (access(dir, W_OK | X_OK) != 0)
    return h5u_fail(s, "cannot write into directory '%s': %s", dir, strerror(errno));
  return 0;
}

/* ---- Metadata groups ------------------------------------------------------ */

/* Each group's count under its type, 0 for the others.  Gadget's
 * convention: NumPart_Total holds the low 32 bits of each count and
 * NumPart_Total_HighWord the rest. */
static void write_particle_counts(struct h5_status *s, hid_t header,
                                  const struct io_particle_group *groups, int count) {
  enum { TYPES = SNAPSHOT_PARTICLE_TYPES };
  long long this_file[TYPES] = {0};
  unsigned low[TYPES] = {0}, high[TYPES] = {0};
  int can_have[TYPES] = {0};
  for (int i = 0; i < count; i++) {
    const int type = groups[i].type;
    this_file[type] = groups[i].count;
    low[type] = (unsigned)(groups[i].count & 0xffffffffLL);
    high[type] = (unsigned)(groups[i].count >> 32);
    can_have[type] = 1;
  }
  h5u_write_numbers(s, header, "NumPart_ThisFile", H5T_STD_I64LE, H5T_NATIVE_LLONG,
                    this_file, TYPES);
  h5u_write_numbers(s, header, "NumPart_Total", H5T_STD_U32LE, H5T_NATIVE_UINT, low,
                    TYPES);
  h5u_write_numbers(s, header, "NumPart_Total_HighWord", H5T_STD_U32LE, H5T_NATIVE_UINT,
                    high, TYPES);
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
  h5u_write_string(s, header, "Snapshot date", date);
}

static void write_header_group(struct h5_status *s, hid_t file,
                               const struct snapshot_header *h,
                               const struct io_particle_group *groups, int group_count) {
  hid_t header = h5u_create_group(s, file, "Header");
  if (header < 0) return;
  const double mass_table[SNAPSHOT_PARTICLE_TYPES] = {0};
  const unsigned entropy_flags[SNAPSHOT_PARTICLE_TYPES] = {0};
  h5u_write_numbers(s, header, "BoxSize", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, h->box, 3);
  write_particle_counts(s, header, groups, group_count);
  h5u_write_numbers(s, header, "MassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, mass_table,
                    SNAPSHOT_PARTICLE_TYPES);
  h5u_write_numbers(s, header, "Flag_Entropy_ICs", H5T_STD_U32LE, H5T_NATIVE_UINT,
                    entropy_flags, SNAPSHOT_PARTICLE_TYPES);
  h5u_write_int(s, header, "NumFilesPerSnapshot", 1);
  h5u_write_int(s, header, "ThisFile", 0);
  h5u_write_double(s, header, "Time", h->time);
  h5u_write_double(s, header, "Redshift", 0.0);
  h5u_write_double(s, header, "Scale-factor", 1.0);
  h5u_write_int(s, header, "Dimension", 3);
  /* yt picks its SWIFT reader (not its GADGET one) by this attribute. */
  h5u_write_string(s, header, "Code", "SWIFT");
  h5u_write_string(s, header, "OutputType", "FullVolume");
  h5u_write_string(s, header, "RunName", h->run_name);
  write_snapshot_date(s, header);
  H5Gclose(header);
}

static void write_units_group(struct h5_status *s, hid_t file, const char *name,
                              const struct unit_system *u) {
  hid_t group = h5u_create_group(s, file, name);
  if (group < 0) return;
  for (int b = 0; b < UNIT_BASE_COUNT; b++)
    h5u_write_double(s, group, units_attribute_name(b), units_base_cgs(u, b));
  H5Gclose(group);
}

static const char *compiler_name(void) {
#if defined(__clang__)
  return "clang";
#elif defined(__GNUC__)
  return "gcc";
#else
  return "unknown";
#endif
}

/* swiftsimio refuses a file whose Code/Code is not "SWIFT"; the file says
 * SWIFT because it follows SWIFT's layout, Program says who wrote it. */
static void write_code_group(struct h5_status *s, hid_t file) {
  hid_t code = h5u_create_group(s, file, "Code");
  if (code < 0) return;
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  char hdf5_version[32];
  snprintf(hdf5_version, sizeof hdf5_version, "%u.%u.%u", major, minor, release);
  h5u_write_string(s, code, "Code", "SWIFT");
  h5u_write_string(s, code, "Program", "swiftsph");
  h5u_write_string(s, code, "Compiler Name", compiler_name());
  h5u_write_string(s, code, "Compiler Version", __VERSION__);
  h5u_write_string(s, code, "HDF5 library version", hdf5_version);
  H5Gclose(code);
}

static void write_cosmology_group(struct h5_status *s, hid_t file) {
  hid_t cosmology = h5u_create_group(s, file, "Cosmology");
  if (cosmology < 0) return;
  h5u_write_int(s, cosmology, "Cosmological run", 0);
  H5Gclose(cosmology);
}

/* SWIFT's engine policies; pynbody and yt read "cosmological integration"
 * (without it pynbody takes the file for GADGET's, with GADGET's units). */
static void write_policy_group(struct h5_status *s, hid_t file,
                               const struct snapshot_header *h) {
  const struct {
    const char *name;
    int on;
  } policies[] = {{"hydro", h->hydro != 0},
                  {"self gravity", h->self_gravity != 0},
                  {"external gravity", 0},
                  {"cosmological integration", 0},
                  {"temperature", 0},
                  {"cooling", 0},
                  {"stars", 0},
                  {"star formation", 0},
                  {"feedback", 0},
                  {"black holes", 0},
                  {"fof search", 0},
                  {"sink", 0},
                  {"rt", 0}};
  hid_t policy = h5u_create_group(s, file, "Policy");
  if (policy < 0) return;
  for (size_t i = 0; i < sizeof policies / sizeof policies[0]; i++)
    h5u_write_int(s, policy, policies[i].name, policies[i].on);
  H5Gclose(policy);
}

/* The shortest of %.15g and %.17g that reads back as the same double. */
static const char *format_number(double x, char *buf, size_t size) {
  snprintf(buf, size, "%.15g", x);
  if (strtod(buf, NULL) != x) snprintf(buf, size, "%.17g", x);
  return buf;
}

static void write_parameters_group(struct h5_status *s, hid_t file,
                                   const struct snapshot_header *h) {
  hid_t group = h5u_create_group(s, file, "Parameters");
  if (group < 0) return;
  for (int i = 0; i < h->parameter_count; i++) {
    const struct io_attribute *p = &h->parameters[i];
    char number[32];
    if (strcmp(p->name, PERIODIC_PARAMETER) == 0) continue; /* written below */
    h5u_write_string(s, group, p->name,
                     p->text ? p->text : format_number(p->number, number, sizeof number));
  }
  h5u_write_string(s, group, PERIODIC_PARAMETER, h->periodic ? "1" : "0");
  H5Gclose(group);
}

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

static void write_metadata(struct h5_status *s, hid_t file,
                           const struct snapshot_header *h,
                           const struct io_particle_group *groups, int group_count) {
  write_header_group(s, file, h, groups, group_count);
  /* Values are stored in the internal units, so both groups are the same. */
  write_units_group(s, file, "Units", h->units);
  write_units_group(s, file, "InternalCodeUnits", h->units);
  write_code_group(s, file);
  write_cosmology_group(s, file);
  write_policy_group(s, file, h);
  write_parameters_group(s, file, h);
  /* yt reads HydroScheme even from a file without gas. */
  write_attribute_group(s, file, "HydroScheme", h->hydro_scheme, h->hydro_scheme_count);
  if (h->self_gravity)
    write_attribute_group(s, file, "GravityScheme", h->gravity_scheme,
                          h->gravity_scheme_count);
  write_attribute_group(s, file, "SubgridScheme", NULL, 0);
}

/* ---- Particle datasets ---------------------------------------------------- */

static hid_t memory_type(enum io_type type) {
  return type == IO_FLOAT    ? H5T_NATIVE_FLOAT
         : type == IO_DOUBLE ? H5T_NATIVE_DOUBLE
                             : H5T_NATIVE_INT64;
}

static hid_t stored_type(const struct io_field *f) {
  if (strcmp(f->name, COORDINATES) == 0) return H5T_IEEE_F64LE;
  return f->type == IO_FLOAT    ? H5T_IEEE_F32LE
         : f->type == IO_DOUBLE ? H5T_IEEE_F64LE
                                : H5T_STD_I64LE;
}

/* The PartType<n> group being written: its id, its name for messages and
 * the rows of its datasets. */
struct open_group {
  hid_t id;
  char name[16];
  long long rows;
};

static hid_t create_field_dataset(struct h5_status *s, const struct open_group *g,
                                  const struct io_field *f) {
  const hsize_t dims[2] = {(hsize_t)g->rows, (hsize_t)f->components};
  hid_t space = H5Screate_simple(f->components == 1 ? 1 : 2, dims, NULL);
  hid_t dataset = space < 0 ? H5I_INVALID_HID
                            : H5Dcreate2(g->id, f->name, stored_type(f), space, H5P_DEFAULT,
                                         H5P_DEFAULT, H5P_DEFAULT);
  if (space >= 0) H5Sclose(space);
  if (dataset < 0) h5u_fail(s, "cannot create dataset %s/%s", g->name, f->name);
  return dataset;
}

/* Copies particles first .. first+count-1 of f into buffer, one value after
 * the other. */
static void gather_rows(const struct io_field *f, long long first, long long count,
                        char *buffer) {
  const size_t row_bytes = (size_t)f->components * component_size(f->type);
  const char *source = (const char *)f->data + (size_t)first * f->stride;
  for (long long i = 0; i < count; i++)
    memcpy(buffer + (size_t)i * row_bytes, source + (size_t)i * f->stride, row_bytes);
}

/* " (No space left on device)" when a system call behind a failed HDF5 call
 * set errno (cleared before the call), "" otherwise. */
static const char *system_cause(int error, char *buf, size_t size) {
  if (error == 0) return "";
  snprintf(buf, size, " (%s)", strerror(error));
  return buf;
}

static void write_rows(struct h5_status *s, hid_t dataset, const struct open_group *g,
                       const struct io_field *f, long long first, long long count,
                       const char *buffer) {
  const hsize_t start[2] = {(hsize_t)first, 0};
  const hsize_t size[2] = {(hsize_t)count, (hsize_t)f->components};
  hid_t file_space = H5Dget_space(dataset);
  hid_t memory_space = H5Screate_simple(f->components == 1 ? 1 : 2, size, NULL);
  herr_t status = -1;
  errno = 0;
  if (file_space >= 0 && memory_space >= 0 &&
      H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, NULL, size, NULL) >= 0)
    status = H5Dwrite(dataset, memory_type(f->type), memory_space, file_space, H5P_DEFAULT,
                      buffer);
  if (memory_space >= 0) H5Sclose(memory_space);
  if (file_space >= 0) H5Sclose(file_space);
  const int error = errno;
  char cause[128];
  if (status < 0)
    h5u_fail(s, "cannot write particles %lld to %lld of dataset %s/%s%s", first,
             first + count - 1, g->name, f->name, system_cause(error, cause, sizeof cause));
}

static void write_field_values(struct h5_status *s, hid_t dataset,
                               const struct open_group *g, const struct io_field *f) {
  const long long rows = g->rows;
  if (rows == 0) return;
  const long long block = rows < ROWS_PER_BLOCK ? rows : ROWS_PER_BLOCK;
  char *buffer = malloc((size_t)block * f->components * component_size(f->type));
  if (!buffer) {
    h5u_fail(s, "out of memory for a block of field %s", f->name);
    return;
  }
  for (long long first = 0; first < rows && !s->failed; first += block) {
    const long long count = rows - first < block ? rows - first : block;
    gather_rows(f, first, count, buffer);
    write_rows(s, dataset, g, f, first, count, buffer);
  }
  free(buffer);
}

/* Growing text for the unit expression (cut short if it ever filled up). */
struct text {
  char buf[256];
  size_t used;
};

__attribute__((format(printf, 2, 3))) static void append(struct text *t, const char *fmt,
                                                         ...) {
  if (t->used + 1 >= sizeof t->buf) return;
  va_list ap;
  va_start(ap, fmt);
  const int n = vsnprintf(t->buf + t->used, sizeof t->buf - t->used, fmt, ap);
  va_end(ap);
  if (n <= 0) return;
  const size_t room = sizeof t->buf - 1 - t->used;
  t->used += (size_t)n < room ? (size_t)n : room;
}

/* " symbol" or " symbol^exponent", nothing for exponent 0. */
static void append_power(struct text *t, const char *symbol, float exponent) {
  if (exponent == 1.0f)
    append(t, " %s", symbol);
  else if (exponent != 0.0f)
    append(t, " %s^%g", symbol, exponent);
}

/* SWIFT's "Expression for physical CGS units", e.g. "a U_L [ cm ]" for
 * Coordinates, "[ - ]" for a pure number. */
static void write_unit_expression(struct h5_status *s, hid_t dataset,
                                  const struct io_field *f) {
  struct text t = {.used = 0};
  append_power(&t, "a", f->a_exponent);
  for (int b = 0; b < UNIT_BASE_COUNT; b++)
    append_power(&t, unit_symbols[b], f->exponents[b]);
  append(&t, " [");
  const size_t cgs_start = t.used;
  for (int b = 0; b < UNIT_BASE_COUNT; b++)
    append_power(&t, cgs_symbols[b], f->exponents[b]);
  if (t.used == cgs_start) append(&t, " -");
  append(&t, " ]");
  /* Every part was appended with a leading space. */
  h5u_write_string(s, dataset, "Expression for physical CGS units", t.buf + 1);
}

static void write_float(struct h5_status *s, hid_t loc, const char *name, float value) {
  h5u_write_numbers(s, loc, name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, &value, 1);
}

/* What swiftsimio and pynbody turn into the field's units. */
static void write_field_units(struct h5_status *s, hid_t dataset, const struct io_field *f,
                              const struct unit_system *u) {
  for (int b = 0; b < UNIT_BASE_COUNT; b++) {
    char name[32];
    snprintf(name, sizeof name, "%s exponent", unit_symbols[b]);
    write_float(s, dataset, name, f->exponents[b]);
  }
  write_float(s, dataset, "a-scale exponent", f->a_exponent);
  write_float(s, dataset, "h-scale exponent", 0.0f);
  const double cgs = units_cgs_factor(u, f->exponents);
  h5u_write_double(
      s, dataset, "Conversion factor to CGS (not including cosmological corrections)", cgs);
  /* The same number: a = 1 in a run that is not cosmological. */
  h5u_write_double(s, dataset,
                   "Conversion factor to physical CGS (including cosmological corrections)",
                   cgs);
  write_unit_expression(s, dataset, f);
}

/* The rest of what swiftsimio reads per dataset (it has defaults for these,
 * but says "No compression info available" without them). */
static void write_field_notes(struct h5_status *s, hid_t dataset,
                              const struct io_field *f) {
  h5u_write_string(s, dataset, "Description", f->description);
  h5u_write_int(s, dataset, "Is Compressed", 0);
  h5u_write_string(s, dataset, "Lossy compression filter", "None");
  h5u_write_int(s, dataset, "Value stored as physical", 0);
  h5u_write_int(s, dataset, "Property can be converted to comoving", 1);
}

static void write_field(struct h5_status *s, const struct open_group *g,
                        const struct io_field *f, const struct unit_system *units) {
  hid_t dataset = create_field_dataset(s, g, f);
  if (dataset < 0) return;
  write_field_values(s, dataset, g, f);
  write_field_units(s, dataset, f, units);
  write_field_notes(s, dataset, f);
  if (H5Dclose(dataset) < 0) h5u_fail(s, "cannot close dataset %s/%s", g->name, f->name);
}

static void write_particle_group(struct h5_status *s, hid_t file,
                                 const struct io_particle_group *particles,
                                 const struct unit_system *units) {
  struct open_group g = {.rows = particles->count};
  group_name(particles->type, g.name, sizeof g.name);
  g.id = h5u_create_group(s, file, g.name);
  if (g.id < 0) return;
  for (int i = 0; i < particles->field_count && !s->failed; i++)
    write_field(s, &g, &particles->fields[i], units);
  H5Gclose(g.id);
}

/* ---- The file and its atomic publication ---------------------------------- */

static int write_file(struct h5_status *s, const char *tmp, const struct snapshot_header *h,
                      const struct io_particle_group *groups, int group_count) {
  hid_t access_list = H5Pcreate(H5P_FILE_ACCESS);
  /* STRONG: H5Fclose also closes anything an error path left open, so the
   * file is really flushed and closed when H5Fclose returns. */
  if (access_list >= 0) H5Pset_fclose_degree(access_list, H5F_CLOSE_STRONG);
  hid_t file = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT,
                         access_list >= 0 ? access_list : H5P_DEFAULT);
  if (access_list >= 0) H5Pclose(access_list);
  if (file < 0) return h5u_fail(s, "cannot create the temporary file '%s'", tmp);
  write_metadata(s, file, h, groups, group_count);
  for (int i = 0; i < group_count && !s->failed; i++)
    write_particle_group(s, file, &groups[i], h->units);
  errno = 0;
  const herr_t closed = H5Fclose(file);
  const int error = errno;
  char cause[128];
  if (closed < 0)
    h5u_fail(s, "closing (and so flushing) '%s' failed%s", tmp,
             system_cause(error, cause, sizeof cause));
  return s->failed ? -1 : 0;
}

static int sync_file(struct h5_status *s, const char *tmp) {
  int fd = open(tmp, O_RDONLY);
  if (fd < 0 || fsync(fd) != 0) {
    const int error = errno;
    if (fd >= 0) close(fd);
    return h5u_fail(s, "cannot fsync '%s': %s", tmp, strerror(error));
  }
  if (close(fd) != 0) return h5u_fail(s, "cannot close '%s': %s", tmp, strerror(errno));
  return 0;
}

/* Makes the rename itself durable.  A failure is not reported: the complete
 * file is already under its final name, and some file systems do not sync
 * directories. */
static void sync_directory(const char *dir) {
  int fd = open(dir, O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  fsync(fd);
  close(fd);
}

static int publish(struct h5_status *s, const char *tmp, const char *dir) {
  if (sync_file(s, tmp) < 0) return -1;
  if (rename(tmp, s->path) != 0)
    return h5u_fail(s, "cannot rename '%s' to it: %s", tmp, strerror(errno));
  sync_directory(dir);
  return 0;
}

int snapshot_write(const char *path, const struct snapshot_header *h,
                   const struct io_particle_group *groups, int group_count,
                   struct sph_error *e) {
  struct h5_status s = {.kind = "snapshot", .path = path ? path : "", .e = e};
  char tmp[MAX_PATH], dir[MAX_PATH];
  if (!*s.path) return h5u_fail(&s, "no path given");
  if (check_header(&s, h) < 0 || check_groups(&s, groups, group_count) < 0 ||
      split_path(&s, tmp, dir) < 0 || check_directory(&s, dir) < 0)
    return -1;
  struct h5u_saved saved;
  h5u_enter(&saved);
  int status = write_file(&s, tmp, h, groups, group_count);
  h5u_leave(&saved);
  if (status == 0) status = publish(&s, tmp, dir);
  if (status < 0) remove(tmp);
  return status;
}
