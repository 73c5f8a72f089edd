/* test_interactions.c - the "27 cells" test: the density and force tasks
 * of a real step against a brute-force sum over all pairs.
 *
 * How: particles fill a periodic unit box whose top grid is capped at
 * 3 x 3 x 3 cells, so each cell's 26 neighbours are all the other cells and
 * every pair of cells meets through a periodic shift.  The smoothing length
 * varies by a factor 2.25 with x (plus 5% noise) and the split size is
 * small, so the top cells where h is small hold octrees of depth 2 while
 * those where it is large are not split: pairs between cells of different
 * depths and sorted pair windows of every size are exercised.  The real
 * engine (space_rebuild, the task graph, engine_step) runs the first step
 * with every particle active.  Then, from the particles' state after that
 * step (positions, velocities, h, and the pressure, sound speed, grad-h
 * factor, viscosity and Balsara switch the ghost set), an O(N^2) loop over
 * all pairs at their nearest periodic image calls the same iact_density
 * and iact_force (hydro/hydro_iact.h), summing in double.
 *
 * Checked for every particle: wcount, rho, rho_u, div_v, a_hydro, u_dt
 * and v_sig_max.  Five set-ups: a cubic lattice and uniform random points
 * with the given h (the ghost told to accept it as it is), random points
 * with h solved by the ghost (which then recomputes densities itself, and
 * changes h between the density and the force loops), random points
 * whose viscosity reconstructs velocities with the gradients the density
 * loop summed, and random points with h solved and the pressure-energy
 * formulation (whose pressure is the sum rho_u, also checked).
 *
 * Tolerances.  Each term is the same float expression in both sums, but
 * (1) the loops add it to a running float sum in another order, and (2)
 * the loops may compute dx from float positions relative to a cell corner,
 * which differ from ours by up to one rounding of a number below 1, i.e.
 * delta = 2^-24 per component.  For (1), a float sum of n terms is within
 * (n - 1) u sum|t| of the exact one (Higham, eq. 4.4; u = 2^-24), typically
 * sqrt(n) u sum|t| ~ 1e-6 sum|t| for n <= ~200 neighbours: 1e-5 sum|t|
 * leaves a factor 10.  For (2), the brute force evaluates every term again
 * with each dx component moved by delta and adds up |change|: its
 * "sensitivity" s.  Near the edge of the support that is much more than
 * u |t|, since the kernel's float polynomial has an absolute error of
 * ~1e-7 w(0) there (docs/swiftsph/kernels.md) while w itself vanishes.  A
 * field passes when |engine - brute| <= 1e-5 sum|t| + 2 sum s (positive
 * sums rho, wcount: sum|t| is the value).  v_sig_max is a maximum: it must
 * lie between the largest v_sig of the pairs inside the support for every
 * such dx and the largest of those inside for any, within 1e-6.
 *
 * When the ghost solves h, the density sums are exact only to the ghost's
 * own tolerance: it accepts a last Newton step dh with |dh/h| <=
 * 10 h_tolerance and takes rho and wcount at h + dh as their first-order
 * Taylor expansion (hydro/ghost.c), off by the second-order remainder
 * (1/2) (h^2 S''/S) (dh/h)^2, far below 10 h_tolerance, the bound used
 * for them.  The velocity divergence has no h-derivative sum: it stays the
 * sum at h, off by (d ln S / d ln h) |dh/h| <= 10 h_tolerance times a
 * factor of a few for a kernel-weighted sum (measured: 4e-4 relative at
 * |dh/h| <= 1e-3): held to 50 h_tolerance.  The forces are computed after
 * the ghost, from its results, so they are still held to float rounding. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "hydro/hydro.h"
#include "hydro/hydro_iact.h"
#include "physics_support.h"

#define PI 3.14159265358979323846
#define SUM_TOLERANCE 1e-5
#define MAX_TOLERANCE 1e-6
#define POSITION_ROUNDING (FLT_EPSILON / 2) /* 2^-24 */

/* The summed fields; a_hydro's three components are 3 fields. */
enum { WCOUNT, RHO, RHO_U, DIV_V, AX, AY, AZ, U_DT, FIELDS };
static const char *const field_names[FIELDS] = {
    "wcount", "rho", "rho_u", "div_v (raw sum)", "a_hydro[0]", "a_hydro[1]",
    "a_hydro[2]", "u_dt"};

/* What one pair adds to particle i at one dx, as the loops compute it. */
struct terms {
  double f[FIELDS];
  float v_sig; /* v_sig of the pair; 0 outside the force's reach */
};

