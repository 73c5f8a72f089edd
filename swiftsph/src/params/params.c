/* params.c - the parameter store: one entry per table row holding the text
 * of the highest layer that gave it, look-up by name with "did you mean"
 * suggestions, validation and the typed getters.
 *
 * Look-ups scan the table: it holds some tens of parameters and the
 * program reads each once at start-up, so nothing faster is worth its code.
 * A misspelt section or key is matched to the known one at the smallest
 * edit distance, counted case-blind so that a key typed in the wrong case
 * is the first suggestion. */
#include <ctype.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params/params_internal.h"

/* Names longer than this are never given a suggestion (it bounds the edit
 * distance's work row). */
#define SUGGEST_MAX_LEN 127

/* A mistake of the program, not of the user: there is nothing to recover. */
_Noreturn static void misuse(const char *fmt, ...)
    __attribute__((format(printf, 1, 2)));

_Noreturn static void misuse(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("params: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
  abort();
}

static char *copy_text(const char *text) {
  size_t size = strlen(text) + 1;
  char *copy = malloc(size);
  if (copy) memcpy(copy, text, size);
  return copy;
}

static void check_name(const struct param_spec *spec) {
  const char *colon = spec->name ? strchr(spec->name, ':') : NULL;
  if (!colon || colon == spec->name || !colon[1] || strchr(colon + 1, ':'))
    misuse("table entry '%s': the name must be Section:key",
           spec->name ? spec->name : "(null)");
}

/* Aborts on a table row the program got wrong (see params_create). */
static void check_spec(const struct params *p, int index) {
  const struct param_spec *spec = p->entries[index].spec;
  check_name(spec);
  for (int i = 0; i < index; i++)
    if (strcmp(p->entries[i].spec->name, spec->name) == 0)
      misuse("table entry %s is declared twice", spec->name);
  if (spec->choices && spec->type != PARAM_STRING)
    misuse("table entry %s: choices are for strings only", spec->name);
  int numeric = spec->type != PARAM_BOOL && spec->type != PARAM_STRING;
  if (numeric && !(spec->min <= spec->max))
    misuse("table entry %s: min > max", spec->name);
  union param_value value;
  struct sph_error why;
  if (spec->fallback && param_parse_value(spec, spec->fallback, &value, &why))
    misuse("table entry %s: bad fallback: %s", spec->name, why.msg);
}

struct params *params_create(const struct param_spec *specs, int count) {
  if (count < 0) misuse("params_create: negative count %d", count);
  struct params *p = calloc(1, sizeof *p);
  if (!p) return NULL;
  p->entries = calloc(count > 0 ? (size_t)count : 1, sizeof *p->entries);
  if (!p->entries) {
    free(p);
    return NULL;
  }
  p->count = count;
  for (int i = 0; i < count; i++) {
    p->entries[i].spec = &specs[i];
    check_spec(p, i);
    p->entries[i].section_len = (size_t)(strchr(specs[i].name, ':') -
                                         specs[i].name);
  }
  return p;
}

void params_destroy(struct params *p) {
  if (!p) return;
  for (int i = 0; i < p->count; i++) {
    free(p->entries[i].text);
    free(p->entries[i].where);
  }
  free(p->entries);
  free(p);
}

/* --- look-up ---------------------------------------------------------- */

const char *params_entry_key(const struct param_entry *entry) {
  return entry->spec->name + entry->section_len + 1;
}

int params_entry_in_section(const struct param_entry *entry,
                            const char *section, size_t slen) {
  return entry->section_len == slen &&
         memcmp(entry->spec->name, section, slen) == 0;
}

static int is_key(const struct param_entry *entry, const char *key,
                  size_t klen) {
  const char *own = params_entry_key(entry);
  return strlen(own) == klen && memcmp(own, key, klen) == 0;
}

static size_t min3(size_t a, size_t b, size_t c) {
  size_t ab = a < b ? a : b;
  return ab < c ? ab : c;
}

static int same_letter(char x, char y) {
  return tolower((unsigned char)x) == tolower((unsigned char)y);
}

/* The number of slips (a letter inserted, dropped, changed, or two
 * neighbours swapped: the optimal string alignment distance) between the
 * spans a and b, ignoring ASCII case; SIZE_MAX when b is too long to be
 * worth a suggestion. */
static size_t edit_distance(const char *a, size_t alen, const char *b,
                            size_t blen) {
  size_t rows[3][SUGGEST_MAX_LEN + 1]; /* rows i, i-1, i-2 in turn */
  if (blen > SUGGEST_MAX_LEN) return SIZE_MAX;
  for (size_t j = 0; j <= blen; j++) rows[0][j] = j;
  for (size_t i = 1; i <= alen; i++) {
    size_t *row = rows[i % 3], *up = rows[(i - 1) % 3];
    size_t *up2 = rows[(i + 1) % 3];
    row[0] = i;
    for (size_t j = 1; j <= blen; j++) {
      size_t changed = !same_letter(a[i - 1], b[j - 1]);
      row[j] = min3(up[j] + 1, row[j - 1] + 1, up[j - 1] + changed);
      if (i > 1 && j > 1 && same_letter(a[i - 1], b[j - 2]) &&
          same_letter(a[i - 2], b[j - 1]) && up2[j - 2] + 1 < row[j])
        row[j] = up2[j - 2] + 1;
    }
  }
  return rows[alen % 3][blen];
}

/* Whether a word at distance from what was typed (len bytes) is close
 * enough to be what the user meant: one slip per four characters, plus
 * one, so that short names need a near match. */
static int close_enough(size_t distance, size_t len) {
  return distance <= 1 + len / 4;
}

/* The entry whose section (key == NULL) or whose key within section is
 * closest to the typed word, or NULL when none is close enough. */
static const struct param_entry *closest(const struct params *p,
                                         const char *section, size_t slen,
                                         const char *word, size_t wlen,
                                         int match_keys) {
  const struct param_entry *best = NULL;
  size_t best_distance = SIZE_MAX;
  for (int i = 0; i < p->count; i++) {
    const struct param_entry *entry = &p->entries[i];
    if (match_keys && !params_entry_in_section(entry, section, slen))
      continue;
    const char *candidate =
        match_keys ? params_entry_key(entry) : entry->spec->name;
    size_t clen = match_keys ? strlen(candidate) : entry->section_len;
    size_t distance = edit_distance(word, wlen, candidate, clen);
    if (distance < best_distance) {
      best = entry;
      best_distance = distance;
    }
  }
  return best && close_enough(best_distance, wlen) ? best : NULL;
}

int params_lookup_section(struct params *p, const char *where,
                          const char *section, size_t slen,
                          struct param_entry **first, struct sph_error *e) {
  for (int i = 0; i < p->count; i++) {
    if (params_entry_in_section(&p->entries[i], section, slen)) {
      *first = &p->entries[i];
      return 0;
    }
  }
  const struct param_entry *nearest = closest(p, NULL, 0, section, slen, 0);
  if (!nearest)
    return sph_fail(e, "%s: %.*s: unknown section", where, (int)slen,
                    section);
  return sph_fail(e, "%s: %.*s: unknown section; did you mean %.*s?", where,
                  (int)slen, section, (int)nearest->section_len,
                  nearest->spec->name);
}

int params_lookup(struct params *p, const char *where, const char *section,
                  size_t slen, const char *key, size_t klen,
                  struct param_entry **entry, struct sph_error *e) {
  struct param_entry *first;
  if (params_lookup_section(p, where, section, slen, &first, e)) return -1;
  for (int i = 0; i < p->count; i++) {
    if (params_entry_in_section(&p->entries[i], section, slen) &&
        is_key(&p->entries[i], key, klen)) {
      *entry = &p->entries[i];
      return 0;
    }
  }
  const struct param_entry *nearest = closest(p, section, slen, key, klen, 1);
  if (!nearest)
    return sph_fail(e, "%s: %.*s:%.*s: unknown parameter", where, (int)slen,
                    section, (int)klen, key);
  return sph_fail(e, "%s: %.*s:%.*s: unknown parameter; did you mean %s?",
                  where, (int)slen, section, (int)klen, key,
                  nearest->spec->name);
}

/* The index of name in the table; aborts if it is not there. */
static int index_of(const struct params *p, const char *name) {
  for (int i = 0; i < p->count; i++)
    if (strcmp(p->entries[i].spec->name, name) == 0) return i;
  misuse("%s is not in the parameter table", name);
}

/* --- layers ----------------------------------------------------------- */

int params_store(struct params *p, struct param_entry *entry, const char *text,
                 enum param_origin origin, const char *where,
                 struct sph_error *e) {
  if (origin < entry->origin) return 0; /* a higher layer has it already */
  char *text_copy = copy_text(text);
  char *where_copy = origin == ORIGIN_FILE ? copy_text(where) : NULL;
  if (!text_copy || (origin == ORIGIN_FILE && !where_copy)) {
    free(text_copy);
    free(where_copy);
    return sph_fail(e, "%s: out of memory", entry->spec->name);
  }
  free(entry->text);
  free(entry->where);
  entry->text = text_copy;
  entry->where = where_copy;
  entry->origin = origin;
  p->validated = 0;
  return 0;
}

const char *params_entry_text(const struct param_entry *entry) {
  return entry->text ? entry->text : entry->spec->fallback;
}

const char *params_entry_where(const struct param_entry *entry) {
  switch (entry->origin) {
  case ORIGIN_FALLBACK: return "default";
  case ORIGIN_SCENE: return "scene default";
  case ORIGIN_FILE: return entry->where;
  case ORIGIN_OVERRIDE: return "-P";
  }
  return "?";
}

int params_set_default(struct params *p, const char *name, const char *value,
                       struct sph_error *e) {
  const char *where = "scene default";
  const char *colon = strchr(name, ':');
  if (!colon)
    return sph_fail(e, "%s: '%.200s': expected Section:key", where, name);
  struct param_entry *entry;
  if (params_lookup(p, where, name, (size_t)(colon - name), colon + 1,
                    strlen(colon + 1), &entry, e))
    return -1;
  return params_store(p, entry, value, ORIGIN_SCENE, NULL, e);
}

int params_override(struct params *p, const char *section_key_value,
                    struct sph_error *e) {
  const char *arg = section_key_value;
  const char *colon1 = strchr(arg, ':');
  const char *colon2 = colon1 ? strchr(colon1 + 1, ':') : NULL;
  if (!colon2 || colon1 == arg || colon2 == colon1 + 1)
    return sph_fail(e, "-P '%.200s': expected Section:key:value", arg);
  struct param_entry *entry;
  if (params_lookup(p, "-P", arg, (size_t)(colon1 - arg), colon1 + 1,
                    (size_t)(colon2 - colon1 - 1), &entry, e))
    return -1;
  return params_store(p, entry, colon2 + 1, ORIGIN_OVERRIDE, NULL, e);
}

int params_validate(struct params *p, struct sph_error *e) {
  p->validated = 0;
  for (int i = 0; i < p->count; i++) {
    struct param_entry *entry = &p->entries[i];
    const char *name = entry->spec->name;
    const char *text = params_entry_text(entry);
    if (!text)
      return sph_fail(e, "%s: required parameter not given; set it in the "
                         "parameter file or with -P %s:VALUE", name, name);
    struct sph_error why;
    if (param_parse_value(entry->spec, text, &entry->value, &why))
      return sph_fail(e, "%s: %s: %s", params_entry_where(entry), name,
                      why.msg);
  }
  p->validated = 1;
  return 0;
}

/* --- reading values --------------------------------------------------- */

void params_require_validated(const struct params *p, const char *caller) {
  if (!p->validated)
    misuse("%s: used before a successful params_validate", caller);
}

/* The validated entry of name, which the program reads as type; marks it
 * read.  The store stays logically const: the mark records what the
 * program asked for, not a value. */
static const struct param_entry *entry_to_read(const struct params *p,
                                               const char *name,
                                               enum param_type type) {
  struct param_entry *entry = &p->entries[index_of(p, name)];
  if (entry->spec->type != type)
    misuse("%s is a %s, not a %s", name, param_type_name(entry->spec->type),
           param_type_name(type));
  params_require_validated(p, name);
  entry->read = 1;
  return entry;
}

long long params_int(const struct params *p, const char *name) {
  return entry_to_read(p, name, PARAM_INT)->value.i;
}

double params_double(const struct params *p, const char *name) {
  return entry_to_read(p, name, PARAM_DOUBLE)->value.d;
}

int params_bool(const struct params *p, const char *name) {
  return entry_to_read(p, name, PARAM_BOOL)->value.b;
}

const char *params_string(const struct params *p, const char *name) {
  return params_entry_text(entry_to_read(p, name, PARAM_STRING));
}

void params_vec3(const struct params *p, const char *name, double out[3]) {
  const struct param_entry *entry = entry_to_read(p, name, PARAM_VEC3);
  memcpy(out, entry->value.v, sizeof entry->value.v);
}

int params_is_given(const struct params *p, const char *name) {
  return p->entries[index_of(p, name)].origin > ORIGIN_FALLBACK;
}

/* fn for every entry, or only for those given but not read. */
static void visit(const struct params *p, int unused_only,
                  void (*fn)(void *ctx, const char *name, const char *value),
                  void *ctx) {
  for (int i = 0; i < p->count; i++) {
    const struct param_entry *entry = &p->entries[i];
    if (unused_only && !param_entry_given_but_unread(entry)) continue;
    char buf[PARAM_TEXT_MAX];
    fn(ctx, entry->spec->name,
       param_format_value(entry->spec, &entry->value,
                          params_entry_text(entry), buf));
  }
}

void params_foreach(const struct params *p,
                    void (*fn)(void *ctx, const char *name, const char *value),
                    void *ctx) {
  params_require_validated(p, "params_foreach");
  visit(p, 0, fn, ctx);
}

void params_foreach_unused(const struct params *p,
                           void (*fn)(void *ctx, const char *name,
                                      const char *value),
                           void *ctx) {
  params_require_validated(p, "params_foreach_unused");
  visit(p, 1, fn, ctx);
}

int param_entry_given_but_unread(const struct param_entry *entry) {
  return !entry->read && entry->origin > ORIGIN_FALLBACK;
}
