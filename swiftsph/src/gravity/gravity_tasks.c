/* gravity_tasks.c - the tree walks of the fast multipole method.
 *
 * Why and the order of the tasks: gravity_tasks.h.  How: every cell's
 * struct gravity_tensors (multipole.h) holds its multipole, built
 * bottom-up by gravity_multipoles_build, and its local field, filled by
 * M2L in the self, pair and long-range walks and emptied by gravity_down.
 * The walks recurse over pairs of cells (Dehnen 2002's dual tree walk): a
 * pair that passes the opening criterion interacts through one M2L, for
 * both sides when both are active (mutual, so momentum is conserved);
 * otherwise the larger cell is opened, and two leaves interact directly
 * (grav_p2p.c).  Recursion happens per cell pair, never per particle.
 * A cell's activity is its tensors' nr_active, counted from the gparts by
 * gravity_multipoles_build, so the walks agree with the particles' time
 * steps whatever state the cells' ti_end_min are in. */
#include "gravity/gravity_tasks.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gravity/softening.h"

/* What a walk below one task needs. */
struct walk {
  const struct gravity_props *gp;
  double shift[3];     /* added to the second cell's positions */
  double r_s;          /* > 0: truncated kernels (periodic box) */
  double r_cut;        /* periodic: no pair force beyond r_cut_max r_s */
  integertime_t now;
};

static void walk_init(struct walk *w, const struct gravity_props *gp,
                      const double shift[3], integertime_t now) {
  w->gp = gp;
  for (int k = 0; k < 3; k++) w->shift[k] = shift ? shift[k] : 0.0;
  w->r_s = gp->periodic ? gp->r_s : 0.0;
  w->r_cut = gp->periodic ? gp->r_cut_max * gp->r_s : 0.0;
  w->now = now;
}

/* ---- tensors' storage ---- */

static int subtree_size(const struct cell *c) {
  int n = 1;
  if (c->split)
    for (int k = 0; k < 8; k++)
      if (c->progeny[k]) n += subtree_size(c->progeny[k]);
  return n;
}

/* Pre-order, so the top cell's tensors are the start of the block. */
static struct gravity_tensors *assign_tensors(struct cell *c,
                                              struct gravity_tensors *next) {
  c->grav.tensors = next++;
  if (c->split)
    for (int k = 0; k < 8; k++)
      if (c->progeny[k]) next = assign_tensors(c->progeny[k], next);
  return next;
}

static void clear_tensors(struct cell *c) {
  c->grav.tensors = NULL;
  if (c->split)
    for (int k = 0; k < 8; k++)
      if (c->progeny[k]) clear_tensors(c->progeny[k]);
}

int gravity_tensors_alloc(struct space *s, struct sph_error *e) {
  for (int t = 0; t < s->nr_top; t++) {
    const int n = subtree_size(&s->top[t]);
    struct gravity_tensors *block = calloc((size_t)n, sizeof *block);
    if (!block) {
      gravity_tensors_free(s);
      return sph_fail(e, "gravity: out of memory for the multipoles of %d cells",
                      n);
    }
    assign_tensors(&s->top[t], block);
  }
  return 0;
}

void gravity_tensors_free(struct space *s) {
  for (int t = 0; t < s->nr_top; t++) {
    free(s->top[t].grav.tensors);
    clear_tensors(&s->top[t]);
  }
}

/* ---- multipoles ---- */

static void cell_centre(const struct cell *c, double centre[3]) {
  for (int k = 0; k < 3; k++) centre[k] = c->loc[k] + 0.5 * c->width[k];
}

/* The leaf's part of the reset: the active gparts' accumulators (unless
 * `copies`: gparts received from their owner, who reset them), and the
 * leaf's count and smallest a_grav_prev of them. */
static void reset_active_gparts(struct cell *c, integertime_t now, int copies) {
  struct gravity_tensors *t = c->grav.tensors;
  for (int i = 0; i < c->grav.count; i++) {
    struct gpart *g = &c->grav.parts[i];
    if (!gpart_is_active(g, now)) continue;
    if (!copies) {
      g->a_grav_prev = sqrtf(g->a_grav[0] * g->a_grav[0] +
                             g->a_grav[1] * g->a_grav[1] +
                             g->a_grav[2] * g->a_grav[2]);
      g->a_grav[0] = g->a_grav[1] = g->a_grav[2] = 0.f;
      g->potential = 0.f;
    }
    t->nr_active++;
    t->a_prev_min = g->a_grav_prev < t->a_prev_min ? g->a_grav_prev : t->a_prev_min;
  }
}

