/* softening.h - Newton's law with a compact softening kernel.
 *
 * Each particle's mass is spread as a Wendland C2 profile (Wendland 1995)
 * of radius H = 3 epsilon, where epsilon is the Plummer-equivalent
 * softening: the potential at the centre, -G m / epsilon, is a Plummer
 * sphere's of scale epsilon (the convention of SWIFT, Schaller et al. 2024).
 * With u = r / H < 1 the enclosed mass fraction of
 * rho(u) = 21 / (2 pi H^3) (1 - u)^4 (1 + 4u) is
 *
 *   M(u) = 14u^3 - 84u^5 + 140u^6 - 90u^7 + 21u^8,
 *
 * so a point at distance r feels a = -G m r_vec / H^3 f(u) with
 * f(u) = M(u)/u^3 = 14 - 84u^2 + 140u^3 - 90u^4 + 21u^5, and the potential
 * phi = -G m / H p(u), p(u) = 3 - 7u^2 + 21u^4 - 28u^5 + 15u^6 - 3u^7
 * (p' = -u f(u), p(1) = 1); beyond u = 1 both are Newton's exactly.  When
 * two particles of different softenings meet, the larger H is used (so the
 * pair force stays symmetric and momentum is conserved). */
#ifndef SWIFTSPH_SOFTENING_H
#define SWIFTSPH_SOFTENING_H

#include <math.h>

/* The support H of a particle whose Plummer-equivalent softening is eps. */
static inline double softening_support(double eps) { return 3.0 * eps; }

/* For a pair at squared distance r2 whose softened support is H (> 0):
 * *f_over_r3 such that the acceleration of the first is
 * -G m_second * f_over_r3 * (x_first - x_second), and *phi_per_mass such
 * that its potential is -G m_second * phi_per_mass (1/r beyond H). */
static inline void softening_pair(double r2, double H, double *f_over_r3,
                                  double *phi_per_mass) {
  if (r2 >= H * H) {
    const double r_inv = 1.0 / sqrt(r2);
    *f_over_r3 = r_inv * r_inv * r_inv;
    *phi_per_mass = r_inv;
    return;
  }
  const double H_inv = 1.0 / H, u = sqrt(r2) * H_inv, u2 = u * u;
  const double f = 14.0 + u2 * (-84.0 + u * (140.0 + u * (-90.0 + 21.0 * u)));
  const double p = 3.0 + u2 * (-7.0 + u2 * (21.0 + u * (-28.0 + u * (15.0 - 3.0 * u))));
  *f_over_r3 = f * H_inv * H_inv * H_inv;
  *phi_per_mass = p * H_inv;
}

#endif
