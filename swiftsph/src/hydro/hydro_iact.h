/* hydro_iact.h - the interaction of one particle with one neighbour.
 *
 * The cell loops (space/interact.c) visit each pair of particles once and
 * call these for the sides that need it: iact_density adds a neighbour to
 * one particle's sums (each side has its own smoothing length),
 * force_terms evaluates the pair's symmetric force once and force_apply
 * gives it to one or both particles.  dx = x_i - x_j (periodic shift
 * applied), r2 = |dx|^2 > 0, or 0 for the density's self term.
 * Equations: docs/swiftsph/hydro.md. */
#ifndef SWIFTSPH_HYDRO_IACT_H
#define SWIFTSPH_HYDRO_IACT_H

#include <math.h>

#include "hydro/hydro_props.h"
#include "hydro/part.h"

/* fminf/fmaxf honour NaN rules that make compilers call libm; these are one
 * instruction each. */
static inline float min_f(float a, float b) { return a < b ? a : b; }
static inline float max_f(float a, float b) { return a > b ? a : b; }

/* Adds neighbour j (mass mj, internal energy uj, velocity vj) to i's
 * density sums (Price 2012 eqs. 10, 103; the energy-weighted sum of
 * Hopkins 2013's pressure-energy SPH for P-bar) and to its velocity
 * gradient, the SPH estimate
 * d v^l / d x^k = -(1/rho) sum_j m_j (v_i - v_j)^l dW/dx^k whose trace and
 * antisymmetric part are Price's eqs. 168-169, with i's smoothing length.
 * The energy-weighted sums are kept for either formulation: two
 * multiply-adds beside the kernel evaluation, cheaper than a branch. */
static inline void iact_density(const struct kernel *k, float r2,
                                const float dx[3], struct part *pi, float mj,
                                float uj, const float vj[3]) {
  const float H_inv = 1.f / (k->gamma * pi->h);
  const float H_inv3 = H_inv * H_inv * H_inv;
  const float r = sqrtf(r2);
  const float u = r * H_inv;
  float w, dw_du;
  kernel_eval(k, u, &w, &dw_du);

  /* dW/dh_i = -(3 w + u w') / (h H^3) */
  const float dW_dh = -(3.f * w + u * dw_du) * H_inv3 / pi->h;
  pi->wcount += w * H_inv3;
  pi->wcount_dh += dW_dh;
  pi->rho += mj * w * H_inv3;
  pi->rho_dh += mj * dW_dh;
  pi->rho_u += mj * uj * w * H_inv3;
  pi->rho_u_dh += mj * uj * dW_dh;

  if (r2 > 0.f) {
    /* grad_i W = (dW/dr / r) dx */
    const float dW_dr_over_r = dw_du * H_inv3 * H_inv / r;
    const float f = mj * dW_dr_over_r;
    for (int l = 0; l < 3; l++) {
      const float fdv = f * (pi->v[l] - vj[l]);
      for (int c = 0; c < 3; c++) pi->grad_v[l][c] -= fdv * dx[c];
    }
  }
}

/* dx . G . dx for a velocity gradient G: the change of v . dx along dx
 * that G predicts. */
static inline float gradient_along(const float G[3][3], const float dx[3]) {
  float q = 0;
  for (int l = 0; l < 3; l++)
    q += dx[l] * (G[l][0] * dx[0] + G[l][1] * dx[1] + G[l][2] * dx[2]);
  return q;
}

/* The approach speed times r that the viscosity sees: dvdx = v_ij . x_ij,
 * less the part of it a smooth velocity field explains (Frontiere et al.
 * 2017; Rosswog 2020).  Each particle's velocity is reconstructed to the
 * pair's midpoint with its own gradient, v_i - G_i dx / 2 and
 * v_j + G_j dx / 2, the slopes limited by van Leer's limiter
 * phi = 4 q_i q_j / (q_i + q_j)^2 (0 when q_i, q_j differ in sign), which
 * takes half the harmonic mean of q = dx . G . dx from each side.  In a
 * linear flow q_i = q_j = dvdx: the pair is not approaching at the
 * midpoint and feels no viscosity; across a shock one side's q is small
 * and the limiter keeps the full dvdx.  The result lies in [dvdx, 0], so
 * reconstruction only ever takes viscosity away (and viscous heating
 * stays >= 0). */
