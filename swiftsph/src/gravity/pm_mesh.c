/* pm_mesh.c - the particle-mesh solve of a periodic box's long-range
 * gravity (the method of Hockney & Eastwood 1988, "Computer simulation
 * using particles", chapters 5-8, with the Gaussian force split of
 * Hernquist, Bouchet & Suto 1991 and Springel 2005 that truncation.h
 * defines).
 *
 * One step's data flow, on an N^3 mesh of spacing h = L / N:
 *  1. cloud-in-cell (CIC) assignment: each gpart's mass is shared among the
 *     8 mesh points around it with trilinear weights: the mass M per point;
 *  2. a real-to-complex FFT: M(k) = sum_points M e^(-i k.x);
 *  3. M(k) times the table green(k) = -4 pi G exp(-k^2 r_s^2) / (k^2 V W^2),
 *     V = L^3, W(k) = prod_axes sinc^2(k_a h / 2) the CIC window.  One W
 *     undoes the smoothing of the assignment, the other that of the
 *     interpolation in 5 (both exactly, on average over where a particle
 *     sits in its cell); 1/V makes FFTW's unnormalised backward transform
 *     the Fourier series of the potential;
 *  4. the complex-to-real FFT: the potential at the mesh points, in the same
 *     array (in-place transforms: one array of N^2 (N + 2) doubles);
 *  5. per active gpart (pm_mesh_interpolate): at each of the 8 points around
 *     it, the potential and its gradient by the 4-point difference
 *     [8 (phi(+1) - phi(-1)) - (phi(+2) - phi(-2))] / 12 h along each axis
 *     (error (k h)^4 / 30), then both CIC-interpolated with the weights of
 *     1.  Differencing on the mesh costs no transforms beyond the two of
 *     2 and 4 (k-space differentiation would need three more backward FFTs
 *     and three more meshes); the filter exp(-k^2 r_s^2) keeps the long
 *     range at k h <~ 1 where the difference is accurate.  Assignment and
 *     interpolation with the same window and an antisymmetric difference
 *     make the mesh's pair forces antisymmetric: no self-force, and the
 *     momentum is conserved to rounding (Hockney & Eastwood, section 5-5).
 *
 * The k = 0 mode: the mean density exerts no force in a periodic box, so
 * the mesh sees only rho - <rho>, and the potential is defined up to a
 * constant.  The table's k = 0 entry fixes it: it adds 4 pi G r_s^2
 * M_total / V, which cancels the mean of the tree's short-range potentials
 * (the integral of -G m erfc(r / 2 r_s) / r over space is
 * -4 pi G m r_s^2).  Tree + mesh then give the zero-mean potential of the
 * Ewald sum, the same whatever r_s (that is, whatever the mesh side).
 *
 * The plans are made once with FFTW_ESTIMATE: FFTW_MEASURE picks the
 * fastest algorithm by timing candidates, which takes seconds at 128^3 and
 * may pick a different algorithm, hence different rounding, from run to
 * run; ESTIMATE's plan depends only on the size and thread number, so a
 * run repeats bit for bit (the times of both are in
 * docs/swiftsph/gravity_mesh.md). */
#include "gravity/pm_mesh.h"

#include <fftw3.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "gravity/truncation.h"

#define PI 3.14159265358979323846

/* Relative difference tolerated between the box's sides: what reading
 * one size three times may leave, far below anything physical. */
#define CUBIC_TOLERANCE 1e-12

struct pm_mesh {
  int side;       /* N, mesh points per side */
  size_t row;     /* doubles per mesh row: 2 (N/2 + 1), the padding FFTW's
                     in-place real transforms need */
  double inv_cell; /* 1 / h */
  double *grid;   /* N x N x row: the masses, then their transform, then
                     the potential */
  double *green;  /* N x N x (N/2 + 1): the multiplier of each mode */
  fftw_plan forward, backward;
};

