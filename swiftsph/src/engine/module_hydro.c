/* module_hydro.c - hydrodynamics' part of a step (SWIFT's scheme,
 * Schaller et al. 2016), per top-level cell T and per self/pair
 * interaction between the cells below:
 *
 *   sort(T) -> density self/pair -> ghost(T) -> force self/pair
 *           -> limiter(T) (or end_force(T) without the limiter)
 *
 * - sort is the entry (after the drift) and the limiter or end_force the
 *   exit (before kick2) of physics_module.h's chain.
 * - A self or pair task depends on the sort of the top cells of both its
 *   cells, and unlocks the ghost (density) or the exit (force) of both:
 *   their particles are read and written on both sides.
 * - Self and pair tasks lock their cells' hydro resources (exclusion
 *   without order); the resources form the octree, so a pair on parents
 *   excludes the tasks on their children.
 * - Self tasks live on the task leaves: a split cell's self interaction is
 *   its children's selves and the 28 pairs between them; a pair of split
 *   cells becomes the pairs of their touching children.
 * A step holds the interactions with an active cell, the ghost of active
 * top cells, and the sort and limiter of the top cells an active one
 * touches.  On several ranks, only the interactions with a local cell: a
 * foreign top cell next to a local one holds copies of its owner's
 * particles, which it sorts but neither ghosts nor limits (its owner does,
 * and sends the densities: domain/proxy.c). */
#include <stdlib.h>
#include <string.h>

#include "engine/engine.h"
#include "engine/physics_module.h"
#include "engine/task_types.h"
#include "hydro/hydro.h"

static int enabled(const struct engine *e) { return e->with_hydro; }

static qsched_task_t exit_task(const struct cell *T) {
  return T->hydro.t_limiter;
}

/* The two ways the recursion below is used: once per rebuild to mark the
 * task leaves and the sorts each cell needs, and once per step to add the
 * interactions of the step. */
struct interactions {
  int (*self)(struct engine *e, struct cell *c);
  int (*pair)(struct engine *e, struct cell *ci, struct cell *cj, int sid,
              const double shift[3]);
};

static int mark_self(struct engine *e, struct cell *c) {
  (void)e;
  c->hydro.task_leaf = 1;
  return 0;
}

static int mark_pair(struct engine *e, struct cell *ci, struct cell *cj,
                     int sid, const double shift[3]) {
  (void)e;
  (void)shift;
  ci->hydro.sort_mask |= 1u << sid;
  cj->hydro.sort_mask |= 1u << sid;
  return 0;
}

static int lock(struct engine *e, qsched_task_t t, const struct cell *c) {
  return graph_lock(e, t, c->hydro.res);
}

/* density and force tasks of one self interaction, wired to their top */
static int add_self(struct engine *e, struct cell *c) {
  if (!c->hydro.count || !cell_is_active_hydro(c, e->ti_current)) return 0;
  struct cell *T = c->top;
  qsched_task_t d = graph_add_task(e, TASK_DENSITY_SELF, c, NULL, 0, NULL);
  qsched_task_t f = graph_add_task(e, TASK_FORCE_SELF, c, NULL, 0, NULL);
  if (d < 0 || f < 0) return -1;
  return lock(e, d, c) || lock(e, f, c) ||
         graph_depend(e, T->hydro.t_sort, d) ||
         graph_depend(e, d, T->hydro.t_ghost) ||
         graph_depend(e, T->hydro.t_ghost, f) ||
         graph_depend(e, f, exit_task(T));
}

