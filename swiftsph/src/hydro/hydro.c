/* hydro.c - per-particle steps of the SPH scheme (see hydro.h). */
#include "hydro/hydro.h"

#include <math.h>
#include <string.h>

void hydro_init_density(struct part *p) {
  p->wcount = 0;
  p->wcount_dh = 0;
  p->rho = 0;
  p->rho_dh = 0;
  p->rho_u = 0;
  p->rho_u_dh = 0;
  memset(p->grad_v, 0, sizeof p->grad_v);
}

void hydro_init_force(struct part *p) {
  p->a_hydro[0] = p->a_hydro[1] = p->a_hydro[2] = 0;
  p->u_dt = 0;
  p->v_sig_max = 2.f * p->soundspeed;
  p->wakeup_bin = 127;
}

void hydro_set_pressure(const struct hydro_props *hp, struct part *p) {
  p->pressure = p->pressure_ratio * (hp->gamma - 1.f) * p->rho * p->u;
  p->soundspeed = sqrtf(hp->gamma * p->pressure / p->rho);
}

void hydro_drift(const struct hydro_props *hp, struct part *p,
                 struct xpart *xp, double dt) {
  for (int k = 0; k < 3; k++) {
    double dx = xp->v_full[k] * dt;
    p->x[k] += dx;
    xp->x_diff_rebuild[k] += (float)dx;
    xp->x_diff_sort[k] += (float)dx;
    p->v[k] += p->a_hydro[k] * (float)dt;
  }
  p->u = fmaxf(p->u + p->u_dt * (float)dt, hp->u_min);
  /* h and rho follow the continuity equation, d ln h / dt = div_v / 3: a
   * rate that does not depend on h, so drifting in pieces or at once gives
   * the same h */
  const float grow = expf(p->div_v / 3.f * (float)dt);
  p->h = fminf(p->h * grow, hp->h_max);
  p->rho /= grow * grow * grow;
  hydro_set_pressure(hp, p);
}

void hydro_h_equation(const struct hydro_props *hp, const struct part *p,
                      double *F, double *dF_dh) {
  const double h = p->h, eta3 = (double)hp->eta * hp->eta * hp->eta;
  *F = p->wcount * h * h * h - eta3;
  *dF_dh = 3.0 * p->wcount * h * h + p->wcount_dh * h * h * h;
}

/* Morris & Monaghan (1997) with Rosswog et al.'s (2000) source term:
 * d alpha/dt = -(alpha - alpha_min)/tau + max(-div v, 0)(alpha_max - alpha),
 * tau = h / (viscosity_length c), integrated implicitly (stable for any
 * step). */
static float advance_viscosity(const struct hydro_props *hp,
                               const struct part *p, double dt) {
  if (hp->viscosity_switch == VISCOSITY_CONSTANT || dt <= 0)
    return p->alpha_visc;
  const double tau_inv = hp->viscosity_length * p->soundspeed / p->h;
  const double source = fmax(-p->div_v, 0.0);
  const double a = (p->alpha_visc +
                    dt * (hp->alpha_visc_min * tau_inv + source * hp->alpha_visc_max)) /
                   (1.0 + dt * (tau_inv + source));
  return (float)fmin(fmax(a, hp->alpha_visc_min), hp->alpha_visc_max);
}

/* Removes the over-counted part of the self-contribution from rho and
 * rho_u (kernel_density_bias); since m W(0, h) falls as h^-3, the
 * h-derivatives gain 3 / h times what the sums lose. */
static void remove_density_bias(const struct hydro_props *hp, struct part *p) {
  float w0, dw;
  kernel_eval(&hp->kernel, 0.f, &w0, &dw);
  const float H = hp->kernel.gamma * p->h;
  const float excess = hp->density_bias * p->mass * w0 / (H * H * H);
  p->rho -= excess;
  p->rho_dh += 3.f * excess / p->h;
  p->rho_u -= excess * p->u;
  p->rho_u_dh += 3.f * excess * p->u / p->h;
}

/* The pressure-energy P-bar = (gamma - 1) rho_u as a ratio to
 * (gamma - 1) rho u, and Hopkins's (2013) grad-h term
 * h dP-bar/dh / (3 (gamma - 1) n (1 + h/(3 n) dn/dh)), n = wcount, which
 * makes f_ij = 1 - pressure_gradh / (m_j u_j). */
static void set_pressure_energy_terms(struct part *p) {
  const float own = p->rho * p->u;
  p->pressure_ratio = own > 0.f && p->rho_u > 0.f ? p->rho_u / own : 1.f;
  const float n_term = 3.f * p->wcount + p->h * p->wcount_dh;
  p->pressure_gradh =
      fabsf(n_term) > 1e-3f * p->wcount ? p->h * p->rho_u_dh / n_term : 0.f;
}

void hydro_end_density(const struct hydro_props *hp, struct part *p,
                       double dt) {
  remove_density_bias(hp, p);
  const float rho_inv = 1.f / p->rho;
  /* Price (2012) eq. 103: Omega = 1 + h/(3 rho) d rho/dh */
  const float omega = 1.f + p->h * p->rho_dh * rho_inv / 3.f;
  p->f_gradh = fabsf(omega) > 1e-3f ? 1.f / omega : 1.f;
  const float norm = p->f_gradh * rho_inv;
  float (*g)[3] = p->grad_v;
  for (int l = 0; l < 3; l++)
    for (int k = 0; k < 3; k++) g[l][k] *= norm;
  p->div_v = g[0][0] + g[1][1] + g[2][2];
  const float curl[3] = {g[2][1] - g[1][2], g[0][2] - g[2][0],
                         g[1][0] - g[0][1]};
  const float curl2 = curl[0] * curl[0] + curl[1] * curl[1] + curl[2] * curl[2];
  if (hp->formulation == FORMULATION_PRESSURE_ENERGY)
    set_pressure_energy_terms(p);
  else
    p->pressure_ratio = 1.f;
  hydro_set_pressure(hp, p);
  const float div = fabsf(p->div_v);
  p->balsara = div / (div + sqrtf(curl2) + 1e-4f * p->soundspeed / p->h);
  p->alpha_visc = advance_viscosity(hp, p, dt);
  hydro_init_force(p);
}

void hydro_kick(const struct hydro_props *hp, const struct part *p,
                struct xpart *xp, double dt) {
  for (int k = 0; k < 3; k++) xp->v_full[k] += p->a_hydro[k] * (float)dt;
  xp->u_full = fmaxf(xp->u_full + p->u_dt * (float)dt, hp->u_min);
}

double hydro_timestep(const struct hydro_props *hp, const struct part *p) {
  return 2.0 * hp->cfl * hp->kernel.gamma * p->h / p->v_sig_max;
}

const char *hydro_scheme_name(const struct hydro_props *hp) {
  return hp->formulation == FORMULATION_PRESSURE_ENERGY
             ? "Pressure-Energy SPH with grad-h (Hopkins 2013)"
             : "Density-Energy SPH with grad-h (Price 2012)";
}
