/* gravity_scenes.c - initial conditions of the self-gravity scenes.
 *
 * All four are built in units with G = PhysicalConstants:G (1 by their
 * defaults); docs/swiftsph/gravity_scenes.md gives the set-ups, defaults
 * and analysis.  Collisionless particles go into out->gparts (dark matter,
 * part = -1), gas into out->parts (the engine gives it its gparts).
 *
 * plummer: a Plummer (1911) sphere in Henon units (G = M = 1, E = -1/4,
 *   a = 3 pi / 16).  Each particle is drawn from the distribution function
 *   as Aarseth, Henon & Wielen (1974, A&A 37, 183) do: a mass fraction X
 *   uniform in (0, PLUMMER_MASS_CUT] gives r = a / sqrt(X^(-2/3) - 1); the
 *   speed is q v_esc(r), v_esc^2 = 2 G M / sqrt(r^2 + a^2), with q drawn by
 *   rejection from g(q) = q^2 (1 - q^2)^(7/2) under the envelope 0.1 (the
 *   maximum of g is 0.092, at q^2 = 2/9); both directions are isotropic.
 *   Why the cut at X = 0.999 (r = 38.7 a = 22.8): an untruncated sample
 *   of N particles reaches r ~ a sqrt(1.5 N) (310 a at N = 64 000), which
 *   would stretch the open box, and the tree's top cells, eightfold for
 *   64 barely bound particles; the cut changes the kinetic and potential
 *   energies by +0.10% and +0.19% (the truncated model's integrals), below
 *   the sampling noise of 64 000 particles (0.4%).  Then the centre of
 *   mass and the mean velocity are removed.
 * evrard: Evrard's (1988, MNRAS 235, 911) cold gas sphere, G = M = R = 1,
 *   rho = 1 / (2 pi r) so M(r) = r^2, u = 0.05 G M / R, at rest.  A uniform
 *   unit sphere of particles (M(s) = s^3) is stretched radially to
 *   r = s^(3/2), which maps M(s) onto M(r) = r^2; h = eta (m / rho(r))^(1/3)
 *   from the exact local density, with r no smaller than sqrt(m) (the
 *   radius that holds one particle's mass), so a particle at the centre
 *   gets a finite h for the ghost to start from.
 * clustered-box: a periodic unit box of equal-mass dark matter: a
 *   background of Scene:arrangement (lattice or glass) and Plummer clumps
 *   (clustered_box_plan, gravity_scenes.h), each sampled like the plummer
 *   scene but cut at CLUMP_CUT_RADII Plummer radii, in equilibrium on its
 *   own, with its centre of mass at its planned centre and at rest, then
 *   wrapped into the box.
 * cold-collapse: a uniform sphere M = R = 1 of dark matter at rest, the
 *   unit sphere of the evrard scene unstretched; it falls in within
 *   t_ff = pi/2 sqrt(R^3 / (2 G M)) and bounces (van Albada 1982, MNRAS
 *   201, 939; Aarseth, Lin & Papaloizou 1988, ApJ 324, 288).
 * The open-box scenes are centred in a cube just wide enough to hold them:
 * in an open box the space takes the particles' extent, so the box is only
 * where the first snapshot says they are. */
#include "scenes/gravity_scenes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "params/params.h"

#define PI 3.14159265358979323846

/* Evrard's specific internal energy in units of G M / R. */
#define EVRARD_U 0.05

/* The upper bound of g(q) that the speed rejection draws under. */
#define PLUMMER_G_ENVELOPE 0.1

/* Seeds the clump plan apart from Scene:arrangement's generator (which
 * starts at Scene:seed itself), so that glass particles do not start at
 * the clump centres. */
#define CLUMP_STREAM 0x636c756d70730000ULL

static int newton_G(const struct params *p, const char *scene, double *G,
                    struct sph_error *e) {
  *G = params_double(p, "PhysicalConstants:G");
  if (*G > 0) return 0;
  return sph_fail(e, "PhysicalConstants:G: 0 (from the unit system) does not "
                     "suit the %s scene, whose units give G (default 1)",
                  scene);
}

static size_t resolution_cubed(const struct params *p) {
  size_t n = (size_t)params_int(p, "Scene:resolution");
  return n * n * n;
}

/* A vector of the given length pointing in an isotropic random direction. */
static void random_direction(struct rng *r, double length, double out[3]) {
  double z = 2 * rng_uniform(r) - 1, phi = 2 * PI * rng_uniform(r);
  double s = sqrt(1 - z * z);
  out[0] = length * s * cos(phi);
  out[1] = length * s * sin(phi);
  out[2] = length * z;
}

/* The mass fraction of an untruncated Plummer sphere inside x radii. */
static double plummer_mass_within(double x) {
  return x * x * x / pow(1 + x * x, 1.5);
}

