/* scenes.c - the built-in scenes and their defaults.
 *
 * uniform: a periodic unit box of gas at rest density 1 and sound speed 1
 *   with random (Gaussian, Scene:velocity_dispersion) velocities; the
 *   conservation test bed.
 * sod: SWIFT's SodShock_3D geometry - periodic box 2 x 0.5 x 0.5, dense gas
 *   (rho 1, P 1) on a 2n x n x n lattice for x < 1, light gas (rho 0.125,
 *   P 0.1) on n x n/2 x n/2 for x >= 1, so equal masses give the densities;
 *   interfaces at x = 1 and x = 0 (periodic).
 * sedov: SWIFT's SedovBlast_3D set-up - periodic unit box, rho 1, P 1e-6, a
 *   lattice perturbed by +-2.5% of its spacing, energy E = 1 shared by the
 *   15 particles nearest the centre.
 * noh, gresho, kelvin-helmholtz, square, high-mach-sod: the hard cases,
 *   built in hard_scenes.c (see there and docs/swiftsph/scenes.md).
 * plummer, evrard, clustered-box, cold-collapse: the self-gravity scenes,
 *   built in gravity_scenes.c (docs/swiftsph/gravity_scenes.md).
 * All use gamma from SPH:adiabatic_index (5/3 by default). */
#include "scenes/scenes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "params/params.h"
#include "scenes/gravity_scenes.h"
#include "scenes/hard_scenes.h"
#include "scenes/placement.h"

static void set_box(struct scene_particles *out, double x, double y, double z) {
  out->box[0] = x;
  out->box[1] = y;
  out->box[2] = z;
  out->periodic = 1;
}

static void set_energy(struct scene_particles *out, size_t from, double u) {
  for (size_t i = from; i < out->count; i++) out->parts[i].u = (float)u;
}

static int build_uniform(const struct params *p, struct scene_particles *out,
                         struct sph_error *e) {
  int n = (int)params_int(p, "Scene:resolution");
  struct arrangement a;
  const double lo[3] = {0, 0, 0}, size[3] = {1, 1, 1};
  const int counts[3] = {n, n, n};
  double m = 1.0 / ((double)n * n * n);
  set_box(out, 1, 1, 1);
  if (scene_arrangement(p, (uint64_t)params_int(p, "Scene:seed"), &a, e) ||
      region_append(out, lo, size, counts, m, &a, e))
    return -1;
  double g = scene_gamma(p), sigma = params_double(p, "Scene:velocity_dispersion");
  set_energy(out, 0, 1.0 / (g * (g - 1))); /* sound speed 1 */
  double mean[3] = {0, 0, 0};
  for (size_t i = 0; i < out->count; i++)
    for (int d = 0; d < 3; d++) {
      out->parts[i].v[d] = (float)(sigma * rng_normal(&a.rng));
      mean[d] += out->parts[i].v[d] / out->count;
    }
  for (size_t i = 0; i < out->count; i++) /* no net momentum */
    for (int d = 0; d < 3; d++) out->parts[i].v[d] -= (float)mean[d];
  return 0;
}

static int build_sod(const struct params *p, struct scene_particles *out,
                     struct sph_error *e) {
  int n = (int)params_int(p, "Scene:resolution");
  if (n % 2)
    return sph_fail(e, "Scene:resolution: %d must be even for the sod scene "
                       "(the light side has n/2 particles across)", n);
  struct arrangement a;
  double g = scene_gamma(p), m = 0.125 / ((double)n * n * n);
  const double lo_l[3] = {0, 0, 0}, lo_r[3] = {1, 0, 0}, size[3] = {1, 0.5, 0.5};
  const int n_l[3] = {2 * n, n, n}, n_r[3] = {n, n / 2, n / 2};
  set_box(out, 2, 0.5, 0.5);
  if (scene_arrangement(p, 1, &a, e) ||
      region_append(out, lo_l, size, n_l, m, &a, e))
    return -1;
  set_energy(out, 0, 1.0 / ((g - 1) * 1.0));
  size_t left = out->count;
  if (region_append(out, lo_r, size, n_r, m, &a, e)) return -1;
  set_energy(out, left, 0.1 / ((g - 1) * 0.125));
  return 0;
}

struct by_distance {
  double r2;
  size_t i;
};

static int closer(const void *a, const void *b) {
  double d = ((const struct by_distance *)a)->r2 - ((const struct by_distance *)b)->r2;
  return (d > 0) - (d < 0);
}

