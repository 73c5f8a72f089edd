/* test_gravity_tree.c - the tree-gravity tasks against direct summation.
 *
 * What and why: gravity_tasks.h's functions, run in the order the engine
 * runs them (multipoles_build, self, pair / long_range by
 * gravity_top_pair_kind, down), on an octree of real size, compared with
 * the O(N^2) sum of softening.h's pair force in double precision:
 * - a Plummer sphere, all active, geometric theta 0.5 and 0.7 and adaptive
 *   epsilon_fmm 1e-3 (after a first step that gives a_grav_prev): median
 *   and 99th-percentile relative acceleration errors, and the median
 *   potential error;
 * - the total force sum m a, at float rounding with every interaction
 *   mutual;
 * - a time step with a third of the particles inactive: the active ones
 *   get what they got with all active, the inactive ones nothing;
 * - a periodic box with clumps, truncated kernels, against the truncated
 *   pair force summed over the nearest images closer than r_cut_max r_s
 *   (the tree's reach), and its total force.
 * The octree is built here (split while a cell holds more than 400
 * gparts, the default Scheduler:cell_split_size) so the test depends only
 * on the gravity module.
 *
 * Run with `--time N theta [split_size]` it is instead the benchmark of
 * the report: it times (CPU time) full force evaluations of an N-particle
 * Plummer sphere on one thread and measures their errors on a sample of
 * 2000 particles (no asserts); theta < 0 means the adaptive criterion with
 * epsilon_fmm = -theta. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gravity/gravity_tasks.h"
#include "gravity/softening.h"
#include "gravity/truncation.h"
#include "check_support.h"

enum { SPLIT_SIZE = 400, MAX_DEPTH = 30 };

/* ---- a hand-built octree ---- */

struct tree {
  struct space s;
  struct cell **blocks; /* the progeny, 8 cells each, for freeing */
  int nr_blocks, cap_blocks;
  int split_size;
};

static int octant(const struct cell *c, const double x[3]) {
  int o = 0;
  for (int k = 0; k < 3; k++)
    if (x[k] >= c->loc[k] + 0.5 * c->width[k]) o |= 4 >> k;
  return o;
}

/* Stable counting sort of g[0..n) by key[] < nr_keys; first[] gets the
 * start of each key's run (first[nr_keys] = n). */
static void sort_by_key(struct gpart *g, int n, const int *key, int nr_keys,
                        int *first) {
  struct gpart *tmp = malloc((size_t)n * sizeof *tmp);
  memset(first, 0, (size_t)(nr_keys + 1) * sizeof *first);
  for (int i = 0; i < n; i++) first[key[i] + 1]++;
  for (int k = 0; k < nr_keys; k++) first[k + 1] += first[k];
  int *fill = malloc((size_t)nr_keys * sizeof *fill);
  memcpy(fill, first, (size_t)nr_keys * sizeof *fill);
  for (int i = 0; i < n; i++) tmp[fill[key[i]]++] = g[i];
  memcpy(g, tmp, (size_t)n * sizeof *g);
  free(fill);
  free(tmp);
}

static void split_cell(struct tree *t, struct cell *c) {
  const int n = c->grav.count;
  if (n <= t->split_size || c->depth >= MAX_DEPTH) return;
  int *key = malloc((size_t)n * sizeof *key), first[9];
  for (int i = 0; i < n; i++) key[i] = octant(c, c->grav.parts[i].x);
  sort_by_key(c->grav.parts, n, key, 8, first);
  free(key);
  struct cell *kids = calloc(8, sizeof *kids);
  if (t->nr_blocks == t->cap_blocks) {
    t->cap_blocks = 2 * t->cap_blocks + 16;
    t->blocks = realloc(t->blocks, (size_t)t->cap_blocks * sizeof *t->blocks);
  }
  t->blocks[t->nr_blocks++] = kids;
  c->split = 1;
  for (int o = 0; o < 8; o++) {
    struct cell *k = &kids[o];
    for (int d = 0; d < 3; d++) {
      k->width[d] = 0.5 * c->width[d];
      k->loc[d] = c->loc[d] + ((o & (4 >> d)) ? k->width[d] : 0.0);
    }
    k->depth = c->depth + 1;
    k->top = c->top;
    k->grav.parts = c->grav.parts + first[o];
    k->grav.count = first[o + 1] - first[o];
    c->progeny[o] = k;
    split_cell(t, k);
  }
}

