/* ghost.c - the per-particle smoothing-length solve (see ghost.h).
 *
 * A particle whose h must move further than one trusted Newton step
 * collects its candidate neighbours - every particle within the
 * support of 1.25 times its new h, at most the cell's cap - from the top
 * cells around it, and each further iteration loops over that short list
 * (collecting again if h outgrows it). */
#include "hydro/ghost.h"

#include <math.h>
#include <stdlib.h>

#include "hydro/hydro.h"
#include "space/interact.h"

/* Fills l with p's candidates within radius R, from the 27 top cells
 * around `top`.  Returns -1 when the list cannot grow. */
static int collect(const struct space *s, const struct cell *top,
                   const struct part *p, float R, struct neighbour_list *l) {
  int idx[3];
  for (int d = 0; d < 3; d++)
    idx[d] = (int)lround((top->loc[d] - s->origin[d]) / top->width[d]);
  l->count = 0;
  for (int o = 0; o < 27; o++) {
    const int off[3] = {o / 9 - 1, (o / 3) % 3 - 1, o % 3 - 1};
    double shift[3];
    const struct cell *nb =
        space_top_neighbour(s, idx[0], idx[1], idx[2], off, shift);
    if (nb && interact_collect_neighbours(nb, p->x, shift, R, l)) return -1;
  }
  return 0;
}

/* One safeguarded Newton-Raphson step from h; updates the bracket. */
static double next_h(double h, double F, double dF, double *lo, double *hi) {
  if (F > 0)
    *hi = h; /* too many neighbours */
  else
    *lo = h;
  double h_new = dF > 0 ? h - F / dF : 2 * h;
  h_new = fmin(fmax(h_new, 0.5 * h), 2 * h);
  if (h_new <= *lo || h_new >= *hi)
    h_new = isfinite(*hi) ? 0.5 * (*lo + *hi) : fmin(2 * h, fmax(h_new, *lo));
  return h_new;
}

static void solve_h(const struct hydro_props *hp, const struct space *s,
                    const struct cell *top, struct part *p, float h_cap,
                    struct neighbour_list *l, struct ghost_stats *stats) {
  double lo = 0, hi = INFINITY;
  float collected_h = 0; /* l holds the candidates of supports up to this */
  for (int it = 0;; it++) {
    double F, dF;
    hydro_h_equation(hp, p, &F, &dF);
    double h = p->h;
    double h_new = next_h(h, F, dF, &lo, &hi);
    h_new = fmin(fmax(h_new, hp->h_min), h_cap);
    const double dh = h_new - h;
    if (fabs(dh) <= hp->h_tolerance * h) break;
    if (fabs(dh) <= 10 * hp->h_tolerance * h) {
      /* A last Newton step of |dh/h| <= 10 h_tolerance: h_new is within
       * (dh/h)^2 of the root, and rho and n at h_new are, to that order,
       * their first-order Taylor expansion.  The velocity derivatives have
       * no h-derivative sums: they keep the estimate at h (normalised by
       * the old rho), a relative change of a few |dh/h| in quantities that
       * only set the switches and the drift of h.  This saves recomputing
       * the density of most particles whose predicted h was slightly off
       * (93% of those in a 32^3 Sedov run). */
      const float rho_old = p->rho;
      p->h = (float)h_new;
      p->rho += p->rho_dh * (float)dh;
      p->wcount += p->wcount_dh * (float)dh;
      p->rho_u += p->rho_u_dh * (float)dh;
      const float keep = p->rho / rho_old;
      for (int l = 0; l < 3; l++)
        for (int k = 0; k < 3; k++) p->grad_v[l][k] *= keep;
      break;
    }
    if (h_new == h) { /* pinned at a bound */
      if (h_new == h_cap && h_cap < hp->h_max) stats->capped++;
      break;
    }
    if (it == hp->max_ghost_iterations) {
      stats->unconverged++;
      break;
    }
    p->h = (float)h_new;
    if (p->h > collected_h) {
      collected_h = fminf(1.25f * p->h, h_cap);
      if (collect(s, top, p, hp->kernel.gamma * collected_h, l)) {
        stats->unconverged++; /* out of memory: keep the last h */
        break;
      }
    }
    interact_density_from_list(hp, p, l);
  }
  stats->redone += collected_h > 0;
}

static void ghost_cell(const struct hydro_props *hp, const struct space *s,
                       struct cell *top, struct cell *c, integertime_t now,
                       double time_base, float dx_max, float h_cap,
                       struct neighbour_list *l, struct ghost_stats *stats) {
  if (!cell_is_active_hydro(c, now)) return;
  if (c->hydro.task_leaf) {
    double w = fmin(c->width[0], fmin(c->width[1], c->width[2]));
    /* the pair tasks' reach: w must cover H plus both sides' drifts */
    h_cap = fminf(h_cap, (float)((w - 2 * dx_max) / hp->kernel.gamma));
  }
  if (c->hydro.split) {
    for (int k = 0; k < 8; k++)
      ghost_cell(hp, s, top, c->progeny[k], now, time_base, dx_max, h_cap, l,
                 stats);
    return;
  }
  for (int i = 0; i < c->hydro.count; i++) {
    struct part *p = &c->hydro.parts[i];
    if (p->ti_end != now) continue;
    solve_h(hp, s, top, p, h_cap, l, stats);
    hydro_end_density(hp, p, (double)(now - p->ti_begin) * time_base);
  }
}

void ghost_run(const struct hydro_props *hp, const struct space *s,
               struct cell *top, integertime_t now, double time_base,
               float dx_max, struct ghost_stats *stats) {
  struct neighbour_list l = {NULL, 0, 0};
  ghost_cell(hp, s, top, top, now, time_base, dx_max, hp->h_max, &l, stats);
  free(l.items);
  cell_update_h_max(top);
}
