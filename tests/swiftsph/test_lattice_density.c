/* test_lattice_density.c - densities on a cubic lattice with h solved by
 * the ghost, for every kernel.
 *
 * How: a periodic cubic lattice of spacing 1 and unit masses (true density
 * 1), large enough for 3 top cells per side, starts with h = eta (1 +-10%
 * at random) so that the ghost must solve for h; the engine runs its first
 * step.  Then, for every particle:
 *
 * 1. h solves the neighbour-number equation F(h) = n(h) h^3 - eta^3 = 0,
 *    with n(h) summed here independently over the lattice in double
 *    precision.  The ghost stops when its Newton step |F / F'| is at most
 *    h_tolerance h, or when the step's square is (then taking it); with
 *    F' = 3 n h^2 + n' h^3 ~ 3 eta^3 / h on a lattice (n' ~ 0), that leaves
 *    |F| / eta^3 <= 3 h_tolerance, plus the second-order Newton remainder
 *    of order (dh/h)^2 <= h_tolerance: the bound is 4 h_tolerance.
 * 2. rho equals the double-precision lattice sum at the particle's h, less
 *    the kernel's density bias (kernel_density_bias: a fraction of the
 *    self-contribution, measured on glasses), to 1e-5 + h_tolerance.  A float sum of <= ~500 positive terms is
 *    typically within sqrt(n) u = 1.3e-6 (1e-5 leaves a factor 8); the
 *    ghost's last step, taken when (dh/h)^2 <= h_tolerance with the sums
 *    extrapolated to first order (hydro/ghost.c), adds the remainder
 *    (dh/h)^2 h^2 rho'' / (2 rho) <= h_tolerance h^2 rho'' / (2 rho), where
 *    h^2 rho'' / rho stays below ~2 as lattice shells enter the support.
 *    (Measured: <= 3e-6 when every step recomputes the sums, 7.6e-5 for
 *    the cubic spline at eta 1.2348 with the extrapolated step.)
 * 3. |rho - 1|, with the density bias added back (the bias is measured on
 *    glasses, the aliasing below is the lattice's), is below what the
 *    kernel can reach on a lattice.  At
 *    eta = 2.0 every kernel reaches 1e-3 (docs/swiftsph/kernels.md: all do
 *    for eta >= 1.94).  At SWIFT's default eta = 1.2348 only the quartic
 *    and quintic splines do: the others alias the lattice (the Fourier
 *    transform of W at the reciprocal lattice vectors; kernels.md measures,
 *    at fixed h = eta, cubic +3.98e-3, Wendland C2 +1.78e-2, C4 +6.45e-3,
 *    C6 +3.26e-3).  The solved h differs from eta by ~(rho - 1) / 3, which
 *    moves rho - 1 by far less than these; each bound is the fixed-h value
 *    rounded up by about 25%, so a change in the kernel or the density sum
 *    larger than that fails the test. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "physics_support.h"
#include "scenes/placement.h"

#define RHO_ROUNDING 1e-5

struct kernel_case {
  const char *kernel;
  double bound_default_eta; /* |rho - 1| at eta = 1.2348 */
};

static const struct kernel_case cases[] = {
    {"cubic_spline", 5e-3},   {"quartic_spline", 1e-3},
    {"quintic_spline", 1e-3}, {"wendland_c2", 2.2e-2},
    {"wendland_c4", 8e-3},    {"wendland_c6", 4e-3},
};

#define WIDE_ETA 2.0
#define WIDE_ETA_BOUND 1e-3

/* The number density sum_j W(r_ij, h) of an infinite unit lattice, at a
 * lattice site, in double precision (terms from the same kernel_eval). */
static double lattice_number_density(const struct kernel *k, double h) {
  const double H = k->gamma * h;
  const int reach = (int)ceil(H);
  double sum = 0;
  for (int a = -reach; a <= reach; a++)
    for (int b = -reach; b <= reach; b++)
      for (int c = -reach; c <= reach; c++) {
        const double r = sqrt((double)(a * a + b * b + c * c));
        if (r >= H) continue;
        float w, dw;
        kernel_eval(k, (float)(r / H), &w, &dw);
        sum += w / (H * H * H);
      }
  return sum;
}

/* A particle's own contribution W(0, h) to the unit-mass density. */
static double self_density(const struct kernel *k, double h) {
  float w, dw;
  kernel_eval(k, 0.0f, &w, &dw);
  return w / pow(k->gamma * h, 3);
}

/* A lattice of side n (spacing 1, unit masses) with h = eta (1 +- 10%). */
static struct scene_particles make_lattice(int n, double eta) {
  struct scene_particles sp = {.periodic = 1};
  const double lo[3] = {0, 0, 0}, size[3] = {n, n, n};
  const int counts[3] = {n, n, n};
  struct rng r = {7};
  struct sph_error err;
  if (lattice_append(&sp, lo, size, counts, 1.0, eta, 0, &r, &err)) {
    fprintf(stderr, "FATAL: %s\n", err.msg);
    exit(2);
  }
  for (size_t i = 0; i < sp.count; i++) {
    sp.parts[i].h *= (float)phys_uniform(&r, 0.9, 1.1);
    sp.parts[i].u = 1;
  }
  return sp;
}

/* Runs the first step on a lattice just large enough for 3 top cells of
 * the largest initial support, and checks every particle. */
static void check_kernel(const char *kernel, double eta, double rho_bound) {
  struct hydro_props hp;
  phys_hydro_defaults(&hp, kernel);
  hp.eta = (float)eta;
  hp.density_bias = (float)kernel_density_bias(&hp.kernel, eta);
  const int n = (int)ceil(3 * 1.1 * hp.kernel.gamma * 1.1 * eta) + 1;
  struct scene_particles sp = make_lattice(n, eta);
  struct engine e;
  const struct phys_layout layout = {n, 400, 12, 1};
  phys_engine_start(&e, &hp, sp.parts, sp.count, &layout);
  phys_engine_step(&e);
  PHYS_CHECK(e.ghost.unconverged == 0, "%s: %d particles unconverged", kernel,
             e.ghost.unconverged);

  printf("%s, eta %.4f, %d^3 lattice, %d redone:\n", kernel, eta, n,
         e.ghost.redone);
  struct phys_worst F = phys_worst_make("|F|/eta^3"),
                    sum = phys_worst_make("rho - lattice sum"),
                    truth = phys_worst_make("raw rho - 1");
  const double eta3 = eta * eta * eta;
  for (size_t i = 0; i < sp.count; i++) {
    const struct part *p = &e.space.parts[i];
    const double nsum = lattice_number_density(&hp.kernel, p->h);
    const double rho = nsum - hp.density_bias * self_density(&hp.kernel, p->h);
    phys_worst_add(&F, nsum * pow(p->h, 3), eta3, eta3, p->id);
    phys_worst_add(&sum, p->rho, rho, rho, p->id);
    phys_worst_add(&truth, p->rho + (nsum - rho), 1.0, 1.0, p->id);
  }
  phys_worst_check(&F, 4 * hp.h_tolerance);
  phys_worst_check(&sum, RHO_ROUNDING + hp.h_tolerance);
  phys_worst_check(&truth, rho_bound);
  phys_engine_stop(&e);
}

int main(void) {
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    check_kernel(cases[k].kernel, 1.2348, cases[k].bound_default_eta);
    check_kernel(cases[k].kernel, WIDE_ETA, WIDE_ETA_BOUND);
  }
  return phys_status();
}
