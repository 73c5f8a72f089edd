/* test_force_checks.c - checks gravity/force_checks.h on 2000 random
 * gparts with unequal masses and softenings (many pairs overlap).
 *
 *   - Open box: the exact forces and potentials equal an O(N^2) loop
 *     written here from the Wendland C2 density itself (the enclosed mass
 *     and the potential by Gauss-Legendre quadrature of the profile, not
 *     softening.h's polynomials), and do not depend on the thread count.
 *   - Periodic cube (1000 of them): Newton's third law, sum m a = 0 (the
 *     Ewald lookup is odd), and the thread count does not matter either.
 *   - The summary: with code accelerations set to the exact ones times
 *     1 + delta and potentials times 1 - 2 delta, for known deltas, the
 *     percentiles are the ones of the deltas (linear interpolation between
 *     order statistics) in both boxes' definitions.
 *   - The file: header with the columns line, one complete row per checked
 *     gpart whose values are the exact and code ones, the summary line
 *     last, no temporary left; the ids are exactly the multiples of
 *     `every`; none selected gives a header-only file.
 *   - Bad input fails with a message and leaves no file.
 * Each failure prints one line; any failure makes the exit status 1. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gravity/force_checks.h"
#include "check_support.h"

#define COUNT 2000
#define G_TEST 0.75

/* Random positions in [0, 1)^3, masses in [0.5, 1.5] / COUNT, softenings
 * in [0.01, 0.03] (supports up to 0.09, beyond the mean spacing 0.08), and
 * the ids 1..COUNT in shuffled array order. */
static void make_gparts(struct gpart *g) {
  memset(g, 0, COUNT * sizeof *g);
  for (int i = 0; i < COUNT; i++) {
    for (int d = 0; d < 3; d++) g[i].x[d] = check_uniform(0.0, 1.0);
    g[i].mass = (float)(check_uniform(0.5, 1.5) / COUNT);
    g[i].epsilon = (float)check_uniform(0.01, 0.03);
    g[i].id = i + 1;
    g[i].part = -1;
    g[i].type = GPART_DARK_MATTER;
  }
  for (int i = COUNT - 1; i > 0; i--) {
    const int j = rand() % (i + 1);
    const long long id = g[i].id;
    g[i].id = g[j].id;
    g[j].id = id;
  }
}

/* 8-point Gauss-Legendre on [0, 1]: exact for polynomials of degree 15. */
static const double gauss_x[8] = {0.0198550717512319, 0.1016667612931866,
                                  0.2372337950418355, 0.4082826787521751,
                                  0.5917173212478249, 0.7627662049581645,
                                  0.8983332387068134, 0.9801449282487681};
static const double gauss_w[8] = {0.0506142681451881, 0.1111905172266872,
                                  0.1568533229389436, 0.1813418916891810,
                                  0.1813418916891810, 0.1568533229389436,
                                  0.1111905172266872, 0.0506142681451881};

/* The Wendland C2 density of unit mass and support 1 (Wendland 1995):
 * rho(u) = 21 / (2 pi) (1 - u)^4 (1 + 4u). */
static double wendland_4pi_u2_rho(double u) {
  return 42.0 * u * u * pow(1.0 - u, 4) * (1.0 + 4.0 * u);
}

/* The mass within u: the integral of 4 pi s^2 rho(s) over [0, u]. */
static double enclosed_mass(double u) {
  double sum = 0.0;
  for (int q = 0; q < 8; q++) sum += gauss_w[q] * wendland_4pi_u2_rho(u * gauss_x[q]);
  return u * sum;
}

/* The potential per G m / H at u < 1: 1 (the outside's) plus the integral
 * of M(s) / s^2 from u to 1 (M / s^2 is a polynomial: M ~ s^3). */
static double potential_depth(double u) {
  double sum = 0.0;
  for (int q = 0; q < 8; q++) {
    const double s = u + (1.0 - u) * gauss_x[q];
    sum += gauss_w[q] * enclosed_mass(s) / (s * s);
  }
  return 1.0 + (1.0 - u) * sum;
}

/* The open-box force and potential on gpart i, with *scale the sum of the
 * pair forces' magnitudes (the rounding scale of the result). */