static inline float viscous_approach(const struct part *pi,
                                     const struct part *pj, const float dx[3],
                                     float dvdx) {
  if (dvdx >= 0.f) return 0.f;
  const float qi = gradient_along(pi->grad_v, dx);
  const float qj = gradient_along(pj->grad_v, dx);
  const float qq = qi * qj;
  const float smooth = qq > 0.f ? 2.f * qq / (qi + qj) : 0.f;
  return min_f(max_f(dvdx - smooth, dvdx), 0.f);
}

/* The pressure term's coefficient of grad_i W_ij(h_i) for particle i of a
 * pair (times m_j in dv_i/dt).  Density-energy SPH (Price 2012 eq. 120):
 * f_i P_i / rho_i^2, f_i = 1/Omega_i.  Pressure-energy SPH (Hopkins 2013,
 * with his grad-h terms): (gamma - 1)^2 u_i u_j f_ij / P-bar_i with
 * f_ij = 1 - pressure_gradh_i / (m_j u_j). */
static inline float pressure_coefficient(const struct hydro_props *hp,
                                         const struct part *pi,
                                         const struct part *pj) {
  if (hp->formulation == FORMULATION_DENSITY_ENERGY)
    return pi->pressure / (pi->rho * pi->rho) * pi->f_gradh;
  const float mu_j = pj->mass * pj->u;
  if (pi->pressure <= 0.f || mu_j <= 0.f) return 0.f;
  const float gm1 = hp->gamma - 1.f;
  const float f_ij = 1.f - pi->pressure_gradh / mu_j;
  return gm1 * gm1 * pi->u * pj->u * f_ij / pi->pressure;
}

/* What a force interaction gives both particles of a pair (Price 2012 eqs.
 * 120-121 with the grad-h factors f = 1/Omega, or Hopkins 2013's
 * pressure-energy equations; Monaghan 1997 viscosity; Price 2008
 * conduction).  Requires 0 < r2 < max(H_i, H_j)^2. */
struct force_terms {
  float acc;        /* a_i -= m_j acc dx, a_j += m_i acc dx */
  float du_i, du_j; /* du_i/dt += m_j du_i, du_j/dt += m_i du_j */
  float v_sig;
};