/* Where a particle sits: for each axis the offsets into grid of the mesh
 * points from 2 below its cell to 3 above (index 2 is its cell), periodic,
 * and the CIC weights of the cell and the one above. */
struct mesh_stencil {
  size_t offset[3][6];
  double weight[3][2];
};

static pthread_once_t fftw_once = PTHREAD_ONCE_INIT;
static int fftw_threads_ready;

/* FFTW's threads are set up once per process.  The planner is made
 * thread-safe too, so that meshes (or other FFTW users) may be planned
 * from several threads. */
static void fftw_threads_init(void) {
  fftw_threads_ready = fftw_init_threads() != 0;
  if (fftw_threads_ready) fftw_make_planner_thread_safe();
}

static size_t grid_doubles(int side) {
  return (size_t)side * side * (2 * (side / 2 + 1));
}

static size_t green_doubles(int side) {
  return (size_t)side * side * (side / 2 + 1);
}

static int check_side(int side, struct sph_error *e) {
  if (side % 2 != 0)
    return sph_fail(e, "Gravity:mesh_side_length is %d; it must be even", side);
  if (side < PM_MESH_MIN_SIDE || side > PM_MESH_MAX_SIDE)
    return sph_fail(e,
                    "Gravity:mesh_side_length is %d; it must be in [%d, %d]",
                    side, PM_MESH_MIN_SIDE, PM_MESH_MAX_SIDE);
  return 0;
}

static int check_box(const double box[3], struct sph_error *e) {
  for (int a = 0; a < 3; a++)
    if (!(box[a] > 0.0 && isfinite(box[a])))
      return sph_fail(e, "Header/BoxSize[%d] is %g; the PM mesh needs a "
                      "finite positive box", a, box[a]);
  for (int a = 1; a < 3; a++)
    if (fabs(box[a] - box[0]) > CUBIC_TOLERANCE * box[0])
      return sph_fail(e, "Header/BoxSize is (%.17g, %.17g, %.17g); the PM "
                      "mesh (Gravity:mesh_side_length) needs a cubic box",
                      box[0], box[1], box[2]);
  return 0;
}

static int check_parameters(int side, const double box[3], double r_s,
                            double G, int threads, struct sph_error *e) {
  if (check_side(side, e) != 0 || check_box(box, e) != 0) return -1;
  if (!(r_s > 0.0 && isfinite(r_s)))
    return sph_fail(e, "the PM mesh's split scale r_s (Gravity:a_smooth "
                    "box / Gravity:mesh_side_length) is %g; it must be "
                    "finite and positive", r_s);
  if (!(G >= 0.0 && isfinite(G)))
    return sph_fail(e, "Newton's constant (PhysicalConstants:G) is %g; the "
                    "PM mesh needs it finite and >= 0", G);
  if (threads < 1)
    return sph_fail(e, "the PM mesh's FFT threads are %d; at least 1",
                    threads);
  return 0;
}

/* sinc^2(pi n / N): the CIC window of mode n along one axis. */
static double cic_window(int n, int side) {
  if (n == 0) return 1.0;
  const double s = PI * n / side;
  const double sinc = sin(s) / s;
  return sinc * sinc;
}

/* The signed mode number of FFT index i: 0 .. N/2 - 1, then -N/2 .. -1. */
static int mode_number(int i, int side) {
  return i < side / 2 ? i : i - side;
}

static void fill_green(struct pm_mesh *m, double box, double r_s, double G) {
  const int n = m->side, nz = n / 2 + 1;
  const double dk = 2.0 * PI / box, volume = box * box * box;
  double *green = m->green;
  for (int ix = 0; ix < n; ix++) {
    const int mx = mode_number(ix, n);
    for (int iy = 0; iy < n; iy++) {
      const int my = mode_number(iy, n);
      for (int iz = 0; iz < nz; iz++) {
        const double k2 = dk * dk * ((double)mx * mx + (double)my * my +
                                     (double)iz * iz);
        const double w = cic_window(mx, n) * cic_window(my, n) *
                         cic_window(iz, n);
        *green++ = k2 == 0.0 ? 4.0 * PI * G * r_s * r_s / volume
                             : -4.0 * PI * G *
                                   truncation_mesh_filter(sqrt(k2), r_s) /
                                   (k2 * volume * w * w);
      }
    }
  }
}

