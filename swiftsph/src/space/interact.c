/* interact.c - the self and pair loops of the density and force tasks.
 *
 * Each pair of particles is visited once and serves both of its particles
 * (density: each active one gathers within its own support; force: within
 * the larger of the two supports, the pressure and viscosity terms being
 * symmetric).  Pair loops follow Gonnet (2015): with both cells sorted
 * along the axis u joining them, particle i of ci only needs the particles
 * j of cj with d_j - d_i < R, R the pair's radius (|r_ij| >= |r_ij . u|).
 * `force` is a compile-time constant at each call, so the compiler emits
 * specialised density and force loops. */
#include "space/interact.h"

#include <math.h>
#include <stdlib.h>

#include "hydro/hydro.h"
#include "hydro/hydro_iact.h"

static inline int is_active(const struct part *p, integertime_t now) {
  return p->ti_end == now;
}

/* One pair of particles, dx = x_i - x_j: each active side gathers (density:
 * within its own support; force: within the larger support, from one
 * evaluation when both are active). */
static inline void interact_particles(const struct hydro_props *hp, int force,
                                      float r2, const float dx[3],
                                      struct part *pi, struct part *pj, int ai,
                                      int aj) {
  const float gamma = hp->kernel.gamma;
  const float Hi = gamma * pi->h, Hj = gamma * pj->h;
  const float mdx[3] = {-dx[0], -dx[1], -dx[2]};
  if (!force) {
    if (ai && r2 < Hi * Hi) iact_density(&hp->kernel, r2, dx, pi, pj->mass, pj->u, pj->v);
    if (aj && r2 < Hj * Hj) iact_density(&hp->kernel, r2, mdx, pj, pi->mass, pi->u, pi->v);
    return;
  }
  const float R = max_f(Hi, Hj);
  if (r2 >= R * R || r2 <= 0.f) return;
  if (ai && aj)
    iact_force_symmetric(hp, r2, dx, pi, pj);
  else if (ai)
    iact_force(hp, r2, dx, pi, pj);
  else
    iact_force(hp, r2, mdx, pj, pi);
}

int particle_cache_reserve(struct particle_cache *c, int n) {
  if (n <= c->capacity) return 0;
  float **arrays[6] = {&c->x, &c->y, &c->z, &c->H, &c->d, &c->r2};
  for (int k = 0; k < 6; k++) {
    float *a = realloc(*arrays[k], n * sizeof *a);
    if (!a) return -1;
    *arrays[k] = a;
  }
  int *hits = realloc(c->hits, n * sizeof *hits);
  if (hits) c->hits = hits;
  struct part **p = realloc(c->p, n * sizeof *p);
  if (!p || !hits) return -1;
  c->p = p;
  c->capacity = n;
  return 0;
}

void particle_cache_free(struct particle_cache *c) {
  free(c->x);
  free(c->y);
  free(c->z);
  free(c->H);
  free(c->d);
  free(c->r2);
  free(c->hits);
  free(c->p);
  *c = (struct particle_cache){NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, 0};
}

/* Fills entries [from, to) of the cache with c's particles (in the order
 * of `order`, or their own when NULL) at positions relative to ref. */
static void cache_fill(struct particle_cache *cache, struct cell *c,
                       const struct sort_entry *order, const double ref[3],
                       float gamma, int from, int to) {
  for (int b = from; b < to; b++) {
    struct part *p = &c->hydro.parts[order ? order[b].i : b];
    cache->x[b] = (float)(p->x[0] - ref[0]);
    cache->y[b] = (float)(p->x[1] - ref[1]);
    cache->z[b] = (float)(p->x[2] - ref[2]);
    cache->H[b] = gamma * p->h;
    cache->d[b] = order ? order[b].d : 0.f;
    cache->p[b] = p;
  }
}

/* The candidates [from, to) of the cache within reach of a particle at
 * (x, y, z) with support Hi: a branch-free pass (the compiler vectorises
 * it) that lists their indices in cache->hits; returns how many. */
static inline int find_hits(struct particle_cache *cache, int from, int to,
                            float x, float y, float z, float Hi) {
  const float *cx = cache->x, *cy = cache->y, *cz = cache->z, *cH = cache->H;
  float *r2 = cache->r2;
  for (int b = from; b < to; b++) {
    const float dx = x - cx[b], dy = y - cy[b], dz = z - cz[b];
    const float R = max_f(Hi, cH[b]);
    r2[b] = dx * dx + dy * dy + dz * dz - R * R; /* < 0: within reach */
  }
  int n = 0;
  for (int b = from; b < to; b++) {
    cache->hits[n] = b;
    n += r2[b] < 0.f;
  }
  return n;
}

