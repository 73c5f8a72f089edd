/* snapshot.c - the snapshot writer (see snapshot.h and
 * docs/swiftsph/snapshots.md): checking the input, the particle datasets
 * and the file.
 *
 * snapshot_write checks the caller's header, grid and particle groups,
 * writes the whole file under a temporary name in the target directory
 * (metadata groups first, snapshot_metadata.c; then for each particle group
 * its PartType<n> group with one dataset per field, gathered from the
 * strided caller data - in cell order when a grid is given,
 * snapshot_cells.c - into a buffer of ROWS_PER_BLOCK particles at a time;
 * then the Cells group), closes it and publishes it over the final name
 * (atomic_file.h). */
#define _POSIX_C_SOURCE 200809L

#include "io/snapshot.h"

#include "io/atomic_file.h"
#include "io/snapshot_internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Particles converted per block: 64 Ki rows of 3 doubles are 1.5 MiB. */
enum { ROWS_PER_BLOCK = 1 << 16 };

static const char COORDINATES[] = "Coordinates";

/* Symbols of the base units, as SWIFT names them, and their cgs units. */
static const char *const unit_symbols[UNIT_BASE_COUNT] = {"U_M", "U_L", "U_t", "U_I",
                                                          "U_T"};
static const char *const cgs_symbols[UNIT_BASE_COUNT] = {"g", "cm", "s", "A", "K"};

/* Every policy bit a caller may set (enum snapshot_policy). */
static const unsigned KNOWN_POLICIES =
    SNAPSHOT_POLICY_STEAL | SNAPSHOT_POLICY_HYDRO | SNAPSHOT_POLICY_SELF_GRAVITY |
    SNAPSHOT_POLICY_RECONSTRUCT_MULTIPOLES | SNAPSHOT_POLICY_TIME_STEP_LIMITER;

/* ---- Checking the caller's input ------------------------------------------ */

size_t snapshot_component_size(enum io_type type) {
  switch (type) {
  case IO_FLOAT: return sizeof(float);
  case IO_DOUBLE: return sizeof(double);
  case IO_INT64: return sizeof(int64_t);
  }
  return 0;
}

const char *snapshot_group_name(int type, char *buf, size_t size) {
  snprintf(buf, size, "PartType%d", type);
  return buf;
}

