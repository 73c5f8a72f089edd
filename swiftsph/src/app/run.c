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
#include "gravity/ewald.h"
#include "gravity/pm_mesh.h"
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

/* With gravity: the gparts, one per gas particle (in the parts' order,
 * linked both ways) and then the dark matter, each with its softening;
 * takes dm (n_dm of them, may be NULL), which it frees. */
static int make_gparts(struct engine *en, struct gpart *dm, size_t n_dm,
                       struct sph_error *e) {
  struct space *s = &en->space;
  s->nr_gparts = s->nr_parts + n_dm;
  s->gparts = calloc(s->nr_gparts ? s->nr_gparts : 1, sizeof *s->gparts);
  if (!s->gparts) {
    free(dm);
    return sph_fail(e, "out of memory for %zu gravity particles", s->nr_gparts);
  }
  for (size_t i = 0; i < s->nr_parts; i++) {
    const struct part *p = &s->parts[i];
    struct gpart *g = &s->gparts[i];
    memcpy(g->x, p->x, sizeof g->x);
    memcpy(g->v_full, p->v, sizeof g->v_full);
    g->mass = p->mass;
    g->epsilon = (float)en->grav.epsilon_baryon;
    g->id = p->id;
    g->part = (long long)i;
    g->type = GPART_GAS;
    s->xparts[i].gpart = (long long)i;
  }
  for (size_t i = 0; i < n_dm; i++) {
    struct gpart *g = &s->gparts[s->nr_parts + i];
    *g = dm[i];
    g->epsilon = (float)en->grav.epsilon_dm;
    g->part = -1;
    g->type = GPART_DARK_MATTER;
  }
  free(dm);
  return 0;
}

/* Moves scene particles into the space. */
static int particles_from_scene(const struct app_options *o, struct app_run *run,
                                struct sph_error *e) {
  const struct scene *sc = scene_find(o->scene, e);
  struct scene_particles sp = {{0, 0, 0}, 0, 0, NULL, 0, NULL};
  if (!sc || sc->build(run->params, &sp, e)) {
    free(sp.parts);
    free(sp.gparts);
    return -1;
  }
  struct space *s = &run->engine.space;
  s->parts = sp.parts;
  s->nr_parts = sp.count;
  memcpy(s->dim, sp.box, sizeof s->dim);
  if (!run->engine.with_gravity && sp.gcount) {
    free(sp.gparts);
    return sph_fail(e, "--scene %s: has dark matter but gravity is off",
                    o->scene);
  }
  run->dark_matter = sp.gparts;
  run->dark_matter_count = sp.gcount;
  return 0;
}

/* The gas of an IC file, with a first h from the mean density where the
 * file has none. */
static int gas_from_file(struct app_run *run, const char *path,
                         const struct ic_particles *ic, struct sph_error *e) {
  struct space *s = &run->engine.space;
  if (ic->count == 0) return 0;
  if (!run->engine.with_hydro)
    return sph_fail(e, "%s: has %lld gas particles (PartType0): run with "
                       "--hydro", path, ic->count);
  s->parts = calloc(ic->count, sizeof *s->parts);
  if (!s->parts)
    return sph_fail(e, "%s: out of memory for %lld particles", path, ic->count);
  s->nr_parts = (size_t)ic->count;
  /* without smoothing lengths: a first guess from the mean density */
  double volume = ic->box[0] * ic->box[1] * ic->box[2];
  float h_guess = (float)(run->engine.hydro.eta * cbrt(volume / (double)ic->count));
  for (long long i = 0; i < ic->count; i++) {
    struct part *p = &s->parts[i];
    for (int d = 0; d < 3; d++) {
      p->x[d] = ic->positions[3 * i + d];
      p->v[d] = ic->velocities[3 * i + d];
    }
    p->mass = ic->masses[i];
    p->u = ic->internal_energies[i];
    /* h = 0 in an IC file means "unknown", as a missing dataset does */
    float h = ic->has_smoothing_lengths ? ic->smoothing_lengths[i] : 0.f;
    p->h = h > 0 ? h : h_guess;
    p->id = ic->ids[i];
  }
  return 0;
}

