/* io_test_support.c - checks with counted failures and scratch directories
 * for the io module's tests (see io_test_support.h). */
#define _POSIX_C_SOURCE 200809L

#include "io_test_support.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int failures;

void io_check(int ok, const char *file, int line, const char *what) {
  if (ok) return;
  fprintf(stderr, "%s:%d: check failed: %s\n", file, line, what);
  failures++;
}

void io_check_contains(const char *text, const char *part, const char *file, int line) {
  if (text && strstr(text, part)) return;
  fprintf(stderr, "%s:%d: check failed: \"%s\" does not contain \"%s\"\n", file, line,
          text ? text : "(null)", part);
  failures++;
}

void io_check_text(const char *got, const char *want, const char *file, int line,
                   const char *what) {
  if (got && strcmp(got, want) == 0) return;
  fprintf(stderr, "%s:%d: check failed: %s is \"%s\", want \"%s\"\n", file, line, what,
          got ? got : "(null)", want);
  failures++;
}

void io_check_close(double got, double want, double tolerance, const char *file, int line,
                    const char *what) {
  if (fabs(got - want) <= tolerance * fabs(want)) return;
  fprintf(stderr, "%s:%d: check failed: %s is %.17g, want %.17g (relative tolerance %g)\n",
          file, line, what, got, want, tolerance);
  failures++;
}

int io_test_status(void) {
  if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
  return failures ? 1 : 0;
}

void io_make_scratch_dir(char *dir, size_t size) {
  const char *base = getenv("TMPDIR");
  snprintf(dir, size, "%s/swiftsph-io-test-XXXXXX", base && *base ? base : "/tmp");
  if (!mkdtemp(dir)) {
    perror("mkdtemp");
    exit(2);
  }
}

int io_count_entries(const char *dir, int expected) {
  DIR *d = opendir(dir);
  if (!d) return -1;
  int count = 0;
  const struct dirent *entry;
  while ((entry = readdir(d)))
    count += strcmp(entry->d_name, ".") != 0 && strcmp(entry->d_name, "..") != 0;
  if (count != expected) {
    rewinddir(d);
    while ((entry = readdir(d)))
      fprintf(stderr, "  %s holds: %s\n", dir, entry->d_name);
  }
  closedir(d);
  return count;
}

void io_remove_scratch_dir(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return;
  const struct dirent *entry;
  char path[4096];
  while ((entry = readdir(d))) {
    if (strcmp(entry->d_name, ".") != 0 && strcmp(entry->d_name, "..") != 0)
      unlink(io_join(path, sizeof path, dir, entry->d_name));
  }
  closedir(d);
  rmdir(dir);
}

const char *io_join(char *path, size_t size, const char *dir, const char *name) {
  snprintf(path, size, "%s/%s", dir, name);
  return path;
}

int io_read_numbers(hid_t file, const char *object, const char *name, hid_t mem_type,
                    void *out, hssize_t count) {
  hid_t attr = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) {
    fprintf(stderr, "no attribute %s/%s\n", object, name);
    return -1;
  }
  hid_t space = H5Aget_space(attr);
  const int ok = H5Sget_simple_extent_ndims(space) == 1 &&
                 H5Sget_simple_extent_npoints(space) == count &&
                 H5Aread(attr, mem_type, out) >= 0;
  H5Sclose(space);
  H5Aclose(attr);
  if (!ok)
    fprintf(stderr, "%s/%s is not a 1-D array of %lld\n", object, name, (long long)count);
  return ok ? 0 : -1;
}

int io_read_dataset(hid_t file, const char *path, hid_t mem_type, void *out, hsize_t rows,
                    int components) {
  hid_t dataset = H5Dopen2(file, path, H5P_DEFAULT);
  if (dataset < 0) {
    fprintf(stderr, "no dataset %s\n", path);
    return -1;
  }
  hid_t space = H5Dget_space(dataset);
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_dims(space, dims, NULL);
  const int ok = rank == (components == 1 ? 1 : 2) && dims[0] == rows &&
                 (rank == 1 || dims[1] == (hsize_t)components) &&
                 H5Dread(dataset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) >= 0;
  H5Sclose(space);
  H5Dclose(dataset);
  if (!ok)
    fprintf(stderr, "%s: rank %d, %llu rows: not as expected\n", path, rank,
            (unsigned long long)dims[0]);
  return ok ? 0 : -1;
}
