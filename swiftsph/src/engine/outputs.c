/* outputs.c - the text outputs of a run and the output schedule.
 *
 * The per-step line follows SWIFT's (step, time, scale factor, redshift,
 * time step, min/max active time bin, updates, wall-clock ms) so that tools
 * reading SWIFT's timesteps.txt read ours; statistics.txt has one line per
 * Statistics:delta_time with the conserved totals (with gravity at the time
 * of the step it falls into, as SWIFT writes it). */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "engine/outputs.h"
#include "engine/physics_module.h"
#include "engine/task_types.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>


double outputs_wall_clock(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static FILE *open_in(const struct engine *e, const char *name,
                     struct sph_error *err) {
  char path[1100];
  snprintf(path, sizeof path, "%s/%s", e->out.dir, name);
  FILE *f = fopen(path, "w");
  if (!f) sph_fail(err, "%s: cannot create: %s", path, strerror(errno));
  return f;
}

static const char step_header[] =
    "# %6s %14s %12s %12s %14s %9s %9s %12s %12s %12s %21s %6s\n";

int outputs_open(struct engine *e, struct sph_error *err) {
  e->timesteps = open_in(e, "timesteps.txt", err);
  if (!e->timesteps) return -1;
  fprintf(e->timesteps, step_header, "Step", "Time", "Scale-factor",
          "Redshift", "Time-step", "Time-bins", "", "Updates", "g-Updates",
          "s-Updates", "Wall-clock time [ms]", "Props");
  e->statistics = open_in(e, "statistics.txt", err);
  if (!e->statistics) return -1;
  fprintf(e->statistics,
          "# (0) Step\n# (1) Time\n# (2) a\n# (3) z\n# (4) Mass\n"
          "# (5) Kin. Energy\n# (6) Int. Energy\n# (7) Pot. energy\n"
          "# (8) Total energy\n# (9) Gas Entropy\n# (10-12) CoM x, y, z\n"
          "# (13-15) Mom. x, y, z\n# (16-18) Ang. mom. x, y, z\n");
  return 0;
}

void outputs_close(struct engine *e) {
  if (e->timesteps) fclose(e->timesteps);
  if (e->statistics) fclose(e->statistics);
  e->timesteps = e->statistics = NULL;
}

static void add_motion(struct conserved *c, double m, const double x[3],
                       const double v[3]) {
  c->mass += m;
  c->kinetic += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int k = 0; k < 3; k++) {
    c->com[k] += m * x[k];
    c->momentum[k] += m * v[k];
  }
  c->angular_momentum[0] += m * (x[1] * v[2] - x[2] * v[1]);
  c->angular_momentum[1] += m * (x[2] * v[0] - x[0] * v[2]);
  c->angular_momentum[2] += m * (x[0] * v[1] - x[1] * v[0]);
}

/* Dark matter's velocity at the time its top cell was drifted to: v_full
 * is at the kick time, half a step away. */
static void add_dark_matter(const struct engine *e, const struct cell *T,
                            struct conserved *c) {
  for (int i = 0; i < T->grav.count; i++) {
    const struct gpart *g = &T->grav.parts[i];
    c->potential += 0.5 * g->mass * g->potential;
    if (g->type != GPART_DARK_MATTER) continue;
    const double dt = (double)(T->ti_drift - g->ti_kick) * e->tl.time_base;
    double v[3];
    for (int k = 0; k < 3; k++) v[k] = g->v_full[k] + g->a_grav[k] * dt;
    add_motion(c, g->mass, g->x, v);
  }
}

void outputs_conserved(const struct engine *e, struct conserved *c) {
  memset(c, 0, sizeof *c);
  const struct space *s = &e->space;
  const double gm1 = e->hydro.gamma - 1;
  for (size_t i = 0; i < s->nr_parts; i++) {
    const struct part *p = &s->parts[i];
    const double v[3] = {p->v[0], p->v[1], p->v[2]};
    add_motion(c, p->mass, p->x, v);
    c->internal += p->mass * p->u;
    if (p->rho > 0) c->entropy += p->mass * gm1 * p->u / pow(p->rho, gm1);
  }
  for (int t = 0; t < s->nr_top; t++) add_dark_matter(e, &s->top[t], c);
  if (c->mass > 0)
    for (int k = 0; k < 3; k++) c->com[k] /= c->mass;
}

static void write_statistics(struct engine *e, double time) {
  struct conserved c;
  outputs_conserved(e, &c);
  fprintf(e->statistics,
          "%8lld %14.7e %12.7f %12.7f %14.7e %14.7e %14.7e %14.7e %14.7e "
          "%14.7e %14.7e %14.7e %14.7e %14.7e %14.7e %14.7e %14.7e %14.7e "
          "%14.7e\n",
          e->step, time, 1.0, 0.0, c.mass, c.kinetic, c.internal, c.potential,
          c.kinetic + c.internal + c.potential, c.entropy, c.com[0], c.com[1], c.com[2],
          c.momentum[0], c.momentum[1], c.momentum[2], c.angular_momentum[0],
          c.angular_momentum[1], c.angular_momentum[2]);
  fflush(e->statistics);
}

