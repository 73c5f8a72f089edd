/* multipole.c - the expansion operators of the fast multipole method.
 *
 * Why and what: see multipole.h and docs/swiftsph/gravity.md.  How: every
 * operator is one of three generic loops over graded multi-index arrays
 * (Dehnen 2002, 2014):
 * - a monomial table w_k = y^k / k! of an offset y (scaled_monomials);
 * - a contraction out_n = sum_k w_k T_{n+k} (contract), which is the M2L
 *   (w = signed moments, T = derivative tensor), the L2L (w = monomials of
 *   the shift, T = parent field), the L2P and the M2P (only |n| <= 1);
 * - a convolution M'_n = sum_{k<=n} M_k w_{n-k} (M2M).
 * The multi-index layout (gravity_index) makes the innermost loops of the
 * contraction contiguous dot products: within an order, raising c raises
 * the index by one.  All work is in double precision: an M2L is a few
 * hundred operations per cell pair, so precision costs nothing here. */
#include "gravity/multipole.h"

#include <math.h>
#include <string.h>

#include "gravity/softening.h"
#include "gravity/truncation.h"

enum { P = GRAVITY_ORDER };

/* Multi-indices of order < n: where order n starts in a graded array. */
static inline int order_offset(int n) { return n * (n + 1) * (n + 2) / 6; }

static inline int min_int(int a, int b) { return a < b ? a : b; }

/* out_n = y^n / n! for |n| <= order (graded). */
static void scaled_monomials(const double y[3], int order, double *out) {
  double px[P + 2], py[P + 2], pz[P + 2];
  px[0] = py[0] = pz[0] = 1.0;
  for (int k = 1; k <= order; k++) {
    px[k] = px[k - 1] * y[0] / k;
    py[k] = py[k - 1] * y[1] / k;
    pz[k] = pz[k - 1] * y[2] / k;
  }
  int i = 0;
  for (int n = 0; n <= order; n++)
    for (int s = 0; s <= n; s++)
      for (int c = 0; c <= s; c++, i++) out[i] = px[n - s] * py[s - c] * pz[c];
}

/* out_n = sum_k w_k T_{n+k} for |n| <= n_max, over |k| <= w_max with
 * |n| + |k| <= total (T holds orders <= total), leaving out |k| = 1 when
 * skip_dipole (moments about the com have none). */
static void contract(const double *w, int w_max, int skip_dipole,
                     const double *T, int total, int n_max, double *out) {
  int ni = 0;
  for (int nN = 0; nN <= n_max; nN++)
    for (int ns = 0; ns <= nN; ns++)
      for (int nc = 0; nc <= ns; nc++, ni++) {
        const int k_top = min_int(w_max, total - nN);
        double sum = 0.0;
        for (int kN = 0; kN <= k_top; kN++) {
          if (skip_dipole && kN == 1) continue;
          for (int ks = 0; ks <= kN; ks++) {
            const double *wk = w + order_offset(kN) + ks * (ks + 1) / 2;
            const int ts = ns + ks;
            const double *Tt =
                T + order_offset(nN + kN) + ts * (ts + 1) / 2 + nc;
            for (int kc = 0; kc <= ks; kc++) sum += wk[kc] * Tt[kc];
          }
        }
        out[ni] = sum;
      }
}

/* out_n = f (-1)^|n| in_n for |n| <= order (graded; in == out allowed). */
static void parity_scale(const double *in, int order, double f, double *out) {
  int i = 0;
  for (int n = 0; n <= order; n++) {
    const double sign = (n & 1) ? -f : f;
    for (int j = 0; j < (n + 1) * (n + 2) / 2; j++, i++) out[i] = sign * in[i];
  }
}

/* (-1)^|k| M_k: the moments as seen from the other side. */
static void signed_moments(const struct gravity_multipole *m, double *out) {
  parity_scale(m->M, P, 1.0, out);
}

