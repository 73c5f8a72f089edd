/* physics_params.c - the internal units and the hydrodynamics constants
 * from validated parameters (InternalUnitSystem:*, SPH:*, the time-step
 * limiter's TimeIntegration:* keys). */
#include <math.h>
#include <string.h>

#include "app/app.h"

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
  const double k_B = 1.380649e-16, m_H = 1.6735575e-24; /* cgs */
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