/* Interacts particle pi (at xi relative to the cache's reference) with the
 * listed hits, skipping the hit `self` (pi itself) and the active hits
 * below index skip_active_below (pairs another pass has done). */
static inline void interact_hits(const struct hydro_props *hp, int force,
                                 struct particle_cache *cache, int n,
                                 struct part *pi, int ai, const float xi[3],
                                 integertime_t now, int self,
                                 int skip_active_below) {
  for (int k = 0; k < n; k++) {
    const int b = cache->hits[k];
    if (b == self) continue;
    struct part *pj = cache->p[b];
    const int aj = is_active(pj, now);
    if (aj ? b < skip_active_below : !ai) continue;
    const float dx[3] = {xi[0] - cache->x[b], xi[1] - cache->y[b],
                         xi[2] - cache->z[b]};
    const float r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
    interact_particles(hp, force, r2, dx, pi, pj, ai, aj);
  }
}

static int count_active(const struct cell *c, integertime_t now) {
  int n = 0;
  for (int i = 0; i < c->hydro.count; i++) n += is_active(&c->hydro.parts[i], now);
  return n;
}

/* Whether to sweep every particle (each pair once, from one side) rather
 * than only the active ones: the sweep costs all particles' windows, the
 * gather only the active ones' (twice for pairs, from both sides). */
static int sweep_all(int active, int count) { return 2 * active > count; }

/* Every pair of the cell once, and the density's self term for active
 * particles.  Mostly active: each particle meets those after it.  Few
 * active: each active particle meets all others, except the active ones
 * before it (they met it already). */
static inline __attribute__((always_inline)) void
self_loop(const struct hydro_props *hp, struct cell *c, integertime_t now,
          int force, struct particle_cache *cache) {
  static const float zero[3] = {0, 0, 0};
  const int active = count_active(c, now);
  if (active == 0) return;
  const int all = sweep_all(active, c->hydro.count);
  cache_fill(cache, c, NULL, c->loc, hp->kernel.gamma, 0, c->hydro.count);
  for (int i = 0; i < c->hydro.count; i++) {
    struct part *pi = cache->p[i];
    const int ai = is_active(pi, now);
    if (ai && !force) iact_density(&hp->kernel, 0.f, zero, pi, pi->mass, pi->u, pi->v);
    if (!all && !ai) continue;
    const float xi[3] = {cache->x[i], cache->y[i], cache->z[i]};
    int n = find_hits(cache, all ? i + 1 : 0, c->hydro.count, xi[0], xi[1], xi[2],
                      cache->H[i]);
    interact_hits(hp, force, cache, n, pi, ai, xi, now, all ? -1 : i,
                  all ? 0 : i);
  }
}

struct pair_geometry {
  const struct sort_entry *si, *sj;
  double offset;  /* d of cj's corner in ci's frame */
  float margin;   /* drifts since the sorts widen every window */
  float reach_i, reach_j; /* largest radius of each cell's particles that
                             the other side needs */
};

/* Particles of ci (all, or the active ones) meet cj's, cached in sorted
 * order relative to ci's corner: particle i scanned from ci's far end
 * meets the j with d_j - d_i below its radius, and the scan stops once
 * even the largest radius cannot reach cj. */
