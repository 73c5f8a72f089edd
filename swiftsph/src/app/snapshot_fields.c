/* snapshot_fields.c - the one place that says what a snapshot holds.
 *
 * PartType0's datasets with SWIFT's names and unit exponents (mass, length,
 * time, current, temperature), read straight from the particle array with
 * its stride, plus the HydroScheme and Parameters groups. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "io/snapshot.h"

#define PART_FIELD(name, desc, type, n, member, M, L, T, a)                  \
  {name, desc, type, n, (const char *)parts + offsetof(struct part, member), \
   sizeof(struct part), {M, L, T, 0, 0}, a}

struct parameter_list {
  struct io_attribute *items;
  char (*text)[256];
  int count, capacity;
};

static void collect_parameter(void *ctx, const char *name, const char *value) {
  struct parameter_list *l = ctx;
  if (l->count == l->capacity) return;
  snprintf(l->text[l->count], sizeof l->text[0], "%s", value);
  l->items[l->count] = (struct io_attribute){name, l->text[l->count], 0};
  l->count++;
}

static void fill_entropies(const struct engine *e, float *A) {
  const float gm1 = e->hydro.gamma - 1.f;
  for (size_t i = 0; i < e->space.nr_parts; i++) {
    const struct part *p = &e->space.parts[i];
    A[i] = gm1 * p->u / powf(p->rho, gm1);
  }
}

int app_write_snapshot(struct engine *e, int index, double time,
                       struct sph_error *err) {
  const struct app_run *run = e->run_info;
  const struct part *parts = e->space.parts;
  float *entropies = malloc((e->space.nr_parts ? e->space.nr_parts : 1) * sizeof *entropies);
  struct parameter_list pl = {0};
  int count = 0;
  app_parameter_table(&count);
  pl.capacity = count;
  pl.items = calloc(count, sizeof *pl.items);
  pl.text = calloc(count, sizeof *pl.text);
  if (!entropies || !pl.items || !pl.text) {
    free(entropies);
    free(pl.items);
    free(pl.text);
    return sph_fail(err, "out of memory writing snapshot %d", index);
  }
  fill_entropies(e, entropies);
  params_foreach(run->params, collect_parameter, &pl);

  const struct hydro_props *hp = &e->hydro;
  const struct io_field fields[] = {
      PART_FIELD("Coordinates", "Co-moving positions of the particles",
                 IO_DOUBLE, 3, x, 0, 1, 0, 1),
      PART_FIELD("Velocities", "Peculiar velocities of the particles",
                 IO_FLOAT, 3, v, 0, 1, -1, 0),
      PART_FIELD("Masses", "Masses of the particles", IO_FLOAT, 1, mass, 1, 0,
                 0, 0),
      PART_FIELD("SmoothingLengths",
                 "Co-moving smoothing lengths (FWHM of the kernel) of the "
                 "particles",
                 IO_FLOAT, 1, h, 0, 1, 0, 1),
      PART_FIELD("InternalEnergies",
                 "Co-moving thermal energies per unit mass of the particles",
                 IO_FLOAT, 1, u, 0, 2, -2, 0),
      PART_FIELD("Densities", "Co-moving mass densities of the particles",
                 IO_FLOAT, 1, rho, 1, -3, 0, -3),
      PART_FIELD("Pressures", "Co-moving pressures of the particles",
                 IO_FLOAT, 1, pressure, 1, -1, -2, -3),
      {"Entropies", "Co-moving entropies per unit mass of the particles",
       IO_FLOAT, 1, entropies, sizeof(float), /* P / rho^gamma */
       {1 - hp->gamma, 3 * hp->gamma - 1, -2, 0, 0}, 0},
      PART_FIELD("ParticleIDs", "Unique IDs of the particles", IO_INT64, 1,
                 id, 0, 0, 0, 0),
      PART_FIELD("ViscosityParameters", "Artificial viscosity alpha",
                 IO_FLOAT, 1, alpha_visc, 0, 0, 0, 0),
  };
  const struct io_attribute scheme[] = {
      {"Scheme", hp->formulation == FORMULATION_PRESSURE_ENERGY
                     ? "Pressure-Energy SPH with grad-h (Hopkins 2013)"
                     : "Density-Energy SPH with grad-h (Price 2012)", 0},
      {"Kernel function", hp->kernel.name, 0},
      {"Kernel target N_ngb", NULL, kernel_neighbour_number(&hp->kernel, hp->eta)},
      {"Kernel eta", NULL, hp->eta},
      {"Kernel gamma", NULL, hp->kernel.gamma},
      {"Smoothing length tolerance", NULL, hp->h_tolerance},
      {"Adiabatic index", NULL, hp->gamma},
      {"CFL parameter", NULL, hp->cfl},
      {"Viscosity Model", hp->viscosity_switch == VISCOSITY_CONSTANT
                              ? "constant alpha with Balsara switch"
                              : "Morris & Monaghan (1997) with Balsara switch", 0},
      {"Alpha viscosity", NULL, hp->alpha_visc},
      {"Alpha viscosity (min)", NULL, hp->alpha_visc_min},
      {"Alpha viscosity (max)", NULL, hp->alpha_visc_max},
      {"Viscosity decay length [internal units]", NULL, hp->viscosity_length},
      {"Beta viscosity", NULL, hp->beta_visc},
      {"Viscosity reconstruction", NULL, hp->viscosity_reconstruction},
      {"Alpha diffusion", NULL, hp->alpha_diffusion},
      {"Minimal internal energy", NULL, hp->u_min},
      {"Dimension", NULL, 3},
  };
  struct snapshot_header h = {
      .time = time,
      .particles = (long long)e->space.nr_parts,
      .periodic = e->space.periodic,
      .units = &run->units,
      .hydro_scheme = scheme,
      .hydro_scheme_count = (int)(sizeof scheme / sizeof scheme[0]),
      .parameters = pl.items,
      .parameter_count = pl.count,
      .run_name = run->run_name,
  };
  memcpy(h.box, e->space.dim, sizeof h.box);
  char path[1200];
  snprintf(path, sizeof path, "%s/%s_%04d.hdf5", run->snapshot_dir,
           e->out.basename, index);
  int rc = snapshot_write(path, &h, fields, (int)(sizeof fields / sizeof fields[0]), err);
  if (rc == 0) printf("[swiftsph] wrote %s at t=%g\n", path, time);
  free(entropies);
  free(pl.items);
  free(pl.text);
  return rc;
}
