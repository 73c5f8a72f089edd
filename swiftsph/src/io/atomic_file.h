/* atomic_file.h - publishing a file so that it appears under its name
 * complete or not at all.
 *
 * The writer writes `<dir>/.<name>.tmp` in the directory of the final path,
 * closes it, and atomic_publish fsyncs it, renames it over the final name
 * (rename() within a directory is atomic: a reader, or a run that crashes,
 * sees the previous file or the complete new one, never a truncated file)
 * and fsyncs the directory.  The snapshot and XDMF writers publish their
 * files this way.  Two processes must not write the same path at once
 * (they would share the temporary). */
#ifndef SWIFTSPH_IO_ATOMIC_FILE_H
#define SWIFTSPH_IO_ATOMIC_FILE_H

#include <stddef.h>

enum { ATOMIC_MAX_PATH = 4096 };

struct atomic_file {
  const char *path;          /* the final name */
  char tmp[ATOMIC_MAX_PATH]; /* <dir>/.<name>.tmp */
  char dir[ATOMIC_MAX_PATH]; /* <dir>/, or "." for a bare name */
};

/* Fills f for `path` and checks that its directory exists and is writable.
 * Returns 0, or -1 with a one-line cause in why (e.g. "cannot write into
 * directory 'out/': No such file or directory"). */
int atomic_begin(struct atomic_file *f, const char *path, char *why, size_t why_size);

/* Makes the closed temporary durable and renames it over f->path.
 * Returns 0, or -1 with the cause in why; the temporary is then left for
 * the caller to remove (atomic_abandon). */
int atomic_publish(const struct atomic_file *f, char *why, size_t why_size);

/* Removes the temporary (after a failure). */
void atomic_abandon(const struct atomic_file *f);

#endif