static int add_pair(struct engine *e, struct cell *ci, struct cell *cj,
                    int sid, const double shift[3]) {
  const integertime_t now = e->ti_current;
  if (!cell_may_be_active_hydro(ci, now) && !cell_may_be_active_hydro(cj, now))
    return 0;
  qsched_task_t d = graph_add_task(e, TASK_DENSITY_PAIR, ci, cj, sid, shift);
  qsched_task_t f = graph_add_task(e, TASK_FORCE_PAIR, ci, cj, sid, shift);
  if (d < 0 || f < 0) return -1;
  int rc = lock(e, d, ci) || lock(e, d, cj) || lock(e, f, ci) || lock(e, f, cj);
  struct cell *tops[2] = {ci->top, cj->top};
  int n = ci->top == cj->top ? 1 : 2;
  for (int k = 0; k < n && !rc; k++) {
    struct cell *T = tops[k];
    rc = graph_depend(e, T->hydro.t_sort, d) ||
         graph_depend(e, d, T->hydro.t_ghost) ||
         graph_depend(e, T->hydro.t_ghost, f) ||
         graph_depend(e, f, exit_task(T));
  }
  return rc;
}

static int child_bit(int k, int d) { return (k >> (2 - d)) & 1; }

/* The pair interactions between ci and cj, which touch with cj at ci +
 * offset (in cell widths) after adding shift to cj. */
static int make_pairs(struct engine *e, const struct interactions *in,
                      struct cell *ci, struct cell *cj, const int offset[3],
                      const double shift[3]) {
  if (ci->hydro.count == 0 || cj->hydro.count == 0) return 0;
  if (ci->hydro.split && cj->hydro.split) {
    for (int k = 0; k < 8; k++)
      for (int l = 0; l < 8; l++) {
        int o[3], touching = 1;
        for (int d = 0; d < 3; d++) {
          o[d] = 2 * offset[d] + child_bit(l, d) - child_bit(k, d);
          touching &= o[d] >= -1 && o[d] <= 1;
        }
        if (touching &&
            make_pairs(e, in, ci->progeny[k], cj->progeny[l], o, shift))
          return -1;
      }
    return 0;
  }
  int flip, sid = sort_direction_of_offset(offset, &flip);
  if (!flip) return in->pair(e, ci, cj, sid, shift);
  const double back[3] = {-shift[0], -shift[1], -shift[2]};
  return in->pair(e, cj, ci, sid, back);
}

static int make_selfs(struct engine *e, const struct interactions *in,
                      struct cell *c) {
  static const double no_shift[3] = {0, 0, 0};
  if (!c->hydro.split) return in->self(e, c);
  for (int k = 0; k < 8; k++)
    if (make_selfs(e, in, c->progeny[k])) return -1;
  for (int k = 0; k < 8; k++)
    for (int l = k + 1; l < 8; l++) {
      int o[3];
      for (int d = 0; d < 3; d++) o[d] = child_bit(l, d) - child_bit(k, d);
      if (make_pairs(e, in, c->progeny[k], c->progeny[l], o, no_shift))
        return -1;
    }
  return 0;
}

/* Whether a top cell's (or pair of top cells') interactions are visited:
 * those with a local cell, all of them when marking, those with an active
 * cell for a step. */
static int visited(const struct engine *e, int all, const struct cell *a,
                   const struct cell *b) {
  if (!a->local && !(b && b->local)) return 0;
  return all || cell_is_active_hydro(a, e->ti_current) ||
         (b && cell_is_active_hydro(b, e->ti_current));
}

/* Pairs of top cells: each of the 13 offsets with index < 13 once. */
static int make_top_pairs(struct engine *e, const struct interactions *in,
                          int all, int i, int j, int k) {
  struct cell *ci = space_top_cell(&e->space, i, j, k);
  for (int sid = 0; sid < SORT_DIRECTIONS; sid++) {
    int o[3] = {sid / 9 - 1, (sid / 3) % 3 - 1, sid % 3 - 1};
    double shift[3];
    struct cell *cj = space_top_neighbour(&e->space, i, j, k, o, shift);
    if (cj && visited(e, all, ci, cj) && make_pairs(e, in, ci, cj, o, shift))
      return -1;
  }
  return 0;
}

/* The interactions of every top cell (all != 0), or of those with an
 * active cell (a step's graph: the others have nothing to add). */