/* q = v / v_esc drawn from g(q) = q^2 (1 - q^2)^(7/2) by rejection. */
static double plummer_speed_fraction(struct rng *r) {
  for (;;) {
    double q = rng_uniform(r), y = PLUMMER_G_ENVELOPE * rng_uniform(r);
    if (y < q * q * pow(1 - q * q, 3.5)) return q;
  }
}

/* One particle of a Plummer sphere of unit radius and G M = 1 whose inner
 * mass fraction cut is kept: position x and velocity v. */
static void plummer_draw(struct rng *r, double cut, double x[3], double v[3]) {
  double X = cut * (1 - rng_uniform(r)); /* in (0, cut] */
  double radius = 1 / sqrt(pow(X, -2.0 / 3.0) - 1);
  double v_esc = sqrt(2.0) * pow(1 + radius * radius, -0.25);
  random_direction(r, radius, x);
  random_direction(r, plummer_speed_fraction(r) * v_esc, v);
}

/* Grows out->gparts by add zeroed gparts; returns the first, or NULL with
 * e set when out of memory. */
static struct gpart *gparts_grow(struct scene_particles *out, size_t add,
                                 struct sph_error *e) {
  struct gpart *g = realloc(out->gparts, (out->gcount + add) * sizeof *g);
  if (!g) {
    sph_fail(e, "out of memory for %zu gravity particles", out->gcount + add);
    return NULL;
  }
  out->gparts = g;
  memset(g + out->gcount, 0, add * sizeof *g);
  return g + out->gcount;
}

/* Makes g, the gpart after the last of out, a dark-matter particle. */
static void gpart_complete(struct scene_particles *out, struct gpart *g,
                           const double x[3], const double v[3], double m) {
  for (int d = 0; d < 3; d++) {
    g->x[d] = x[d];
    g->v_full[d] = (float)v[d];
  }
  g->mass = (float)m;
  g->id = (long long)out->gcount + 1;
  g->part = -1;
  g->type = GPART_DARK_MATTER;
  out->gcount++;
}

/* Appends a dark-matter gpart at rest at each of from's gas particles. */
static int gparts_from_parts(struct scene_particles *out,
                             const struct scene_particles *from,
                             struct sph_error *e) {
  struct gpart *g = gparts_grow(out, from->count, e);
  if (!g) return -1;
  const double rest[3] = {0, 0, 0};
  for (size_t i = 0; i < from->count; i++)
    gpart_complete(out, g + i, from->parts[i].x, rest, from->parts[i].mass);
  return 0;
}

/* Moves g[0 .. n)'s centre of mass to centre and removes their mean
 * velocity. */
static void recentre(struct gpart *g, size_t n, const double centre[3]) {
  double mass = 0, x[3] = {0, 0, 0}, v[3] = {0, 0, 0};
  for (size_t i = 0; i < n; i++) {
    mass += g[i].mass;
    for (int d = 0; d < 3; d++) {
      x[d] += g[i].mass * g[i].x[d];
      v[d] += g[i].mass * g[i].v_full[d];
    }
  }
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) {
      g[i].x[d] += centre[d] - x[d] / mass;
      g[i].v_full[d] -= (float)(v[d] / mass);
    }
}

/* Appends count gparts of mass m: a Plummer sphere of radius a and mass
 * count x m in equilibrium under Newton's constant G, its inner mass
 * fraction cut kept, its centre of mass at centre, at rest. */
static int plummer_append(struct scene_particles *out, struct rng *r,
                          size_t count, double m, double a, double G,
                          double cut, const double centre[3],
                          struct sph_error *e) {
  struct gpart *g = gparts_grow(out, count, e);
  if (!g) return -1;
  double v_unit = sqrt(G * (double)count * m / a);
  for (size_t i = 0; i < count; i++) {
    double x[3], v[3];
    plummer_draw(r, cut, x, v);
    for (int d = 0; d < 3; d++) {
      x[d] *= a;
      v[d] *= v_unit;
    }
    gpart_complete(out, g + i, x, v, m);
  }
  recentre(g, count, centre);
  return 0;
}

/* Shifts x by shift along every axis. */
static void shift_position(double x[3], double shift) {
  for (int d = 0; d < 3; d++) x[d] += shift;
}

/* Moves particles centred at the origin into the open box [0, L)^3 whose
 * centre is the origin's new place; L is 0.1% wider than their extent. */
