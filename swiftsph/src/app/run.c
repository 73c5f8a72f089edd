/* run.c - from parameters to a running engine.
 *
 * Order matters for "bad input gets a clear error before any work": every
 * parameter is validated, the particles are built or read and checked, the
 * output directory and files are created, and only then does the first
 * step run. */
#define _POSIX_C_SOURCE 200809L /* mkdir */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "app/app.h"
#include "engine/outputs.h"
#include "io/ic_read.h"
#include "scenes/scenes.h"

int app_load_parameters(const struct app_options *o, struct app_run *run,
                        struct sph_error *e) {
  int count;
  const struct param_spec *table = app_parameter_table(&count);
  run->params = params_create(table, count);
  if (!run->params) return sph_fail(e, "out of memory for the parameters");
  if (o->scene) {
    const struct scene *sc = scene_find(o->scene, e);
    if (!sc || scene_set_defaults(sc, run->params, e)) return -1;
  }
  if (o->param_file && params_read_file(run->params, o->param_file, e))
    return -1;
  for (int i = 0; i < o->override_count; i++)
    if (params_override(run->params, o->overrides[i], e)) return -1;
  return params_validate(run->params, e);
}

/* Moves scene particles into the space. */
static int particles_from_scene(const struct app_options *o, struct app_run *run,
                                struct sph_error *e) {
  const struct scene *sc = scene_find(o->scene, e);
  struct scene_particles sp = {{0, 0, 0}, 0, 0, NULL};
  if (!sc || sc->build(run->params, &sp, e)) {
    free(sp.parts);
    return -1;
  }
  struct space *s = &run->engine.space;
  s->parts = sp.parts;
  s->nr_parts = sp.count;
  memcpy(s->dim, sp.box, sizeof s->dim);
  return 0;
}

static int particles_from_file(struct app_run *run, struct sph_error *e) {
  const char *path = params_string(run->params, "InitialConditions:file_name");
  if (!path[0])
    return sph_fail(e, "InitialConditions:file_name: no initial conditions "
                       "(give a file, or use --scene %s)", scene_names());
  struct ic_particles ic;
  int periodic = params_bool(run->params, "InitialConditions:periodic");
  if (ic_read(path, periodic, &run->units, &ic, e)) return -1;
  struct space *s = &run->engine.space;
  s->parts = calloc(ic.count ? ic.count : 1, sizeof *s->parts);
  if (!s->parts) {
    ic_free(&ic);
    return sph_fail(e, "%s: out of memory for %lld particles", path, ic.count);
  }
  s->nr_parts = (size_t)ic.count;
  memcpy(s->dim, ic.box, sizeof s->dim);
  /* without smoothing lengths: a first guess from the mean density */
  double volume = ic.box[0] * ic.box[1] * ic.box[2];
  float h_guess = (float)(run->engine.hydro.eta * cbrt(volume / (double)ic.count));
  for (long long i = 0; i < ic.count; i++) {
    struct part *p = &s->parts[i];
    for (int d = 0; d < 3; d++) {
      p->x[d] = ic.positions[3 * i + d];
      p->v[d] = ic.velocities[3 * i + d];
    }
    p->mass = ic.masses[i];
    p->u = ic.internal_energies[i];
    /* h = 0 in an IC file means "unknown", as a missing dataset does */
    float h = ic.has_smoothing_lengths ? ic.smoothing_lengths[i] : 0.f;
    p->h = h > 0 ? h : h_guess;
    p->id = ic.ids[i];
  }
  ic_free(&ic);
  return 0;
}

static int make_dir(const char *path, struct sph_error *e) {
  if (mkdir(path, 0777) == 0 || errno == EEXIST) return 0;
  return sph_fail(e, "Snapshots:subdir: cannot create '%s': %s", path,
                  strerror(errno));
}

static int outputs_from_params(const struct app_options *o, struct app_run *run,
                               struct sph_error *e) {
  const struct params *p = run->params;
  struct engine_outputs *out = &run->engine.out;
  snprintf(out->basename, sizeof out->basename, "%s",
           params_string(p, "Snapshots:basename"));
  snprintf(run->snapshot_dir, sizeof run->snapshot_dir, "%s",
           params_string(p, "Snapshots:subdir"));
  snprintf(out->dir, sizeof out->dir, ".");
  snprintf(run->run_name, sizeof run->run_name, "%s",
           o->scene ? o->scene : params_string(p, "InitialConditions:file_name"));
  out->snapshot_first = params_double(p, "Snapshots:time_first");
  out->snapshot_delta = params_double(p, "Snapshots:delta_time");
  out->statistics_delta = params_double(p, "Statistics:delta_time");
  out->task_dump_every = o->task_dumps;
  if (make_dir(run->snapshot_dir, e)) return -1;
  return params_write_used(p, "used_parameters.yml", e);
}