static inline __attribute__((always_inline)) void
sweep_forward(const struct hydro_props *hp, struct cell *ci, struct cell *cj,
              const struct pair_geometry *g, const double shift[3],
              integertime_t now, int force, int all, int cj_active,
              struct particle_cache *cache) {
  const float gamma = hp->kernel.gamma;
  double ref[3];
  for (int k = 0; k < 3; k++) ref[k] = ci->loc[k] - shift[k];
  const float reach_max = max_f(gamma * ci->hydro.h_max, g->reach_j) + g->margin;
  const float dj_min = (float)(g->sj[0].d + g->offset);
  /* Only the part of cj that the farthest sweeping particle of ci reaches
   * is cached (with few active particles, a thin slab of cj). */
  int a_far = ci->hydro.count - 1;
  while (a_far >= 0 && !all && !is_active(&ci->hydro.parts[g->si[a_far].i], now)) a_far--;
  if (a_far < 0) return;
  const float reach_limit = (float)(g->si[a_far].d + reach_max - g->offset);
  int filled = 0;
  while (filled < cj->hydro.count && g->sj[filled].d < reach_limit) filled++;
  cache_fill(cache, cj, g->sj, ref, gamma, 0, filled);
  for (int a = ci->hydro.count - 1; a >= 0; a--) {
    const float di = g->si[a].d;
    if (di + reach_max < dj_min) break;
    struct part *pi = &ci->hydro.parts[g->si[a].i];
    const int ai = is_active(pi, now);
    if (!ai && !(all && cj_active)) continue;
    const float Hi = gamma * pi->h;
    const float reach = max_f(ai || force ? Hi : 0.f, g->reach_j) + g->margin;
    const float d_limit = (float)(di + reach - g->offset);
    const float xi[3] = {(float)(pi->x[0] - ci->loc[0]),
                         (float)(pi->x[1] - ci->loc[1]),
                         (float)(pi->x[2] - ci->loc[2])};
    int end = 0; /* the window: sorted keys below d_limit */
    while (end < filled && cache->d[end] < d_limit) end++;
    int n = find_hits(cache, 0, end, xi[0], xi[1], xi[2], Hi);
    interact_hits(hp, force, cache, n, pi, ai, xi, now, -1, 0);
  }
}

/* The active particles of cj meet ci's inactive ones (the active pairs
 * were done by sweep_forward), scanning ci from its near end. */
static inline __attribute__((always_inline)) void
sweep_backward(const struct hydro_props *hp, struct cell *ci, struct cell *cj,
               const struct pair_geometry *g, const double shift[3],
               integertime_t now, int force, struct particle_cache *cache) {
  const float gamma = hp->kernel.gamma;
  const int ni = ci->hydro.count;
  const float reach_max = max_f(gamma * cj->hydro.h_max, g->reach_i) + g->margin;
  const float di_max = g->si[ni - 1].d;
  /* Only the part of ci that the nearest active particle of cj reaches is
   * cached. */
  int b_near = 0;
  while (b_near < cj->hydro.count && !is_active(&cj->hydro.parts[g->sj[b_near].i], now)) b_near++;
  if (b_near == cj->hydro.count) return;
  const float reach_limit = (float)(g->sj[b_near].d + g->offset) - reach_max;
  int first = ni;
  while (first > 0 && g->si[first - 1].d > reach_limit) first--;
  cache_fill(cache, ci, g->si, ci->loc, gamma, first, ni);
  for (int b = 0; b < cj->hydro.count; b++) {
    const float dj = (float)(g->sj[b].d + g->offset);
    if (dj - reach_max > di_max) break;
    struct part *pj = &cj->hydro.parts[g->sj[b].i];
    if (!is_active(pj, now)) continue;
    const float Hj = gamma * pj->h;
    const float d_limit = dj - (max_f(Hj, g->reach_i) + g->margin);
    int start = ni; /* the window: sorted keys above d_limit */
    while (start > first && cache->d[start - 1] > d_limit) start--;
    const float xj[3] = {(float)(pj->x[0] + shift[0] - ci->loc[0]),
                         (float)(pj->x[1] + shift[1] - ci->loc[1]),
                         (float)(pj->x[2] + shift[2] - ci->loc[2])};
    int n = find_hits(cache, start, ni, xj[0], xj[1], xj[2], Hj);
    interact_hits(hp, force, cache, n, pj, 1, xj, now, -1, ni);
  }
}

/* Every pair between ci and cj (cj ahead along the sort axis sid, shifted
 * by shift) within reach, each once.  Mostly active: one sweep of all of
 * ci's particles.  Few active: ci's active particles sweep cj, then cj's
 * active ones sweep ci's inactive ones. */