/* The brute-force sums of one particle. */
struct reference {
  double sum[FIELDS], abs[FIELDS], sens[FIELDS];
  float v_sig_lo, v_sig_hi; /* v_sig_max: certainly / possibly reached */
};

struct setup {
  const char *name;
  int lattice;  /* 1: cubic lattice of side n_side; 0: n random points */
  int n_side;
  size_t n;
  int solve_h;  /* 0: the ghost keeps the given h */
  int mixed;    /* expect unsplit top cells and octrees of depth >= 2 */
  int reconstruction; /* SPH:viscosity_reconstruction */
  enum hydro_formulation formulation;
};

/* The spread of h along x: 0.6 for |x| < 1/6 (periodically), 1.35 at
 * x = 1/2.  With 5% noise and h0 = 1.2348 / 20, the top cells around
 * x = 1/2 cannot split (1.1 gamma h_max > 1/6) and those around x = 0
 * split twice (1.1 gamma h_max <= 1/12 at depth 1, space.c's rule). */
static double h_profile(double x) {
  return 0.6 + 0.75 * pow(sin(PI * x), 8);
}

static struct part *make_particles(const struct setup *su, size_t *count) {
  size_t n = su->lattice ? (size_t)su->n_side * su->n_side * su->n_side : su->n;
  struct part *parts = calloc(n, sizeof *parts);
  if (!parts) return NULL;
  struct rng r = {42};
  const double spacing = cbrt(1.0 / (double)n), h0 = 1.2348 * spacing;
  for (size_t i = 0; i < n; i++) {
    struct part *p = &parts[i];
    const size_t side = su->lattice ? (size_t)su->n_side : 1;
    const size_t ijk[3] = {i / (side * side), (i / side) % side, i % side};
    for (int d = 0; d < 3; d++) {
      p->x[d] = su->lattice ? (ijk[d] + 0.5) * spacing : rng_uniform(&r);
      p->v[d] = (float)(0.3 * rng_normal(&r));
    }
    p->mass = (float)(1.0 / (double)n);
    p->u = (float)phys_uniform(&r, 0.5, 1.5);
    double spread = su->solve_h ? phys_uniform(&r, 0.9, 1.1)
                                : h_profile(p->x[0]) * phys_uniform(&r, 0.95, 1.05);
    p->h = (float)(h0 * spread);
    p->id = (long long)i + 1;
  }
  *count = n;
  return parts;
}

/* dx = x_i - x_j at the nearest periodic image, rounded to float. */
static void separation(const struct part *pi, const struct part *pj,
                       double box, float dx[3]) {
  for (int k = 0; k < 3; k++) {
    double d = pi->x[k] - pj->x[k];
    if (d > 0.5 * box) d -= box;
    if (d < -0.5 * box) d += box;
    dx[k] = (float)d;
  }
}

/* The pair's terms at dx, selected as the loops select them (density
 * within H_i, self term included; force within max(H_i, H_j), r > 0). */
static struct terms pair_terms(const struct hydro_props *hp,
                               const struct part *pi, const struct part *pj,
                               const float dx[3]) {
  struct terms t = {{0}, 0};
  const float r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
  const float gamma = hp->kernel.gamma, Hi = gamma * pi->h;
  const float R = fmaxf(Hi, gamma * pj->h);
  struct part d = *pi, f = *pi, neighbour = *pj;
  if (r2 < Hi * Hi) {
    hydro_init_density(&d);
    iact_density(&hp->kernel, r2, dx, &d, pj->mass, pj->u, pj->v);
    t.f[WCOUNT] = d.wcount;
    t.f[RHO] = d.rho;
    t.f[RHO_U] = d.rho_u;
    t.f[DIV_V] = d.grad_v[0][0] + d.grad_v[1][1] + d.grad_v[2][2];
  }
  if (r2 < R * R && r2 > 0.f) {
    hydro_init_force(&f);
    iact_force(hp, r2, dx, &f, &neighbour);
    for (int k = 0; k < 3; k++) t.f[AX + k] = f.a_hydro[k];
    t.f[U_DT] = f.u_dt;
    t.v_sig = f.v_sig_max;
  }
  return t;
}

/* Adds the pair at dx, and its sensitivity to each dx component moved by
 * the rounding of a position. */