static int make_plans(struct pm_mesh *m, int threads) {
  const int n = m->side;
  fftw_plan_with_nthreads(threads);
  m->forward = fftw_plan_dft_r2c_3d(n, n, n, m->grid,
                                    (fftw_complex *)m->grid, FFTW_ESTIMATE);
  m->backward = fftw_plan_dft_c2r_3d(n, n, n, (fftw_complex *)m->grid,
                                     m->grid, FFTW_ESTIMATE);
  return m->forward && m->backward ? 0 : -1;
}

int pm_mesh_create(struct pm_mesh **mesh, int side, const double box[3],
                   double r_s, double G, int threads, struct sph_error *e) {
  *mesh = NULL;
  if (check_parameters(side, box, r_s, G, threads, e) != 0) return -1;
  pthread_once(&fftw_once, fftw_threads_init);
  if (!fftw_threads_ready)
    return sph_fail(e, "the PM mesh: fftw_init_threads failed");
  struct pm_mesh *m = calloc(1, sizeof *m);
  if (!m) return sph_fail(e, "the PM mesh: no memory");
  m->side = side;
  m->row = 2 * (side / 2 + 1);
  m->inv_cell = side / box[0];
  m->grid = fftw_malloc(grid_doubles(side) * sizeof(double));
  m->green = fftw_malloc(green_doubles(side) * sizeof(double));
  if (!m->grid || !m->green) {
    const size_t bytes = pm_mesh_memory_bytes(m);
    pm_mesh_free(m);
    return sph_fail(e, "the PM mesh (Gravity:mesh_side_length %d): no "
                    "memory for its %zu bytes", side, bytes);
  }
  fill_green(m, box[0], r_s, G);
  if (make_plans(m, threads) != 0) {
    pm_mesh_free(m);
    return sph_fail(e, "the PM mesh (Gravity:mesh_side_length %d): FFTW "
                    "could not plan its transforms", side);
  }
  *mesh = m;
  return 0;
}

/* The mesh cell holding coordinate x along one axis, and the fraction of a
 * cell x lies beyond its lower point, x taken modulo the box.  A non-finite
 * x (or one so large that the modulo rounds out of the box) lands in cell 0
 * rather than outside the array. */
static int cell_of(double x, double inv_cell, int side, double *frac) {
  double u = x * inv_cell;
  u -= side * floor(u / side);
  if (!(u >= 0.0 && u < side)) u = 0.0;
  const int i = (int)u;
  *frac = u - i;
  return i;
}

static size_t wrap(int i, int side) {
  return (size_t)(i < 0 ? i + side : i >= side ? i - side : i);
}

/* Fills the stencil's weights and its offsets first .. last (of 0 .. 5):
 * the assignment needs only 2 and 3, the interpolation all six. */
static void locate(const struct pm_mesh *m, const double x[3], int first,
                   int last, struct mesh_stencil *s) {
  const size_t stride[3] = {(size_t)m->side * m->row, m->row, 1};
  for (int a = 0; a < 3; a++) {
    double frac;
    const int i = cell_of(x[a], m->inv_cell, m->side, &frac);
    s->weight[a][0] = 1.0 - frac;
    s->weight[a][1] = frac;
    for (int t = first; t <= last; t++)
      s->offset[a][t] = wrap(i - 2 + t, m->side) * stride[a];
  }
}

static void assign_mass(struct pm_mesh *m, const struct gpart *g) {
  struct mesh_stencil s;
  locate(m, g->x, 2, 3, &s);
  for (int dx = 0; dx < 2; dx++)
    for (int dy = 0; dy < 2; dy++)
      for (int dz = 0; dz < 2; dz++)
        m->grid[s.offset[0][2 + dx] + s.offset[1][2 + dy] +
                s.offset[2][2 + dz]] += g->mass * s.weight[0][dx] *
                                        s.weight[1][dy] * s.weight[2][dz];
}

