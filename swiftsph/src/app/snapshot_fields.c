/* snapshot_fields.c - the one place that says what a snapshot holds.
 *
 * PartType0 is the gas (written when the run has gas) and PartType1 the
 * dark matter (the gparts of type GPART_DARK_MATTER, written when there are
 * any), with SWIFT's dataset names, descriptions and unit exponents (mass,
 * length, time, current, temperature, and the power of the scale factor),
 * plus what the metadata groups say about the run: HydroScheme,
 * GravityScheme, the Policy flags, Parameters, the physical constants and
 * the top-level cell grid the particles are stored in the order of.  After
 * each snapshot the series' XDMF file (<basename>.xmf) is rewritten.
 *
 * Gas values that struct part holds are read in place with its stride.
 * What is derived (entropies) or lives in the gas particle's gpart
 * (potential, gravitational acceleration) is first gathered into one
 * gas_row per particle; the dark-matter gparts, interleaved with the gas's
 * in the gpart array, are gathered into dark_matter_rows.  The writer then
 * reads the rows with their own stride, so every group goes through the same
 * field table and the same snapshot_write call.
 *
 * With gravity the gas also gets Potentials; Snapshots:accelerations adds
 * Accelerations (the total: hydro plus gravity) to every group. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "gravity/gpart.h"
#include "io/physical_constants.h"
#include "io/snapshot.h"
#include "io/xdmf.h"

/* What PartType0 writes that struct part does not hold as written. */
struct gas_row {
  double x[3];           /* inside the box when it is periodic */
  float entropy;
  float potential;       /* its gpart's (runs with gravity) */
  float acceleration[3]; /* a_hydro, plus its gpart's a_grav with gravity */
};

/* What PartType1 writes of one dark-matter gpart. */
struct dark_matter_row {
  double x[3];
  float v[3]; /* v_full extrapolated from its last kick to the snapshot */
  float acceleration[3];
  float mass, softening, potential;
  long long id;
};

/* A quantity's unit exponents (enum unit_base order) and a-scale exponent. */
struct dimension {
  float exponents[UNIT_BASE_COUNT];
  float a;
};

static const struct dimension NUMBER = {{0, 0, 0, 0, 0}, 0};
static const struct dimension MASS = {{1, 0, 0, 0, 0}, 0};
static const struct dimension COMOVING_LENGTH = {{0, 1, 0, 0, 0}, 1};
static const struct dimension VELOCITY = {{0, 1, -1, 0, 0}, 0};
static const struct dimension ACCELERATION = {{0, 1, -2, 0, 0}, 1};
static const struct dimension SPECIFIC_ENERGY = {{0, 2, -2, 0, 0}, 0};
static const struct dimension POTENTIAL = {{0, 2, -2, 0, 0}, -1};
static const struct dimension DENSITY = {{1, -3, 0, 0, 0}, -3};
static const struct dimension PRESSURE = {{1, -1, -2, 0, 0}, -3};

static const char ACCELERATIONS_DESCRIPTION[] =
    "Total accelerations of the particles (hydrodynamic plus gravitational) "
    "from the last force calculation";

/* The fields of one particle group.  MAX_FIELDS is above the most any group
 * has (the gas: 10, plus Potentials and Accelerations). */
enum { MAX_FIELDS = 16 };

struct field_list {
  struct io_field items[MAX_FIELDS];
  int count;
};

static void add_field(struct field_list *l, const char *name, const char *description,
                      enum io_type type, int components, const void *data, size_t stride,
                      struct dimension d) {
  struct io_field *f = &l->items[l->count++];
  *f = (struct io_field){.name = name,
                         .description = description,
                         .type = type,
                         .components = components,
                         .data = data,
                         .stride = stride,
                         .a_exponent = d.a};
  memcpy(f->exponents, d.exponents, sizeof f->exponents);
}

/* Everything gathered for one snapshot, freed together. */
/* Parameters as attributes: names from the table, values copied. */
struct parameter_list {
  struct io_attribute *items;
  char (*text)[256];
  int count, capacity;
};

static int parameter_list_alloc(struct parameter_list *l, int capacity) {
  l->capacity = capacity;
  l->items = calloc((size_t)capacity, sizeof *l->items);
  l->text = calloc((size_t)capacity, sizeof *l->text);
  return l->items && l->text ? 0 : -1;
}

