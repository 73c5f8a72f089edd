/* hard_scenes.c - initial conditions of the "hard cases" scenes.
 *
 * All are periodic boxes of gamma = SPH:adiabatic_index gas built from
 * lattices or glasses (placement.c); docs/swiftsph/scenes.md gives the references.
 *
 * noh: Noh (1987) implosion - box NOH_BOX^3, rho 1, P 1e-6, v = -r_hat
 *   towards the box centre; n^3 particles (n = Scene:resolution).
 * gresho: Gresho & Chan (1990) vortex as in Liska & Wendroff (2003): rho 1,
 *   v_phi = 5r (r < 0.2), 2 - 5r (0.2 <= r < 0.4), 0 beyond, P0 = 5; a slab
 *   1 x 1 x layers/n of n x n x layers particles (slab_layers).
 * kelvin-helmholtz: McNally, Lyra & Passy (2012) smooth shear layers: rho 1
 *   / 2, v_x +-0.5, ramps of width L = 0.025, v_y = 0.01 sin(4 pi x), P 2.5.
 *   Equal-mass particles: light gas of spacing 1/n in 0.25 < |y-0.5|,
 *   dense gas (spacing ~ 2^(-1/3)/n) in |y-0.5| < 0.25, then every y is
 *   moved so that the mass below it follows the smooth profile (the
 *   inverse of the cumulative mass, found by bisection).
 * square: Saitoh & Makino (2013) / Hopkins (2013) - rho 4 in |x-0.5|,
 *   |y-0.5| < 0.25, rho 1 around it, P 2.5, all moving at Scene:bulk_velocity
 *   in x; equal-mass particles: light gas of spacing 1/n with the square
 *   cut out and denser gas inside it.
 * high-mach-sod: Toro (2009) test 3 (table 4.1; the left half of Woodward
 *   & Colella's 1984 blast wave) in the sod scene's tube: rho 1 | 1,
 *   P 1000 | 0.01, interfaces at x = 1 and x = 0, 2n x n x n particles on
 *   each side.
 * Scene:arrangement places each region's particles on a lattice or in a
 * glass.  A lattice of a density other than the light one can rarely match
 * it in mass per particle exactly (the spacing ratio is 2^(1/3) or 4^(1/3)):
 * dense_counts picks counts that trade density error against anisotropy
 * (within 2% and 11% for resolutions 16 to 128), and the pressures use
 * the density actually built, so the equilibrium is exact. */
#include "scenes/hard_scenes.h"

#include <math.h>
#include <stdlib.h>

#include "params/params.h"
#include "scenes/placement.h"
#include "space/space.h"

#define PI 3.14159265358979323846

static int resolution(const struct params *p, int multiple, const char *scene,
                      struct sph_error *e) {
  int n = (int)params_int(p, "Scene:resolution");
  if (n % multiple)
    return sph_fail(e, "Scene:resolution: %d must be a multiple of %d for the "
                       "%s scene", n, multiple, scene);
  return n;
}

/* Particle layers of the coarsest lattice (spacing 1/n, h = eta / n) in
 * the thickness of a slab scene: the top grid needs SPACE_MIN_PERIODIC_CELLS
 * cells of SPACE_REBUILD_MARGIN x the kernel support across it (space.c),
 * and h may grow by SLAB_H_GROWTH beyond that before the grid check fails.
 * Wendland C2 needs 8.7 layers at eta 1.2348 and 9.8 at 1.4, so both get
 * SLAB_MIN_LAYERS (the count before it was computed), and 12.7 at 1.8
 * (13 layers); Wendland C4 at 1.6, 12.8 (13).  From the kernel and eta the
 * slab's particles are arranged with. */
#define SLAB_H_GROWTH 1.1
static int slab_layers(const struct arrangement *a) {
  double need = SPACE_MIN_PERIODIC_CELLS * SPACE_REBUILD_MARGIN *
                a->kernel.gamma * a->eta * SLAB_H_GROWTH;
  int layers = (int)ceil(need - 1e-9);
  return layers > SLAB_MIN_LAYERS ? layers : SLAB_MIN_LAYERS;
}