static int position_is_finite(const struct gpart *g) {
  return isfinite(g->x[0]) && isfinite(g->x[1]) && isfinite(g->x[2]);
}

static void apply_green(struct pm_mesh *m) {
  fftw_complex *modes = (fftw_complex *)m->grid;
  const size_t count = green_doubles(m->side);
  for (size_t i = 0; i < count; i++) {
    modes[i][0] *= m->green[i];
    modes[i][1] *= m->green[i];
  }
}

int pm_mesh_compute(struct pm_mesh *mesh, const struct gpart *g, size_t count,
                    struct sph_error *e) {
  memset(mesh->grid, 0, grid_doubles(mesh->side) * sizeof(double));
  for (size_t p = 0; p < count; p++) {
    if (!position_is_finite(&g[p]))
      return sph_fail(e, "the PM mesh: gpart %zu (id %lld) is at (%g, %g, "
                      "%g); positions must be finite", p, g[p].id,
                      g[p].x[0], g[p].x[1], g[p].x[2]);
    assign_mass(mesh, &g[p]);
  }
  fftw_execute(mesh->forward);
  apply_green(mesh);
  fftw_execute(mesh->backward);
  return 0;
}

/* 12 h times the derivative, along the axis whose offsets are `along`, at
 * stencil index t of that axis; `base` is the offset of the other two
 * axes' indices. */
static double four_point_difference(const double *grid, size_t base,
                                    const size_t along[6], int t) {
  return 8.0 * (grid[base + along[t + 1]] - grid[base + along[t - 1]]) -
         (grid[base + along[t + 2]] - grid[base + along[t - 2]]);
}

static void interpolate_one(const struct pm_mesh *m, struct gpart *g) {
  struct mesh_stencil s;
  locate(m, g->x, 0, 5, &s);
  const double *grid = m->grid;
  const size_t(*o)[6] = s.offset;
  double potential = 0.0, gradient[3] = {0.0, 0.0, 0.0};
  for (int dx = 0; dx < 2; dx++)
    for (int dy = 0; dy < 2; dy++)
      for (int dz = 0; dz < 2; dz++) {
        const int a = 2 + dx, b = 2 + dy, c = 2 + dz;
        const double w = s.weight[0][dx] * s.weight[1][dy] * s.weight[2][dz];
        potential += w * grid[o[0][a] + o[1][b] + o[2][c]];
        gradient[0] += w * four_point_difference(grid, o[1][b] + o[2][c],
                                                 o[0], a);
        gradient[1] += w * four_point_difference(grid, o[0][a] + o[2][c],
                                                 o[1], b);
        gradient[2] += w * four_point_difference(grid, o[0][a] + o[1][b],
                                                 o[2], c);
      }
  const double to_acceleration = -m->inv_cell / 12.0;
  for (int a = 0; a < 3; a++)
    g->a_grav[a] += (float)(to_acceleration * gradient[a]);
  g->potential += (float)potential;
}

void pm_mesh_interpolate(const struct pm_mesh *mesh, struct gpart *g,
                         int count, integertime_t now) {
  for (int p = 0; p < count; p++)
    if (gpart_is_active(&g[p], now)) interpolate_one(mesh, &g[p]);
}

size_t pm_mesh_memory_bytes(const struct pm_mesh *mesh) {
  return sizeof *mesh +
         (grid_doubles(mesh->side) + green_doubles(mesh->side)) *
             sizeof(double);
}

void pm_mesh_free(struct pm_mesh *mesh) {
  if (!mesh) return;
  if (mesh->forward) fftw_destroy_plan(mesh->forward);
  if (mesh->backward) fftw_destroy_plan(mesh->backward);
  fftw_free(mesh->grid);
  fftw_free(mesh->green);
  free(mesh);
}
