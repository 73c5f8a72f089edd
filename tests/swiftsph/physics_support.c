/* physics_support.c - counted checks, worst-error trackers, hand-built
 * engines and scene runs for the physics tests (see physics_support.h). */
#include "physics_support.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/outputs.h"

static int failures;

int phys_check(int ok, const char *file, int line, const char *fmt, ...) {
  if (ok) return 1;
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "%s:%d: FAIL: ", file, line);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
  failures++;
  return 0;
}

int phys_status(void) {
  if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
  return failures ? 1 : 0;
}

/* A failure the test cannot go on after (set-up). */
static void die(const char *what, const char *msg) {
  fprintf(stderr, "FATAL: %s: %s\n", what, msg);
  exit(2);
}

struct phys_worst phys_worst_make(const char *what) {
  struct phys_worst w = {what, 0, 0, 0, 0, -1, 0};
  return w;
}

void phys_worst_add(struct phys_worst *w, double got, double want,
                    double scale, long long id) {
  double ratio = fabs(got - want) / scale;
  if (isnan(ratio)) ratio = INFINITY;
  w->count++;
  if (w->id >= 0 && !(ratio > w->ratio)) return;
  *w = (struct phys_worst){w->what, ratio, got, want, scale, id, w->count};
}

void phys_worst_check(const struct phys_worst *w, double bound) {
  printf("  %-22s worst |err|/scale %.3e (bound %.1e) at id %lld: got %.9g, "
         "want %.9g, scale %.3g (%lld compared)\n",
         w->what, w->ratio, bound, w->id, w->got, w->want, w->scale, w->count);
  PHYS_CHECK(w->count > 0 && w->ratio <= bound,
             "%s: |err|/scale %.3e exceeds %.1e at id %lld", w->what, w->ratio,
             bound, w->id);
}

/* The validated parameter table with only its required values given. */
static struct params *table_defaults(void) {
  static const char *const required[] = {
      "TimeIntegration:time_end", "1", "TimeIntegration:dt_max", "1e-2",
      "Snapshots:delta_time", "1", "Statistics:delta_time", "1",
      "InitialConditions:periodic", "1"};
  int count;
  const struct param_spec *table = app_parameter_table(&count);
  struct params *p = params_create(table, count);
  struct sph_error err = {{0}};
  if (!p) die("parameters", "out of memory");
  for (size_t i = 0; i < sizeof required / sizeof required[0]; i += 2)
    if (params_set_default(p, required[i], required[i + 1], &err))
      die("parameters", err.msg);
  if (params_validate(p, &err)) die("parameters", err.msg);
  return p;
}

void phys_hydro_defaults(struct hydro_props *hp, const char *kernel) {
  struct sph_error err = {{0}};
  struct params *p = table_defaults();
  struct unit_system units;
  memset(hp, 0, sizeof *hp);
  app_read_units(p, &units);
  if (app_hydro_props(p, &units, hp, &err)) die("parameters", err.msg);
  if (kernel_from_name(kernel, &hp->kernel, &err)) die("kernel", err.msg);
  hp->density_bias = (float)kernel_density_bias(&hp->kernel, hp->eta);
  params_destroy(p);
}

/* Outputs that exist (the step line writes to them) but are never due:
 * the next statistics line and snapshot lie past the end of time. */
static void quiet_outputs(struct engine *e) {
  e->timesteps = fopen("/dev/null", "w");
  e->statistics = fopen("/dev/null", "w");
  if (!e->timesteps || !e->statistics) die("/dev/null", "cannot open");
  e->out.snapshot_delta = e->out.statistics_delta = 1;
  e->next_snapshot = e->next_statistics = 1 << 30;
}

void phys_engine_start(struct engine *e, const struct hydro_props *hp,
                       struct part *parts, size_t n,
                       const struct phys_layout *layout) {
  memset(e, 0, sizeof *e);
  e->hydro = *hp;
  e->with_hydro = 1;
  e->nr_threads = layout->threads;
  e->tl = (struct timeline){.time_begin = 0, .time_end = 1,
                            .time_base = 1.0 / (double)TIMELINE_MAX};
  e->dt_min = 1e-10;
  e->dt_max = 1e-2;
  struct space *s = &e->space;
  s->parts = parts;
  s->xparts = calloc(n ? n : 1, sizeof *s->xparts);
  if (!s->xparts) die("xparts", "out of memory");
  s->nr_parts = n;
  for (int d = 0; d < 3; d++) s->dim[d] = layout->box;
  s->periodic = 1;
  s->split_size = layout->split_size;
  s->max_top_cells = layout->max_top_cells;
  s->kernel_gamma = hp->kernel.gamma;
  quiet_outputs(e);
  struct sph_error err;
  if (engine_init(e, &err)) die("engine_init", err.msg);
}

void phys_engine_stop(struct engine *e) {
  outputs_close(e);
  engine_free(e);
  free(e->space.parts);
  free(e->space.xparts);
  e->space.parts = NULL;
  e->space.xparts = NULL;
}

int phys_engine_step(struct engine *e) {
  struct sph_error err;
  const int rc = engine_step(e, &err);
  if (rc < 0) die("engine_step", err.msg);
  return rc;
}

void phys_scene_start(struct app_run *run, const char *scene, int threads,
                      const char *const *overrides, int count) {
  const char **all = calloc((size_t)count + 1, sizeof *all);
  if (!all) die(scene, "out of memory");
  for (int i = 0; i < count; i++) all[i] = overrides[i];
  all[count] = "Snapshots:time_first:1e30"; /* no snapshot files */
  struct app_options o = {.scene = scene, .threads = threads,
                          .max_steps = -1, .overrides = all,
                          .override_count = count + 1};
  struct sph_error err;
  memset(run, 0, sizeof *run);
  if (app_load_parameters(&o, run, &err) || app_setup(&o, run, &err))
    die(scene, err.msg);
  free(all);
}

void phys_scene_stop(struct app_run *run) { app_free(run); }

static int by_id(const void *a, const void *b) {
  long long x = ((const struct part *)a)->id, y = ((const struct part *)b)->id;
  return (x > y) - (x < y);
}

struct part *phys_parts_by_id(const struct space *s) {
  struct part *p = malloc((s->nr_parts ? s->nr_parts : 1) * sizeof *p);
  if (!p) die("parts", "out of memory");
  memcpy(p, s->parts, s->nr_parts * sizeof *p);
  qsort(p, s->nr_parts, sizeof *p, by_id);
  return p;
}

double phys_uniform(struct rng *r, double lo, double hi) {
  return lo + (hi - lo) * rng_uniform(r);
}