static int for_interactions(struct engine *e, const struct interactions *in,
                            int all) {
  const struct space *s = &e->space;
  for (int i = 0; i < s->cdim[0]; i++)
    for (int j = 0; j < s->cdim[1]; j++)
      for (int k = 0; k < s->cdim[2]; k++) {
        struct cell *c = space_top_cell(s, i, j, k);
        if ((visited(e, all, c, NULL) && make_selfs(e, in, c)) ||
            make_top_pairs(e, in, all, i, j, k))
          return -1;
      }
  return 0;
}

static void reset_cell(struct cell *c, void *ctx) {
  (void)ctx;
  c->hydro.sort_mask = 0;
  c->hydro.task_leaf = 0;
  free(c->hydro.sort);
  c->hydro.sort = NULL;
}

static int alloc_sorts(struct cell *c) {
  int n = __builtin_popcount(c->hydro.sort_mask);
  if (n && c->hydro.count) {
    c->hydro.sort = malloc((size_t)n * c->hydro.count * sizeof *c->hydro.sort);
    if (!c->hydro.sort) return -1;
  }
  if (c->hydro.split)
    for (int k = 0; k < 8; k++)
      if (alloc_sorts(c->progeny[k])) return -1;
  return 0;
}

/* After a rebuild: marks the task leaves and each cell's sort directions
 * and allocates the sorts. */
static int prepare_cells(struct engine *e, struct sph_error *err) {
  static const struct interactions mark = {mark_self, mark_pair};
  struct space *s = &e->space;
  for (int t = 0; t < s->nr_top; t++) cell_visit(&s->top[t], reset_cell, NULL);
  if (for_interactions(e, &mark, 1))
    return sph_fail(err, "cannot mark the cells' interactions");
  for (int t = 0; t < s->nr_top; t++)
    if (alloc_sorts(&s->top[t]))
      return sph_fail(err, "out of memory for the cells' sorts");
  return 0;
}

/* touched[t]: top cell t has active gas or is next to a cell that has,
 * and one of the two is local (foreign cells interact with local ones
 * only); a foreign cell without gas here has no copy to touch. */
static void mark_touched(const struct engine *e, char *touched) {
  const struct space *s = &e->space;
  for (int i = 0; i < s->cdim[0]; i++)
    for (int j = 0; j < s->cdim[1]; j++)
      for (int k = 0; k < s->cdim[2]; k++) {
        const struct cell *a = space_top_cell(s, i, j, k);
        if (!cell_is_active_hydro(a, e->ti_current)) continue;
        for (int o = 0; o < 27; o++) {
          int off[3] = {o / 9 - 1, (o / 3) % 3 - 1, o % 3 - 1};
          double shift[3];
          struct cell *n = space_top_neighbour(s, i, j, k, off, shift);
          if (!n || !(n->local || (a->local && n->hydro.count))) continue;
          touched[n - s->top] = 1;
          if (n->hydro.count) touched[a - s->top] = 1;
        }
      }
}

static int add_resources_below(struct engine *e, struct cell *c,
                               qsched_res_t parent, int owner) {
  c->hydro.res = qsched_addres(e->sched, owner, parent);
  if (c->hydro.res < 0) return -1;
  if (c->hydro.split)
    for (int k = 0; k < 8; k++)
      if (add_resources_below(e, c->progeny[k], c->hydro.res, owner)) return -1;
  return 0;
}

static int add_resources(struct engine *e, struct cell *T, int owner) {
  return add_resources_below(e, T, QSCHED_RES_NONE, owner);
}

/* Sort and limiter when an active top cell touches T (T included), the
 * ghost when T itself has active gas; without the limiter an empty
 * end_force task gathers the forces of T instead. */
static int add_cell_tasks(struct engine *e, struct cell *T, int touched,
                          struct module_ends *ends) {
  const int active = T->local && cell_is_active_hydro(T, e->ti_current);
  const int end_type = e->hydro.limiter ? TASK_LIMITER : TASK_HYDRO_END_FORCE;
  /* a foreign cell touched by gravity alone has no gas here this step */
  const int sorted = touched && (T->local || T->t_drift >= 0);
  if (graph_add_cell_task(e, sorted, TASK_SORT, T, &T->hydro.t_sort) ||
      graph_add_cell_task(e, active, TASK_GHOST, T, &T->hydro.t_ghost) ||
      graph_add_cell_task(e, T->local && touched && (e->hydro.limiter || active),
                          end_type, T, &T->hydro.t_limiter))
    return -1;
  ends->entry[0] = T->hydro.t_sort;
  ends->exit[0] = T->hydro.t_limiter;
  return graph_depend(e, T->hydro.t_ghost, T->hydro.t_limiter);
}