static void box(struct scene_particles *out, double x, double y, double z) {
  out->box[0] = x;
  out->box[1] = y;
  out->box[2] = z;
  out->periodic = 1;
}

/* u of particles [from, count) for pressure P at density rho. */
static void set_pressure(struct scene_particles *out, size_t from, double P,
                         double rho, double gamma) {
  for (size_t i = from; i < out->count; i++)
    out->parts[i].u = (float)(P / ((gamma - 1) * rho));
}

/* IDs 1 .. count (after particles were cut out). */
static void renumber(struct scene_particles *out) {
  for (size_t i = 0; i < out->count; i++) out->parts[i].id = (long long)i + 1;
}

/* Cost of counts c for a lattice filling size that should hold target
 * particles: the relative count error plus 0.1 x the anisotropy (largest
 * over smallest spacing, minus 1), so that 1% anisotropy is worth 0.1% in
 * density. */
static double count_cost(const int c[3], const double size[3], double target) {
  double lo = HUGE_VAL, hi = 0;
  for (int d = 0; d < 3; d++) {
    lo = fmin(lo, size[d] / c[d]);
    hi = fmax(hi, size[d] / c[d]);
  }
  return fabs((double)c[0] * c[1] * c[2] - target) / target + 0.1 * (hi / lo - 1);
}

/* Counts of a lattice of density rho and particle mass m filling size:
 * the isotropic spacing's counts +-2 per axis of least count_cost, with
 * equal x and y counts when same_xy (the square keeps its symmetry). */
static void dense_counts(const double size[3], double rho, double m,
                         int same_xy, int best[3]) {
  double s = cbrt(m / rho), target = rho * size[0] * size[1] * size[2] / m;
  double cost = HUGE_VAL;
  for (int i = -2; i <= 2; i++)
    for (int j = -2; j <= 2; j++)
      for (int k = -2; k <= 2; k++) {
        int c[3] = {(int)lround(size[0] / s) + i, (int)lround(size[1] / s) + j,
                    (int)lround(size[2] / s) + k};
        if (c[0] < 1 || c[1] < 1 || c[2] < 1 || (same_xy && c[0] != c[1])) continue;
        double this_cost = count_cost(c, size, target);
        if (this_cost < cost) {
          cost = this_cost;
          for (int d = 0; d < 3; d++) best[d] = c[d];
        }
      }
}

/* Appends the region of dense_counts; *rho_built is its density. */
static int dense_region(struct scene_particles *out, const double lo[3],
                        const double size[3], double rho, double m,
                        int same_xy, struct arrangement *a,
                        double *rho_built, struct sph_error *e) {
  int c[3];
  dense_counts(size, rho, m, same_xy, c);
  *rho_built = (double)c[0] * c[1] * c[2] * m / (size[0] * size[1] * size[2]);
  return region_append(out, lo, size, c, m, a, e);
}

int build_noh(const struct params *p, struct scene_particles *out,
              struct sph_error *e) {
  int n = resolution(p, 1, "noh", e);
  struct arrangement a;
  const double lo[3] = {0, 0, 0}, size[3] = {NOH_BOX, NOH_BOX, NOH_BOX};
  const int counts[3] = {n, n, n};
  box(out, NOH_BOX, NOH_BOX, NOH_BOX);
  if (scene_arrangement(p, 1, &a, e) ||
      region_append(out, lo, size, counts, pow(NOH_BOX / n, 3), &a, e))
    return -1;
  set_pressure(out, 0, 1e-6, 1, scene_gamma(p));
  for (size_t i = 0; i < out->count; i++) {
    struct part *q = &out->parts[i];
    double dx[3], r2 = 0;
    for (int d = 0; d < 3; d++) {
      dx[d] = q->x[d] - 0.5 * NOH_BOX;
      r2 += dx[d] * dx[d];
    }
    for (int d = 0; d < 3; d++) q->v[d] = r2 > 0 ? (float)(-dx[d] / sqrt(r2)) : 0;
  }
  return 0;
}