static void open_box(struct scene_particles *out) {
  double reach = 0;
  for (size_t i = 0; i < out->count; i++)
    for (int d = 0; d < 3; d++) reach = fmax(reach, fabs(out->parts[i].x[d]));
  for (size_t i = 0; i < out->gcount; i++)
    for (int d = 0; d < 3; d++) reach = fmax(reach, fabs(out->gparts[i].x[d]));
  double half = 1.001 * reach;
  for (size_t i = 0; i < out->count; i++) shift_position(out->parts[i].x, half);
  for (size_t i = 0; i < out->gcount; i++) shift_position(out->gparts[i].x, half);
  for (int d = 0; d < 3; d++) out->box[d] = 2 * half;
  out->periodic = 0;
}

/* Fills the empty *out with about n^3 (n = Scene:resolution) gas particles
 * in the unit sphere at the origin: Scene:arrangement fills the cube
 * [-1, 1)^3 with k = round(n (6/pi)^(1/3)) particles per side, so that
 * pi/6 k^3 ~ n^3 fall inside, and the rest are dropped.  Each gets mass
 * 1 / count (the total is 1 exactly) and the ids 1 .. count. */
static int unit_sphere(const struct params *p, struct scene_particles *out,
                       struct sph_error *e) {
  int k = (int)lround((double)params_int(p, "Scene:resolution") * cbrt(6 / PI));
  const double lo[3] = {-1, -1, -1}, size[3] = {2, 2, 2};
  const int counts[3] = {k, k, k};
  struct arrangement a;
  if (scene_arrangement(p, (uint64_t)params_int(p, "Scene:seed"), &a, e) ||
      region_append(out, lo, size, counts, 1, &a, e))
    return -1;
  size_t kept = 0;
  for (size_t i = 0; i < out->count; i++) {
    const double *x = out->parts[i].x;
    if (x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < 1) out->parts[kept++] = out->parts[i];
  }
  out->count = kept;
  for (size_t i = 0; i < kept; i++) {
    out->parts[i].mass = (float)(1.0 / (double)kept);
    out->parts[i].id = (long long)i + 1;
  }
  return 0;
}

int build_plummer(const struct params *p, struct scene_particles *out,
                  struct sph_error *e) {
  double G;
  if (newton_G(p, "plummer", &G, e)) return -1;
  size_t count = resolution_cubed(p);
  struct rng r = {(uint64_t)params_int(p, "Scene:seed")};
  const double centre[3] = {0, 0, 0};
  if (plummer_append(out, &r, count, 1.0 / (double)count, PLUMMER_HENON_RADIUS,
                     G, PLUMMER_MASS_CUT, centre, e))
    return -1;
  open_box(out);
  return 0;
}

int build_evrard(const struct params *p, struct scene_particles *out,
                 struct sph_error *e) {
  double G;
  if (newton_G(p, "evrard", &G, e) || unit_sphere(p, out, e)) return -1;
  double m = 1.0 / (double)out->count, eta = scene_eta(p), r_min = sqrt(m);
  for (size_t i = 0; i < out->count; i++) {
    struct part *q = &out->parts[i];
    double s = sqrt(q->x[0] * q->x[0] + q->x[1] * q->x[1] + q->x[2] * q->x[2]);
    for (int d = 0; d < 3; d++) q->x[d] *= sqrt(s); /* r = s^(3/2) */
    double rho = 1 / (2 * PI * fmax(s * sqrt(s), r_min));
    q->h = (float)(eta * cbrt(m / rho));
    q->u = (float)(EVRARD_U * G);
  }
  open_box(out);
  return 0;
}

int build_cold_collapse(const struct params *p, struct scene_particles *out,
                        struct sph_error *e) {
  struct scene_particles sphere = {{0, 0, 0}, 0, 0, NULL, 0, NULL};
  int failed = unit_sphere(p, &sphere, e) || gparts_from_parts(out, &sphere, e);
  free(sphere.parts);
  if (failed) return -1;
  open_box(out);
  return 0;
}

/* Draws the clumps' centres and weights (kept in .mass for now). */
static double draw_clumps(struct clustered_box_plan *plan) {
  double total = 0;
  for (int c = 0; c < plan->clumps; c++) {
    struct clump *k = &plan->clump[c];
    for (int d = 0; d < 3; d++) k->centre[d] = rng_uniform(&plan->rng);
    k->mass = pow(CLUMP_MASS_RANGE, rng_uniform(&plan->rng));
    total += k->mass;
  }
  return total;
}

/* Shares the particles among the clumps in proportion to their weights:
 * clump c ends at round(particles x (weights up to c) / total), so the
 * counts add up to particles exactly.  Then their masses and radii. */
static void share_clumps(struct clustered_box_plan *plan, size_t particles,
                         double total, double radius) {
  double below = 0, mean_mass = plan->particle_mass * (double)particles / plan->clumps;
  size_t start = 0;
  for (int c = 0; c < plan->clumps; c++) {
    struct clump *k = &plan->clump[c];
    below += k->mass;
    size_t end = (size_t)llround((double)particles * below / total);
    k->count = end - start;
    start = end;
    k->mass = plan->particle_mass * (double)k->count;
    k->radius = radius * cbrt(k->mass / mean_mass);
  }
}

