/* force_checks.c - exact direct-summation gravity for the force checks
 * (force_checks.h).
 *
 * Data flow of force_checks_run: select the gparts by id % every; sum the
 * exact acceleration and potential of each over all gparts (the checked
 * particles are dealt out to the threads in turn, each summed whole by one
 * thread in array order, so the numbers do not depend on the thread
 * count); write the table to path.tmp and rename it to path; sort the
 * per-particle errors for the percentiles of the summary.
 *
 * A pair (i receiving, j source) at separation dx = x_i - x_j - in a
 * periodic cube the nearest image - adds -G m_j f dx to a_i and -G m_j p
 * to phi_i with f, p from softening_pair at the larger support of the two;
 * in a periodic cube also the Ewald correction G m_j c_a(dx) and
 * -G m_j c_phi(dx), and i's own images -G m_i c_phi(0).  Everything is
 * accumulated in double. */
#include "gravity/force_checks.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gravity/softening.h"

struct exact_job {
  const struct gpart *g;
  size_t count;
  double G;
  double L;  /* the periodic cube's side; 0 in an open box */
  const struct ewald_table *ewald;
  const size_t *which;
  size_t n_which;
  size_t first, stride;  /* this thread's checked particles */
  double (*a_exact)[3];
  double *phi_exact;
};

static void add_softened_pair(const struct gpart *gi, const struct gpart *gj,
                              const double dx[3], double a[3], double *phi) {
  const double r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
  const double H = softening_support(gi->epsilon > gj->epsilon ? gi->epsilon : gj->epsilon);
  double f_over_r3, phi_per_mass;
  softening_pair(r2, H, &f_over_r3, &phi_per_mass);
  for (int d = 0; d < 3; d++) a[d] -= gj->mass * f_over_r3 * dx[d];
  *phi -= gj->mass * phi_per_mass;
}

static void add_ewald(const struct exact_job *job, double mass, const double dx[3],
                      double a[3], double *phi) {
  double a_corr[3], phi_corr;
  ewald_correction(job->ewald, dx, job->L, a_corr, &phi_corr);
  for (int d = 0; d < 3; d++) a[d] += mass * a_corr[d];
  *phi -= mass * phi_corr;
}

/* The exact a and phi (without G) of gpart i in an open box. */
static void sum_open(const struct exact_job *job, size_t i, double a[3], double *phi) {
  const struct gpart *gi = &job->g[i];
  for (size_t j = 0; j < job->count; j++) {
    if (j == i) continue;
    const struct gpart *gj = &job->g[j];
    const double dx[3] = {gi->x[0] - gj->x[0], gi->x[1] - gj->x[1], gi->x[2] - gj->x[2]};
    add_softened_pair(gi, gj, dx, a, phi);
  }
}

/* The same in the periodic cube: nearest images plus the Ewald correction,
 * and i's own images. */
static void sum_periodic(const struct exact_job *job, size_t i, double a[3], double *phi) {
  const struct gpart *gi = &job->g[i];
  const double L = job->L, L_inv = 1.0 / L;
  for (size_t j = 0; j < job->count; j++) {
    if (j == i) continue;
    const struct gpart *gj = &job->g[j];
    double dx[3];
    for (int d = 0; d < 3; d++) {
      dx[d] = gi->x[d] - gj->x[d];
      dx[d] -= L * nearbyint(dx[d] * L_inv);
    }
    add_softened_pair(gi, gj, dx, a, phi);
    add_ewald(job, gj->mass, dx, a, phi);
  }
  const double origin[3] = {0.0, 0.0, 0.0};
  add_ewald(job, gi->mass, origin, a, phi);
}

static void *exact_share(void *arg) {
  const struct exact_job *job = arg;
  for (size_t q = job->first; q < job->n_which; q += job->stride) {
    double a[3] = {0.0, 0.0, 0.0}, phi = 0.0;
    if (job->L > 0.0)
      sum_periodic(job, job->which[q], a, &phi);
    else
      sum_open(job, job->which[q], a, &phi);
    for (int d = 0; d < 3; d++) job->a_exact[q][d] = job->G * a[d];
    job->phi_exact[q] = job->G * phi;
  }
  return NULL;
}

