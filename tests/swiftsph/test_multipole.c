/* test_multipole.c - the FMM's operators against analytic values and
 * direct summation.
 *
 * What and why: every operator of gravity/multipole.h is checked on its
 * own, so that a failure names the operator.  Analytic: the multipoles of a
 * point mass, a symmetric pair and a uniform lattice cube.  Exact
 * identities (to rounding): M2M equals P2M of the union, L2L is an exact
 * re-expansion of a polynomial, the mutual M2L conserves momentum.
 * Truncation errors: M2P and M2L+L2P against direct sums over random
 * clouds, bounded by the classic multipole remainder (Greengard 1987;
 * Dehnen 2002): for a source of radius rho seen at distance r the relative
 * error of an order-p expansion is below C (rho / r)^(p+1) with
 * C = (p + 2) (r / (r - rho))^2 for the acceleration (one derivative more
 * than the potential's r / (r - rho)).  The derivative tensors of the
 * truncated kernel are checked against finite differences of the order
 * below, and the P2P loops against softening.h and truncation.h summed in
 * double precision, with and without a cut-off that leaves most pairs out
 * (the periodic tree's r_cut_max r_s).  Prints each measured error next to
 * its bound. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gravity/multipole.h"
#include "gravity/softening.h"
#include "gravity/truncation.h"
#include "check_support.h"

enum { P = GRAVITY_ORDER };

static double norm3(const double v[3]) {
  return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* n active gparts uniform in a sphere of radius `radius` about centre. */
static void make_cloud(struct gpart *g, int n, const double centre[3],
                       double radius, double eps) {
  memset(g, 0, (size_t)n * sizeof *g);
  for (int i = 0; i < n; i++) {
    double x[3];
    do
      for (int k = 0; k < 3; k++) x[k] = check_uniform(-1.0, 1.0);
    while (norm3(x) > 1.0);
    for (int k = 0; k < 3; k++) g[i].x[k] = centre[k] + radius * x[k];
    g[i].mass = (float)check_uniform(0.5, 1.5);
    g[i].epsilon = (float)eps;
    g[i].id = i;
  }
}

/* The exact field at x of the gparts (Newton's 1/r beyond any softening;
 * with r_s > 0 the truncated kernel): grad psi and -psi. */
static void direct_field(const struct gpart *g, int n, const double x[3],
                         double r_s, double a[3], double *pot) {
  a[0] = a[1] = a[2] = *pot = 0.0;
  for (int i = 0; i < n; i++) {
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = x[k] - g[i].x[k];
    const double r = norm3(d);
    double fp = 1.0, ff = 1.0;
    if (r_s > 0.0) truncation_factors(r, r_s, &fp, &ff);
    for (int k = 0; k < 3; k++) a[k] -= g[i].mass * ff * d[k] / (r * r * r);
    *pot -= g[i].mass * fp / r;
  }
}

static double rel_diff3(const double a[3], const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return norm3(d) / norm3(b);
}

/* The measured order of convergence between two distance ratios must be
 * at least p + 1/2 (p + 1 in theory; the half order allows for the
 * random clouds' next-order terms). */
static void check_order(const char *what, double err_near, double x_near,
                        double err_far, double x_far) {
  const double order = log(err_near / err_far) / log(x_far / x_near);
  printf("%-52s %.2f  (at least %.2f) %s\n", what, order, P + 0.5,
         order >= P + 0.5 ? "ok" : "FAIL");
  if (order < P + 0.5) check_failures++;
}

static double remainder_bound(double x /* r / rho */) {
  const double c = x / (x - 1.0);
  return (P + 2) * c * c * pow(1.0 / x, P + 1);
}

