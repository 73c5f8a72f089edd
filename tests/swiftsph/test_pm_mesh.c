/* test_pm_mesh.c - checks the periodic box's particle-mesh solve
 * (gravity/pm_mesh.h) against solutions computed here independently.
 *
 *  - sinusoid: a lattice of one particle per cell whose masses carry a
 *    plane wave; the mesh's potential and acceleration at the particles
 *    against the analytic -4 pi G rho_k exp(-k^2 r_s^2) / k^2 (and its
 *    gradient), within the worst case over the cell of the PCS transfer
 *    at that k, and against the exact transfer of PCS assignment and
 *    interpolation (computed here from the B-spline) for that lattice to
 *    float rounding;
 *  - point mass: mesh + the short-range sum of truncation.h over the 27
 *    nearest images against the exact periodic force and potential of an
 *    Ewald sum (written here with its own splitting parameter), from 0.5
 *    to 12 mesh cells, at 32^3 and 64^3; no self-force; the mass's own
 *    potential is its interaction with its images;
 *  - uniform lattice: no long-range force, the potential's constants;
 *  - random particles: sum of m a is zero (momentum); 1 and 2 FFT threads
 *    agree; concurrent interpolation on two slices equals a serial one;
 *    interpolation adds and skips inactive gparts;
 *  - bad input refused with a message naming the parameter and value.
 * Each failure prints one line; any failure makes the exit status 1. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gravity/pm_mesh.h"
#include "gravity/truncation.h"
#include "check_support.h"

#define PI 3.14159265358979323846

/* The time of the test's step: gparts with ti_end NOW are active. */
#define NOW 64

/* SWIFT's default split: r_s = 1.25 mesh cells. */
#define A_SMOOTH 1.25

/* A deterministic generator of uniform numbers in [0, 1) (64-bit LCG,
 * Knuth's MMIX constants): the test repeats exactly. */
static unsigned long long lcg_state = 12345;
static double uniform(void) {
  lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(lcg_state >> 11) / 9007199254740992.0;
}

static struct gpart make_gpart(const double x[3], double mass, int active) {
  struct gpart g;
  memset(&g, 0, sizeof g);
  for (int a = 0; a < 3; a++) g.x[a] = x[a];
  g.mass = (float)mass;
  g.ti_end = active ? NOW : NOW + 1;
  g.part = -1;
  return g;
}

static struct pm_mesh *make_mesh(int side, double box, double G,
                                 int threads) {
  const double cube[3] = {box, box, box};
  struct pm_mesh *mesh;
  struct sph_error e;
  if (pm_mesh_create(&mesh, side, cube, A_SMOOTH * box / side, G, threads,
                     &e) != 0) {
    printf("FAIL pm_mesh_create: %s\n", e.msg);
    check_failures++;
    return NULL;
  }
  return mesh;
}

static int compute(struct pm_mesh *mesh, struct gpart *g, size_t count) {
  struct sph_error e;
  if (pm_mesh_compute(mesh, g, count, &e) == 0) return 0;
  printf("FAIL pm_mesh_compute: %s\n", e.msg);
  check_failures++;
  return -1;
}

/* ---- sinusoid -------------------------------------------------------- */

/* The cubic B-spline (PCS) assignment function at s mesh cells: 4 - 6 s^2
 * + 3 |s|^3 over 6 below one cell, (2 - |s|)^3 / 6 to two (Hockney &
 * Eastwood 1988, chapter 5: the top hat convolved with itself 4 times). */
static double pcs_kernel(double s) {
  s = fabs(s);
  if (s < 1.0) return (4.0 - 6.0 * s * s + 3.0 * s * s * s) / 6.0;
  if (s < 2.0) return (2.0 - s) * (2.0 - s) * (2.0 - s) / 6.0;
  return 0.0;
}

/* One particle per cell at (i + f) h: what PCS assignment, the sinc^-8
 * deconvolution and PCS interpolation do to a mode of k h = theta along
 * one axis.  Assignment turns the particles' mode into the mesh's times
 * T(f) = sum_q e^{i theta (q + f)} W(q + f) (q over the mesh points, W
 * pcs_kernel), interpolation at the particles multiplies by T(f)^*, and
 * the Green's function divides by sinc^8(theta / 2): a real factor. */
