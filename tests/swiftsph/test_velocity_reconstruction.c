/* test_velocity_reconstruction.c - the density loop's velocity gradient,
 * and the viscosity that reconstruction removes (hydro/hydro_iact.h).
 *
 * How: a periodic glass of 20^3 particles in the unit box (Wendland C2,
 * eta 1.4), cold gas (u = 1e-9, so the pressure force and
 * conduction are negligible and du/dt is viscous heating), one engine step
 * with every particle active, once with SPH:viscosity_reconstruction and
 * once without.  Two velocity fields:
 *
 * 1. A smooth converging/diverging wave v_x = A sin(2 pi x).  The gradient
 *    summed by the density loop must match d v_x / dx = 2 pi A cos(2 pi x):
 *    the SPH estimate is off by the glass's gradient consistency (C_xx =
 *    0.992 in test_glass, i.e. ~1%) and the kernel's smoothing of the
 *    curvature, (k H)^2 <r^2>/(6 H^2) ~ 4% for k = 2 pi, H = 0.13; the rms
 *    error measured 1.8e-2 of 2 pi A (bound 3e-2) and the other eight
 *    components 2.0e-3 (bound 5e-3).  The total viscous heating with
 *    reconstruction must be a small fraction of the heating without: the
 *    velocity reconstructed to a pair's midpoint removes the linear part
 *    of v_ij, leaving the curvature and gradient errors, whose square
 *    (viscous heating ~ mu^2 in cold gas) is about a percent; measured
 *    0.011, bound 0.03.
 * 2. Velocity noise (Gaussian, sigma = A, independent per particle), what
 *    viscosity must keep damping: a random field has no linear part for
 *    the limiter to accept, so most of the heating stays; measured 0.935 of
 *    the heating without reconstruction, bound 0.8.
 * In both, reconstruction only removes viscosity: no particle may gain
 * heating (u_dt with it <= without, to float rounding) and no particle's
 * viscous heating may be negative. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "physics_support.h"
#include "scenes/glass.h"

#define PI 3.14159265358979323846
#define SIDE 20
#define AMPLITUDE 0.05

enum field { WAVE, NOISE };

struct outcome {
  double heating;       /* sum m u_dt */
  double grad_rms;      /* rms of d v_x/dx - exact, over 2 pi A (WAVE) */
  double off_rms;       /* rms of the other components, over 2 pi A */
  float *u_dt;          /* per particle, by id - 1 */
};

static struct part *make_parts(const double *x, size_t n, enum field f) {
  struct part *parts = calloc(n, sizeof *parts);
  if (!parts) return NULL;
  struct rng r = {7};
  const double spacing = 1.0 / SIDE;
  for (size_t i = 0; i < n; i++) {
    struct part *p = &parts[i];
    for (int d = 0; d < 3; d++) p->x[d] = x[3 * i + d];
    for (int d = 0; d < 3; d++)
      p->v[d] = f == NOISE ? (float)(AMPLITUDE * rng_normal(&r)) : 0.f;
    if (f == WAVE) p->v[0] = (float)(AMPLITUDE * sin(2 * PI * p->x[0]));
    p->mass = (float)(1.0 / (double)n);
    p->u = 1e-9f;
    p->h = (float)(1.4 * spacing);
    p->id = (long long)i + 1;
  }
  return parts;
}

static struct outcome run(const double *x, size_t n, enum field f,
                          int reconstruction) {
  struct hydro_props hp;
  phys_hydro_defaults(&hp, "wendland_c2");
  hp.viscosity_reconstruction = reconstruction;
  struct engine e;
  const struct phys_layout layout = {1.0, 400, 3, 1};
  phys_engine_start(&e, &hp, make_parts(x, n, f), n, &layout);
  phys_engine_step(&e);
  struct outcome o = {0, 0, 0, malloc(n * sizeof(float))};
  const double slope = 2 * PI * AMPLITUDE;
  for (size_t i = 0; i < e.space.nr_parts; i++) {
    const struct part *p = &e.space.parts[i];
    o.heating += p->mass * p->u_dt;
    o.u_dt[p->id - 1] = p->u_dt;
    for (int l = 0; l < 3; l++)
      for (int k = 0; k < 3; k++) {
        const double want = l == 0 && k == 0 ? slope * cos(2 * PI * p->x[0]) : 0;
        const double d = (p->grad_v[l][k] - want) / slope;
        if (l == 0 && k == 0)
          o.grad_rms += d * d;
        else
          o.off_rms += d * d / 8;
      }
  }
  o.grad_rms = sqrt(o.grad_rms / (double)n);
  o.off_rms = sqrt(o.off_rms / (double)n);
  phys_engine_stop(&e);
  return o;
}

/* Reconstruction never adds heating, and heating is never negative.  The
 * pressure work of the cold gas, P / rho^2 ~ 1e-9, bounds what is not
 * viscous. */
static void check_per_particle(const char *name, const struct outcome *with,
                               const struct outcome *without, size_t n) {
  size_t more = 0, negative = 0;
  for (size_t i = 0; i < n; i++) {
    const float slack = 1e-5f * fabsf(without->u_dt[i]) + 1e-7f;
    more += with->u_dt[i] > without->u_dt[i] + slack;
    negative += with->u_dt[i] < -1e-7f || without->u_dt[i] < -1e-7f;
  }
  PHYS_CHECK(more == 0, "%s: %zu particles heated more with reconstruction",
             name, more);
  PHYS_CHECK(negative == 0, "%s: %zu particles with negative heating", name,
             negative);
}

int main(void) {
  const size_t n = SIDE * SIDE * SIDE;
  double *x = malloc(3 * n * sizeof *x);
  struct kernel k;
  struct sph_error err;
  struct rng r = {3};
  const double unit[3] = {1, 1, 1};
  if (!PHYS_CHECK(x != NULL && kernel_from_name("wendland_c2", &k, &err) == 0 &&
                      glass_fill(x, n, unit, &k, 1.4, &r, NULL, &err) == 0,
                  "set-up failed"))
    return phys_status();

  struct outcome wave = run(x, n, WAVE, 1), wave0 = run(x, n, WAVE, 0);
  const double wave_ratio = wave.heating / wave0.heating;
  printf("wave: d v_x/dx rms error %.4f, other components %.4f (of 2 pi A); "
         "heating with / without reconstruction %.3g / %.3g = %.4f\n",
         wave.grad_rms, wave.off_rms, wave.heating, wave0.heating, wave_ratio);
  PHYS_CHECK(wave.grad_rms < 3e-2, "wave: gradient error %g", wave.grad_rms);
  PHYS_CHECK(wave.off_rms < 5e-3, "wave: off-diagonal %g", wave.off_rms);
  PHYS_CHECK(wave0.heating > 0 && wave_ratio < 0.03,
             "wave: reconstruction left %g of the heating", wave_ratio);
  check_per_particle("wave", &wave, &wave0, n);

  struct outcome noise = run(x, n, NOISE, 1), noise0 = run(x, n, NOISE, 0);
  const double noise_ratio = noise.heating / noise0.heating;
  printf("noise: heating with / without reconstruction %.3g / %.3g = %.4f\n",
         noise.heating, noise0.heating, noise_ratio);
  PHYS_CHECK(noise0.heating > 0 && noise_ratio > 0.8,
             "noise: reconstruction left only %g of the heating", noise_ratio);
  check_per_particle("noise", &noise, &noise0, n);

  free(wave.u_dt), free(wave0.u_dt), free(noise.u_dt), free(noise0.u_dt);
  free(x);
  return phys_status();
}