static void test_point_mass(void) {
  struct gpart g;
  const double at[3] = {0.3, -0.2, 0.7}, centre[3] = {0, 0, 0};
  make_cloud(&g, 1, at, 0.0, 0.01);
  struct gravity_multipole m;
  gravity_p2m(&m, &g, 1, centre);
  double err = fabs(m.M[0] - g.mass) / g.mass + fabs(m.r_max);
  for (int k = 0; k < 3; k++) err += fabs(m.com[k] - at[k]);
  for (int i = 1; i < GRAVITY_NR_MOMENTS; i++) err += fabs(m.M[i]);
  for (int n = 1; n <= P; n++) err += fabs(m.power[n]);
  err += fabs(m.H_max - 0.03) / 0.03;
  check_below("P2M point mass: moments, com, r_max, power", err, 1e-6);
}

static void test_symmetric_pair(void) {
  struct gpart g[2];
  const double d = 0.4, centre[3] = {0, 0, 0};
  memset(g, 0, sizeof g);
  g[0].x[0] = d;
  g[1].x[0] = -d;
  g[0].mass = g[1].mass = 2.f;
  struct gravity_multipole m;
  gravity_p2m(&m, g, 2, centre);
  /* M_(2,0,0) = 2 m d^2 / 2!, M_(4,0,0) = 2 m d^4 / 4!, all else 0 but M_0;
   * the order-2 tensor is diag(2 m d^2, 0, 0), its norm 2 m d^2. */
  double err = fabs(m.M[0] - 4.0) + fabs(m.r_max - d) + norm3(m.com);
  for (int i = 1; i < GRAVITY_NR_MOMENTS; i++) {
    double want = 0.0;
    if (i == gravity_index(2, 0, 0)) want = 2.0 * d * d;
    if (i == gravity_index(4, 0, 0)) want = 4.0 * pow(d, 4) / 24.0;
    err += fabs(m.M[i] - want);
  }
  err += fabs(m.power[2] - 4.0 * d * d) + fabs(m.power[4] - 4.0 * pow(d, 4));
  check_below("P2M symmetric pair: analytic moments and power", err, 1e-12);
}

static void test_lattice_cube(void) {
  enum { N = 4 };
  struct gpart g[N * N * N];
  const double h = 0.1, centre[3] = {0, 0, 0};
  memset(g, 0, sizeof g);
  for (int i = 0, l = 0; i < N; i++)
    for (int j = 0; j < N; j++)
      for (int k = 0; k < N; k++, l++) {
        g[l].x[0] = (i - 0.5 * (N - 1)) * h;
        g[l].x[1] = (j - 0.5 * (N - 1)) * h;
        g[l].x[2] = (k - 0.5 * (N - 1)) * h;
        g[l].mass = 1.f;
      }
  struct gravity_multipole m;
  gravity_p2m(&m, g, N * N * N, centre);
  /* 1D lattice sums: sum x^2 = h^2 N (N^2-1) / 12,
   * sum x^4 = h^4 N (N^2-1)(3N^2-7) / 240. */
  const double s2 = h * h * N * (N * N - 1) / 12.0;
  const double s4 = pow(h, 4) * N * (N * N - 1) * (3.0 * N * N - 7) / 240.0;
  double err = fabs(m.M[0] - N * N * N) + norm3(m.com);
  for (int n = 1, i = 1; n <= P; n++)
    for (int s = 0; s <= n; s++)
      for (int c = 0; c <= s; c++, i++) {
        const int e[3] = {n - s, s - c, c};
        double want = N * N * N; /* product of the 1D sums over N */
        for (int k = 0; k < 3; k++) {
          const double sum = e[k] == 0 ? N : e[k] == 2 ? s2 : e[k] == 4 ? s4 : 0.0;
          want *= sum / N;
        }
        const double fact[5] = {1, 1, 2, 6, 24};
        want /= fact[e[0]] * fact[e[1]] * fact[e[2]];
        err += fabs(m.M[i] - want);
      }
  err += fabs(m.r_max - sqrt(3.0) * 1.5 * h);
  check_below("P2M lattice cube 4^3: analytic moments, r_max", err, 1e-12);
}