/* Runs exact_share on `threads` threads, the calling one doing share 0. */
static int run_threads(const struct exact_job *base, int threads, struct sph_error *e) {
  struct exact_job *jobs = malloc((size_t)threads * sizeof *jobs);
  pthread_t *ids = malloc((size_t)threads * sizeof *ids);
  if (!jobs || !ids) {
    free(jobs);
    free(ids);
    return sph_fail(e, "gravity force checks: out of memory for %d threads", threads);
  }
  for (int t = 0; t < threads; t++) {
    jobs[t] = *base;
    jobs[t].first = (size_t)t;
    jobs[t].stride = (size_t)threads;
  }
  int started = 1, rc = 0;
  for (; started < threads; started++)
    if (pthread_create(&ids[started], NULL, exact_share, &jobs[started]) != 0) {
      rc = sph_fail(e, "gravity force checks: cannot start thread %d of %d",
                    started + 1, threads);
      break;
    }
  if (rc == 0) exact_share(&jobs[0]);
  for (int t = 1; t < started; t++) pthread_join(ids[t], NULL);
  free(jobs);
  free(ids);
  return rc;
}

/* The periodic cube's side into *L (0 in an open box), after checking that
 * the box and the table fit. */
static int box_side(const struct gravity_props *gp, const double box[3],
                    const struct ewald_table *ewald, double *L, struct sph_error *e) {
  *L = 0.0;
  if (!gp->periodic) return 0;
  if (!(box[0] > 0.0) || box[1] != box[0] || box[2] != box[0])
    return sph_fail(e, "gravity force checks: the periodic box %g x %g x %g is not "
                    "a cube (the Ewald correction needs one)", box[0], box[1], box[2]);
  if (!ewald)
    return sph_fail(e, "gravity force checks: periodic box without an Ewald table");
  *L = box[0];
  return 0;
}

int force_checks_exact(const struct gpart *g, size_t count,
                       const struct gravity_props *gp, const double box[3],
                       const struct ewald_table *ewald, const size_t *which,
                       size_t n_which, int threads, double (*a_exact)[3],
                       double *phi_exact, struct sph_error *e) {
  if (threads < 1)
    return sph_fail(e, "gravity force checks: %d threads (must be >= 1)", threads);
  double L;
  if (box_side(gp, box, ewald, &L, e) != 0) return -1;
  for (size_t q = 0; q < n_which; q++)
    if (which[q] >= count)
      return sph_fail(e, "gravity force checks: index %zu of %zu gparts", which[q], count);
  const struct exact_job base = {g, count, gp->G, L, ewald, which, n_which,
                                 0, 1, a_exact, phi_exact};
  return run_threads(&base, threads, e);
}

int force_checks_select(const struct gpart *g, size_t count, long long every,
                        size_t **which, size_t *n, struct sph_error *e) {
  *which = NULL;
  *n = 0;
  if (every < 1)
    return sph_fail(e, "gravity force checks: every %lld (must be >= 1)", every);
  size_t selected = 0;
  for (size_t i = 0; i < count; i++) selected += g[i].id % every == 0;
  if (selected == 0) return 0;
  *which = malloc(selected * sizeof **which);
  if (!*which) return sph_fail(e, "gravity force checks: out of memory for %zu indices", selected);
  for (size_t i = 0; i < count; i++)
    if (g[i].id % every == 0) (*which)[(*n)++] = i;
  return 0;
}

/* |a - a_exact| / |a_exact|; 0 where both are zero, infinite where only
 * the exact one is. */
static double relative_error(const float a[3], const double a_exact[3]) {
  double diff2 = 0.0, exact2 = 0.0;
  for (int d = 0; d < 3; d++) {
    const double diff = a[d] - a_exact[d];
    diff2 += diff * diff;
    exact2 += a_exact[d] * a_exact[d];
  }
  if (exact2 == 0.0) return diff2 == 0.0 ? 0.0 : INFINITY;
  return sqrt(diff2 / exact2);
}

/* The exact and code values of the checked particles, side by side. */
struct check_table {
  const struct gpart *g;
  const size_t *which;
  size_t n;
  double (*a_exact)[3];
  double *phi_exact;
  double *a_error;    /* relative acceleration error per row */
  double *phi_error;  /* potential error per row (see the summary) */
};

