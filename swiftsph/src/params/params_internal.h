/* params_internal.h - what the files of the params module share: the
 * store's layout, the look-up and store functions the YAML reader and the
 * writer use, and the text <-> typed value conversions.  Nothing outside
 * swiftsph/src/params/ includes it.
 *
 * params.c      the store: layers, look-up with suggestions, validation,
 *               getters
 * params_value.c  one value's text to its type and back
 * params_yaml.c   params_read_file
 * params_write.c  params_write_used, params_write_unused and
 *                 params_print_help */
#ifndef SWIFTSPH_PARAMS_INTERNAL_H
#define SWIFTSPH_PARAMS_INTERNAL_H

#include <stddef.h>

#include "params/params.h"

/* The layers, lowest first: a value is replaced only by one of the same or
 * a higher layer. */
enum param_origin {
  ORIGIN_FALLBACK,
  ORIGIN_SCENE,
  ORIGIN_FILE,
  ORIGIN_OVERRIDE
};

union param_value {
  long long i;
  double d;
  int b;
  double v[3];
};

struct param_entry {
  const struct param_spec *spec;
  size_t section_len;      /* length of "Section" in spec->name */
  char *text;              /* the winning layer's value; NULL: the fallback */
  enum param_origin origin;
  char *where;             /* "path:line" when origin is ORIGIN_FILE */
  union param_value value; /* set by params_validate; strings use text */
  int read;                /* a getter returned the value: the run uses it
                              (used_parameters.yml, not unused_...) */
  /* The last params_read_file that named this key or (on the section's
   * first entry only) this section, and the line where: finds duplicates. */
  unsigned key_seen_read, key_seen_line;
  unsigned section_seen_read, section_seen_line;
};

struct params {
  struct param_entry *entries;
  int count;
  unsigned reads; /* params_read_file calls so far, numbering them */
  int validated;
};

/* Longest text param_format_value writes into its buffer. */
#define PARAM_TEXT_MAX 128

/* The first entry of section (slen bytes, not NUL-terminated).  Fails,
 * naming where and suggesting the closest section, if there is none. */
int params_lookup_section(struct params *p, const char *where,
                          const char *section, size_t slen,
                          struct param_entry **first, struct sph_error *e);

/* The entry of section:key (lengths given).  Fails, naming where and
 * suggesting the closest name, on an unknown section or key. */
int params_lookup(struct params *p, const char *where, const char *section,
                  size_t slen, const char *key, size_t klen,
                  struct param_entry **entry, struct sph_error *e);

/* Gives entry the value text (copied) at layer origin, unless a higher
 * layer already gave it.  where ("path:line") is copied for ORIGIN_FILE
 * and ignored otherwise.  Fails only when out of memory. */
int params_store(struct params *p, struct param_entry *entry, const char *text,
                 enum param_origin origin, const char *where,
                 struct sph_error *e);

/* The key part of the entry's "Section:key". */
const char *params_entry_key(const struct param_entry *entry);

/* Whether the entry's section is the span section (slen bytes). */
int params_entry_in_section(const struct param_entry *entry,
                            const char *section, size_t slen);

/* The entry's effective value text; NULL for a required one not given. */
const char *params_entry_text(const struct param_entry *entry);

/* 1 when a layer above the table's fallback gave the entry and the program
 * has not read it (unused_parameters.yml, a snapshot's UnusedParameters). */
int param_entry_given_but_unread(const struct param_entry *entry);

/* Where the entry's value came from: "default", "scene default", the file's
 * "path:line" or "-P". */
const char *params_entry_where(const struct param_entry *entry);

/* Aborts unless p was validated since its last change: reading values
 * before that is a mistake of the program. */
void params_require_validated(const struct params *p, const char *caller);

/* Parses text as spec's type and checks its range or choices.  On success
 * fills *out (nothing for a string) and returns 0; otherwise writes into
 * why the reason, quoting the value, and returns -1. */
int param_parse_value(const struct param_spec *spec, const char *text,
                      union param_value *out, struct sph_error *why);

/* The value as text that param_parse_value reads back to the same value.
 * Returns text itself for a string, a constant for a boolean, else buf
 * (PARAM_TEXT_MAX bytes) holding the text. */
const char *param_format_value(const struct param_spec *spec,
                               const union param_value *value,
                               const char *text, char *buf);

/* "integer", "double", "bool", "string" or "vec3". */
const char *param_type_name(enum param_type type);

/* The spec's range in words ("in [a, b]", ">= a", "<= b") into buf; an
 * empty string when it has none. */
void param_describe_range(const struct param_spec *spec, char *buf,
                          size_t size);

#endif