static inline __attribute__((always_inline)) void
pair_loop(const struct hydro_props *hp, struct cell *ci, struct cell *cj,
          int sid, const double shift[3], integertime_t now, int force,
          struct particle_cache *cache) {
  if (ci->hydro.count == 0 || cj->hydro.count == 0) return;
  if (!cell_is_active_hydro(ci, now) && !cell_is_active_hydro(cj, now)) return;
  const int active_i = count_active(ci, now), active_j = count_active(cj, now);
  const float gamma = hp->kernel.gamma;
  float axis[3];
  sort_direction(sid, axis);
  /* The other side's radius a window needs: for the force always (pairs
   * within the larger support); for the density only when the other side
   * gathers - forward, cj's active particles; backward, never (the
   * inactive particles of ci do not gather). */
  struct pair_geometry g = {cell_sort(ci, sid), cell_sort(cj, sid), 0,
                            ci->top->hydro.dx_max_sort + cj->top->hydro.dx_max_sort,
                            force ? gamma * ci->hydro.h_max : 0.f,
                            force || active_j ? gamma * cj->hydro.h_max : 0.f};
  for (int k = 0; k < 3; k++)
    g.offset += (cj->loc[k] + shift[k] - ci->loc[k]) * axis[k];
  const int all = sweep_all(active_i + active_j, ci->hydro.count + cj->hydro.count);
  sweep_forward(hp, ci, cj, &g, shift, now, force, all, active_j > 0, cache);
  if (!all && active_j > 0)
    sweep_backward(hp, ci, cj, &g, shift, now, force, cache);
}

void interact_density_self(const struct hydro_props *hp, struct cell *c,
                           integertime_t now, struct particle_cache *cache) {
  self_loop(hp, c, now, 0, cache);
}

void interact_force_self(const struct hydro_props *hp, struct cell *c,
                         integertime_t now, struct particle_cache *cache) {
  self_loop(hp, c, now, 1, cache);
}

void interact_density_pair(const struct hydro_props *hp, struct cell *ci,
                           struct cell *cj, int sid, const double shift[3],
                           integertime_t now, struct particle_cache *cache) {
  pair_loop(hp, ci, cj, sid, shift, now, 0, cache);
}

void interact_force_pair(const struct hydro_props *hp, struct cell *ci,
                         struct cell *cj, int sid, const double shift[3],
                         integertime_t now, struct particle_cache *cache) {
  pair_loop(hp, ci, cj, sid, shift, now, 1, cache);
}

static double box_distance2(const struct cell *c, const double x[3],
                            const double shift[3]) {
  double d2 = 0;
  for (int k = 0; k < 3; k++) {
    double lo = c->loc[k] + shift[k], hi = lo + c->width[k];
    double d = x[k] < lo ? lo - x[k] : (x[k] > hi ? x[k] - hi : 0);
    d2 += d * d;
  }
  return d2;
}

static int list_push(struct neighbour_list *l, struct neighbour n) {
  if (l->count == l->capacity) {
    int cap = l->capacity ? 2 * l->capacity : 256;
    struct neighbour *items = realloc(l->items, cap * sizeof *items);
    if (!items) return -1;
    l->items = items;
    l->capacity = cap;
  }
  l->items[l->count++] = n;
  return 0;
}

int interact_collect_neighbours(const struct cell *c, const double x[3],
                                const double shift[3], float R,
                                struct neighbour_list *l) {
  if (c->hydro.count == 0 || box_distance2(c, x, shift) > (double)R * R) return 0;
  if (c->hydro.split) {
    for (int k = 0; k < 8; k++)
      if (interact_collect_neighbours(c->progeny[k], x, shift, R, l)) return -1;
    return 0;
  }
  for (int j = 0; j < c->hydro.count; j++) {
    const struct part *pj = &c->hydro.parts[j];
    struct neighbour n;
    for (int k = 0; k < 3; k++) {
      n.dx[k] = (float)(x[k] - (pj->x[k] + shift[k]));
      n.v[k] = pj->v[k];
    }
    n.r2 = n.dx[0] * n.dx[0] + n.dx[1] * n.dx[1] + n.dx[2] * n.dx[2];
    n.mass = pj->mass;
    n.u = pj->u;
    if (n.r2 < R * R && list_push(l, n)) return -1;
  }
  return 0;
}

void interact_density_from_list(const struct hydro_props *hp, struct part *p,
                                const struct neighbour_list *l) {
  const float H = hp->kernel.gamma * p->h, H2 = H * H;
  hydro_init_density(p);
  for (int n = 0; n < l->count; n++) {
    const struct neighbour *nb = &l->items[n];
    if (nb->r2 < H2) iact_density(&hp->kernel, nb->r2, nb->dx, p, nb->mass, nb->u, nb->v);
  }
}
