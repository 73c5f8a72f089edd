/* ewald.h - the periodic correction to Newton's law in a cubic box.
 *
 * In a periodic cube of side L a unit mass at the origin has the potential
 * phi(x) = -G psi(x), where psi is the sum of 1/r over all images with the
 * mean density removed (Ewald 1921; as used for N-body codes by Hernquist,
 * Bouchet & Suto 1991, ApJS 75, 231):
 *
 *   psi(x) = sum_n erfc(alpha |x + nL|) / |x + nL|
 *          + (4 pi / L^3) sum_{k != 0} exp(-k^2 / (4 alpha^2)) / k^2 cos(k.x)
 *          - pi / (alpha^2 L^3),
 *
 * k = 2 pi h / L over integer vectors h; the last term makes psi's mean
 * over the box zero (the k = 0 mode the mesh also drops).  The code's
 * direct and tree sums use only the nearest image, 1/|x| with x in
 * [-L/2, L/2]^3, so what has to be added is the correction
 *
 *   c_phi(x) = psi(x) - 1/|x|,      c_a(x) = grad c_phi(x),
 *
 * both smooth over the whole cell: a source of mass m at separation x
 * (x = x_receiver - x_source, nearest image) adds  G m c_a(x)  to the
 * receiver's acceleration and  -G m c_phi(x)  to its potential.  c_phi(0)
 * is the interaction with one's own images, -2.8372975 / L (the Madelung
 * constant of a simple cubic lattice in a neutralising background), and
 * c_a ~ (4 pi / 3) x / L^3 near the origin: the pull of the removed mean.
 *
 * The correction depends only on x / L: c_phi(x) = c_phi_1(x / L) / L and
 * c_a(x) = c_a_1(x / L) / L^2 for the unit box's c_phi_1, c_a_1.  The table
 * holds those at the (N + 1)^3 nodes of a grid of spacing 1 / (2N) over the
 * octant [0, 1/2]^3 (c_phi_1 is even in each coordinate and c_a_1's
 * component d odd in x_d and even in the others, which gives the other
 * seven octants), less a part known in closed form - the seven images
 * nearest after the nearest one and the mean density's quadratic - that
 * ewald_correction adds back to the trilinear interpolation of the
 * smooth rest (ewald.c says why).  With the default N = 64 (8.8 MB) the
 * measured interpolation error is below 4e-5 / L^2 in c_a and 3.2e-6 / L in
 * c_phi, 15 and 35 times less than interpolating the correction itself;
 * docs/swiftsph/force_checks.md gives the measurements. */
#ifndef SWIFTSPH_EWALD_H
#define SWIFTSPH_EWALD_H

#include <stddef.h>

#include "error.h"

/* The default number of grid intervals over [0, 1/2] per axis. */
#define EWALD_DEFAULT_INTERVALS 64

struct ewald_table;

/* Tabulates the unit box's correction on a grid of `intervals` (>= 2,
 * <= 512) intervals per axis with `threads` (>= 1) pthreads, into a new
 * table *out.  Returns 0, or -1 with e filled (bad argument, out of memory,
 * a thread that could not start); *out is then NULL. */
int ewald_table_create(int intervals, int threads, struct ewald_table **out,
                       struct sph_error *e);

/* Frees a table from ewald_table_create (NULL is allowed). */
void ewald_table_free(struct ewald_table *table);

/* The table's memory in bytes (the struct and its nodes). */
size_t ewald_table_bytes(const struct ewald_table *table);

/* The correction for unit mass and G = 1 at the nearest-image separation
 * dx (each |dx[d]| <= L / 2; a component rounding beyond is clamped to the
 * face) in a periodic cube of side L: *phi_corr = c_phi(dx) and
 * a_corr = c_a(dx), so a source of mass m adds G m a_corr to the receiver's
 * acceleration and -G m *phi_corr to its potential. */
void ewald_correction(const struct ewald_table *table, const double dx[3],
                      double L, double a_corr[3], double *phi_corr);

#endif
