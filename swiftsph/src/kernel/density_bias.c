/* density_bias.c - the measured density bias of every kernel (kernel.h).
 *
 * eps(eta) below is what the command
 *     tests/swiftsph/test_glass --table
 * prints: the mean of (rho_i - 1) / (m W(0, h_i)) over a 16^3 glass of
 * unit density relaxed with that kernel and eta (scenes/glass.c), each h_i
 * solved from the neighbour-number equation as the ghost solves it.
 * Three seeds give eps within 1% of each other (Wendland C2 at 1.4: 0.0450,
 * 0.0454, 0.0450); test_glass re-measures three entries and fails when
 * they drift.  The B-splines barely over-count above eta 1.2 (|rho - 1| <
 * 2e-3); the Wendland functions do, by 1.6% for C2 at 1.2348 and 0.76% at
 * 1.4 (the bias and the form of the correction: Dehnen & Aly 2012,
 * sec. 2.5). */
#include "kernel/kernel.h"

static const double etas[] = {1.0, 1.1, 1.2, 1.2348, 1.4, 1.6, 1.8, 2.0, 2.4, 3.0};
#define POINTS ((int)(sizeof etas / sizeof etas[0]))

/* eps at etas[], rows in enum kernel_type order (1.2348, the default and
 * SWIFT's, measured rather than interpolated: eps changes fast there) */
static const double eps[][POINTS] = {
    [KERNEL_CUBIC_SPLINE] = {0.19002, 0.02035, -0.00140, -0.00161, -0.00439,
                             -0.00500, -0.00421, -0.00244, 0.00115, 0.00603},
    [KERNEL_QUARTIC_SPLINE] = {0.19930, 0.03211, 0.00485, 0.00390, 0.00129,
                               0.00149, 0.00183, 0.00240, 0.00440, 0.00732},
    [KERNEL_QUINTIC_SPLINE] = {0.21027, 0.04233, 0.00664, 0.00539, 0.00267,
                               0.00292, 0.00328, 0.00374, 0.00579, 0.00877},
    [KERNEL_WENDLAND_C2] = {0.25737, 0.09273, 0.06968, 0.06420, 0.04504,
                            0.03498, 0.03002, 0.02849, 0.03109, 0.03970},
    [KERNEL_WENDLAND_C4] = {0.23376, 0.05830, 0.03153, 0.02827, 0.01826,
                            0.01444, 0.01349, 0.01379, 0.01659, 0.02198},
    [KERNEL_WENDLAND_C6] = {0.22883, 0.05846, 0.02016, 0.01755, 0.01044,
                            0.00882, 0.00865, 0.00906, 0.01145, 0.01562},
};

const double *kernel_density_bias_etas(int *count) {
  *count = POINTS;
  return etas;
}

double kernel_density_bias(const struct kernel *k, double eta) {
  const double *row = eps[k->type];
  if (eta <= etas[0]) return row[0];
  for (int i = 1; i < POINTS; i++)
    if (eta <= etas[i]) {
      double t = (eta - etas[i - 1]) / (etas[i] - etas[i - 1]);
      return row[i - 1] + t * (row[i] - row[i - 1]);
    }
  return row[POINTS - 1];
}
