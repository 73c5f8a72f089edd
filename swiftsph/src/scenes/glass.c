/* glass.c - relaxes random particles into a glass (see glass.h).
 *
 * Each step bins the particles into a periodic grid of cells at least one
 * kernel support wide, sums for every particle i the number density
 * n_i = sum_j W(r_ij, h) and its gradient, and moves i by
 *     dx_i = -c s^2 grad n_i / n,
 * with s the mean spacing and n = 1 / s^3 the mean density, capped at
 * MAX_MOVE spacings: particles drift from where they are crowded to where
 * they are sparse.  For a density ripple this is an explicit diffusion step
 * of coefficient c s^2.  From a random start (20% scatter) with c = 1.3 for
 * STEPS / 2 steps and 0.65 for the rest, 30 steps leave 0.25% (Wendland C2,
 * eta 1.4; 0.2-0.6% for the other kernels), as 80 steps of c = 0.5 do;
 * c = 2.5 no longer converges.  The final pass only measures the scatter
 * (tests/swiftsph/test_glass.c checks it). */
#include "scenes/glass.h"

#include <math.h>
#include <stdlib.h>

#define STEPS 30
#define STEP_FACTOR 1.3
#define MAX_MOVE 0.3

struct grid {
  int cells[3];
  double width[3];
  size_t *start;  /* first particle of each cell in cell order, plus the end */
  size_t *order;  /* particle indices in cell order */
  double *sorted; /* their positions, in cell order (contiguous per cell) */
};

static int cell_coordinate(const struct grid *g, double x, int d) {
  int c = (int)(x / g->width[d]);
  return c < g->cells[d] ? c : g->cells[d] - 1;
}

static int cell_index(const struct grid *g, const double x[3]) {
  return (cell_coordinate(g, x[0], 0) * g->cells[1] + cell_coordinate(g, x[1], 1)) *
             g->cells[2] + cell_coordinate(g, x[2], 2);
}

/* Counting sort of the particles by cell. */
static void grid_fill(struct grid *g, const double *x, size_t count) {
  size_t total = (size_t)g->cells[0] * g->cells[1] * g->cells[2];
  for (size_t c = 0; c <= total; c++) g->start[c] = 0;
  for (size_t i = 0; i < count; i++) g->start[cell_index(g, &x[3 * i]) + 1]++;
  for (size_t c = 0; c < total; c++) g->start[c + 1] += g->start[c];
  for (size_t i = 0; i < count; i++) {
    size_t s = g->start[cell_index(g, &x[3 * i])]++;
    g->order[s] = i;
    for (int d = 0; d < 3; d++) g->sorted[3 * s + d] = x[3 * i + d];
  }
  for (size_t c = total; c > 0; c--) g->start[c] = g->start[c - 1];
  g->start[0] = 0;
}

/* Number density (in units of w / H^3) and the gradient sum
 * sum_j (dw/du) x_ij / r_ij of the particle at xi in cell c[3], over the
 * 27 cells around it.  A neighbour cell past the box's edge is the cell at
 * the other side with its particles shifted by the box size.  When an axis
 * has fewer than three cells, some of the 27 are the same cell shifted
 * differently: each is a different periodic image, and since H is at most
 * half the box at most one image of a particle is nearer than H. */
static void density_and_gradient(const struct grid *g, const double xi[3],
                                 const int c[3], const double size[3],
                                 const struct kernel *k, double H,
                                 double *density, double grad[3]) {
  int near[3][3];
  double shift[3][3];
  for (int d = 0; d < 3; d++)
    for (int o = 0; o < 3; o++) {
      int cell = c[d] + o - 1;
      shift[d][o] = cell < 0 ? -size[d] : cell >= g->cells[d] ? size[d] : 0;
      near[d][o] = (cell + g->cells[d]) % g->cells[d];
    }
  float w, dw;
  kernel_eval(k, 0.0f, &w, &dw);
  *density = w;
  grad[0] = grad[1] = grad[2] = 0;
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++)
      for (int e = 0; e < 3; e++) {
        int cell = (near[0][a] * g->cells[1] + near[1][b]) * g->cells[2] + near[2][e];
        const double image[3] = {xi[0] - shift[0][a], xi[1] - shift[1][b],
                                 xi[2] - shift[2][e]};
        for (size_t s = g->start[cell]; s < g->start[cell + 1]; s++) {
          const double *xj = &g->sorted[3 * s];
          const double dx[3] = {image[0] - xj[0], image[1] - xj[1], image[2] - xj[2]};
          double r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
          if (r2 >= H * H || r2 == 0) continue; /* r2 == 0: the particle itself */
          double r = sqrt(r2);
          kernel_eval(k, (float)(r / H), &w, &dw);
          *density += w;
          for (int d = 0; d < 3; d++) grad[d] += dw * dx[d] / r;
        }
      }
}

