/* test_xdmf.c - tests of the XDMF series writer (io/xdmf.h).
 *
 * Writes small snapshots with snapshot_write (gas with float, double and
 * integer fields, dark matter, one with an empty group) and checks the XMF
 * text: one time step per existing snapshot in the given order with its
 * time, a point set per type with particles, each dataset with its shape,
 * number type and precision, referred to by the snapshot's bare name; a
 * snapshot that no longer exists left out; the file replaced whole
 * (nothing left under a temporary name).  And the failures: a file that is
 * not a snapshot, a missing directory.  tests/swiftsph/xdmf_check.py checks
 * the XML of real runs with an XML parser and h5py, and ParaView. */
#define _POSIX_C_SOURCE 200809L

#include "io/snapshot.h"
#include "io/xdmf.h"
#include "io_test_support.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct unit_system UNITS = {1, 1, 1, 1, 1};

struct particle {
  double x[3];
  float v[3];
  float rho;
  long long id;
};

enum { N = 10 };

/* Snapshot `path` at `time` of N gas particles and dm_count dark-matter
 * ones (0: a dark-matter group without particles). */
static int write_snapshot(const char *path, double time, int dm_count) {
  struct particle p[N];
  for (int i = 0; i < N; i++)
    p[i] = (struct particle){{0.1 * i, 0.5, 0.5}, {1, 2, 3}, 1.0f + i, 100 + i};
  const struct io_field gas[4] = {
      {"Coordinates", "", IO_DOUBLE, 3, p[0].x, sizeof p[0], {0, 1, 0, 0, 0}, 1},
      {"Velocities", "", IO_FLOAT, 3, p[0].v, sizeof p[0], {0, 1, -1, 0, 0}, 0},
      {"Densities", "", IO_FLOAT, 1, &p[0].rho, sizeof p[0], {1, -3, 0, 0, 0}, -3},
      {"ParticleIDs", "", IO_INT64, 1, &p[0].id, sizeof p[0], {0}, 0}};
  const struct io_particle_group groups[2] = {{0, N, gas, 4}, {1, dm_count, gas, 1}};
  struct snapshot_header h = {.box = {1, 1, 1}, .time = time, .units = &UNITS};
  struct sph_error e = {""};
  const int rc = snapshot_write(path, &h, groups, 2, &e);
  if (rc) fprintf(stderr, "unexpected error: %s\n", e.msg);
  return rc;
}

/* The whole file as text (static: one at a time). */
static const char *read_text(const char *path) {
  static char text[1 << 16];
  text[0] = '\0';
  FILE *f = fopen(path, "r");
  if (!f) return text;
  const size_t n = fread(text, 1, sizeof text - 1, f);
  text[n] = '\0';
  fclose(f);
  return text;
}

static int occurrences(const char *text, const char *part) {
  int n = 0;
  for (const char *p = strstr(text, part); p; p = strstr(p + 1, part))
    n++;
  return n;
}

static void check_series(const char *text) {
  /* Three time steps, in order, a.hdf5's first. */
  CHECK(occurrences(text, "CollectionType=\"Spatial\"") == 3);
  const char *t1 = strstr(text, "<Time Type=\"Single\" Value=\"0.25\"/>");
  const char *t2 = strstr(text, "<Time Type=\"Single\" Value=\"0.5\"/>");
  const char *t3 = strstr(text, "<Time Type=\"Single\" Value=\"1.0000000000000002\"/>");
  CHECK(t1 && t2 && t3 && t1 < t2 && t2 < t3);
  CHECK(strstr(text, "gone.hdf5") == NULL);
  /* Gas in every snapshot, dark matter where it has particles. */
  CHECK(occurrences(text, "<Grid Name=\"Gas\" GridType=\"Uniform\">") == 3);
  CHECK(occurrences(text, "<Grid Name=\"DM\" GridType=\"Uniform\">") == 2);
  CHECK(occurrences(text, "<Topology TopologyType=\"Polyvertex\" Dimensions=\"10\"/>") ==
        5);
  CHECK_CONTAINS(text, "<Geometry GeometryType=\"XYZ\">\n<DataItem Dimensions=\"10 3\" "
                       "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">a.hdf5:/"
                       "PartType0/Coordinates</DataItem>\n</Geometry>");
  CHECK_CONTAINS(text, "<Attribute Name=\"Velocities\" AttributeType=\"Vector\" "
                       "Center=\"Node\">\n<DataItem Dimensions=\"10 3\" "
                       "NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">b.hdf5:/"
                       "PartType0/Velocities");
  CHECK_CONTAINS(text, "<Attribute Name=\"Densities\" AttributeType=\"Scalar\" "
                       "Center=\"Node\">\n<DataItem Dimensions=\"10\" NumberType=\"Float\" "
                       "Precision=\"4\"");
  CHECK_CONTAINS(text, "<DataItem Dimensions=\"10\" NumberType=\"Int\" Precision=\"8\" "
                       "Format=\"HDF\">c.hdf5:/PartType0/ParticleIDs</DataItem>");
  CHECK_CONTAINS(text, "c.hdf5:/PartType1/Coordinates");
  CHECK(strstr(text, "b.hdf5:/PartType1") == NULL);
  CHECK_CONTAINS(text, "</Grid>\n</Domain>\n</Xdmf>\n");
}

