/* engine.c - start-up and the step loop.
 *
 * A step at time ti_current: rebuild the cells if the previous step said
 * so, build the graph of the step's work (the cells with particles active
 * now and their neighbours), run it, then find the next time a particle's
 * step ends.  Outputs due between this step and the next are written after
 * predicting every particle to their time.
 *
 * On several ranks each runs the step's graph of its own cells, with the
 * messages to and from the others as tasks in it (domain/proxy.c); the
 * ranks meet only in the reductions of share_step_ends and reduce_step
 * (and in the rebuild, and the outputs' totals). */
#include "engine/engine.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/outputs.h"
#include "engine/physics_module.h"
#include "engine/runner.h"
#include "gravity/ewald.h"
#include "gravity/pm_mesh.h"

/* Every top cell's step ends, from its owner: the next step's graph
 * decides from them which foreign cells take part. */
static int share_step_ends(struct engine *e, struct sph_error *err) {
  struct space *s = &e->space;
  if (e->dom.nr_ranks == 1) return 0;
  int64_t *ends = malloc(2 * (size_t)s->nr_top * sizeof *ends);
  if (!ends) return domain_agree(&e->dom, sph_fail(err, "out of memory"), err);
  for (int i = 0; i < s->nr_top; i++) {
    const struct cell *T = &s->top[i];
    ends[2 * i] = T->local ? T->hydro.ti_end_min : INT64_MAX;
    ends[2 * i + 1] = T->local ? T->grav.ti_end_min : INT64_MAX;
  }
  int rc = domain_min_times(&e->dom, ends, 2 * s->nr_top);
  for (int i = 0; i < s->nr_top && !rc; i++) {
    struct cell *T = &s->top[i];
    if (T->local) continue;
    T->hydro.ti_end_min = ends[2 * i];
    T->grav.ti_end_min = ends[2 * i + 1];
    T->ti_end_min = ends[2 * i] < ends[2 * i + 1] ? ends[2 * i] : ends[2 * i + 1];
  }
  free(ends);
  return rc ? sph_fail(err, "MPI: cannot share the cells' step ends") : 0;
}

/* The largest drift since the rebuild over this rank's top cells. */
static float local_dx_max(const struct engine *e) {
  float dx = 0;
  for (int i = 0; i < e->space.nr_top; i++)
    if (e->space.top[i].local) dx = fmaxf(dx, e->space.top[i].dx_max);
  return dx;
}

/* The same over every rank. */
static float global_dx_max(const struct engine *e) {
  double dx = local_dx_max(e);
  domain_max_doubles(&e->dom, &dx, 1);
  return (float)dx;
}

/* New cells after a rebuild: their times come from the particles. */
static int rebuild(struct engine *e, struct sph_error *err) {
  engine_drift_all(e, e->ti_current);
  modules_release_cells(e);
  if (space_rebuild(&e->space, &e->dom, err)) return -1;
  for (int i = 0; i < e->space.nr_top; i++) {
    e->space.top[i].ti_drift = e->ti_current;
    cell_update_ti_end_min(&e->space.top[i]);
  }
  if (share_step_ends(e, err) || step_graph_prepare_cells(e, err)) return -1;
  int largest = 0;
  for (int i = 0; i < e->space.nr_top; i++)
    if (e->space.top[i].hydro.count > largest)
      largest = e->space.top[i].hydro.count;
  for (int t = 0; t < e->nr_threads; t++)
    if (particle_cache_reserve(&e->caches[t], largest))
      return sph_fail(err, "out of memory for the particle caches");
  e->cells_stale = 0;
  e->step_props |= STEP_PROP_REBUILD;
  return 0;
}

int engine_init(struct engine *e, struct sph_error *err) {
  struct space *s = &e->space;
  for (size_t i = 0; i < s->nr_parts; i++) {
    struct part *p = &s->parts[i];
    struct xpart *xp = &s->xparts[i];
    p->ti_begin = p->ti_end = 0;
    p->time_bin = 0;
    p->wakeup_bin = 127;
    p->alpha_visc = e->hydro.alpha_visc;
    p->pressure_ratio = 1;
    p->div_v = 0;
    for (int k = 0; k < 3; k++) {
      xp->v_full[k] = p->v[k];
      p->a_hydro[k] = 0;
    }
    p->u_dt = 0;
    xp->u_full = p->u;
    xp->ti_kick = 0;
    if (!e->with_gravity) xp->gpart = -1;
  }
  for (size_t i = 0; i < s->nr_gparts; i++) {
    struct gpart *g = &s->gparts[i];
    g->ti_begin = g->ti_end = g->ti_kick = 0;
    g->time_bin = 0;
    g->potential = g->a_grav_prev = 0;
    for (int k = 0; k < 3; k++) g->a_grav[k] = g->x_diff_rebuild[k] = 0;
  }
  e->ti_current = 0;
  e->step = 0;
  e->step_props = 0;
  e->last_snapshot_time = -HUGE_VAL;
  /* the application set up the ranks before making the particles */
  if (e->dom.nr_ranks == 0 && domain_init(&e->dom, err)) return -1;
  e->sched = qsched_create(e->nr_threads, QSCHED_FLAG_TIMERS);
  e->caches = calloc(e->nr_threads, sizeof *e->caches);
  if (!e->sched || !e->caches)
    return sph_fail(err, "cannot create the scheduler");
  atomic_flag_clear(&e->ghost_lock);
  return rebuild(e, err);
}

