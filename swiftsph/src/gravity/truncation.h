/* truncation.h - the split of Newton's force between tree and mesh.
 *
 * In a periodic box the potential of a point mass is split with a Gaussian
 * (Hernquist, Bouchet & Suto 1991; Springel 2005, GADGET-2): the tree
 * sums the short-range part
 *
 *   phi_s(r) = -G m erfc(r / (2 r_s)) / r,
 *   a_s(r)   = -G m r_vec / r^3 [erfc(x) + (2x / sqrt(pi)) exp(-x^2)],
 *              x = r / (2 r_s),
 *
 * and the mesh the long-range rest, whose Fourier transform is the
 * Newtonian Green's function times exp(-k^2 r_s^2)
 * (phi_l(k) = -4 pi G rho(k) exp(-k^2 r_s^2) / k^2).  The factors below
 * multiply the Newtonian (or softened) potential and force; beyond
 * r_cut_max r_s the tree adds nothing (erfc(2.25) = 1.5e-3). */
#ifndef SWIFTSPH_TRUNCATION_H
#define SWIFTSPH_TRUNCATION_H

#include <math.h>

/* The factors of the short-range potential and force at distance r. */
static inline void truncation_factors(double r, double r_s, double *pot,
                                      double *force) {
  const double x = 0.5 * r / r_s;
  const double e = erfc(x);
  *pot = e;
  *force = e + 1.1283791670955126 * x * exp(-x * x); /* 2 / sqrt(pi) */
}

/* The long-range filter of the mesh at wave number k. */
static inline double truncation_mesh_filter(double k, double r_s) {
  return exp(-k * k * r_s * r_s);
}

#endif
