/* hard_scenes.h - the builders of the "hard cases" scenes: noh, gresho,
 * kelvin-helmholtz, square and high-mach-sod (scenes.c lists them with
 * their defaults; docs/swiftsph/scenes.md describes the set-ups).  Each has
 * the signature of struct scene's build. */
#ifndef SWIFTSPH_HARD_SCENES_H
#define SWIFTSPH_HARD_SCENES_H

#include "scenes/scenes.h"

/* The fewest particle layers in z of the slab scenes' coarsest lattice
 * (slab_layers in hard_scenes.c adds layers for wider kernels). */
#define SLAB_MIN_LAYERS 10

/* Side of the noh box: the gas inside r < 0.5 at t = 0.6 started inside
 * r < 1.1, and the box faces (where the periodic inflow diverges) are 1.2
 * from the centre, so that gas is untouched up to t = 0.6. */
#define NOH_BOX 2.4

int build_noh(const struct params *p, struct scene_particles *out,
              struct sph_error *e);
int build_gresho(const struct params *p, struct scene_particles *out,
                 struct sph_error *e);
int build_kelvin_helmholtz(const struct params *p, struct scene_particles *out,
                           struct sph_error *e);
int build_square(const struct params *p, struct scene_particles *out,
                 struct sph_error *e);
int build_high_mach_sod(const struct params *p, struct scene_particles *out,
                        struct sph_error *e);

#endif
