/* test_glass.c - the glasses of Scene:arrangement glass (scenes/glass.c)
 * against what a glass is for, computed here independently by brute force
 * over all pairs (minimum image).
 *
 * For the default kernel (Wendland C2, eta 1.2348), the same at 1.4 (the
 * default until 2026-12-13) and SWIFT's (cubic spline, 1.2348), a 16^3
 * glass in a periodic unit cube:
 * 1. Flat density: the relative rms scatter of the SPH number density is
 *    below 1% (measured 0.35%, 0.26% and 0.57%; the random start has 20%,
 *    a lattice 0), and glass_fill's own figure agrees with the one summed
 *    here to 1e-9 (both sum the same float kernel values in double).
 * 2. No clumps: no two particles closer than 0.3 mean spacings (measured
 *    0.73 for Wendland C2, 0.39 for the cubic spline, whose flat centre
 *    pushes close pairs apart only weakly; a random set of 4096 has pairs
 *    within 0.05).
 * 3. No preferred direction, which is why the scenes offer it: the
 *    kernel-gradient consistency C_aa = -sum_j V (x_ij)_a dW/dx_a, exactly
 *    1 for a perfect sampling, is within 3% of 1 along each axis
 *    (measured 0.985, 0.992 and 0.997), and stays above 0.93 after the
 *    glass is stretched twofold along x as a rarefaction stretches it
 *    (measured 0.946, 0.976 and 0.947) - a cubic lattice stretched so
 *    gives 0.51 with Wendland C2 at 1.2348, 0.79 at 1.4 and 0.52 with the
 *    cubic spline at 1.2348 (swiftsph/analysis/lattice_gradient.py).
 * 4. The density bias table (kernel/density_bias.c): with h solved per
 *    particle as the ghost solves it (n h^3 = eta^3), the mean of rho - 1
 *    on a glass of another seed than the table's, less the table's eps m
 *    W(0, h), is within 3e-4 of 0 for Wendland C2 at 1.2348 and 1.4, C4
 *    at 1.6 and the cubic spline at 1.2348, where the uncorrected excess is
 *    1.6e-2, 7.6e-3, 1.6e-3 and -0.3e-3; three seeds scatter by 4e-5.
 *    `test_glass --table` prints the whole table from seed 1.
 * Then region_append in glass mode: a 48 x 16 x 16 region (three tiles of
 * one glass along x) holds the requested particles inside the region, with
 * no two closer than 0.5 spacings across the tiles' seams (measured 0.66); and a region
 * thinner than twice the kernel's support is refused with a message. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "physics_support.h"
#include "scenes/glass.h"

#define SIDE 16

static double wrap(double d, double L) {
  return d - L * rint(d / L);
}

/* Number-density scatter, closest pair (in spacings) and the diagonal of C
 * for positions x of count particles in the periodic box L, stretched by
 * `stretch` along x. */
static void measure(const double *x, size_t count, const double L[3],
                    const struct kernel *k, double eta, double *rms,
                    double *closest, double C[3]) {
  const double V = L[0] * L[1] * L[2] / count, s = cbrt(V), H = k->gamma * eta * s;
  double *n = calloc(count, sizeof *n), *c = calloc(3 * count, sizeof *c);
  float w0, dw;
  kernel_eval(k, 0.0f, &w0, &dw);
  *closest = HUGE_VAL;
  for (size_t i = 0; i < count; i++) {
    n[i] += w0;
    for (size_t j = i + 1; j < count; j++) {
      double d[3], r2 = 0;
      for (int a = 0; a < 3; a++) {
        d[a] = wrap(x[3 * i + a] - x[3 * j + a], L[a]);
        r2 += d[a] * d[a];
      }
      *closest = fmin(*closest, sqrt(r2) / s);
      if (r2 >= H * H) continue;
      float w;
      kernel_eval(k, (float)(sqrt(r2) / H), &w, &dw);
      n[i] += w;
      n[j] += w;
      /* dW/dx_a = (dw/du) / H^4 x_a / r */
      double g = dw / pow(H, 4) / sqrt(r2);
      for (int a = 0; a < 3; a++) {
        c[3 * i + a] -= V * g * d[a] * d[a];
        c[3 * j + a] -= V * g * d[a] * d[a];
      }
    }
  }
  double sum = 0, sum2 = 0;
  C[0] = C[1] = C[2] = 0;
  for (size_t i = 0; i < count; i++) {
    sum += n[i];
    sum2 += n[i] * n[i];
    for (int a = 0; a < 3; a++) C[a] += c[3 * i + a] / count;
  }
  double mean = sum / count;
  *rms = sqrt(sum2 / count - mean * mean) / mean;
  free(n);
  free(c);
}

