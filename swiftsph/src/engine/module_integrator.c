/* module_integrator.c - the integrator's per-cell tasks: drift, the two
 * half kicks and the time step (kick-drift-kick leapfrog on the integer
 * time line, timeline.h).
 *
 * It moves every kind of particle: the gas (parts and xparts) and the
 * dark-matter gparts.  A gas particle's gpart is not integrated on its own:
 * the drift puts it at the part's position, the kicks give the part the
 * gpart's acceleration beside its hydro one, and the time step copies the
 * part's step into it (integrator_sync_gpart) - so gravity's tasks see one
 * kind of particle, with a valid time line, whatever its type. */
#include <math.h>

#include "engine/engine.h"
#include "engine/physics_module.h"
#include "gravity/gravity_tasks.h"
#include "hydro/hydro.h"

static float norm2(const float v[3]) {
  return v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
}

/* Drifts T's dark matter and puts the gas gparts on their parts. */
static float drift_gparts(struct engine *e, struct cell *T, double dt) {
  float rebuild2_max = 0;
  for (int i = 0; i < T->grav.count; i++) {
    struct gpart *g = &T->grav.parts[i];
    if (g->type == GPART_GAS) {
      const struct part *p = &e->space.parts[g->part];
      for (int k = 0; k < 3; k++) g->x[k] = p->x[k];
      continue;
    }
    for (int k = 0; k < 3; k++) {
      double dx = g->v_full[k] * dt;
      g->x[k] += dx;
      g->x_diff_rebuild[k] += (float)dx;
    }
    rebuild2_max = fmaxf(rebuild2_max, norm2(g->x_diff_rebuild));
  }
  return rebuild2_max;
}

void engine_drift_top(struct engine *e, struct cell *T, integertime_t ti) {
  const double dt = (double)(ti - T->ti_drift) * e->tl.time_base;
  T->ti_drift = ti;
  if (dt == 0) return;
  float sort2_max = 0, rebuild2_max = 0;
  for (int i = 0; i < T->hydro.count; i++) {
    struct part *p = &T->hydro.parts[i];
    struct xpart *xp = &T->hydro.xparts[i];
    hydro_drift(&e->hydro, p, xp, dt);
    if (e->with_gravity) { /* the predicted velocity feels gravity too */
      const struct gpart *g = &e->space.gparts[xp->gpart];
      for (int k = 0; k < 3; k++) p->v[k] += g->a_grav[k] * (float)dt;
    }
    sort2_max = fmaxf(sort2_max, norm2(xp->x_diff_sort));
    rebuild2_max = fmaxf(rebuild2_max, norm2(xp->x_diff_rebuild));
  }
  rebuild2_max = fmaxf(rebuild2_max, drift_gparts(e, T, dt));
  T->hydro.dx_max_sort = sqrtf(sort2_max);
  T->dx_max = sqrtf(rebuild2_max);
  cell_update_h_max(T);
}

void engine_drift_all(struct engine *e, integertime_t ti) {
  for (int i = 0; i < e->space.nr_top; i++)
    if (e->space.top[i].local) engine_drift_top(e, &e->space.top[i], ti);
}

void integrator_drift(struct engine *e, const struct task_args *a) {
  struct cell *T = a->ci;
  engine_drift_top(e, T, e->ti_current);
  for (int i = 0; i < T->hydro.count; i++)
    if (T->hydro.parts[i].ti_end == e->ti_current)
      hydro_init_density(&T->hydro.parts[i]);
  domain_pack_xv(e, T);
}

void integrator_kick_gas(struct engine *e, struct part *p, struct xpart *xp,
                         double dt) {
  hydro_kick(&e->hydro, p, xp, dt);
  if (!e->with_gravity) return;
  const struct gpart *g = &e->space.gparts[xp->gpart];
  for (int k = 0; k < 3; k++) xp->v_full[k] += g->a_grav[k] * (float)dt;
}

static void kick_gpart(struct gpart *g, double dt) {
  for (int k = 0; k < 3; k++) g->v_full[k] += g->a_grav[k] * (float)dt;
}

void integrator_sync_gpart(struct engine *e, const struct part *p,
                           const struct xpart *xp) {
  if (!e->with_gravity) return;
  struct gpart *g = &e->space.gparts[xp->gpart];
  g->ti_begin = p->ti_begin;
  g->ti_end = p->ti_end;
  g->time_bin = p->time_bin;
  for (int k = 0; k < 3; k++) g->v_full[k] = xp->v_full[k];
}