static void parameter_list_free(struct parameter_list *l) {
  free(l->items);
  free(l->text);
}

struct snapshot_data {
  struct gas_row *gas;
  struct dark_matter_row *dark_matter;
  size_t nr_dark_matter;
  struct parameter_list parameters, unused;
  double initial_mass[SNAPSHOT_PARTICLE_TYPES];
};

static void free_snapshot_data(struct snapshot_data *d) {
  free(d->gas);
  free(d->dark_matter);
  parameter_list_free(&d->parameters);
  parameter_list_free(&d->unused);
}

/* ---- Gathering ------------------------------------------------------------- */

static void collect_parameter(void *ctx, const char *name, const char *value) {
  struct parameter_list *l = ctx;
  if (l->count == l->capacity) return;
  char *text = l->text[l->count];
  snprintf(text, sizeof l->text[0], "%s", value);
  l->items[l->count++] = (struct io_attribute){name, text, 0};
}

/* The gpart linked to gas particle i, or NULL (with err set) when the link
 * is broken. */
static const struct gpart *linked_gpart(const struct space *s, size_t i,
                                        struct sph_error *err) {
  const long long link = s->xparts ? s->xparts[i].gpart : -1;
  if (link >= 0 && (size_t)link < s->nr_gparts) return &s->gparts[link];
  sph_fail(err, "snapshot: gas particle %zu (ID %lld) has no gpart (link %lld, %zu gparts)",
           i, s->parts[i].id, link, s->nr_gparts);
  return NULL;
}

static int fill_gas_rows(const struct engine *e, struct gas_row *rows,
                         struct sph_error *err) {
  const struct space *s = &e->space;
  const float gm1 = e->hydro.gamma - 1.f;
  for (size_t i = 0; i < s->nr_parts; i++) {
    const struct part *p = &s->parts[i];
    struct gas_row *row = &rows[i];
    memcpy(row->x, p->x, sizeof row->x);
    if (s->periodic) space_wrap_position(s, row->x);
    row->entropy = gm1 * p->u / powf(p->rho, gm1);
    memcpy(row->acceleration, p->a_hydro, sizeof row->acceleration);
    row->potential = 0.f;
    if (!e->with_gravity) continue;
    const struct gpart *g = linked_gpart(s, i, err);
    if (!g) return -1;
    row->potential = g->potential;
    for (int k = 0; k < 3; k++)
      row->acceleration[k] += g->a_grav[k];
  }
  return 0;
}

static size_t count_dark_matter(const struct space *s) {
  size_t n = 0;
  for (size_t j = 0; j < s->nr_gparts; j++)
    n += s->gparts[j].type == GPART_DARK_MATTER;
  return n;
}

/* The velocity at the snapshot's time (tick ti, which the particles were
 * drifted to), as the drift predicts the gas's: v_full was kicked to
 * ti_kick, and a_grav carries it on to ti. */
static void fill_dark_matter_row(const struct engine *e, const struct gpart *g,
                                 integertime_t ti, struct dark_matter_row *row) {
  const float dt = (float)((double)(ti - g->ti_kick) * e->tl.time_base);
  memcpy(row->x, g->x, sizeof row->x);
  if (e->space.periodic) space_wrap_position(&e->space, row->x);
  for (int k = 0; k < 3; k++) {
    row->v[k] = g->v_full[k] + g->a_grav[k] * dt;
    row->acceleration[k] = g->a_grav[k];
  }
  row->mass = g->mass;
  row->softening = g->epsilon;
  row->potential = g->potential;
  row->id = g->id;
}

static void fill_dark_matter_rows(const struct engine *e, integertime_t ti,
                                  struct dark_matter_row *rows) {
  const struct space *s = &e->space;
  size_t n = 0;
  for (size_t j = 0; j < s->nr_gparts; j++) {
    if (s->gparts[j].type == GPART_DARK_MATTER)
      fill_dark_matter_row(e, &s->gparts[j], ti, &rows[n++]);
  }
}

/* Each type's mean particle mass.  swiftsph never changes a particle's
 * mass, so the mean now is the mean at the start (InitialMassTable). */