static void write_header(FILE *f, const struct check_table *t, size_t count,
                         const struct gravity_props *gp, double L,
                         long long every, long long step, double time) {
  fprintf(f, "# swiftsph gravity force checks\n");
  fprintf(f, "# step %lld time %.17g\n", step, time);
  fprintf(f, "# checked %zu of %zu gparts (id %% %lld == 0)\n", t->n, count, every);
  if (L > 0.0)
    fprintf(f, "# box: periodic cube of side %.17g (nearest image softened + Ewald "
               "correction, mean density removed)\n", L);
  else
    fprintf(f, "# box: open (direct softened sum)\n");
  fprintf(f, "# G %.17g (internal units)\n", gp->G);
  fprintf(f, "# units: internal; x in length, a in length/time^2, phi in "
             "length^2/time^2 (without the particle's own softened self-potential)\n");
  fprintf(f, "# columns: id x y z a_exact_x a_exact_y a_exact_z a_code_x a_code_y "
             "a_code_z phi_exact phi_code rel_err_a\n");
}

static void write_row(FILE *f, const struct check_table *t, size_t q) {
  const struct gpart *gi = &t->g[t->which[q]];
  const double *ae = t->a_exact[q];
  fprintf(f, "%lld %.17g %.17g %.17g %.10e %.10e %.10e %.9e %.9e %.9e %.10e %.9e %.6e\n",
          gi->id, gi->x[0], gi->x[1], gi->x[2], ae[0], ae[1], ae[2],
          (double)gi->a_grav[0], (double)gi->a_grav[1], (double)gi->a_grav[2],
          t->phi_exact[q], (double)gi->potential, t->a_error[q]);
}

/* Writes tmp_path; fails on any write error (the file is removed then). */
static int write_file(const char *tmp_path, const struct check_table *t, size_t count,
                      const struct gravity_props *gp, double L, long long every,
                      long long step, double time, const char *summary_line,
                      struct sph_error *e) {
  FILE *f = fopen(tmp_path, "w");
  if (!f) return sph_fail(e, "%s: cannot write: %s", tmp_path, strerror(errno));
  write_header(f, t, count, gp, L, every, step, time);
  for (size_t q = 0; q < t->n; q++) write_row(f, t, q);
  fprintf(f, "# summary: %s\n", summary_line);
  int failed = ferror(f);
  int write_errno = errno;
  if (fclose(f) != 0 && !failed) {
    failed = 1;
    write_errno = errno;
  }
  if (failed) {
    remove(tmp_path);
    return sph_fail(e, "%s: cannot write: %s", tmp_path, strerror(write_errno));
  }
  return 0;
}

static int publish(const char *path, const struct check_table *t, size_t count,
                   const struct gravity_props *gp, double L, long long every,
                   long long step, double time, const char *summary_line,
                   struct sph_error *e) {
  char *tmp_path = malloc(strlen(path) + sizeof ".tmp");
  if (!tmp_path) return sph_fail(e, "%s: out of memory", path);
  strcpy(tmp_path, path);
  strcat(tmp_path, ".tmp");
  int rc = write_file(tmp_path, t, count, gp, L, every, step, time, summary_line, e);
  if (rc == 0 && rename(tmp_path, path) != 0) {
    rc = sph_fail(e, "%s: cannot rename %s to it: %s", path, tmp_path, strerror(errno));
    remove(tmp_path);
  }
  free(tmp_path);
  return rc;
}

static int compare_doubles(const void *pa, const void *pb) {
  const double a = *(const double *)pa, b = *(const double *)pb;
  return (a > b) - (a < b);
}

/* The p-th percentile of sorted[0..n), n >= 1, interpolated linearly. */
static double percentile(const double *sorted, size_t n, double p) {
  const double position = p / 100.0 * (double)(n - 1);
  const size_t lo = (size_t)position;
  const double frac = position - (double)lo;
  if (lo + 1 >= n || frac == 0.0) return sorted[lo];
  return sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]);
}

/* Sorts values (in place) and fills the three percentiles. */
static void percentiles(double *values, size_t n, double *median, double *p90,
                        double *p99) {
  *median = *p90 = *p99 = 0.0;
  if (n == 0) return;
  qsort(values, n, sizeof *values, compare_doubles);
  *median = percentile(values, n, 50.0);
  *p90 = percentile(values, n, 90.0);
  *p99 = percentile(values, n, 99.0);
}