static double pcs_transfer(double f, double theta) {
  double re = 0.0, im = 0.0;
  for (int q = -3; q <= 3; q++) {
    const double w = pcs_kernel(q + f);
    re += w * cos(theta * (q + f));
    im += w * sin(theta * (q + f));
  }
  const double s = 0.5 * theta;
  const double sinc = s == 0.0 ? 1.0 : sin(s) / s;
  return (re * re + im * im) / pow(sinc, 8);
}

struct wave {
  int n[3];   /* mode numbers: k = 2 pi n / L */
  double k[3], k2;
  double amplitude; /* of the mass modulation */
};

/* The worst |factor - 1| of a product of per-axis transfers over where the
 * particle sits in its cell: the product's extremes are those of the
 * (positive) factors', each found on a grid of 1000 places in the cell
 * (the transfer is smooth in f: the grid misses its extremes by ~1e-6 of
 * their distance from 1). */
static double worst_transfer_error(const double theta[3]) {
  double lo = 1.0, hi = 1.0;
  for (int a = 0; a < 3; a++) {
    double amin = INFINITY, amax = -INFINITY;
    for (int i = 0; i < 1000; i++) {
      const double t = pcs_transfer(i / 1000.0, theta[a]);
      amin = fmin(amin, t);
      amax = fmax(amax, t);
    }
    lo *= amin;
    hi *= amax;
  }
  return fmax(fabs(hi - 1.0), fabs(lo - 1.0));
}

/* What pm_mesh adds to a gpart's potential for its own mass: it removes
 * the particle's long-range potential of itself, -G m erf(r / 2 r_s) / r
 * at r = 0 (pm_mesh.c). */
static double self_term(double G, double mass, double r_s) {
  return G * mass / (sqrt(PI) * r_s);
}

static void check_wave(const struct wave *w, int side, double box, double G,
                       const double f[3]) {
  const size_t count = (size_t)side * side * side;
  const double h = box / side, r_s = A_SMOOTH * h, m0 = 0.37;
  const double rho0 = m0 / (h * h * h);
  struct gpart *g = malloc(count * sizeof *g);
  struct pm_mesh *mesh = make_mesh(side, box, G, 1);
  if (!g || !mesh) {
    check_true(0, "sinusoid: allocation");
    free(g);
    pm_mesh_free(mesh);
    return;
  }
  size_t p = 0;
  for (int i = 0; i < side; i++)
    for (int j = 0; j < side; j++)
      for (int l = 0; l < side; l++) {
        const double x[3] = {(i + f[0]) * h, (j + f[1]) * h, (l + f[2]) * h};
        const double phase = w->k[0] * x[0] + w->k[1] * x[1] + w->k[2] * x[2];
        g[p++] = make_gpart(x, m0 * (1.0 + w->amplitude * cos(phase)), 1);
      }
  if (compute(mesh, g, count) == 0) pm_mesh_interpolate(mesh, g, (int)count, NOW);

  /* Analytic: phi = -4 pi G rho0 A cos(k.x) exp(-k^2 r_s^2) / k^2 + the
   * zero-mean constant 4 pi G r_s^2 rho0; a = -grad phi.  The mesh also
   * adds each particle's self_term. */
  const double phi_amp = 4.0 * PI * G * rho0 * w->amplitude *
                         truncation_mesh_filter(sqrt(w->k2), r_s) / w->k2;
  const double constant = 4.0 * PI * G * r_s * r_s * rho0;
  const double theta[3] = {w->k[0] * h, w->k[1] * h, w->k[2] * h};
  double transfer = 1.0;
  for (int a = 0; a < 3; a++) transfer *= pcs_transfer(f[a], theta[a]);

  double phi_err = 0.0, phi_exact_err = 0.0, acc_err = 0.0, acc_exact_err = 0.0;
  for (p = 0; p < count; p++) {
    const double *x = g[p].x;
    const double phase = w->k[0] * x[0] + w->k[1] * x[1] + w->k[2] * x[2];
    const double phi = -phi_amp * cos(phase);
    const double got = g[p].potential - constant -
                       self_term(G, g[p].mass, r_s);
    phi_err = fmax(phi_err, fabs(got - phi) / phi_amp);
    phi_exact_err = fmax(phi_exact_err, fabs(got - phi * transfer) / phi_amp);
    for (int a = 0; a < 3; a++) {
      const double acc = -phi_amp * w->k[a] * sin(phase);
      const double scale = phi_amp * sqrt(w->k2);
      acc_err = fmax(acc_err, fabs(g[p].a_grav[a] - acc) / scale);
      acc_exact_err = fmax(acc_exact_err,
                           fabs(g[p].a_grav[a] - acc * transfer) / scale);
    }
  }
  /* Against the analytic field the error is what PCS does at this k, at
   * worst over where particles sit in their cells (plus 1e-5 for float
   * storage); the gradient, taken in Fourier space, adds nothing. */
  const double bound = worst_transfer_error(theta) + 1e-5;
  /* Against the lattice's exact transfer only rounding is left: floats
   * (2^-24 relative to the field, its constant and the self term, which
   * are below 4 amplitudes here) and the double FFTs; 1e-5 of the
   * amplitude is 40 times that. */
  const double rounding_bound = 1e-5;
  char what[4][96];
  snprintf(what[0], 96, "sinusoid n=(%d,%d,%d): potential vs analytic",
           w->n[0], w->n[1], w->n[2]);
  snprintf(what[1], 96, "sinusoid n=(%d,%d,%d): potential vs PCS transfer",
           w->n[0], w->n[1], w->n[2]);
  snprintf(what[2], 96, "sinusoid n=(%d,%d,%d): acceleration vs analytic",
           w->n[0], w->n[1], w->n[2]);
  snprintf(what[3], 96, "sinusoid n=(%d,%d,%d): acceleration vs transfer",
           w->n[0], w->n[1], w->n[2]);
  check_below(what[0], phi_err, bound);
  check_below(what[1], phi_exact_err, rounding_bound);
  check_below(what[2], acc_err, bound);
  check_below(what[3], acc_exact_err, rounding_bound);
  free(g);
  pm_mesh_free(mesh);
}