static void mean_masses(const struct engine *e, struct snapshot_data *d) {
  double gas = 0.0, dark_matter = 0.0;
  for (size_t i = 0; i < e->space.nr_parts; i++)
    gas += e->space.parts[i].mass;
  for (size_t j = 0; j < d->nr_dark_matter; j++)
    dark_matter += d->dark_matter[j].mass;
  if (e->space.nr_parts) d->initial_mass[0] = gas / (double)e->space.nr_parts;
  if (d->nr_dark_matter) d->initial_mass[1] = dark_matter / (double)d->nr_dark_matter;
}

static int gather(const struct engine *e, const struct params *params,
                  integertime_t ti, struct snapshot_data *d, struct sph_error *err) {
  const size_t nr_parts = e->space.nr_parts;
  d->nr_dark_matter = count_dark_matter(&e->space);
  int nr_parameters;
  app_parameter_table(&nr_parameters);
  d->gas = malloc((nr_parts ? nr_parts : 1) * sizeof *d->gas);
  d->dark_matter =
      malloc((d->nr_dark_matter ? d->nr_dark_matter : 1) * sizeof *d->dark_matter);
  if (!d->gas || !d->dark_matter ||
      parameter_list_alloc(&d->parameters, nr_parameters) < 0 ||
      parameter_list_alloc(&d->unused, nr_parameters) < 0)
    return sph_fail(err,
                    "snapshot: out of memory for %zu gas and %zu dark-matter particles",
                    nr_parts, d->nr_dark_matter);
  if (fill_gas_rows(e, d->gas, err) < 0) return -1;
  fill_dark_matter_rows(e, ti, d->dark_matter);
  mean_masses(e, d);
  params_foreach(params, collect_parameter, &d->parameters);
  params_foreach_unused(params, collect_parameter, &d->unused);
  return 0;
}

/* ---- The field tables ------------------------------------------------------ */

/* P / rho^gamma: M^(1 - gamma) L^(3 gamma - 1) t^-2. */
static struct dimension entropy_dimension(float gamma) {
  return (struct dimension){{1 - gamma, 3 * gamma - 1, -2, 0, 0}, 0};
}

static void gas_fields(const struct engine *e, const struct gas_row *rows,
                       int with_accelerations, struct field_list *l) {
  const struct part *p = e->space.parts;
  const size_t stride = sizeof *p, row_stride = sizeof *rows;
  add_field(l, "Coordinates", "Co-moving positions of the particles", IO_DOUBLE, 3, rows->x,
            row_stride, COMOVING_LENGTH);
  add_field(l, "Velocities", "Peculiar velocities of the particles", IO_FLOAT, 3, p->v,
            stride, VELOCITY);
  add_field(l, "Masses", "Masses of the particles", IO_FLOAT, 1, &p->mass, stride, MASS);
  add_field(l, "SmoothingLengths",
            "Co-moving smoothing lengths (FWHM of the kernel) of the particles", IO_FLOAT,
            1, &p->h, stride, COMOVING_LENGTH);
  add_field(l, "InternalEnergies",
            "Co-moving thermal energies per unit mass of the particles", IO_FLOAT, 1, &p->u,
            stride, SPECIFIC_ENERGY);
  add_field(l, "Densities", "Co-moving mass densities of the particles", IO_FLOAT, 1,
            &p->rho, stride, DENSITY);
  add_field(l, "Pressures", "Co-moving pressures of the particles", IO_FLOAT, 1,
            &p->pressure, stride, PRESSURE);
  add_field(l, "Entropies", "Co-moving entropies per unit mass of the particles", IO_FLOAT,
            1, &rows->entropy, row_stride, entropy_dimension(e->hydro.gamma));
  add_field(l, "ParticleIDs", "Unique IDs of the particles", IO_INT64, 1, &p->id, stride,
            NUMBER);
  add_field(l, "ViscosityParameters", "Artificial viscosity alpha", IO_FLOAT, 1,
            &p->alpha_visc, stride, NUMBER);
  if (e->with_gravity)
    add_field(l, "Potentials",
              "Co-moving gravitational potential at position of the particles", IO_FLOAT,
              1, &rows->potential, row_stride, POTENTIAL);
  if (with_accelerations)
    add_field(l, "Accelerations", ACCELERATIONS_DESCRIPTION, IO_FLOAT, 3,
              rows->acceleration, row_stride, ACCELERATION);
}