static integertime_t next_time(struct engine *e) {
  integertime_t m = TIMELINE_MAX + 1;
  for (int i = 0; i < e->space.nr_top; i++)
    if (e->space.top[i].ti_end_min < m) m = e->space.top[i].ti_end_min;
  return m;
}

/* What the ranks learned in the step, summed or extremes over them: the
 * updates, the time bins, the ghost's counts, a step below dt_min, and
 * whether the cells must be rebuilt. */
static int reduce_step(struct engine *e) {
  long long sums[5] = {atomic_load(&e->updates), atomic_load(&e->g_updates),
                       e->ghost.redone, e->ghost.unconverged, e->ghost.capped};
  int maxima[3] = {-atomic_load(&e->bin_min), atomic_load(&e->bin_max),
                   atomic_load(&e->dt_too_small)};
  /* the smallest offending step of any rank */
  double dt_bad = atomic_load(&e->dt_too_small) ? -e->dt_bad : -HUGE_VAL;
  if (domain_sum_llongs(&e->dom, sums, 5) || domain_max_ints(&e->dom, maxima, 3) ||
      domain_max_doubles(&e->dom, &dt_bad, 1))
    return -1;
  atomic_store(&e->updates, sums[0]);
  atomic_store(&e->g_updates, sums[1]);
  e->ghost = (struct ghost_stats){sums[2], sums[3], sums[4]};
  atomic_store(&e->bin_min, -maxima[0]);
  atomic_store(&e->bin_max, maxima[1]);
  atomic_store(&e->dt_too_small, maxima[2]);
  e->dt_bad = -dt_bad;
  int rebuild = space_needs_rebuild(&e->space, global_dx_max(e)) || e->ghost.capped > 0;
  if (domain_max_ints(&e->dom, &rebuild, 1)) return -1;
  e->cells_stale = rebuild;
  return 0;
}

int engine_step(struct engine *e, struct sph_error *err) {
  double t0 = outputs_wall_clock();
  if (e->cells_stale && rebuild(e, err)) return -1;
  if (step_graph_build(e, err)) return -1;
  e->dx_max_at_start = global_dx_max(e);
  atomic_store(&e->updates, 0);
  atomic_store(&e->g_updates, 0);
  atomic_store(&e->bin_min, 127);
  atomic_store(&e->bin_max, 0);
  atomic_store(&e->dt_too_small, 0);
  e->ghost = (struct ghost_stats){0, 0, 0};

  double t_run = outputs_wall_clock();
  int rc = qsched_run(e->sched, e->nr_threads, runner_run_task, e);
  if (rc != QSCHED_OK)
    return sph_fail(err, "step %lld: scheduler error: %s", e->step,
                    qsched_strerror(rc));
  double t_done = outputs_wall_clock();
  const struct step_timing timing = {1e3 * (t_done - t0), 1e3 * (t_done - t_run)};
  step_graph_record_costs(e);
  if (modules_after_run(e, err)) return -1;
  if (reduce_step(e) || share_step_ends(e, err))
    return sph_fail(err, "step %lld: MPI: the end-of-step reduction failed", e->step);
  if (domain_check_balance(e, err)) return -1;
  e->cells_stale |= e->dom.repartition_due;
  if (atomic_load(&e->dt_too_small))
    return sph_fail(err,
                    "step %lld at t=%g: a particle's time step %g fell below "
                    "TimeIntegration:dt_min=%g",
                    e->step, timeline_time(&e->tl, e->ti_current), e->dt_bad,
                    e->dt_min);

  integertime_t next = next_time(e);
  if (outputs_after_step(e, next, &timing, err)) return -1;
  e->step++;
  if (e->ti_current >= TIMELINE_MAX) return 0;
  e->ti_current = next < TIMELINE_MAX ? next : TIMELINE_MAX;
  return 1;
}

void engine_free(struct engine *e) {
  modules_release_cells(e);
  task_costs_free(&e->costs);
  if (e->mesh) pm_mesh_free(e->mesh);
  e->mesh = NULL;
  if (e->ewald) ewald_table_free(e->ewald);
  e->ewald = NULL;
  if (e->sched) qsched_destroy(e->sched);
  e->sched = NULL;
  step_graph_free(&e->graph);
  for (int t = 0; e->caches && t < e->nr_threads; t++)
    particle_cache_free(&e->caches[t]);
  free(e->caches);
  e->caches = NULL;
  space_free_cells(&e->space);
  domain_free(&e->dom);
}
