/* xdmf.c - writes the XMF file of a snapshot series (xdmf.h).
 *
 * For each snapshot: open it read-only, take Header/Time and, per
 * PartType<n> group with particles, the shape and number type of each
 * dataset; then write one spatial collection (a Polyvertex grid per type)
 * into the temporal collection.  XDMF 2 as SWIFT writes it, which
 * ParaView's and VisIt's XDMF readers open. */
#define _POSIX_C_SOURCE 200809L

#include "io/xdmf.h"

#include "io/atomic_file.h"
#include "io/hdf5_util.h"
#include "io/snapshot.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

enum { MAX_DATASETS = 64, MAX_NAME = 64 };

/* A dataset that XDMF can show as a point attribute. */
struct dataset_info {
  char name[MAX_NAME];
  hsize_t rows;
  int columns; /* 1 (scalar) or 3 (vector) */
  const char *number_type; /* "Float", "Int" or "UInt" */
  size_t precision;        /* bytes */
};

struct group_info {
  int type;
  hsize_t rows; /* of Coordinates */
  struct dataset_info items[MAX_DATASETS];
  int count;
};

/* ---- Reading a snapshot ------------------------------------------------------ */

static const char *number_type(hid_t type, size_t *precision) {
  *precision = H5Tget_size(type);
  switch (H5Tget_class(type)) {
  case H5T_FLOAT: return "Float";
  case H5T_INTEGER: return H5Tget_sign(type) == H5T_SGN_NONE ? "UInt" : "Int";
  default: return NULL;
  }
}

/* Fills d from dataset `name` of group; 0 when it is not a scalar or
 * vector per particle. */
static int describe_dataset(hid_t group, const char *name, struct dataset_info *d) {
  if (strlen(name) >= MAX_NAME) return 0;
  hid_t dataset = H5Dopen2(group, name, H5P_DEFAULT);
  if (dataset < 0) return 0;
  hid_t space = H5Dget_space(dataset), type = H5Dget_type(dataset);
  hsize_t dims[2] = {0, 0};
  const int rank = space < 0 ? -1 : H5Sget_simple_extent_ndims(space);
  if (rank == 1 || rank == 2) H5Sget_simple_extent_dims(space, dims, NULL);
  d->number_type = type < 0 ? NULL : number_type(type, &d->precision);
  d->rows = dims[0];
  d->columns = rank == 1 ? 1 : (int)dims[1];
  snprintf(d->name, sizeof d->name, "%s", name);
  if (type >= 0) H5Tclose(type);
  if (space >= 0) H5Sclose(space);
  H5Dclose(dataset);
  return d->number_type && (rank == 1 || (rank == 2 && dims[1] == 3));
}

/* H5Literate's callback (a link that is not a dataset fails to open as one
 * and is passed over). */
static herr_t add_dataset(hid_t group, const char *name, const H5L_info_t *info,
                          void *data) {
  (void)info;
  struct group_info *g = data;
  if (g->count < MAX_DATASETS && describe_dataset(group, name, &g->items[g->count]))
    g->count++;
  return 0;
}

/* The datasets of the group with as many rows as its Coordinates; returns
 * 0 when the group has no N x 3 Coordinates or no particles. */
static int describe_group(hid_t file, int type, struct group_info *g) {
  char name[24];
  snprintf(name, sizeof name, "PartType%d", type);
  *g = (struct group_info){.type = type};
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return 0;
  hid_t group = H5Gopen2(file, name, H5P_DEFAULT);
  if (group < 0) return 0;
  struct dataset_info coordinates = {.rows = 0};
  const int has_coordinates = describe_dataset(group, "Coordinates", &coordinates) &&
                              coordinates.columns == 3 && coordinates.rows > 0;
  if (has_coordinates)
    H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, NULL, add_dataset, g);
  H5Gclose(group);
  g->rows = coordinates.rows;
  int kept = 0;
  for (int i = 0; i < g->count; i++) {
    if (g->items[i].rows == g->rows) g->items[kept++] = g->items[i];
  }
  g->count = kept;
  return has_coordinates;
}

/* ---- Writing XML ----------------------------------------------------------------- */

/* text with XML's special characters escaped. */
static void put_escaped(FILE *out, const char *text) {
  for (const char *c = text; *c; c++) {
    switch (*c) {
    case '&': fputs("&amp;", out); break;
    case '<': fputs("&lt;", out); break;
    case '>': fputs("&gt;", out); break;
    case '"': fputs("&quot;", out); break;
    default: fputc(*c, out);
    }
  }
}

static void put_data_item(FILE *out, const char *snapshot, int type,
                          const struct dataset_info *d) {
  fprintf(out, "<DataItem Dimensions=\"%llu", (unsigned long long)d->rows);
  if (d->columns == 3) fputs(" 3", out);
  fprintf(out, "\" NumberType=\"%s\" Precision=\"%zu\" Format=\"HDF\">", d->number_type,
          d->precision);
  put_escaped(out, snapshot);
  fprintf(out, ":/PartType%d/", type);
  put_escaped(out, d->name);
  fputs("</DataItem>\n", out);
}

