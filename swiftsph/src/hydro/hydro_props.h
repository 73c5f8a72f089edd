/* hydro_props.h - the constants of the SPH scheme for one run.
 *
 * Filled once from the parameters (hydro_props_init) and read by every
 * interaction, ghost and time-step function.  The scheme is Price's (2012)
 * density-energy SPH with grad-h terms (or Hopkins's 2013 pressure-energy
 * SPH), Monaghan (1997) signal-velocity viscosity limited by the Balsara
 * (1995) switch, optionally made time-dependent after Morris & Monaghan
 * (1997) and optionally reconstructing velocities to the pair's midpoint,
 * and Price (2008) artificial conduction.  docs/swiftsph/hydro.md gives
 * the equations. */
#ifndef SWIFTSPH_HYDRO_PROPS_H
#define SWIFTSPH_HYDRO_PROPS_H

#include "kernel/kernel.h"

enum viscosity_switch { VISCOSITY_CONSTANT, VISCOSITY_MORRIS_MONAGHAN };

/* What the pressure force is written in: Price's (2012) density-energy
 * SPH, or Hopkins's (2013) pressure-energy SPH, whose pressure is the
 * smoothed P-bar = (gamma - 1) sum_j m_j u_j W_ij (smooth across contact
 * discontinuities, where rho and u jump but P does not). */
enum hydro_formulation { FORMULATION_DENSITY_ENERGY, FORMULATION_PRESSURE_ENERGY };

struct hydro_props {
  struct kernel kernel;
  enum hydro_formulation formulation;
  float eta;                /* resolution_eta: h = eta (m/rho)^(1/3) */
  float density_bias;       /* kernel_density_bias(kernel, eta): the part of
                               the self-contribution removed from rho */
  float h_tolerance;        /* relative tolerance of the ghost's h solve */
  int max_ghost_iterations; /* Newton-Raphson steps before a particle is
                               declared unconverged (it keeps its last h) */
  float h_max, h_min;       /* bounds of h in internal units */
  float gamma;              /* adiabatic index of the ideal gas */
  float u_min;              /* internal-energy floor */
  float cfl;                /* CFL_condition */
  enum viscosity_switch viscosity_switch;
  float alpha_visc;         /* constant viscosity, or the initial value */
  float alpha_visc_min, alpha_visc_max;
  float viscosity_length;   /* decay: tau = h / (viscosity_length c) */
  float beta_visc;          /* v_sig = c_i + c_j - beta mu_ij */
  int viscosity_reconstruction; /* mu_ij from velocities reconstructed to
                                   the pair's midpoint (hydro_iact.h) */
  float alpha_diffusion;    /* Price (2008) conduction; 0 switches it off */
  int limiter;              /* time-step limiter on/off */
  int limiter_max_bin_difference; /* neighbours at most this many bins up */
};

#endif