static void step_line(struct engine *e, integertime_t next, double wall_ms) {
  int lo = atomic_load(&e->bin_min), hi = atomic_load(&e->bin_max);
  if (lo > hi) lo = hi = 0; /* nothing was updated */
  double t = timeline_time(&e->tl, e->ti_current);
  double dt = e->ti_current < TIMELINE_MAX
                  ? (double)(next - e->ti_current) * e->tl.time_base
                  : 0.0; /* the last step: nothing follows */
  long long updates = atomic_load(&e->updates);
  const char *fmt = "  %6lld %14e %12.7f %12.7f %14e %4d %4d %12lld %12lld %12d %21.3f %6d\n";
  long long g_updates = atomic_load(&e->g_updates);
  printf(fmt, e->step, t, 1.0, 0.0, dt, lo, hi, updates, g_updates, 0, wall_ms,
         e->cells_stale);
  fprintf(e->timesteps, fmt, e->step, t, 1.0, 0.0, dt, lo, hi, updates,
          g_updates, 0, wall_ms, e->cells_stale);
  fflush(e->timesteps);
}

static void progress(struct engine *e, double t) {
  double done = (t - e->tl.time_begin) / (e->tl.time_end - e->tl.time_begin);
  double elapsed = outputs_wall_clock() - e->wall_start;
  /* a line every 10 s, once the run has taken 10 s */
  if (done <= 0 || elapsed < e->out.last_progress + 10) return;
  e->out.last_progress = elapsed;
  fprintf(stderr, "[swiftsph] t=%g (%.1f%%), %.0f s elapsed, ETA %.0f s\n", t,
          100 * done, elapsed, elapsed * (1 - done) / done);
}

/* task_types.txt beside the dumps: "NUMBER NAME" per task type, for the
 * plotting script. */
static int write_task_types(const struct engine *e, struct sph_error *err) {
  char path[1100];
  snprintf(path, sizeof path, "%s/task_types.txt", e->out.dir);
  FILE *f = fopen(path, "w");
  if (!f) return sph_fail(err, "%s: cannot create: %s", path, strerror(errno));
  for (int t = 0; t < TASK_TYPE_COUNT; t++) fprintf(f, "%d %s\n", t, task_type_name(t));
  return fclose(f) == 0 ? 0 : sph_fail(err, "%s: write failed", path);
}

static int task_dump(struct engine *e, struct sph_error *err) {
  if (e->step == 0 && write_task_types(e, err)) return -1;
  char path[1100];
  snprintf(path, sizeof path, "%s/task_dump-step%lld.dat", e->out.dir, e->step);
  int rc = qsched_write_timings(e->sched, path);
  if (rc != QSCHED_OK)
    return sph_fail(err, "%s: %s", path, qsched_strerror(rc));
  /* the graph itself, with each task's cost (its time at the previous
   * step, ns), for the scheduler suite's scaling model */
  snprintf(path, sizeof path, "%s/task_graph-step%lld.txt", e->out.dir, e->step);
  rc = qsched_write_graph(e->sched, path);
  if (rc != QSCHED_OK)
    return sph_fail(err, "%s: %s", path, qsched_strerror(rc));
  return 0;
}

/* The time of output number index of a series starting at first with
 * interval delta; delta 0 means the first output only. */
static double scheduled(double first, double delta, int index) {
  if (delta > 0) return first + delta * index;
  return index == 0 ? first : INFINITY;
}

int outputs_after_step(struct engine *e, integertime_t next, double wall_ms,
                       struct sph_error *err) {
  step_line(e, next, wall_ms);
  if (e->out.task_dump_every > 0 && e->step % e->out.task_dump_every == 0 &&
      task_dump(e, err))
    return -1;
  /* due in [now, next), or at the very end */
  double t_next = next <= TIMELINE_MAX ? timeline_time(&e->tl, next) : INFINITY;
  if (e->ti_current >= TIMELINE_MAX) t_next = INFINITY;
  double t_end = e->tl.time_end;
  for (;;) {
    double ts = scheduled(e->tl.time_begin, e->out.statistics_delta,
                          e->next_statistics);
    double tsnap = scheduled(e->out.snapshot_first, e->out.snapshot_delta,
                             e->next_snapshot);
    double t = fmin(ts, tsnap);
    if (!(t < t_next) || t > t_end * (1 + 1e-12)) break;
    if (ts == t && e->with_gravity) {
      /* at the step's own time: a particle's potential is that of its
       * last force step, which for the active ones is this one - drifted
       * to t, every potential would be stale */
      engine_drift_all(e, e->ti_current);
      write_statistics(e, timeline_time(&e->tl, e->ti_current));
      e->next_statistics++;
      continue;
    }
    engine_drift_all(e, timeline_tick_of(&e->tl, t));
    if (ts == t) {
      write_statistics(e, t);
      e->next_statistics++;
    }
    if (tsnap == t) {
      struct gpart *saved = NULL;
      int rc = e->with_gravity &&
               gravity_snapshot_begin(e, timeline_tick_of(&e->tl, t), &saved, err);
      if (!rc) rc = e->write_snapshot(e, e->next_snapshot, t, err);
      if (e->with_gravity) gravity_snapshot_end(e, saved);
      if (rc) return -1;
      e->last_snapshot_time = t;
      e->next_snapshot++;
    }
  }
  progress(e, timeline_time(&e->tl, e->ti_current));
  return 0;
}
