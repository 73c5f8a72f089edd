/* statistics.c - the conserved totals and statistics.txt.
 *
 * The file has SWIFT's columns in SWIFT's order, physics that swiftsph does
 * not have (sinks, stars, black holes, metals, cooling, MHD) as zeros, so
 * that tools written for SWIFT's statistics.txt read ours.  swiftsimio's
 * load_statistics reads the header: a line "# (N) meaning" per column,
 * each followed by "Unit = FACTOR UNIT" lines (the last one wins, hence
 * SWIFT's order: cgs first, then Msun, yr or Mpc), and the column labels
 * on the header's last line, split at runs of two or more spaces, which
 * become its attribute names (kin_energy, com_x, ...) - so the labels are
 * SWIFT's, at most 13 characters in 14-wide fields.  A meaning ends at its
 * first '.', as swiftsimio takes it, and must differ from every other. */
#include "engine/statistics.h"

#include <math.h>
#include <string.h>

#include "io/physical_constants.h"

/* ---- the totals ------------------------------------------------------ */

static void add_motion(struct conserved *c, double m, const double x[3],
                       const double v[3]) {
  c->mass += m;
  c->kinetic += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int k = 0; k < 3; k++) {
    c->com[k] += m * x[k];
    c->momentum[k] += m * v[k];
  }
  c->angular_momentum[0] += m * (x[1] * v[2] - x[2] * v[1]);
  c->angular_momentum[1] += m * (x[2] * v[0] - x[0] * v[2]);
  c->angular_momentum[2] += m * (x[0] * v[1] - x[1] * v[0]);
}

/* Dark matter's velocity at the time its top cell was drifted to: v_full
 * is at the kick time, half a step away. */
static void add_dark_matter(const struct engine *e, const struct cell *T,
                            struct conserved *c) {
  for (int i = 0; i < T->grav.count; i++) {
    const struct gpart *g = &T->grav.parts[i];
    c->potential += 0.5 * g->mass * g->potential;
    if (g->type != GPART_DARK_MATTER) continue;
    const double dt = (double)(T->ti_drift - g->ti_kick) * e->tl.time_base;
    double v[3];
    for (int k = 0; k < 3; k++) v[k] = g->v_full[k] + g->a_grav[k] * dt;
    add_motion(c, g->mass, g->x, v);
    c->dark_matter_mass += g->mass;
  }
}

void statistics_conserved(const struct engine *e, struct conserved *c) {
  memset(c, 0, sizeof *c);
  const struct space *s = &e->space;
  const double gm1 = e->hydro.gamma - 1;
  for (size_t i = 0; i < s->nr_parts; i++) {
    const struct part *p = &s->parts[i];
    const double v[3] = {p->v[0], p->v[1], p->v[2]};
    add_motion(c, p->mass, p->x, v);
    c->gas_mass += p->mass;
    c->internal += p->mass * p->u;
    if (p->rho > 0) c->entropy += p->mass * gm1 * p->u / pow(p->rho, gm1);
  }
  for (int t = 0; t < s->nr_top; t++)
    if (s->top[t].local) add_dark_matter(e, &s->top[t], c);
  /* every member is a double: the ranks' totals add up member by member */
  domain_sum_doubles(&e->dom, (double *)c, (int)(sizeof *c / sizeof(double)));
  if (c->mass > 0)
    for (int k = 0; k < 3; k++) c->com[k] /= c->mass;
}

/* ---- the columns ----------------------------------------------------- */

enum column {
  COL_STEP, COL_TIME, COL_A, COL_Z,
  COL_TOTAL_MASS, COL_GAS_MASS, COL_DM_MASS, COL_SINK_MASS, COL_STAR_MASS,
  COL_BH_MASS, COL_GAS_Z_MASS, COL_STAR_Z_MASS, COL_BH_Z_MASS,
  COL_KINETIC, COL_INTERNAL, COL_POTENTIAL, COL_RADIATED, COL_ENTROPY,
  COL_COM, COL_MOMENTUM = COL_COM + 3, COL_ANGULAR_MOMENTUM = COL_MOMENTUM + 3,
  COL_BH_ACCRETION_RATE = COL_ANGULAR_MOMENTUM + 3, COL_BH_ACCRETED_MASS,
  COL_BH_SUBGRID_MASS, COL_GAS_H_MASS, COL_GAS_H2_MASS, COL_GAS_HI_MASS,
  COL_GAS_HE_MASS, COL_MAGNETIC_ENERGY, COL_DIVB_ERROR, COL_CROSS_HELICITY,
  COL_MAGNETIC_HELICITY, COL_BH_LUMINOSITY, COL_BH_JET_POWER,
  COLUMN_COUNT
};

