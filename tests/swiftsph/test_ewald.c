/* test_ewald.c - checks the Ewald correction table of gravity/ewald.h.
 *
 * The reference is a slow Ewald sum written here independently of ewald.c:
 * every image and every Fourier mode of a cube of them is summed directly
 * (no symmetry, no phase recurrences) for psi and grad psi, the nearest
 * image's 1/r and its gradient are subtracted afterwards, and the split is
 * alpha = 2 (ewald.c uses 4).  psi does not depend on alpha, so the
 * reference at alpha = 2 and 3 must agree: that shows both sums converged.
 * Then:
 *   - the table's nodes equal the reference (rounding level: tabulation);
 *   - c_phi(0) is the Madelung constant of the simple cubic lattice in a
 *     neutralising background, and c_a ~ (4 pi / 3) x near the origin;
 *   - at random separations, in boxes of side 1 and 2.5, the interpolated
 *     table is within the measured trilinear error of the reference;
 *   - reflections of the separation flip exactly the matching components,
 *     permutations of the axes permute them;
 *   - a uniform periodic lattice (direct nearest-image sum + correction):
 *     no net force on any particle, and every potential equals the lattice
 *     Madelung value;
 *   - two equal masses half a box apart along an axis, or along the body
 *     diagonal (a body-centred cubic lattice), feel no force, and the
 *     latter's potential is the bcc Madelung value.
 * Each failure prints one line; any failure makes the exit status 1. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "gravity/ewald.h"
#include "check_support.h"

#define PI 3.14159265358979323846

/* Lattice sums of a point lattice with the mean density removed.  XI_SC:
 * psi at a site of the unit simple cubic lattice (its own images only),
 * c_phi(0) of the unit box (Nijboer & De Wette 1957, Physica 23, 309).
 * MADELUNG_BCC: the body-centred cubic lattice's psi_site in units of
 * 1 / r_ws, r_ws its Wigner-Seitz radius ((4 pi / 3) r_ws^3 = volume per
 * particle): twice the Madelung energy 0.895929255682 of Baiko, Potekhin &
 * Yakovlev 2001 (Phys. Rev. E 64, 057402). */
#define XI_SC (-2.837297479480620)
#define MADELUNG_BCC 1.791858511364

static void expect_close(const char *what, double got, double want, double tol) {
  if (!(fabs(got - want) <= tol)) {
    printf("FAIL %s: %.12g, expected %.12g within %.3g\n", what, got, want, tol);
    check_failures++;
  }
}

/* psi (mean removed) and grad psi of a unit mass at the origin of the unit
 * periodic box, at x, by the Ewald split alpha with images |n_d| <= images
 * and modes |h_d| <= modes. */
static void reference_psi(const double x[3], double alpha, int images, int modes,
                          double *psi, double grad[3]) {
  *psi = -PI / (alpha * alpha);
  grad[0] = grad[1] = grad[2] = 0.0;
  for (int i = -images; i <= images; i++)
    for (int j = -images; j <= images; j++)
      for (int k = -images; k <= images; k++) {
        const double y[3] = {x[0] + i, x[1] + j, x[2] + k};
        const double r = sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
        *psi += erfc(alpha * r) / r;
        const double dpsi_dr = -erfc(alpha * r) / (r * r) -
            2.0 * alpha / sqrt(PI) * exp(-alpha * alpha * r * r) / r;
        for (int d = 0; d < 3; d++) grad[d] += dpsi_dr * y[d] / r;
      }
  for (int i = -modes; i <= modes; i++)
    for (int j = -modes; j <= modes; j++)
      for (int k = -modes; k <= modes; k++) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double kv[3] = {2 * PI * i, 2 * PI * j, 2 * PI * k};
        const double k2 = kv[0] * kv[0] + kv[1] * kv[1] + kv[2] * kv[2];
        const double w = 4.0 * PI * exp(-k2 / (4.0 * alpha * alpha)) / k2;
        const double phase = kv[0] * x[0] + kv[1] * x[1] + kv[2] * x[2];
        *psi += w * cos(phase);
        for (int d = 0; d < 3; d++) grad[d] -= w * kv[d] * sin(phase);
      }
}

/* The reference correction c_phi, c_a (ewald.h) of the unit box at x != 0
 * with split alpha: alpha = 2 by default, images to 4 and modes to 5
 * (erfc(7) ~ 4e-23, exp(-pi^2 36 / 4) ~ 3e-39); alpha = 3 with 3 and 7. */