static void local_add(struct gravity_local *l, const double *field) {
  if (!l->touched) {
    memcpy(l->L, field, sizeof l->L);
    l->touched = 1;
    return;
  }
  for (int i = 0; i < GRAVITY_NR_FIELD; i++) l->L[i] += field[i];
}

static void zero_multipole(struct gravity_multipole *m, const double centre[3]) {
  memset(m, 0, sizeof *m);
  for (int k = 0; k < 3; k++) m->com[k] = centre[k];
}

static const double factorial[P + 2] = {1, 1, 2, 6, 24, 120};

void gravity_absolute_powers(struct gravity_multipole *m,
                             const struct gpart *gparts, int count) {
  double r2_max = 0.0;
  for (int n = 0; n <= P; n++) m->power[n] = 0.0;
  for (int i = 0; i < count; i++) {
    const double dx = gparts[i].x[0] - m->com[0], dy = gparts[i].x[1] - m->com[1],
                 dz = gparts[i].x[2] - m->com[2];
    const double r2 = dx * dx + dy * dy + dz * dz, r = sqrt(r2);
    r2_max = r2 > r2_max ? r2 : r2_max;
    double r_n = gparts[i].mass;
    for (int n = 0; n <= P; n++, r_n *= r) m->power[n] += r_n;
  }
  m->r_max = sqrt(r2_max);
}

/* The children's absolute moments about the parent's centre, bounded by
 * |y + d| <= |y| + |d|: sum m |y + d|^n <= sum_j binom(n, j) |d|^(n-j)
 * P_child^(j). */
static void bound_powers(struct gravity_multipole *m,
                         const struct gravity_multipole *child, double d) {
  for (int n = 0; n <= P; n++) {
    double binom = 1.0, d_pow = 1.0, sum = 0.0;
    for (int j = n; j >= 0; j--) { /* binom(n, j) |d|^(n-j) P^(j) */
      sum += binom * d_pow * child->power[j];
      binom = binom * j / (n - j + 1);
      d_pow *= d;
    }
    m->power[n] += sum;
  }
}

void gravity_p2m(struct gravity_multipole *m, const struct gpart *gparts,
                 int count, const double centre[3]) {
  zero_multipole(m, centre);
  double mass = 0.0, mx[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < count; i++) {
    mass += gparts[i].mass;
    for (int k = 0; k < 3; k++) mx[k] += gparts[i].mass * gparts[i].x[k];
    const double H = softening_support(gparts[i].epsilon);
    m->H_max = H > m->H_max ? H : m->H_max;
  }
  if (mass <= 0.0) return;
  for (int k = 0; k < 3; k++) m->com[k] = mx[k] / mass;
  for (int i = 0; i < count; i++) {
    double y[3], w[GRAVITY_NR_MOMENTS];
    for (int k = 0; k < 3; k++) y[k] = gparts[i].x[k] - m->com[k];
    scaled_monomials(y, P, w);
    for (int j = 0; j < GRAVITY_NR_MOMENTS; j++) m->M[j] += gparts[i].mass * w[j];
  }
  gravity_absolute_powers(m, gparts, count);
}

/* M_n += sum_{k <= n} child_k w_{n-k}: the child's moments about a centre
 * shifted by -d, with w the scaled monomials of d (Dehnen 2014's M2M). */
static void convolve_moments(double *M, const double *child, const double *w) {
  int ni = 0;
  for (int n = 0; n <= P; n++)
    for (int s = 0; s <= n; s++)
      for (int c = 0; c <= s; c++, ni++) {
        const int a = n - s, b = s - c;
        double sum = 0.0;
        for (int ka = 0; ka <= a; ka++)
          for (int kb = 0; kb <= b; kb++)
            for (int kc = 0; kc <= c; kc++)
              sum += child[gravity_index(ka, kb, kc)] *
                     w[gravity_index(a - ka, b - kb, c - kc)];
        M[ni] += sum;
      }
}