enum quantity {
  Q_NONE, Q_TIME, Q_MASS, Q_LENGTH, Q_ENERGY, Q_ENTROPY, Q_MOMENTUM,
  Q_ANGULAR_MOMENTUM, Q_MASS_RATE, Q_POWER, Q_CROSS_HELICITY, Q_HELICITY
};

struct column_spec {
  const char *label;   /* SWIFT's: swiftsimio's attribute name */
  const char *meaning;
  enum quantity quantity;
};

static const struct column_spec columns[COLUMN_COUNT] = {
    [COL_STEP] = {"Step", "Step during which the line was written", Q_NONE},
    [COL_TIME] = {"Time", "Time of the line, on the run's clock (no cosmology: "
                  "not since the Big Bang)", Q_TIME},
    [COL_A] = {"a", "Scale factor (always 1: no cosmology)", Q_NONE},
    [COL_Z] = {"z", "Redshift (always 0)", Q_NONE},
    [COL_TOTAL_MASS] = {"Total mass", "Mass of all the particles", Q_MASS},
    [COL_GAS_MASS] = {"Gas mass", "Mass of the gas (particle type 0)", Q_MASS},
    [COL_DM_MASS] = {"DM mass", "Mass of the dark matter (particle types 1 and 2)",
                     Q_MASS},
    [COL_SINK_MASS] = {"Sink mass", "Mass of the sinks (particle type 3; none "
                       "in swiftsph)", Q_MASS},
    [COL_STAR_MASS] = {"Star mass", "Mass of the stars (particle type 4; none)",
                       Q_MASS},
    [COL_BH_MASS] = {"BH mass", "Mass of the black holes (particle type 5; none)",
                     Q_MASS},
    [COL_GAS_Z_MASS] = {"Gas Z mass", "Metal mass in the gas (no chemistry: 0)",
                        Q_MASS},
    [COL_STAR_Z_MASS] = {"Star Z mass", "Metal mass in the stars (0)", Q_MASS},
    [COL_BH_Z_MASS] = {"BH Z mass", "Metal mass in the black holes (0)", Q_MASS},
    [COL_KINETIC] = {"Kin. Energy", "Kinetic energy, the sum of m v^2 / 2 "
                     "(physical)", Q_ENERGY},
    [COL_INTERNAL] = {"Int. Energy", "Internal energy of the gas, the sum of m u "
                      "(physical)", Q_ENERGY},
    [COL_POTENTIAL] = {"Pot. energy", "Gravitational potential energy, half the "
                       "sum of m phi (physical; 0 without gravity)", Q_ENERGY},
    [COL_RADIATED] = {"Rad. energy", "Energy radiated by the gas (no cooling: 0)",
                      Q_ENERGY},
    [COL_ENTROPY] = {"Gas Entropy", "Entropy of the gas, the sum of m P / rho^gamma "
                     "(physical)", Q_ENTROPY},
    [COL_COM] = {"CoM x", "Centre of mass, x (comoving)", Q_LENGTH},
    [COL_COM + 1] = {"CoM y", "Centre of mass, y (comoving)", Q_LENGTH},
    [COL_COM + 2] = {"CoM z", "Centre of mass, z (comoving)", Q_LENGTH},
    [COL_MOMENTUM] = {"Mom. x", "Momentum, x (comoving)", Q_MOMENTUM},
    [COL_MOMENTUM + 1] = {"Mom. y", "Momentum, y (comoving)", Q_MOMENTUM},
    [COL_MOMENTUM + 2] = {"Mom. z", "Momentum, z (comoving)", Q_MOMENTUM},
    [COL_ANGULAR_MOMENTUM] = {"Ang. mom. x", "Angular momentum about the origin, x "
                              "(comoving)", Q_ANGULAR_MOMENTUM},
    [COL_ANGULAR_MOMENTUM + 1] = {"Ang. mom. y", "Angular momentum about the "
                                  "origin, y (comoving)", Q_ANGULAR_MOMENTUM},
    [COL_ANGULAR_MOMENTUM + 2] = {"Ang. mom. z", "Angular momentum about the "
                                  "origin, z (comoving)", Q_ANGULAR_MOMENTUM},
    [COL_BH_ACCRETION_RATE] = {"BH acc. rate", "Accretion rate of the black "
                               "holes (0)", Q_MASS_RATE},
    [COL_BH_ACCRETED_MASS] = {"BH acc. mass", "Mass accreted by the black holes "
                              "(0)", Q_MASS},
    [COL_BH_SUBGRID_MASS] = {"BH sub. mass", "Subgrid mass of the black holes (0)",
                             Q_MASS},
    [COL_GAS_H_MASS] = {"Gas H mass", "Hydrogen mass in the gas (0)", Q_MASS},
    [COL_GAS_H2_MASS] = {"Gas H2 mass", "Molecular hydrogen mass in the gas (0)",
                         Q_MASS},
    [COL_GAS_HI_MASS] = {"Gas HI mass", "Atomic hydrogen mass in the gas (0)",
                         Q_MASS},
    [COL_GAS_HE_MASS] = {"Gas He mass", "Helium mass in the gas (0)", Q_MASS},
    [COL_MAGNETIC_ENERGY] = {"Mag. Energy", "Magnetic energy (no MHD: 0)", Q_ENERGY},
    [COL_DIVB_ERROR] = {"DivB err", "Divergence error of the magnetic field (0)",
                        Q_NONE},
    [COL_CROSS_HELICITY] = {"Cr. Helicity", "Cross helicity, the sum of v B (0)",
                            Q_CROSS_HELICITY},
    [COL_MAGNETIC_HELICITY] = {"Mag. Helicity", "Magnetic helicity, the sum of "
                               "A B (0)", Q_HELICITY},
    [COL_BH_LUMINOSITY] = {"BH bol. lum.", "Bolometric luminosity of the black "
                           "holes (0)", Q_POWER},
    [COL_BH_JET_POWER] = {"BH jet power", "Jet power of the black holes (0)",
                          Q_POWER},
};