/* Moves particle i by dx (at most MAX_MOVE spacings), wrapped into the box. */
static void move(double *x, const double dx_in[3], double spacing,
                 const double size[3]) {
  double dx[3] = {dx_in[0], dx_in[1], dx_in[2]};
  double length = sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]);
  double cap = MAX_MOVE * spacing;
  for (int d = 0; d < 3; d++) {
    if (length > cap) dx[d] *= cap / length;
    x[d] += dx[d];
    if (x[d] < 0) x[d] += size[d];
    if (x[d] >= size[d]) x[d] -= size[d];
    if (x[d] < 0 || x[d] >= size[d]) x[d] = 0; /* rounding at the edge */
  }
}

int glass_fill(double *positions, size_t count, const double size[3],
               const struct kernel *k, double eta, struct rng *r,
               double *density_rms, struct sph_error *e) {
  if (count == 0) return sph_fail(e, "a glass of 0 particles");
  double spacing = cbrt(size[0] * size[1] * size[2] / (double)count);
  double H = k->gamma * eta * spacing;
  struct grid g;
  size_t total = 1;
  for (int d = 0; d < 3; d++) {
    if (2 * H > size[d])
      return sph_fail(e, "the %s kernel at eta %g reaches %.3g spacings, more "
                         "than half the %.3g spacings of a glass region along "
                         "axis %d", k->name, eta, H / spacing, size[d] / spacing, d);
    g.cells[d] = (int)(size[d] / H);
    g.width[d] = size[d] / g.cells[d];
    total *= (size_t)g.cells[d];
  }
  g.start = malloc((total + 1) * sizeof *g.start);
  g.order = malloc(count * sizeof *g.order);
  g.sorted = malloc(3 * count * sizeof *g.sorted);
  double *moves = malloc(3 * count * sizeof *moves);
  if (!g.start || !g.order || !g.sorted || !moves) {
    free(g.start);
    free(g.order);
    free(g.sorted);
    free(moves);
    return sph_fail(e, "out of memory for a glass of %zu particles", count);
  }
  for (size_t i = 0; i < 3 * count; i++)
    positions[i] = rng_uniform(r) * size[i % 3];
  /* dx = -c s^2 grad n / n with n = 1 / s^3 and grad n = sum (dw/du) / H^4 */
  double to_move = -pow(spacing, 5) / pow(H, 4), rms = 0;
  for (int step = 0; step <= STEPS; step++) {
    double c = step < STEPS / 2 ? STEP_FACTOR : 0.5 * STEP_FACTOR;
    double sum = 0, sum2 = 0;
    grid_fill(&g, positions, count);
    for (int cx = 0; cx < g.cells[0]; cx++)
      for (int cy = 0; cy < g.cells[1]; cy++)
        for (int cz = 0; cz < g.cells[2]; cz++) {
          const int cell[3] = {cx, cy, cz};
          int index = (cx * g.cells[1] + cy) * g.cells[2] + cz;
          for (size_t s = g.start[index]; s < g.start[index + 1]; s++) {
            double n_i, grad[3];
            density_and_gradient(&g, &g.sorted[3 * s], cell, size, k, H, &n_i, grad);
            sum += n_i;
            sum2 += n_i * n_i;
            for (int d = 0; d < 3; d++) moves[3 * g.order[s] + d] = c * to_move * grad[d];
          }
        }
    double mean = sum / count;
    rms = sqrt(fmax(sum2 / count - mean * mean, 0)) / mean;
    if (step == STEPS) break; /* the last pass only measures */
    for (size_t i = 0; i < count; i++)
      move(&positions[3 * i], &moves[3 * i], spacing, size);
  }
  free(g.start);
  free(g.order);
  free(g.sorted);
  free(moves);
  if (density_rms) *density_rms = rms;
  return 0;
}