void gravity_m2m(struct gravity_multipole *m,
                 const struct gravity_multipole *const children[],
                 int nr_children, const double centre[3]) {
  zero_multipole(m, centre);
  double mass = 0.0, mx[3] = {0.0, 0.0, 0.0};
  for (int c = 0; c < nr_children; c++) {
    const struct gravity_multipole *ch = children[c];
    m->H_max = ch->H_max > m->H_max ? ch->H_max : m->H_max;
    mass += ch->M[0];
    for (int k = 0; k < 3; k++) mx[k] += ch->M[0] * ch->com[k];
  }
  if (mass <= 0.0) return;
  for (int k = 0; k < 3; k++) m->com[k] = mx[k] / mass;
  for (int c = 0; c < nr_children; c++) {
    const struct gravity_multipole *ch = children[c];
    if (ch->M[0] <= 0.0) continue;
    double d[3], w[GRAVITY_NR_MOMENTS];
    for (int k = 0; k < 3; k++) d[k] = ch->com[k] - m->com[k];
    scaled_monomials(d, P, w);
    convolve_moments(m->M, ch->M, w);
    const double shift = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    bound_powers(m, ch, shift);
    m->r_max = shift + ch->r_max > m->r_max ? shift + ch->r_max : m->r_max;
  }
}

void gravity_radial_derivatives(double r, double r_s,
                                double g[GRAVITY_ORDER + 2]) {
  const double r_inv = 1.0 / r, q = r_inv * r_inv;
  /* Newton: g_m = a_m / r^(2m+1), a_m = (-1)^m (2m-1)!!. */
  double a[P + 2], newton = r_inv;
  a[0] = 1.0;
  for (int m = 0; m <= P + 1; m++) {
    g[m] = newton;
    if (m <= P) {
      a[m + 1] = -(2 * m + 1) * a[m];
      newton *= -(2 * m + 1) * q;
    }
  }
  if (r_s <= 0.0) return;
  /* erfc(alpha r)/r: g_m = A_m erfc(alpha r) + E B_m with A_m Newton's g_m,
   * E = 2 alpha / sqrt(pi) exp(-alpha^2 r^2) and B_m = sum_j beta_j q^j,
   * from (1/r d/dr) erfc(alpha r) = -E / r and (1/r d/dr) E = -2 alpha^2 E:
   * B_{m+1} = (1/r d/dr) B_m - 2 alpha^2 B_m - A_m / r, B_0 = 0. */
  const double alpha = 0.5 / r_s;
  const double E = 1.1283791670955126 * alpha * exp(-alpha * alpha * r * r);
  const double erfc_ar = erfc(alpha * r);
  double beta[P + 3] = {0.0};
  for (int m = 0; m <= P + 1; m++) {
    double B = 0.0;
    for (int j = m; j >= 1; j--) B = (B + beta[j]) * q;
    g[m] = g[m] * erfc_ar + E * B;
    for (int j = m + 1; j >= 1; j--)
      beta[j] = -2.0 * alpha * alpha * beta[j] - 2.0 * (j - 1) * beta[j - 1];
    beta[m + 1] -= a[m];
  }
}

/* hermite[a][i] = a! / (2^i i! (a - 2i)!): the coefficients of
 * d^a/dx^a F(x^2/2 + ...) = sum_i hermite[a][i] x^(a-2i) F^(a-i). */
static const double hermite[P + 2][3] = {
    {1, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 3, 0}, {1, 6, 3}, {1, 10, 15}};