const struct io_field *snapshot_coordinates(const struct io_particle_group *g) {
  for (int i = 0; i < g->field_count; i++) {
    if (strcmp(g->fields[i].name, COORDINATES) == 0) return &g->fields[i];
  }
  return NULL;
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

static int check_constants(struct h5_status *s, const struct io_constant *list,
                           int count) {
  if (count < 0 || (count > 0 && !list))
    return h5u_fail(s, "%d physical constants given without a list", count);
  for (int i = 0; i < count; i++) {
    if (!list[i].name || !*list[i].name || strchr(list[i].name, '/'))
      return h5u_fail(s, "physical constant %d has no name or a '/' in it", i);
    if (!isfinite(list[i].cgs))
      return h5u_fail(s, "physical constant %s is %g", list[i].name, list[i].cgs);
  }
  return 0;
}

static int check_run(struct h5_status *s, const struct snapshot_header *h) {
  for (int axis = 0; axis < 3; axis++) {
    if (!isfinite(h->box[axis]) || h->box[axis] <= 0.0)
      return h5u_fail(s, "BoxSize[%d] is %g; it must be finite and positive", axis,
                      h->box[axis]);
  }
  if (!isfinite(h->time)) return h5u_fail(s, "the time is %g", h->time);
  if (!(h->time_base >= 0.0) || !isfinite(h->time_base))
    return h5u_fail(s, "the time base is %g; it must be finite and >= 0", h->time_base);
  if (h->policies & ~KNOWN_POLICIES)
    return h5u_fail(s, "unknown policy bits 0x%x", h->policies & ~KNOWN_POLICIES);
  for (int type = 0; type < SNAPSHOT_PARTICLE_TYPES; type++) {
    if (!isfinite(h->initial_mass[type]) || h->initial_mass[type] < 0.0)
      return h5u_fail(s, "InitialMassTable[%d] is %g", type, h->initial_mass[type]);
  }
  return h->cells ? snapshot_check_cells(s, h->cells) : 0;
}

static int check_header(struct h5_status *s, const struct snapshot_header *h) {
  if (!h) return h5u_fail(s, "no header given");
  if (!h->units) return h5u_fail(s, "the header has no unit system");
  struct sph_error units_error;
  if (units_check(h->units, "the header's unit system", &units_error) < 0)
    return h5u_fail(s, "%s", units_error.msg);
  if (check_run(s, h) < 0 ||
      check_attributes(s, "HydroScheme", h->hydro_scheme, h->hydro_scheme_count) < 0 ||
      check_attributes(s, "GravityScheme", h->gravity_scheme,
                       h->gravity_scheme_count) < 0 ||
      check_attributes(s, "UnusedParameters", h->unused_parameters,
                       h->unused_parameter_count) < 0 ||
      check_constants(s, h->constants, h->constant_count) < 0)
    return -1;
  return check_attributes(s, "Parameters", h->parameters, h->parameter_count);
}

/* Field f of the particle group named `group`, which has `rows` particles. */
static int check_field(struct h5_status *s, const char *group, const struct io_field *f,
                       long long rows) {
  if (!f->name || !*f->name || strchr(f->name, '/'))
    return h5u_fail(s, "%s: field name '%s' is empty or has a '/'", group,
                    f->name ? f->name : "(null)");
  const size_t size = snapshot_component_size(f->type);
  if (size == 0)
    return h5u_fail(s, "%s: field %s has unknown type %d", group, f->name, (int)f->type);
  if (f->components != 1 && f->components != 3)
    return h5u_fail(s, "%s: field %s has %d components (1 or 3 allowed)", group, f->name,
                    f->components);
  if (rows > 0 && !f->data) return h5u_fail(s, "%s: field %s has no data", group, f->name);
  if (rows > 0 && f->stride < (size_t)f->components * size)
    return h5u_fail(s, "%s: field %s has stride %zu, less than its value's %zu bytes",
                    group, f->name, f->stride, (size_t)f->components * size);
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
  snapshot_group_name(g->type, group, sizeof group);
  if (g->count < 0) return h5u_fail(s, "%s: %lld particles", group, g->count);
  if (g->field_count < 0 || (g->field_count > 0 && !g->fields))
    return h5u_fail(s, "%s: %d fields given without a table", group, g->field_count);
  for (int i = 0; i < g->field_count; i++) {
    const struct io_field *f = &g->fields[i];
    if (check_field(s, group, f, g->count) < 0) return -1;
    for (int j = 0; j < i; j++) {
      if (strcmp(f->name, g->fields[j].name) == 0)
        return h5u_fail(s, "%s: field %s is given twice", group, f->name);
    }
  }
  if (!snapshot_coordinates(g))
    return h5u_fail(s, "%s: no %s field given", group, COORDINATES);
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

/* The PartType<n> group being written: its id, its name for messages, the
 * rows of its datasets and which particle each row holds (NULL: row i is
 * particle i). */
struct open_group {
  hid_t id;
  char name[16];
  long long rows;
  const long long *order;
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

/* Copies the particles of rows first .. first+count-1 of f into buffer, one
 * value after the other. */
static void gather_rows(const struct open_group *g, const struct io_field *f,
                        long long first, long long count, char *buffer) {
  const size_t row_bytes = (size_t)f->components * snapshot_component_size(f->type);
  const char *data = f->data;
  for (long long r = first; r < first + count; r++) {
    const long long particle = g->order ? g->order[r] : r;
    memcpy(buffer + (size_t)(r - first) * row_bytes, data + (size_t)particle * f->stride,
           row_bytes);
  }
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
  char *buffer = malloc((size_t)block * f->components * snapshot_component_size(f->type));
  if (!buffer) {
    h5u_fail(s, "out of memory for a block of field %s", f->name);
    return;
  }
  for (long long first = 0; first < rows && !s->failed; first += block) {
    const long long count = rows - first < block ? rows - first : block;
    gather_rows(g, f, first, count, buffer);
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

/* SWIFT's counts on each particle group (the file holds all particles:
 * NumberOfParticles is also the total). */
static void write_group_counts(struct h5_status *s, const struct open_group *g,
                               int field_count) {
  h5u_write_numbers(s, g->id, "NumberOfParticles", H5T_STD_I64LE, H5T_NATIVE_LLONG,
                    &g->rows, 1);
  h5u_write_numbers(s, g->id, "TotalNumberOfParticles", H5T_STD_I64LE, H5T_NATIVE_LLONG,
                    &g->rows, 1);
  h5u_write_int(s, g->id, "NumberOfFields", field_count);
}

static void write_particle_group(struct h5_status *s, hid_t file,
                                 const struct io_particle_group *particles,
                                 const long long *order, const struct unit_system *units) {
  struct open_group g = {.rows = particles->count, .order = order};
  snapshot_group_name(particles->type, g.name, sizeof g.name);
  g.id = h5u_create_group(s, file, g.name);
  if (g.id < 0) return;
  write_group_counts(s, &g, particles->field_count);
  for (int i = 0; i < particles->field_count && !s->failed; i++)
    write_field(s, &g, &particles->fields[i], units);
  H5Gclose(g.id);
}

/* Each group's datasets (in cell order with a grid), then the Cells group.
 * A group's row order is freed once its datasets are written, so at most
 * one is held at a time. */
static void write_particle_groups(struct h5_status *s, hid_t file,
                                  const struct snapshot_header *h,
                                  const struct io_particle_group *groups, int count) {
  struct cell_index indices[SNAPSHOT_PARTICLE_TYPES] = {{0}};
  for (int i = 0; i < count && !s->failed; i++) {
    if (h->cells && cell_index_build(s, h->cells, &groups[i], &indices[i]) < 0) break;
    write_particle_group(s, file, &groups[i], indices[i].order, h->units);
    cell_index_free_order(&indices[i]);
  }
  if (h->cells) snapshot_write_cells(s, file, h->cells, groups, indices, count);
  for (int i = 0; i < count; i++)
    cell_index_free(&indices[i]);
}

/* ---- The file ------------------------------------------------------------- */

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
  snapshot_write_metadata(s, file, h, groups, group_count);
  write_particle_groups(s, file, h, groups, group_count);
  errno = 0;
  const herr_t closed = H5Fclose(file);
  const int error = errno;
  char cause[128];
  if (closed < 0)
    h5u_fail(s, "closing (and so flushing) '%s' failed%s", tmp,
             system_cause(error, cause, sizeof cause));
  return s->failed ? -1 : 0;
}

int snapshot_write(const char *path, const struct snapshot_header *h,
                   const struct io_particle_group *groups, int group_count,
                   struct sph_error *e) {
  struct h5_status s = {.kind = "snapshot", .path = path ? path : "", .e = e};
  struct atomic_file out;
  char why[sizeof e->msg];
  if (!*s.path) return h5u_fail(&s, "no path given");
  if (check_header(&s, h) < 0 || check_groups(&s, groups, group_count) < 0) return -1;
  if (atomic_begin(&out, s.path, why, sizeof why) < 0) return h5u_fail(&s, "%s", why);
  struct h5u_saved saved;
  h5u_enter(&saved);
  int status = write_file(&s, out.tmp, h, groups, group_count);
  h5u_leave(&saved);
  if (status == 0 && atomic_publish(&out, why, sizeof why) < 0)
    status = h5u_fail(&s, "%s", why);
  if (status < 0) atomic_abandon(&out);
  return status;
}