static void dark_matter_fields(const struct dark_matter_row *rows, int with_accelerations,
                               struct field_list *l) {
  const size_t stride = sizeof *rows;
  add_field(l, "Coordinates", "Co-moving position of the particles", IO_DOUBLE, 3, rows->x,
            stride, COMOVING_LENGTH);
  add_field(l, "Velocities",
            "Peculiar velocities of the particles. This is a * dx/dt where x is the "
            "co-moving position of the particles.",
            IO_FLOAT, 3, rows->v, stride, VELOCITY);
  add_field(l, "Masses", "Masses of the particles", IO_FLOAT, 1, &rows->mass, stride, MASS);
  add_field(l, "ParticleIDs", "Unique ID of the particles", IO_INT64, 1, &rows->id, stride,
            NUMBER);
  add_field(l, "Softenings",
            "Co-moving Plummer-equivalent softening lengths of the particles.", IO_FLOAT, 1,
            &rows->softening, stride, COMOVING_LENGTH);
  add_field(l, "Potentials", "Gravitational potentials of the particles", IO_FLOAT, 1,
            &rows->potential, stride, POTENTIAL);
  if (with_accelerations)
    add_field(l, "Accelerations", ACCELERATIONS_DESCRIPTION, IO_FLOAT, 3,
              rows->acceleration, stride, ACCELERATION);
}

/* ---- The scheme groups ----------------------------------------------------- */

enum { MAX_SCHEME_ATTRIBUTES = 40 }; /* HydroScheme has 34 */

struct attribute_list {
  struct io_attribute items[MAX_SCHEME_ATTRIBUTES];
  int count;
};

static void add_text(struct attribute_list *l, const char *name, const char *text) {
  l->items[l->count++] = (struct io_attribute){name, text, 0};
}

static void add_number(struct attribute_list *l, const char *name, double number) {
  l->items[l->count++] = (struct io_attribute){name, NULL, number};
}

/* The kernel and the smoothing-length solve (hydro/ghost.c).  The solve
 * stops at a relative change of h below h_tolerance: the neighbour number
 * (~ h^3) is then within (1 + tolerance)^3 - 1 of its target, SWIFT's
 * "Kernel delta N_ngb". */
static void hydro_kernel(const struct hydro_props *hp, struct attribute_list *l) {
  const double target = kernel_neighbour_number(&hp->kernel, hp->eta);
  const double tolerance = hp->h_tolerance;
  add_text(l, "Kernel function", hp->kernel.name);
  add_number(l, "Kernel target N_ngb", target);
  add_number(l, "Kernel delta N_ngb", (pow(1.0 + tolerance, 3) - 1.0) * target);
  add_number(l, "Kernel eta", hp->eta);
  add_number(l, "Kernel gamma", hp->kernel.gamma);
  add_text(l, "Neighbour number definition", "unweighted");
  add_number(l, "Smoothing length tolerance", hp->h_tolerance);
  add_number(l, "Maximal smoothing length [internal units]", hp->h_max);
  add_number(l, "Minimal smoothing length [internal units]", hp->h_min);
  add_number(l, "Max ghost iterations", hp->max_ghost_iterations);
}

static void hydro_viscosity(const struct hydro_props *hp, struct attribute_list *l) {
  add_text(l, "Viscosity Model",
           hp->viscosity_switch == VISCOSITY_CONSTANT
               ? "constant alpha with Balsara switch"
               : "Morris & Monaghan (1997) with Balsara switch");
  add_number(l, "Alpha viscosity", hp->alpha_visc);
  add_number(l, "Alpha viscosity (min)", hp->alpha_visc_min);
  add_number(l, "Alpha viscosity (max)", hp->alpha_visc_max);
  add_number(l, "Viscosity decay length [internal units]", hp->viscosity_length);
  add_number(l, "Beta viscosity", hp->beta_visc);
  add_number(l, "Viscosity reconstruction", hp->viscosity_reconstruction);
}

/* The conduction coefficient is a constant (no switch): its range is the
 * one value and its growth rate, SWIFT's "Diffusion beta", 0. */
static void hydro_diffusion(const struct hydro_props *hp, struct attribute_list *l) {
  add_text(l, "Thermal Conductivity Model",
           hp->alpha_diffusion > 0 ? "Price (2008) with a constant alpha"
                                   : "No thermal conductivity");
  add_number(l, "Diffusion alpha", hp->alpha_diffusion);
  add_number(l, "Diffusion alpha (min)", hp->alpha_diffusion);
  add_number(l, "Diffusion alpha (max)", hp->alpha_diffusion);
  add_number(l, "Diffusion beta", 0.0);
}