static void test_sinusoid(void) {
  printf("sinusoidal density, 32^3 mesh and lattice:\n");
  const int side = 32;
  const double box = 3.0, G = 0.8, f[3] = {0.3, 0.55, 0.8};
  const int modes[3][3] = {{1, 0, 0}, {0, 2, 1}, {3, -1, 2}};
  for (int i = 0; i < 3; i++) {
    struct wave w = {.amplitude = 0.5};
    w.k2 = 0.0;
    for (int a = 0; a < 3; a++) {
      w.n[a] = modes[i][a];
      w.k[a] = 2.0 * PI * modes[i][a] / box;
      w.k2 += w.k[a] * w.k[a];
    }
    check_wave(&w, side, box, G, f);
  }
}

/* ---- point mass ------------------------------------------------------ */

/* The exact periodic field of a unit mass (G = 1) at displacement r, with
 * the uniform background that makes a periodic box's mean density exert
 * no force: the Ewald sum (Hernquist, Bouchet & Suto 1991, eq. 2.14-2.15)
 * with splitting parameter alpha = 2.5 / L, independent of the mesh's r_s.
 * Images |n_a| <= 3 leave erfc(5.3) ~ 1e-13 of the real sum, modes
 * |m_a| <= 6 exp(-pi^2 m^2 / (alpha L)^2) < 1e-24 of the Fourier sum.  The
 * potential has zero mean (the -pi / (alpha^2 V) term). */