static void reference_correction(const double x[3], double alpha, double *c_phi,
                                 double c_a[3]) {
  const int images = alpha < 2.5 ? 4 : 3, modes = alpha < 2.5 ? 5 : 7;
  reference_psi(x, alpha, images, modes, c_phi, c_a);
  const double r = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  *c_phi -= 1.0 / r;
  for (int d = 0; d < 3; d++) c_a[d] += x[d] / (r * r * r);
}

static double vector_difference(const double a[3], const double b[3]) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

/* The two splits agree: the sums are converged (and alpha-independent). */
static void check_reference_converged(void) {
  double worst_phi = 0.0, worst_a = 0.0;
  for (int s = 0; s < 30; s++) {
    const double x[3] = {check_uniform(-0.5, 0.5), check_uniform(-0.5, 0.5), check_uniform(-0.5, 0.5)};
    double p2, a2[3], p3, a3[3];
    reference_correction(x, 2.0, &p2, a2);
    reference_correction(x, 3.0, &p3, a3);
    worst_phi = fmax(worst_phi, fabs(p2 - p3));
    worst_a = fmax(worst_a, vector_difference(a2, a3));
  }
  printf("reference alpha 2 vs 3: |d c_phi| %.2e, |d c_a| %.2e\n", worst_phi, worst_a);
  /* c_phi is O(3) and c_a O(4); 1e-12 is a few hundred roundings of the
   * ~2000-term sums. */
  check_below("reference c_phi, alpha 2 vs 3", worst_phi, 1e-12);
  check_below("reference c_a, alpha 2 vs 3", worst_a, 1e-12);
}

/* The nodes of the table are the reference's values (no interpolation
 * there): separations k / (2N) in a box of side 1. */
static void check_nodes(const struct ewald_table *t, int intervals) {
  double worst_phi = 0.0, worst_a = 0.0;
  for (int s = 0; s < 200; s++) {
    const double x[3] = {(rand() % (intervals + 1)) * 0.5 / intervals,
                         (rand() % (intervals + 1)) * 0.5 / intervals,
                         (1 + rand() % intervals) * 0.5 / intervals};
    double p, a[3], pt, at[3];
    reference_correction(x, 2.0, &p, a);
    ewald_correction(t, x, 1.0, at, &pt);
    worst_phi = fmax(worst_phi, fabs(p - pt));
    worst_a = fmax(worst_a, vector_difference(a, at));
  }
  printf("table nodes vs reference: |d c_phi| %.2e, |d c_a| %.2e\n", worst_phi, worst_a);
  check_below("table nodes c_phi", worst_phi, 1e-12);
  check_below("table nodes c_a", worst_a, 1e-12);
}

/* c_phi(0) is the simple cubic lattice sum; near the origin
 * c_phi = c_phi(0) + (2 pi / 3) r^2 + O(r^4) and c_a = (4 pi / 3) x + O(r^3)
 * (the Laplacian of psi - 1/r is 4 pi, split evenly by cubic symmetry). */
static void check_origin(const struct ewald_table *t) {
  const double zero[3] = {0.0, 0.0, 0.0};
  double a[3], p;
  ewald_correction(t, zero, 1.0, a, &p);
  /* a node: the sum's rounding, and the constant's 16 digits */
  expect_close("c_phi(0), table", p, XI_SC, 1e-13);
  check_below("|c_a(0)|, table", fabs(a[0]) + fabs(a[1]) + fabs(a[2]), 1e-15);
  const double x[3] = {1e-3, -0.5e-3, 0.75e-3};
  const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  reference_correction(x, 2.0, &p, a);
  /* The next terms: the cubic harmonic c_4 (x^4 + y^4 + z^4 - 3 r^4 / 5)
   * with c_4 ~ 8 (fitted to the r^3 scaling of the reference's residual:
   * 1.3e-8 here), so 8 r^4 < 3e-11 for c_phi and 40 r^3 = 1e-7 for c_a;
   * the reference's rounding (1/r^2 ~ 6e5 cancelled to 1e-3) is 1e-10. */
  expect_close("c_phi near 0, reference", p, XI_SC + 2.0 * PI / 3.0 * r2, 1e-10);
  for (int d = 0; d < 3; d++)
    expect_close("c_a near 0, reference", a[d], 4.0 * PI / 3.0 * x[d], 1e-7);
}

/* Interpolation error at random separations in a box of side L, in units
 * of 1 / L (c_phi) and 1 / L^2 (c_a). */
