/* multipole.h - the Cartesian expansions of the fast multipole method.
 *
 * Why: the tree (gravity_tasks.h) replaces the forces between two distant
 * groups of particles by one interaction of their expansions, so that a
 * force loop costs O(N) instead of O(N^2).  The maths is Dehnen's
 * (Dehnen 2002, J. Comput. Phys. 179, 27; Dehnen 2014, Comput. Astrophys.
 * Cosmol. 1:1), in Cartesian multi-index notation; docs/swiftsph/gravity.md
 * derives every formula used here.
 *
 * Notation.  A multi-index n = (a, b, c) has order |n| = a + b + c,
 * n! = a! b! c! and y^n = y_x^a y_y^b y_z^c.  Arrays over all multi-indices
 * up to some order are stored graded: order by order, and within an order
 * by s = b + c, then c (gravity_index).  For a cell B with centre of mass
 * z_B the moments are
 *
 *   M_k = sum_i m_i (x_i - z_B)^k / k!,           |k| <= p = GRAVITY_ORDER,
 *
 * (so M_0 is the mass and the dipole M_{e_j} vanishes).  The field of a
 * sink cell A about its centre z_A is the Taylor polynomial
 *
 *   psi(z_A + y) = sum_n L_n y^n / n!,            |n| <= p + 1,
 *
 * of psi(x) = sum_i m_i K(|x - x_i|), with K(r) = 1/r (open box) or the
 * tree's share erfc(r / 2 r_s) / r of a periodic box (truncation.h).  The
 * potential is -G psi and the acceleration G grad psi.  With R = z_A - z_B
 * and D_n(R) = d^n K(|R|) / dR^n the multipole-to-local operator is
 *
 *   L_n += sum_k (-1)^|k| M_k D_{n+k}(R),  |k| <= p,  |n| + |k| <= p + 1.
 *
 * The field is one order above the moments so that the acceleration
 * (L_{e_j}, derivatives to order p + 1) uses every moment, and so that the
 * force of B on A and of A on B sum the same (n, k) terms: the mutual M2L
 * conserves momentum exactly (as in Dehnen 2002).  All operators below
 * work without G; the tasks multiply by it. */
#ifndef SWIFTSPH_MULTIPOLE_H
#define SWIFTSPH_MULTIPOLE_H

#include "gravity/gpart.h"
#include "gravity/gravity_props.h"

/* The order p of the moments (hexadecapole, SWIFT's default). */
#define GRAVITY_ORDER 4
/* Multi-indices of order <= p: the moments. */
#define GRAVITY_NR_MOMENTS 35
/* Multi-indices of order <= p + 1: the local field and the derivative
 * tensors. */
#define GRAVITY_NR_FIELD 56

/* The position of multi-index (a, b, c) in a graded array. */
static inline int gravity_index(int a, int b, int c) {
  const int n = a + b + c, s = b + c;
  return n * (n + 1) * (n + 2) / 6 + s * (s + 1) / 2 + c;
}

struct gravity_multipole {
  double M[GRAVITY_NR_MOMENTS]; /* moments about com; M[0] is the mass */
  double com[3];                /* centre of mass (cell centre if massless) */
  double r_max;                 /* largest |x_i - com| of its particles */
  double H_max;                 /* largest softening support 3 eps */
  /* power[n] = sum_i m_i |x_i - com|^n, the absolute moments (Dehnen
   * 2014's multipole power): the adaptive criterion's size of the order-n
   * term.  Not the moment tensors' norms, which cancel (the dipole about
   * com is zero, odd orders nearly vanish in a symmetric cell) and let the
   * criterion accept interactions with 20 times the error it estimates;
   * power[n] <= mass * r_max^n. */
  double power[GRAVITY_ORDER + 1];
};

struct gravity_local {
  double L[GRAVITY_NR_FIELD]; /* Taylor coefficients about the cell's com */
  int touched;                /* 0: the field is zero (L not read) */
};

/* What the tree keeps per cell (cell.h's c->grav.tensors). */
struct gravity_tensors {
  struct gravity_multipole m;
  struct gravity_local l;
  /* Smallest a_grav_prev of its active gparts: the adaptive criterion's
   * accuracy scale when the cell is a sink (FLT_MAX when none is active,
   * 0 when one has no previous acceleration). */
  float a_prev_min;
  int nr_active; /* its active gparts this step */
  /* The bounding box of its gparts when the multipole was built: the
   * periodic walk's closest-approach test against the cut-off (tighter
   * than com and r_max for the flat, box-shaped leaves of a uniform
   * background). */
  double box_lo[3], box_hi[3];
};

/* P2M: the multipole of gparts[0..count) (mass, com, moments, r_max, H_max,
 * power).  A massless or empty set gets zero moments about `centre`. */
void gravity_p2m(struct gravity_multipole *m, const struct gpart *gparts,
                 int count, const double centre[3]);

/* M2M: m becomes the multipole of the union of the massive children
 * (moments shifted to their joint com).  r_max and power are bounds
 * (max(|com_c - com| + r_max_c), and the binomial bound of the shifted
 * absolute moments); gravity_absolute_powers makes them exact from the
 * particles.  With no mass m is zero about `centre`. */
void gravity_m2m(struct gravity_multipole *m,
                 const struct gravity_multipole *const children[],
                 int nr_children, const double centre[3]);