/* cdim^3 top cells over [origin, origin + dim) (periodic or open). */
static void tree_build(struct tree *t, struct gpart *g, int n,
                       const double origin[3], double dim, int cdim,
                       int periodic, int split_size) {
  memset(t, 0, sizeof *t);
  t->split_size = split_size;
  struct space *s = &t->s;
  s->gparts = g;
  s->nr_gparts = (size_t)n;
  s->periodic = periodic;
  s->nr_top = cdim * cdim * cdim;
  s->top = calloc((size_t)s->nr_top, sizeof *s->top);
  for (int k = 0; k < 3; k++) {
    s->dim[k] = dim;
    s->origin[k] = origin[k];
    s->cdim[k] = cdim;
  }
  int *key = malloc((size_t)n * sizeof *key);
  int *first = malloc((size_t)(s->nr_top + 1) * sizeof *first);
  for (int i = 0; i < n; i++) {
    int idx[3];
    for (int k = 0; k < 3; k++) {
      idx[k] = (int)((g[i].x[k] - origin[k]) / dim * cdim);
      idx[k] = idx[k] < 0 ? 0 : idx[k] >= cdim ? cdim - 1 : idx[k];
    }
    key[i] = (idx[0] * cdim + idx[1]) * cdim + idx[2];
  }
  sort_by_key(g, n, key, s->nr_top, first);
  for (int c = 0; c < s->nr_top; c++) {
    struct cell *top = &s->top[c];
    const int idx[3] = {c / (cdim * cdim), (c / cdim) % cdim, c % cdim};
    for (int k = 0; k < 3; k++) {
      top->width[k] = dim / cdim;
      top->loc[k] = origin[k] + idx[k] * top->width[k];
    }
    top->top = top;
    top->grav.parts = g + first[c];
    top->grav.count = first[c + 1] - first[c];
    split_cell(t, top);
  }
  free(key);
  free(first);
}

static void tree_free(struct tree *t) {
  gravity_tensors_free(&t->s);
  for (int b = 0; b < t->nr_blocks; b++) free(t->blocks[b]);
  free(t->blocks);
  free(t->s.top);
}

/* ---- the force loop as the engine orders it ---- */

static void force_loop(const struct gravity_props *gp, struct space *s,
                       integertime_t now) {
  for (int t = 0; t < s->nr_top; t++) gravity_multipoles_build(gp, &s->top[t], now);
  for (int t = 0; t < s->nr_top; t++) gravity_self(gp, &s->top[t], now);
  for (int i = 0; i < s->nr_top; i++)
    for (int j = i + 1; j < s->nr_top; j++) {
      double shift[3];
      if (gravity_top_pair_kind(gp, s, &s->top[i], &s->top[j], shift) ==
          GRAVITY_TOP_PAIR)
        gravity_pair(gp, &s->top[i], &s->top[j], shift, now);
    }
  for (int t = 0; t < s->nr_top; t++) gravity_long_range(gp, s, &s->top[t], now);
  for (int t = 0; t < s->nr_top; t++) gravity_down(gp, &s->top[t], now);
}

/* ---- particles and references ---- */

/* Plummer (1911) sphere of scale a about centre: r = a / sqrt(u^-2/3 - 1)
 * for the enclosed mass fraction u (capped at 0.99, r < 7.0 a). */
static void plummer(struct gpart *g, int n, const double centre[3], double a,
                    double mass, double eps) {
  for (int i = 0; i < n; i++) {
    const double u = check_uniform(0.0, 0.99);
    const double r = a / sqrt(pow(u, -2.0 / 3.0) - 1.0);
    const double cos_t = check_uniform(-1.0, 1.0), phi = check_uniform(0.0, 2.0 * acos(-1.0));
    const double sin_t = sqrt(1.0 - cos_t * cos_t);
    memset(&g[i], 0, sizeof g[i]);
    g[i].x[0] = centre[0] + r * sin_t * cos(phi);
    g[i].x[1] = centre[1] + r * sin_t * sin(phi);
    g[i].x[2] = centre[2] + r * cos_t;
    g[i].mass = (float)(mass / n);
    g[i].epsilon = (float)eps;
    g[i].id = i;
    g[i].part = -1;
    g[i].type = GPART_DARK_MATTER;
  }
}

/* Sum over j != i of the softened (and, r_s > 0, truncated) pair force of
 * the nearest image (box > 0: periodic side), in double precision; r_cut >
 * 0: only the pairs closer than r_cut (the tree's reach). */
