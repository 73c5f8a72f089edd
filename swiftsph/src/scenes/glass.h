/* glass.h - glass-like particle arrangements for the built-in scenes.
 *
 * A cubic lattice is a poor initial arrangement for SPH tests: it is an
 * unstable equilibrium that reorders itself under shear, and when a flow
 * stretches it along one axis the kernel-gradient sums that set the
 * pressure force are biased (swiftsph/analysis/lattice_gradient.py), an
 * error that does not fall with resolution.  A glass has no preferred
 * direction.  It is made in the spirit of Diehl et al. (2015, PASA 32,
 * e048): the particles start at random and are moved, a fraction of a spacing at a
 * time, down the gradient of their SPH number density, computed with the
 * run's own kernel and eta, until the density is flat; the result is then
 * close to an equilibrium of the SPH pressure force of that kernel.
 * docs/swiftsph/scenes.md gives the measurements. */
#ifndef SWIFTSPH_GLASS_H
#define SWIFTSPH_GLASS_H

#include <stddef.h>

#include "error.h"
#include "kernel/kernel.h"
#include "scenes/placement.h"

/* Fills positions[3 * count] with a glass of count particles in the box
 * [0, size) that is periodic along every axis (so copies of it tile space
 * seamlessly), relaxed with kernel k at smoothing length eta x spacing,
 * where the spacing is (volume / count)^(1/3).  Random numbers come from r.
 *
 * When density_rms is not NULL it receives the relative rms scatter of the
 * particles' SPH number density in the final arrangement.
 *
 * Returns 0.  Returns -1 with e set, and positions unspecified, when count
 * is 0, when the kernel's support reaches further than half the box along
 * an axis (the box is too thin for the kernel: a particle would see its
 * own periodic copy), or when out of memory. */
int glass_fill(double *positions, size_t count, const double size[3],
               const struct kernel *k, double eta, struct rng *r,
               double *density_rms, struct sph_error *e);

#endif