/* ---- units ----------------------------------------------------------- */

/* A unit beside cgs that a quantity is also given in. */
struct extra_unit {
  const char *name;
  double cgs; /* its size in cgs */
};

struct quantity_unit {
  float exponents[UNIT_BASE_COUNT]; /* mass, length, time, current, temp. */
  const char *cgs_name;
  struct extra_unit extra[2];       /* name NULL: none */
};

/* The entropy's exponents depend on gamma: see entropy_unit(). */
static const struct quantity_unit quantity_units[] = {
    [Q_TIME] = {{0, 0, 1, 0, 0}, "s", {{"yr", CONST_YEAR_CGS},
                                       {"Myr", 1e6 * CONST_YEAR_CGS}}},
    [Q_MASS] = {{1, 0, 0, 0, 0}, "gram", {{"Msun", CONST_SOLAR_MASS_CGS}, {0}}},
    [Q_LENGTH] = {{0, 1, 0, 0, 0}, "cm", {{"pc", CONST_PARSEC_CGS},
                                          {"Mpc", 1e6 * CONST_PARSEC_CGS}}},
    [Q_ENERGY] = {{1, 2, -2, 0, 0}, "erg", {{0}, {0}}},
    [Q_MOMENTUM] = {{1, 1, -1, 0, 0}, "gram * cm * s**-1", {{0}, {0}}},
    [Q_ANGULAR_MOMENTUM] = {{1, 2, -1, 0, 0}, "gram * cm**2 * s**-1", {{0}, {0}}},
    [Q_MASS_RATE] = {{1, 0, -1, 0, 0}, "gram * s**-1",
                     {{"Msun/yr", CONST_SOLAR_MASS_CGS / CONST_YEAR_CGS}, {0}}},
    [Q_POWER] = {{1, 2, -3, 0, 0}, "erg * s**-1", {{0}, {0}}},
    /* v B and A B, with B in gram s^-2 A^-1 */
    [Q_CROSS_HELICITY] = {{1, 1, -3, -1, 0}, "gram * cm * s**-3 * A**-1",
                          {{0}, {0}}},
    [Q_HELICITY] = {{2, 1, -4, -2, 0}, "gram**2 * cm * s**-4 * A**-2", {{0}, {0}}},
};