static void test_m2m(void) {
  enum { N = 100 };
  struct gpart g[2 * N];
  const double c1[3] = {0.2, 0.1, -0.1}, c2[3] = {-0.3, 0.25, 0.2},
               centre[3] = {0, 0, 0};
  make_cloud(g, N, c1, 0.2, 0.01);
  make_cloud(g + N, N, c2, 0.15, 0.02);
  struct gravity_multipole m1, m2, parent, whole;
  gravity_p2m(&m1, g, N, centre);
  gravity_p2m(&m2, g + N, N, centre);
  const struct gravity_multipole *children[2] = {&m1, &m2};
  gravity_m2m(&parent, children, 2, centre);
  gravity_p2m(&whole, g, 2 * N, centre);
  double err = 0.0;
  for (int n = 0, i = 0; n <= P; n++)
    for (int j = 0; j < (n + 1) * (n + 2) / 2; j++, i++)
      err = fmax(err, fabs(parent.M[i] - whole.M[i]) /
                          (whole.M[0] * pow(whole.r_max, n)));
  for (int k = 0; k < 3; k++) err = fmax(err, fabs(parent.com[k] - whole.com[k]));
  /* rounding of sums of 200 terms in double */
  check_below("M2M = P2M of the union (scaled moments)", err, 1e-12);
  /* The powers through M2M are the binomial bound of the shifted absolute
   * moments: never below the union's exact ones (rounding allowed), never
   * above the crude mass r_max^n. */
  double below = 0.0, above = 0.0;
  for (int n = 0; n <= P; n++) {
    below = fmax(below, (whole.power[n] - parent.power[n]) / whole.power[n]);
    above = fmax(above, parent.power[n] / (parent.M[0] * pow(parent.r_max, n)) - 1.0);
  }
  check_below("M2M powers >= the union's exact powers", below, 1e-12);
  check_below("M2M powers <= mass r_max^n", above, 1e-12);
  check_below("M2M r_max bound - exact r_max >= 0", whole.r_max - parent.r_max, 0.0);
  check_below("M2M H_max", fabs(parent.H_max - 0.06), 1e-8);
}

/* The expansion's convergence ratio: rho / r for Newton's kernel; the
 * truncated kernel's Gaussian factor exp(-r^2 / 4 r_s^2) changes by
 * e-fold over the source when r rho / (2 r_s^2) ~ 1, the larger ratio. */
static double convergence_ratio(double rho, double r, double r_s) {
  const double q = rho / r;
  if (r_s <= 0.0) return q;
  const double q_gauss = r * rho / (2.0 * r_s * r_s);
  return q > q_gauss ? q : q_gauss;
}

static void test_m2p(double r_s, const char *label) {
  enum { N = 200 };
  struct gpart g[N];
  const double centre[3] = {0.1, -0.2, 0.05}, rho = 0.5;
  make_cloud(g, N, centre, rho, 0.001);
  struct gravity_multipole m;
  gravity_p2m(&m, g, N, centre);
  const double ratios[3] = {2.5, 5.0, 10.0};
  double errors[3];
  for (int q = 0; q < 3; q++) {
    const double r = ratios[q] * m.r_max;
    double worst = 0.0, worst_pot = 0.0;
    for (int t = 0; t < 20; t++) {
      double dir[3];
      for (int k = 0; k < 3; k++) dir[k] = check_uniform(-1.0, 1.0);
      const double len = norm3(dir);
      double R[3], x[3], a[3], pot, a_ref[3], pot_ref;
      for (int k = 0; k < 3; k++) {
        R[k] = r * dir[k] / len;
        x[k] = m.com[k] + R[k];
      }
      gravity_m2p(&m, R, r_s, a, &pot);
      direct_field(g, N, x, r_s, a_ref, &pot_ref);
      worst = fmax(worst, rel_diff3(a, a_ref));
      worst_pot = fmax(worst_pot, fabs(pot - pot_ref) / fabs(pot_ref));
    }
    char what[96];
    const double bound = remainder_bound(1.0 / convergence_ratio(m.r_max, r, r_s));
    snprintf(what, sizeof what, "M2P %s r/rho=%.1f: max rel |da|", label, ratios[q]);
    check_below(what, worst, bound);
    snprintf(what, sizeof what, "M2P %s r/rho=%.1f: max rel |dphi|", label, ratios[q]);
    check_below(what, worst_pot, bound);
    errors[q] = worst;
  }
  if (r_s <= 0.0)
    check_order("M2P Newton: order of convergence of |da|", errors[1],
                ratios[1], errors[2], ratios[2]);
}