static void direct_one(const struct gpart *g, int n, int i, double G,
                       double r_s, double r_cut, double box, double a[3],
                       double *pot) {
  a[0] = a[1] = a[2] = *pot = 0.0;
  for (int j = 0; j < n; j++) {
    if (j == i) continue;
    double d[3];
    for (int k = 0; k < 3; k++) {
      d[k] = g[i].x[k] - g[j].x[k];
      if (box > 0.0) d[k] -= box * round(d[k] / box);
    }
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (r_cut > 0.0 && r2 >= r_cut * r_cut) continue;
    const double H = fmax(softening_support(g[i].epsilon),
                          softening_support(g[j].epsilon));
    double f, phi, fp = 1.0, ff = 1.0;
    softening_pair(r2, H, &f, &phi);
    if (r_s > 0.0) truncation_factors(sqrt(r2), r_s, &fp, &ff);
    for (int k = 0; k < 3; k++) a[k] -= G * g[j].mass * f * ff * d[k];
    *pot -= G * g[j].mass * phi * fp;
  }
}

static int compare_doubles(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double percentile(double *v, int n, double q) {
  qsort(v, (size_t)n, sizeof *v, compare_doubles);
  return v[(int)(q * (n - 1))];
}

struct errors {
  double median, p99, pot_median;
};

/* Relative errors of the gparts (found by id) sample[0..m) against the
 * direct sums; the tree has reordered the gparts, so they are looked up
 * through by_id. */
static struct errors measure(const struct gpart *g, int n, const int *sample,
                             int m, double G, double r_s, double r_cut,
                             double box) {
  double *ea = malloc((size_t)m * sizeof *ea), *ep = malloc((size_t)m * sizeof *ep);
  for (int s = 0; s < m; s++) {
    const int i = sample[s];
    double a[3], pot;
    direct_one(g, n, i, G, r_s, r_cut, box, a, &pot);
    double d2 = 0.0, a2 = 0.0;
    for (int k = 0; k < 3; k++) {
      d2 += (g[i].a_grav[k] - a[k]) * (g[i].a_grav[k] - a[k]);
      a2 += a[k] * a[k];
    }
    ea[s] = sqrt(d2 / a2);
    ep[s] = fabs(g[i].potential - pot) / fabs(pot);
  }
  struct errors e = {percentile(ea, m, 0.5), percentile(ea, m, 0.99),
                     percentile(ep, m, 0.5)};
  free(ea);
  free(ep);
  return e;
}

static void all_indices(int *sample, int n) {
  for (int i = 0; i < n; i++) sample[i] = i;
}

static struct gravity_props open_props(enum gravity_mac mac, double theta,
                                       double eps_fmm) {
  struct gravity_props gp = {.G = 1.0, .eta = 0.025, .mac = mac,
                             .theta_cr = theta, .epsilon_fmm = eps_fmm};
  return gp;
}

/* ---- the tests ---- */

static void report(const char *label, struct errors e, double b_med,
                   double b_p99) {
  char what[96];
  snprintf(what, sizeof what, "%s: median rel |da|", label);
  check_below(what, e.median, b_med);
  snprintf(what, sizeof what, "%s: 99th pct rel |da|", label);
  check_below(what, e.p99, b_p99);
  snprintf(what, sizeof what, "%s: median rel |dphi|", label);
  check_below(what, e.pot_median, b_med);
}

static double momentum_residual(const struct gpart *g, int n) {
  double p[3] = {0, 0, 0}, scale = 0.0;
  for (int i = 0; i < n; i++) {
    double a2 = 0.0;
    for (int k = 0; k < 3; k++) {
      p[k] += g[i].mass * (double)g[i].a_grav[k];
      a2 += (double)g[i].a_grav[k] * g[i].a_grav[k];
    }
    scale += g[i].mass * sqrt(a2);
  }
  return sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / scale;
}

static void test_plummer(void) {
  enum { N = 8192 };
  struct gpart *g = malloc(N * sizeof *g);
  const double centre[3] = {0, 0, 0}, origin[3] = {-7.5, -7.5, -7.5};
  plummer(g, N, centre, 1.0, 1.0, 0.005);
  struct tree t;
  tree_build(&t, g, N, origin, 15.0, 3, 0, SPLIT_SIZE);
  struct sph_error e;
  if (gravity_tensors_alloc(&t.s, &e)) {
    printf("alloc: %s\n", e.msg);
    check_failures++;
    return;
  }
  int *sample = malloc(N * sizeof *sample);
  all_indices(sample, N);
  /* Bounds: the measured errors (see the report) with a margin of 1.5-2;
   * for orientation, a single interaction at the opening angle errs by
   * ~theta^(p+1) = 3e-2 (0.5) and 0.17 (0.7), and the sum over many
   * interactions of random sign is far smaller. */
  struct gravity_props gp = open_props(GRAVITY_MAC_GEOMETRIC, 0.5, 0.0);
  force_loop(&gp, &t.s, 0);
  report("Plummer 8192 geometric theta=0.5", measure(g, N, sample, N, 1.0, 0.0, 0.0, 0.0),
         3e-4, 3e-3);
  check_below("Plummer theta=0.5: |sum m a| / sum m|a|", momentum_residual(g, N), 1e-6);
  gp.theta_cr = 0.7;
  force_loop(&gp, &t.s, 0);
  report("Plummer 8192 geometric theta=0.7", measure(g, N, sample, N, 1.0, 0.0, 0.0, 0.0),
         1.5e-3, 1.5e-2);
  check_below("Plummer theta=0.7: |sum m a| / sum m|a|", momentum_residual(g, N), 1e-6);
  /* the last loop left a_grav: a_grav_prev of the adaptive criterion */
  gp = open_props(GRAVITY_MAC_ADAPTIVE, 0.7, 1e-3);
  force_loop(&gp, &t.s, 0);
  /* measured with the absolute multipole powers: median 8.6e-6, 99th
   * 2.6e-4 (with the moment tensors' norms, which cancel: 5.6e-5, 1.7e-3) */
  report("Plummer 8192 adaptive eps_fmm=1e-3", measure(g, N, sample, N, 1.0, 0.0, 0.0, 0.0),
         3e-5, 6e-4);
  check_below("Plummer adaptive: |sum m a| / sum m|a|", momentum_residual(g, N), 1e-6);
  free(sample);
  tree_free(&t);
  free(g);
}

/* One step with part of the gparts inactive against the all-active step:
 * same MAC decisions (geometric), so the active results differ only by
 * float summation order; the inactive ones keep what they had. */
static void test_partial_activity(void) {
  enum { N = 6000 };
  struct gpart *g = malloc(N * sizeof *g), *ref = malloc(N * sizeof *ref);
  const double centre[3] = {0, 0, 0}, origin[3] = {-7.5, -7.5, -7.5};
  plummer(g, N, centre, 1.0, 1.0, 0.005);
  struct tree t;
  tree_build(&t, g, N, origin, 15.0, 3, 0, SPLIT_SIZE);
  struct sph_error e;
  if (gravity_tensors_alloc(&t.s, &e)) {
    check_failures++;
    return;
  }
  const struct gravity_props gp = open_props(GRAVITY_MAC_GEOMETRIC, 0.6, 0.0);
  force_loop(&gp, &t.s, 0);
  memcpy(ref, g, N * sizeof *g);
  const integertime_t now = 16;
  /* whole cells inactive (x > 0.3) and scattered ones (every third) */
  for (int i = 0; i < N; i++)
    g[i].ti_end = g[i].id % 3 && g[i].x[0] < 0.3 ? now : now + 16;
  force_loop(&gp, &t.s, now);
  double worst = 0.0, changed = 0.0;
  for (int i = 0; i < N; i++) {
    if (!gpart_is_active(&g[i], now)) {
      for (int k = 0; k < 3; k++) changed += fabs(g[i].a_grav[k] - ref[i].a_grav[k]);
      changed += fabs(g[i].potential - ref[i].potential);
      continue;
    }
    double d2 = 0.0, a2 = 0.0;
    for (int k = 0; k < 3; k++) {
      d2 += (g[i].a_grav[k] - ref[i].a_grav[k]) * (g[i].a_grav[k] - ref[i].a_grav[k]);
      a2 += ref[i].a_grav[k] * ref[i].a_grav[k];
    }
    worst = fmax(worst, sqrt(d2 / a2));
    worst = fmax(worst, fabs(g[i].potential - ref[i].potential) / fabs(ref[i].potential));
  }
  /* float sums of ~1e3 terms in another order: ~1e-6 */
  check_below("partly active: active vs all-active step (max rel)", worst, 2e-5);
  check_below("partly active: inactive gparts unchanged", changed, 0.0);
  tree_free(&t);
  free(g);
  free(ref);
}

/* Periodic unit box, 4^3 top cells, r_s = 0.05 (r_cut_max r_s = 0.225 <
 * the top cells' 0.25, so only neighbours interact): three clumps on a
 * uniform background, geometric theta 0.7. */
static void test_periodic(void) {
  enum { N = 6000, CLUMP = 1300 };
  struct gpart *g = malloc(N * sizeof *g);
  const double centres[3][3] = {{0.2, 0.3, 0.8}, {0.7, 0.75, 0.3}, {0.98, 0.1, 0.5}};
  for (int c = 0; c < 3; c++) plummer(g + c * CLUMP, CLUMP, centres[c], 0.03, 0.2, 0.002);
  for (int i = 3 * CLUMP; i < N; i++) {
    memset(&g[i], 0, sizeof g[i]);
    for (int k = 0; k < 3; k++) g[i].x[k] = check_uniform(0.0, 1.0);
    g[i].mass = (float)(0.4 / (N - 3 * CLUMP));
    g[i].epsilon = 0.002f;
  }
  for (int i = 0; i < N; i++) {
    g[i].id = i;
    for (int k = 0; k < 3; k++) g[i].x[k] -= floor(g[i].x[k]); /* wrap */
  }
  struct tree t;
  const double origin[3] = {0, 0, 0};
  tree_build(&t, g, N, origin, 1.0, 4, 1, SPLIT_SIZE);
  struct sph_error e;
  if (gravity_tensors_alloc(&t.s, &e)) {
    check_failures++;
    return;
  }
  struct gravity_props gp = open_props(GRAVITY_MAC_GEOMETRIC, 0.7, 0.0);
  gp.periodic = 1;
  gp.r_s = 0.05;
  gp.r_cut_max = 4.5;
  gp.r_cut_min = 0.1;
  force_loop(&gp, &t.s, 0);
  int *sample = malloc(N * sizeof *sample);
  all_indices(sample, N);
  /* Against the truncated sum over the pairs within r_cut_max r_s, what
   * the tree computes (the P2P leaves out every pair beyond, truncation.h):
   * this bounds the expansions' errors alone; what the cut-off itself
   * leaves out is the full run's force checks' business (against Ewald).
   * Measured: median 2.2e-7, 99th percentile 2.0e-6 (within r_cut the
   * truncated expansion converges slowly, so nearly every interaction is a
   * float P2P, ~1e-6); the bounds leave a factor 100 for M2L that a looser
   * criterion may accept, still below the 1e-3 class of the open tests. */
  report("periodic truncated, theta=0.7",
         measure(g, N, sample, N, 1.0, gp.r_s, gp.r_cut_max * gp.r_s, 1.0),
         2e-5, 2e-4);
  /* all active: mutual M2L and P2P, pairs cut for both sides alike */
  check_below("periodic: |sum m a| / sum m|a|", momentum_residual(g, N), 1e-6);
  free(sample);
  tree_free(&t);
  free(g);
}

/* A sparse leaf beside a deep tree (a wide cloud of 40 gparts next to a
 * dense clump of 6000): the leaf is far wider than the clump's cells, so
 * its particles meet the clump's cells one by one (walk_leaf) and their
 * errors stay those of single interactions.  Opening the clump's cells
 * against the leaf instead gave ~200 M2L per leaf, each with the leaf's
 * own extent in its error, all in the same direction: measured at
 * epsilon_fmm 1e-3, the sparse particles' 99th percentile (the second
 * largest of 40) was 1.0e-2 without the leaf walk, 5.7e-5 with it. */
static void test_sparse_leaf(void) {
  enum { CLUMP = 6000, SPARSE = 40, N = CLUMP + SPARSE };
  struct gpart *g = malloc(N * sizeof *g);
  const double clump_centre[3] = {-2.0, 0.0, 0.0}, origin[3] = {-4, -4, -4};
  plummer(g, CLUMP, clump_centre, 0.1, 1.0, 0.002);
  for (int i = CLUMP; i < N; i++) {
    memset(&g[i], 0, sizeof g[i]);
    g[i].x[0] = check_uniform(0.5, 3.5);
    g[i].x[1] = check_uniform(-3.5, 3.5);
    g[i].x[2] = check_uniform(-3.5, 3.5);
    g[i].mass = (float)(1e-3 / SPARSE);
    g[i].epsilon = 0.002f;
    g[i].id = i;
  }
  struct tree t;
  tree_build(&t, g, N, origin, 8.0, 2, 0, SPLIT_SIZE);
  struct sph_error e;
  if (gravity_tensors_alloc(&t.s, &e)) {
    check_failures++;
    return;
  }
  struct gravity_props gp = open_props(GRAVITY_MAC_GEOMETRIC, 0.5, 0.0);
  force_loop(&gp, &t.s, 0); /* a_grav_prev for the adaptive loop */
  gp = open_props(GRAVITY_MAC_ADAPTIVE, 0.5, 1e-3);
  force_loop(&gp, &t.s, 0);
  int sample[SPARSE], m = 0;
  for (int i = 0; i < N; i++)
    if (g[i].id >= CLUMP) sample[m++] = i;
  /* each accepted interaction errs by less than 1e-3 of the leaf's
   * smallest acceleration: with the errors of single interactions, the sum
   * stays within that budget; summed over many, it does not */
  const struct errors err = measure(g, N, sample, m, 1.0, 0.0, 0.0, 0.0);
  check_below("sparse leaf by a clump, adaptive 1e-3: 99th pct rel |da|",
              err.p99, 1e-3);
  check_below("sparse leaf by a clump: |sum m a| / sum m|a|",
              momentum_residual(g, N), 1e-6);
  tree_free(&t);
  free(g);
}

static void test_timestep(void) {
  const struct gravity_props gp = {.eta = 0.025};
  struct gpart g;
  memset(&g, 0, sizeof g);
  g.epsilon = 0.01f;
  const double none = gravity_timestep(&gp, &g);
  g.a_grav[0] = 3.f;
  g.a_grav[1] = 4.f;
  const double dt = gravity_timestep(&gp, &g);
  check_below("time step without acceleration is HUGE_VAL", none == HUGE_VAL ? 0.0 : 1.0, 0.0);
  check_below("time step sqrt(2 eta eps / |a|)", fabs(dt - sqrt(2.0 * 0.025 * 0.01 / 5.0)) / dt, 1e-6);
}

/* ---- the benchmark ---- */

/* CPU time of this process: the machines here are shared, and wall time
 * would count the other jobs. */
static double seconds(void) { return (double)clock() / CLOCKS_PER_SEC; }

static int benchmark(int n, double theta, int split_size) {
  struct gpart *g = malloc((size_t)n * sizeof *g);
  const double centre[3] = {0, 0, 0}, origin[3] = {-7.5, -7.5, -7.5};
  plummer(g, n, centre, 1.0, 1.0, 0.005);
  struct tree t;
  tree_build(&t, g, n, origin, 15.0, 3, 0, split_size);
  struct sph_error e;
  if (gravity_tensors_alloc(&t.s, &e)) return 1;
  const struct gravity_props gp = theta > 0.0
                                      ? open_props(GRAVITY_MAC_GEOMETRIC, theta, 0.0)
                                      : open_props(GRAVITY_MAC_ADAPTIVE, 0.7, -theta);
  force_loop(&gp, &t.s, 0); /* warm-up; gives a_grav_prev */
  const int loops = 3;
  const double t0 = seconds();
  for (int l = 0; l < loops; l++) force_loop(&gp, &t.s, 0);
  const double per_loop = (seconds() - t0) / loops;
  enum { M = 2000 };
  int sample[M];
  for (int s = 0; s < M; s++) sample[s] = rand() % n;
  const struct errors err = measure(g, n, sample, M, 1.0, 0.0, 0.0, 0.0);
  printf("N=%d split=%d %s=%g: %.3f s CPU per force loop (1 thread); rel |da| median %.2e, "
         "99th pct %.2e; rel |dphi| median %.2e\n",
         n, split_size, theta > 0.0 ? "theta" : "eps_fmm", fabs(theta), per_loop, err.median,
         err.p99, err.pot_median);
  tree_free(&t);
  free(g);
  return 0;
}

int main(int argc, char **argv) {
  srand(2024);
  if (argc >= 4 && strcmp(argv[1], "--time") == 0)
    return benchmark(atoi(argv[2]), atof(argv[3]),
                     argc > 4 ? atoi(argv[4]) : SPLIT_SIZE);
  test_timestep();
  test_plummer();
  test_partial_activity();
  test_periodic();
  test_sparse_leaf();
  printf("%d failure(s)\n", check_failures);
  return check_status();
}