static void ewald_field(const double r[3], double box, double acc[3],
                        double *pot) {
  const double alpha = 2.5 / box, volume = box * box * box;
  double phi = -PI / (alpha * alpha * volume);
  acc[0] = acc[1] = acc[2] = 0.0;
  for (int i = -3; i <= 3; i++)
    for (int j = -3; j <= 3; j++)
      for (int l = -3; l <= 3; l++) {
        const double d[3] = {r[0] + i * box, r[1] + j * box, r[2] + l * box};
        const double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        const double ar = alpha * dist;
        const double f = (erfc(ar) + 2.0 / sqrt(PI) * ar * exp(-ar * ar)) /
                         (dist * dist * dist);
        phi += erfc(ar) / dist;
        for (int a = 0; a < 3; a++) acc[a] -= f * d[a];
      }
  for (int i = -6; i <= 6; i++)
    for (int j = -6; j <= 6; j++)
      for (int l = -6; l <= 6; l++) {
        if (i == 0 && j == 0 && l == 0) continue;
        const double k[3] = {2 * PI * i / box, 2 * PI * j / box,
                             2 * PI * l / box};
        const double k2 = k[0] * k[0] + k[1] * k[1] + k[2] * k[2];
        const double kr = k[0] * r[0] + k[1] * r[1] + k[2] * r[2];
        const double c = 4.0 * PI / volume * exp(-k2 / (4 * alpha * alpha)) / k2;
        phi += c * cos(kr);
        for (int a = 0; a < 3; a++) acc[a] -= c * k[a] * sin(kr);
      }
  *pot = -phi;
}

/* What the tree adds (truncation.h) for a unit mass (G = 1): the
 * short-range force and potential summed over the 27 nearest images
 * (beyond them erfc(L / 2 r_s) is below 1e-30 at the test's sizes). */
static void short_range_field(const double r[3], double box, double r_s,
                              double acc[3], double *pot) {
  acc[0] = acc[1] = acc[2] = 0.0;
  *pot = 0.0;
  for (int i = -1; i <= 1; i++)
    for (int j = -1; j <= 1; j++)
      for (int l = -1; l <= 1; l++) {
        const double d[3] = {r[0] + i * box, r[1] + j * box, r[2] + l * box};
        const double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        double fpot, fforce;
        truncation_factors(dist, r_s, &fpot, &fforce);
        *pot -= fpot / dist;
        for (int a = 0; a < 3; a++)
          acc[a] -= fforce * d[a] / (dist * dist * dist);
      }
}

#define DIRECTIONS 24
#define DISTANCES 12

static void random_direction(double u[3]) {
  const double z = 2.0 * uniform() - 1.0, phi = 2.0 * PI * uniform();
  const double s = sqrt(1.0 - z * z);
  u[0] = s * cos(phi);
  u[1] = s * sin(phi);
  u[2] = z;
}

static const double distance_cells[DISTANCES] = {0.5, 0.75, 1, 1.5, 2,   2.5,
                                                 3,   4,    5, 6,   8,   12};

/* The bounds of the mesh's error against the Ewald sum at r mesh cells
 * from a point mass, as fractions of the mesh's own part of the field:
 * of the long range's force, and of its potential G m erf(r / 2 r_s) / r.
 * PCS leaves aliases of relative size ((k h) / (2 pi - k h))^4 per axis
 * for assignment and interpolation each, whose effect depends on where
 * source and probe sit in their cells.  Measured over 768 probes per
 * distance (32 sources x 24 directions, at 32^3 and again at 64^3; the
 * table in docs/swiftsph/gravity_mesh.md), the force's worst was 3.0e-3
 * within 2 cells, where k r_s ~ 1 carries the long range, falling as
 * about as (h / r)^3 beyond 4 cells, to 3.1e-5 at 12; the potential's
 * 4.9e-4, falling likewise to 4.8e-6.  The bounds, min(6e-3, 0.15 (h / r)^3) and
 * min(1e-3, 0.03 (h / r)^3), are 2.1 to 2.8 (force) and 2 to 3.6
 * (potential) times those worst cases, for the fewer sources drawn here.
 * TSC, measured the same way, exceeds them at every distance (2.5e-2 of
 * the long-range force at 0.5 cells, 3.5e-4 at 12), and the CIC + 4-point
 * difference that came before by 15 to 180 times. */
static double force_bound(double r_cells) {
  return fmin(6e-3, 0.15 / (r_cells * r_cells * r_cells));
}

static double potential_bound(double r_cells) {
  return fmin(1e-3, 0.03 / (r_cells * r_cells * r_cells));
}

/* The mass's own potential (below): measured up to 5.8e-4 of 1 / (sqrt(pi)
 * r_s) over the 32 sources at 32^3 and 64^3; twice that. */
#define SELF_POTENTIAL_BOUND 1.2e-3

