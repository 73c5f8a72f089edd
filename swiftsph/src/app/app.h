/* app.h - the swiftsph program: command line, parameters, set-up, run.
 *
 * main.c parses the command line; run.c turns validated parameters into an
 * engine (particles from a scene or an IC file, cells, outputs) and drives
 * the step loop, with the physics constants and units of physics_params.c;
 * snapshot_fields.c says which particle fields a snapshot holds. */
#ifndef SWIFTSPH_APP_H
#define SWIFTSPH_APP_H

#include "engine/engine.h"
#include "io/units.h"
#include "params/params.h"

struct app_options {
  const char *param_file;  /* NULL: none */
  const char *scene;       /* NULL: initial conditions from a file */
  int hydro;               /* --hydro */
  int self_gravity;        /* --self-gravity */
  long long force_checks;  /* --gravity-force-checks N (0: none) */
  const char *write_ics;   /* --write-ics FILE: write the ICs and stop */
  int threads;             /* -t */
  long long max_steps;     /* -n: stop after this many steps (-1: none) */
  int task_dumps;          /* -y */
  const char **overrides;  /* -P values */
  int override_count;
};

struct app_run {
  struct params *params;
  struct engine engine;
  struct unit_system units;
  char run_name[256];
  char snapshot_dir[512];
  /* the scene's or IC file's dark matter until gravity's set-up takes it */
  struct gpart *dark_matter;
  size_t dark_matter_count;
};

/* The table of every parameter (parameter_table.c). */
const struct param_spec *app_parameter_table(int *count);

/* Fills *u from the validated InternalUnitSystem:* parameters. */
void app_read_units(const struct params *p, struct unit_system *u);

/* Fills *hp from the validated SPH:* parameters and the time-step
 * limiter's, in the units u (for the temperature floor).  Returns 0, or
 * -1 with e set when two of them contradict each other (SPH:h_min not
 * below SPH:h_max, SPH:viscosity_alpha_min above _max). */
int app_hydro_props(const struct params *p, const struct unit_system *u,
                    struct hydro_props *hp, struct sph_error *e);

/* Fills *gp from the validated Gravity:* parameters and
 * PhysicalConstants:G, for a periodic or open box of size box.  Returns
 * 0, or -1 with e naming the key when the mesh cannot serve the box (odd,
 * or too coarse for the tree's cut-off r_cut_max r_s to stay within half
 * the box) or r_cut_min is not below r_cut_max. */
int app_gravity_props(const struct params *p, const struct unit_system *u,
                      int periodic, const double box[3],
                      struct gravity_props *gp, struct sph_error *e);

/* Reads the layers of parameters (scene defaults, file, -P) and validates
 * them. */
int app_load_parameters(const struct app_options *o, struct app_run *run,
                        struct sph_error *e);

/* The first half of app_setup: the constants, the physics and the
 * particles (gas, and with gravity every gpart), checked; no file written
 * and no cell built yet.  For --write-ics, which stops there. */
int app_make_particles(const struct app_options *o, struct app_run *run,
                       struct sph_error *e);

/* Builds the engine from the validated parameters: constants, particles
 * (app_make_particles), cells, graph, output files.  Every check on input
 * happens here, before the first step. */
int app_setup(const struct app_options *o, struct app_run *run,
              struct sph_error *e);

/* Runs the steps to the end time (or -n steps) and writes the outputs. */
int app_run_steps(const struct app_options *o, struct app_run *run,
                  struct sph_error *e);

void app_free(struct app_run *run);

/* Writes the run's particles as a SWIFT/Gadget HDF5 initial-conditions
 * file at `path` (PartType0 with SWIFT's IC names: Coordinates, Velocities,
 * Masses, SmoothingLength, InternalEnergy, ParticleIDs; PartType1:
 * Coordinates, Velocities, Masses, ParticleIDs), through a temporary name
 * renamed when complete (snapshot_write). */
int app_write_ics(struct engine *e, const char *path, struct sph_error *err);

/* Writes snapshot number index at time t (engine callback). */
int app_write_snapshot(struct engine *e, int index, double time,
                       struct sph_error *err);

#endif