static void check_glass(const char *kernel_name, double eta) {
  struct kernel k;
  struct sph_error e;
  PHYS_CHECK(kernel_from_name(kernel_name, &k, &e) == 0, "%s", e.msg);
  const size_t count = SIDE * SIDE * SIDE;
  double *x = malloc(3 * count * sizeof *x), rms_fill, rms, closest, C[3];
  const double unit[3] = {1, 1, 1};
  struct rng r = {3};
  if (!PHYS_CHECK(glass_fill(x, count, unit, &k, eta, &r, &rms_fill, &e) == 0,
                  "%s: %s", kernel_name, e.msg))
    return;
  measure(x, count, unit, &k, eta, &rms, &closest, C);
  printf("%s, eta %.4f: density rms %.4f (glass_fill %.4f), closest %.3f "
         "spacings, C %.4f %.4f %.4f\n", kernel_name, eta, rms, rms_fill,
         closest, C[0], C[1], C[2]);
  PHYS_CHECK(rms < 0.01, "%s: density scatter %g >= 0.01", kernel_name, rms);
  PHYS_CHECK(fabs(rms - rms_fill) < 1e-9, "%s: glass_fill says %g, the sum %g",
             kernel_name, rms_fill, rms);
  PHYS_CHECK(closest > 0.3, "%s: two particles %g spacings apart", kernel_name,
             closest);
  for (int a = 0; a < 3; a++)
    PHYS_CHECK(fabs(C[a] - 1) < 0.03, "%s: C along axis %d is %g", kernel_name,
               a, C[a]);
  const double stretched[3] = {2, 1, 1};
  for (size_t i = 0; i < count; i++) x[3 * i] *= 2;
  measure(x, count, stretched, &k, eta, &rms, &closest, C);
  printf("  stretched twofold along x: C %.4f %.4f %.4f\n", C[0], C[1], C[2]);
  PHYS_CHECK(C[0] > 0.93, "%s: stretched, C_xx is %g <= 0.93", kernel_name, C[0]);
  free(x);
}

/* The mean over a 16^3 glass of (rho_i - 1) and of m W(0, h_i), with h_i
 * solved from n h^3 = eta^3 by fixed-point iteration (brute force, unit
 * density). */
static void glass_bias(const struct kernel *k, double eta, uint64_t seed,
                       double *excess, double *self) {
  const size_t count = SIDE * SIDE * SIDE;
  const double unit[3] = {1, 1, 1}, V = 1.0 / count;
  double *x = malloc(3 * count * sizeof *x);
  struct rng r = {seed};
  struct sph_error e;
  float w0, dw;
  kernel_eval(k, 0.0f, &w0, &dw);
  *excess = *self = 0;
  if (!PHYS_CHECK(glass_fill(x, count, unit, k, eta, &r, NULL, &e) == 0, "%s", e.msg))
    return;
  for (size_t i = 0; i < count; i++) {
    double h = eta * cbrt(V), n = 0;
    for (int it = 0; it < 40; it++) {
      const double H = k->gamma * h;
      n = w0 / (H * H * H);
      for (size_t j = 0; j < count; j++) {
        double r2 = 0;
        for (int a = 0; a < 3; a++) {
          double d = wrap(x[3 * i + a] - x[3 * j + a], 1);
          r2 += d * d;
        }
        if (j == i || r2 >= H * H) continue;
        float w;
        kernel_eval(k, (float)(sqrt(r2) / H), &w, &dw);
        n += w / (H * H * H);
      }
      const double next = eta * cbrt(1 / n);
      if (fabs(next - h) < 1e-10 * h) break;
      h = next;
    }
    *excess += (n * V - 1) / count;
    *self += w0 / pow(k->gamma * h, 3) * V / count;
  }
  free(x);
}