/* M2L (mutual) then L2P at the particles of both clouds against the
 * direct sums, and the total force of one on the other. */
static void test_m2l_l2p(void) {
  enum { N = 150 };
  struct gpart ga[N], gb[N];
  const double za[3] = {0, 0, 0}, rho = 0.3;
  const double ratios[3] = {3.0, 5.0, 10.0};
  double errors[3], xs[3];
  for (int q = 0; q < 3; q++) {
    const double dist = ratios[q] * 2.0 * rho;
    const double zb[3] = {dist * 0.6, -dist * 0.48, dist * 0.64};
    make_cloud(ga, N, za, rho, 0.001);
    make_cloud(gb, N, zb, rho, 0.001);
    struct gravity_multipole ma, mb;
    gravity_p2m(&ma, ga, N, za);
    gravity_p2m(&mb, gb, N, zb);
    struct gravity_local la = {.touched = 0}, lb = {.touched = 0};
    double R[3];
    for (int k = 0; k < 3; k++) R[k] = ma.com[k] - mb.com[k];
    gravity_m2l_mutual(&la, &ma, &lb, &mb, R, 0.0);
    const double x = norm3(R) / (ma.r_max + mb.r_max);
    double worst = 0.0, f_total[3] = {0, 0, 0}, f_scale = 0.0;
    for (int side = 0; side < 2; side++) {
      const struct gpart *sink = side ? gb : ga, *src = side ? ga : gb;
      const struct gravity_multipole *ms = side ? &mb : &ma;
      const struct gravity_local *l = side ? &lb : &la;
      for (int i = 0; i < N; i++) {
        double y[3], a[3], pot, a_ref[3], pot_ref;
        for (int k = 0; k < 3; k++) y[k] = sink[i].x[k] - ms->com[k];
        gravity_l2p(l, y, a, &pot);
        direct_field(src, N, sink[i].x, 0.0, a_ref, &pot_ref);
        worst = fmax(worst, rel_diff3(a, a_ref));
        worst = fmax(worst, fabs(pot - pot_ref) / fabs(pot_ref));
        for (int k = 0; k < 3; k++) f_total[k] += sink[i].mass * a[k];
        f_scale += sink[i].mass * norm3(a);
      }
    }
    char what[96];
    snprintf(what, sizeof what, "M2L+L2P r/(rho_a+rho_b)=%.1f: max rel err", x);
    check_below(what, worst, remainder_bound(x));
    /* The mutual M2L sums the same terms for both sides: the forces
     * cancel to double rounding (~1e-16 times a few hundred terms). */
    snprintf(what, sizeof what, "M2L mutual r/rho=%.1f: |sum m a| / sum m|a|", x);
    check_below(what, norm3(f_total) / f_scale, 1e-12);
    errors[q] = worst;
    xs[q] = x;
  }
  check_order("M2L+L2P: order of convergence", errors[1], xs[1], errors[2],
              xs[2]);
}

/* L2L re-expands a polynomial exactly: L2P from the shifted field equals
 * L2P from the original at the same points. */