static int build_sedov(const struct params *p, struct scene_particles *out,
                       struct sph_error *e) {
  int n = (int)params_int(p, "Scene:resolution");
  struct arrangement a;
  const double lo[3] = {0, 0, 0}, size[3] = {1, 1, 1};
  const int counts[3] = {n, n, n};
  double m = 1.0 / ((double)n * n * n), g = scene_gamma(p);
  set_box(out, 1, 1, 1);
  if (scene_arrangement(p, (uint64_t)params_int(p, "Scene:seed"), &a, e) ||
      region_append(out, lo, size, counts, m, &a, e))
    return -1;
  set_energy(out, 0, 1e-6 / (g - 1));
  int hot = (int)params_int(p, "Scene:energy_particles");
  if ((size_t)hot > out->count) hot = (int)out->count;
  struct by_distance *d = malloc(out->count * sizeof *d);
  if (!d) return sph_fail(e, "out of memory");
  for (size_t i = 0; i < out->count; i++) {
    d[i].i = i;
    d[i].r2 = 0;
    for (int k = 0; k < 3; k++)
      d[i].r2 += (out->parts[i].x[k] - 0.5) * (out->parts[i].x[k] - 0.5);
  }
  qsort(d, out->count, sizeof *d, closer);
  double E = params_double(p, "Scene:energy");
  for (int k = 0; k < hot; k++) out->parts[d[k].i].u += (float)(E / (hot * m));
  free(d);
  return 0;
}

static const char *const uniform_defaults[] = {
    "Scene:resolution", "32", "Scene:perturbation", "0.1",
    "TimeIntegration:time_end", "0.2",
    "TimeIntegration:dt_max", "1e-2", "Snapshots:basename", "uniform",
    "Snapshots:delta_time", "0.1", "Statistics:delta_time", "0.01",
    "InitialConditions:periodic", "1", NULL};
static const char *const sod_defaults[] = {
    "Scene:resolution", "32", "TimeIntegration:time_end", "0.2",
    "TimeIntegration:dt_max", "1e-2", "Snapshots:basename", "sod",
    "Snapshots:delta_time", "0.1", "Statistics:delta_time", "0.01",
    "InitialConditions:periodic", "1", NULL};
static const char *const sedov_defaults[] = {
    "Scene:resolution", "64", "Scene:perturbation", "0.025",
    "TimeIntegration:time_end", "0.05",
    "TimeIntegration:dt_max", "1e-2", "Snapshots:basename", "sedov",
    "Snapshots:delta_time", "0.01", "Statistics:delta_time", "0.001",
    "InitialConditions:periodic", "1", NULL};

static const char *const noh_defaults[] = {
    "Scene:resolution", "48", "TimeIntegration:time_end", "0.6",
    "TimeIntegration:dt_max", "1e-2", "Snapshots:basename", "noh",
    "Snapshots:delta_time", "0.1", "Statistics:delta_time", "0.01",
    "InitialConditions:periodic", "1", NULL};
/* The shear flows, gresho and kelvin-helmholtz, default to eta 1.8 (178
 * neighbours with Wendland C2; the global default 1.2348 is set by the
 * shocks): a sheared glass rearranges all the time, and its particle noise
 * acts as a viscosity that more neighbours lower - at 1.2348 the
 * Kelvin-Helmholtz layers thicken from 0.025 to 0.043 by t = 1 (n = 64),
 * at 1.8 to 0.032, and a thicker layer grows more slowly.  At 1.8 both
 * scenes reach a given error soonest (the sweep's Pareto fronts,
 * docs/results/accuracy.md). */
static const char *const gresho_defaults[] = {
    "Scene:resolution", "64", "SPH:resolution_eta", "1.8",
    "TimeIntegration:time_end", "1",
    "TimeIntegration:dt_max", "1e-2", "Snapshots:basename", "gresho",
    "Snapshots:delta_time", "0.25", "Statistics:delta_time", "0.01",
    "InitialConditions:periodic", "1", NULL};
static const char *const kelvin_helmholtz_defaults[] = {
    "Scene:resolution", "64", "SPH:resolution_eta", "1.8",
    "TimeIntegration:time_end", "2",
    "TimeIntegration:dt_max", "1e-2", "Snapshots:basename", "kelvin_helmholtz",
    "Snapshots:delta_time", "0.1", "Statistics:delta_time", "0.01",
    "InitialConditions:periodic", "1", NULL};
