/* params.h - swiftsph's run-time parameters.
 *
 * The program declares every parameter it knows in one table of struct
 * param_spec.  Values then come in layers, and a higher layer wins whatever
 * the order of the calls:
 *
 *   table fallback < scene defaults (params_set_default)
 *                  < parameter files (params_read_file, SWIFT-style YAML)
 *                  < command-line overrides (params_override, -P S:k:v)
 *
 * Values are kept as text, with where each came from, until params_validate
 * parses every one by its type and checks ranges, choices and required
 * parameters; the typed getters then read the result.
 *
 * Errors in user input fill a struct sph_error with one line naming where
 * the value came from (path:line, -P, scene default), the Section:key and
 * the offending value, and return -1.  Mistakes of the program itself (a
 * malformed table, a name not in the table, a getter of the wrong type,
 * reading values before a successful params_validate) print a message to
 * stderr and abort. */
#ifndef SWIFTSPH_PARAMS_H
#define SWIFTSPH_PARAMS_H

#include <stdio.h>

#include "error.h"

enum param_type {
  PARAM_INT,
  PARAM_DOUBLE,
  PARAM_BOOL,
  PARAM_STRING,
  PARAM_VEC3
};

/* One parameter the program knows.  Booleans are 0/1/true/false/yes/no in
 * any case; a VEC3 is a YAML sequence of 3 numbers in a file and "[a,b,c]"
 * or "a,b,c" as text; numbers are C/YAML decimals (1e-7, 0., .5) and must
 * be finite. */
struct param_spec {
  const char *name;     /* "Section:key", each part non-empty, no other ':' */
  enum param_type type;
  const char *fallback; /* default as text; NULL: required (some layer must
                           give it) */
  double min, max;      /* inclusive range of an INT, DOUBLE or each VEC3
                           component; -HUGE_VAL/HUGE_VAL for none; unused
                           for BOOL and STRING */
  const char *choices;  /* STRING only: "a|b|c", or NULL for free text */
  const char *help;     /* one line: meaning and unit */
};

struct params;

/* A store for the count parameters of specs, each at its fallback.  specs is
 * not copied and must outlive the store.  Returns NULL only when out of
 * memory.  Aborts on a malformed table: a bad name, a name declared twice,
 * choices on a non-string, min > max on a number, or a fallback that does
 * not pass its own type, range and choices. */
struct params *params_create(const struct param_spec *specs, int count);

/* Frees the store and every string it returned.  NULL is allowed. */
void params_destroy(struct params *p);

/* Sets the scene layer's default of name ("Section:key") to value (copied).
 * Fails on a name not in the table (with the closest known name when one is
 * close) or out of memory.  The value itself is checked by params_validate. */
int params_set_default(struct params *p, const char *name, const char *value,
                       struct sph_error *e);

/* Reads the YAML parameter file at path into the file layer (a later file
 * wins over an earlier one).  The document must be a mapping of sections,
 * each a mapping of key to a value, a sequence of values for a VEC3, or
 * nothing.  An empty file gives no parameters.  Fails, naming path:line, on
 * an unreadable file (strerror), invalid YAML, another shape, an unknown
 * section or key (with the closest known one when close), a key or section
 * given twice, or a second document.  The values are checked by
 * params_validate.  On failure part of the file may already be stored. */
int params_read_file(struct params *p, const char *path, struct sph_error *e);

/* Sets a parameter in the override layer from "Section:key:value", split at
 * the first two ':' so that the value may hold more.  Fails on a missing
 * ':', an empty section or key, or a name not in the table. */
int params_override(struct params *p, const char *section_key_value,
                    struct sph_error *e);

/* Parses every effective value by its type and checks it against its range
 * or choices, and that every required parameter was given.  Fails on the
 * first problem in table order.  Must succeed before any getter,
 * params_foreach or params_write_used; setting a value afterwards requires
 * validating again. */
int params_validate(struct params *p, struct sph_error *e);

/* The validated value of name, which must be in the table with that type
 * (abort otherwise).  params_string's result lives as long as the store or
 * until that parameter is set again. */
long long params_int(const struct params *p, const char *name);
double params_double(const struct params *p, const char *name);
int params_bool(const struct params *p, const char *name);
const char *params_string(const struct params *p, const char *name);
void params_vec3(const struct params *p, const char *name, double out[3]);

/* 1 if a layer above the table fallback gave name, else 0.  Does not need
 * params_validate; aborts if name is not in the table. */
int params_is_given(const struct params *p, const char *name);

/* Calls fn once per parameter, in table order, with its name and validated
 * value as text in the form params_read_file reads back to the same value
 * (doubles in their shortest exact form, booleans as true/false, a VEC3 as
 * "[a, b, c]", strings as they are).  The strings live for the call only.
 * Neither this nor params_is_given counts as reading a parameter. */
void params_foreach(const struct params *p,
                    void (*fn)(void *ctx, const char *name, const char *value),
                    void *ctx);

/* The same over the parameters given above the table's fallback that the
 * program has not read (those of params_write_unused): what a snapshot's
 * UnusedParameters group lists. */
void params_foreach_unused(const struct params *p,
                           void (*fn)(void *ctx, const char *name,
                                      const char *value),
                           void *ctx);

/* Writes the validated value of every parameter the program has read (with
 * a getter, since the store was created) as a YAML parameter file grouped
 * by section, each line commented with where the value came from and its
 * help: SWIFT's used_parameters.yml.  The file re-reads to the same values
 * of those parameters.  Written to path.tmp, then renamed to path, so that
 * path is either the old or the complete new file.  Fails naming the path
 * with strerror when it cannot be written. */
int params_write_used(const struct params *p, const char *path,
                      struct sph_error *e);

/* The same for the parameters given above the table's fallback (a scene
 * default, a file or an override) that the program has not read: SWIFT's
 * unused_parameters.yml, the settings that had no effect on the run.  A
 * file with only its heading when there are none. */
int params_write_unused(const struct params *p, const char *path,
                        struct sph_error *e);

/* Prints the table for --help: name, type, default (or "(required)"), help,
 * and the choices or range where there are any. */
void params_print_help(const struct params *p, FILE *out);

#endif
