/* io_test_support.h - what the io module's tests share: CHECK macros that
 * print file:line and count failures (main returns io_test_status()), a
 * scratch directory per test run, so a test can see exactly which files a
 * call left behind, and readers of written files with the plain HDF5 C API
 * (not the module's own helpers). */
#ifndef SWIFTSPH_TESTS_IO_TEST_SUPPORT_H
#define SWIFTSPH_TESTS_IO_TEST_SUPPORT_H

#include <hdf5.h>
#include <stddef.h>

/* Counts a failure (and prints it) unless ok. */
void io_check(int ok, const char *file, int line, const char *what);

/* io_check that `text` contains `part` (both shown on failure). */
void io_check_contains(const char *text, const char *part, const char *file, int line);

/* io_check that the strings got and want are equal (both shown on
 * failure; a NULL got fails). */
void io_check_text(const char *got, const char *want, const char *file, int line,
                   const char *what);

/* io_check that |got - want| <= tolerance * |want| (both shown on failure). */
void io_check_close(double got, double want, double tolerance, const char *file, int line,
                    const char *what);

#define CHECK(cond) io_check((cond) != 0, __FILE__, __LINE__, #cond)
#define CHECK_CONTAINS(text, part) io_check_contains((text), (part), __FILE__, __LINE__)
#define CHECK_TEXT(got, want) io_check_text((got), (want), __FILE__, __LINE__, #got)
#define CHECK_CLOSE(got, want, tolerance)                                                  \
  io_check_close((got), (want), (tolerance), __FILE__, __LINE__, #got)

/* 0 when no check failed, 1 otherwise: main's return value. */
int io_test_status(void);

/* Creates a fresh empty directory under $TMPDIR (or /tmp) and writes its
 * path into dir (room for `size` bytes); aborts the test run if it cannot. */
void io_make_scratch_dir(char *dir, size_t size);

/* The number of entries of directory dir other than "." and "..", all of
 * them printed when it differs from `expected` (-1 when dir is unreadable). */
int io_count_entries(const char *dir, int expected);

/* Removes the files of dir and then dir itself (one level, as the tests
 * make it). */
void io_remove_scratch_dir(const char *dir);

/* `<dir>/<name>` into path (room for `size` bytes). */
const char *io_join(char *path, size_t size, const char *dir, const char *name);

/* Reads numeric attribute object/name of file, which must be a 1-D array of
 * `count` values, as mem_type into out.  Returns 0, or -1 (printed) when
 * it is missing or has another form. */
int io_read_numbers(hid_t file, const char *object, const char *name, hid_t mem_type,
                    void *out, hssize_t count);

/* Reads dataset path of file (rows x components, or rows for 1 component)
 * as mem_type into out.  Returns 0, or -1 (printed) when it is missing or
 * has another shape. */
int io_read_dataset(hid_t file, const char *path, hid_t mem_type, void *out, hsize_t rows,
                    int components);

#endif