/* The bounding box of a leaf's gparts (empty: lo > hi). */
static void leaf_box(struct cell *c) {
  struct gravity_tensors *t = c->grav.tensors;
  for (int k = 0; k < 3; k++) {
    t->box_lo[k] = HUGE_VAL;
    t->box_hi[k] = -HUGE_VAL;
  }
  for (int i = 0; i < c->grav.count; i++)
    for (int k = 0; k < 3; k++) {
      const double x = c->grav.parts[i].x[k];
      t->box_lo[k] = x < t->box_lo[k] ? x : t->box_lo[k];
      t->box_hi[k] = x > t->box_hi[k] ? x : t->box_hi[k];
    }
}

static void build_cell(struct cell *c, integertime_t now, int copies) {
  struct gravity_tensors *t = c->grav.tensors;
  double centre[3];
  cell_centre(c, centre);
  t->l.touched = 0;
  t->nr_active = 0;
  t->a_prev_min = FLT_MAX;
  if (!c->split) {
    reset_active_gparts(c, now, copies);
    gravity_p2m(&t->m, c->grav.parts, c->grav.count, centre);
    leaf_box(c);
    return;
  }
  for (int k = 0; k < 3; k++) {
    t->box_lo[k] = HUGE_VAL;
    t->box_hi[k] = -HUGE_VAL;
  }
  const struct gravity_multipole *children[8];
  int n = 0;
  for (int k = 0; k < 8; k++) {
    struct cell *p = c->progeny[k];
    if (!p) continue;
    build_cell(p, now, copies);
    const struct gravity_tensors *pt = p->grav.tensors;
    children[n++] = &pt->m;
    t->nr_active += pt->nr_active;
    t->a_prev_min = pt->a_prev_min < t->a_prev_min ? pt->a_prev_min : t->a_prev_min;
    for (int d = 0; d < 3; d++) {
      t->box_lo[d] = pt->box_lo[d] < t->box_lo[d] ? pt->box_lo[d] : t->box_lo[d];
      t->box_hi[d] = pt->box_hi[d] > t->box_hi[d] ? pt->box_hi[d] : t->box_hi[d];
    }
  }
  gravity_m2m(&t->m, children, n, centre);
  /* The children's bounds are loose; the exact r_max and powers open fewer
   * cells (one pass over the cell's particles, as for r_max alone). */
  if (t->m.M[0] > 0.0) gravity_absolute_powers(&t->m, c->grav.parts, c->grav.count);
}

void gravity_multipoles_build(const struct gravity_props *gp, struct cell *T,
                              integertime_t now) {
  (void)gp; /* the multipoles need no constant; kept for the task's form */
  build_cell(T, now, 0);
}

void gravity_multipoles_build_below(struct cell *T, integertime_t now) {
  for (int k = 0; T->split && k < 8; k++) build_cell(T->progeny[k], now, 1);
}

/* ---- the walks ---- */

/* R = com_i - (com_j + shift) and its square. */
static double separation(const struct gravity_tensors *ti,
                         const struct gravity_tensors *tj,
                         const double shift[3], double R[3]) {
  for (int k = 0; k < 3; k++) R[k] = ti->m.com[k] - tj->m.com[k] - shift[k];
  return R[0] * R[0] + R[1] * R[1] + R[2] * R[2];
}

/* Periodic box: every particle pair of the two cells is beyond the
 * tree's reach r_cut_max r_s (the mesh alone covers them).  Two lower
 * bounds of the pairs' distances: the gap between the particles' bounding
 * boxes (cj's shifted), and that between the spheres of radius r_max
 * about the coms; the boxes' is the tighter one for the leaves of a
 * uniform background, which are wider than the cut-off: with the spheres
 * alone, leaves two apart (a leaf's width between them) were walked down
 * to P2P. */
static int beyond_cut(const struct gravity_props *gp,
                      const struct gravity_tensors *ti,
                      const struct gravity_tensors *tj, const double shift[3],
                      double r2) {
  if (!gp->periodic) return 0;
  const double r_cut = gp->r_cut_max * gp->r_s;
  const double gap = sqrt(r2) - ti->m.r_max - tj->m.r_max;
  if (gap > r_cut) return 1;
  double box2 = 0.0;
  for (int k = 0; k < 3; k++) {
    const double lo = tj->box_lo[k] + shift[k], hi = tj->box_hi[k] + shift[k];
    const double d = ti->box_lo[k] > hi ? ti->box_lo[k] - hi
                                        : (lo > ti->box_hi[k] ? lo - ti->box_hi[k] : 0.0);
    box2 += d * d;
  }
  return box2 > r_cut * r_cut;
}

