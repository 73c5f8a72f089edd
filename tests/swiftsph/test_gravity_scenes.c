/* test_gravity_scenes.c - the gravity scenes' particles against their
 * analytic properties (scenes/gravity_scenes.h).
 *
 * Each scene is built as `swiftsph --scene NAME -P ...` builds it: the
 * parameter table, the scene's defaults, the overrides, params_validate,
 * then the scene's build function; the engine is not involved.  The
 * particles (gas and gparts alike) become bodies with positions relative
 * to the box centre, and the checks compare sums over them with the
 * analytic values of the model:
 *
 * - mass, centre of mass, momentum, the box: exact up to float rounding;
 * - kinetic energy K = sum m v^2 / 2: a sum of independent terms, so its
 *   sampling noise sigma_K = sqrt(N) m std(v^2 / 2) is measured from the
 *   sample itself; bound 4 sigma;
 * - potential energy W by direct summation (unsoftened pairs, the
 *   continuum's W up to the factor 1 - 1/N of the missing self pairs).
 *   W is a U-statistic of 1/r_ij, whose noise is (Hoeffding 1948, Hajek's
 *   projection) sigma_W = |W| 2 std(psi) / (mean(psi) sqrt N), with psi(r)
 *   = -phi(r) / G M the model's potential at each particle; bound 4 sigma.
 *   A lattice or glass is quieter than that but has a bias of its own: a
 *   particle's own cell of volume d^3 = m / rho is missing from its sum,
 *   W_N - W ~ sum m^2 2.38 / (2 d) (2.38 = the mean of 1/r over a unit
 *   cube from its centre), which the bound adds for those scenes;
 * - the mass within radius r: binomial, sigma = sqrt(M (1 - M) / N) for
 *   random positions (a lattice or glass is sub-Poisson); bound 4 sigma
 *   plus one particle.
 * 4 sigma fails a correct scene once in ~16 000 checks; the seeds are
 * fixed, so a run is reproducible.  Bad Scene:* values must be refused
 * with a message naming the key. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "params/params.h"
#include "physics_support.h"
#include "scenes/gravity_scenes.h"
#include "scenes/scenes.h"

#define PI 3.14159265358979323846
#define SIGMAS 4.0
#define UNIT_CUBE_MEAN_INVERSE_R 2.380077 /* int of 1/|x| over [-1/2, 1/2]^3 */

struct body {
  double x[3], v[3], m;
};

struct model {
  struct body *b;
  size_t n;
  struct scene_particles sp;
  struct params *p;
};

/* Builds scene with the -P style overrides into *out and keeps its
 * validated parameters in *params (or NULL).  Returns the first failure
 * (validation or build) with e set. */
static int build_scene(const char *name, const char *const *overrides,
                       int count, struct scene_particles *out,
                       struct params **params, struct sph_error *e) {
  int table_count;
  const struct param_spec *table = app_parameter_table(&table_count);
  const struct scene *sc = scene_find(name, e);
  struct params *p = params_create(table, table_count);
  *params = p;
  memset(out, 0, sizeof *out);
  if (!sc || !p || scene_set_defaults(sc, p, e)) return -1;
  for (int i = 0; i < count; i++)
    if (params_override(p, overrides[i], e)) return -1;
  if (params_validate(p, e)) return -1;
  return sc->build(p, out, e);
}

/* The gas and then the gparts of sp as bodies, relative to the box
 * centre. */
static struct body *bodies_of(const struct scene_particles *sp, size_t *n) {
  *n = sp->count + sp->gcount;
  struct body *b = calloc(*n ? *n : 1, sizeof *b);
  if (!b) exit(2);
  for (size_t i = 0; i < sp->count; i++) {
    for (int d = 0; d < 3; d++) {
      b[i].x[d] = sp->parts[i].x[d] - 0.5 * sp->box[d];
      b[i].v[d] = sp->parts[i].v[d];
    }
    b[i].m = sp->parts[i].mass;
  }
  for (size_t i = 0; i < sp->gcount; i++) {
    struct body *q = &b[sp->count + i];
    for (int d = 0; d < 3; d++) {
      q->x[d] = sp->gparts[i].x[d] - 0.5 * sp->box[d];
      q->v[d] = sp->gparts[i].v_full[d];
    }
    q->m = sp->gparts[i].mass;
  }
  return b;
}

