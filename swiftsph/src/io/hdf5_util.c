/* hdf5_util.c - attribute and group helpers with a sticky error (see
 * hdf5_util.h): each writer returns early once the status has failed, and
 * the first failure names the file, the HDF5 object and the attribute. */
#include "io/hdf5_util.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void h5u_enter(struct h5u_saved *saved) {
  H5dont_atexit(); /* see hdf5_util.h; does nothing once HDF5 has started */
  H5Eget_auto2(H5E_DEFAULT, &saved->handler, &saved->data);
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

void h5u_leave(const struct h5u_saved *saved) {
  H5Eset_auto2(H5E_DEFAULT, saved->handler, saved->data);
}

int h5u_fail(struct h5_status *s, const char *fmt, ...) {
  if (s->failed) return -1;
  s->failed = 1;
  char cause[sizeof s->e->msg];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(cause, sizeof cause, fmt, ap);
  va_end(ap);
  return sph_fail(s->e, "%s '%s': %s", s->kind, s->path, cause);
}

/* The HDF5 path of loc (e.g. "/Header") for messages. */
static const char *object_name(hid_t loc, char *buf, size_t size) {
  if (H5Iget_name(loc, buf, size) <= 0) snprintf(buf, size, "(unnamed object)");
  return buf;
}

static void fail_attribute(struct h5_status *s, hid_t loc, const char *name) {
  char where[256];
  h5u_fail(s, "cannot write attribute %s/%s", object_name(loc, where, sizeof where), name);
}

hid_t h5u_create_group(struct h5_status *s, hid_t loc, const char *name) {
  if (s->failed) return H5I_INVALID_HID;
  hid_t group = H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (group < 0) h5u_fail(s, "cannot create group %s", name);
  return group;
}

/* Creates attribute `name` of loc with the given type and space and writes
 * `values` (in mem_type) into it. */
static void write_attribute(struct h5_status *s, hid_t loc, const char *name,
                            hid_t file_type, hid_t mem_type, hid_t space,
                            const void *values) {
  hid_t attr = H5Acreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT);
  herr_t status = attr < 0 ? -1 : H5Awrite(attr, mem_type, values);
  if (attr >= 0 && H5Aclose(attr) < 0) status = -1;
  if (status < 0) fail_attribute(s, loc, name);
}

void h5u_write_numbers(struct h5_status *s, hid_t loc, const char *name, hid_t file_type,
                       hid_t mem_type, const void *values, int count) {
  if (s->failed) return;
  const hsize_t dims[1] = {(hsize_t)count};
  hid_t space = H5Screate_simple(1, dims, NULL);
  if (space < 0) {
    fail_attribute(s, loc, name);
    return;
  }
  write_attribute(s, loc, name, file_type, mem_type, space, values);
  H5Sclose(space);
}

void h5u_write_double(struct h5_status *s, hid_t loc, const char *name, double value) {
  h5u_write_numbers(s, loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, 1);
}

void h5u_write_int(struct h5_status *s, hid_t loc, const char *name, int value) {
  h5u_write_numbers(s, loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, &value, 1);
}

void h5u_write_string(struct h5_status *s, hid_t loc, const char *name, const char *text) {
  if (s->failed) return;
  if (!text) text = "";
  /* HDF5 has no zero-length string type: an empty text is one NUL byte,
   * which NUL padding reads back as "". */
  const size_t length = strlen(text) > 0 ? strlen(text) : 1;
  hid_t type = H5Tcopy(H5T_C_S1);
  hid_t space = H5Screate(H5S_SCALAR);
  if (type < 0 || space < 0 || H5Tset_size(type, length) < 0 ||
      H5Tset_strpad(type, H5T_STR_NULLPAD) < 0)
    fail_attribute(s, loc, name);
  else
    write_attribute(s, loc, name, type, type, space, text);
  if (space >= 0) H5Sclose(space);
  if (type >= 0) H5Tclose(type);
}

/* Writes all of `values` (memory type mem_type, of the extent of space)
 * into a new dataset `name` of loc stored as file_type. */
static void write_whole_dataset(struct h5_status *s, hid_t loc, const char *name,
                                hid_t file_type, hid_t mem_type, hid_t space,
                                const void *values) {
  hid_t dataset = H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT,
                             H5P_DEFAULT);
  herr_t status = dataset < 0 ? -1
                              : H5Dwrite(dataset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                         values);
  if (dataset >= 0 && H5Dclose(dataset) < 0) status = -1;
  if (status < 0) {
    char where[256];
    h5u_fail(s, "cannot write dataset %s/%s", object_name(loc, where, sizeof where), name);
  }
}

void h5u_write_dataset(struct h5_status *s, hid_t loc, const char *name, hid_t file_type,
                       hid_t mem_type, const void *values, long long rows, int columns) {
  if (s->failed) return;
  const hsize_t dims[2] = {(hsize_t)rows, (hsize_t)columns};
  hid_t space = H5Screate_simple(columns == 1 ? 1 : 2, dims, NULL);
  if (space < 0) {
    h5u_fail(s, "cannot make the shape of dataset %s", name);
    return;
  }
  write_whole_dataset(s, loc, name, file_type, mem_type, space, values);
  H5Sclose(space);
}

void h5u_write_text_dataset(struct h5_status *s, hid_t loc, const char *name,
                            const char *texts, int count, size_t width) {
  if (s->failed) return;
  const hsize_t dims[1] = {(hsize_t)count};
  hid_t type = H5Tcopy(H5T_C_S1);
  hid_t space = H5Screate_simple(1, dims, NULL);
  if (type < 0 || space < 0 || H5Tset_size(type, width) < 0 ||
      H5Tset_strpad(type, H5T_STR_NULLPAD) < 0)
    h5u_fail(s, "cannot make the type of dataset %s", name);
  else
    write_whole_dataset(s, loc, name, type, type, space, texts);
  if (space >= 0) H5Sclose(space);
  if (type >= 0) H5Tclose(type);
}

/* The number of values of attribute attr, or -1 when it holds no number. */
static int numeric_value_count(hid_t attr) {
  hid_t type = H5Aget_type(attr);
  H5T_class_t type_class = type < 0 ? H5T_NO_CLASS : H5Tget_class(type);
  if (type >= 0) H5Tclose(type);
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) return -1;
  hid_t space = H5Aget_space(attr);
  hssize_t count = space < 0 ? -1 : H5Sget_simple_extent_npoints(space);
  if (space >= 0) H5Sclose(space);
  return count <= 0 ? -1 : (int)count; /* an empty attribute holds no number */
}

int h5u_read_numbers(hid_t loc, const char *name, hid_t mem_type, void *out, int max) {
  htri_t exists = H5Aexists(loc, name);
  if (exists <= 0) return exists == 0 ? 0 : -1;
  hid_t attr = H5Aopen(loc, name, H5P_DEFAULT);
  if (attr < 0) return -1;
  int count = numeric_value_count(attr);
  if (count > 0 && count <= max && H5Aread(attr, mem_type, out) < 0) count = -1;
  H5Aclose(attr);
  return count;
}
