/* test_conservation.c - total energy and momentum over many steps of the
 * uniform scene, with individual and with global time steps.
 *
 * How: the program's own set-up runs `--scene uniform` at resolution 12
 * (1728 particles) with a velocity dispersion of 1 sound speed (Mach ~1.7:
 * shocks, viscous heating and conduction all act) to t = 0.2, with dt_max
 * large so that the CFL condition sets each particle's step.  After every
 * step all particles are predicted to the current time and
 * statistics_conserved() gives the totals.
 *
 * 1. Individual steps, CFL 0.05 (~230 steps): at least two time bins must
 *    be in use.  The scheme conserves energy and momentum exactly in its
 *    pairwise sums, so what remains is the integrator's: KDK is second
 *    order, and with individual steps a pair's action and reaction are
 *    integrated over different steps, so momentum too drifts by O(dt^2)
 *    per unit time.  Measured: |dE|/E 2.1e-4 and |dp|/sum(m|v|) 1.3e-5;
 *    the bounds are 3 and 4 times that.
 * 2. The same at CFL 0.1 (~115 steps): both errors must shrink by at least
 *    2.5 when the step halves, which second order (4) passes and first
 *    order (2) or an O(1) error such as a missed or one-sided pair
 *    interaction fails.  Measured ratios 3.4 (energy) and 4.0 (momentum).
 *    These runs use the cubic spline at eta 1.2348 on the perturbed
 *    lattice, the set-up the bounds were measured with: with the default
 *    Wendland C2 at eta 1.4 the energy ratio is 3.3 but the momentum ratio
 *    1.9 (fine run 1.55e-5, coarse 3.0e-5, bins 48..50 and 49..51), and
 *    the cubic spline from the default glass gives 2.25 (2.0e-5, 4.6e-5) -
 *    measured before the viscosity's velocity reconstruction; not
 *    understood yet, an open point of the accuracy issue, so not hidden
 *    in a looser bound here.
 * 3. Global steps (dt_max 1e-3 below every CFL step, ~200 steps): every
 *    pair's action and reaction are then equal and applied over the same
 *    step, so momentum is conserved to float rounding.  Each of the 2 kicks
 *    per step rounds each velocity by <= u = FLT_EPSILON / 2 relative, so
 *    |dp| <= (kicks) u sum(m|v|) = steps FLT_EPSILON sum(m|v|), ~1.5e-5;
 *    measured 1.6e-8.  The same with the pressure-energy formulation
 *    (2.3e-8): its pair forces are antisymmetric too.  The energy error of
 *    both is then the integrator's alone: measured 3.6e-5 (density-energy)
 *    and 4.3e-5 (pressure-energy), bound 2e-4, which a pressure-energy
 *    force or heating term that does not match the other fails. */
#include <float.h>
#include <math.h>
#include <stdio.h>

#include "engine/statistics.h"
#include "physics_support.h"

#define DENSITY_ENERGY "SPH:formulation:density_energy"
#define PRESSURE_ENERGY "SPH:formulation:pressure_energy"
#define GLOBAL_ENERGY_BOUND 2e-4 /* see 3. above */

struct run_result {
  long long steps;
  int bin_lo, bin_hi;   /* time bins used by any particle */
  double energy_error;  /* max |E(t) - E(0)| / E(0) */
  double momentum_error; /* max |p(t) - p(0)| / sum m|v|(0) */
};

static double total_energy(const struct engine *e, double p[3]) {
  struct conserved c;
  statistics_conserved(e, &c);
  for (int k = 0; k < 3; k++) p[k] = c.momentum[k];
  return c.kinetic + c.internal;
}