/* Liska & Wendroff (2003) eq. for the Gresho vortex, P0 = 5. */
static void gresho_state(double r, double *v_phi, double *P) {
  if (r < 0.2) {
    *v_phi = 5 * r;
    *P = 5 + 12.5 * r * r;
  } else if (r < 0.4) {
    *v_phi = 2 - 5 * r;
    *P = 9 + 12.5 * r * r - 20 * r + 4 * log(5 * r);
  } else {
    *v_phi = 0;
    *P = 3 + 4 * log(2.0);
  }
}

int build_gresho(const struct params *p, struct scene_particles *out,
                 struct sph_error *e) {
  int n = resolution(p, 1, "gresho", e);
  struct arrangement a;
  if (n < 0 || scene_arrangement(p, 1, &a, e)) return -1;
  int layers = slab_layers(&a);
  double thick = (double)layers / n, g = scene_gamma(p);
  const double lo[3] = {0, 0, 0}, size[3] = {1, 1, thick};
  const int counts[3] = {n, n, layers};
  box(out, 1, 1, thick);
  if (region_append(out, lo, size, counts, 1.0 / ((double)n * n * n), &a, e))
    return -1;
  for (size_t i = 0; i < out->count; i++) {
    struct part *q = &out->parts[i];
    double x = q->x[0] - 0.5, y = q->x[1] - 0.5, rad = hypot(x, y), v, P;
    gresho_state(rad, &v, &P);
    q->v[0] = rad > 0 ? (float)(-v * y / rad) : 0;
    q->v[1] = rad > 0 ? (float)(v * x / rad) : 0;
    q->u = (float)(P / (g - 1));
  }
  return 0;
}

/* Appends the light gas (density 1, spacing 1/n) in 0.75 <= y < 1.25,
 * i.e. the strips 0.75 <= y < 1 and 0 <= y < 0.25 once y is wrapped (one
 * region, so that a glass of it is as thick as both), and the dense strip
 * between them, all arranged as a says; *rho2 is the latter's density. */
static int shear_regions(struct scene_particles *out, int n, int layers,
                         struct arrangement *a, double *rho2,
                         struct sph_error *e) {
  double thick = (double)layers / n, m = 1.0 / ((double)n * n * n);
  const double light[3] = {1, 0.5, thick}, lo_light[3] = {0, 0.75, 0};
  const double lo_core[3] = {0, 0.25, 0};
  const int counts[3] = {n, n / 2, layers};
  if (region_append(out, lo_light, light, counts, m, a, e)) return -1;
  for (size_t i = 0; i < out->count; i++)
    if (out->parts[i].x[1] >= 1) out->parts[i].x[1] -= 1;
  return dense_region(out, lo_core, light, 2, m, 0, a, rho2, e);
}

#define KH_RAMP 0.025 /* McNally et al.'s L */

/* McNally et al.'s ramp of a quantity f1 (outside) / f2 (inside) at d, the
 * distance from y = 0 (or 1) folded into [0, 0.5]. */
static double kh_ramp(double d, double f1, double f2) {
  double fm = 0.5 * (f1 - f2);
  return d < 0.25 ? f1 - fm * exp((d - 0.25) / KH_RAMP)
                  : f2 + fm * exp((0.25 - d) / KH_RAMP);
}

/* Mass per unit area in 0 <= y < d of the smooth density profile. */
static double kh_mass_smooth(double d, double rho2) {
  double fm = 0.5 * (1 - rho2), at = 0.25 - fm * KH_RAMP * (1 - exp(-0.25 / KH_RAMP));
  if (d < 0.25) return d - fm * KH_RAMP * (exp((d - 0.25) / KH_RAMP) - exp(-0.25 / KH_RAMP));
  return at + rho2 * (d - 0.25) + fm * KH_RAMP * (1 - exp((0.25 - d) / KH_RAMP));
}