static inline void force_terms(const struct hydro_props *hp, float r2,
                               const float dx[3], const struct part *pi,
                               const struct part *pj, struct force_terms *t) {
  const struct kernel *k = &hp->kernel;
  const float r = sqrtf(r2);
  const float r_inv = 1.f / r;

  const float Hi_inv = 1.f / (k->gamma * pi->h);
  const float Hj_inv = 1.f / (k->gamma * pj->h);
  float wi, dwi, wj, dwj;
  kernel_eval(k, r * Hi_inv, &wi, &dwi);
  kernel_eval(k, r * Hj_inv, &wj, &dwj);
  const float Hi_inv2 = Hi_inv * Hi_inv, Hj_inv2 = Hj_inv * Hj_inv;
  const float dWi_dr_over_r = dwi * Hi_inv2 * Hi_inv2 * r_inv;
  const float dWj_dr_over_r = dwj * Hj_inv2 * Hj_inv2 * r_inv;

  const float dv[3] = {pi->v[0] - pj->v[0], pi->v[1] - pj->v[1],
                       pi->v[2] - pj->v[2]};
  const float dvdx = dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2];

  /* Viscosity: only approaching pairs (mu < 0).  The time step's signal
   * velocity takes the full approach speed: reconstruction tells how much
   * of it is dissipated, not how fast the pair closes in. */
  const float c_ij = pi->soundspeed + pj->soundspeed;
  t->v_sig = c_ij - hp->beta_visc * min_f(dvdx, 0.f) * r_inv;
  const float mu = (hp->viscosity_reconstruction
                        ? viscous_approach(pi, pj, dx, dvdx)
                        : min_f(dvdx, 0.f)) *
                   r_inv;
  const float v_sig_visc = c_ij - hp->beta_visc * mu;
  const float rho_ij = 0.5f * (pi->rho + pj->rho);
  const float alpha_ij = 0.5f * (pi->alpha_visc * pi->balsara +
                                 pj->alpha_visc * pj->balsara);
  const float visc = -0.5f * alpha_ij * v_sig_visc * mu / rho_ij;
  const float mean_dW_dr_over_r = 0.5f * (dWi_dr_over_r + dWj_dr_over_r);
  const float visc_term = visc * mean_dW_dr_over_r;

  const float P_over_rho2_i = pressure_coefficient(hp, pi, pj);
  const float P_over_rho2_j = pressure_coefficient(hp, pj, pi);
  t->acc = P_over_rho2_i * dWi_dr_over_r + P_over_rho2_j * dWj_dr_over_r +
           visc_term;

  /* Conduction: signal velocity sqrt(|dP| / rho_ij) (Price 2008 eq. 28);
   * heat flows from the hotter particle (dW/dr < 0). */
  const float v_sig_u = sqrtf(fabsf(pi->pressure - pj->pressure) / rho_ij);
  const float conduction = hp->alpha_diffusion * v_sig_u * (pi->u - pj->u) /
                           rho_ij * mean_dW_dr_over_r * r;
  const float visc_heat = 0.5f * visc_term * dvdx;
  t->du_i = P_over_rho2_i * dWi_dr_over_r * dvdx + visc_heat + conduction;
  t->du_j = P_over_rho2_j * dWj_dr_over_r * dvdx + visc_heat - conduction;
}

/* The limiter: a particle much slower than its neighbour p is woken up. */
static inline void wake_neighbour(const struct hydro_props *hp,
                                  const struct part *p, struct part *other) {
  const int wake_bin = p->time_bin + hp->limiter_max_bin_difference;
  if (hp->limiter && other->time_bin > wake_bin && other->wakeup_bin > wake_bin)
    other->wakeup_bin = (signed char)wake_bin;
}

/* Adds neighbour j's force terms to particle i (sign = +1) or particle i's
 * to j (sign = -1, dx still x_i - x_j). */
static inline void force_apply(const struct hydro_props *hp,
                               const struct force_terms *t, const float dx[3],
                               float sign, float m_other, float du,
                               struct part *p, struct part *other) {
  const float acc = sign * m_other * t->acc;
  p->a_hydro[0] -= acc * dx[0];
  p->a_hydro[1] -= acc * dx[1];
  p->a_hydro[2] -= acc * dx[2];
  p->u_dt += m_other * du;
  p->v_sig_max = max_f(p->v_sig_max, t->v_sig);
  wake_neighbour(hp, p, other);
}

/* The force on i from j only (j inactive). */
static inline void iact_force(const struct hydro_props *hp, float r2,
                              const float dx[3], struct part *pi,
                              struct part *pj) {
  struct force_terms t;
  force_terms(hp, r2, dx, pi, pj, &t);
  force_apply(hp, &t, dx, 1.f, pj->mass, t.du_i, pi, pj);
}

/* The force on both i and j (both active), from one evaluation. */
static inline void iact_force_symmetric(const struct hydro_props *hp, float r2,
                                        const float dx[3], struct part *pi,
                                        struct part *pj) {
  struct force_terms t;
  force_terms(hp, r2, dx, pi, pj, &t);
  force_apply(hp, &t, dx, 1.f, pj->mass, t.du_i, pi, pj);
  force_apply(hp, &t, dx, -1.f, pi->mass, t.du_j, pj, pi);
}

#endif
