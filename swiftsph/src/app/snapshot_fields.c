/* snapshot_fields.c - the one place that says what a snapshot holds.
 *
 * PartType0 is the gas (written when the run has gas) and PartType1 the
 * dark matter (the gparts of type GPART_DARK_MATTER, written when there are
 * any), with SWIFT's dataset names, descriptions and unit exponents (mass,
 * length, time, current, temperature, and the power of the scale factor),
 * plus the HydroScheme, GravityScheme and Parameters groups.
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
#include "io/snapshot.h"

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
struct snapshot_data {
  struct gas_row *gas;
  struct dark_matter_row *dark_matter;
  size_t nr_dark_matter;
  struct io_attribute *parameters;
  char (*parameter_text)[256];
  int parameter_count, parameter_capacity;
};

static void free_snapshot_data(struct snapshot_data *d) {
  free(d->gas);
  free(d->dark_matter);
  free(d->parameters);
  free(d->parameter_text);
}

/* ---- Gathering ------------------------------------------------------------- */

static void collect_parameter(void *ctx, const char *name, const char *value) {
  struct snapshot_data *d = ctx;
  if (d->parameter_count == d->parameter_capacity) return;
  char *text = d->parameter_text[d->parameter_count];
  snprintf(text, sizeof d->parameter_text[0], "%s", value);
  d->parameters[d->parameter_count++] = (struct io_attribute){name, text, 0};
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

static int gather(const struct engine *e, const struct params *params,
                  integertime_t ti, struct snapshot_data *d, struct sph_error *err) {
  const size_t nr_parts = e->space.nr_parts;
  d->nr_dark_matter = count_dark_matter(&e->space);
  app_parameter_table(&d->parameter_capacity);
  d->gas = malloc((nr_parts ? nr_parts : 1) * sizeof *d->gas);
  d->dark_matter =
      malloc((d->nr_dark_matter ? d->nr_dark_matter : 1) * sizeof *d->dark_matter);
  d->parameters = calloc((size_t)d->parameter_capacity, sizeof *d->parameters);
  d->parameter_text = calloc((size_t)d->parameter_capacity, sizeof *d->parameter_text);
  if (!d->gas || !d->dark_matter || !d->parameters || !d->parameter_text)
    return sph_fail(err,
                    "snapshot: out of memory for %zu gas and %zu dark-matter particles",
                    nr_parts, d->nr_dark_matter);
  if (fill_gas_rows(e, d->gas, err) < 0) return -1;
  fill_dark_matter_rows(e, ti, d->dark_matter);
  params_foreach(params, collect_parameter, d);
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

enum { MAX_SCHEME_ATTRIBUTES = 24 };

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

static void hydro_scheme(const struct hydro_props *hp, struct attribute_list *l) {
  add_text(l, "Scheme",
           hp->formulation == FORMULATION_PRESSURE_ENERGY
               ? "Pressure-Energy SPH with grad-h (Hopkins 2013)"
               : "Density-Energy SPH with grad-h (Price 2012)");
  add_text(l, "Kernel function", hp->kernel.name);
  add_number(l, "Kernel target N_ngb", kernel_neighbour_number(&hp->kernel, hp->eta));
  add_number(l, "Kernel eta", hp->eta);
  add_number(l, "Kernel gamma", hp->kernel.gamma);
  add_number(l, "Smoothing length tolerance", hp->h_tolerance);
  add_number(l, "Adiabatic index", hp->gamma);
  add_number(l, "CFL parameter", hp->cfl);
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
  add_number(l, "Alpha diffusion", hp->alpha_diffusion);
  add_number(l, "Minimal internal energy", hp->u_min);
  add_number(l, "Dimension", 3);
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
  if (e->with_hydro) hydro_scheme(&e->hydro, &hydro);
  if (e->with_gravity) gravity_scheme(&e->grav, &gravity);
  struct snapshot_header h = {
      .time = time,
      .periodic = e->space.periodic,
      .units = &run->units,
      .hydro = e->with_hydro,
      .self_gravity = e->with_gravity,
      .hydro_scheme = hydro.items,
      .hydro_scheme_count = hydro.count,
      .gravity_scheme = gravity.items,
      .gravity_scheme_count = gravity.count,
      .parameters = d.parameters,
      .parameter_count = d.parameter_count,
      .run_name = run->run_name,
  };
  memcpy(h.box, e->space.dim, sizeof h.box);
  const int rc = snapshot_write(path, &h, groups, group_count, err);
  if (rc == 0) printf("[swiftsph] wrote %s at t=%g\n", path, time);
  free_snapshot_data(&d);
  return rc;
}

int app_write_snapshot(struct engine *e, int index, double time, struct sph_error *err) {
  const struct app_run *run = e->run_info;
  char path[1200];
  snprintf(path, sizeof path, "%s/%s_%04d.hdf5", run->snapshot_dir, e->out.basename, index);
  return write_particles(e, path, time, 0, err);
}

int app_write_ics(struct engine *e, const char *path, struct sph_error *err) {
  return write_particles(e, path, e->tl.time_begin, 1, err);
}