/* Sets m->r_max and m->power exactly from gparts[0..count), about m->com. */
void gravity_absolute_powers(struct gravity_multipole *m,
                             const struct gpart *gparts, int count);

/* The radial derivatives g_m = (r^-1 d/dr)^m K(r), m = 0 .. p + 1, of
 * K = 1/r (r_s <= 0) or K = erfc(r / 2 r_s) / r (r_s > 0). */
void gravity_radial_derivatives(double r, double r_s,
                                double g[GRAVITY_ORDER + 2]);

/* D_n(R) = d^n K(|R|)/dR^n for |n| <= p + 1 (graded), from the radial
 * derivatives (docs/swiftsph/gravity.md, "Derivative tensors"). */
void gravity_derivatives(const double R[3], double r_s,
                         double D[GRAVITY_NR_FIELD]);

/* M2L: adds the field of source multipole `src` to l (about the sink's
 * com); R = sink com - source com (with any periodic shift applied). */
void gravity_m2l(struct gravity_local *l, const struct gravity_multipole *src,
                 const double R[3], double r_s);

/* Mutual M2L with one derivative tensor: adds b's field to la and a's to
 * lb, R = com_a - com_b.  la or lb may be NULL (that side receives
 * nothing). */
void gravity_m2l_mutual(struct gravity_local *la,
                        const struct gravity_multipole *a,
                        struct gravity_local *lb,
                        const struct gravity_multipole *b, const double R[3],
                        double r_s);

/* L2L: adds the parent's field, re-expanded about a point d = child centre -
 * parent centre away, to child (exact: the field is a polynomial).  Does
 * nothing when the parent is untouched. */
void gravity_l2l(struct gravity_local *child,
                 const struct gravity_local *parent, const double d[3]);

/* L2P: the field at offset y from the expansion centre: a = grad psi and
 * pot = -psi (times G: acceleration and potential).  Zero if untouched. */
void gravity_l2p(const struct gravity_local *l, const double y[3], double a[3],
                 double *pot);

/* M2P: the field of multipole m at R = x - com: a = grad psi, pot = -psi. */
void gravity_m2p(const struct gravity_multipole *m, const double R[3],
                 double r_s, double a[3], double *pot);

/* M2P and its reaction: a point of mass m at R = x - com from the com of
 * a cell gets the cell's field (a = grad psi, pot = -psi; a NULL: not
 * computed), and the cell's local field about its com the point's
 * (cell_l NULL: not added).  The two are the same (n, k) terms of one
 * derivative tensor, so the forces they give cancel to rounding. */
void gravity_m2p_mutual(const struct gravity_multipole *cell_m,
                        struct gravity_local *cell_l, double m,
                        const double R[3], double r_s, double a[3],
                        double *pot);

/* P2P within gparts[0..n): every pair once, both sides updated (momentum
 * is conserved to rounding); active gparts receive G times the acceleration
 * and potential, softened by softening.h with the larger support of the
 * pair, times the truncation factors when r_s > 0.  With r_s > 0 and
 * r_cut > 0, pairs farther apart than r_cut get nothing (the tree's reach,
 * r_cut_max r_s).  No self-potential.  Needs epsilon > 0 where two
 * particles coincide. */
void gravity_p2p_self(double G, double r_s, double r_cut, struct gpart *g,
                      int n, integertime_t now);

/* P2P between gi[0..ni) and gj[0..nj) (gj shifted by `shift`): mutual when
 * both hold active gparts, else only the active side is computed. */
void gravity_p2p_pair(double G, double r_s, double r_cut, struct gpart *gi,
                      int ni, struct gpart *gj, int nj, const double shift[3],
                      integertime_t now);

/* The multipole acceptance criterion for cells A, B whose coms are at
 * squared distance r2 (symmetric: accepted only when accepted both ways).
 * With rho = r_max, r = |com_A - com_B|:
 * - always: r - rho_A - rho_B > max(H_max_A, H_max_B), so that no pair of
 *   their particles is softened (the expansions are of Newton's kernel);
 * - geometric (gp->mac == GRAVITY_MAC_GEOMETRIC, or a sink whose
 *   a_prev_min is 0, the first step): rho_A + rho_B < theta_cr r;
 * - adaptive (Dehnen 2014's error estimate, as SWIFT uses it: Schaller
 *   et al. 2024, MNRAS 530, 2378): rho_A + rho_B < r, and for each side,
 *   sink X of source Y, G E_X < epsilon_fmm a_prev_min_X with the
 *   estimated M2L acceleration error
 *     E_X = 8 max(rho_A, rho_B) / (rho_A + rho_B) / r^(p+2)
 *           sum_k binom(p, k) (P_X^(k) / M_X) P_Y^(p-k),
   *   P^(k) = power[k], the absolute moments.  The sink's own powers
 *   (k > 0) matter: with the source's alone (k = 0) a big sink cell next
 *   to a compact source is accepted (the test Plummer sphere's 99th
 *   percentile at epsilon_fmm = 1e-3: 1.5e-2 instead of 1.7e-3 with the
 *   tensor norms; 2.6e-4 with the absolute moments).  Sides without
 *   active gparts have a_prev_min = FLT_MAX and always pass. */
int gravity_mac_accept(const struct gravity_props *gp,
                       const struct gravity_tensors *A,
                       const struct gravity_tensors *B, double r2);

#endif