static void independent_exact(const struct gpart *g, int i, double a[3],
                              double *phi, double *scale) {
  a[0] = a[1] = a[2] = *phi = *scale = 0.0;
  for (int j = 0; j < COUNT; j++) {
    if (j == i) continue;
    double dx[3], r2 = 0.0;
    for (int d = 0; d < 3; d++) {
      dx[d] = g[i].x[d] - g[j].x[d];
      r2 += dx[d] * dx[d];
    }
    const double r = sqrt(r2), m = g[j].mass;
    const double H = 3.0 * fmax(g[i].epsilon, g[j].epsilon), u = r / H;
    const double enclosed = u < 1.0 ? enclosed_mass(u) : 1.0;
    for (int d = 0; d < 3; d++) a[d] -= G_TEST * m * enclosed * dx[d] / (r2 * r);
    *phi -= G_TEST * m * (u < 1.0 ? potential_depth(u) / H : 1.0 / r);
    *scale += G_TEST * m * enclosed / r2;
  }
}

static size_t *all_indices(void) {
  size_t *which = malloc(COUNT * sizeof *which);
  for (size_t i = 0; i < COUNT; i++) which[i] = i;
  return which;
}

static void check_open_exact(const struct gpart *g, const struct gravity_props *gp) {
  const double box[3] = {1.0, 1.0, 1.0};
  size_t *which = all_indices();
  double (*a1)[3] = malloc(COUNT * sizeof *a1), (*a3)[3] = malloc(COUNT * sizeof *a3);
  double *phi1 = malloc(COUNT * sizeof *phi1), *phi3 = malloc(COUNT * sizeof *phi3);
  struct sph_error e;
  check_true(force_checks_exact(g, COUNT, gp, box, NULL, which, COUNT, 1, a1, phi1, &e) == 0,
              "open exact, 1 thread");
  check_true(force_checks_exact(g, COUNT, gp, box, NULL, which, COUNT, 3, a3, phi3, &e) == 0,
              "open exact, 3 threads");
  double worst_a = 0.0, worst_phi = 0.0;
  int same = 1;
  for (int i = 0; i < COUNT; i += 10) {
    double a[3], phi, scale;
    independent_exact(g, i, a, &phi, &scale);
    const double da[3] = {a1[i][0] - a[0], a1[i][1] - a[1], a1[i][2] - a[2]};
    worst_a = fmax(worst_a, sqrt(da[0] * da[0] + da[1] * da[1] + da[2] * da[2]) / scale);
    worst_phi = fmax(worst_phi, fabs(phi1[i] - phi) / fabs(phi));
  }
  for (int i = 0; i < COUNT; i++)
    same &= memcmp(a1[i], a3[i], sizeof a1[i]) == 0 && phi1[i] == phi3[i];
  printf("open exact vs independent loop: |da| / sum|a_j| %.2e, |dphi / phi| %.2e\n",
         worst_a, worst_phi);
  /* Both sum ~2000 doubles (the potentials all negative, no cancellation);
   * the quadratures are exact; so rounding, ~2000 * 1e-16. */
  check_below("open exact acceleration vs independent loop", worst_a, 1e-12);
  check_below("open exact potential vs independent loop", worst_phi, 1e-12);
  check_true(same, "open exact: 1 and 3 threads give the same bits");
  free(which);
  free(a1);
  free(a3);
  free(phi1);
  free(phi3);
}