static void measure_interpolation(const struct ewald_table *t, double L,
                                  double *worst_phi, double *worst_a) {
  *worst_phi = *worst_a = 0.0;
  for (int s = 0; s < 3000; s++) {
    const double dx[3] = {check_uniform(-0.5, 0.5) * L, check_uniform(-0.5, 0.5) * L,
                          check_uniform(-0.5, 0.5) * L};
    const double x[3] = {dx[0] / L, dx[1] / L, dx[2] / L};
    double p, a[3], pt, at[3];
    reference_correction(x, 2.0, &p, a);
    ewald_correction(t, dx, L, at, &pt);
    for (int d = 0; d < 3; d++) at[d] *= L * L;
    *worst_phi = fmax(*worst_phi, fabs(p - pt * L));
    *worst_a = fmax(*worst_a, vector_difference(a, at));
  }
}

/* Trilinear interpolation on spacing h errs by at most (h^2 / 8) times the
 * sum of the second derivatives along the axes.  The table holds the
 * correction minus its near images and quadratic (ewald.c), whose
 * singularities are >= 1 away, so for 64 intervals (h = 1/128) the a-priori
 * scale is 6e-5 / 8 * O(10) ~ 1e-4.  Measured maxima over 3000 random
 * points: 3.2e-6 (c_phi) and 3.8e-5 (c_a), in units of 1 / L and 1 / L^2
 * (docs/swiftsph/force_checks.md); the bounds are twice that, to cover
 * other seeds. */
static void check_interpolation(const struct ewald_table *t) {
  const double boxes[2] = {1.0, 2.5};
  for (int b = 0; b < 2; b++) {
    double worst_phi, worst_a;
    measure_interpolation(t, boxes[b], &worst_phi, &worst_a);
    printf("interpolation, L = %g: max |d c_phi| L %.2e, max |d c_a| L^2 %.2e\n",
           boxes[b], worst_phi, worst_a);
    check_below("interpolated c_phi", worst_phi, 7e-6);
    check_below("interpolated c_a", worst_a, 8e-5);
  }
}

/* Reflections are exact (the table is folded by sign); permutations of the
 * axes only reorder the interpolation's sums. */
static void check_symmetry(const struct ewald_table *t) {
  double worst_reflect = 0.0, worst_permute = 0.0;
  for (int s = 0; s < 1000; s++) {
    const double x[3] = {check_uniform(-1.5, 1.5), check_uniform(-1.5, 1.5), check_uniform(-1.5, 1.5)};
    double a[3], p;
    ewald_correction(t, x, 3.0, a, &p);
    for (int m = 1; m < 8; m++) {
      const double sign[3] = {m & 4 ? -1.0 : 1.0, m & 2 ? -1.0 : 1.0, m & 1 ? -1.0 : 1.0};
      const double y[3] = {sign[0] * x[0], sign[1] * x[1], sign[2] * x[2]};
      double b[3], q;
      ewald_correction(t, y, 3.0, b, &q);
      worst_reflect = fmax(worst_reflect, fabs(q - p));
      for (int d = 0; d < 3; d++) worst_reflect = fmax(worst_reflect, fabs(b[d] - sign[d] * a[d]));
    }
    const double y[3] = {x[1], x[2], x[0]};
    double b[3], q;
    ewald_correction(t, y, 3.0, b, &q);
    worst_permute = fmax(worst_permute, fabs(q - p));
    for (int d = 0; d < 3; d++) worst_permute = fmax(worst_permute, fabs(b[d] - a[(d + 1) % 3]));
  }
  check_below("reflection symmetry (exact)", worst_reflect, 0.0);
  /* values O(1): a few roundings */
  check_below("axis permutation symmetry", worst_permute, 1e-14);
}

/* Adds the exact periodic force and potential (G = 1) at
 * p from a mass m at s in a box of side L: nearest image plus correction. */
static void periodic_pair(const struct ewald_table *t, const double p[3],
                          const double s[3], double m, double L, double a[3],
                          double *phi) {
  double dx[3];
  for (int d = 0; d < 3; d++) {
    dx[d] = p[d] - s[d];
    dx[d] -= L * nearbyint(dx[d] / L);
  }
  const double r = sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]);
  double a_corr[3], phi_corr;
  ewald_correction(t, dx, L, a_corr, &phi_corr);
  for (int d = 0; d < 3; d++) a[d] += m * (-dx[d] / (r * r * r) + a_corr[d]);
  *phi += -m * (1.0 / r + phi_corr);
}

/* n^3 particles of total mass 1 on a lattice of spacing a = L / n, offset
 * so that none sits on the origin: each has zero force, and the potential
 * -m psi_site with psi_site = XI_SC / a. */