static void check_bias(const char *kernel_name, double eta) {
  struct kernel k;
  struct sph_error e;
  kernel_from_name(kernel_name, &k, &e);
  double excess, self;
  glass_bias(&k, eta, 2, &excess, &self);
  const double left = excess - kernel_density_bias(&k, eta) * self;
  printf("%s, eta %.4f: glass density excess %.5f, %.5f after the table's "
         "correction\n", kernel_name, eta, excess, left);
  PHYS_CHECK(fabs(left) < 3e-4, "%s at %g: corrected excess %g", kernel_name,
             eta, left);
}

/* Prints kernel/density_bias.c's table. */
static void print_table(void) {
  static const char *const kernels[] = {"cubic_spline", "quartic_spline",
                                        "quintic_spline", "wendland_c2",
                                        "wendland_c4", "wendland_c6"};
  int nr_etas;
  const double *etas = kernel_density_bias_etas(&nr_etas);
  for (size_t i = 0; i < sizeof kernels / sizeof kernels[0]; i++) {
    struct kernel k;
    struct sph_error e;
    kernel_from_name(kernels[i], &k, &e);
    printf("%-15s", kernels[i]);
    for (int j = 0; j < nr_etas; j++) {
      double excess, self;
      glass_bias(&k, etas[j], 1, &excess, &self);
      printf(" %.5f", excess / self);
      fflush(stdout);
    }
    printf("\n");
  }
}

static void check_region(void) {
  struct arrangement a = {.glass = 1, .eta = 1.4, .rng = {5}};
  struct sph_error e;
  kernel_from_name("wendland_c2", &a.kernel, &e);
  struct scene_particles sp = {.periodic = 1};
  const double lo[3] = {1, 2, 3}, size[3] = {3, 1, 1};
  const int n[3] = {48, 16, 16};
  if (!PHYS_CHECK(region_append(&sp, lo, size, n, 0.5, &a, &e) == 0, "%s", e.msg))
    return;
  PHYS_CHECK(sp.count == 48 * 16 * 16, "%zu particles", sp.count);
  double *x = malloc(3 * sp.count * sizeof *x), rms, closest, C[3];
  int inside = 1;
  for (size_t i = 0; i < sp.count; i++)
    for (int d = 0; d < 3; d++) {
      x[3 * i + d] = sp.parts[i].x[d] - lo[d];
      inside &= x[3 * i + d] >= 0 && x[3 * i + d] < size[d];
      inside &= sp.parts[i].mass == 0.5f && sp.parts[i].id == (long long)i + 1;
    }
  PHYS_CHECK(inside, "a particle outside the region, or a wrong mass or id");
  measure(x, sp.count, size, &a.kernel, a.eta, &rms, &closest, C);
  printf("48 x 16 x 16 region of three tiles: density rms %.4f, closest %.3f\n",
         rms, closest);
  PHYS_CHECK(rms < 0.01 && closest > 0.5, "tiles: rms %g, closest %g", rms, closest);
  free(x);
  free(sp.parts);

  struct scene_particles thin = {.periodic = 1};
  const double slab[3] = {1, 1, 0.25};
  const int m[3] = {16, 16, 4};
  PHYS_CHECK(region_append(&thin, lo, slab, m, 1, &a, &e) == -1 &&
                 strstr(e.msg, "more than half") != NULL,
             "a 4-layer glass was not refused (%s)", e.msg);
  free(thin.parts);
}

int main(int argc, char **argv) {
  if (argc == 2 && strcmp(argv[1], "--table") == 0) {
    print_table();
    return 0;
  }
  check_glass("wendland_c2", 1.2348);
  check_glass("wendland_c2", 1.4);
  check_glass("cubic_spline", 1.2348);
  check_bias("wendland_c2", 1.2348);
  check_bias("wendland_c2", 1.4);
  check_bias("wendland_c4", 1.6);
  check_bias("cubic_spline", 1.2348);
  check_region();
  return phys_status();
}