/* x as unyt reads an exponent: "p/q" when a fraction with a small
 * denominator is x to float precision (gamma is a float), so that 5/3's
 * entropy unit is exactly gram**(1/3) * cm**4 and converts to other
 * units; else x in decimals. */
static void exponent_text(double x, char *buf, size_t size) {
  for (int q = 1; q <= 1000; q++) {
    double p = round(x * q);
    if (fabs(p / q - x) < 1e-6) {
      if (q == 1)
        snprintf(buf, size, "%.0f", p);
      else
        snprintf(buf, size, "%.0f/%d", p, q);
      return;
    }
  }
  snprintf(buf, size, "%.9g", x);
}

/* m P / rho^gamma: mass^(2-gamma) length^(3 gamma-1) time^-2. */
static void entropy_unit(double gamma, struct quantity_unit *q, char *name,
                         size_t size) {
  char m[32], l[32];
  exponent_text(2 - gamma, m, sizeof m);
  exponent_text(3 * gamma - 1, l, sizeof l);
  snprintf(name, size, "gram**(%s) * cm**(%s) * s**-2", m, l);
  *q = (struct quantity_unit){{(float)(2 - gamma), (float)(3 * gamma - 1), -2, 0, 0},
                              name, {{0}, {0}}};
}

/* Ten significant digits, not SWIFT's seven: the factor is what a reader
 * multiplies every value by. */
static void write_units(FILE *f, const struct unit_system *u,
                        const struct quantity_unit *q) {
  const double cgs = units_cgs_factor(u, q->exponents);
  fprintf(f, "#      Unit = %.9e %s\n", cgs, q->cgs_name);
  for (int k = 0; k < 2 && q->extra[k].name; k++)
    fprintf(f, "#      Unit = %.9e %s\n", cgs / q->extra[k].cgs, q->extra[k].name);
}

static void write_column_doc(FILE *f, const struct unit_system *u, double gamma,
                             int index) {
  const struct column_spec *c = &columns[index];
  fprintf(f, "# (%d) %s\n", index, c->meaning);
  if (c->quantity == Q_NONE) {
    fputs("#      Unit = dimensionless\n", f);
  } else if (c->quantity == Q_ENTROPY) {
    struct quantity_unit q;
    char name[96];
    entropy_unit(gamma, &q, name, sizeof name);
    write_units(f, u, &q);
  } else {
    write_units(f, u, &quantity_units[c->quantity]);
  }
}

void statistics_write_header(FILE *f, const struct unit_system *u, double gamma) {
  fputs("# statistics.txt of swiftsph: the totals over all particles, one line "
        "every Statistics:delta_time\n"
        "# Values are in the run's internal units; below each column, its "
        "unit in cgs (and in astronomers' units)\n#\n", f);
  for (int i = 0; i < COLUMN_COUNT; i++) write_column_doc(f, u, gamma, i);
  fputs("#\n#", f);
  for (int i = 0; i < COLUMN_COUNT; i++) {
    char number[8];
    snprintf(number, sizeof number, "(%d)", i);
    fprintf(f, i ? " %14s" : "%14s", number);
  }
  fputs("\n#", f);
  for (int i = 0; i < COLUMN_COUNT; i++)
    fprintf(f, i ? " %14s" : "%14s", columns[i].label);
  fputc('\n', f);
  fflush(f);
}

void statistics_write_line(FILE *f, long long step, double time,
                           const struct conserved *c) {
  double v[COLUMN_COUNT] = {
      [COL_TIME] = time, [COL_A] = 1.0, [COL_Z] = 0.0,
      [COL_TOTAL_MASS] = c->mass, [COL_GAS_MASS] = c->gas_mass,
      [COL_DM_MASS] = c->dark_matter_mass, [COL_KINETIC] = c->kinetic,
      [COL_INTERNAL] = c->internal, [COL_POTENTIAL] = c->potential,
      [COL_ENTROPY] = c->entropy};
  for (int k = 0; k < 3; k++) {
    v[COL_COM + k] = c->com[k];
    v[COL_MOMENTUM + k] = c->momentum[k];
    v[COL_ANGULAR_MOMENTUM + k] = c->angular_momentum[k];
  }
  fprintf(f, " %14lld", step);
  for (int i = COL_TIME; i < COLUMN_COUNT; i++)
    fprintf(f, i == COL_A || i == COL_Z ? " %14.7f" : " %14.7e", v[i]);
  fputc('\n', f);
  fflush(f);
}