static void put_group(FILE *out, const char *snapshot, const struct group_info *g) {
  fprintf(out, "<Grid Name=\"%s\" GridType=\"Uniform\">\n", snapshot_type_name(g->type));
  fprintf(out, "<Topology TopologyType=\"Polyvertex\" Dimensions=\"%llu\"/>\n",
          (unsigned long long)g->rows);
  fputs("<Geometry GeometryType=\"XYZ\">\n", out);
  for (int i = 0; i < g->count; i++) {
    if (strcmp(g->items[i].name, "Coordinates") == 0)
      put_data_item(out, snapshot, g->type, &g->items[i]);
  }
  fputs("</Geometry>\n", out);
  for (int i = 0; i < g->count; i++) {
    const struct dataset_info *d = &g->items[i];
    fputs("<Attribute Name=\"", out);
    put_escaped(out, d->name);
    fprintf(out, "\" AttributeType=\"%s\" Center=\"Node\">\n",
            d->columns == 3 ? "Vector" : "Scalar");
    put_data_item(out, snapshot, g->type, d);
    fputs("</Attribute>\n", out);
  }
  fputs("</Grid>\n", out);
}

/* One time step: the snapshot's particle types at its time. */
static void put_snapshot(FILE *out, const char *snapshot, hid_t file, double time) {
  fputs("<Grid Name=\"", out);
  put_escaped(out, snapshot);
  fprintf(out, "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
               "<Time Type=\"Single\" Value=\"%.17g\"/>\n",
          time);
  for (int type = 0; type < SNAPSHOT_PARTICLE_TYPES; type++) {
    struct group_info g;
    if (describe_group(file, type, &g)) put_group(out, snapshot, &g);
  }
  fputs("</Grid>\n", out);
}

/* ---- The series --------------------------------------------------------------------- */

/* <dir>/<name>, or name when dir is "." */
static int snapshot_path(const struct atomic_file *f, const char *name, char *path,
                         size_t size) {
  const int n = strcmp(f->dir, ".") == 0 ? snprintf(path, size, "%s", name)
                                         : snprintf(path, size, "%s%s", f->dir, name);
  return n >= 0 && (size_t)n < size ? 0 : -1;
}

static int describe_snapshot(struct h5_status *s, FILE *out, const struct atomic_file *f,
                             const char *name) {
  char path[ATOMIC_MAX_PATH];
  if (snapshot_path(f, name, path, sizeof path) < 0)
    return h5u_fail(s, "the path of snapshot '%s' is too long", name);
  if (access(path, F_OK) != 0 && errno == ENOENT) return 0; /* removed: left out */
  hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return h5u_fail(s, "cannot open snapshot '%s'", path);
  double time = 0.0;
  hid_t header = H5Gopen2(file, "Header", H5P_DEFAULT);
  const int found =
      header < 0 ? -1 : h5u_read_numbers(header, "Time", H5T_NATIVE_DOUBLE, &time, 1);
  if (header >= 0) H5Gclose(header);
  if (found == 1) put_snapshot(out, name, file, time);
  H5Fclose(file);
  if (found != 1) return h5u_fail(s, "snapshot '%s' has no Header/Time", path);
  return 0;
}

static void put_series(struct h5_status *s, FILE *out, const struct atomic_file *f,
                       const char *const *snapshots, int count) {
  fputs("<?xml version=\"1.0\" ?>\n"
        "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
        "<Xdmf xmlns:xi=\"http://www.w3.org/2003/XInclude\" Version=\"2.1\">\n"
        "<Domain>\n"
        "<Grid Name=\"TimeSeries\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
        out);
  for (int i = 0; i < count && !s->failed; i++)
    describe_snapshot(s, out, f, snapshots[i]);
  fputs("</Grid>\n</Domain>\n</Xdmf>\n", out);
}

static int write_xml(struct h5_status *s, const struct atomic_file *f,
                     const char *const *snapshots, int count) {
  FILE *out = fopen(f->tmp, "w");
  if (!out) return h5u_fail(s, "cannot create '%s': %s", f->tmp, strerror(errno));
  put_series(s, out, f, snapshots, count);
  const int write_error = ferror(out);
  errno = 0;
  if (fclose(out) != 0 || write_error)
    h5u_fail(s, "cannot write '%s': %s", f->tmp,
             errno ? strerror(errno) : "write error");
  return s->failed ? -1 : 0;
}

int xdmf_write_series(const char *xmf_path, const char *const *snapshots, int count,
                      struct sph_error *e) {
  struct h5_status s = {.kind = "XDMF file", .path = xmf_path ? xmf_path : "", .e = e};
  struct atomic_file f;
  char why[sizeof e->msg];
  if (!*s.path) return h5u_fail(&s, "no path given");
  if (count < 0 || (count > 0 && !snapshots))
    return h5u_fail(&s, "%d snapshots given without a list", count);
  if (atomic_begin(&f, s.path, why, sizeof why) < 0) return h5u_fail(&s, "%s", why);
  struct h5u_saved saved;
  h5u_enter(&saved);
  int status = write_xml(&s, &f, snapshots, count);
  h5u_leave(&saved);
  if (status == 0 && atomic_publish(&f, why, sizeof why) < 0)
    status = h5u_fail(&s, "%s", why);
  if (status < 0) atomic_abandon(&f);
  return status;
}
