/* test_physics_modules.c - a run models only what its scene needs.
 *
 * How: the program's own set-up runs one step of a hydro-only scene
 * (sedov), a gravity-only one (plummer) and one with both (evrard), and the
 * step's task graph is read by type.  Hydro alone: hydro tasks, no gravity
 * task, no gpart, no mesh.  Gravity alone: gravity tasks, no hydro task and
 * no gas arrays at all.  Both: both kinds, one gpart per gas particle,
 * linked both ways (gpart.part and xpart.gpart name each other, and sit at
 * the same position).  Every check is exact: a stray task or array is a
 * failure, whatever its size.  Two threads, so that its sanitized builds
 * (sanitized.cmake) see the modules' tasks run side by side. */
#include <stdio.h>
#include <string.h>

#include "engine/task_types.h"
#include "physics_support.h"

enum { HYDRO_TASKS, GRAVITY_TASKS, KINDS };

static int kind_of(int type) {
  switch (type) {
    case TASK_SORT: case TASK_DENSITY_SELF: case TASK_DENSITY_PAIR:
    case TASK_GHOST: case TASK_FORCE_SELF: case TASK_FORCE_PAIR:
    case TASK_LIMITER: case TASK_HYDRO_END_FORCE:
      return HYDRO_TASKS;
    case TASK_GRAV_MULTIPOLE: case TASK_GRAV_SELF: case TASK_GRAV_PAIR: case TASK_GRAV_LONG_RANGE:
    case TASK_GRAV_MESH: case TASK_GRAV_DOWN:
      return GRAVITY_TASKS;
    default:
      return -1; /* the integrator's: every run has them */
  }
}

/* Runs the first step of `scene` and counts its graph's tasks by kind. */
static void first_step(struct app_run *run, const char *scene, int counts[KINDS]) {
  const char *overrides[] = {"Scene:resolution:8"};
  phys_scene_start(run, scene, 2, overrides, 1);
  phys_engine_step(&run->engine);
  counts[HYDRO_TASKS] = counts[GRAVITY_TASKS] = 0;
  for (int i = 0; i < run->engine.graph.count; i++) {
    int k = kind_of(run->engine.graph.tasks[i].type);
    if (k >= 0) counts[k]++;
  }
  printf("%s: %d hydro tasks, %d gravity tasks, %zu gas particles, %zu gparts\n",
         scene, counts[HYDRO_TASKS], counts[GRAVITY_TASKS],
         run->engine.space.nr_parts, run->engine.space.nr_gparts);
}

static void check_links(const struct space *s) {
  int bad = 0;
  for (size_t i = 0; i < s->nr_parts; i++) {
    long long g = s->xparts[i].gpart;
    bad += g < 0 || (size_t)g >= s->nr_gparts || s->gparts[g].part != (long long)i ||
           s->gparts[g].type != GPART_GAS ||
           memcmp(s->gparts[g].x, s->parts[i].x, sizeof s->parts[i].x) != 0;
  }
  PHYS_CHECK(bad == 0, "%d gas particles without a matching gpart", bad);
}

int main(void) {
  struct app_run run;
  int n[KINDS];

  first_step(&run, "sedov", n);
  const struct engine *e = &run.engine;
  PHYS_CHECK(n[HYDRO_TASKS] > 0 && n[GRAVITY_TASKS] == 0,
             "sedov: %d hydro and %d gravity tasks", n[HYDRO_TASKS],
             n[GRAVITY_TASKS]);
  PHYS_CHECK(!e->with_gravity && e->space.nr_gparts == 0 && !e->space.gparts &&
                 !e->mesh,
             "sedov has gravity particles or a mesh");
  phys_scene_stop(&run);

  first_step(&run, "plummer", n);
  PHYS_CHECK(n[HYDRO_TASKS] == 0 && n[GRAVITY_TASKS] > 0,
             "plummer: %d hydro and %d gravity tasks", n[HYDRO_TASKS],
             n[GRAVITY_TASKS]);
  PHYS_CHECK(!e->with_hydro && e->space.nr_parts == 0 && !e->space.parts &&
                 !e->space.xparts,
             "plummer has gas arrays");
  phys_scene_stop(&run);

  first_step(&run, "evrard", n);
  PHYS_CHECK(n[HYDRO_TASKS] > 0 && n[GRAVITY_TASKS] > 0,
             "evrard: %d hydro and %d gravity tasks", n[HYDRO_TASKS],
             n[GRAVITY_TASKS]);
  PHYS_CHECK(e->space.nr_gparts == e->space.nr_parts && e->space.nr_parts > 0,
             "evrard: %zu gparts for %zu gas particles", e->space.nr_gparts,
             e->space.nr_parts);
  check_links(&e->space);
  phys_scene_stop(&run);
  return phys_status();
}
