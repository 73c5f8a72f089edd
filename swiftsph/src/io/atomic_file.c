/* atomic_file.c - the temporary name, its fsync and rename (atomic_file.h). */
#define _POSIX_C_SOURCE 200809L

#include "io/atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int atomic_begin(struct atomic_file *f, const char *path, char *why, size_t why_size) {
  f->path = path;
  const char *slash = strrchr(path, '/');
  const char *name = slash ? slash + 1 : path;
  if (!*name) {
    snprintf(why, why_size, "the path names a directory, not a file");
    return -1;
  }
  const int dir_length = slash ? (int)(slash - path) + 1 : 0;
  if (snprintf(f->tmp, sizeof f->tmp, "%.*s.%s.tmp", dir_length, path, name) >=
      (int)sizeof f->tmp) {
    snprintf(why, why_size, "the path is too long");
    return -1;
  }
  if (dir_length)
    snprintf(f->dir, sizeof f->dir, "%.*s", dir_length, path);
  else
    snprintf(f->dir, sizeof f->dir, ".");
  if (access(f->dir, W_OK | X_OK) != 0) {
    snprintf(why, why_size, "cannot write into directory '%s': %s", f->dir,
             strerror(errno));
    return -1;
  }
  return 0;
}

static int sync_file(const char *tmp, char *why, size_t why_size) {
  int fd = open(tmp, O_RDONLY);
  if (fd < 0 || fsync(fd) != 0) {
    const int error = errno;
    if (fd >= 0) close(fd);
    snprintf(why, why_size, "cannot fsync '%s': %s", tmp, strerror(error));
    return -1;
  }
  if (close(fd) != 0) {
    snprintf(why, why_size, "cannot close '%s': %s", tmp, strerror(errno));
    return -1;
  }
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

int atomic_publish(const struct atomic_file *f, char *why, size_t why_size) {
  if (sync_file(f->tmp, why, why_size) < 0) return -1;
  if (rename(f->tmp, f->path) != 0) {
    snprintf(why, why_size, "cannot rename '%s' to it: %s", f->tmp, strerror(errno));
    return -1;
  }
  sync_directory(f->dir);
  return 0;
}

void atomic_abandon(const struct atomic_file *f) { remove(f->tmp); }