/* Builds the scene (which must succeed) into *m. */
static void model_build(struct model *m, const char *name,
                        const char *const *overrides, int count) {
  struct sph_error e = {{0}};
  printf("%s:\n", name);
  if (build_scene(name, overrides, count, &m->sp, &m->p, &e)) {
    fprintf(stderr, "FATAL: %s: %s\n", name, e.msg);
    exit(2);
  }
  m->b = bodies_of(&m->sp, &m->n);
  printf("  %zu gas particles, %zu gparts\n", m->sp.count, m->sp.gcount);
}

static void model_free(struct model *m) {
  free(m->b);
  free(m->sp.parts);
  free(m->sp.gparts);
  params_destroy(m->p);
}

/* Prints got against want and checks |got - want| <= bound. */
static void check_near(const char *what, double got, double want, double bound) {
  printf("  %-34s %.7g (want %.7g, |err| %.2e, bound %.2e)\n", what, got, want,
         fabs(got - want), bound);
  PHYS_CHECK(fabs(got - want) <= bound, "%s: %.9g, want %.9g +- %.3g", what,
             got, want, bound);
}

static double radius(const struct body *b) {
  return sqrt(b->x[0] * b->x[0] + b->x[1] * b->x[1] + b->x[2] * b->x[2]);
}

static double total_mass(const struct model *m) {
  double mass = 0;
  for (size_t i = 0; i < m->n; i++) mass += m->b[i].m;
  return mass;
}

/* The largest component of sum m x (positions, velocity 0) or sum m v
 * (velocity 1): the centre of mass (box-centred; total mass 1) or the
 * momentum. */
static double largest_moment(const struct model *m, int velocity) {
  double sum[3] = {0, 0, 0}, worst = 0;
  for (size_t i = 0; i < m->n; i++)
    for (int d = 0; d < 3; d++)
      sum[d] += m->b[i].m * (velocity ? m->b[i].v[d] : m->b[i].x[d]);
  for (int d = 0; d < 3; d++) worst = fmax(worst, fabs(sum[d]));
  return worst;
}

/* Kinetic energy and its sampling noise sqrt(N) std(m v^2 / 2). */
static double kinetic(const struct body *b, size_t n, double *sigma) {
  double sum = 0, sum2 = 0;
  for (size_t i = 0; i < n; i++) {
    const double *v = b[i].v;
    double k = 0.5 * b[i].m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    sum += k;
    sum2 += k * k;
  }
  double mean = sum / n;
  *sigma = sqrt(n * fmax(sum2 / n - mean * mean, 0));
  return sum;
}

/* The potential energy by direct summation (G = 1, no softening). */
static double potential(const struct body *b, size_t n) {
  double w = 0;
  for (size_t i = 0; i < n; i++) {
    double wi = 0;
    for (size_t j = i + 1; j < n; j++) {
      double dx = b[i].x[0] - b[j].x[0], dy = b[i].x[1] - b[j].x[1],
             dz = b[i].x[2] - b[j].x[2];
      wi += b[j].m / sqrt(dx * dx + dy * dy + dz * dz);
    }
    w -= b[i].m * wi;
  }
  return w;
}

/* Relative sampling noise of W: 2 std(psi) / (mean(psi) sqrt N). */
static double potential_noise(const struct body *b, size_t n,
                              double (*psi)(double r)) {
  double sum = 0, sum2 = 0;
  for (size_t i = 0; i < n; i++) {
    double s = psi(radius(&b[i]));
    sum += s;
    sum2 += s * s;
  }
  double mean = sum / n;
  return 2 * sqrt(fmax(sum2 / n - mean * mean, 0)) / (mean * sqrt((double)n));
}