static void test_l2l(void) {
  enum { N = 100 };
  struct gpart g[N];
  const double zs[3] = {3.0, 1.0, -2.0}, zero[3] = {0, 0, 0};
  make_cloud(g, N, zs, 0.3, 0.001);
  struct gravity_multipole m;
  gravity_p2m(&m, g, N, zs);
  struct gravity_local parent = {.touched = 0}, child = {.touched = 0};
  const double zp[3] = {0, 0, 0}, zc[3] = {0.1, -0.15, 0.12};
  double R[3], d[3];
  for (int k = 0; k < 3; k++) {
    R[k] = zp[k] - m.com[k];
    d[k] = zc[k] - zp[k];
  }
  gravity_m2l(&parent, &m, R, 0.0);
  gravity_l2l(&child, &parent, d);
  double worst = 0.0;
  for (int t = 0; t < 20; t++) {
    double yc[3], yp[3], ac[3], ap[3], pc, pp;
    for (int k = 0; k < 3; k++) {
      yc[k] = check_uniform(-0.2, 0.2);
      yp[k] = yc[k] + d[k];
    }
    gravity_l2p(&child, yc, ac, &pc);
    gravity_l2p(&parent, yp, ap, &pp);
    worst = fmax(worst, rel_diff3(ac, ap));
    worst = fmax(worst, fabs(pc - pp) / fabs(pp));
  }
  struct gravity_local empty = {.touched = 0}, untouched = {.touched = 0};
  gravity_l2l(&untouched, &empty, d);
  check_below("L2L exact re-expansion (rel diff of L2P)", worst, 1e-12);
  check_below("L2L of an untouched field leaves the child untouched",
        untouched.touched, 0);
  (void)zero;
}

/* D_{n+e_j}(R) against central differences of D_n, h = 1e-4 |R|: the
 * difference error is ~ h^2 D_{n+3e_j} / 6, about 1e-8 relative. */
static void test_derivatives(double r_s, const char *label) {
  const double R[3] = {0.7, -0.4, 0.5}, r = norm3(R), h = 1e-4 * r;
  double D[GRAVITY_NR_FIELD];
  gravity_derivatives(R, r_s, D);
  double worst = 0.0;
  for (int j = 0; j < 3; j++) {
    double Rp[3] = {R[0], R[1], R[2]}, Rm[3] = {R[0], R[1], R[2]};
    Rp[j] += h;
    Rm[j] -= h;
    double Dp[GRAVITY_NR_FIELD], Dm[GRAVITY_NR_FIELD];
    gravity_derivatives(Rp, r_s, Dp);
    gravity_derivatives(Rm, r_s, Dm);
    for (int n = 0; n <= P; n++)
      for (int s = 0; s <= n; s++)
        for (int c = 0; c <= s; c++) {
          int e[3] = {n - s, s - c, c};
          const int i = gravity_index(e[0], e[1], e[2]);
          e[j]++;
          const int up = gravity_index(e[0], e[1], e[2]);
          const double fd = (Dp[i] - Dm[i]) / (2.0 * h);
          /* scale of order-(n+1) derivatives: (2n+1)!! / r^(n+2) */
          double scale = 1.0 / pow(r, n + 2);
          for (int q = 1; q <= n + 1; q++) scale *= 2 * q - 1;
          worst = fmax(worst, fabs(fd - D[up]) / scale);
        }
  }
  char what[96];
  snprintf(what, sizeof what, "D tensors %s vs finite differences", label);
  check_below(what, worst, 1e-6);
  /* order 0 and 1 against truncation.h (Newton: factors 1) */
  double fp = 1.0, ff = 1.0;
  if (r_s > 0.0) truncation_factors(r, r_s, &fp, &ff);
  double err = fabs(D[0] - fp / r) * r;
  for (int k = 0; k < 3; k++) err += fabs(D[1 + k] + ff * R[k] / (r * r * r)) * r * r;
  snprintf(what, sizeof what, "D_0, D_1 %s vs truncation.h", label);
  check_below(what, err, 1e-14);
}

/* Double-precision P2P of softening.h over all pairs (nearest image not
 * needed: the test clouds are compact), H = max of the pair; r_cut > 0:
 * only the pairs closer than r_cut.  Returns 1 when some pair lies within
 * 1e-5 (relative) of r_cut: the float kernel may then decide either way. */
