/* outputs.c - the text outputs of a run and the output schedule.
 *
 * timesteps.txt (and stdout) get a line per step in the layout of SWIFT's
 * timesteps.txt, so that tools reading SWIFT's read ours: step, time, scale
 * factor, redshift, the time step that led to this step, the active time
 * bins, the updates of gas, gravity, star, sink and black-hole particles,
 * the wall-clock time, SWIFT's step-property bits and the dead time.  The
 * line is written after the outputs due in the step, so that its Props say
 * whether statistics or a snapshot were written.  statistics.txt
 * (statistics.c) has a line per Statistics:delta_time with the conserved
 * totals (with gravity at the time of the step it falls into, as SWIFT
 * writes it). */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, gethostname */
#include "engine/outputs.h"
#include "engine/physics_module.h"
#include "engine/statistics.h"
#include "engine/task_types.h"
#include "hydro/hydro.h"
#include "io/build_info.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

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

/* The run's description above the columns, as SWIFT's file has one. */
static void write_run_description(FILE *f, const struct engine *e) {
  char host[256] = {0}; /* the last byte stays 0 if the name is truncated */
  if (gethostname(host, sizeof host - 1) != 0) snprintf(host, sizeof host, "unknown");
  const struct build_info *b = build_info();
  fprintf(f, "# Host: %s\n# Branch: %s\n# Revision: %s\n"
             "# Compiler: %s, Version: %s\n"
             "# Code: swiftsph %s (libquicksched %s)\n"
             "# Number of threads: %d\n# Number of MPI ranks: %d\n",
          host, b->git_branch, b->git_revision, b->compiler_name,
          b->compiler_version, b->version, qsched_version(), e->nr_threads,
          e->dom.nr_ranks);
  if (e->with_hydro)
    fprintf(f, "# Hydrodynamic scheme: %s\n# Hydrodynamic kernel: %s\n"
               "# No. of neighbours: %.2f\n# Eta: %f\n",
            hydro_scheme_name(&e->hydro), e->hydro.kernel.name,
            kernel_neighbour_number(&e->hydro.kernel, e->hydro.eta),
            e->hydro.eta);
  fprintf(f, "# Config: %s\n# CFLAGS: %s\n", b->configuration, b->cflags);
  fprintf(f, "# Step Properties: Rebuild=%d, Statistics=%d, Snapshot=%d "
             "(SWIFT's bits; swiftsph sets no others)\n",
          STEP_PROP_REBUILD, STEP_PROP_STATISTICS, STEP_PROP_SNAPSHOT);
}

static void write_timesteps_header(FILE *f, const struct engine *e) {
  write_run_description(f, e);
  fprintf(f, "# %6s %14s %12s %12s %14s %9s %12s %12s %12s %12s %12s %21s "
             "%6s %17s\n",
          "Step", "Time", "Scale-factor", "Redshift", "Time-step", "Time-bins",
          "Updates", "g-Updates", "s-Updates", "Sink-Updates", "b-Updates",
          "Wall-clock time [ms]", "Props", "Dead time [ms]");
}

int outputs_open(struct engine *e, const struct unit_system *units,
                 struct sph_error *err) {
  if (e->dom.rank != 0) return 0; /* the files of the whole run: rank 0's */
  e->timesteps = open_in(e, "timesteps.txt", err);
  if (!e->timesteps) return -1;
  write_timesteps_header(e->timesteps, e);
  fflush(e->timesteps);
  e->statistics = open_in(e, "statistics.txt", err);
  if (!e->statistics) return -1;
  statistics_write_header(e->statistics, units, e->hydro.gamma);
  return 0;
}

void outputs_close(struct engine *e) {
  if (e->timesteps) fclose(e->timesteps);
  if (e->statistics) fclose(e->statistics);
  e->timesteps = e->statistics = NULL;
}

static void write_statistics(struct engine *e, double time) {
  struct conserved c;
  statistics_conserved(e, &c);
  if (e->statistics) statistics_write_line(e->statistics, e->step, time, &c);
  e->step_props |= STEP_PROP_STATISTICS;
}

/* The threads' mean idle time in the step's run of the task graph, as
 * SWIFT's dead time: the run's wall time less the tasks' summed times
 * shared over the threads. */
static double dead_time_ms(const struct engine *e, double run_ms) {
  double busy_ns = 0;
  const int n = qsched_nr_tasks(e->sched);
  for (int t = 0; t < n; t++) {
    int64_t start, end;
    int thread;
    if (qsched_task_timing(e->sched, t, &start, &end, &thread) == QSCHED_OK &&
        thread >= 0)
      busy_ns += (double)(end - start);
  }
  return fmax(0.0, run_ms - 1e-6 * busy_ns / e->nr_threads);
}

