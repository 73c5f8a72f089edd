/* build_info.h - what program a file was written by: swiftsph's version,
 * the git state of the sources it was built from, the compiler and its
 * flags.  Snapshots record these in their Code group; `swiftsph --version`
 * prints them.
 *
 * The values are compiled in from build_info.c, which the build generates
 * (build_info.cmake, from build_info.c.in) at configure time and again at
 * every build, so the git revision is the one the binary was built from;
 * outside a git checkout the git fields say so. */
#ifndef SWIFTSPH_IO_BUILD_INFO_H
#define SWIFTSPH_IO_BUILD_INFO_H

struct build_info {
  const char *version;       /* swiftsph's own, e.g. "0.1.0" */
  const char *git_revision;  /* `git describe --tags --always`, "-dirty"
                                appended when tracked files differ from
                                the commit */
  const char *git_branch;    /* "HEAD" on a detached checkout */
  const char *git_date;      /* the commit's date, "2026-07-16 17:04:57 +0200" */
  const char *compiler_name; /* CMake's id: "GNU", "Clang", ... */
  const char *compiler_version;
  const char *cflags;        /* the flags swiftsph's sources were compiled with */
  const char *configuration; /* the CMake options of the build */
};

const struct build_info *build_info(void);

#endif