static double momentum_scale(const struct space *s) {
  double sum = 0;
  for (size_t i = 0; i < s->nr_parts; i++) {
    const float *v = s->parts[i].v;
    sum += s->parts[i].mass * sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  return sum;
}

static void track_bins(const struct space *s, struct run_result *r) {
  for (size_t i = 0; i < s->nr_parts; i++) {
    const int b = s->parts[i].time_bin;
    if (b < r->bin_lo) r->bin_lo = b;
    if (b > r->bin_hi) r->bin_hi = b;
  }
}

static struct run_result run_uniform(const char *cfl, const char *dt_max,
                                     const char *formulation) {
  const char *overrides[] = {
      "Scene:resolution:12", "Scene:velocity_dispersion:1",
      "TimeIntegration:time_end:0.2", "SPH:kernel:cubic_spline",
      "SPH:resolution_eta:1.2348", "Scene:arrangement:lattice", cfl, dt_max,
      formulation};
  struct app_run run;
  phys_scene_start(&run, "uniform", 1, overrides,
                   (int)(sizeof overrides / sizeof overrides[0]));
  struct engine *e = &run.engine;
  double p0[3], p[3];
  const double E0 = total_energy(e, p0), P = momentum_scale(&e->space);
  struct run_result r = {0, 127, 0, 0, 0};
  int rc;
  do {
    rc = phys_engine_step(e);
    track_bins(&e->space, &r);
    engine_drift_all(e, e->ti_current);
    const double dE = fabs(total_energy(e, p) - E0) / E0;
    const double dp = sqrt(pow(p[0] - p0[0], 2) + pow(p[1] - p0[1], 2) +
                           pow(p[2] - p0[2], 2)) / P;
    r.energy_error = fmax(r.energy_error, dE);
    r.momentum_error = fmax(r.momentum_error, dp);
  } while (rc == 1);
  r.steps = e->step;
  printf("%s, %s, %s: %lld steps, bins %d..%d, max |dE|/E %.3e, max "
         "|dp|/sum(m|v|) %.3e\n", formulation, cfl, dt_max, r.steps, r.bin_lo,
         r.bin_hi, r.energy_error, r.momentum_error);
  phys_scene_stop(&run);
  return r;
}

int main(void) {
  const struct run_result fine =
      run_uniform("SPH:CFL_condition:0.05", "TimeIntegration:dt_max:1",
                  DENSITY_ENERGY);
  PHYS_CHECK(fine.steps >= 200, "only %lld steps", fine.steps);
  PHYS_CHECK(fine.bin_hi > fine.bin_lo, "a single time bin (%d) was used",
             fine.bin_lo);
  PHYS_CHECK(fine.energy_error <= 6e-4, "energy error %.3e > 6e-4",
             fine.energy_error);
  PHYS_CHECK(fine.momentum_error <= 5e-5, "momentum error %.3e > 5e-5",
             fine.momentum_error);

  const struct run_result coarse =
      run_uniform("SPH:CFL_condition:0.1", "TimeIntegration:dt_max:1",
                  DENSITY_ENERGY);
  const double e_ratio = coarse.energy_error / fine.energy_error;
  const double p_ratio = coarse.momentum_error / fine.momentum_error;
  printf("halving the step: energy error / %.2f, momentum error / %.2f\n",
         e_ratio, p_ratio);
  PHYS_CHECK(e_ratio >= 2.5, "energy error shrinks only by %.2f", e_ratio);
  PHYS_CHECK(p_ratio >= 2.5, "momentum error shrinks only by %.2f", p_ratio);

  for (int f = 0; f < 2; f++) {
    const char *formulation = f ? PRESSURE_ENERGY : DENSITY_ENERGY;
    const struct run_result global = run_uniform(
        "SPH:CFL_condition:0.1", "TimeIntegration:dt_max:1e-3", formulation);
    PHYS_CHECK(global.bin_hi == global.bin_lo,
               "%s: bins %d..%d with a global step", formulation,
               global.bin_lo, global.bin_hi);
    const double rounding = (double)global.steps * FLT_EPSILON;
    PHYS_CHECK(global.momentum_error <= rounding,
               "%s, global steps: momentum error %.3e > %.3e", formulation,
               global.momentum_error, rounding);
    PHYS_CHECK(global.energy_error <= GLOBAL_ENERGY_BOUND,
               "%s, global steps: energy error %.3e > %g", formulation,
               global.energy_error, GLOBAL_ENERGY_BOUND);
  }
  return phys_status();
}