/* The square is the contact discontinuity that density-energy SPH's
 * surface tension rounds off (dense_area_change 0.17 at n = 24, t = 4);
 * pressure-energy SPH keeps its corners (docs/swiftsph/scenes.md). */
static const char *const square_defaults[] = {
    "Scene:resolution", "64", "SPH:formulation", "pressure_energy",
    "TimeIntegration:time_end", "4",
    "TimeIntegration:dt_max", "1e-2", "Snapshots:basename", "square",
    "Snapshots:delta_time", "0.5", "Statistics:delta_time", "0.01",
    "InitialConditions:periodic", "1", NULL};
static const char *const high_mach_sod_defaults[] = {
    "Scene:resolution", "32", "TimeIntegration:time_end", "0.01",
    "TimeIntegration:dt_max", "1e-3", "Snapshots:basename", "high_mach_sod",
    "Snapshots:delta_time", "0.005", "Statistics:delta_time", "0.0005",
    "InitialConditions:periodic", "1", NULL};

/* The gravity scenes, in G = 1 units.  Softenings are Plummer-equivalent
 * (gravity/softening.h: Newtonian beyond 3 epsilon) and sized for the
 * default resolution; they scale as the spacing, N^(-1/3).
 * plummer: 64 000 particles; the core (rho_0 = 3 / (4 pi a^3) = 1.17) has
 *   a spacing (m / rho_0)^(1/3) = 0.024, and epsilon = 0.01 is 0.42 of it
 *   and 1.7% of a: forces are Newtonian beyond 0.03, inside the 10%
 *   Lagrangian radius (0.26).  t_end 10 is 3.5 crossing times (2 sqrt 2),
 *   far below the two-body relaxation time (~N / (8 ln N) crossings, 2000),
 *   so the Lagrangian radii must stay put.  Where |a| peaks (1.1, at
 *   r = a / sqrt 2) Gravity:eta 0.025 gives dt = 0.021; dt_max 0.05 caps
 *   only the halo.
 * evrard: ~32 800 gas particles.  By t = 0.8 the innermost 1% of the gas
 *   reaches rho ~ 160 (measured at n = 16), where h = eta (m / rho)^(1/3)
 *   is 0.014 at n = 16 and ~0.006 at n = 32; epsilon = 0.005 puts the
 *   softened support 3 epsilon at the SPH kernel's there (1.94 h), the
 *   matching Bate & Burkert (1997, MNRAS 288, 1060) ask of softening and
 *   smoothing.
 * clustered-box: 32 768 particles, background spacing 1/32; a mean clump
 *   (mass 0.033, a = 0.02) has a core spacing of 0.0032: epsilon = 0.002
 *   is 0.6 of it and a tenth of a.  The 64^3 mesh's cells are half the
 *   background spacing and its split scale r_s = 1.25 / 64 = 0.02 ~ a
 *   clump radius: the tree (to 4.5 r_s = 0.09) holds the clump cores, the
 *   mesh their outskirts (cut at 10 a) and the box, so both and their
 *   hand-over are tested.  t_end 0.2 is ~10 internal crossing times of a
 *   clump and 0.4 of the background's free-fall time.
 * cold-collapse: ~4 100 particles fall in at t_ff = pi / (2 sqrt 2) =
 *   1.11 to a core of ~R N^(-1/3) = 0.06 (Aarseth, Lin & Papaloizou 1988);
 *   epsilon = 0.01 lies below it, so the particles, not the softening, set
 *   the bounce.  t_end 3 = 2.7 t_ff covers fall, bounce and re-expansion;
 *   statistics every 0.002 resolve the bounce (~r_core / v_ff = 0.004).
 *   Gravity:eta 5e-4, not SWIFT's 0.025: through the bounce the
 *   acceleration criterion at 0.025 lets the total energy rise from -0.597
 *   to -0.32 by t = 1.4 (SWIFT on the same IC file: to -3.4); 8e-4 keeps
 *   it to 0.6%, 5e-4 to 0.3% (docs/swiftsph/gravity_scenes.md).  n = 16,
 *   not 32: at these steps 32 would take hours on two cores. */
static const char *const plummer_defaults[] = {
    "Scene:resolution", "40", "PhysicalConstants:G", "1",
    "Gravity:max_physical_DM_softening", "0.01",
    "TimeIntegration:time_end", "10", "TimeIntegration:dt_max", "0.05",
    "Snapshots:basename", "plummer", "Snapshots:delta_time", "1",
    "Statistics:delta_time", "0.05", "InitialConditions:periodic", "0", NULL};
