/* params_write.c - the parameters written out: params_write_used and
 * params_write_unused, YAML parameter files of the values the run read and
 * of those it was given but never read, and params_print_help, the table
 * for --help.
 *
 * The YAML is written by hand because libyaml's emitter cannot write
 * comments, and each line's comment (where the value came from, what it
 * means) is the point of the file.  Strings are double-quoted with YAML
 * escapes so that any text re-reads unchanged; other values are written in
 * param_format_value's exact form.  Sections come in the order of their
 * first parameter in the table, keys in table order; a section none of
 * whose parameters is chosen is left out. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params/params_internal.h"

/* Values are padded to this width so that the comments line up. */
#define VALUE_COLUMN_WIDTH 16

/* Which parameters a file holds. */
typedef int (*choice_fn)(const struct param_entry *entry);

static int was_read(const struct param_entry *entry) { return entry->read; }

/* Whether entry `index` is the first chosen one of its section. */
static int first_of_its_section(const struct params *p, int index,
                                choice_fn chosen) {
  const struct param_entry *entry = &p->entries[index];
  if (!chosen(entry)) return 0;
  for (int i = 0; i < index; i++)
    if (chosen(&p->entries[i]) &&
        params_entry_in_section(&p->entries[i], entry->spec->name,
                                entry->section_len))
      return 0;
  return 1;
}

/* The length of the longest key (keys_only) or Section:key name. */
static int longest(const struct params *p, int keys_only) {
  size_t most = 0;
  for (int i = 0; i < p->count; i++) {
    const struct param_entry *entry = &p->entries[i];
    const char *text = keys_only ? params_entry_key(entry) : entry->spec->name;
    size_t len = strlen(text);
    if (len > most) most = len;
  }
  return (int)most;
}

/* s as a YAML double-quoted scalar; returns the characters written. */
static int write_quoted(FILE *f, const char *s) {
  int width = 2;
  fputc('"', f);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\')
      width += fprintf(f, "\\%c", c);
    else if (c < 0x20 || c == 0x7f) /* not printable in YAML */
      width += fprintf(f, "\\x%02x", c);
    else
      width += fputc(c, f) != EOF;
  }
  fputc('"', f);
  return width;
}

static int write_value(FILE *f, const struct param_entry *entry) {
  const char *text = params_entry_text(entry);
  if (entry->spec->type == PARAM_STRING) return write_quoted(f, text);
  char buf[PARAM_TEXT_MAX];
  return fprintf(f, "%s",
                 param_format_value(entry->spec, &entry->value, text, buf));
}

static void write_parameter(FILE *f, const struct param_entry *entry,
                            int key_width) {
  const char *key = params_entry_key(entry);
  fprintf(f, "  %s:%*s ", key, key_width - (int)strlen(key), "");
  int width = write_value(f, entry);
  int pad = width < VALUE_COLUMN_WIDTH ? VALUE_COLUMN_WIDTH - width : 0;
  fprintf(f, "%*s  # [%s] %s\n", pad, "", params_entry_where(entry),
          entry->spec->help ? entry->spec->help : "");
}

static void write_section(FILE *f, const struct params *p, int first,
                          int key_width, choice_fn chosen) {
  const struct param_entry *head = &p->entries[first];
  fprintf(f, "\n%.*s:\n", (int)head->section_len, head->spec->name);
  for (int i = first; i < p->count; i++)
    if (chosen(&p->entries[i]) &&
        params_entry_in_section(&p->entries[i], head->spec->name,
                                head->section_len))
      write_parameter(f, &p->entries[i], key_width);
}

static void write_all(FILE *f, const struct params *p, const char *heading,
                      choice_fn chosen) {
  fputs(heading, f);
  int key_width = longest(p, 1);
  for (int i = 0; i < p->count; i++)
    if (first_of_its_section(p, i, chosen))
      write_section(f, p, i, key_width, chosen);
}

/* Writes the file at tmp_path and closes it; fails on any write error. */
static int write_file(const struct params *p, const char *tmp_path,
                      const char *heading, choice_fn chosen,
                      struct sph_error *e) {
  FILE *f = fopen(tmp_path, "w");
  if (!f) return sph_fail(e, "%s: cannot write: %s", tmp_path, strerror(errno));
  write_all(f, p, heading, chosen);
  int failed = ferror(f);
  int write_errno = errno;
  if (fclose(f) != 0 && !failed) {
    failed = 1;
    write_errno = errno;
  }
  if (failed) {
    remove(tmp_path);
    return sph_fail(e, "%s: cannot write: %s", tmp_path,
                    strerror(write_errno));
  }
  return 0;
}

/* Writes path.tmp, then renames it to path. */
static int write_chosen(const struct params *p, const char *path,
                        const char *heading, choice_fn chosen,
                        struct sph_error *e) {
  char *tmp_path = malloc(strlen(path) + sizeof ".tmp");
  if (!tmp_path) return sph_fail(e, "%s: out of memory", path);
  strcpy(tmp_path, path);
  strcat(tmp_path, ".tmp");
  int rc = write_file(p, tmp_path, heading, chosen, e);
  if (rc == 0 && rename(tmp_path, path) != 0) {
    rc = sph_fail(e, "%s: cannot rename %s to it: %s", path, tmp_path,
                  strerror(errno));
    remove(tmp_path);
  }
  free(tmp_path);
  return rc;
}

int params_write_used(const struct params *p, const char *path,
                      struct sph_error *e) {
  params_require_validated(p, "params_write_used");
  return write_chosen(p, path,
                      "# The parameters this run read: each value and, in [], "
                      "where it came from\n# (default, scene default, "
                      "file:line or -P).\n",
                      was_read, e);
}

int params_write_unused(const struct params *p, const char *path,
                        struct sph_error *e) {
  params_require_validated(p, "params_write_unused");
  return write_chosen(p, path,
                      "# The parameters this run was given but never read: "
                      "they had no effect on it\n# (in [], where each came "
                      "from: scene default, file:line or -P).\n",
                      param_entry_given_but_unread, e);
}

/* " (one of a|b)" or " (in [a, b])" after the help, where there is one. */
static void print_limits(const struct param_spec *spec, FILE *out) {
  char range[80];
  if (spec->choices) {
    fprintf(out, " (one of %s)", spec->choices);
    return;
  }
  if (spec->type == PARAM_BOOL || spec->type == PARAM_STRING) return;
  param_describe_range(spec, range, sizeof range);
  if (range[0]) fprintf(out, " (%s)", range);
}

void params_print_help(const struct params *p, FILE *out) {
  int name_width = longest(p, 0);
  fputs("Parameters (in the parameter file, or -P Section:key:value):\n", out);
  for (int i = 0; i < p->count; i++) {
    const struct param_spec *spec = p->entries[i].spec;
    fprintf(out, "  %-*s  %-7s  %-14s  %s", name_width, spec->name,
            param_type_name(spec->type),
            spec->fallback ? spec->fallback : "(required)",
            spec->help ? spec->help : "");
    print_limits(spec, out);
    fputc('\n', out);
  }
}
