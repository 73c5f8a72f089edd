/* hdf5_util.h - the small HDF5 helpers that swiftsph's snapshot writer and
 * IC reader share.
 *
 * Work on a file goes through a `struct h5_status`, a sticky error: every helper does
 * nothing once a step has failed, and the first failure is kept as one line
 * naming the file and the object (group, attribute).  A writer can then call
 * a row of helpers and look at s->failed once at the end.
 *
 * Numbers are stored as 1-D arrays (a single number as an array of one) and
 * strings as fixed-length, NUL-padded byte strings: that is what SWIFT
 * writes and what swiftsimio, yt and pynbody expect.
 *
 * Everything here expects HDF5's automatic error printing to be off (see
 * h5u_enter); errors are reported through struct sph_error instead. */
#ifndef SWIFTSPH_IO_HDF5_UTIL_H
#define SWIFTSPH_IO_HDF5_UTIL_H

#include "error.h"

#include <hdf5.h>

/* HDF5's error-printing handler, saved while it is switched off. */
struct h5u_saved {
  H5E_auto2_t handler;
  void *data;
};

/* To be called before any HDF5 call of the io module (and h5u_leave after
 * the last one).  Switches off HDF5's printing of its error stack (saving
 * the handler in saved), so that failures are only reported through struct
 * sph_error.  Also, when it comes before the process's first HDF5 call,
 * tells HDF5 not to clean up at exit (H5dont_atexit): HDF5 before 1.14.1
 * frees a file whose H5Fclose failed (a full disk) but keeps its id, and its
 * exit-time cleanup then crashes on it.  The io module closes every file it
 * opens, so nothing is lost; a file that other code leaves open at exit is
 * not flushed. */
void h5u_enter(struct h5u_saved *saved);

/* Restores the handler that h5u_enter saved. */
void h5u_leave(const struct h5u_saved *saved);

/* The state of one file being written or read: what it is and its path
 * (for messages: "snapshot 'out/snap.hdf5': ..."), where the first error
 * goes, and whether a step has failed. */
struct h5_status {
  const char *kind;
  const char *path;
  struct sph_error *e;
  int failed;
};

/* Records a failure in s (only the first one is kept: it names the cause,
 * later ones are consequences) and returns -1.  The message is prefixed
 * with the file's kind and path. */
int h5u_fail(struct h5_status *s, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Creates group `name` under loc and returns it (the caller closes it with
 * H5Gclose), or records a failure and returns H5I_INVALID_HID.  Does nothing
 * and returns H5I_INVALID_HID when s has already failed. */
hid_t h5u_create_group(struct h5_status *s, hid_t loc, const char *name);

/* Writes attribute `name` of loc: `count` values (count >= 1) of memory type
 * mem_type from `values`, stored as file type file_type in a 1-D array.
 * Records a failure naming the object and the attribute. */
void h5u_write_numbers(struct h5_status *s, hid_t loc, const char *name, hid_t file_type,
                       hid_t mem_type, const void *values, int count);

/* h5u_write_numbers for one double (stored as a 64-bit float). */
void h5u_write_double(struct h5_status *s, hid_t loc, const char *name, double value);

/* h5u_write_numbers for one int (stored as a 32-bit integer). */
void h5u_write_int(struct h5_status *s, hid_t loc, const char *name, int value);

/* Writes attribute `name` of loc as a fixed-length byte string holding text
 * (NULL is written as the empty string). */
void h5u_write_string(struct h5_status *s, hid_t loc, const char *name, const char *text);

/* Writes dataset `name` of loc: rows x columns values (a 1-D dataset when
 * columns is 1) of memory type mem_type from `values`, stored as
 * file_type.  Records a failure naming the dataset. */
void h5u_write_dataset(struct h5_status *s, hid_t loc, const char *name, hid_t file_type,
                       hid_t mem_type, const void *values, long long rows, int columns);

/* Writes 1-D dataset `name` of loc holding `count` fixed-length strings of
 * `width` bytes each (NUL-padded), the i-th at texts + i * width. */
void h5u_write_text_dataset(struct h5_status *s, hid_t loc, const char *name,
                            const char *texts, int count, size_t width);

/* Reads numeric attribute `name` of loc, converted to mem_type, into out,
 * which has room for `max` values.  Returns the attribute's number of values
 * (nothing is read when that exceeds max), 0 when loc has no such
 * attribute, or -1 when it is not a number (e.g. a string) or cannot be
 * read. */
int h5u_read_numbers(hid_t loc, const char *name, hid_t mem_type, void *out, int max);

#endif