/* The dark matter of an IC file, for gravity's set-up (make_gparts). */
static int dark_matter_from_file(struct app_run *run, const char *path,
                                 const struct ic_dark_matter *dm,
                                 struct sph_error *e) {
  if (dm->count == 0) return 0;
  if (!run->engine.with_gravity)
    return sph_fail(e, "%s: has %lld dark-matter particles (PartType1): run "
                       "with --self-gravity", path, dm->count);
  struct gpart *g = calloc(dm->count, sizeof *g);
  if (!g)
    return sph_fail(e, "%s: out of memory for %lld particles", path, dm->count);
  for (long long i = 0; i < dm->count; i++) {
    for (int d = 0; d < 3; d++) {
      g[i].x[d] = dm->positions[3 * i + d];
      g[i].v_full[d] = dm->velocities[3 * i + d];
    }
    g[i].mass = dm->masses[i];
    g[i].id = dm->ids[i];
  }
  run->dark_matter = g;
  run->dark_matter_count = (size_t)dm->count;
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
  memcpy(run->engine.space.dim, ic.box, sizeof run->engine.space.dim);
  int rc = gas_from_file(run, path, &ic, e) ||
           dark_matter_from_file(run, path, &ic.dark_matter, e);
  ic_free(&ic);
  return rc ? -1 : 0;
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
  return make_dir(run->snapshot_dir, e);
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

/* The physics of the run: what the scene needs, or --hydro and
 * --self-gravity for an IC file; a scene's physics cannot be switched
 * off, and a module nobody asked for is not built at all. */
static int choose_physics(const struct app_options *o, struct engine *en,
                          struct sph_error *e) {
  const struct scene *sc = o->scene ? scene_find(o->scene, e) : NULL;
  if (o->scene && !sc) return -1;
  en->with_hydro = o->hydro || (sc && sc->hydro);
  en->with_gravity = o->self_gravity || (sc && sc->gravity);
  if (!en->with_hydro && !en->with_gravity)
    return sph_fail(e, "no physics enabled: run with --hydro and/or "
                       "--self-gravity (or --scene)");
  if (o->force_checks > 0 && !en->with_gravity)
    return sph_fail(e, "--gravity-force-checks: gravity is off");
  return 0;
}

/* Gravity's constants, its particles (softenings checked), the periodic
 * box's mesh and, for the force checks, the Ewald table. */
static int gravity_setup(const struct app_options *o, struct app_run *run,
                         struct sph_error *e) {
  struct engine *en = &run->engine;
  struct space *s = &en->space;
  if (app_gravity_props(run->params, &run->units, s->periodic, s->dim,
                        &en->grav, e))
    return -1;
  if (s->nr_parts && !(en->grav.epsilon_baryon > 0))
    return sph_fail(e, "Gravity:max_physical_baryon_softening: %g must be > 0 "
                       "for a run with gas and gravity",
                    en->grav.epsilon_baryon);
  if (run->dark_matter_count && !(en->grav.epsilon_dm > 0))
    return sph_fail(e, "Gravity:max_physical_DM_softening: %g must be > 0 "
                       "for a run with dark matter",
                    en->grav.epsilon_dm);
  if (o->force_checks > 0 && en->dom.nr_ranks > 1)
    return sph_fail(e, "--gravity-force-checks: run it on one rank (the exact "
                       "forces need every particle)");
  /* this rank's share of the dark matter, as of the gas (keep_share) */
  size_t first, count;
  domain_share(&en->dom, run->dark_matter_count, &first, &count);
  en->dom.dm_first = (long long)first;
  struct gpart *dm = run->dark_matter;
  if (count) memmove(dm, dm + first, count * sizeof *dm);
  run->dark_matter = NULL;
  if (make_gparts(en, dm, count, e)) return -1;
  en->dom.grav = &en->grav;
  en->force_checks_every = o->force_checks;
  if (!s->periodic) return 0;
  if (pm_mesh_create(&en->mesh, en->grav.mesh_side_length, s->dim,
                     en->grav.r_s, en->grav.G, en->nr_threads, e))
    return -1;
  if (o->force_checks > 0 && ewald_table_create(EWALD_DEFAULT_INTERVALS, en->nr_threads,
                                              &en->ewald, e))
    return -1;
  return 0;
}

static int choice_index(const char *choices, const char *value) {
  int index = 0;
  for (const char *c = choices; *c; index++) {
    size_t len = strcspn(c, "|");
    if (strlen(value) == len && strncmp(c, value, len) == 0) return index;
    c += len + (c[len] == '|');
  }
  return -1;
}

/* The DomainDecomposition: keys (read on one rank too: bad values are
 * refused wherever the run is), SWIFT's checks included. */
static int domain_from_params(const struct params *p, struct domain *d,
                              struct sph_error *e) {
  d->initial = choice_index("grid|region|memory|edgememory",
                            params_string(p, "DomainDecomposition:initial_type"));
  d->repartition =
      choice_index("none|fullcosts|edgecosts|memory|timecosts",
                   params_string(p, "DomainDecomposition:repartition_type"));
  d->trigger = params_double(p, "DomainDecomposition:trigger");
  d->minfrac = params_double(p, "DomainDecomposition:minfrac");
  double grid[3];
  params_vec3(p, "DomainDecomposition:initial_grid", grid);
  if (d->trigger >= 1 && d->trigger < 2)
    return sph_fail(e, "DomainDecomposition:trigger: %g is neither a load "
                       "difference below 1 nor a number of steps of 2 or more",
                    d->trigger);
  if (d->minfrac <= 0.5)
    return sph_fail(e, "DomainDecomposition:minfrac: %g must be above 0.5",
                    d->minfrac);
  for (int k = 0; k < 3; k++) {
    d->initial_grid[k] = (int)grid[k];
    if (grid[k] != d->initial_grid[k])
      return sph_fail(e, "DomainDecomposition:initial_grid: %g is not a whole "
                         "number of ranks", grid[k]);
  }
  const int given = d->initial_grid[0] || d->initial_grid[1] || d->initial_grid[2];
  if (given && (long long)d->initial_grid[0] * d->initial_grid[1] *
                       d->initial_grid[2] != d->nr_ranks)
    return sph_fail(e, "DomainDecomposition:initial_grid: %d x %d x %d is not "
                       "the %d ranks of the run", d->initial_grid[0],
                    d->initial_grid[1], d->initial_grid[2], d->nr_ranks);
  return 0;
}

/* Of the particles every rank made alike, this rank's share: the first
 * rebuild sends each to the owner of its cell (domain/exchange.c). */
static void keep_share(struct domain *d, struct space *s) {
  size_t first, count;
  domain_share(d, s->nr_parts, &first, &count);
  d->gas_first = (long long)first;
  d->gas_total = (long long)s->nr_parts;
  if (count) memmove(s->parts, s->parts + first, count * sizeof *s->parts);
  s->nr_parts = count;
}

int app_make_particles(const struct app_options *o, struct app_run *run,
                       struct sph_error *e) {
  struct engine *en = &run->engine;
  const struct params *p = run->params;
  if (domain_init(&en->dom, e) || domain_from_params(p, &en->dom, e)) return -1;
  if (params_bool(p, "Restarts:enable"))
    return sph_fail(e, "Restarts:enable: restart files are not implemented "
                       "yet (set it to 0)");
  app_read_units(p, &run->units);
  if (units_check(&run->units, "InternalUnitSystem", e)) return -1;
  if (app_hydro_props(p, &run->units, &en->hydro, e) || time_from_params(run, e))
    return -1;
  if (choose_physics(o, en, e)) return -1;
  if (o->write_ics && en->dom.nr_ranks > 1)
    return sph_fail(e, "--write-ics: run it on one rank (it writes the "
                       "particles and stops)");
  en->nr_threads = o->threads;
  struct space *s = &en->space;
  s->periodic = params_bool(p, "InitialConditions:periodic");
  s->split_size = (int)params_int(p, "Scheduler:cell_split_size");
  s->grav_split_size = (int)params_int(p, "Scheduler:cell_split_size_gravity");
  s->max_top_cells = (int)params_int(p, "Scheduler:max_top_level_cells");
  s->kernel_gamma = en->hydro.kernel.gamma;
  if (o->scene && params_is_given(p, "InitialConditions:file_name") &&
      params_string(p, "InitialConditions:file_name")[0])
    return sph_fail(e, "InitialConditions:file_name: not used with --scene %s",
                    o->scene);
  if (o->scene ? particles_from_scene(o, run, e) : particles_from_file(run, e))
    return -1;
  keep_share(&en->dom, s);
  s->xparts = s->nr_parts ? calloc(s->nr_parts, sizeof *s->xparts) : NULL;
  if (s->nr_parts && !s->xparts)
    return sph_fail(e, "out of memory for the particles");
  en->run_info = run;
  return en->with_gravity ? gravity_setup(o, run, e) : 0;
}

int app_setup(const struct app_options *o, struct app_run *run,
              struct sph_error *e) {
  struct engine *en = &run->engine;
  if (app_make_particles(o, run, e) || outputs_from_params(o, run, e)) return -1;
  en->write_snapshot = app_write_snapshot;
  if (engine_init(en, e)) return -1;
  en->wall_start = outputs_wall_clock();
  return outputs_open(en, &run->units, e);
}

/* What the run read and what it was given but never read, written when
 * SWIFT writes them: after the first step and its outputs (the setup has
 * read every parameter but Snapshots:accelerations, which each snapshot
 * reads; the first is usually due at step 0). */
static int write_parameter_files(const struct params *p, struct sph_error *e) {
  if (params_write_used(p, "used_parameters.yml", e)) return -1;
  return params_write_unused(p, "unused_parameters.yml", e);
}

static void count_cell(struct cell *c, void *ctx) {
  (void)c;
  ++*(long long *)ctx;
}

/* The cells of this rank's top cells and their trees (a rank also holds
 * the trees of the foreign cells next to its own): summed over the ranks,
 * every cell once. */
static long long local_cells(struct space *s) {
  long long n = 0;
  for (int t = 0; t < s->nr_top; t++)
    if (s->top[t].local) cell_visit(&s->top[t], count_cell, &n);
  return n;
}

int app_run_steps(const struct app_options *o, struct app_run *run,
                  struct sph_error *e) {
  struct engine *en = &run->engine;
  long long counts[3] = {(long long)en->space.nr_parts,
                         (long long)en->space.nr_gparts, local_cells(&en->space)};
  if (domain_sum_llongs(&en->dom, counts, 3))
    return sph_fail(e, "MPI: cannot sum the particle counts");
  if (en->dom.rank == 0) {
    char ranks[64] = "";
    if (en->dom.nr_ranks > 1)
      snprintf(ranks, sizeof ranks, "%d ranks, ", en->dom.nr_ranks);
    printf("[swiftsph] %lld gas particles, %lld gravity particles, %d top-level "
           "cells (%d x %d x %d), %lld cells, %s%d thread%s%s\n",
           counts[0], counts[1], en->space.nr_top, en->space.cdim[0],
           en->space.cdim[1], en->space.cdim[2], counts[2], ranks,
           en->nr_threads, en->nr_threads == 1 ? "" : "s",
           en->dom.nr_ranks > 1 ? " each" : "");
  }
  int rc;
  do {
    rc = engine_step(en, e);
    if (rc >= 0 && en->step == 1 && en->dom.rank == 0 &&
        write_parameter_files(run->params, e))
      return -1;
  } while (rc == 1 && (o->max_steps < 0 || en->step < o->max_steps));
  if (rc < 0) return -1;
  /* the state at time_end is always saved */
  if (rc == 0 && !(en->last_snapshot_time >= en->tl.time_end) &&
      app_write_snapshot(en, en->next_snapshot++, en->tl.time_end, e))
    return -1;
  double wall = outputs_wall_clock() - en->wall_start;
  long long traffic[3] = {en->dom.migrated, en->dom.messages, en->dom.bytes_sent};
  if (domain_sum_llongs(&en->dom, traffic, 3))
    return sph_fail(e, "MPI: cannot sum the particle moves");
  if (en->dom.rank == 0 && en->dom.nr_ranks > 1)
    printf("[swiftsph] %lld particles changed rank at %d rebuilds; the steps sent "
           "%lld messages, %.3g MB (%.3g MB per step)\n", traffic[0],
           en->dom.distributions - 1, traffic[1], 1e-6 * (double)traffic[2],
           en->step ? 1e-6 * (double)traffic[2] / (double)en->step : 0.0);
  if (en->dom.rank == 0)
    printf("[swiftsph] %lld steps, %.3f s wall-clock\n", en->step, wall);
  return 0;
}

void app_free(struct app_run *run) {
  outputs_close(&run->engine);
  engine_free(&run->engine);
  free(run->engine.space.parts);
  free(run->engine.space.xparts);
  free(run->engine.space.gparts);
  free(run->dark_matter);
  params_destroy(run->params);
}
