/* hydro.h - what happens to one particle outside the interaction loops.
 *
 * The per-cell tasks call these: the drift predicts a particle's state to a
 * later time, the ghost turns density sums into the smoothing length, the
 * equation of state and the switches, the kicks integrate velocity and
 * energy, the time step follows the CFL condition.  Equations:
 * docs/swiftsph/hydro.md. */
#ifndef SWIFTSPH_HYDRO_H
#define SWIFTSPH_HYDRO_H

#include "hydro/hydro_props.h"
#include "hydro/part.h"

/* Zeroes the density sums before the density loop. */
void hydro_init_density(struct part *p);

/* Zeroes the force results before the force loop. */
void hydro_init_force(struct part *p);

/* Predicts x, v, u, h and rho over dt (the "drift"), keeping pressure and
 * sound speed consistent with the predicted state. */
void hydro_drift(const struct hydro_props *hp, struct part *p,
                 struct xpart *xp, double dt);

/* The neighbour-number equation F(h) = n(h) h^3 - eta^3 = 0 (n the number
 * density sum) and dF/dh at the particle's current h. */
void hydro_h_equation(const struct hydro_props *hp, const struct part *p,
                      double *F, double *dF_dh);

/* Turns the density sums at the converged h into rho (less the kernel's
 * density bias, hydro_props.density_bias), the grad-h factor,
 * velocity divergence, Balsara switch, pressure and sound speed, and
 * advances the time-dependent viscosity over dt (the particle's last step),
 * then zeroes the force results. */
void hydro_end_density(const struct hydro_props *hp, struct part *p,
                       double dt);

/* Integrates v_full and u_full from ti_kick over dt (negative dt undoes part
 * of an earlier kick, as the limiter needs). */
void hydro_kick(const struct hydro_props *hp, const struct part *p,
                struct xpart *xp, double dt);

/* The CFL time step 2 CFL H / v_sig_max. */
double hydro_timestep(const struct hydro_props *hp, const struct part *p);

/* P = pressure_ratio (gamma - 1) rho u (the ratio is 1 for density-energy
 * SPH; for pressure-energy SPH the ghost sets it so that P is P-bar) and
 * c = sqrt(gamma P / rho). */
void hydro_set_pressure(const struct hydro_props *hp, struct part *p);

/* The scheme in words, with its reference (for the outputs' headers). */
const char *hydro_scheme_name(const struct hydro_props *hp);

#endif