/* The missing-own-cell bias of W for a lattice or glass of density rho. */
static double self_cell_bias(const struct body *b, size_t n,
                             double (*rho)(double r)) {
  double bias = 0;
  for (size_t i = 0; i < n; i++) {
    double d = cbrt(b[i].m / rho(radius(&b[i])));
    bias += 0.5 * b[i].m * b[i].m * UNIT_CUBE_MEAN_INVERSE_R / d;
  }
  return bias;
}

/* W against want (1 - 1/N) within 4 sigma plus the given bias allowance. */
static void check_potential(const struct model *m, double want,
                            double (*psi)(double r), double bias) {
  double w = potential(m->b, m->n), expected = want * (1 - 1.0 / m->n);
  double sigma = fabs(expected) * potential_noise(m->b, m->n, psi);
  check_near("potential energy W", w, expected, SIGMAS * sigma + bias);
}

static double mass_within(const struct model *m, double r) {
  double mass = 0;
  for (size_t i = 0; i < m->n; i++)
    if (radius(&m->b[i]) < r) mass += m->b[i].m;
  return mass;
}

/* M(r) against the model's at r = 0.1, 0.2, ... 0.9, binomial bounds. */
static void check_mass_profile(const struct model *m, double (*M)(double r)) {
  double worst = 0, worst_r = 0;
  for (int k = 1; k <= 9; k++) {
    double r = 0.1 * k, want = M(r);
    double bound = SIGMAS * sqrt(want * (1 - want) / m->n) + 1.0 / m->n;
    double ratio = fabs(mass_within(m, r) - want) / bound;
    if (ratio > worst) worst = ratio, worst_r = r;
  }
  printf("  %-34s worst |err|/bound %.3f at r = %.1f\n", "M(r) profile", worst,
         worst_r);
  PHYS_CHECK(worst <= 1, "M(r) off by %.3g bounds at r = %.1f", worst, worst_r);
}

static double max_radius(const struct model *m) {
  double r = 0;
  for (size_t i = 0; i < m->n; i++) r = fmax(r, radius(&m->b[i]));
  return r;
}

/* Plummer: psi = 1 / sqrt(r^2 + a^2) (G = M = 1). */
static double plummer_psi(double r) {
  return 1 / sqrt(r * r + PLUMMER_HENON_RADIUS * PLUMMER_HENON_RADIUS);
}

/* The untruncated Plummer model's half-mass radius over a. */
#define PLUMMER_HALF_MASS_RADII 1.3047660265
/* K and W of the model cut at mass fraction 0.999, over the untruncated
 * 1/4 and -1/2 (masses renormalised to 1; the integrals over the cut
 * model, docs/swiftsph/gravity_scenes.md). */
#define PLUMMER_CUT_K_FACTOR 1.000972
#define PLUMMER_CUT_W_FACTOR 1.001944

/* The default n = 40 (64 000 particles): the 4 sigma bounds are K +-1.3%
 * (a 1% error in v_esc fails it) and M(r_half) +-0.8%; W is checked on a
 * smaller sample (test_plummer_potential). */
