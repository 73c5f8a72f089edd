/* ewald.c - the table of the periodic correction (ewald.h) and its lookup.
 *
 * Tabulation: each node x of the unit box's octant grid gets c_phi and c_a
 * from the Ewald sum of ewald.h, split at alpha = 4 (alpha L for L = 1).
 * With that split the real-space sum needs only the 27 images with
 * |n_d| <= 1 (any other image is >= 1.5 away: erfc(6) = 2e-17) and the
 * Fourier sum the modes with |h|^2 <= 64 (the first one left out weighs
 * exp(-pi^2 65 / 16) / (65 pi) = 2e-20), so the sums are exact to double
 * rounding.  The n = 0 image enters as -erf(alpha r) / r, i.e. with the
 * nearest image's 1/r already taken out, which stays finite at r = 0.  The
 * Fourier modes are summed over half of h-space (h and -h give the same
 * cosine, opposite sines) with exp(i k.x) built from per-axis phases, so no
 * mode costs a transcendental call.  The correction is symmetric under any
 * permutation of the axes (the cube's symmetry), so only nodes i <= j <= k
 * are summed and copied to their permutations - a sixth of the work; the
 * slabs of i are dealt out to the threads in turn.
 *
 * What is stored is the correction less its analytic part (see
 * add_analytic_part): near the faces and corner of the octant the
 * correction is dominated by the images at x + n, n in {0, -1}^3, which
 * come as close as 1/2 and make it curve strongly; without them (and
 * without the quadratic of the mean density, the bulk of c_phi's
 * curvature) the rest is smooth on the scale of the box, and trilinear
 * interpolation of it errs 15 (force) and 35 (potential) times less at the
 * price of seven inverse square roots per lookup.
 *
 * Lookup: a separation is folded into the octant (signs kept), scaled to
 * grid units, the four values of the eight surrounding nodes are weighted
 * trilinearly and the analytic part added; the force components get their
 * signs back and the 1 / L^2 and 1 / L scalings. */
#include "gravity/ewald.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>

#define PI 3.14159265358979323846

/* The split and the ranges of the two sums (see the top of the file). */
static const double ewald_alpha = 4.0;
enum { EWALD_IMAGES = 1, EWALD_MODES = 8, EWALD_MODES2 = 64 };

/* Each node stores c_phi then c_a's three components. */
enum { NODE_VALUES = 4 };

struct ewald_table {
  int intervals;  /* N: nodes 0..N per axis, spacing 1 / (2N) */
  double *nodes;  /* (N + 1)^3 * NODE_VALUES, index ((i (N+1) + j) (N+1) + k) */
};

/* Two times the Fourier weight exp(-k^2 / (4 alpha^2)) 4 pi / k^2 of a mode
 * with |h|^2 = h2 (k = 2 pi h), indexed by h2: the 2 counts mode -h. */
struct fourier_weights {
  double w[EWALD_MODES2 + 1];
};

static void fourier_weights_init(struct fourier_weights *fw) {
  fw->w[0] = 0.0;
  for (int h2 = 1; h2 <= EWALD_MODES2; h2++)
    fw->w[h2] = 2.0 * exp(-PI * PI * h2 / (ewald_alpha * ewald_alpha)) / (PI * h2);
}

/* Adds one image at y = x + n (n != 0): erfc(alpha r) / r and its
 * gradient. */
static void add_far_image(const double y[3], double a[3], double *phi) {
  const double r2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2], r = sqrt(r2);
  const double e = erfc(ewald_alpha * r);
  const double g = 2.0 / sqrt(PI) * ewald_alpha * r * exp(-ewald_alpha * ewald_alpha * r2);
  const double f = (e + g) / (r2 * r);
  *phi += e / r;
  for (int d = 0; d < 3; d++) a[d] -= f * y[d];
}

/* Adds the n = 0 image minus the nearest image's 1/r: -erf(alpha r) / r and
 * its gradient, with their limits -2 alpha / sqrt(pi) and 0 at r = 0. */
static void add_central_image(const double x[3], double a[3], double *phi) {
  const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  if (r2 == 0.0) {
    *phi -= 2.0 * ewald_alpha / sqrt(PI);
    return;
  }
  const double r = sqrt(r2);
  const double e = erf(ewald_alpha * r);
  const double g = 2.0 / sqrt(PI) * ewald_alpha * r * exp(-ewald_alpha * ewald_alpha * r2);
  const double f = (e - g) / (r2 * r);
  *phi -= e / r;
  for (int d = 0; d < 3; d++) a[d] += f * x[d];
}