static int add_interactions(struct engine *e) {
  static const struct interactions add = {add_self, add_pair};
  return for_interactions(e, &add, 0);
}

const struct physics_module module_hydro = {
    .name = "hydro",
    .enabled = enabled,
    .prepare_cells = prepare_cells,
    .mark_touched = mark_touched,
    .add_resources = add_resources,
    .add_cell_tasks = add_cell_tasks,
    .add_interactions = add_interactions,
};

/* ---- what hydro's tasks do (the rows of task_types.h) ---- */

static struct particle_cache *thread_cache(struct engine *e) {
  return &e->caches[qsched_thread_id()];
}

void hydro_task_sort(struct engine *e, const struct task_args *a) {
  (void)e;
  cell_sort_top(a->ci);
}

void hydro_task_density_self(struct engine *e, const struct task_args *a) {
  interact_density_self(&e->hydro, a->ci, e->ti_current, thread_cache(e));
}

void hydro_task_density_pair(struct engine *e, const struct task_args *a) {
  interact_density_pair(&e->hydro, a->ci, a->cj, a->sid, a->shift,
                        e->ti_current, thread_cache(e));
}

void hydro_task_ghost(struct engine *e, const struct task_args *a) {
  struct ghost_stats st = {0, 0, 0};
  ghost_run(&e->hydro, &e->space, a->ci, e->ti_current, e->tl.time_base,
            e->dx_max_at_start, &st);
  domain_pack_rho(e, a->ci);
  while (atomic_flag_test_and_set(&e->ghost_lock)) {
  }
  e->ghost.redone += st.redone;
  e->ghost.unconverged += st.unconverged;
  e->ghost.capped += st.capped;
  atomic_flag_clear(&e->ghost_lock);
}

void hydro_task_force_self(struct engine *e, const struct task_args *a) {
  interact_force_self(&e->hydro, a->ci, e->ti_current, thread_cache(e));
}

void hydro_task_force_pair(struct engine *e, const struct task_args *a) {
  interact_force_pair(&e->hydro, a->ci, a->cj, a->sid, a->shift,
                      e->ti_current, thread_cache(e));
}

/* Wakes up the inactive particles whose neighbours asked for it: their
 * step now ends at the first boundary of the requested bin (Saitoh &
 * Makino 2009).  The first half-kick of the step is redone for the shorter
 * step with the accelerations it was computed with (still in a_hydro and
 * the gpart's a_grav): the kick at the new end then completes a leapfrog
 * step of the new length. */
void hydro_task_limiter(struct engine *e, const struct task_args *a) {
  struct cell *T = a->ci;
  const integertime_t now = e->ti_current;
  int changed = 0;
  for (int i = 0; i < T->hydro.count; i++) {
    struct part *p = &T->hydro.parts[i];
    struct xpart *xp = &T->hydro.xparts[i];
    if (p->ti_end == now || p->wakeup_bin >= p->time_bin) continue;
    integertime_t end = timeline_next_boundary(now, p->wakeup_bin);
    if (end < p->ti_end) {
      integertime_t mid = p->ti_begin + (end - p->ti_begin) / 2;
      integrator_kick_gas(e, p, xp, (double)(mid - xp->ti_kick) * e->tl.time_base);
      xp->ti_kick = mid;
      p->ti_end = end;
      integrator_sync_gpart(e, p, xp);
      changed = 1;
    }
    p->wakeup_bin = 127;
  }
  if (changed) cell_update_ti_end_min(T);
}

void hydro_task_end_force(struct engine *e, const struct task_args *a) {
  (void)e;
  (void)a;
}
