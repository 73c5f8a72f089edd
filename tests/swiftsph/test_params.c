/* test_params.c - tests of swiftsph's run-time parameters (params module).
 *
 * Each case writes its YAML input into a temporary directory (mkdtemp),
 * runs the module on it and checks the result: the values and their layering, and
 * for each kind of bad input that the call fails with one message naming
 * the file, key and value (checked with strstr).  The program exits
 * non-zero if any check failed and lists each failure on stderr. */
#define _POSIX_C_SOURCE 200809L /* mkdtemp, strdup */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params/params.h"

static int failures;

#define CHECK(cond)                                                        \
  do {                                                                     \
    if (!(cond)) {                                                         \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__,   \
              #cond);                                                      \
      failures++;                                                          \
    }                                                                      \
  } while (0)

/* The table the tests run against, shaped like the program's. */
static const struct param_spec specs[] = {
    {"InternalUnitSystem:UnitMass_in_cgs", PARAM_DOUBLE, "1.98841e43", 0,
     HUGE_VAL, NULL, "mass unit [g]"},
    {"TimeIntegration:time_begin", PARAM_DOUBLE, "0.", 0, HUGE_VAL, NULL,
     "start time [internal units]"},
    {"TimeIntegration:time_end", PARAM_DOUBLE, NULL, 0, HUGE_VAL, NULL,
     "end time [internal units]"},
    {"TimeIntegration:dt_min", PARAM_DOUBLE, "1e-10", 0, HUGE_VAL, NULL,
     "smallest time step [internal units]"},
    {"TimeIntegration:max_steps", PARAM_INT, "100", 1, 1000000, NULL,
     "number of steps at most"},
    {"SPH:resolution_eta", PARAM_DOUBLE, "1.2348", 1, 3, NULL,
     "smoothing length in mean interparticle distances"},
    {"SPH:CFL_condition", PARAM_DOUBLE, "0.1", 0, 1, NULL,
     "Courant number"},
    {"SPH:kernel", PARAM_STRING, "cubic_spline", 0, 0,
     "cubic_spline|quartic_spline|wendland_c2", "smoothing kernel"},
    {"SPH:use_balsara", PARAM_BOOL, "yes", 0, 0, NULL,
     "Balsara switch on the viscosity"},
    {"Scene:box_size", PARAM_VEC3, "[1, 1, 1]", 1e-3, 1e3, NULL,
     "box edges [internal units]"},
    {"Scene:name", PARAM_STRING, "sod", 0, 0, NULL, "initial conditions"},
    {"Output:basename", PARAM_STRING, "output", 0, 0, NULL,
     "snapshot file prefix"},
};
#define NSPECS ((int)(sizeof specs / sizeof *specs))

static char tmpdir[64];

/* The paths made in tmpdir, removed at the end when every check passed. */
static char *made[64];
static int nmade;

/* name's path in the temporary directory, kept until the end. */
static const char *temp_path(const char *name) {
  char path[256];
  snprintf(path, sizeof path, "%s/%s", tmpdir, name);
  if (nmade == (int)(sizeof made / sizeof *made) ||
      !(made[nmade] = strdup(path))) {
    fprintf(stderr, "temp_path: too many files\n");
    exit(1);
  }
  return made[nmade++];
}

static void remove_temp_files(void) {
  for (int i = 0; i < nmade; i++) {
    remove(made[i]);
    free(made[i]);
  }
  remove(tmpdir);
}

static int exists(const char *path) {
  FILE *f = fopen(path, "r");
  if (f) fclose(f);
  return f != NULL;
}

static const char *write_yaml(const char *name, const char *content) {
  const char *path = temp_path(name);
  FILE *f = fopen(path, "w");
  if (!f || fputs(content, f) == EOF || fclose(f) != 0) {
    fprintf(stderr, "cannot write %s\n", path);
    exit(1);
  }
  return path;
}

static char *read_text(const char *path) {
  static char text[16384];
  FILE *f = fopen(path, "r");
  size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
  if (f) fclose(f);
  text[n] = '\0';
  return text;
}