/* On the first half of the gparts (every pair, both ways: 1e6 lookups). */
static void check_periodic_exact(const struct gpart *g, const struct gravity_props *gp,
                                 const struct ewald_table *ewald) {
  const double box[3] = {1.0, 1.0, 1.0};
  const size_t n = COUNT / 2;
  size_t *which = all_indices();
  double (*a1)[3] = malloc(COUNT * sizeof *a1), (*a2)[3] = malloc(COUNT * sizeof *a2);
  double *phi1 = malloc(COUNT * sizeof *phi1), *phi2 = malloc(COUNT * sizeof *phi2);
  struct sph_error e;
  check_true(force_checks_exact(g, n, gp, box, ewald, which, n, 1, a1, phi1, &e) == 0,
              "periodic exact, 1 thread");
  check_true(force_checks_exact(g, n, gp, box, ewald, which, n, 2, a2, phi2, &e) == 0,
              "periodic exact, 2 threads");
  double momentum[3] = {0.0, 0.0, 0.0}, scale = 0.0;
  int same = 1;
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) momentum[d] += g[i].mass * a1[i][d];
    scale += g[i].mass * sqrt(a1[i][0] * a1[i][0] + a1[i][1] * a1[i][1] + a1[i][2] * a1[i][2]);
    same &= memcmp(a1[i], a2[i], sizeof a1[i]) == 0 && phi1[i] == phi2[i];
  }
  const double p = sqrt(momentum[0] * momentum[0] + momentum[1] * momentum[1] +
                        momentum[2] * momentum[2]);
  printf("periodic exact: |sum m a| / sum m |a| %.2e\n", p / scale);
  /* pairs cancel up to the rounding of the separations and sums */
  check_below("periodic exact: sum m a = 0", p / scale, 1e-12);
  check_true(same, "periodic exact: 1 and 2 threads give the same bits");
  free(which);
  free(a1);
  free(a2);
  free(phi1);
  free(phi2);
}

/* The p-th percentile of sorted[0..n) by linear interpolation, as
 * force_checks.h defines it (numpy's default). */
static double expected_percentile(const double *sorted, size_t n, double p) {
  const double position = p / 100.0 * (double)(n - 1);
  const size_t lo = (size_t)floor(position);
  const size_t hi = lo + 1 < n ? lo + 1 : lo;
  return sorted[lo] + (position - (double)lo) * (sorted[hi] - sorted[lo]);
}

/* Gives the checked gparts code values exact * (1 + delta), potential
 * exact * (1 - 2 delta), delta a shuffle of k * 1e-4 (k = 1..n); returns
 * the deltas sorted. */
static double *set_code_values(struct gpart *g, const size_t *which, size_t n,
                               double (*a_exact)[3], const double *phi_exact) {
  double *delta = malloc(n * sizeof *delta), *sorted = malloc(n * sizeof *sorted);
  for (size_t q = 0; q < n; q++) delta[q] = sorted[q] = (double)(q + 1) * 1e-4;
  for (size_t q = n - 1; q > 0; q--) {
    const size_t r = (size_t)rand() % (q + 1);
    const double t = delta[q];
    delta[q] = delta[r];
    delta[r] = t;
  }
  for (size_t q = 0; q < n; q++) {
    struct gpart *gi = &g[which[q]];
    for (int d = 0; d < 3; d++) gi->a_grav[d] = (float)(a_exact[q][d] * (1.0 + delta[q]));
    gi->potential = (float)(phi_exact[q] * (1.0 - 2.0 * delta[q]));
  }
  free(delta);
  return sorted;
}

/* The float code values err by 2^-24 relative per component, so the
 * acceleration's relative error is delta within 1e-7 (1.5 * 6e-8); the
 * periodic potential's scale is the rms, not |phi|, so its percentiles
 * are only checked in the open box. */
static void check_percentiles(const struct force_check_summary *s, const double *sorted,
                              size_t n, int periodic) {
  const double tolerance = 1e-7;
  check_true(s->checked == n, "summary: number checked");
  check_below("summary a median", fabs(s->a_median - expected_percentile(sorted, n, 50)), tolerance);
  check_below("summary a 90%", fabs(s->a_p90 - expected_percentile(sorted, n, 90)), tolerance);
  check_below("summary a 99%", fabs(s->a_p99 - expected_percentile(sorted, n, 99)), tolerance);
  check_true(s->potential_relative == !periodic, "summary: potential's normalisation");
  if (periodic) return;
  check_below("summary phi median", fabs(s->phi_median - 2 * expected_percentile(sorted, n, 50)),
               2 * tolerance);
  check_below("summary phi 99%", fabs(s->phi_p99 - 2 * expected_percentile(sorted, n, 99)),
               2 * tolerance);
}

/* A data row of the file, parsed. */
struct row {
  long long id;
  double x[3], a_exact[3], a_code[3], phi_exact, phi_code, error;
};

/* Reads `path`: checks the header's columns line and the summary line
 * last, returns the rows (*n of them) or NULL if it cannot be read. */