static const char *const evrard_defaults[] = {
    "Scene:resolution", "32", "PhysicalConstants:G", "1",
    "Gravity:max_physical_baryon_softening", "0.005",
    "TimeIntegration:time_end", "0.8", "TimeIntegration:dt_max", "1e-2",
    "Snapshots:basename", "evrard", "Snapshots:delta_time", "0.1",
    "Statistics:delta_time", "0.01", "InitialConditions:periodic", "0", NULL};
static const char *const clustered_box_defaults[] = {
    "Scene:resolution", "32", "PhysicalConstants:G", "1",
    "Gravity:max_physical_DM_softening", "0.002",
    "Gravity:mesh_side_length", "64",
    "TimeIntegration:time_end", "0.2", "TimeIntegration:dt_max", "1e-2",
    "Snapshots:basename", "clustered_box", "Snapshots:delta_time", "0.05",
    "Statistics:delta_time", "0.005", "InitialConditions:periodic", "1", NULL};
static const char *const cold_collapse_defaults[] = {
    "Scene:resolution", "16", "PhysicalConstants:G", "1",
    "Gravity:max_physical_DM_softening", "0.01", "Gravity:eta", "5e-4",
    "TimeIntegration:time_end", "3", "TimeIntegration:dt_max", "1e-2",
    "Snapshots:basename", "cold_collapse", "Snapshots:delta_time", "0.1",
    "Statistics:delta_time", "0.002", "InitialConditions:periodic", "0", NULL};

static const struct scene scenes[] = {
    {"uniform", "uniform periodic box with random velocities", 1,
     uniform_defaults, build_uniform, 0},
    {"sod", "3D Sod shock tube (SWIFT's SodShock_3D geometry)", 1, sod_defaults,
     build_sod, 0},
    {"sedov", "3D Sedov-Taylor blast (SWIFT's SedovBlast_3D set-up)", 1,
     sedov_defaults, build_sedov, 0},
    {"noh", "3D Noh implosion (Noh 1987)", 1, noh_defaults, build_noh, 0},
    {"gresho", "Gresho-Chan vortex in a thin slab (Liska & Wendroff 2003)", 1,
     gresho_defaults, build_gresho, 0},
    {"kelvin-helmholtz",
     "smooth Kelvin-Helmholtz shear layers in a thin slab (McNally et al. 2012)",
     1, kelvin_helmholtz_defaults, build_kelvin_helmholtz, 0},
    {"square", "dense square in pressure equilibrium (Saitoh & Makino 2013)", 1,
     square_defaults, build_square, 0},
    {"high-mach-sod", "Sod-geometry tube with Toro's (2009) test 3 states", 1,
     high_mach_sod_defaults, build_high_mach_sod, 0},
    {"plummer", "isolated Plummer sphere in equilibrium, Henon units "
     "(Aarseth, Henon & Wielen 1974)", 0, plummer_defaults, build_plummer, 1},
    {"evrard", "adiabatic collapse of a cold gas sphere (Evrard 1988)", 1,
     evrard_defaults, build_evrard, 1},
    {"clustered-box", "periodic box of dark matter: background and Plummer "
     "clumps", 0, clustered_box_defaults, build_clustered_box, 1},
    {"cold-collapse", "cold uniform sphere collapsing and bouncing (van "
     "Albada 1982)", 0, cold_collapse_defaults, build_cold_collapse, 1},
};
#define SCENE_COUNT ((int)(sizeof scenes / sizeof scenes[0]))

const char *scene_names(void) {
  return "uniform|sod|sedov|noh|gresho|kelvin-helmholtz|square|high-mach-sod|"
         "plummer|evrard|clustered-box|cold-collapse";
}

const struct scene *scene_find(const char *name, struct sph_error *e) {
  for (int i = 0; i < SCENE_COUNT; i++)
    if (strcmp(scenes[i].name, name) == 0) return &scenes[i];
  sph_fail(e, "--scene %s: unknown scene (known: %s)", name, scene_names());
  return NULL;
}

int scene_set_defaults(const struct scene *sc, struct params *p,
                       struct sph_error *e) {
  for (const char *const *kv = sc->defaults; *kv; kv += 2)
    if (params_set_default(p, kv[0], kv[1], e)) return -1;
  return 0;
}