static int time_from_params(struct app_run *run, struct sph_error *e) {
  struct engine *en = &run->engine;
  const struct params *p = run->params;
  en->tl.time_begin = params_double(p, "TimeIntegration:time_begin");
  en->tl.time_end = params_double(p, "TimeIntegration:time_end");
  if (!(en->tl.time_end > en->tl.time_begin))
    return sph_fail(e, "TimeIntegration:time_end: %g must be after "
                       "TimeIntegration:time_begin (%g)",
                    en->tl.time_end, en->tl.time_begin);
  en->tl.time_base = (en->tl.time_end - en->tl.time_begin) / (double)TIMELINE_MAX;
  en->dt_min = params_double(p, "TimeIntegration:dt_min");
  en->dt_max = params_double(p, "TimeIntegration:dt_max");
  if (en->dt_min > en->dt_max)
    return sph_fail(e, "TimeIntegration:dt_min: %g exceeds "
                       "TimeIntegration:dt_max (%g)", en->dt_min, en->dt_max);
  return 0;
}

int app_setup(const struct app_options *o, struct app_run *run,
              struct sph_error *e) {
  struct engine *en = &run->engine;
  const struct params *p = run->params;
  if (params_bool(p, "Restarts:enable"))
    return sph_fail(e, "Restarts:enable: restart files are not implemented "
                       "yet (set it to 0)");
  app_read_units(p, &run->units);
  if (units_check(&run->units, "InternalUnitSystem", e)) return -1;
  if (app_hydro_props(p, &run->units, &en->hydro, e) || time_from_params(run, e))
    return -1;
  en->with_hydro = o->hydro || o->scene != NULL;
  if (!en->with_hydro)
    return sph_fail(e, "no physics enabled: run with --hydro (or --scene)");
  en->nr_threads = o->threads;
  struct space *s = &en->space;
  s->periodic = params_bool(p, "InitialConditions:periodic");
  s->split_size = (int)params_int(p, "Scheduler:cell_split_size");
  s->max_top_cells = (int)params_int(p, "Scheduler:max_top_level_cells");
  s->kernel_gamma = en->hydro.kernel.gamma;
  if (o->scene && params_is_given(p, "InitialConditions:file_name") &&
      params_string(p, "InitialConditions:file_name")[0])
    return sph_fail(e, "InitialConditions:file_name: not used with --scene %s",
                    o->scene);
  if (o->scene ? particles_from_scene(o, run, e) : particles_from_file(run, e))
    return -1;
  s->xparts = calloc(s->nr_parts ? s->nr_parts : 1, sizeof *s->xparts);
  if (!s->xparts) return sph_fail(e, "out of memory for the particles");
  if (outputs_from_params(o, run, e)) return -1;
  en->run_info = run;
  en->write_snapshot = app_write_snapshot;
  if (engine_init(en, e)) return -1;
  en->wall_start = outputs_wall_clock();
  return outputs_open(en, e);
}

int app_run_steps(const struct app_options *o, struct app_run *run,
                  struct sph_error *e) {
  struct engine *en = &run->engine;
  printf("[swiftsph] %zu particles, %d top-level cells (%d x %d x %d), %d "
         "cells, %d threads\n",
         en->space.nr_parts, en->space.nr_top, en->space.cdim[0],
         en->space.cdim[1], en->space.cdim[2], en->space.nr_cells,
         en->nr_threads);
  int rc;
  do {
    rc = engine_step(en, e);
  } while (rc == 1 && (o->max_steps < 0 || en->step < o->max_steps));
  if (rc < 0) return -1;
  /* the state at time_end is always saved */
  if (rc == 0 && !(en->last_snapshot_time >= en->tl.time_end) &&
      app_write_snapshot(en, en->next_snapshot++, en->tl.time_end, e))
    return -1;
  double wall = outputs_wall_clock() - en->wall_start;
  printf("[swiftsph] %lld steps, %.3f s wall-clock\n", en->step, wall);
  return 0;
}

void app_free(struct app_run *run) {
  outputs_close(&run->engine);
  engine_free(&run->engine);
  free(run->engine.space.parts);
  free(run->engine.space.xparts);
  params_destroy(run->params);
}