static struct row *read_check_file(const char *path, size_t *n, const char *summary) {
  FILE *f = fopen(path, "r");
  *n = 0;
  if (!f) return NULL;
  struct row *rows = malloc((COUNT + 1) * sizeof *rows);
  char line[1024], last[1024] = "";
  int columns_line = 0, rows_ok = 1;
  while (fgets(line, sizeof line, f)) {
    strcpy(last, line);
    if (line[0] == '#') {
      columns_line |= strcmp(line, "# columns: id x y z a_exact_x a_exact_y a_exact_z "
                                   "a_code_x a_code_y a_code_z phi_exact phi_code rel_err_a\n") == 0;
      continue;
    }
    struct row *r = &rows[*n];
    rows_ok &= *n < COUNT &&
               sscanf(line, "%lld %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &r->id,
                      &r->x[0], &r->x[1], &r->x[2], &r->a_exact[0], &r->a_exact[1],
                      &r->a_exact[2], &r->a_code[0], &r->a_code[1], &r->a_code[2],
                      &r->phi_exact, &r->phi_code, &r->error) == 13;
    if (*n < COUNT) (*n)++;
  }
  fclose(f);
  char want_last[1024];
  snprintf(want_last, sizeof want_last, "# summary: %s\n", summary);
  check_true(columns_line, "file: the columns line of the header");
  check_true(rows_ok, "file: every row has 13 numbers");
  check_true(strcmp(last, want_last) == 0, "file: the summary line comes last");
  return rows;
}

/* Each row is a multiple of `every`, each multiple appears once, and its
 * numbers are the gpart's and the exact ones. */
static void check_rows(const struct row *rows, size_t n, const struct gpart *g, long long every,
                       const size_t *which, double (*a_exact)[3], const double *phi_exact) {
  size_t expected = 0;
  for (int i = 0; i < COUNT; i++) expected += g[i].id % every == 0;
  check_true(n == expected, "file: one row per multiple of every");
  char *seen = calloc(COUNT + 1, 1);
  int ok = 1;
  for (size_t q = 0; q < n && q < expected; q++) {
    const struct gpart *gi = &g[which[q]];
    ok &= rows[q].id % every == 0 && rows[q].id >= 1 && rows[q].id <= COUNT &&
          !seen[rows[q].id] && rows[q].id == gi->id;
    if (rows[q].id >= 1 && rows[q].id <= COUNT) seen[rows[q].id] = 1;
    for (int d = 0; d < 3; d++) {
      ok &= rows[q].x[d] == gi->x[d];
      /* exact columns are printed with 11 significant digits */
      ok &= fabs(rows[q].a_exact[d] - a_exact[q][d]) <= 1e-10 * fabs(a_exact[q][d]);
      ok &= (float)rows[q].a_code[d] == gi->a_grav[d];
    }
    ok &= fabs(rows[q].phi_exact - phi_exact[q]) <= 1e-10 * fabs(phi_exact[q]);
    ok &= (float)rows[q].phi_code == gi->potential;
  }
  check_true(ok, "file: rows are the selected gparts' exact and code values");
  free(seen);
}

/* The whole check on one box: exact values for the selection, code values
 * from them, force_checks_run, then its summary and file. */
static void check_run(struct gpart *g, const struct gravity_props *gp,
                      const struct ewald_table *ewald, long long every, const char *path) {
  const double box[3] = {1.0, 1.0, 1.0};
  struct sph_error e;
  size_t *which, n;
  check_true(force_checks_select(g, COUNT, every, &which, &n, &e) == 0, "select");
  double (*a_exact)[3] = malloc(n * sizeof *a_exact), *phi_exact = malloc(n * sizeof *phi_exact);
  check_true(force_checks_exact(g, COUNT, gp, box, ewald, which, n, 2, a_exact, phi_exact,
                                 &e) == 0, "exact for the selection");
  double *sorted = set_code_values(g, which, n, a_exact, phi_exact);
  struct force_check_summary s;
  if (force_checks_run(g, COUNT, gp, box, ewald, every, 2, path, 12, 0.25, &s, &e) != 0) {
    printf("FAIL force_checks_run: %s\n", e.msg);
    check_failures++;
  } else {
    char line[512];
    force_checks_format(&s, line, sizeof line);
    printf("%s\n", line);
    check_percentiles(&s, sorted, n, gp->periodic);
    size_t rows_read;
    struct row *rows = read_check_file(path, &rows_read, line);
    check_true(rows != NULL, "file written");
    if (rows) check_rows(rows, rows_read, g, every, which, a_exact, phi_exact);
    free(rows);
    char tmp[256];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    check_true(access(tmp, F_OK) != 0, "no temporary file left");
  }
  free(which);
  free(a_exact);
  free(phi_exact);
  free(sorted);
}