/* The gas and its floor: SPH:minimal_temperature (K) in the internal
 * temperature unit, and the energy floor it sets (app_hydro_props). */
static void hydro_gas(const struct hydro_props *hp, const struct app_run *run,
                      struct attribute_list *l) {
  add_text(l, "Equation of state", "Ideal gas");
  add_number(l, "Adiabatic index", hp->gamma);
  add_number(l, "Minimal temperature",
             params_double(run->params, "SPH:minimal_temperature") /
                 run->units.temperature_cgs);
  add_number(l, "Minimal energy per unit mass [internal units]", hp->u_min);
  add_number(l, "Hydrogen mass fraction",
             params_double(run->params, "SPH:H_mass_fraction"));
  add_text(l, "Pressure floor", "none");
}

static void hydro_scheme(const struct hydro_props *hp, const struct app_run *run,
                         struct attribute_list *l) {
  add_text(l, "Scheme",
           hp->formulation == FORMULATION_PRESSURE_ENERGY
               ? "Pressure-Energy SPH with grad-h (Hopkins 2013)"
               : "Density-Energy SPH with grad-h (Price 2012)");
  add_number(l, "Dimension", 3);
  hydro_kernel(hp, l);
  hydro_gas(hp, run, l);
  add_number(l, "CFL parameter", hp->cfl);
  if (hp->limiter)
    add_number(l, "Maximal time-bin difference between neighbours",
               hp->limiter_max_bin_difference);
  hydro_viscosity(hp, l);
  hydro_diffusion(hp, l);
  add_text(l, "MHD Flavour", "No MHD");
  add_text(l, "MHD Scheme", "No MHD scheme");
}

/* SWIFT's names where SWIFT writes the quantity. */
static void gravity_scheme(const struct gravity_props *g, struct attribute_list *l) {
  add_number(l, "Gravitational constant [internal units]", g->G);
  add_number(l, "Time integration eta", g->eta);
  add_number(l,
             "Maximal physical DM softening length (Plummer equivalent) "
             "[internal units]",
             g->epsilon_dm);
  add_number(l,
             "Maximal physical baryon softening length (Plummer equivalent) "
             "[internal units]",
             g->epsilon_baryon);
  add_text(l, "MAC", g->mac == GRAVITY_MAC_ADAPTIVE ? "adaptive" : "geometric");
  add_number(l, "Opening angle", g->theta_cr);
  add_number(l, "Adaptive MAC tolerance (epsilon_fmm)", g->epsilon_fmm);
  if (!g->periodic) return;
  add_number(l, "Mesh side-length", g->mesh_side_length);
  add_number(l, "Mesh a_smooth", g->a_smooth);
  add_number(l, "Mesh r_cut_max ratio", g->r_cut_max);
  add_number(l, "Mesh r_cut_min ratio", g->r_cut_min);
}

/* ---- The snapshot ---------------------------------------------------------- */

/* An IC file's gas: what SWIFT's (and our) IC reader reads, under the
 * names it reads them by (the snapshot's SmoothingLengths and
 * InternalEnergies are SmoothingLength and InternalEnergy there). */
static void gas_ic_fields(const struct engine *e, const struct gas_row *rows,
                          struct field_list *l) {
  const struct part *p = e->space.parts;
  const size_t stride = sizeof *p;
  add_field(l, "Coordinates", "Co-moving positions of the particles", IO_DOUBLE, 3, rows->x,
            sizeof *rows, COMOVING_LENGTH);
  add_field(l, "Velocities", "Peculiar velocities of the particles", IO_FLOAT, 3, p->v,
            stride, VELOCITY);
  add_field(l, "Masses", "Masses of the particles", IO_FLOAT, 1, &p->mass, stride, MASS);
  add_field(l, "SmoothingLength", "Co-moving smoothing lengths of the particles",
            IO_FLOAT, 1, &p->h, stride, COMOVING_LENGTH);
  add_field(l, "InternalEnergy", "Thermal energies per unit mass of the particles",
            IO_FLOAT, 1, &p->u, stride, SPECIFIC_ENERGY);
  add_field(l, "ParticleIDs", "Unique IDs of the particles", IO_INT64, 1, &p->id, stride,
            NUMBER);
}