static int direct_softened(const struct gpart *g, int n, int i, double r_s,
                           double r_cut, double a[3], double *pot) {
  int edge = 0;
  a[0] = a[1] = a[2] = *pot = 0.0;
  for (int j = 0; j < n; j++) {
    if (j == i) continue;
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = g[i].x[k] - g[j].x[k];
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (r_cut > 0.0 && fabs(sqrt(r2) - r_cut) < 1e-5 * r_cut) edge = 1;
    if (r_cut > 0.0 && r2 >= r_cut * r_cut) continue;
    const double H = fmax(softening_support(g[i].epsilon),
                          softening_support(g[j].epsilon));
    double f, phi, fp = 1.0, ff = 1.0;
    softening_pair(r2, H, &f, &phi);
    if (r_s > 0.0) truncation_factors(sqrt(r2), r_s, &fp, &ff);
    for (int k = 0; k < 3; k++) a[k] -= g[j].mass * f * ff * d[k];
    *pot -= g[j].mass * phi * fp;
  }
  return edge;
}

/* r_cut > 0: the cut-off's sorted windows and skipped rows (a cloud of
 * radius 0.2 against r_cut 0.12 leaves out most pairs) must give the sum
 * over the pairs within r_cut. */
static void test_p2p(double r_s, double r_cut, int whole, const char *label) {
  enum { N = 700 }; /* more than one block of the kernel's buffers */
  struct gpart g[N];
  const double centre[3] = {0.5, 0.5, 0.5};
  make_cloud(g, N, centre, 0.2, 0.0);
  const integertime_t now = 8;
  for (int i = 0; i < N; i++) {
    g[i].epsilon = (float)check_uniform(0.005, 0.03); /* many pairs inside H */
    g[i].ti_end = i % 5 ? now : now + 4;        /* every fifth inactive */
  }
  const double G = 2.5, shift[3] = {0.0, 0.0, 0.0};
  /* all pairs: the first 300 as one slice (self), the rest as a pair;
   * with a cut-off also once as one self call of two blocks (512 + 188) */
  if (whole) {
    gravity_p2p_self(G, r_s, r_cut, g, N, now);
  } else {
    gravity_p2p_self(G, r_s, r_cut, g, 300, now);
    gravity_p2p_self(G, r_s, r_cut, g + 300, N - 300, now);
    gravity_p2p_pair(G, r_s, r_cut, g, 300, g + 300, N - 300, shift, now);
  }
  double worst = 0.0, untouched = 0.0;
  for (int i = 0; i < N; i++) {
    if (!gpart_is_active(&g[i], now)) {
      untouched += fabs(g[i].a_grav[0]) + fabs(g[i].potential);
      continue;
    }
    double a_ref[3], pot_ref, a[3];
    if (direct_softened(g, N, i, r_s, r_cut, a_ref, &pot_ref)) continue;
    for (int k = 0; k < 3; k++) a[k] = g[i].a_grav[k] / G;
    worst = fmax(worst, rel_diff3(a, a_ref));
    worst = fmax(worst, fabs(g[i].potential / G - pot_ref) / fabs(pot_ref));
  }
  char what[96];
  /* float kernel: ~1e-7 per term, sums of 700 terms of mixed sign */
  snprintf(what, sizeof what, "P2P %s vs softening.h (max rel err)", label);
  check_below(what, worst, 2e-5);
  snprintf(what, sizeof what, "P2P %s: inactive gparts receive nothing", label);
  check_below(what, untouched, 0.0);
}

/* All active: the mutual loops conserve momentum to float rounding, also
 * with truncated kernels and a cut-off that leaves pairs out (each pair is
 * kept or dropped for both sides). */