static void test_series(const char *dir) {
  char path[4096], xmf[4096];
  CHECK(write_snapshot(io_join(path, sizeof path, dir, "a.hdf5"), 0.25, N) == 0);
  CHECK(write_snapshot(io_join(path, sizeof path, dir, "b.hdf5"), 0.5, 0) == 0);
  CHECK(write_snapshot(io_join(path, sizeof path, dir, "c.hdf5"), 1.0000000000000002, N) ==
        0);
  const char *names[4] = {"a.hdf5", "gone.hdf5", "b.hdf5", "c.hdf5"};
  struct sph_error e = {""};
  io_join(xmf, sizeof xmf, dir, "series.xmf");
  CHECK(xdmf_write_series(xmf, names, 4, &e) == 0);
  if (e.msg[0]) fprintf(stderr, "unexpected error: %s\n", e.msg);
  check_series(read_text(xmf));
  CHECK(io_count_entries(dir, 4) == 4); /* no temporary */
  /* Rewritten whole: now only a.hdf5. */
  CHECK(xdmf_write_series(xmf, names, 1, &e) == 0);
  CHECK(occurrences(read_text(xmf), "CollectionType=\"Spatial\"") == 1);
}

/* A snapshot name that is not an HDF5 file fails, naming it, and leaves
 * the previous XMF file as it was. */
static void test_not_a_snapshot(const char *dir) {
  char path[4096], xmf[4096];
  FILE *f = fopen(io_join(path, sizeof path, dir, "text.hdf5"), "w");
  CHECK(f != NULL);
  if (f) fputs("not HDF5\n", f), fclose(f);
  io_join(xmf, sizeof xmf, dir, "series.xmf");
  char before[1 << 16];
  snprintf(before, sizeof before, "%s", read_text(xmf));
  const char *names[2] = {"a.hdf5", "text.hdf5"};
  struct sph_error e = {""};
  CHECK(xdmf_write_series(xmf, names, 2, &e) == -1);
  CHECK_CONTAINS(e.msg, "XDMF file '");
  CHECK_CONTAINS(e.msg, "cannot open snapshot '");
  CHECK_CONTAINS(e.msg, "text.hdf5");
  CHECK(strcmp(read_text(xmf), before) == 0);
  CHECK(io_count_entries(dir, 5) == 5);
}

static void test_missing_directory(const char *dir) {
  char xmf[4096];
  const char *names[1] = {"a.hdf5"};
  struct sph_error e = {""};
  CHECK(xdmf_write_series(io_join(xmf, sizeof xmf, dir, "missing/series.xmf"), names, 1,
                          &e) == -1);
  CHECK_CONTAINS(e.msg, "No such file or directory");
  CHECK(xdmf_write_series(NULL, names, 1, &e) == -1);
  CHECK_CONTAINS(e.msg, "no path given");
}

int main(void) {
  char dir[4096];
  io_make_scratch_dir(dir, sizeof dir);
  test_series(dir);
  test_not_a_snapshot(dir);
  test_missing_directory(dir);
  io_remove_scratch_dir(dir);
  return io_test_status();
}