/* every beyond the largest id: nothing checked, a header-only file. */
static void check_none_selected(const struct gpart *g, const struct gravity_props *gp) {
  const double box[3] = {1.0, 1.0, 1.0};
  struct sph_error e;
  struct force_check_summary s;
  const char *path = "gravity_checks_none.txt";
  check_true(force_checks_run(g, COUNT, gp, box, NULL, COUNT + 1, 1, path, 3, 0.0, &s, &e) == 0 &&
                  s.checked == 0 && s.a_median == 0.0,
              "none selected: run succeeds with 0 checked");
  char line[512];
  size_t n;
  struct row *rows = read_check_file(path, &n, force_checks_format(&s, line, sizeof line));
  check_true(rows != NULL && n == 0, "none selected: header-only file");
  check_true(strstr(line, "gravity force checks step 3: 0 particles") == line,
              "summary line's beginning");
  free(rows);
}

static void check_bad_input(const struct gpart *g, const struct gravity_props *open,
                            const struct gravity_props *periodic, const struct ewald_table *ewald) {
  const double cube[3] = {1.0, 1.0, 1.0}, slab[3] = {1.0, 1.0, 2.0};
  struct sph_error e;
  struct force_check_summary s;
  e.msg[0] = 0;
  check_true(force_checks_run(g, COUNT, open, cube, NULL, 0, 1, "bad0.txt", 0, 0.0, &s, &e) == -1 &&
                  e.msg[0] && access("bad0.txt", F_OK) != 0,
              "every 0 fails");
  check_true(force_checks_run(g, COUNT, periodic, slab, ewald, 100, 1, "bad1.txt", 0, 0.0, &s,
                               &e) == -1 && access("bad1.txt", F_OK) != 0,
              "periodic non-cube fails");
  check_true(force_checks_run(g, COUNT, periodic, cube, NULL, 100, 1, "bad2.txt", 0, 0.0, &s,
                               &e) == -1 && access("bad2.txt", F_OK) != 0,
              "periodic without a table fails");
  check_true(force_checks_run(g, COUNT, open, cube, NULL, 100, 0, "bad3.txt", 0, 0.0, &s, &e) ==
                  -1 && access("bad3.txt", F_OK) != 0,
              "0 threads fails");
  check_true(force_checks_run(g, COUNT, open, cube, NULL, 100, 1, "no_such_dir/x.txt", 0, 0.0,
                               &s, &e) == -1 && strstr(e.msg, "no_such_dir") != NULL,
              "unwritable path fails and names it");
}

int main(void) {
  srand(4242);
  struct gpart *g = malloc(COUNT * sizeof *g);
  make_gparts(g);
  const struct gravity_props open = {.G = G_TEST, .periodic = 0};
  const struct gravity_props periodic = {.G = G_TEST, .periodic = 1};
  struct ewald_table *ewald;
  struct sph_error e;
  if (ewald_table_create(EWALD_DEFAULT_INTERVALS, 2, &ewald, &e) != 0) {
    printf("FAIL ewald_table_create: %s\n", e.msg);
    return 1;
  }
  check_open_exact(g, &open);
  check_periodic_exact(g, &periodic, ewald);
  check_run(g, &open, NULL, 1, "gravity_checks_open.txt");
  check_run(g, &open, NULL, 7, "gravity_checks_every7.txt");
  check_run(g, &periodic, ewald, 5, "gravity_checks_periodic.txt");
  check_none_selected(g, &open);
  check_bad_input(g, &open, &periodic, ewald);
  ewald_table_free(ewald);
  free(g);
  if (check_failures) printf("%d check_failures\n", check_failures);
  return check_status();
}
