/* task_table.c - the rows of task_types.h: what every task type of a step
 * is called, what it acts on, what runs it and what it is guessed to cost
 * before its first run.  Guesses are in (roughly) nanoseconds - per
 * particle for per-cell tasks, per pair of particles for interactions;
 * only the ratios matter (priorities), and measured times replace them
 * after one step. */
#include "engine/task_types.h"

#include "domain/domain.h"
#include "engine/physics_module.h"
#include "space/cell.h"

#define COST_PER_PARTICLE 20.f
#define COST_PER_PAIR 4.f
/* a gravity sink meets about this many sources (particles or multipoles)
 * however large its cell: the walk replaces far particles by multipoles */
#define GRAVITY_SOURCES_PER_SINK 2000.f

static float per_particle(const struct cell *ci, const struct cell *cj) {
  (void)cj;
  return COST_PER_PARTICLE * (ci->hydro.count + ci->grav.count);
}

static float hydro_self(const struct cell *ci, const struct cell *cj) {
  (void)cj;
  return COST_PER_PAIR * ci->hydro.count * ci->hydro.count / 2;
}

static float hydro_pair(const struct cell *ci, const struct cell *cj) {
  return COST_PER_PAIR * ci->hydro.count * cj->hydro.count;
}

static float gravity_sinks(const struct cell *c, float sources) {
  return COST_PER_PAIR * c->grav.count *
         (sources < GRAVITY_SOURCES_PER_SINK ? sources : GRAVITY_SOURCES_PER_SINK);
}

static float gravity_self(const struct cell *ci, const struct cell *cj) {
  (void)cj;
  return gravity_sinks(ci, ci->grav.count) / 2;
}

static float gravity_pair(const struct cell *ci, const struct cell *cj) {
  return gravity_sinks(ci, cj->grav.count) + gravity_sinks(cj, ci->grav.count);
}

static float nothing(const struct cell *ci, const struct cell *cj) {
  (void)ci;
  (void)cj;
  return 0;
}

static const struct task_type_info table[TASK_TYPE_COUNT] = {
    [TASK_DRIFT] = {"drift", TASK_SCOPE_CELL, integrator_drift, per_particle},
    [TASK_SORT] = {"sort", TASK_SCOPE_CELL, hydro_task_sort, per_particle},
    [TASK_DENSITY_SELF] = {"density_self", TASK_SCOPE_SELF,
                           hydro_task_density_self, hydro_self},
    [TASK_DENSITY_PAIR] = {"density_pair", TASK_SCOPE_PAIR,
                           hydro_task_density_pair, hydro_pair},
    [TASK_GHOST] = {"ghost", TASK_SCOPE_CELL, hydro_task_ghost, per_particle},
    [TASK_FORCE_SELF] = {"force_self", TASK_SCOPE_SELF, hydro_task_force_self,
                         hydro_self},
    [TASK_FORCE_PAIR] = {"force_pair", TASK_SCOPE_PAIR, hydro_task_force_pair,
                         hydro_pair},
    [TASK_LIMITER] = {"limiter", TASK_SCOPE_CELL, hydro_task_limiter,
                      per_particle},
    [TASK_KICK2] = {"kick2", TASK_SCOPE_CELL, integrator_kick2, per_particle},
    [TASK_TIMESTEP] = {"timestep", TASK_SCOPE_CELL, integrator_timestep,
                       per_particle},
    [TASK_KICK1] = {"kick1", TASK_SCOPE_CELL, integrator_kick1, per_particle},
    [TASK_HYDRO_END_FORCE] = {"end_force", TASK_SCOPE_CELL,
                              hydro_task_end_force, nothing},
    [TASK_GRAV_MULTIPOLE] = {"grav_multipole", TASK_SCOPE_CELL,
                             gravity_task_multipole, per_particle},
    [TASK_GRAV_SELF] = {"grav_self", TASK_SCOPE_SELF, gravity_task_self,
                        gravity_self},
    [TASK_GRAV_PAIR] = {"grav_pair", TASK_SCOPE_PAIR, gravity_task_pair,
                        gravity_pair},
    [TASK_GRAV_LONG_RANGE] = {"grav_long_range", TASK_SCOPE_LONG_RANGE,
                              gravity_task_long_range, per_particle},
    [TASK_GRAV_MESH] = {"grav_mesh", TASK_SCOPE_LONG_RANGE, gravity_task_mesh,
                        per_particle},
    [TASK_GRAV_DOWN] = {"grav_down", TASK_SCOPE_CELL, gravity_task_down,
                        per_particle},
    [TASK_UNPACK_XV] = {"unpack_xv", TASK_SCOPE_COMM, domain_task_unpack_xv,
                        per_particle},
    [TASK_UNPACK_RHO] = {"unpack_rho", TASK_SCOPE_COMM, domain_task_unpack_rho,
                         per_particle},
    [TASK_UNPACK_GPARTS] = {"unpack_gparts", TASK_SCOPE_COMM,
                            domain_task_unpack_gparts, per_particle},
};

const struct task_type_info *task_type(int type) { return &table[type]; }

const char *task_type_name(int type) {
  return type >= 0 && type < TASK_TYPE_COUNT ? table[type].name : "unknown";
}