/* Refuses clumps too light to be clumps or too wide for the box. */
static int check_clumps(const struct params *p,
                        const struct clustered_box_plan *plan, size_t particles,
                        struct sph_error *e) {
  for (int c = 0; c < plan->clumps; c++) {
    const struct clump *k = &plan->clump[c];
    if (k->count < CLUMP_MIN_PARTICLES)
      return sph_fail(e, "Scene:clumps: %d: clump %d gets %zu of the %zu "
                         "clump particles (Scene:clump_mass_fraction %g of "
                         "%lld^3), fewer than %d", plan->clumps, c, k->count,
                      particles, params_double(p, "Scene:clump_mass_fraction"),
                      params_int(p, "Scene:resolution"), CLUMP_MIN_PARTICLES);
    if (CLUMP_CUT_RADII * k->radius >= 0.5)
      return sph_fail(e, "Scene:clump_radius: %g: clump %d's Plummer radius "
                         "%g cut at %g radii reaches half the unit box",
                      params_double(p, "Scene:clump_radius"), c, k->radius,
                      CLUMP_CUT_RADII);
  }
  return 0;
}

int clustered_box_plan(const struct params *p, struct clustered_box_plan *plan,
                       struct sph_error *e) {
  int n = (int)params_int(p, "Scene:resolution");
  double fraction = params_double(p, "Scene:clump_mass_fraction");
  memset(plan, 0, sizeof *plan);
  plan->clumps = (int)params_int(p, "Scene:clumps");
  plan->background_side = (int)fmax(1, lround(n * cbrt(1 - fraction)));
  plan->particle_mass = 1.0 / (double)resolution_cubed(p);
  plan->rng.state = (uint64_t)params_int(p, "Scene:seed") ^ CLUMP_STREAM;
  plan->clump = calloc((size_t)plan->clumps, sizeof *plan->clump);
  if (!plan->clump) return sph_fail(e, "out of memory for %d clumps", plan->clumps);
  size_t side = (size_t)plan->background_side;
  size_t particles = resolution_cubed(p) - side * side * side;
  share_clumps(plan, particles, draw_clumps(plan),
               params_double(p, "Scene:clump_radius"));
  if (check_clumps(p, plan, particles, e) == 0) return 0;
  clustered_box_plan_free(plan);
  return -1;
}

void clustered_box_plan_free(struct clustered_box_plan *plan) {
  free(plan->clump);
  plan->clump = NULL;
}

/* Appends the background: side^3 gparts of mass m filling the unit box as
 * Scene:arrangement says. */
static int background_append(const struct params *p, int side, double m,
                             struct scene_particles *out, struct sph_error *e) {
  const double lo[3] = {0, 0, 0}, size[3] = {1, 1, 1};
  const int counts[3] = {side, side, side};
  struct scene_particles grid = {{0, 0, 0}, 0, 0, NULL, 0, NULL};
  struct arrangement a;
  int failed = scene_arrangement(p, (uint64_t)params_int(p, "Scene:seed"), &a, e) ||
               region_append(&grid, lo, size, counts, m, &a, e) ||
               gparts_from_parts(out, &grid, e);
  free(grid.parts);
  return failed ? -1 : 0;
}

/* Wraps g[0 .. n) into the unit box [0, 1)^3. */
static void wrap_unit_box(struct gpart *g, size_t n) {
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) {
      double x = g[i].x[d] - floor(g[i].x[d]);
      g[i].x[d] = x < 1 ? x : 0; /* -1e-17 wraps to 1 in rounding */
    }
}

int build_clustered_box(const struct params *p, struct scene_particles *out,
                        struct sph_error *e) {
  double G;
  struct clustered_box_plan plan;
  if (newton_G(p, "clustered-box", &G, e) || clustered_box_plan(p, &plan, e))
    return -1;
  int failed = background_append(p, plan.background_side, plan.particle_mass, out, e);
  double cut = plummer_mass_within(CLUMP_CUT_RADII);
  for (int c = 0; c < plan.clumps && !failed; c++) {
    const struct clump *k = &plan.clump[c];
    size_t first = out->gcount;
    failed = plummer_append(out, &plan.rng, k->count, plan.particle_mass,
                            k->radius, G, cut, k->centre, e);
    if (!failed) wrap_unit_box(out->gparts + first, k->count);
  }
  clustered_box_plan_free(&plan);
  for (int d = 0; d < 3; d++) out->box[d] = 1;
  out->periodic = 1;
  return failed ? -1 : 0;
}
