/* physics_params.c - the internal units, the hydrodynamics constants and
 * the gravity solver's from validated parameters (InternalUnitSystem:*,
 * SPH:*, the time-step limiter's TimeIntegration:* keys, Gravity:*,
 * PhysicalConstants:G). */
#include <math.h>
#include <string.h>

#include "app/app.h"
#include "io/physical_constants.h"

void app_read_units(const struct params *p, struct unit_system *u) {
  u->mass_cgs = params_double(p, "InternalUnitSystem:UnitMass_in_cgs");
  u->length_cgs = params_double(p, "InternalUnitSystem:UnitLength_in_cgs");
  u->time_cgs =
      u->length_cgs / params_double(p, "InternalUnitSystem:UnitVelocity_in_cgs");
  u->current_cgs = params_double(p, "InternalUnitSystem:UnitCurrent_in_cgs");
  u->temperature_cgs = params_double(p, "InternalUnitSystem:UnitTemp_in_cgs");
}

/* u_min = k_B T_min / ((gamma - 1) mu m_H), neutral primordial gas:
 * mu = 4 / (1 + 3 X). */
static double energy_floor(const struct params *p, const struct unit_system *u,
                           double gamma) {
  const double k_B = CONST_BOLTZMANN_K_CGS, m_H = CONST_HYDROGEN_MASS_CGS;
  double T = params_double(p, "SPH:minimal_temperature");
  double X = params_double(p, "SPH:H_mass_fraction");
  double mu = 4.0 / (1.0 + 3.0 * X);
  double u_cgs = k_B * T / ((gamma - 1) * mu * m_H);
  double per_internal = u->length_cgs * u->length_cgs / (u->time_cgs * u->time_cgs);
  return u_cgs / per_internal;
}

int app_hydro_props(const struct params *p, const struct unit_system *u,
                    struct hydro_props *hp, struct sph_error *e) {
  if (kernel_from_name(params_string(p, "SPH:kernel"), &hp->kernel, e)) return -1;
  hp->formulation =
      strcmp(params_string(p, "SPH:formulation"), "pressure_energy") == 0
          ? FORMULATION_PRESSURE_ENERGY
          : FORMULATION_DENSITY_ENERGY;
  hp->eta = (float)params_double(p, "SPH:resolution_eta");
  hp->density_bias = (float)kernel_density_bias(&hp->kernel, hp->eta);
  hp->h_tolerance = (float)params_double(p, "SPH:h_tolerance");
  hp->max_ghost_iterations = (int)params_int(p, "SPH:max_ghost_iterations");
  hp->h_max = (float)fmin(params_double(p, "SPH:h_max"), 1e30);
  hp->h_min = (float)params_double(p, "SPH:h_min");
  if (hp->h_min >= hp->h_max)
    return sph_fail(e, "SPH:h_min: %g must be below SPH:h_max (%g)", hp->h_min,
                    hp->h_max);
  hp->gamma = (float)params_double(p, "SPH:adiabatic_index");
  hp->u_min = (float)energy_floor(p, u, hp->gamma);
  hp->cfl = (float)params_double(p, "SPH:CFL_condition");
  hp->viscosity_switch =
      strcmp(params_string(p, "SPH:viscosity_switch"), "constant") == 0
          ? VISCOSITY_CONSTANT
          : VISCOSITY_MORRIS_MONAGHAN;
  hp->alpha_visc = (float)params_double(p, "SPH:viscosity_alpha");
  hp->alpha_visc_min = (float)params_double(p, "SPH:viscosity_alpha_min");
  hp->alpha_visc_max = (float)params_double(p, "SPH:viscosity_alpha_max");
  if (hp->alpha_visc_min > hp->alpha_visc_max)
    return sph_fail(e, "SPH:viscosity_alpha_min: %g exceeds "
                       "SPH:viscosity_alpha_max (%g)",
                    hp->alpha_visc_min, hp->alpha_visc_max);
  hp->viscosity_length = (float)params_double(p, "SPH:viscosity_length");
  hp->beta_visc = (float)params_double(p, "SPH:viscosity_beta");
  hp->viscosity_reconstruction = params_bool(p, "SPH:viscosity_reconstruction");
  hp->alpha_diffusion = (float)params_double(p, "SPH:diffusion_alpha");
  hp->limiter = params_bool(p, "TimeIntegration:limiter");
  hp->limiter_max_bin_difference =
      (int)params_int(p, "TimeIntegration:max_bin_difference");
  return 0;
}

/* Newton's constant in the internal units: PhysicalConstants:G when given
 * (> 0), else the CODATA 2018 value converted from cgs. */
static double newton_constant(const struct params *p, const struct unit_system *u) {
  double G = params_double(p, "PhysicalConstants:G");
  if (G > 0) return G;
  return CONST_NEWTON_G_CGS * u->mass_cgs * u->time_cgs * u->time_cgs /
         (u->length_cgs * u->length_cgs * u->length_cgs);
}

int app_gravity_props(const struct params *p, const struct unit_system *u,
                      int periodic, const double box[3],
                      struct gravity_props *gp, struct sph_error *e) {
  gp->G = newton_constant(p, u);
  gp->eta = params_double(p, "Gravity:eta");
  gp->mac = strcmp(params_string(p, "Gravity:MAC"), "adaptive") == 0
                ? GRAVITY_MAC_ADAPTIVE
                : GRAVITY_MAC_GEOMETRIC;
  gp->theta_cr = params_double(p, "Gravity:theta_cr");
  gp->epsilon_fmm = params_double(p, "Gravity:epsilon_fmm");
  gp->epsilon_dm = params_double(p, "Gravity:max_physical_DM_softening");
  gp->epsilon_baryon = params_double(p, "Gravity:max_physical_baryon_softening");
  gp->periodic = periodic;
  gp->mesh_side_length = (int)params_int(p, "Gravity:mesh_side_length");
  gp->a_smooth = params_double(p, "Gravity:a_smooth");
  gp->r_cut_max = params_double(p, "Gravity:r_cut_max");
  gp->r_cut_min = params_double(p, "Gravity:r_cut_min");
  gp->r_s = periodic ? gp->a_smooth * box[0] / gp->mesh_side_length : 0;
  if (!periodic) return 0;
  if (gp->mesh_side_length % 2)
    return sph_fail(e, "Gravity:mesh_side_length: %d must be even",
                    gp->mesh_side_length);
  /* the tree's reach r_cut_max r_s must stay within half the box, so that
   * it sees one periodic image of each cell */
  if (gp->mesh_side_length < 2 * gp->a_smooth * gp->r_cut_max)
    return sph_fail(e, "Gravity:mesh_side_length: %d is too small: the "
                       "tree's reach Gravity:r_cut_max x r_s = %g x %g "
                       "exceeds half the box (%g); use at least %d",
                    gp->mesh_side_length, gp->r_cut_max, gp->r_s, 0.5 * box[0],
                    2 * (int)ceil(gp->a_smooth * gp->r_cut_max));
  if (gp->r_cut_min >= gp->r_cut_max)
    return sph_fail(e, "Gravity:r_cut_min: %g must be below Gravity:r_cut_max "
                       "(%g)", gp->r_cut_min, gp->r_cut_max);
  return 0;
}