/* The per-row errors; the potential's relative to |phi_exact| in an open
 * box, to the rms of phi_exact in a periodic one. */
static void row_errors(struct check_table *t, int periodic) {
  double scale2 = 0.0;
  for (size_t q = 0; q < t->n; q++) scale2 += t->phi_exact[q] * t->phi_exact[q];
  const double rms = t->n ? sqrt(scale2 / (double)t->n) : 0.0;
  for (size_t q = 0; q < t->n; q++) {
    const struct gpart *gi = &t->g[t->which[q]];
    t->a_error[q] = relative_error(gi->a_grav, t->a_exact[q]);
    const double diff = fabs((double)gi->potential - t->phi_exact[q]);
    const double scale = periodic ? rms : fabs(t->phi_exact[q]);
    t->phi_error[q] = scale > 0.0 ? diff / scale : (diff == 0.0 ? 0.0 : INFINITY);
  }
}

/* The percentiles of sorted copies of the errors. */
static int summarise(const struct check_table *t, int periodic,
                     struct force_check_summary *out, struct sph_error *e) {
  out->checked = t->n;
  out->potential_relative = !periodic;
  double *sorted = malloc((t->n ? t->n : 1) * sizeof *sorted);
  if (!sorted) return sph_fail(e, "gravity force checks: out of memory for %zu errors", t->n);
  memcpy(sorted, t->a_error, t->n * sizeof *sorted);
  percentiles(sorted, t->n, &out->a_median, &out->a_p90, &out->a_p99);
  memcpy(sorted, t->phi_error, t->n * sizeof *sorted);
  percentiles(sorted, t->n, &out->phi_median, &out->phi_p90, &out->phi_p99);
  free(sorted);
  return 0;
}

static int allocate_table(struct check_table *t, struct sph_error *e) {
  const size_t n = t->n ? t->n : 1;
  t->a_exact = malloc(n * sizeof *t->a_exact);
  t->phi_exact = malloc(n * sizeof *t->phi_exact);
  t->a_error = malloc(n * sizeof *t->a_error);
  t->phi_error = malloc(n * sizeof *t->phi_error);
  if (t->a_exact && t->phi_exact && t->a_error && t->phi_error) return 0;
  return sph_fail(e, "gravity force checks: out of memory for %zu particles", t->n);
}

static void free_table(struct check_table *t) {
  free((void *)t->which);
  free(t->a_exact);
  free(t->phi_exact);
  free(t->a_error);
  free(t->phi_error);
}

int force_checks_run(const struct gpart *g, size_t count,
                     const struct gravity_props *gp, const double box[3],
                     const struct ewald_table *ewald, long long every,
                     int threads, const char *path, long long step,
                     double time, struct force_check_summary *out,
                     struct sph_error *e) {
  *out = (struct force_check_summary){.step = step, .time = time};
  double L;
  if (box_side(gp, box, ewald, &L, e) != 0) return -1;
  struct check_table t = {.g = g};
  size_t *which;
  if (force_checks_select(g, count, every, &which, &t.n, e) != 0) return -1;
  t.which = which;
  int rc = allocate_table(&t, e);
  if (rc == 0)
    rc = force_checks_exact(g, count, gp, box, ewald, t.which, t.n, threads,
                            t.a_exact, t.phi_exact, e);
  if (rc == 0) {
    row_errors(&t, gp->periodic);
    rc = summarise(&t, gp->periodic, out, e);
  }
  if (rc == 0) {
    char line[512];
    force_checks_format(out, line, sizeof line);
    rc = publish(path, &t, count, gp, L, every, step, time, line, e);
  }
  free_table(&t);
  return rc;
}

char *force_checks_format(const struct force_check_summary *s, char *buf,
                          size_t size) {
  const char *phi_name = s->potential_relative ? "|phi - phi_exact|/|phi_exact|"
                                               : "|phi - phi_exact|/rms(phi_exact)";
  snprintf(buf, size,
           "gravity force checks step %lld: %zu particles, |a - a_exact|/|a_exact| "
           "median %.2e, 90%% %.2e, 99%% %.2e; %s median %.2e, 90%% %.2e, 99%% %.2e",
           s->step, s->checked, s->a_median, s->a_p90, s->a_p99, phi_name,
           s->phi_median, s->phi_p90, s->phi_p99);
  return buf;
}