static struct params *create(void) {
  struct params *p = params_create(specs, NSPECS);
  if (!p) {
    fprintf(stderr, "params_create: out of memory\n");
    exit(1);
  }
  return p;
}

/* The call failed (rc == -1) with a message holding every one of needles
 * (NULL-terminated). */
static void check_failure(int line, int rc, const struct sph_error *e,
                          const char *const *needles) {
  if (rc != -1) {
    fprintf(stderr, "%s:%d: expected a failure, got %d\n", __FILE__, line, rc);
    failures++;
    return;
  }
  for (; *needles; needles++) {
    if (!strstr(e->msg, *needles)) {
      fprintf(stderr, "%s:%d: message \"%s\" lacks \"%s\"\n", __FILE__, line,
              e->msg, *needles);
      failures++;
    }
  }
  if (strchr(e->msg, '\n')) {
    fprintf(stderr, "%s:%d: message \"%s\" is not one line\n", __FILE__, line,
            e->msg);
    failures++;
  }
}

#define NEEDLES(...) ((const char *const[]){__VA_ARGS__, NULL})
#define CHECK_FAILS(rc, e, ...) \
  check_failure(__LINE__, rc, e, NEEDLES(__VA_ARGS__))

/* Reads then validates yaml (as file name), the required parameter given
 * by the scene: the first failing step's rc. */
static int read_and_validate(const char *name, const char *yaml,
                             struct sph_error *e) {
  struct params *p = create();
  int rc = params_set_default(p, "TimeIntegration:time_end", "1", e);
  if (rc == 0) rc = params_read_file(p, write_yaml(name, yaml), e);
  if (rc == 0) rc = params_validate(p, e);
  params_destroy(p);
  return rc;
}

/* A file that must fail, naming its own name and each of the needles. */
#define CHECK_FILE_FAILS(name, yaml, ...)                                  \
  do {                                                                     \
    struct sph_error e_ = {{0}};                                           \
    check_failure(__LINE__, read_and_validate(name, yaml, &e_), &e_,       \
                  NEEDLES(name, __VA_ARGS__));                             \
  } while (0)