/* The interaction of a unit mass (G = 1) with its own periodic images:
 * the limit of the Ewald potential plus 1 / r at r -> 0, taken at 1e-4 L,
 * where the next term, (2 pi / 3) r^2 / V, is 2e-8 / L. */
static double image_potential(double box) {
  const double r[3] = {1e-4 * box, 0.0, 0.0};
  double acc[3], pot;
  ewald_field(r, box, acc, &pot);
  return pot + 1.0 / r[0];
}

/* The largest long-range acceleration of a unit mass (G = 1): the
 * maximum over r of (1 - the short range's force factor) / r^2, found on
 * a grid of r_s / 100 (it is ~0.11 / r_s^2, near r = 2.3 r_s). */
static double max_long_range_acceleration(double r_s) {
  double best = 0.0;
  for (int i = 1; i <= 1000; i++) {
    const double r = 0.01 * i * r_s;
    double pot, force;
    truncation_factors(r, r_s, &pot, &force);
    best = fmax(best, (1.0 - force) / (r * r));
  }
  return best;
}

/* A unit mass at `sources` random places, each with massless probes at
 * DISTANCES distances in DIRECTIONS random directions; per distance the
 * worst mesh error (above) over all of them. */
static void test_point_mass(int side, int sources) {
  printf("point mass, %d^3 mesh, r_s = 1.25 cells, %d sources x %d "
         "directions:\n", side, sources, DIRECTIONS);
  const double box = 1.0, h = box / side, r_s = A_SMOOTH * h;
  const size_t count = 1 + DIRECTIONS * DISTANCES;
  struct gpart *g = malloc(count * sizeof *g);
  struct pm_mesh *mesh = make_mesh(side, box, 1.0, 1);
  if (!g || !mesh) {
    check_true(0, "point mass: allocation");
    free(g);
    pm_mesh_free(mesh);
    return;
  }
  double acc_err[DISTANCES] = {0}, pot_err[DISTANCES] = {0};
  double self_force = 0.0, self_pot_err = 0.0;
  const double images = image_potential(box);
  for (int src = 0; src < sources; src++) {
    const double centre[3] = {box * uniform(), box * uniform(),
                              box * uniform()};
    g[0] = make_gpart(centre, 1.0, 1);
    size_t p = 1;
    for (int d = 0; d < DIRECTIONS; d++) {
      double u[3];
      random_direction(u);
      for (int i = 0; i < DISTANCES; i++) {
        const double r = distance_cells[i] * h;
        const double x[3] = {centre[0] + r * u[0], centre[1] + r * u[1],
                             centre[2] + r * u[2]};
        g[p++] = make_gpart(x, 0.0, 1); /* probes: massless */
      }
    }
    if (compute(mesh, g, count) != 0) break;
    pm_mesh_interpolate(mesh, g, (int)count, NOW);
    for (p = 1; p < count; p++) {
      const int i = (int)((p - 1) % DISTANCES);
      const double r = distance_cells[i] * h;
      double d[3], exact[3], exact_pot, near[3], near_pot;
      for (int a = 0; a < 3; a++) d[a] = g[p].x[a] - centre[a];
      ewald_field(d, box, exact, &exact_pot);
      short_range_field(d, box, r_s, near, &near_pot);
      double diff2 = 0.0, norm2 = 0.0;
      for (int a = 0; a < 3; a++) {
        const double e = g[p].a_grav[a] + near[a] - exact[a];
        diff2 += e * e;
        norm2 += exact[a] * exact[a];
      }
      /* The force's error over the long range's share of it; the
       * potential's over the long range's own, G m erf(r / 2 r_s) / r
       * (the periodic potential crosses zero: it has zero mean). */
      double pot_factor, force_factor;
      truncation_factors(r, r_s, &pot_factor, &force_factor);
      acc_err[i] = fmax(acc_err[i],
                        sqrt(diff2 / norm2) / (1.0 - force_factor));
      pot_err[i] = fmax(pot_err[i],
                        fabs(g[p].potential + near_pot - exact_pot) * r /
                            erf(0.5 * r / r_s));
    }
    /* The mass's own mesh force, and its potential: the mesh's, plus the
     * self term, must be its interaction with its own images (the tree
     * adds nothing for i = j; its images are > L away, where erfc(L / 2
     * r_s) < 1e-30).  Relative to the mesh's self-potential
     * 1 / (sqrt(pi) r_s), which the self term cancels. */
    self_force = fmax(self_force, sqrt(g[0].a_grav[0] * g[0].a_grav[0] +
                                       g[0].a_grav[1] * g[0].a_grav[1] +
                                       g[0].a_grav[2] * g[0].a_grav[2]));
    self_pot_err = fmax(self_pot_err, fabs(g[0].potential - images) *
                                          sqrt(PI) * r_s);
  }
  for (int i = 0; i < DISTANCES; i++) {
    char what[96];
    snprintf(what, 96, "r = %5.2f cells: max |a - a_Ewald| / |a_long|",
             distance_cells[i]);
    check_below(what, acc_err[i], force_bound(distance_cells[i]));
    snprintf(what, 96, "r = %5.2f cells: max |phi - phi_Ewald| / phi_long",
             distance_cells[i]);
    check_below(what, pot_err[i], potential_bound(distance_cells[i]));
  }
  /* Antisymmetric pair forces leave no self-force in exact arithmetic;
   * the field's float storage rounds each of the 64 values interpolated
   * by at most 2^-24 of the largest mesh force, which is the long range's
   * maximum up to the aliases' per mille: the bound, 1.01 of that. */
  check_below("self-force |a|, over 2^-24 max |a_long|", self_force /
               (0x1p-24 * max_long_range_acceleration(r_s)), 1.01);
  /* The mesh's own potential at the mass, -1 / (sqrt(pi) r_s) plus the
   * images', errs like the potential at r -> 0 above.  Without the self
   * term the error is 1.03 (measured). */
  check_below("own potential vs images', over 1 / (sqrt(pi) r_s)",
               self_pot_err, SELF_POTENTIAL_BOUND);
  free(g);
  pm_mesh_free(mesh);
}