static void step_line(struct engine *e, double wall_ms, double dead_ms) {
  int lo = atomic_load(&e->bin_min), hi = atomic_load(&e->bin_max);
  if (lo > hi) lo = hi = 0; /* nothing was updated */
  double t = timeline_time(&e->tl, e->ti_current);
  double dt = e->step > 0 ? t - e->out.last_step_time : 0.0;
  e->out.last_step_time = t;
  long long updates = atomic_load(&e->updates);
  long long g_updates = atomic_load(&e->g_updates);
  const char *fmt = "  %6lld %14e %12.7f %12.7f %14e %4d %4d %12lld %12lld "
                    "%12lld %12lld %12lld %21.3f %6u %17.3f\n";
  const unsigned props = e->step_props;
  e->step_props = 0;
  if (!e->timesteps) return; /* not rank 0 */
  /* no stars, sinks or black holes: their updates are 0 */
  printf(fmt, e->step, t, 1.0, 0.0, dt, lo, hi, updates, g_updates, 0LL, 0LL,
         0LL, wall_ms, props, dead_ms);
  fprintf(e->timesteps, fmt, e->step, t, 1.0, 0.0, dt, lo, hi, updates,
          g_updates, 0LL, 0LL, 0LL, wall_ms, props, dead_ms);
  fflush(e->timesteps);
}

static void progress(struct engine *e, double t) {
  double done = (t - e->tl.time_begin) / (e->tl.time_end - e->tl.time_begin);
  double elapsed = outputs_wall_clock() - e->wall_start;
  /* a line every 10 s, once the run has taken 10 s */
  if (done <= 0 || elapsed < e->out.last_progress + 10 || e->dom.rank != 0) return;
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

/* Each rank writes its own files, SWIFT's way: task_dump-step%d.dat on one
 * rank, task_dump_MPI-step%d.rank%d.dat (%d the rank) on several. */
static void dump_name(const struct engine *e, const char *what, const char *ext,
                      char *path, size_t size) {
  if (e->dom.nr_ranks == 1)
    snprintf(path, size, "%s/%s-step%lld.%s", e->out.dir, what, e->step, ext);
  else
    snprintf(path, size, "%s/%s_MPI-step%lld.rank%d.%s", e->out.dir, what,
             e->step, e->dom.rank, ext);
}

static int task_dump(struct engine *e, struct sph_error *err) {
  if (e->step == 0 && e->dom.rank == 0 && write_task_types(e, err)) return -1;
  char path[1100];
  dump_name(e, "task_dump", "dat", path, sizeof path);
  int rc = qsched_write_timings(e->sched, path);
  if (rc != QSCHED_OK)
    return sph_fail(err, "%s: %s", path, qsched_strerror(rc));
  /* the graph itself, with each task's cost (its time at the previous
   * step, ns), for the scheduler suite's scaling model */
  dump_name(e, "task_graph", "txt", path, sizeof path);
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

/* Every statistics line and snapshot due in [now, next), or at the very
 * end, each after predicting the particles to its time. */
static int write_due_outputs(struct engine *e, integertime_t next,
                             struct sph_error *err) {
  double t_next = next <= TIMELINE_MAX ? timeline_time(&e->tl, next) : INFINITY;
  if (e->ti_current >= TIMELINE_MAX) t_next = INFINITY;
  double t_end = e->tl.time_end;
  for (;;) {
    double ts = scheduled(e->tl.time_begin, e->out.statistics_delta,
                          e->next_statistics);
    double tsnap = scheduled(e->out.snapshot_first, e->out.snapshot_delta,
                             e->next_snapshot);
    double t = fmin(ts, tsnap);
    if (!(t < t_next) || t > t_end * (1 + 1e-12)) return 0;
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
      e->step_props |= STEP_PROP_SNAPSHOT;
    }
  }
}

int outputs_after_step(struct engine *e, integertime_t next,
                       const struct step_timing *timing, struct sph_error *err) {
  /* before any output: a snapshot's gravity may run tasks of its own */
  double dead_ms = dead_time_ms(e, timing->run_ms);
  if (e->out.task_dump_every > 0 && e->step % e->out.task_dump_every == 0 &&
      task_dump(e, err))
    return -1;
  if (write_due_outputs(e, next, err)) return -1;
  step_line(e, timing->wall_ms, dead_ms);
  progress(e, timeline_time(&e->tl, e->ti_current));
  return 0;
}