/* ---- The run's description -------------------------------------------------- */

/* SWIFT's engine policies that describe swiftsph's run: libquicksched's
 * threads steal work; with gravity every step remakes the multipoles from
 * the particles (module_gravity.c). */
static unsigned run_policies(const struct engine *e) {
  unsigned policies = SNAPSHOT_POLICY_STEAL;
  if (e->with_hydro) policies |= SNAPSHOT_POLICY_HYDRO;
  if (e->with_hydro && e->hydro.limiter) policies |= SNAPSHOT_POLICY_TIME_STEP_LIMITER;
  if (e->with_gravity)
    policies |= SNAPSHOT_POLICY_SELF_GRAVITY | SNAPSHOT_POLICY_RECONSTRUCT_MULTIPOLES;
  return policies;
}

enum { CONSTANTS = 6 };

/* The constants swiftsph knows (io/physical_constants.h), under SWIFT's
 * names where SWIFT has them; G is the run's (PhysicalConstants:G or
 * CODATA's in the run's units) when it has gravity. */
static void physical_constants(const struct engine *e, const struct unit_system *u,
                               struct io_constant c[CONSTANTS]) {
  const float g_exponents[UNIT_BASE_COUNT] = {-1, 3, -2, 0, 0};
  const double G = e->with_gravity ? e->grav.G * units_cgs_factor(u, g_exponents)
                                   : CONST_NEWTON_G_CGS;
  const struct io_constant list[CONSTANTS] = {
      {"newton_G", G, {-1, 3, -2, 0, 0}},
      {"boltzmann_k", CONST_BOLTZMANN_K_CGS, {1, 2, -2, 0, -1}},
      {"hydrogen_mass", CONST_HYDROGEN_MASS_CGS, {1, 0, 0, 0, 0}},
      {"year", CONST_YEAR_CGS, {0, 0, 1, 0, 0}},
      {"solar_mass", CONST_SOLAR_MASS_CGS, {1, 0, 0, 0, 0}},
      {"parsec", CONST_PARSEC_CGS, {0, 1, 0, 0, 0}},
  };
  memcpy(c, list, sizeof list);
}

/* The top-level grid of the last rebuild (none before the first: IC
 * files are written before the cells exist). */
static int top_grid(const struct space *s, struct snapshot_cells *grid) {
  if (s->nr_top <= 0) return 0;
  for (int d = 0; d < 3; d++) {
    grid->cdim[d] = s->cdim[d];
    grid->origin[d] = s->origin[d];
    grid->width[d] = s->dim[d] / s->cdim[d];
  }
  return 1;
}

/* Writes a snapshot (ics 0) or an IC file (ics 1) of e at `time` to path. */
static int write_particles(struct engine *e, const char *path, double time, int ics,
                           struct sph_error *err) {
  const struct app_run *run = e->run_info;
  struct snapshot_data d = {0};
  if (gather(e, run->params, timeline_tick_of(&e->tl, time), &d, err) < 0) {
    free_snapshot_data(&d);
    return -1;
  }
  /* Only the types the run has particles of get a group. */
  const int with_accelerations =
      !ics && params_bool(run->params, "Snapshots:accelerations");
  struct field_list gas = {.count = 0}, dark_matter = {.count = 0};
  struct io_particle_group groups[2];
  int group_count = 0;
  if (e->space.nr_parts > 0) {
    if (ics)
      gas_ic_fields(e, d.gas, &gas);
    else
      gas_fields(e, d.gas, with_accelerations, &gas);
    groups[group_count++] = (struct io_particle_group){0, (long long)e->space.nr_parts,
                                                       gas.items, gas.count};
  }
  if (d.nr_dark_matter > 0) {
    dark_matter_fields(d.dark_matter, with_accelerations, &dark_matter);
    groups[group_count++] = (struct io_particle_group){
        1, (long long)d.nr_dark_matter, dark_matter.items, dark_matter.count};
  }
  struct attribute_list hydro = {.count = 0}, gravity = {.count = 0};
  if (e->with_hydro) hydro_scheme(&e->hydro, run, &hydro);
  if (e->with_gravity) gravity_scheme(&e->grav, &gravity);
  struct io_constant constants[CONSTANTS];
  physical_constants(e, &run->units, constants);
  struct snapshot_cells grid;
  struct snapshot_header h = {
      .time = time,
      .time_base = e->tl.time_base,
      .periodic = e->space.periodic,
      .units = &run->units,
      .policies = run_policies(e),
      .cells = !ics && top_grid(&e->space, &grid) ? &grid : NULL,
      .hydro_scheme = hydro.items,
      .hydro_scheme_count = hydro.count,
      .gravity_scheme = gravity.items,
      .gravity_scheme_count = gravity.count,
      .parameters = d.parameters.items,
      .parameter_count = d.parameters.count,
      .unused_parameters = d.unused.items,
      .unused_parameter_count = d.unused.count,
      .constants = constants,
      .constant_count = CONSTANTS,
      .run_name = run->run_name,
  };
  memcpy(h.box, e->space.dim, sizeof h.box);
  memcpy(h.initial_mass, d.initial_mass, sizeof h.initial_mass);
  const int rc = snapshot_write(path, &h, groups, group_count, err);
  if (rc == 0) printf("[swiftsph] wrote %s at t=%g\n", path, time);
  free_snapshot_data(&d);
  return rc;
}

