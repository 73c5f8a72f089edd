/* gravity_scenes.h - the builders of the self-gravity scenes: plummer,
 * evrard, clustered-box and cold-collapse (scenes.c registers them with
 * their defaults; docs/swiftsph/gravity_scenes.md describes the set-ups
 * and the analysis scripts).  Each build function has the signature of
 * struct scene's build.
 *
 * The clustered box's clumps are drawn by clustered_box_plan, which the
 * builder calls first, so that a test can see what the builder placed:
 * the builder's gparts are the background (plan.background_side^3 of
 * them), then each clump's plan.clump[c].count particles in plan order. */
#ifndef SWIFTSPH_GRAVITY_SCENES_H
#define SWIFTSPH_GRAVITY_SCENES_H

#include <stddef.h>

#include "scenes/placement.h"
#include "scenes/scenes.h"

/* Plummer radius of the plummer scene: Henon units (G = M = 1, total
 * energy -1/4) have a = 3 pi / 16 (Heggie & Mathieu 1986). */
#define PLUMMER_HENON_RADIUS 0.58904862254808623

/* The plummer scene keeps the inner PLUMMER_MASS_CUT of the mass: radius
 * 38.7 a = 22.8 (gravity_scenes.c says why). */
#define PLUMMER_MASS_CUT 0.999

/* A clustered box's clump is a Plummer sphere cut at CLUMP_CUT_RADII
 * Plummer radii (98.5% of its untruncated mass), so that no clump wraps
 * round the unit box onto itself. */
#define CLUMP_CUT_RADII 10.0

/* The heaviest clump weighs up to CLUMP_MASS_RANGE times the lightest:
 * weights are drawn log-uniformly in [1, CLUMP_MASS_RANGE]. */
#define CLUMP_MASS_RANGE 10.0

/* The fewest particles a clump may have; a lighter one would be noise. */
#define CLUMP_MIN_PARTICLES 32

struct clump {
  double centre[3]; /* in the unit box [0, 1)^3 */
  double mass;      /* count x the particle mass */
  double radius;    /* Plummer radius */
  size_t count;     /* particles */
};

struct clustered_box_plan {
  int background_side;   /* background particles per side */
  double particle_mass;  /* every particle's: 1 / Scene:resolution^3 */
  int clumps;            /* Scene:clumps */
  struct clump *clump;   /* clumps entries, malloc'ed */
  struct rng rng;        /* the generator after the plan's draws: the
                            builder samples the clumps' particles with it */
};

/* Fills *plan for the clustered-box scene from the validated parameters
 * Scene:resolution (n: n^3 equal-mass particles in all), Scene:clumps,
 * Scene:clump_mass_fraction, Scene:clump_radius and Scene:seed: the
 * background's side round(n (1 - fraction)^(1/3)), the rest of the n^3
 * particles shared by clumps of log-uniform random weights, placed
 * uniformly at random, of Plummer radius Scene:clump_radius x (mass / mean
 * clump mass)^(1/3) (every clump as dense).  Returns 0, or -1 with e set
 * naming the key when a clump would get fewer than CLUMP_MIN_PARTICLES
 * particles (Scene:clumps) or reach half the box at its cut radius
 * (Scene:clump_radius), or when out of memory; plan->clump is then NULL. */
int clustered_box_plan(const struct params *p, struct clustered_box_plan *plan,
                       struct sph_error *e);

/* Frees plan->clump. */
void clustered_box_plan_free(struct clustered_box_plan *plan);

/* An isolated Plummer (1911) sphere in equilibrium, Henon units, n^3
 * dark-matter gparts sampled from its distribution function (Aarseth,
 * Henon & Wielen 1974), centred in an open box.  Fails naming
 * PhysicalConstants:G when G is 0. */
int build_plummer(const struct params *p, struct scene_particles *out,
                  struct sph_error *e);

/* Evrard's (1988) adiabatic collapse: about n^3 gas particles, G = M = R =
 * 1, rho = 1 / (2 pi r), u = 0.05 G M / R, at rest, in an open box.
 * Fails naming PhysicalConstants:G when G is 0. */
int build_evrard(const struct params *p, struct scene_particles *out,
                 struct sph_error *e);

/* A periodic unit box of n^3 dark-matter gparts: a uniform background
 * (Scene:arrangement) and Plummer clumps (clustered_box_plan).  Fails as
 * clustered_box_plan does, or naming PhysicalConstants:G when G is 0. */
int build_clustered_box(const struct params *p, struct scene_particles *out,
                        struct sph_error *e);

/* A cold uniform sphere, M = R = 1, about n^3 dark-matter gparts at rest
 * (Scene:arrangement cut to the unit sphere), in an open box. */
int build_cold_collapse(const struct params *p, struct scene_particles *out,
                        struct sph_error *e);

#endif