/* The folded distance d' whose smooth mass equals the sharp mass below d. */
static double kh_remap(double d, double rho2) {
  double mass = d < 0.25 ? d : 0.25 + rho2 * (d - 0.25), lo = 0, hi = 0.5;
  for (int it = 0; it < 60; it++) {
    double mid = 0.5 * (lo + hi);
    if (kh_mass_smooth(mid, rho2) < mass) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

int build_kelvin_helmholtz(const struct params *p, struct scene_particles *out,
                           struct sph_error *e) {
  int n = resolution(p, 4, "kelvin-helmholtz", e);
  struct arrangement a;
  if (n < 0 || scene_arrangement(p, 1, &a, e)) return -1;
  int layers = slab_layers(&a);
  double rho2, g = scene_gamma(p), eta = scene_eta(p);
  if (shear_regions(out, n, layers, &a, &rho2, e)) return -1;
  box(out, 1, 1, (double)layers / n);
  for (size_t i = 0; i < out->count; i++) {
    struct part *q = &out->parts[i];
    int upper = q->x[1] > 0.5;
    double d = kh_remap(upper ? 1 - q->x[1] : q->x[1], rho2);
    double rho = kh_ramp(d, 1, rho2);
    q->x[1] = upper ? 1 - d : d;
    q->v[0] = (float)kh_ramp(d, 0.5, -0.5);
    q->v[1] = (float)(0.01 * sin(4 * PI * q->x[0]));
    q->u = (float)(2.5 / ((g - 1) * rho));
    q->h = (float)(eta * cbrt(q->mass / rho));
  }
  return 0;
}

/* Drops the particles [from, count) inside lo <= x, y < hi. */
static void cut_square(struct scene_particles *out, size_t from, double lo,
                       double hi) {
  size_t kept = from;
  for (size_t i = from; i < out->count; i++) {
    const double *x = out->parts[i].x;
    int inside = x[0] >= lo && x[0] < hi && x[1] >= lo && x[1] < hi;
    if (!inside) out->parts[kept++] = out->parts[i];
  }
  out->count = kept;
}

int build_square(const struct params *p, struct scene_particles *out,
                 struct sph_error *e) {
  int n = resolution(p, 4, "square", e);
  struct arrangement a;
  if (n < 0 || scene_arrangement(p, 1, &a, e)) return -1;
  int layers = slab_layers(&a);
  double thick = (double)layers / n, m = 1.0 / ((double)n * n * n);
  double g = scene_gamma(p), rho_in, v = params_double(p, "Scene:bulk_velocity");
  const double lo[3] = {0, 0, 0}, size[3] = {1, 1, thick};
  const double lo_in[3] = {0.25, 0.25, 0}, size_in[3] = {0.5, 0.5, thick};
  const int counts[3] = {n, n, layers};
  box(out, 1, 1, thick);
  if (region_append(out, lo, size, counts, m, &a, e)) return -1;
  cut_square(out, 0, 0.25, 0.75);
  set_pressure(out, 0, 2.5, 1, g);
  size_t outside = out->count;
  if (dense_region(out, lo_in, size_in, 4, m, 1, &a, &rho_in, e)) return -1;
  set_pressure(out, outside, 2.5, rho_in, g);
  renumber(out);
  for (size_t i = 0; i < out->count; i++) out->parts[i].v[0] = (float)v;
  return 0;
}

int build_high_mach_sod(const struct params *p, struct scene_particles *out,
                        struct sph_error *e) {
  int n = resolution(p, 1, "high-mach-sod", e);
  struct arrangement a;
  double g = scene_gamma(p), m = 0.125 / ((double)n * n * n);
  const double lo_l[3] = {0, 0, 0}, lo_r[3] = {1, 0, 0}, size[3] = {1, 0.5, 0.5};
  const int counts[3] = {2 * n, n, n};
  box(out, 2, 0.5, 0.5);
  if (scene_arrangement(p, 1, &a, e) ||
      region_append(out, lo_l, size, counts, m, &a, e))
    return -1;
  set_pressure(out, 0, 1000, 1, g);
  size_t left = out->count;
  if (region_append(out, lo_r, size, counts, m, &a, e)) return -1;
  set_pressure(out, left, 0.01, 1, g);
  return 0;
}