/* ---- uniform lattice and random particles ----------------------------- */

static void test_uniform_lattice(void) {
  printf("uniform lattice, one particle per cell of a 16^3 mesh:\n");
  const int side = 16;
  const double box = 2.0, h = box / side, G = 1.0, m = 0.25;
  const size_t count = (size_t)side * side * side;
  struct gpart *g = malloc(count * sizeof *g);
  struct pm_mesh *mesh = make_mesh(side, box, G, 1);
  if (!g || !mesh) {
    check_true(0, "uniform lattice: allocation");
    free(g);
    pm_mesh_free(mesh);
    return;
  }
  size_t p = 0;
  for (int i = 0; i < side; i++)
    for (int j = 0; j < side; j++)
      for (int l = 0; l < side; l++) {
        const double x[3] = {(i + 0.37) * h, (j + 0.81) * h, (l + 0.12) * h};
        g[p++] = make_gpart(x, m, 1);
      }
  if (compute(mesh, g, count) == 0) pm_mesh_interpolate(mesh, g, (int)count, NOW);
  const double total = m * count, r_s = A_SMOOTH * h;
  /* The zero-mean constant, plus each particle's self term. */
  const double constant = 4.0 * PI * G * r_s * r_s * total / (box * box * box) +
                          self_term(G, m, r_s);
  double acc_max = 0.0, pot_err = 0.0;
  for (p = 0; p < count; p++) {
    for (int a = 0; a < 3; a++) acc_max = fmax(acc_max, fabs(g[p].a_grav[a]));
    pot_err = fmax(pot_err, fabs(g[p].potential - constant) / constant);
  }
  /* The assigned density is uniform (the B-spline's weights sum to 1 at
   * every offset) but for the rounding of the positions (~1e-15
   * relative), whose force is ~1e-15 G M / L^2; 1e-10 leaves room for the
   * FFTs' rounding.  The potential is stored as a float: 1e-6. */
  check_below("max |a| L^2 / G M", acc_max * box * box / (G * total), 1e-10);
  check_below("max |phi - 4 pi G r_s^2 M / V - self| / that", pot_err, 1e-6);
  free(g);
  pm_mesh_free(mesh);
}