void gravity_derivatives(const double R[3], double r_s,
                         double D[GRAVITY_NR_FIELD]) {
  const double r = sqrt(R[0] * R[0] + R[1] * R[1] + R[2] * R[2]);
  double g[P + 2];
  gravity_radial_derivatives(r, r_s, g);
  /* h[axis][a][i] = hermite[a][i] R_axis^(a-2i) */
  double h[3][P + 2][3];
  for (int k = 0; k < 3; k++) {
    double pw[P + 2];
    pw[0] = 1.0;
    for (int e = 1; e <= P + 1; e++) pw[e] = pw[e - 1] * R[k];
    for (int a = 0; a <= P + 1; a++)
      for (int i = 0; 2 * i <= a; i++) h[k][a][i] = hermite[a][i] * pw[a - 2 * i];
  }
  /* K(|R|) = F(|R|^2 / 2) with F^(m) = g_m, so the Hermite expansion per
   * axis multiplies: D_(a,b,c) = sum h_x[a][i] h_y[b][j] h_z[c][l]
   * g_{a+b+c-i-j-l} (Dehnen 2014's radial-kernel derivatives). */
  int ni = 0;
  for (int n = 0; n <= P + 1; n++)
    for (int s = 0; s <= n; s++)
      for (int c = 0; c <= s; c++, ni++) {
        const int a = n - s, b = s - c;
        double sum = 0.0;
        for (int i = 0; 2 * i <= a; i++)
          for (int j = 0; 2 * j <= b; j++)
            for (int l = 0; 2 * l <= c; l++)
              sum += h[0][a][i] * h[1][b][j] * h[2][c][l] * g[n - i - j - l];
        D[ni] = sum;
      }
}

void gravity_m2l(struct gravity_local *l, const struct gravity_multipole *src,
                 const double R[3], double r_s) {
  gravity_m2l_mutual(l, NULL, NULL, src, R, r_s);
}

void gravity_m2l_mutual(struct gravity_local *la,
                        const struct gravity_multipole *a,
                        struct gravity_local *lb,
                        const struct gravity_multipole *b, const double R[3],
                        double r_s) {
  double D[GRAVITY_NR_FIELD], field[GRAVITY_NR_FIELD];
  gravity_derivatives(R, r_s, D);
  if (la) {
    double Ms[GRAVITY_NR_MOMENTS];
    signed_moments(b, Ms);
    contract(Ms, P, 1, D, P + 1, P + 1, field);
    local_add(la, field);
  }
  if (lb) {
    /* D_n(-R) = (-1)^|n| D_n(R): b's field from a's moments is
     * (-1)^|n| sum_k M_k D_{n+k}(R). */
    contract(a->M, P, 1, D, P + 1, P + 1, field);
    for (int n = 1, i = 1; n <= P + 1; n++)
      for (int j = 0; j < (n + 1) * (n + 2) / 2; j++, i++)
        if (n & 1) field[i] = -field[i];
    local_add(lb, field);
  }
}

void gravity_l2l(struct gravity_local *child,
                 const struct gravity_local *parent, const double d[3]) {
  if (!parent->touched) return;
  double w[GRAVITY_NR_FIELD], field[GRAVITY_NR_FIELD];
  scaled_monomials(d, P + 1, w);
  contract(w, P + 1, 0, parent->L, P + 1, P + 1, field);
  local_add(child, field);
}

void gravity_l2p(const struct gravity_local *l, const double y[3], double a[3],
                 double *pot) {
  double out[4] = {0.0, 0.0, 0.0, 0.0};
  if (l->touched) {
    double w[GRAVITY_NR_FIELD];
    scaled_monomials(y, P + 1, w);
    contract(w, P + 1, 0, l->L, P + 1, 1, out);
  }
  *pot = -out[0];
  for (int k = 0; k < 3; k++) a[k] = out[k + 1];
}

