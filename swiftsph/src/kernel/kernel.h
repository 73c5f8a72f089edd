/* kernel.h - the SPH smoothing kernels, as tables of polynomial pieces.
 *
 * Six 3D kernels in the convention of Dehnen & Aly (2012, MNRAS 425, 1068):
 * the cubic, quartic and quintic B-splines (M4, M5, M6) and the Wendland
 * C2, C4 and C6 functions.  A particle's smoothing length h is set by its
 * volume, h = eta (m / rho)^(1/3); the kernel reaches out to the support
 * radius H = gamma h, where gamma is the kernel's ratio H/h with h twice the
 * kernel's standard deviation.  With u = r / H,
 *
 *     W(r, h) = w(u) / H^3,   dW/dr = (dw/du) / H^4,   w(u) = 0 for u >= 1,
 *
 * and w is normalised so that W integrates to 1 over space.
 *
 * The kernel is picked at run time (parameter SPH:kernel) but evaluating it
 * must not branch on which kernel it is.  So every kernel is stored the same
 * way: u in [0, 1) is cut into `intervals` pieces of equal width and w is a
 * polynomial of degree `degree` in the local coordinate t in [0, 1) of each
 * piece; kernel_eval() finds the piece by one multiplication and evaluates
 * the polynomial and its derivative by Horner's rule.  The table has one more
 * piece, all zeros, which u >= 1 falls into.  docs/swiftsph/kernels.md gives
 * the formulas and the reasons for the number of pieces. */
#ifndef SWIFTSPH_KERNEL_H
#define SWIFTSPH_KERNEL_H

#include "error.h"

enum kernel_type {
  KERNEL_CUBIC_SPLINE,
  KERNEL_QUARTIC_SPLINE,
  KERNEL_QUINTIC_SPLINE,
  KERNEL_WENDLAND_C2,
  KERNEL_WENDLAND_C4,
  KERNEL_WENDLAND_C6
};

/* The most pieces and the highest degree any kernel needs (the quartic
 * spline's five pieces, Wendland C6's degree 11). */
#define KERNEL_MAX_INTERVALS 5
#define KERNEL_MAX_DEGREE 11

struct kernel {
  enum kernel_type type;
  const char *name;  /* as accepted by kernel_from_name() */
  float gamma;       /* H / h */
  int intervals;     /* pieces of equal width 1/intervals in u */
  int degree;        /* of the polynomial on each piece */
  /* coeff[i][j] multiplies t^j on piece i, where u = (i + t) / intervals;
   * the normalisation is folded in.  Row `intervals` is zero. */
  float coeff[KERNEL_MAX_INTERVALS + 1][KERNEL_MAX_DEGREE + 1];
};

/* Fills *k with the kernel called `name`: one of "cubic_spline",
 * "quartic_spline", "quintic_spline", "wendland_c2", "wendland_c4",
 * "wendland_c6" (case matters).  Returns 0.  On an unknown or NULL name,
 * leaves *k untouched, fills e (if not NULL) with one line naming the value
 * and listing the valid names, and returns -1.  k must not be NULL. */
int kernel_from_name(const char *name, struct kernel *k, struct sph_error *e);

/* The valid kernel names separated by '|', for help texts and messages.
 * A static string; never NULL. */
const char *kernel_names(void);

/* The target number of neighbours (4 pi / 3) (gamma eta)^3, i.e. the mean
 * number of particles inside the support H of a kernel whose smoothing
 * length is h = eta (m / rho)^(1/3).  eta should be positive. */
double kernel_neighbour_number(const struct kernel *k, double eta);

/* The fraction eps of a particle's own contribution m W(0, h) by which the
 * SPH density sum over-estimates the density of a glass - the arrangement
 * that particles of a settled flow take - at this kernel and eta: rho_i =
 * sum_j m_j W(r_ij, h_i) is, on average, (1 + eps m W(0, h) / rho) times
 * the true density (Dehnen & Aly 2012, sec. 2.5).  Measured values
 * (kernel/density_bias.c) linearly interpolated in eta over 1 <= eta <= 3
 * and held constant beyond; 0.045 for Wendland C2 at eta 1.4, a density
 * excess of 0.76%. */
double kernel_density_bias(const struct kernel *k, double eta);

/* The etas at which that table is measured, ascending; *count of them. */
const double *kernel_density_bias_etas(int *count);

/* Sets *w = w(u) and *dw_du = dw/du at u = r / H >= 0.  Both are exactly 0
 * for u >= 1 (and for a NaN u).  u must not be negative: it is a distance
 * ratio, and a negative one would index before the table.  The self
 * contribution of a particle is w(0).  Costs one table look-up and `degree`
 * steps of Horner's rule, the same code for every kernel. */
static inline void kernel_eval(const struct kernel *k, float u, float *w,
                               float *dw_du) {
  /* A comparison, not fminf, which gcc and clang call out of line unless
   * math is -ffast-math; this becomes one min instruction.  A NaN u fails
   * `u < 1` and so lands in the zero row. */
  const float x = (u < 1.0f ? u : 1.0f) * (float)k->intervals;
  const int piece = (int)x;
  const float t = x - (float)piece;
  const float *c = k->coeff[piece];
  float value = c[k->degree];
  float slope = 0.0f;
  for (int j = k->degree - 1; j >= 0; j--) {
    slope = slope * t + value;
    value = value * t + c[j];
  }
  *w = value;
  *dw_du = slope * (float)k->intervals;
}

#endif