static void add_pair(const struct hydro_props *hp, const struct part *pi,
                     const struct part *pj, const float dx[3],
                     struct reference *ref) {
  const struct terms t = pair_terms(hp, pi, pj, dx);
  float lo = t.v_sig, hi = t.v_sig;
  for (int k = 0; k < 3; k++) {
    float moved[3] = {dx[0], dx[1], dx[2]};
    moved[k] += (float)POSITION_ROUNDING;
    const struct terms tk = pair_terms(hp, pi, pj, moved);
    for (int f = 0; f < FIELDS; f++) ref->sens[f] += fabs(tk.f[f] - t.f[f]);
    lo = tk.v_sig > 0 ? fminf(lo, tk.v_sig) : 0;
    hi = fmaxf(hi, tk.v_sig);
  }
  for (int f = 0; f < FIELDS; f++) {
    ref->sum[f] += t.f[f];
    ref->abs[f] += fabs(t.f[f]);
  }
  if (t.v_sig > 0) ref->v_sig_lo = fmaxf(ref->v_sig_lo, lo);
  ref->v_sig_hi = fmaxf(ref->v_sig_hi, hi);
}

/* Every pair (i, j); j = i only for the density's self term, which the
 * loops compute at dx = 0 exactly (and hydro_end_density then reduces by
 * the kernel's density bias). */
static void brute_force(const struct hydro_props *hp, const struct space *s,
                        size_t i, struct reference *ref) {
  const struct part *pi = &s->parts[i];
  *ref = (struct reference){{0}, {0}, {0}, 2.f * pi->soundspeed,
                            2.f * pi->soundspeed};
  for (size_t j = 0; j < s->nr_parts; j++) {
    const struct part *pj = &s->parts[j];
    float dx[3];
    separation(pi, pj, s->dim[0], dx);
    /* beyond both supports along an axis, however dx is rounded */
    const float R = 1.01f * hp->kernel.gamma * fmaxf(pi->h, pj->h);
    if (fabsf(dx[0]) > R || fabsf(dx[1]) > R || fabsf(dx[2]) > R) continue;
    if (j == i) {
      struct terms t = pair_terms(hp, pi, pj, dx);
      /* hydro.c removes this part of the self-contribution */
      t.f[RHO] *= 1 - hp->density_bias;
      t.f[RHO_U] *= 1 - hp->density_bias;
      for (int f = 0; f < FIELDS; f++) ref->sum[f] += t.f[f];
      for (int f = 0; f < FIELDS; f++) ref->abs[f] += fabs(t.f[f]);
    } else {
      add_pair(hp, pi, pj, dx, ref);
    }
  }
}

struct trackers {
  struct phys_worst field[FIELDS], v_sig;
};

/* Allowed |engine - brute| for field f (see the header). */
static double allowed(const struct reference *ref, int f, double tolerance) {
  return tolerance * ref->abs[f] + 2 * ref->sens[f] + 1e-300;
}

static void compare(const struct part *p, const struct reference *ref,
                    double density_tolerance, double divergence_tolerance,
                    struct trackers *t) {
  const double got[FIELDS] = {p->wcount,
                              p->rho,
                              p->rho_u,
                              p->div_v * p->rho / p->f_gradh, /* undo the ghost's */
                              p->a_hydro[0],
                              p->a_hydro[1],
                              p->a_hydro[2],
                              p->u_dt};
  for (int f = 0; f < FIELDS; f++) {
    const double tol = f < DIV_V ? density_tolerance
                       : f == DIV_V ? divergence_tolerance
                                    : SUM_TOLERANCE;
    phys_worst_add(&t->field[f], got[f], ref->sum[f], allowed(ref, f, tol), p->id);
  }
  /* v_sig_max in [lo, hi] (relative MAX_TOLERANCE) */
  const double v = p->v_sig_max, lo = ref->v_sig_lo, hi = ref->v_sig_hi;
  const double nearest = v < lo ? lo : (v > hi ? hi : v);
  phys_worst_add(&t->v_sig, v, nearest, MAX_TOLERANCE * hi, p->id);
}

/* Top cells split and not split, and the depth of the octrees. */
static void check_octree(const struct space *s, const struct setup *su) {
  int split = 0;
  for (int i = 0; i < s->nr_top; i++) split += s->top[i].split;
  printf("  %d x %d x %d top cells, %d split, %d cells, depth %d\n", s->cdim[0],
         s->cdim[1], s->cdim[2], split, s->nr_cells, s->max_depth);
  PHYS_CHECK(s->cdim[0] == 3 && s->cdim[1] == 3 && s->cdim[2] == 3,
             "%s: top grid is not 3 x 3 x 3", su->name);
  PHYS_CHECK(split > 0, "%s: no top cell is split", su->name);
  if (su->mixed)
    PHYS_CHECK(split < s->nr_top && s->max_depth >= 2,
               "%s: expected unsplit top cells and depth >= 2", su->name);
}