static void test_plummer(void) {
  struct model m;
  model_build(&m, "plummer", NULL, 0);
  size_t n = m.n;
  PHYS_CHECK(m.sp.count == 0 && !m.sp.parts && n == 40 * 40 * 40,
             "plummer: %zu gas, %zu gparts", m.sp.count, m.sp.gcount);
  PHYS_CHECK(!m.sp.periodic, "plummer: periodic box");
  for (size_t i = 0; i < m.sp.gcount; i++)
    PHYS_CHECK(m.sp.gparts[i].type == GPART_DARK_MATTER &&
               m.sp.gparts[i].part == -1 && m.sp.gparts[i].id == (long long)i + 1,
               "plummer: gpart %zu type %d part %lld id %lld", i,
               m.sp.gparts[i].type, m.sp.gparts[i].part, m.sp.gparts[i].id);
  /* float masses: 1/N rounds by 6e-8 of itself */
  check_near("total mass", total_mass(&m), 1, 1e-6);
  /* positions are doubles, velocities floats (1e-7 of the dispersion) */
  check_near("centre of mass - box centre", largest_moment(&m, 0), 0, 1e-9);
  check_near("momentum", largest_moment(&m, 1), 0, 1e-6);
  double sigma_k, k = kinetic(m.b, n, &sigma_k);
  check_near("kinetic energy K", k, 0.25 * PLUMMER_CUT_K_FACTOR, SIGMAS * sigma_k);
  double r_half = PLUMMER_HALF_MASS_RADII * PLUMMER_HENON_RADIUS;
  check_near("mass within the half-mass radius", mass_within(&m, r_half),
             0.5 / PLUMMER_MASS_CUT, SIGMAS * sqrt(0.25 / n) + 1.0 / n);
  /* the cut radius (22.8) plus the centre-of-mass shift (~rms r / sqrt N) */
  double r_cut = PLUMMER_HENON_RADIUS / sqrt(pow(PLUMMER_MASS_CUT, -2.0 / 3) - 1);
  PHYS_CHECK(max_radius(&m) < r_cut + 0.1, "plummer: a particle at r = %g > %g",
             max_radius(&m), r_cut);
  model_free(&m);
}

/* W by direct summation at n = 24 (13 824 particles, ~0.3 s): bound
 * +-2.7% (4 sigma); random positions have no lattice bias. */
static void test_plummer_potential(void) {
  const char *const o[] = {"Scene:resolution:24"};
  struct model m;
  model_build(&m, "plummer", o, 1);
  check_potential(&m, -0.5 * PLUMMER_CUT_W_FACTOR, plummer_psi, 0);
  model_free(&m);
}

static double evrard_mass(double r) { return r * r; }
static double evrard_psi(double r) { return 2 - r; }
static double evrard_rho(double r) { return 1 / (2 * PI * r); }

/* n = 16: ~4 000 particles, a 20^3 glass cut to the sphere (~1 s). */
static void test_evrard(void) {
  const char *const o[] = {"Scene:resolution:16"};
  struct model m;
  model_build(&m, "evrard", o, 1);
  size_t n = m.n;
  /* k = round(1.24 n) per side of the cube: its rounding moves the count
   * by up to 3 x 0.5 / k = 7.5% from n^3 at n = 16 */
  PHYS_CHECK(m.sp.gcount == 0 && !m.sp.gparts && fabs(n / 4096.0 - 1) < 0.1,
             "evrard: %zu gas, %zu gparts", m.sp.count, m.sp.gcount);
  PHYS_CHECK(!m.sp.periodic, "evrard: periodic box");
  check_near("total mass", total_mass(&m), 1, 1e-6);
  int bad = 0;
  for (size_t i = 0; i < n; i++) {
    const struct part *q = &m.sp.parts[i];
    bad += q->u != 0.05f || q->v[0] != 0 || q->v[1] != 0 || q->v[2] != 0 ||
           !(q->h > 0) || radius(&m.b[i]) >= 1;
  }
  PHYS_CHECK(bad == 0, "evrard: %d particles with u != 0.05, v != 0, h <= 0 "
                       "or r >= 1", bad);
  check_mass_profile(&m, evrard_mass);
  check_potential(&m, -2.0 / 3, evrard_psi, self_cell_bias(m.b, n, evrard_rho));
  model_free(&m);
}

static double uniform_mass(double r) { return r * r * r; }
static double uniform_psi(double r) { return 0.5 * (3 - r * r); }
static double uniform_rho(double r) {
  (void)r;
  return 3 / (4 * PI);
}