static void walk_pair(const struct walk *w, struct cell *ci, struct cell *cj);

/* May a cell and each gpart of a leaf interact point by point (M2P and
 * its reaction)?  The leaf's gparts as points without extent: the
 * criterion of the pair at the nearest and at the farthest distance
 * they can be from the cell's com (r -+ r_max: Newton's terms are largest
 * at the first, the truncated kernel's Gaussian converges worst at the
 * second, and between them neither is worse). */
static int points_accept(const struct gravity_props *gp,
                         const struct gravity_tensors *leaf,
                         const struct gravity_tensors *ts, double r2) {
  const double r = sqrt(r2), r_near = r - leaf->m.r_max;
  if (r_near <= 0.0) return 0;
  struct gravity_tensors points = *leaf;
  points.m.r_max = 0.0;
  for (int k = 1; k <= GRAVITY_ORDER; k++) points.m.power[k] = 0.0;
  const double r_far = r + leaf->m.r_max;
  return gravity_mac_accept(gp, &points, ts, r_near * r_near) &&
         gravity_mac_accept(gp, &points, ts, r_far * r_far);
}

/* The leaf's gparts and S's multipole point by point: M2P onto the active
 * gparts, their P2L onto S's field when S is active (S's positions plus
 * s_shift are in the leaf's frame). */
static void m2p_leaf(const struct walk *w, struct cell *leaf,
                     struct gravity_tensors *ts, const double s_shift[3]) {
  for (int i = 0; i < leaf->grav.count; i++) {
    struct gpart *g = &leaf->grav.parts[i];
    const int active = gpart_is_active(g, w->now);
    if (!active && !ts->nr_active) continue;
    double R[3], a[3], pot;
    for (int k = 0; k < 3; k++) R[k] = g->x[k] - ts->m.com[k] - s_shift[k];
    gravity_m2p_mutual(&ts->m, ts->nr_active ? &ts->l : NULL, g->mass, R,
                       w->r_s, active ? a : NULL, &pot);
    if (!active) continue;
    for (int k = 0; k < 3; k++) g->a_grav[k] += (float)(w->gp->G * a[k]);
    g->potential += (float)(w->gp->G * pot);
  }
}

/* A leaf against the tree of S (S's positions plus s_shift in the leaf's
 * frame): point by point where points_accept says so, P2P in S's leaves,
 * S opened elsewhere. */
static void walk_leaf(const struct walk *w, struct cell *leaf, struct cell *S,
                      const double s_shift[3]) {
  struct gravity_tensors *tl = leaf->grav.tensors, *ts = S->grav.tensors;
  if (!S->grav.count || (!tl->nr_active && !ts->nr_active)) return;
  double R[3];
  const double r2 = separation(tl, ts, s_shift, R);
  if (beyond_cut(w->gp, tl, ts, s_shift, r2)) return;
  if (points_accept(w->gp, tl, ts, r2)) {
    m2p_leaf(w, leaf, ts, s_shift);
    return;
  }
  if (!S->split) {
    gravity_p2p_pair(w->gp->G, w->r_s, w->r_cut, leaf->grav.parts,
                     leaf->grav.count, S->grav.parts, S->grav.count, s_shift,
                     w->now);
    return;
  }
  for (int k = 0; k < 8; k++)
    if (S->progeny[k]) walk_leaf(w, leaf, S->progeny[k], s_shift);
}

/* A leaf this many times wider (r_max) than the split cell it meets walks
 * that cell's tree itself (walk_leaf).  Why: opening the other cell
 * instead leaves every accepted M2L with the leaf's own extent in its
 * error, about the same error for every piece of the other cell: a sparse
 * leaf at the edge of a Plummer sphere (48 gparts, r_max 1.9) took 1,574
 * M2L, each within the adaptive criterion's budget, whose errors added up
 * to 1% of its particles' accelerations.  Point by point (M2P and its
 * reaction), each piece's error is its own (Dehnen 2002's body-cell
 * interactions).  Why 2: at 1 every leaf a little wider than its
 * neighbour goes point by point, 1.5 times the instructions of 2 for the
 * same 99th percentile on the benchmark's Plummer sphere; at 4 the
 * percentile at epsilon_fmm 1e-3 was 2.8e-3 instead of 1.6e-3
 * (docs/swiftsph/gravity.md). */
#define GRAVITY_LEAF_WALK_RATIO 2.0