static void add_real_space(const double x[3], double a[3], double *phi) {
  for (int nx = -EWALD_IMAGES; nx <= EWALD_IMAGES; nx++)
    for (int ny = -EWALD_IMAGES; ny <= EWALD_IMAGES; ny++)
      for (int nz = -EWALD_IMAGES; nz <= EWALD_IMAGES; nz++) {
        if (nx == 0 && ny == 0 && nz == 0) {
          add_central_image(x, a, phi);
          continue;
        }
        const double y[3] = {x[0] + nx, x[1] + ny, x[2] + nz};
        add_far_image(y, a, phi);
      }
}

/* The half of h-space that, with its mirror -h, covers every h != 0. */
static int in_half_space(int hx, int hy, int hz) {
  return hx > 0 || (hx == 0 && (hy > 0 || (hy == 0 && hz > 0)));
}

/* phase[d][h + EWALD_MODES] = exp(2 pi i h x_d) as (cos, sin). */
static void axis_phases(const double x[3],
                        double phase[3][2 * EWALD_MODES + 1][2]) {
  for (int d = 0; d < 3; d++)
    for (int h = -EWALD_MODES; h <= EWALD_MODES; h++) {
      phase[d][h + EWALD_MODES][0] = cos(2.0 * PI * h * x[d]);
      phase[d][h + EWALD_MODES][1] = sin(2.0 * PI * h * x[d]);
    }
}

static void add_fourier_space(const double x[3], const struct fourier_weights *fw,
                              double a[3], double *phi) {
  double phase[3][2 * EWALD_MODES + 1][2];
  axis_phases(x, phase);
  for (int hx = 0; hx <= EWALD_MODES; hx++)
    for (int hy = -EWALD_MODES; hy <= EWALD_MODES; hy++) {
      const double *px = phase[0][hx + EWALD_MODES], *py = phase[1][hy + EWALD_MODES];
      const double cxy = px[0] * py[0] - px[1] * py[1];
      const double sxy = px[0] * py[1] + px[1] * py[0];
      for (int hz = -EWALD_MODES; hz <= EWALD_MODES; hz++) {
        const int h2 = hx * hx + hy * hy + hz * hz;
        if (h2 > EWALD_MODES2 || !in_half_space(hx, hy, hz)) continue;
        const double *pz = phase[2][hz + EWALD_MODES];
        const double c = cxy * pz[0] - sxy * pz[1];
        const double s = cxy * pz[1] + sxy * pz[0];
        const double w = fw->w[h2];
        *phi += w * c;
        a[0] -= w * 2.0 * PI * hx * s;
        a[1] -= w * 2.0 * PI * hy * s;
        a[2] -= w * 2.0 * PI * hz * s;
      }
    }
}

/* Adds the part of the correction at u (in the octant) that is known in
 * closed form and the hardest to interpolate: the Newtonian 1/|y| and its
 * gradient of the seven images y = u + n, n in {0, -1}^3 other than 0 (as
 * near as the nearest image, down to 1/2 away at the faces), and the
 * removed mean density's (2 pi / 3) |u|^2 (the curvature of c_phi, which
 * trilinear interpolation cannot follow).  The table holds the correction
 * minus this part, which is far smoother (its nearest singularities are
 * >= 1 away), and the lookup adds it back. */
static void add_analytic_part(const double u[3], double a[3], double *phi) {
  const double four_pi_3 = 4.0 * PI / 3.0;
  double phi_sum = 0.5 * four_pi_3 * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  double a_sum[3] = {four_pi_3 * u[0], four_pi_3 * u[1], four_pi_3 * u[2]};
  /* Per axis the image's offset u_d - o for o = 0, 1, and its square. */
  double y[3][2], y2[3][2];
  for (int d = 0; d < 3; d++)
    for (int o = 0; o < 2; o++) {
      y[d][o] = u[d] - o;
      y2[d][o] = y[d][o] * y[d][o];
    }
  for (int n = 1; n < 8; n++) {
    const int ox = n >> 2, oy = (n >> 1) & 1, oz = n & 1;
    const double r_inv = 1.0 / sqrt(y2[0][ox] + y2[1][oy] + y2[2][oz]);
    const double r_inv3 = r_inv * r_inv * r_inv;
    phi_sum += r_inv;
    a_sum[0] -= r_inv3 * y[0][ox];
    a_sum[1] -= r_inv3 * y[1][oy];
    a_sum[2] -= r_inv3 * y[2][oz];
  }
  *phi += phi_sum;
  for (int d = 0; d < 3; d++) a[d] += a_sum[d];
}