enum { NAME = sizeof((struct engine_outputs){0}.basename) + 16 };

/* <basename>_NNNN.hdf5, the name of snapshot `index` in the snapshot
 * directory; with `bare`, without the directories Snapshots:basename may
 * have. */
static void snapshot_name(const struct engine *e, int index, int bare, char *name,
                          size_t size) {
  const char *basename = e->out.basename, *slash = strrchr(basename, '/');
  snprintf(name, size, "%s_%04d.hdf5", bare && slash ? slash + 1 : basename, index);
}

/* <basename>.xmf beside the snapshots, describing snapshots 0 .. last by
 * their bare names. */
static int write_series(struct engine *e, int last, struct sph_error *err) {
  const struct app_run *run = e->run_info;
  char (*names)[NAME] = malloc((size_t)(last + 1) * sizeof *names);
  const char **list = malloc((size_t)(last + 1) * sizeof *list);
  int rc = -1;
  if (!names || !list) {
    sph_fail(err, "out of memory for the names of %d snapshots", last + 1);
  } else {
    for (int i = 0; i <= last; i++) {
      snapshot_name(e, i, 1, names[i], NAME);
      list[i] = names[i];
    }
    char path[sizeof run->snapshot_dir + NAME];
    snprintf(path, sizeof path, "%s/%s.xmf", run->snapshot_dir, e->out.basename);
    rc = xdmf_write_series(path, list, last + 1, err);
  }
  free(list);
  free(names);
  return rc;
}

static int write_snapshot_here(struct engine *e, int index, double time,
                               struct sph_error *err) {
  const struct app_run *run = e->run_info;
  char name[NAME], path[sizeof run->snapshot_dir + NAME];
  snapshot_name(e, index, 0, name, sizeof name);
  snprintf(path, sizeof path, "%s/%s", run->snapshot_dir, name);
  if (write_particles(e, path, time, 0, err) < 0) return -1;
  return write_series(e, index, err);
}

/* On several ranks the snapshot is one file, written by rank 0 from every
 * rank's particles (domain_gather): rank 0 holds them all while it
 * writes. */
int app_write_snapshot(struct engine *e, int index, double time, struct sph_error *err) {
  struct space *s = &e->space;
  if (e->dom.nr_ranks == 1) return write_snapshot_here(e, index, time, err);
  struct gathered all;
  if (domain_gather(&e->dom, s, &all, err)) return -1;
  int rc = 0;
  if (e->dom.rank == 0) {
    const struct gathered own = {s->parts, s->xparts, s->gparts, s->nr_parts,
                                 s->nr_gparts};
    s->parts = all.parts;
    s->xparts = all.xparts;
    s->gparts = all.gparts;
    s->nr_parts = all.nr_parts;
    s->nr_gparts = all.nr_gparts;
    rc = write_snapshot_here(e, index, time, err);
    s->parts = own.parts;
    s->xparts = own.xparts;
    s->gparts = own.gparts;
    s->nr_parts = own.nr_parts;
    s->nr_gparts = own.nr_gparts;
  }
  free(all.parts);
  free(all.xparts);
  free(all.gparts);
  return domain_agree(&e->dom, rc, err);
}

int app_write_ics(struct engine *e, const char *path, struct sph_error *err) {
  return write_particles(e, path, e->tl.time_begin, 1, err);
}