/* Records, per particle, the h_max of its leaf cell (the bound the pair
 * loops' windows use during the step). */
struct leaf_bounds {
  const struct part *first;
  float *h_max;
};

static void record_leaf_h_max(struct cell *c, void *ctx) {
  struct leaf_bounds *b = ctx;
  if (c->split) return;
  for (int i = 0; i < c->hydro.count; i++) b->h_max[&c->hydro.parts[i] - b->first] = c->hydro.h_max;
}

/* Diagnostic: particles whose h the ghost raised above the h_max their
 * leaf had during the step. */
static int count_above(const struct space *s, const float *h_max) {
  int n = 0;
  for (size_t i = 0; i < s->nr_parts; i++) n += s->parts[i].h > h_max[i];
  return n;
}

/* Runs the first step; returns the number of particles whose h ended
 * above their leaf's h_max. */
static int run_step(struct engine *e) {
  struct leaf_bounds bounds = {e->space.parts,
                               malloc(e->space.nr_parts * sizeof(float))};
  if (!bounds.h_max) return -1;
  for (int i = 0; i < e->space.nr_top; i++)
    cell_visit(&e->space.top[i], record_leaf_h_max, &bounds);
  phys_engine_step(e);
  const int above = count_above(&e->space, bounds.h_max);
  free(bounds.h_max);
  return above;
}

static void run_setup(const struct setup *su) {
  printf("%s:\n", su->name);
  struct hydro_props hp;
  phys_hydro_defaults(&hp, "cubic_spline");
  /* a Newton step moves h by at most a factor 2: h_tolerance 10 makes the
   * ghost accept every h as given */
  if (!su->solve_h) hp.h_tolerance = 10.f;
  hp.viscosity_reconstruction = su->reconstruction;
  hp.formulation = su->formulation;
  size_t n;
  struct part *parts = make_particles(su, &n);
  PHYS_CHECK(parts != NULL, "out of memory");
  if (!parts) return;
  struct engine e;
  const struct phys_layout layout = {1.0, 8, 3, 1};
  phys_engine_start(&e, &hp, parts, n, &layout);
  check_octree(&e.space, su);
  const int above = run_step(&e);
  printf("  ghost: %d recomputed, %d unconverged, %d capped; %d with h above "
         "their cell's h_max\n", e.ghost.redone, e.ghost.unconverged,
         e.ghost.capped, above);
  if (su->solve_h) PHYS_CHECK(e.ghost.redone > 0, "the ghost redid nothing");

  struct trackers t;
  for (int f = 0; f < FIELDS; f++) t.field[f] = phys_worst_make(field_names[f]);
  t.v_sig = phys_worst_make("v_sig_max");
  const double density_tolerance = su->solve_h ? 10 * hp.h_tolerance : SUM_TOLERANCE;
  const double divergence_tolerance =
      su->solve_h ? 50 * hp.h_tolerance : SUM_TOLERANCE;
  for (size_t i = 0; i < n; i++) {
    struct reference ref;
    brute_force(&hp, &e.space, i, &ref);
    compare(&e.space.parts[i], &ref, density_tolerance, divergence_tolerance,
            &t);
  }
  printf("  (|err| / allowed; allowed = %g sum|t| + 2 sensitivity)\n",
         SUM_TOLERANCE);
  for (int f = 0; f < FIELDS; f++) phys_worst_check(&t.field[f], 1.0);
  phys_worst_check(&t.v_sig, 1.0);
  phys_engine_stop(&e);
}

int main(void) {
  static const struct setup setups[] = {
      {"lattice 20^3, given h", 1, 20, 0, 0, 1, 0, FORMULATION_DENSITY_ENERGY},
      {"random 8000, given h", 0, 0, 8000, 0, 1, 0, FORMULATION_DENSITY_ENERGY},
      {"random 8000, h solved by the ghost", 0, 0, 8000, 1, 0, 0,
       FORMULATION_DENSITY_ENERGY},
      {"random 8000, given h, viscosity reconstruction", 0, 0, 8000, 0, 1, 1,
       FORMULATION_DENSITY_ENERGY},
      {"random 8000, h solved by the ghost, pressure-energy", 0, 0, 8000, 1, 0,
       1, FORMULATION_PRESSURE_ENERGY},
  };
  for (size_t k = 0; k < sizeof setups / sizeof setups[0]; k++)
    run_setup(&setups[k]);
  return phys_status();
}