void gravity_m2p_mutual(const struct gravity_multipole *cell_m,
                        struct gravity_local *cell_l, double m,
                        const double R[3], double r_s, double a[3],
                        double *pot) {
  double D[GRAVITY_NR_FIELD];
  gravity_derivatives(R, r_s, D);
  if (a) {
    double Ms[GRAVITY_NR_MOMENTS], out[4];
    signed_moments(cell_m, Ms);
    contract(Ms, P, 1, D, P + 1, 1, out);
    *pot = -out[0];
    for (int k = 0; k < 3; k++) a[k] = out[k + 1];
  }
  if (cell_l) { /* the point's field: m D_n(-R) = m (-1)^|n| D_n(R) */
    parity_scale(D, P + 1, m, D);
    local_add(cell_l, D);
  }
}

void gravity_m2p(const struct gravity_multipole *m, const double R[3],
                 double r_s, double a[3], double *pot) {
  gravity_m2p_mutual(m, NULL, 0.0, R, r_s, a, pot);
}

/* sum_k binom(p, k) (P_sink^(k) / M_sink) P_src^(p-k): the sink's power
 * per unit mass is its extent's share (rho^k for a massless sink). */
static double power_sum(const struct gravity_multipole *sink,
                        const struct gravity_multipole *src) {
  double sum = 0.0, binom = 1.0, rho_k = 1.0;
  for (int k = 0; k <= P; k++) {
    const double per_mass = sink->M[0] > 0.0 ? sink->power[k] / sink->M[0] : rho_k;
    sum += binom * per_mass * src->power[P - k];
    binom = binom * (P - k) / (k + 1);
    rho_k *= sink->r_max;
  }
  return sum;
}

/* The distance that sets the expansions' convergence: r itself for 1/r;
 * for the truncated kernel also the Gaussian's scale.  Its factor
 * exp(-r^2 / 4 r_s^2) changes across an offset rho by exp(q), q =
 * r rho / (2 r_s^2), and an order-p expansion of that leaves
 * q^(p+1) / (p+1)!: the remainder of a 1/r expansion at ratio rho / r_eff
 * with r_eff = 2 ((p+1)!)^(1/(p+1)) r_s^2 / r. */
static double convergence_distance(const struct gravity_props *gp, double r) {
  if (!gp->periodic) return r;
  const double gauss = 2.0 * pow(factorial[P + 1], 1.0 / (P + 1)) * gp->r_s * gp->r_s / r;
  return gauss < r ? gauss : r;
}

int gravity_mac_accept(const struct gravity_props *gp,
                       const struct gravity_tensors *A,
                       const struct gravity_tensors *B, double r2) {
  const double r = sqrt(r2), r_eff = convergence_distance(gp, r);
  const double rho_a = A->m.r_max, rho_b = B->m.r_max, rho_sum = rho_a + rho_b;
  const double H = A->m.H_max > B->m.H_max ? A->m.H_max : B->m.H_max;
  if (r - rho_sum <= H) return 0;
  if (gp->mac == GRAVITY_MAC_GEOMETRIC || A->a_prev_min == 0.f ||
      B->a_prev_min == 0.f)
    return rho_sum < gp->theta_cr * r_eff;
  if (rho_sum >= r_eff) return 0;
  const double rho_max = rho_a > rho_b ? rho_a : rho_b;
  /* Two point masses (rho_sum = 0) have no power beyond the monopole. */
  double scale = rho_sum > 0.0 ? 8.0 * rho_max / rho_sum : 0.0;
  if (gp->periodic) { /* the truncated force is weaker, at worst at r - rho */
    double pot_factor, force_factor;
    truncation_factors(r - rho_sum, gp->r_s, &pot_factor, &force_factor);
    scale *= force_factor;
  }
  double r_pow = r2; /* r^2 r_eff^p */
  for (int k = 0; k < P; k++) r_pow *= r_eff;
  const double E_ab = gp->G * scale * power_sum(&A->m, &B->m) / r_pow;
  const double E_ba = gp->G * scale * power_sum(&B->m, &A->m) / r_pow;
  return E_ab < gp->epsilon_fmm * A->a_prev_min &&
         E_ba < gp->epsilon_fmm * B->a_prev_min;
}