static void test_cold_collapse(void) {
  const char *const o[] = {"Scene:resolution:16"};
  struct model m;
  model_build(&m, "cold-collapse", o, 1);
  size_t n = m.n;
  PHYS_CHECK(m.sp.count == 0 && fabs(n / 4096.0 - 1) < 0.1,
             "cold-collapse: %zu gas, %zu gparts", m.sp.count, m.sp.gcount);
  check_near("total mass", total_mass(&m), 1, 1e-6);
  double sigma_k;
  check_near("kinetic energy (at rest)", kinetic(m.b, n, &sigma_k), 0, 0);
  PHYS_CHECK(max_radius(&m) < 1, "cold-collapse: a particle at r = %g",
             max_radius(&m));
  check_mass_profile(&m, uniform_mass);
  check_potential(&m, -0.6, uniform_psi, self_cell_bias(m.b, n, uniform_rho));
  model_free(&m);
}

/* Offset of x from c in the unit periodic box (nearest image). */
static double nearest(double x, double c) {
  double d = x - c;
  return d - floor(d + 0.5);
}

/* The clumps' particles against their plan: the centre of mass (nearest
 * image) on the planned centre, the fraction inside each clump's own
 * untruncated half-mass radius and the clumps' kinetic energy against the
 * cut Plummer models' (K = 3 pi G M^2 / (64 a) x 1.01334 for the cut at
 * 10 a, mass fraction 0.98519). */
static void check_clumps(const struct model *m, const struct clustered_box_plan *plan) {
  size_t first = (size_t)plan->background_side * plan->background_side * plan->background_side;
  double worst_centre = 0, inside = 0, in_clumps = 0, k_want = 0, k = 0, var_k = 0;
  for (int c = 0; c < plan->clumps; c++) {
    const struct clump *cl = &plan->clump[c];
    double com[3] = {0, 0, 0}, sigma;
    const struct body *b = m->b + first;
    for (size_t i = 0; i < cl->count; i++) {
      double r2 = 0;
      for (int d = 0; d < 3; d++) {
        double off = nearest(b[i].x[d] + 0.5, cl->centre[d]);
        com[d] += off / cl->count;
        r2 += off * off;
      }
      inside += sqrt(r2) < PLUMMER_HALF_MASS_RADII * cl->radius;
    }
    for (int d = 0; d < 3; d++) worst_centre = fmax(worst_centre, fabs(com[d]));
    k += kinetic(b, cl->count, &sigma);
    var_k += sigma * sigma;
    k_want += 3 * PI * cl->mass * cl->mass / (64 * cl->radius) * 1.01334;
    in_clumps += cl->count;
    first += cl->count;
  }
  check_near("clump centre of mass - planned", worst_centre, 0, 1e-9);
  check_near("fraction inside clump r_half", inside / in_clumps, 0.5 / 0.98519,
             SIGMAS * sqrt(0.25 / in_clumps) + 1 / in_clumps);
  check_near("clumps' kinetic energy", k, k_want, SIGMAS * sqrt(var_k));
}