static void test_p2p_momentum(double r_s, double r_cut, const char *label) {
  enum { N = 600 };
  struct gpart g[N];
  const double centre[3] = {0, 0, 0}, shift[3] = {1.0, 0.0, 0.0};
  make_cloud(g, N, centre, 0.3, 0.02);
  gravity_p2p_self(1.0, r_s, r_cut, g, N / 2, 0);
  gravity_p2p_pair(1.0, r_s, r_cut, g, N / 2, g + N / 2, N / 2, shift, 0);
  double p[3] = {0, 0, 0}, scale = 0.0;
  for (int i = 0; i < N; i++) {
    for (int k = 0; k < 3; k++) p[k] += g[i].mass * (double)g[i].a_grav[k];
    scale += g[i].mass * sqrt((double)g[i].a_grav[0] * g[i].a_grav[0] +
                              (double)g[i].a_grav[1] * g[i].a_grav[1] +
                              (double)g[i].a_grav[2] * g[i].a_grav[2]);
  }
  /* float accumulations: ~1e-7 relative per sum */
  char what[96];
  snprintf(what, sizeof what, "P2P mutual %s: |sum m a| / sum m|a|", label);
  check_below(what, norm3(p) / scale, 1e-6);
}

static void test_mac(void) {
  struct gravity_props gp = {.G = 1.0, .mac = GRAVITY_MAC_GEOMETRIC,
                             .theta_cr = 0.5, .epsilon_fmm = 1e-3};
  struct gravity_tensors A, B;
  memset(&A, 0, sizeof A);
  memset(&B, 0, sizeof B);
  A.m.r_max = B.m.r_max = 1.0;
  A.m.M[0] = B.m.M[0] = 1.0;
  int wrong = 0;
  wrong += gravity_mac_accept(&gp, &A, &B, 3.9 * 3.9);   /* 2 > 0.5 * 3.9 */
  wrong += !gravity_mac_accept(&gp, &A, &B, 4.1 * 4.1);  /* 2 < 0.5 * 4.1 */
  A.m.H_max = 3.0;                                        /* softened */
  wrong += gravity_mac_accept(&gp, &A, &B, 4.9 * 4.9);
  wrong += !gravity_mac_accept(&gp, &A, &B, 5.1 * 5.1);
  /* adaptive: E = 8 * 1 / 2 * (P_A^0 P_B^4 + P_A^4 P_B^0) / M / r^6 =
   * 8 / r^6 against eps * a_min */
  gp.mac = GRAVITY_MAC_ADAPTIVE;
  A.m.H_max = 0.0;
  A.m.power[0] = B.m.power[0] = 1.0;
  A.m.power[P] = B.m.power[P] = 1.0;
  A.a_prev_min = B.a_prev_min = 1.0;
  const double r_edge = pow(8.0 / 1e-3, 1.0 / 6.0); /* 4.47: E = eps a */
  wrong += gravity_mac_accept(&gp, &A, &B, pow(0.99 * r_edge, 2));
  wrong += !gravity_mac_accept(&gp, &A, &B, pow(1.01 * r_edge, 2));
  B.a_prev_min = 0.f; /* first step: geometric, 2 > 0.4 * 4.51 */
  gp.theta_cr = 0.4;
  wrong += gravity_mac_accept(&gp, &A, &B, pow(1.01 * r_edge, 2));
  check_below("MAC geometric, softening and adaptive edges (wrong)", wrong, 0);
}

int main(void) {
  srand(12345);
  test_point_mass();
  test_symmetric_pair();
  test_lattice_cube();
  test_m2m();
  test_m2p(0.0, "Newton");
  /* r up to 5 = 2.5 r_s: the tree's truncated M2L stop at 4.5 r_s */
  test_m2p(2.0, "erfc r_s=2");
  test_m2l_l2p();
  test_l2l();
  test_derivatives(0.0, "Newton");
  test_derivatives(0.4, "erfc r_s=0.4");
  test_p2p(0.0, 0.0, 0, "Newton");
  test_p2p(0.1, 0.0, 0, "truncated r_s=0.1");
  test_p2p(0.1, 0.12, 0, "truncated, cut 0.12");
  test_p2p(0.03, 0.06, 0, "truncated, cut 0.06");
  test_p2p(0.03, 0.06, 1, "truncated, cut 0.06, one self");
  test_p2p_momentum(0.0, 0.0, "Newton");
  test_p2p_momentum(0.05, 0.15, "cut 0.15");
  test_mac();
  printf("%d failure(s)\n", check_failures);
  return check_status();
}
