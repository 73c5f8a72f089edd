/* placement.h - what the built-in scenes share: where particles go (cubic
 * lattices, optionally perturbed, or glasses: glass.h), a small
 * reproducible random generator and the parameters they all read. */
#ifndef SWIFTSPH_PLACEMENT_H
#define SWIFTSPH_PLACEMENT_H

#include <stdint.h>

#include "kernel/kernel.h"
#include "scenes/scenes.h"

struct params;

/* The parameters every scene reads: SPH:resolution_eta and
 * SPH:adiabatic_index. */
double scene_eta(const struct params *p);
double scene_gamma(const struct params *p);

struct rng {
  uint64_t state;
};

/* Uniform in [0, 1) (splitmix64; Steele, Lea & Flood 2014). */
double rng_uniform(struct rng *r);

/* Standard normal (Box-Muller). */
double rng_normal(struct rng *r);

/* How a scene arranges the particles of a region (Scene:arrangement). */
struct arrangement {
  int glass;           /* 0: a cubic lattice; 1: a glass (glass.h) */
  double eta;          /* SPH:resolution_eta: h = eta x spacing */
  double perturbation; /* Scene:perturbation, in spacings per axis */
  struct kernel kernel; /* SPH:kernel, which a glass is relaxed with */
  struct rng rng;
};

/* Fills *a from the validated parameters Scene:arrangement, SPH:kernel,
 * SPH:resolution_eta and Scene:perturbation, with random numbers seeded by
 * seed.  Returns 0, or -1 with e set for an unknown kernel name. */
int scene_arrangement(const struct params *p, uint64_t seed,
                      struct arrangement *a, struct sph_error *e);

/* Appends n[0] x n[1] x n[2] particles on the lattice filling the region
 * [lo, lo + size), each at its cell's centre moved by up to +-perturbation
 * lattice spacings per axis (uniformly), with mass m and h = eta x spacing.
 * Grows out->parts; returns -1 (with e set) when out of memory. */
int lattice_append(struct scene_particles *out, const double lo[3],
                   const double size[3], const int n[3], double m,
                   double eta, double perturbation, struct rng *r,
                   struct sph_error *e);

/* Appends n[0] x n[1] x n[2] particles of mass m filling the region
 * [lo, lo + size) as *a says: the lattice of lattice_append, or a glass of
 * as many particles relaxed in the region made periodic (so regions side
 * by side meet without a gap or a crowd) and then perturbed like the
 * lattice; h = a->eta x (volume / particles)^(1/3).  Returns -1 with e set
 * when out of memory or when the region is too thin for a glass with this
 * kernel (glass_fill). */
int region_append(struct scene_particles *out, const double lo[3],
                  const double size[3], const int n[3], double m,
                  struct arrangement *a, struct sph_error *e);

#endif