static struct gpart *random_gparts(size_t count, double box) {
  struct gpart *g = malloc(count * sizeof *g);
  if (!g) return NULL;
  for (size_t p = 0; p < count; p++) {
    const double x[3] = {box * uniform(), box * uniform(), box * uniform()};
    g[p] = make_gpart(x, 0.5 + uniform(), 1);
  }
  return g;
}

static void test_momentum(struct gpart *g, size_t count) {
  double sum[3] = {0, 0, 0}, scale = 0.0;
  for (size_t p = 0; p < count; p++)
    for (int a = 0; a < 3; a++) {
      sum[a] += g[p].mass * (double)g[p].a_grav[a];
      scale += g[p].mass * fabs((double)g[p].a_grav[a]);
    }
  /* Antisymmetric pair forces cancel exactly; what is left is the float
   * rounding of each a_grav (2^-24 = 6e-8 of it) and the FFTs' double
   * rounding: at most 6e-8 of sum m |a|. */
  const double net = sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
  check_below("|sum m a| / sum m |a|", net / scale, 1e-7);
}

struct slice {
  const struct pm_mesh *mesh;
  struct gpart *g;
  int count;
};

static void *interpolate_slice(void *arg) {
  const struct slice *s = arg;
  pm_mesh_interpolate(s->mesh, s->g, s->count, NOW);
  return NULL;
}

/* Two threads on the two halves must give exactly the serial result: the
 * mesh is only read. */
static void test_concurrent(const struct pm_mesh *mesh, struct gpart *serial,
                            struct gpart *g, int count) {
  const int half = count / 2;
  struct slice s[2] = {{mesh, g, half}, {mesh, g + half, count - half}};
  pthread_t thread[2];
  int started = 0;
  for (int t = 0; t < 2; t++)
    started += pthread_create(&thread[t], NULL, interpolate_slice, &s[t]) == 0;
  check_true(started == 2, "concurrent: two threads start");
  for (int t = 0; t < started; t++) pthread_join(thread[t], NULL);
  int same = started == 2;
  for (int p = 0; p < count; p++)
    same &= memcmp(serial[p].a_grav, g[p].a_grav, sizeof g[p].a_grav) == 0 &&
            serial[p].potential == g[p].potential;
  check_true(same, "concurrent interpolation equals serial");
}

static void reset_results(struct gpart *g, size_t count, float value) {
  for (size_t p = 0; p < count; p++) {
    g[p].a_grav[0] = g[p].a_grav[1] = g[p].a_grav[2] = value;
    g[p].potential = value;
  }
}

/* Interpolation adds to what is there, and leaves inactive gparts be. */
static void test_adds(const struct pm_mesh *mesh, const struct gpart *serial,
                      struct gpart *g, size_t count) {
  reset_results(g, count, 1.0f);
  for (size_t p = 0; p < count; p += 3) g[p].ti_end = NOW + 1;
  pm_mesh_interpolate(mesh, g, (int)count, NOW);
  int added = 1, skipped = 1;
  for (size_t p = 0; p < count; p++) {
    const int inactive = p % 3 == 0;
    for (int a = 0; a < 3; a++) {
      /* 1 + a in float, then minus 1: off by at most half an ulp of 1. */
      const float want = inactive ? 1.0f : 1.0f + serial[p].a_grav[a];
      skipped &= !inactive || g[p].a_grav[a] == 1.0f;
      added &= inactive || fabsf(g[p].a_grav[a] - want) <= 1.2e-7f;
    }
  }
  check_true(added, "interpolation adds to a_grav");
  check_true(skipped, "inactive gparts untouched");
  for (size_t p = 0; p < count; p += 3) g[p].ti_end = NOW;
}

