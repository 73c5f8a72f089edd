/* physical_constants.h - the astronomers' units that text outputs name
 * beside cgs, and the constants of the physics (one place for both: the
 * snapshots' PhysicalConstants group lists them all).  The year is the Julian year (365.25 days) that unyt and
 * astropy mean by "yr", not SWIFT's tropical year (2e-5 shorter), so that
 * swiftsimio turns our times back into seconds exactly; the solar mass and
 * the parsec are SWIFT's (IAU 2015). */
#ifndef SWIFTSPH_IO_PHYSICAL_CONSTANTS_H
#define SWIFTSPH_IO_PHYSICAL_CONSTANTS_H

#define CONST_YEAR_CGS 3.15576e7            /* Julian year [s] */
#define CONST_SOLAR_MASS_CGS 1.98841e33     /* [g] */
#define CONST_PARSEC_CGS 3.08567758149e18   /* [cm] */

/* The constants of the physics (CODATA 2018), in the snapshots'
 * PhysicalConstants group too. */
#define CONST_NEWTON_G_CGS 6.67430e-8       /* [cm^3 g^-1 s^-2] */
#define CONST_BOLTZMANN_K_CGS 1.380649e-16  /* [erg K^-1] */
#define CONST_HYDROGEN_MASS_CGS 1.6735575e-24 /* hydrogen atom [g] */

#endif