/* n = 24: 13 824 particles, a 19^3 background and 16 clumps of ~440. */
static void test_clustered_box(void) {
  const char *const o[] = {"Scene:resolution:24"};
  struct model m;
  model_build(&m, "clustered-box", o, 1);
  size_t n = m.n;
  PHYS_CHECK(m.sp.count == 0 && n == 24 * 24 * 24 && m.sp.periodic,
             "clustered-box: %zu gas, %zu gparts, periodic %d", m.sp.count,
             m.sp.gcount, m.sp.periodic);
  int outside = 0;
  for (size_t i = 0; i < m.sp.gcount; i++)
    for (int d = 0; d < 3; d++)
      outside += !(m.sp.gparts[i].x[d] >= 0 && m.sp.gparts[i].x[d] < 1) ||
                 m.sp.gparts[i].id != (long long)i + 1;
  PHYS_CHECK(outside == 0 && m.sp.box[0] == 1 && m.sp.box[1] == 1 && m.sp.box[2] == 1,
             "clustered-box: %d coordinates outside [0, 1) or ids out of order",
             outside);
  check_near("total mass", total_mass(&m), 1, 1e-6);
  /* clumps at rest, each to float rounding (1e-7 of its dispersion ~1) */
  check_near("momentum", largest_moment(&m, 1), 0, 1e-6);
  struct clustered_box_plan plan;
  struct sph_error e = {{0}};
  PHYS_CHECK(clustered_box_plan(m.p, &plan, &e) == 0, "plan: %s", e.msg);
  /* the background side round(24 x 0.5^(1/3)) = 19 rounds by < 0.5, so the
   * clumps' share moves by < 1.5 x 0.5^(2/3) / 24 = 0.039 from 0.5 */
  double side = plan.background_side;
  check_near("clump mass fraction", 1 - side * side * side / n, 0.5, 0.039);
  check_clumps(&m, &plan);
  clustered_box_plan_free(&plan);
  model_free(&m);
}

/* A build that must fail with a message naming key. */
static void check_refused(const char *scene, const char *override, const char *key) {
  struct scene_particles sp;
  struct params *p;
  struct sph_error e = {{0}};
  int rc = build_scene(scene, &override, 1, &sp, &p, &e);
  printf("  %s -P %s: %s\n", scene, override, rc ? e.msg : "accepted");
  PHYS_CHECK(rc != 0 && strstr(e.msg, key), "%s -P %s: want a refusal naming "
             "%s, got '%s'", scene, override, key, rc ? e.msg : "success");
  free(sp.parts);
  free(sp.gparts);
  params_destroy(p);
}

static void test_refusals(void) {
  printf("refusals:\n");
  check_refused("clustered-box", "Scene:clump_mass_fraction:1.5",
                "Scene:clump_mass_fraction");
  check_refused("clustered-box", "Scene:clumps:0", "Scene:clumps");
  /* 16^3 particles: 2000 clumps share 1899 particles */
  const char *const many[] = {"Scene:resolution:16", "Scene:clumps:2000"};
  struct scene_particles sp;
  struct params *p;
  struct sph_error e = {{0}};
  int rc = build_scene("clustered-box", many, 2, &sp, &p, &e);
  printf("  clustered-box 2000 clumps at n = 16: %s\n", rc ? e.msg : "accepted");
  PHYS_CHECK(rc != 0 && strstr(e.msg, "Scene:clumps"), "2000 clumps: '%s'", e.msg);
  free(sp.parts);
  free(sp.gparts);
  params_destroy(p);
  check_refused("clustered-box", "Scene:clump_radius:0.1", "Scene:clump_radius");
  check_refused("plummer", "PhysicalConstants:G:0", "PhysicalConstants:G");
  check_refused("evrard", "PhysicalConstants:G:0", "PhysicalConstants:G");
}

/* The registration: gravity on, hydro only for evrard, the box as the
 * defaults say (checked on the built scenes above). */
static void test_registration(void) {
  static const char *const names[] = {"plummer", "evrard", "clustered-box",
                                      "cold-collapse"};
  struct sph_error e = {{0}};
  for (int i = 0; i < 4; i++) {
    const struct scene *sc = scene_find(names[i], &e);
    PHYS_CHECK(sc && sc->gravity == 1 && sc->hydro == (i == 1),
               "%s: not registered as a gravity scene", names[i]);
    PHYS_CHECK(strstr(scene_names(), names[i]) != NULL, "%s not in scene_names",
               names[i]);
  }
  const struct scene *sod = scene_find("sod", &e);
  PHYS_CHECK(sod && sod->gravity == 0, "sod: gravity set");
}

int main(void) {
  test_registration();
  test_plummer();
  test_plummer_potential();
  test_evrard();
  test_cold_collapse();
  test_clustered_box();
  test_refusals();
  return phys_status();
}