/* Opens the larger cell by r_max, or, when that is a leaf much larger
 * than the other, walks the other's tree with the leaf. */
static void walk_open(const struct walk *w, struct cell *ci, struct cell *cj) {
  const double rho_i = ci->grav.tensors->m.r_max, rho_j = cj->grav.tensors->m.r_max;
  const double back[3] = {-w->shift[0], -w->shift[1], -w->shift[2]};
  if (!ci->split && rho_i > GRAVITY_LEAF_WALK_RATIO * rho_j) {
    walk_leaf(w, ci, cj, w->shift);
    return;
  }
  if (!cj->split && rho_j > GRAVITY_LEAF_WALK_RATIO * rho_i) {
    walk_leaf(w, cj, ci, back);
    return;
  }
  const int open_i = ci->split && (!cj->split || rho_i >= rho_j);
  for (int k = 0; k < 8; k++) {
    struct cell *p = open_i ? ci->progeny[k] : cj->progeny[k];
    if (!p) continue;
    if (open_i)
      walk_pair(w, p, cj);
    else
      walk_pair(w, ci, p);
  }
}

static void walk_pair(const struct walk *w, struct cell *ci, struct cell *cj) {
  struct gravity_tensors *ti = ci->grav.tensors, *tj = cj->grav.tensors;
  if (!ci->grav.count || !cj->grav.count) return;
  if (!ti->nr_active && !tj->nr_active) return;
  double R[3];
  const double r2 = separation(ti, tj, w->shift, R);
  if (beyond_cut(w->gp, ti, tj, w->shift, r2)) return;
  if (gravity_mac_accept(w->gp, ti, tj, r2)) {
    gravity_m2l_mutual(ti->nr_active ? &ti->l : NULL, &ti->m,
                       tj->nr_active ? &tj->l : NULL, &tj->m, R, w->r_s);
    return;
  }
  if (ci->split || cj->split) {
    walk_open(w, ci, cj);
    return;
  }
  gravity_p2p_pair(w->gp->G, w->r_s, w->r_cut, ci->grav.parts, ci->grav.count,
                   cj->grav.parts, cj->grav.count, w->shift, w->now);
}

static void walk_self(const struct walk *w, struct cell *c) {
  if (!c->grav.count || !c->grav.tensors->nr_active) return;
  if (!c->split) {
    gravity_p2p_self(w->gp->G, w->r_s, w->r_cut, c->grav.parts, c->grav.count,
                     w->now);
    return;
  }
  for (int k = 0; k < 8; k++) {
    if (!c->progeny[k]) continue;
    walk_self(w, c->progeny[k]);
    for (int l = k + 1; l < 8; l++)
      if (c->progeny[l]) walk_pair(w, c->progeny[k], c->progeny[l]);
  }
}

void gravity_self(const struct gravity_props *gp, struct cell *c,
                  integertime_t now) {
  struct walk w;
  walk_init(&w, gp, NULL, now);
  walk_self(&w, c);
}

void gravity_pair(const struct gravity_props *gp, struct cell *ci,
                  struct cell *cj, const double shift[3], integertime_t now) {
  struct walk w;
  walk_init(&w, gp, shift, now);
  walk_pair(&w, ci, cj);
}

/* ---- top-level pairs ---- */

/* The periodic image of cj nearest ci, by the cells' centres (symmetric:
 * round(-x) = -round(x)). */
static void nearest_image_shift(const struct space *s, const struct cell *ci,
                                const struct cell *cj, double shift[3]) {
  for (int k = 0; k < 3; k++) {
    shift[k] = 0.0;
    if (!s->periodic) continue;
    const double d = (cj->loc[k] + 0.5 * cj->width[k]) -
                     (ci->loc[k] + 0.5 * ci->width[k]);
    shift[k] = -s->dim[k] * round(d / s->dim[k]);
  }
}