void integrator_kick2(struct engine *e, const struct task_args *a) {
  struct cell *T = a->ci;
  const integertime_t now = e->ti_current;
  for (int i = 0; i < T->hydro.count; i++) {
    struct part *p = &T->hydro.parts[i];
    struct xpart *xp = &T->hydro.xparts[i];
    if (p->ti_end != now) continue;
    integrator_kick_gas(e, p, xp, (double)(now - xp->ti_kick) * e->tl.time_base);
    xp->ti_kick = now;
    for (int k = 0; k < 3; k++) p->v[k] = xp->v_full[k];
    p->u = xp->u_full;
    if (e->with_hydro) hydro_set_pressure(&e->hydro, p);
  }
  for (int i = 0; i < T->grav.count; i++) {
    struct gpart *g = &T->grav.parts[i];
    if (g->type != GPART_DARK_MATTER || g->ti_end != now) continue;
    kick_gpart(g, (double)(now - g->ti_kick) * e->tl.time_base);
    g->ti_kick = now;
  }
}

static void atomic_min_int(atomic_int *a, int v) {
  int old = atomic_load(a);
  while (v < old && !atomic_compare_exchange_weak(a, &old, v)) {
  }
}

static void atomic_max_int(atomic_int *a, int v) {
  int old = atomic_load(a);
  while (v > old && !atomic_compare_exchange_weak(a, &old, v)) {
  }
}

/* The bin of a new step of length dt (at most wakeup_bin, the limiter's
 * request, and aligned with the current time). */
static int new_bin(struct engine *e, double dt, int wakeup_bin) {
  if (dt < e->dt_min) {
    e->dt_bad = dt;
    atomic_store(&e->dt_too_small, 1);
  }
  int bin = timeline_bin_of_dt(&e->tl, dt);
  if (wakeup_bin < bin) bin = wakeup_bin; /* limiter, active side */
  int aligned = timeline_alignment_bin(e->ti_current);
  return bin < aligned ? bin : aligned;
}

struct bin_range {
  long long updates, g_updates;
  int lo, hi;
};

static void start_step(integertime_t now, int bin, integertime_t *ti_begin,
                       integertime_t *ti_end, signed char *time_bin,
                       struct bin_range *r) {
  r->lo = bin < r->lo ? bin : r->lo;
  r->hi = bin > r->hi ? bin : r->hi;
  *time_bin = (signed char)bin;
  *ti_begin = now;
  *ti_end = now + timeline_bin_length(bin);
}

void integrator_timestep(struct engine *e, const struct task_args *a) {
  struct cell *T = a->ci;
  const integertime_t now = e->ti_current;
  struct bin_range r = {0, 0, 127, 0};
  for (int i = 0; i < T->hydro.count; i++) {
    struct part *p = &T->hydro.parts[i];
    if (p->ti_end != now) continue;
    double dt = e->dt_max;
    if (e->with_hydro) dt = fmin(dt, hydro_timestep(&e->hydro, p));
    if (e->with_gravity)
      dt = fmin(dt, gravity_timestep(&e->grav,
                                     &e->space.gparts[T->hydro.xparts[i].gpart]));
    start_step(now, new_bin(e, dt, p->wakeup_bin), &p->ti_begin, &p->ti_end,
               &p->time_bin, &r);
    p->wakeup_bin = 127;
    integrator_sync_gpart(e, p, &T->hydro.xparts[i]);
    r.updates++;
    r.g_updates += e->with_gravity; /* its gpart, now past this step */
  }
  for (int i = 0; i < T->grav.count; i++) {
    struct gpart *g = &T->grav.parts[i];
    if (g->type != GPART_DARK_MATTER || g->ti_end != now) continue;
    r.g_updates++;
    double dt = fmin(e->dt_max, gravity_timestep(&e->grav, g));
    start_step(now, new_bin(e, dt, 127), &g->ti_begin, &g->ti_end, &g->time_bin,
               &r);
  }
  cell_update_ti_end_min(T);
  atomic_fetch_add(&e->updates, r.updates);
  atomic_fetch_add(&e->g_updates, r.g_updates);
  atomic_min_int(&e->bin_min, r.lo);
  atomic_max_int(&e->bin_max, r.hi);
}

void integrator_kick1(struct engine *e, const struct task_args *a) {
  struct cell *T = a->ci;
  const integertime_t now = e->ti_current;
  for (int i = 0; i < T->hydro.count; i++) {
    struct part *p = &T->hydro.parts[i];
    struct xpart *xp = &T->hydro.xparts[i];
    if (p->ti_begin != now) continue;
    integertime_t mid = now + timeline_bin_length(p->time_bin) / 2;
    integrator_kick_gas(e, p, xp, (double)(mid - xp->ti_kick) * e->tl.time_base);
    xp->ti_kick = mid;
  }
  for (int i = 0; i < T->grav.count; i++) {
    struct gpart *g = &T->grav.parts[i];
    if (g->type != GPART_DARK_MATTER || g->ti_begin != now) continue;
    integertime_t mid = now + timeline_bin_length(g->time_bin) / 2;
    kick_gpart(g, (double)(mid - g->ti_kick) * e->tl.time_base);
    g->ti_kick = mid;
  }
}