/* c_phi and c_a of the unit box at x (|x_d| <= 1/2) by the Ewald sum. */
static void ewald_sum(const double x[3], const struct fourier_weights *fw,
                      double a[3], double *phi) {
  a[0] = a[1] = a[2] = 0.0;
  *phi = -PI / (ewald_alpha * ewald_alpha); /* the mean density removed */
  add_real_space(x, a, phi);
  add_fourier_space(x, fw, a, phi);
}

static size_t node_index(const struct ewald_table *t, int i, int j, int k) {
  const size_t side = (size_t)t->intervals + 1;
  return ((size_t)i * side + (size_t)j) * side + (size_t)k;
}

/* The six orderings of the axes. */
static const int axis_permutations[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                            {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};

/* Sums node (i, j, k), i <= j <= k, and stores it at all its permutations
 * (the same node more than once where indices are equal, harmlessly). */
static void tabulate_node(struct ewald_table *t, const struct fourier_weights *fw,
                          const int node[3]) {
  const double spacing = 0.5 / t->intervals;
  const double x[3] = {node[0] * spacing, node[1] * spacing, node[2] * spacing};
  double a[3], phi, known_a[3] = {0.0, 0.0, 0.0}, known_phi = 0.0;
  ewald_sum(x, fw, a, &phi);
  add_analytic_part(x, known_a, &known_phi);
  phi -= known_phi;
  for (int d = 0; d < 3; d++) a[d] -= known_a[d];
  for (int p = 0; p < 6; p++) {
    int moved[3];
    double moved_a[3];
    for (int d = 0; d < 3; d++) {
      moved[axis_permutations[p][d]] = node[d];
      moved_a[axis_permutations[p][d]] = a[d];
    }
    double *v = t->nodes + NODE_VALUES * node_index(t, moved[0], moved[1], moved[2]);
    v[0] = phi;
    for (int d = 0; d < 3; d++) v[1 + d] = moved_a[d];
  }
}

struct tabulation_job {
  struct ewald_table *table;
  const struct fourier_weights *weights;
  int first_slab, slab_stride;
};

/* A thread's share: slabs i = first, first + stride, ...; each slab's
 * nodes with i <= j <= k.  Different sorted nodes have disjoint sets of
 * permutations, so the threads never write the same node. */
static void *tabulate_slabs(void *arg) {
  const struct tabulation_job *job = arg;
  const int n = job->table->intervals;
  for (int i = job->first_slab; i <= n; i += job->slab_stride)
    for (int j = i; j <= n; j++)
      for (int k = j; k <= n; k++) {
        const int node[3] = {i, j, k};
        tabulate_node(job->table, job->weights, node);
      }
  return NULL;
}

/* Runs tabulate_slabs on `threads` threads (the calling one included). */
static int tabulate(struct ewald_table *t, int threads, struct sph_error *e) {
  struct fourier_weights fw;
  fourier_weights_init(&fw);
  struct tabulation_job *jobs = malloc((size_t)threads * sizeof *jobs);
  pthread_t *ids = malloc((size_t)threads * sizeof *ids);
  if (!jobs || !ids) {
    free(jobs);
    free(ids);
    return sph_fail(e, "ewald table: out of memory for %d threads", threads);
  }
  int started = 1, rc = 0;
  for (int i = 0; i < threads; i++)
    jobs[i] = (struct tabulation_job){t, &fw, i, threads};
  for (; started < threads; started++)
    if (pthread_create(&ids[started], NULL, tabulate_slabs, &jobs[started]) != 0) {
      rc = sph_fail(e, "ewald table: cannot start thread %d of %d", started + 1, threads);
      break;
    }
  if (rc == 0) tabulate_slabs(&jobs[0]);
  for (int i = 1; i < started; i++) pthread_join(ids[i], NULL);
  free(jobs);
  free(ids);
  return rc;
}

int ewald_table_create(int intervals, int threads, struct ewald_table **out,
                       struct sph_error *e) {
  *out = NULL;
  if (intervals < 2 || intervals > 512)
    return sph_fail(e, "ewald table: %d intervals per axis (must be in [2, 512])",
                    intervals);
  if (threads < 1)
    return sph_fail(e, "ewald table: %d threads (must be >= 1)", threads);
  struct ewald_table *t = malloc(sizeof *t);
  if (!t) return sph_fail(e, "ewald table: out of memory");
  const size_t side = (size_t)intervals + 1;
  t->intervals = intervals;
  t->nodes = malloc(side * side * side * NODE_VALUES * sizeof *t->nodes);
  if (!t->nodes) {
    free(t);
    return sph_fail(e, "ewald table: out of memory for %zu^3 nodes", side);
  }
  if (tabulate(t, threads, e) != 0) {
    ewald_table_free(t);
    return -1;
  }
  *out = t;
  return 0;
}

void ewald_table_free(struct ewald_table *table) {
  if (!table) return;
  free(table->nodes);
  free(table);
}

size_t ewald_table_bytes(const struct ewald_table *table) {
  const size_t side = (size_t)table->intervals + 1;
  return sizeof *table + side * side * side * NODE_VALUES * sizeof *table->nodes;
}

/* Folds one component into the octant: *u = |dx| / L (at most 1/2), the
 * grid cell (0..N-1) and the fraction in it (0..1), and the sign of dx -
 * 0 for dx = 0, where the odd force component vanishes (the table's
 * remainder and the analytic part are not separately zero there). */
static void locate(double dx, double L_inv, int intervals, double *u, int *cell,
                   double *frac, double *sign) {
  *sign = (dx > 0.0) - (dx < 0.0);
  const double folded = fabs(dx) * L_inv;
  *u = folded < 0.5 ? folded : 0.5;
  const double grid_u = *u * 2.0 * intervals;
  int c = (int)grid_u;
  if (c > intervals - 1) c = intervals - 1;
  *cell = c;
  *frac = grid_u - c;
}

/* Trilinear interpolation of the stored values between the eight nodes
 * around cell, along z, then y, then x; each step weights its two ends
 * (1 - f, f), which reproduces a node exactly at f = 0 or 1. */
static void interpolate(const struct ewald_table *t, const int cell[3],
                        const double frac[3], double out[NODE_VALUES]) {
  const size_t side = (size_t)t->intervals + 1;
  const size_t step_x = NODE_VALUES * side * side, step_y = NODE_VALUES * side;
  const double *base = t->nodes + NODE_VALUES * node_index(t, cell[0], cell[1], cell[2]);
  double along_z[4][NODE_VALUES];
  for (int c = 0; c < 4; c++) {
    const double *v0 = base + (size_t)(c >> 1) * step_x + (size_t)(c & 1) * step_y;
    const double *v1 = v0 + NODE_VALUES;
    for (int q = 0; q < NODE_VALUES; q++)
      along_z[c][q] = (1.0 - frac[2]) * v0[q] + frac[2] * v1[q];
  }
  for (int q = 0; q < NODE_VALUES; q++) {
    const double y0 = (1.0 - frac[1]) * along_z[0][q] + frac[1] * along_z[1][q];
    const double y1 = (1.0 - frac[1]) * along_z[2][q] + frac[1] * along_z[3][q];
    out[q] = (1.0 - frac[0]) * y0 + frac[0] * y1;
  }
}

void ewald_correction(const struct ewald_table *table, const double dx[3],
                      double L, double a_corr[3], double *phi_corr) {
  const double L_inv = 1.0 / L;
  int cell[3];
  double u[3], frac[3], sign[3], value[NODE_VALUES];
  for (int d = 0; d < 3; d++)
    locate(dx[d], L_inv, table->intervals, &u[d], &cell[d], &frac[d], &sign[d]);
  interpolate(table, cell, frac, value);
  double a[3] = {value[1], value[2], value[3]}, phi = value[0];
  add_analytic_part(u, a, &phi);
  *phi_corr = phi * L_inv;
  for (int d = 0; d < 3; d++) a_corr[d] = sign[d] * a[d] * L_inv * L_inv;
}