static double norm(const double v[3]) {
  return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

int gravity_cells_may_pair(const struct gravity_props *gp, const double dx[3],
                           const double wi[3], const double wj[3]) {
  const double di = norm(wi), dj = norm(wj);
  /* the coms lie in their cells: at least this far apart */
  const double r_min = norm(dx) - 0.5 * (di + dj);
  if (gp->periodic && r_min > gp->r_cut_max * gp->r_s) return 0;
  /* r_max is at most a cell's diagonal while its particles stay in it;
   * half as much again for their drift before the next rebuild */
  const double rho_sum = 1.5 * (di + dj);
  return !(rho_sum < gp->theta_cr * r_min);
}

/* Two top cells on different MPI ranks whose particles no rank holds
 * together (beyond gravity_cells_may_pair's reach) meet by their
 * multipoles whatever the criterion says. */
static int particles_apart(const struct gravity_props *gp, const struct cell *ci,
                           const struct cell *cj, const double shift[3]) {
  if (ci->top != ci || cj->top != cj || ci->owner == cj->owner) return 0;
  double dx[3];
  for (int k = 0; k < 3; k++)
    dx[k] = ci->loc[k] + 0.5 * ci->width[k] - (cj->loc[k] + 0.5 * cj->width[k] + shift[k]);
  return !gravity_cells_may_pair(gp, dx, ci->width, cj->width);
}

enum gravity_top_kind gravity_top_pair_kind(const struct gravity_props *gp,
                                            const struct space *s,
                                            const struct cell *ci,
                                            const struct cell *cj,
                                            double shift[3]) {
  nearest_image_shift(s, ci, cj, shift);
  const struct gravity_tensors *ti = ci->grav.tensors, *tj = cj->grav.tensors;
  /* the mass, not the count: a foreign cell that is no proxy here has
   * its multipole (domain_share_top_tensors) but no particles */
  if (!(ti->m.M[0] > 0.0) || !(tj->m.M[0] > 0.0)) return GRAVITY_TOP_NONE;
  double R[3];
  const double r2 = separation(ti, tj, shift, R);
  if (beyond_cut(gp, ti, tj, shift, r2)) return GRAVITY_TOP_NONE;
  return gravity_mac_accept(gp, ti, tj, r2) || particles_apart(gp, ci, cj, shift)
             ? GRAVITY_TOP_LONG_RANGE
             : GRAVITY_TOP_PAIR;
}

void gravity_long_range(const struct gravity_props *gp, const struct space *s,
                        struct cell *T, integertime_t now) {
  (void)now; /* activity is T's nr_active, counted for now */
  struct gravity_tensors *t = T->grav.tensors;
  if (!T->grav.count || !t->nr_active) return;
  const double r_s = gp->periodic ? gp->r_s : 0.0;
  for (int j = 0; j < s->nr_top; j++) {
    const struct cell *cj = &s->top[j];
    double shift[3], R[3];
    if (cj == T ||
        gravity_top_pair_kind(gp, s, T, cj, shift) != GRAVITY_TOP_LONG_RANGE)
      continue;
    separation(t, cj->grav.tensors, shift, R);
    gravity_m2l(&t->l, &cj->grav.tensors->m, R, r_s);
  }
}

/* ---- down ---- */

static void l2p_leaf(const struct gravity_props *gp, struct cell *c,
                     integertime_t now) {
  const struct gravity_tensors *t = c->grav.tensors;
  if (!t->l.touched) return;
  for (int i = 0; i < c->grav.count; i++) {
    struct gpart *g = &c->grav.parts[i];
    if (!gpart_is_active(g, now)) continue;
    double y[3], a[3], pot;
    for (int k = 0; k < 3; k++) y[k] = g->x[k] - t->m.com[k];
    gravity_l2p(&t->l, y, a, &pot);
    for (int k = 0; k < 3; k++) g->a_grav[k] += (float)(gp->G * a[k]);
    g->potential += (float)(gp->G * pot);
  }
}

static void down_cell(const struct gravity_props *gp, struct cell *c,
                      const struct gravity_tensors *parent,
                      integertime_t now) {
  struct gravity_tensors *t = c->grav.tensors;
  if (!c->grav.count || !t->nr_active) return;
  if (parent) {
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = t->m.com[k] - parent->m.com[k];
    gravity_l2l(&t->l, &parent->l, d);
  }
  if (!c->split) {
    l2p_leaf(gp, c, now);
    return;
  }
  for (int k = 0; k < 8; k++)
    if (c->progeny[k]) down_cell(gp, c->progeny[k], t->l.touched ? t : NULL, now);
}

void gravity_down(const struct gravity_props *gp, struct cell *T,
                  integertime_t now) {
  down_cell(gp, T, NULL, now);
}

double gravity_timestep(const struct gravity_props *gp, const struct gpart *g) {
  const double a = sqrt((double)g->a_grav[0] * g->a_grav[0] +
                        (double)g->a_grav[1] * g->a_grav[1] +
                        (double)g->a_grav[2] * g->a_grav[2]);
  if (a == 0.0) return HUGE_VAL;
  return sqrt(2.0 * gp->eta * g->epsilon / a);
}