static void check_lattice(const struct ewald_table *t, int n, double L,
                          double tolerance_a, double tolerance_phi) {
  const double m = 1.0 / (n * n * n), spacing = L / n;
  const double phi_want = -m * XI_SC / spacing;
  double worst_a = 0.0, worst_phi = 0.0;
  for (int i = 0; i < n * n * n; i++) {
    const double p[3] = {(i / (n * n) + 0.3) * spacing, ((i / n) % n + 0.3) * spacing,
                         (i % n + 0.3) * spacing};
    double a[3] = {0.0, 0.0, 0.0}, phi = 0.0;
    for (int j = 0; j < n * n * n; j++) {
      if (j == i) continue;
      const double s[3] = {(j / (n * n) + 0.3) * spacing, ((j / n) % n + 0.3) * spacing,
                           (j % n + 0.3) * spacing};
      periodic_pair(t, p, s, m, L, a, &phi);
    }
    double self_a[3], self_phi;
    const double zero[3] = {0.0, 0.0, 0.0};
    ewald_correction(t, zero, L, self_a, &self_phi);
    phi -= m * self_phi;
    worst_a = fmax(worst_a, sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
    worst_phi = fmax(worst_phi, fabs(phi - phi_want));
  }
  printf("lattice %d^3, L = %g: max |a| %.2e, max |phi - Madelung| %.2e (G M / L^2, G M / L)\n",
         n, L, worst_a * L * L, worst_phi * L);
  check_below("lattice net force", worst_a * L * L, tolerance_a);
  check_below("lattice potential", worst_phi * L, tolerance_phi);
}

/* Two unit masses: half a box apart along x (each sits on a mirror plane
 * of the other's images: no force), and half a box apart along the body
 * diagonal (a bcc lattice: no force, potential the bcc Madelung value). */
static void check_two_particles(const struct ewald_table *t) {
  const double L = 2.0, origin[3] = {0.1, 0.2, 0.3};
  const double axis[3] = {1.1, 0.2, 0.3}, diagonal[3] = {1.1, 1.2, 1.3};
  const double zero[3] = {0.0, 0.0, 0.0};
  double a[3] = {0.0, 0.0, 0.0}, phi = 0.0, self_a[3], self_phi;
  periodic_pair(t, axis, origin, 1.0, L, a, &phi);
  /* table nodes: rounding of O(1) values */
  check_below("two particles along x: force", fabs(a[0]) + fabs(a[1]) + fabs(a[2]), 1e-13);
  a[0] = a[1] = a[2] = phi = 0.0;
  periodic_pair(t, diagonal, origin, 1.0, L, a, &phi);
  ewald_correction(t, zero, L, self_a, &self_phi);
  phi -= self_phi;
  check_below("two particles on the diagonal: force", fabs(a[0]) + fabs(a[1]) + fabs(a[2]),
               1e-13);
  const double r_ws = cbrt(3.0 / (4.0 * PI * 2.0)) * L;
  /* a node, and the constant's 13 digits */
  expect_close("bcc potential", phi, MADELUNG_BCC / r_ws, 1e-11);
}

int main(void) {
  srand(20240611);
  struct sph_error e;
  struct ewald_table *t;
  const clock_t start = clock();
  if (ewald_table_create(EWALD_DEFAULT_INTERVALS, 2, &t, &e) != 0) {
    printf("FAIL ewald_table_create: %s\n", e.msg);
    return 1;
  }
  printf("table: %d intervals, %.1f MB, %.2f s of CPU to create\n", EWALD_DEFAULT_INTERVALS,
         ewald_table_bytes(t) / 1e6, (double)(clock() - start) / CLOCKS_PER_SEC);
  check_reference_converged();
  check_nodes(t, EWALD_DEFAULT_INTERVALS);
  check_origin(t);
  check_interpolation(t);
  check_symmetry(t);
  /* 8 divides 2N: every separation is a node, so zero force and the
   * Madelung potential to rounding (512 terms of O(1)/512). */
  check_lattice(t, 8, 1.0, 1e-12, 1e-12);
  /* 5 does not: the separations are interpolated.  The force still
   * cancels exactly in +-pairs (the lookup is odd); the potential errs by
   * at most the interpolation bound of c_phi (the masses sum to 1). */
  check_lattice(t, 5, 3.0, 1e-12, 7e-6);
  check_two_particles(t);
  struct ewald_table *bad;
  if (ewald_table_create(1, 1, &bad, &e) == 0 || bad != NULL) {
    printf("FAIL ewald_table_create accepted 1 interval\n");
    check_failures++;
  }
  ewald_table_free(t);
  if (check_failures) printf("%d check_failures\n", check_failures);
  return check_status();
}