static void test_layers(void) {
  struct sph_error e = {{0}};
  struct params *p = create();
  /* Out of layer order on purpose: the layer, not the call, must win. */
  CHECK(params_override(p, "SPH:CFL_condition:0.3", &e) == 0);
  CHECK(params_read_file(p, write_yaml("layers.yml",
                                       "SPH:\n  CFL_condition: 0.2\n"
                                       "  resolution_eta: 1.5\n"
                                       "TimeIntegration:\n  time_end: 1\n"),
                         &e) == 0);
  CHECK(params_set_default(p, "SPH:CFL_condition", "0.25", &e) == 0);
  CHECK(params_set_default(p, "SPH:resolution_eta", "2", &e) == 0);
  CHECK(params_set_default(p, "SPH:kernel", "wendland_c2", &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  CHECK(params_double(p, "SPH:CFL_condition") == 0.3);  /* -P over file */
  CHECK(params_double(p, "SPH:resolution_eta") == 1.5); /* file over scene */
  CHECK(strcmp(params_string(p, "SPH:kernel"), "wendland_c2") == 0);
  CHECK(params_bool(p, "SPH:use_balsara") == 1); /* fallback "yes" */
  CHECK(params_is_given(p, "SPH:kernel"));
  CHECK(params_is_given(p, "SPH:CFL_condition"));
  CHECK(!params_is_given(p, "SPH:use_balsara"));
  /* A later file replaces an earlier one. */
  CHECK(params_read_file(p, write_yaml("later.yml",
                                       "SPH:\n  resolution_eta: 1.7\n"),
                         &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  CHECK(params_double(p, "SPH:resolution_eta") == 1.7);
  params_destroy(p);
}

static void test_value_forms(void) {
  struct sph_error e = {{0}};
  struct params *p = create();
  const char *yaml = "# comment\n"
                     "InternalUnitSystem:\n  UnitMass_in_cgs: 1.98841e43\n"
                     "TimeIntegration:\n  time_begin: 0.\n  time_end: .5\n"
                     "  dt_min: 1e-7   # trailing comment\n"
                     "  max_steps: 1000000\n"
                     "SPH:\n  kernel: 'quartic_spline'\n  use_balsara: No\n"
                     "Scene:\n  box_size: [2.0, 0.5, 0.5]\n"
                     "  name: \"a b: c\"\n";
  CHECK(params_read_file(p, write_yaml("forms.yml", yaml), &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  CHECK(params_double(p, "InternalUnitSystem:UnitMass_in_cgs") == 1.98841e43);
  CHECK(params_double(p, "TimeIntegration:time_begin") == 0.0);
  CHECK(params_double(p, "TimeIntegration:time_end") == 0.5);
  CHECK(params_double(p, "TimeIntegration:dt_min") == 1e-7);
  CHECK(params_int(p, "TimeIntegration:max_steps") == 1000000);
  CHECK(strcmp(params_string(p, "SPH:kernel"), "quartic_spline") == 0);
  CHECK(params_bool(p, "SPH:use_balsara") == 0);
  CHECK(strcmp(params_string(p, "Scene:name"), "a b: c") == 0);
  double box[3];
  params_vec3(p, "Scene:box_size", box);
  CHECK(box[0] == 2.0 && box[1] == 0.5 && box[2] == 0.5);
  params_destroy(p);
}

static void test_booleans(void) {
  static const char *const words[] = {"0", "1", "false", "TRUE", "no",
                                      "Yes", "FaLsE", "yES"};
  struct sph_error e = {{0}};
  struct params *p = create();
  CHECK(params_override(p, "TimeIntegration:time_end:1", &e) == 0);
  for (int i = 0; i < 8; i++) {
    char arg[64];
    snprintf(arg, sizeof arg, "SPH:use_balsara:%s", words[i]);
    CHECK(params_override(p, arg, &e) == 0);
    CHECK(params_validate(p, &e) == 0);
    CHECK(params_bool(p, "SPH:use_balsara") == i % 2);
  }
  params_destroy(p);
}

static void test_overrides(void) {
  struct sph_error e = {{0}};
  struct params *p = create();
  double box[3];
  CHECK(params_override(p, "TimeIntegration:time_end:2", &e) == 0);
  CHECK(params_override(p, "Output:basename:run:1", &e) == 0);
  CHECK(params_override(p, "Scene:box_size:[1,2,3]", &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  CHECK(strcmp(params_string(p, "Output:basename"), "run:1") == 0);
  params_vec3(p, "Scene:box_size", box);
  CHECK(box[0] == 1 && box[1] == 2 && box[2] == 3);
  CHECK(params_override(p, "Scene:box_size: 4, 5 ,6 ", &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  params_vec3(p, "Scene:box_size", box);
  CHECK(box[0] == 4 && box[1] == 5 && box[2] == 6);
  params_destroy(p);
}

static void test_empty_files(void) {
  struct sph_error e = {{0}};
  struct params *p = create();
  CHECK(params_read_file(p, write_yaml("empty.yml", ""), &e) == 0);
  CHECK(params_read_file(p, write_yaml("comments.yml", "# nothing\n\n"),
                         &e) == 0);
  CHECK(params_read_file(p, write_yaml("bare.yml", "---\n"), &e) == 0);
  CHECK(params_read_file(p, write_yaml("hollow.yml", "SPH:\n# kernel: x\n"),
                         &e) == 0);
  CHECK(!params_is_given(p, "SPH:kernel"));
  params_destroy(p);
}

static void test_yaml_errors(void) {
  CHECK_FILE_FAILS("syntax.yml", "SPH:\n  kernel: [a\n", "invalid YAML",
                   "syntax.yml:3:");
  CHECK_FILE_FAILS("list.yml", "- SPH\n- Scene\n", "mapping of sections");
  CHECK_FILE_FAILS("scalar_section.yml", "SPH: 3\n", "scalar_section.yml:1",
                   "SPH", "mapping");
  CHECK_FILE_FAILS("deep.yml", "SPH:\n  kernel:\n    a: 1\n", "SPH:kernel",
                   "deep.yml:3", "not a mapping");
  CHECK_FILE_FAILS("two_docs.yml", "SPH:\n  kernel: x\n---\nScene: {}\n",
                   "two_docs.yml:4", "second YAML document");
  CHECK_FILE_FAILS("utf8.yml", "SPH:\n  kernel: \xff\n", "invalid YAML");
}

static void test_name_errors(void) {
  CHECK_FILE_FAILS("section.yml", "SHP:\n  kernel: x\n", "section.yml:1",
                   "SHP: unknown section; did you mean SPH?");
  CHECK_FILE_FAILS("far_section.yml", "Gravity:\n  eta: 1\n", "Gravity",
                   "unknown section");
  CHECK_FILE_FAILS("key.yml", "SPH:\n  CFL_conditon: 0.2\n", "key.yml:2",
                   "SPH:CFL_conditon: unknown parameter; "
                   "did you mean SPH:CFL_condition?");
  CHECK_FILE_FAILS("case.yml", "SPH:\n  cfl_condition: 0.2\n",
                   "did you mean SPH:CFL_condition?");
  CHECK_FILE_FAILS("dup_key.yml", "SPH:\n  kernel: a\n  kernel: b\n",
                   "dup_key.yml:3", "SPH:kernel", "twice", "line 2");
  CHECK_FILE_FAILS("dup_section.yml", "SPH:\n  kernel: a\nSPH:\n  eta: 1\n",
                   "dup_section.yml:3", "SPH", "twice");
  struct sph_error e = {{0}};
  CHECK(read_and_validate("far_key.yml", "SPH:\n  zzzzzzzz: 1\n", &e) == -1);
  CHECK(strstr(e.msg, "SPH:zzzzzzzz: unknown parameter") != NULL);
  CHECK(strstr(e.msg, "did you mean") == NULL);
}

static void test_value_errors(void) {
  struct {
    const char *yaml, *key, *value, *problem;
  } cases[] = {
      {"SPH:\n  CFL_condition: abc\n", "SPH:CFL_condition", "'abc'",
       "not a number"},
      {"SPH:\n  CFL_condition: 0.2x\n", "SPH:CFL_condition", "'0.2x'",
       "not a number"},
      {"SPH:\n  CFL_condition: inf\n", "SPH:CFL_condition", "'inf'",
       "not a finite number"},
      {"SPH:\n  CFL_condition: nan\n", "SPH:CFL_condition", "'nan'",
       "not a finite number"},
      {"SPH:\n  CFL_condition:\n", "SPH:CFL_condition", "''",
       "not a number"},
      {"SPH:\n  CFL_condition: 1.5\n", "SPH:CFL_condition", "'1.5'",
       "must be in [0, 1]"},
      {"TimeIntegration:\n  max_steps: 1.5\n", "TimeIntegration:max_steps",
       "'1.5'", "not an integer"},
      {"TimeIntegration:\n  max_steps: 0\n", "TimeIntegration:max_steps",
       "'0'", "must be in [1, 1e+06]"},
      {"TimeIntegration:\n  max_steps: 99999999999999999999\n",
       "TimeIntegration:max_steps", "'99999999999999999999'", "too large"},
      {"TimeIntegration:\n  dt_min: -1\n", "TimeIntegration:dt_min", "'-1'",
       "must be >= 0"},
      {"SPH:\n  kernel: gaussian\n", "SPH:kernel", "'gaussian'",
       "one of cubic_spline|quartic_spline|wendland_c2"},
      {"SPH:\n  use_balsara: maybe\n", "SPH:use_balsara", "'maybe'",
       "not a boolean"},
      {"Scene:\n  box_size: [1, 2]\n", "Scene:box_size", "'[1, 2]'",
       "three finite numbers"},
      {"Scene:\n  box_size: [1, 2, 3, 4]\n", "Scene:box_size",
       "'[1, 2, 3, 4]'", "three finite numbers"},
      {"Scene:\n  box_size: [1, x, 3]\n", "Scene:box_size", "'[1, x, 3]'",
       "three finite numbers"},
      {"Scene:\n  box_size: [1, 2, 3000]\n", "Scene:box_size",
       "component 3 is out of range", "in [0.001, 1000]"},
      {"Scene:\n  box_size: [1, [2], 3]\n", "Scene:box_size", "a list",
       "only numbers"},
      {"SPH:\n  kernel: [a, b, c]\n", "SPH:kernel", "not a list", "one"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
    char name[32];
    snprintf(name, sizeof name, "value%zu.yml", i);
    struct sph_error e = {{0}};
    check_failure(__LINE__, read_and_validate(name, cases[i].yaml, &e), &e,
                  NEEDLES(name, cases[i].key, cases[i].value,
                          cases[i].problem));
    char at[48]; /* the file's second line holds each bad value */
    snprintf(at, sizeof at, "%s:2:", name);
    CHECK(strstr(e.msg, at) != NULL);
  }
}

static void test_required(void) {
  struct sph_error e = {{0}};
  struct params *p = create();
  CHECK_FAILS(params_validate(p, &e), &e, "TimeIntegration:time_end",
              "required");
  CHECK(params_set_default(p, "TimeIntegration:time_end", "4", &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  CHECK(params_double(p, "TimeIntegration:time_end") == 4);
  params_destroy(p);
}

static void test_override_errors(void) {
  struct sph_error e = {{0}};
  struct params *p = create();
  CHECK_FAILS(params_override(p, "SPHkernel", &e), &e, "-P", "'SPHkernel'",
              "Section:key:value");
  CHECK_FAILS(params_override(p, "SPH:kernel", &e), &e, "'SPH:kernel'",
              "Section:key:value");
  CHECK_FAILS(params_override(p, "SPH::x", &e), &e, "'SPH::x'");
  CHECK_FAILS(params_override(p, ":kernel:x", &e), &e, "':kernel:x'");
  CHECK_FAILS(params_override(p, "SPH:CFL_conditon:0.2", &e), &e, "-P",
              "SPH:CFL_conditon", "did you mean SPH:CFL_condition?");
  CHECK_FAILS(params_override(p, "Hydro:eta:1", &e), &e, "-P", "Hydro",
              "unknown section");
  CHECK(params_override(p, "TimeIntegration:time_end:1", &e) == 0);
  CHECK(params_override(p, "SPH:CFL_condition:abc", &e) == 0);
  CHECK_FAILS(params_validate(p, &e), &e, "-P", "SPH:CFL_condition", "'abc'");
  CHECK_FAILS(params_set_default(p, "SPH:kernal", "x", &e), &e,
              "scene default", "SPH:kernal", "did you mean SPH:kernel?");
  CHECK(params_set_default(p, "SPH:kernel", "bogus", &e) == 0);
  CHECK(params_override(p, "SPH:CFL_condition:0.2", &e) == 0);
  CHECK_FAILS(params_validate(p, &e), &e, "scene default", "SPH:kernel",
              "'bogus'");
  params_destroy(p);
}

static void test_file_errors(void) {
  struct sph_error e = {{0}};
  struct params *p = create();
  const char *missing = temp_path("missing.yml");
  CHECK_FAILS(params_read_file(p, missing, &e), &e, missing,
              "No such file or directory");
  CHECK_FAILS(params_read_file(p, tmpdir, &e), &e, tmpdir, "Is a directory");
  CHECK(params_override(p, "TimeIntegration:time_end:1", &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  const char *nowhere = temp_path("no/such/dir/used.yml");
  CHECK_FAILS(params_write_used(p, nowhere, &e), &e, "used.yml.tmp",
              "No such file or directory");
  params_destroy(p);
}

/* params_foreach's callback: appends "name=value\n" to a buffer. */
static void append_pair(void *ctx, const char *name, const char *value) {
  char *buf = ctx;
  size_t used = strlen(buf);
  snprintf(buf + used, 4096 - used, "%s=%s\n", name, value);
}

/* A store given every layer, validated. */
static struct params *layered_store(void) {
  struct sph_error e = {{0}};
  struct params *p = create();
  const char *yaml = "TimeIntegration:\n  time_end: 0.05\n  dt_min: 1e-7\n"
                     "SPH:\n  kernel: wendland_c2\n"
                     "Scene:\n  box_size: [2.0, 0.5, 0.5]\n";
  CHECK(params_read_file(p, write_yaml("good.yml", yaml), &e) == 0);
  CHECK(params_set_default(p, "Scene:name", "sedov \"blast\"\\ \t", &e) == 0);
  CHECK(params_override(p, "SPH:CFL_condition:0.2", &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  return p;
}

static void test_foreach_order(void) {
  char buf[4096] = "";
  struct params *p = layered_store();
  params_foreach(p, append_pair, buf);
  const char *at = buf;
  for (int i = 0; i < NSPECS; i++) {
    const char *found = strstr(at, specs[i].name);
    CHECK(found == at); /* each name starts the next line, in table order */
    at = found ? strchr(found, '\n') + 1 : at;
  }
  CHECK(*at == '\0');
  CHECK(strstr(buf, "TimeIntegration:time_end=0.05\n") != NULL);
  CHECK(strstr(buf, "Scene:box_size=[2, 0.5, 0.5]\n") != NULL);
  CHECK(strstr(buf, "SPH:use_balsara=true\n") != NULL);
  params_destroy(p);
}

/* Reads every parameter with its getter, as a run that uses them all. */
static void read_all(const struct params *p) {
  double v[3];
  for (int i = 0; i < NSPECS; i++) {
    const char *name = specs[i].name;
    switch (specs[i].type) {
      case PARAM_INT: (void)params_int(p, name); break;
      case PARAM_DOUBLE: (void)params_double(p, name); break;
      case PARAM_BOOL: (void)params_bool(p, name); break;
      case PARAM_STRING: (void)params_string(p, name); break;
      case PARAM_VEC3: params_vec3(p, name, v); break;
    }
  }
}

static void test_round_trip(void) {
  struct sph_error e = {{0}};
  struct params *p = layered_store();
  read_all(p);
  const char *used = temp_path("used.yml");
  CHECK(params_write_used(p, used, &e) == 0);
  const char *text = read_text(used);
  CHECK(strstr(text, "/good.yml:2] end time") != NULL);
  CHECK(strstr(text, "# [-P] Courant number") != NULL);
  CHECK(strstr(text, "# [scene default] initial conditions") != NULL);
  CHECK(strstr(text, "# [default] Balsara switch") != NULL);
  CHECK(!exists(temp_path("used.yml.tmp")));

  struct params *again = create();
  CHECK(params_read_file(again, used, &e) == 0);
  CHECK(params_validate(again, &e) == 0);
  char before[4096] = "", after[4096] = "";
  params_foreach(p, append_pair, before);
  params_foreach(again, append_pair, after);
  CHECK(strcmp(before, after) == 0);
  CHECK(strcmp(params_string(again, "Scene:name"), "sedov \"blast\"\\ \t") ==
        0);
  CHECK(params_double(again, "TimeIntegration:dt_min") == 1e-7);
  params_destroy(again);

  /* Writing again replaces the file. */
  CHECK(params_override(p, "SPH:CFL_condition:0.4", &e) == 0);
  CHECK(params_validate(p, &e) == 0);
  CHECK(params_write_used(p, used, &e) == 0);
  again = create();
  CHECK(params_read_file(again, used, &e) == 0);
  CHECK(params_validate(again, &e) == 0);
  CHECK(params_double(again, "SPH:CFL_condition") == 0.4);
  params_destroy(again);
  params_destroy(p);
}

/* used_parameters.yml holds what was read (given or default), and
 * unused_parameters.yml what was given but not read; params_foreach and
 * params_is_given are no reads. */
static void test_used_and_unused(void) {
  struct sph_error e = {{0}};
  struct params *p = layered_store();
  char buf[4096] = "";
  params_foreach(p, append_pair, buf);
  CHECK(params_is_given(p, "SPH:kernel"));
  CHECK(params_double(p, "TimeIntegration:time_end") == 0.05); /* file */
  CHECK(params_double(p, "SPH:CFL_condition") == 0.2);         /* -P */
  CHECK(strcmp(params_string(p, "Output:basename"), "output") == 0); /* default */
  const char *used = temp_path("used_only.yml");
  const char *unused = temp_path("unused.yml");
  CHECK(params_write_used(p, used, &e) == 0);
  CHECK(params_write_unused(p, unused, &e) == 0);
  const char *text = read_text(used);
  CHECK(strstr(text, "time_end:") != NULL);
  CHECK(strstr(text, "CFL_condition:") != NULL);
  CHECK(strstr(text, "basename:") != NULL);
  CHECK(strstr(text, "kernel:") == NULL);
  CHECK(strstr(text, "use_balsara:") == NULL);
  CHECK(strstr(text, "Scene:") == NULL); /* no section without a read key */
  text = read_text(unused);
  /* given in the file or as a scene default, never read */
  CHECK(strstr(text, "/good.yml:5] smoothing kernel") != NULL);
  CHECK(strstr(text, "box_size:") != NULL);
  CHECK(strstr(text, "# [scene default] initial conditions") != NULL);
  /* read, or never given */
  CHECK(strstr(text, "time_end:") == NULL);
  CHECK(strstr(text, "CFL_condition:") == NULL);
  CHECK(strstr(text, "use_balsara:") == NULL);
  CHECK(strstr(text, "dt_min:") != NULL); /* given, not read */
  CHECK(strstr(text, "Output:") == NULL);

  /* both re-read as parameter files */
  struct params *again = create();
  CHECK(params_read_file(again, unused, &e) == 0);
  CHECK(params_read_file(again, used, &e) == 0);
  CHECK(params_validate(again, &e) == 0);
  CHECK(strcmp(params_string(again, "SPH:kernel"), "wendland_c2") == 0);
  CHECK(params_double(again, "SPH:CFL_condition") == 0.2);
  params_destroy(again);
  params_destroy(p);
}

static void test_help(void) {
  FILE *out = tmpfile();
  CHECK(out != NULL);
  if (!out) return;
  struct params *p = create();
  params_print_help(p, out);
  char text[8192];
  rewind(out);
  text[fread(text, 1, sizeof text - 1, out)] = '\0';
  fclose(out);
  CHECK(strstr(text, "TimeIntegration:time_end") != NULL);
  CHECK(strstr(text, "(required)") != NULL);
  CHECK(strstr(text, "one of cubic_spline|quartic_spline|wendland_c2") !=
        NULL);
  CHECK(strstr(text, "Courant number (in [0, 1])") != NULL);
  params_destroy(p);
}

int main(void) {
  snprintf(tmpdir, sizeof tmpdir, "/tmp/test_params.XXXXXX");
  if (!mkdtemp(tmpdir)) {
    perror("mkdtemp");
    return 1;
  }
  test_layers();
  test_value_forms();
  test_booleans();
  test_overrides();
  test_empty_files();
  test_yaml_errors();
  test_name_errors();
  test_value_errors();
  test_required();
  test_override_errors();
  test_file_errors();
  test_foreach_order();
  test_round_trip();
  test_used_and_unused();
  test_help();
  if (failures) {
    fprintf(stderr, "%d check(s) failed; inputs kept in %s\n", failures,
            tmpdir);
    return 1;
  }
  remove_temp_files();
  printf("test_params: all checks passed\n");
  return 0;
}