static void test_random(void) {
  printf("random particles, 16^3 mesh:\n");
  const int side = 16, count = 3000;
  const double box = 1.0;
  struct gpart *g = random_gparts(count, box);
  struct gpart *other = malloc(count * sizeof *other);
  struct pm_mesh *one = make_mesh(side, box, 1.0, 1);
  struct pm_mesh *two = make_mesh(side, box, 1.0, 2);
  if (g && other && one && two && compute(one, g, count) == 0 &&
      compute(two, g, count) == 0) {
    memcpy(other, g, count * sizeof *g);
    pm_mesh_interpolate(one, g, count, NOW);
    pm_mesh_interpolate(two, other, count, NOW);
    test_momentum(g, count);
    /* Threaded FFTW may order its sums differently: the results then
     * differ by the doubles' rounding, which a float hides or shows as
     * one ulp (6e-8 of the largest field). */
    double amax = 0.0, diff = 0.0;
    for (int p = 0; p < count; p++)
      for (int a = 0; a < 3; a++) {
        amax = fmax(amax, fabs(g[p].a_grav[a]));
        diff = fmax(diff, fabs(g[p].a_grav[a] - other[p].a_grav[a]));
      }
    check_below("1 vs 2 FFT threads: max |da| / max |a|", diff / amax, 2e-7);
    reset_results(other, count, 0.0f);
    test_concurrent(one, g, other, count);
    test_adds(one, g, other, count);
  } else {
    check_true(0, "random particles: set-up");
  }
  free(g);
  free(other);
  pm_mesh_free(one);
  pm_mesh_free(two);
}

/* ---- bad input ------------------------------------------------------- */

static void expect_refused(int side, const double box[3], double r_s,
                           double G, int threads, const char *needle1,
                           const char *needle2) {
  /* Any non-NULL start: pm_mesh_create must set it to NULL on failure. */
  static double sentinel;
  struct pm_mesh *mesh = (struct pm_mesh *)(void *)&sentinel;
  struct sph_error e = {""};
  const int rc = pm_mesh_create(&mesh, side, box, r_s, G, threads, &e);
  char what[160];
  snprintf(what, sizeof what, "refused (side %d, box %g %g %g, r_s %g, G %g, "
           "threads %d): got \"%s\"", side, box[0], box[1], box[2], r_s, G,
           threads, e.msg);
  check_true(rc == -1 && mesh == NULL && strstr(e.msg, needle1) &&
                  strstr(e.msg, needle2),
              what);
  if (rc == 0) pm_mesh_free(mesh);
}

static void test_bad_input(void) {
  printf("bad input:\n");
  const double cube[3] = {1, 1, 1}, slab[3] = {1, 1, 1.1};
  expect_refused(32, slab, 0.04, 1, 1, "Header/BoxSize", "1.1");
  expect_refused(33, cube, 0.04, 1, 1, "Gravity:mesh_side_length", "33");
  expect_refused(4, cube, 0.04, 1, 1, "Gravity:mesh_side_length", "4");
  expect_refused(8192, cube, 0.04, 1, 1, "Gravity:mesh_side_length", "8192");
  expect_refused(32, cube, 0.0, 1, 1, "r_s", "0");
  expect_refused(32, cube, NAN, 1, 1, "r_s", "nan");
  expect_refused(32, cube, 0.04, -1, 1, "PhysicalConstants:G", "-1");
  expect_refused(32, cube, 0.04, 1, 0, "threads", "0");

  struct pm_mesh *mesh = make_mesh(16, 1.0, 1.0, 1);
  if (!mesh) return;
  const double good[3] = {0.5, 0.5, 0.5}, bad[3] = {0.5, NAN, 0.5};
  struct gpart g[2] = {make_gpart(good, 1, 1), make_gpart(bad, 1, 1)};
  g[1].id = 777;
  struct sph_error e = {""};
  check_true(pm_mesh_compute(mesh, g, 2, &e) == -1 && strstr(e.msg, "777"),
              "non-finite position refused, naming the gpart");
  printf("  memory of a 16^3 mesh: %zu bytes\n", pm_mesh_memory_bytes(mesh));
  /* Two padded double meshes (the FFT's and the modes times the Green's
   * function) and the float field: 4 values per point. */
  check_true(pm_mesh_memory_bytes(mesh) >=
                  2 * (16 * 16 * 18) * 8 + 16 * 16 * 16 * 4 * 4,
              "memory counts the FFT meshes and the field");
  pm_mesh_free(mesh);
}

int main(void) {
  test_sinusoid();
  test_point_mass(32, 4);
  test_point_mass(64, 2);
  test_uniform_lattice();
  test_random();
  test_bad_input();
  if (check_failures) printf("%d failure(s)\n", check_failures);
  return check_status();
}
