/* pm_mesh.c - the particle-mesh solve of a periodic box's long-range
 * gravity (the method of Hockney & Eastwood 1988, "Computer simulation
 * using particles", chapters 5-8, with the Gaussian force split of
 * Hernquist, Bouchet & Suto 1991 and Springel 2005 that truncation.h
 * defines).
 *
 * One step's data flow, on an N^3 mesh of spacing h = L / N:
 *  1. PCS assignment: each gpart's mass is shared among the 4^3 mesh points
 *     around it with the weights of the cubic B-spline W4 (the fourth
 *     member of the hierarchy NGP, CIC, TSC, PCS: W_p is p - 1 convolutions
 *     of the cell's top hat, Hockney & Eastwood chapter 5; "PCS" after
 *     Sefusatti et al. 2016, MNRAS 460, 3624).  Its window is
 *     prod_axes sinc^4(k_a h / 2): aliases fall as the fourth power of
 *     (k h) / (2 pi - k h), against CIC's square;
 *  2. a real-to-complex FFT: M(k) = sum_points M e^(-i k.x);
 *  3. M(k) times green(k) = -4 pi G exp(-k^2 r_s^2) / (k^2 V W^2), W(k) the
 *     PCS window: one W undoes the smoothing of the assignment, the other
 *     that of the interpolation in 5 (exactly, on average over where a
 *     particle sits in its cell); 1/V makes FFTW's unnormalised backward
 *     transform the Fourier series.  The filter and the windows are
 *     products over axes, so green(k) is computed from two tables of N
 *     values rather than stored (it would be a third of the mesh's
 *     memory);
 *  4. four complex-to-real FFTs: the potential phi(k) and the acceleration
 *     -i k_a phi(k), a = x, y, z (differentiation in Fourier space: exact
 *     at every k, where the 4-point finite difference used before lost
 *     (k h)^4 / 30 of the force, 1.4 % at k r_s = 1), stored as floats,
 *     the four values of a mesh point side by side (one cache line read
 *     per point in 5);
 *  5. per active gpart (pm_mesh_interpolate): the four fields PCS-
 *     interpolated from the same 4^3 points with the weights of 1, plus
 *     G m / (sqrt(pi) r_s) on the potential (below).
 * Modes on a Nyquist plane (some |k_a| = pi / h) are dropped: i k_a has no
 * real representation there, and exp(-k^2 r_s^2) leaves them 2e-7 of the
 * field at a_smooth = 1.25.  With that, the same window for assignment and
 * interpolation and an odd, imaginary i k make the mesh's pair forces
 * antisymmetric: no self-force and momentum conserved, up to the floats'
 * rounding (Hockney & Eastwood, section 5-5).
 *
 * Why this scheme: docs/swiftsph/gravity_mesh.md has the measured tables.
 * Against the CIC + finite difference that came before, on the clustered
 * box at the defaults (mesh 64, a_smooth 1.25) the median force error fell
 * from 2.1e-3 to 5e-5 and the 99th percentile from 9.9e-3 to 8.4e-4 (the
 * tree's), for twice the mesh's cost (16 ms of CPU per step, 5 % of the
 * step's, against 8 ms and 3 %); TSC gave 3.2e-4 at the same cost,
 * interlacing (Chen et al. 1974: a second mesh shifted by h/2, its odd
 * aliases cancelling) 4e-5 with TSC and 3e-6 with PCS at twice PCS's
 * cost, which moved no percentile above the median: those are the
 * tree's.
 *
 * The potential's constants.  The mean density exerts no force in a
 * periodic box, so the mesh sees only rho - <rho>; the k = 0 entry of
 * green adds 4 pi G r_s^2 M_total / V, which cancels the mean of the tree's
 * short-range potentials (the integral of -G m erfc(r / 2 r_s) / r over
 * space is -4 pi G m r_s^2): tree + mesh give the zero-mean potential of
 * the Ewald sum, whatever r_s.  And a particle's own mass is on the mesh:
 * at its place the mesh holds, besides its images, its own long-range
 * potential -G m erf(r / 2 r_s) / r at r -> 0, -G m / (sqrt(pi) r_s),
 * which is no interaction (the tree, too, skips i = j); adding it back
 * leaves the interaction with its own images that the Ewald sum counts.
 * (Without it the potentials of the clustered box were 8.8e-4 = G m /
 * (sqrt(pi) r_s) too low, a median error of 1.2e-3 of their rms.)
 *
 * The plans are made once with FFTW_ESTIMATE: FFTW_MEASURE picks the
 * fastest algorithm by timing candidates, which takes seconds at 128^3 and
 * may pick a different algorithm, hence different rounding, from run to
 * run; ESTIMATE's plan depends only on the size and thread number, so a
 * run repeats bit for bit. */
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

/* Mesh points per axis that a gpart's mass and fields touch: PCS. */
#define ORDER 4

/* Values per mesh point in the interpolated field: phi, a_x, a_y, a_z. */
#define FIELDS 4

struct pm_mesh {
  int side;        /* N, mesh points per side */
  size_t row;      /* doubles per row of the FFT arrays: 2 (N/2 + 1), the
                      padding FFTW's in-place real transforms need */
  double inv_cell; /* 1 / h */
  double green0;   /* green at k = 0: 4 pi G r_s^2 / V */
  double green_c;  /* -4 pi G / V */
  double self_potential; /* G / (sqrt(pi) r_s): see the file's comment */
  double *grid;    /* N x N x row: the masses, their transform, then each
                      field before it is stored */
  double *modes;   /* N x N x (N/2 + 1) complex: M(k) green(k) */
  float *field;    /* N^3 x FIELDS: phi, a_x, a_y, a_z at each point */
  double *filter;  /* N: exp(-k^2 r_s^2) / sinc^8(k h / 2) of each index's
                      k along one axis; 0 on the Nyquist index */
  double *k;       /* N: each index's k along one axis; 0 on Nyquist */
  fftw_plan forward, backward;
};

/* Where a particle sits: for each axis the offsets of its 4 mesh points
 * (in elements of the array at hand, periodic) and their weights; and
 * whether the z points are consecutive (not wrapped), the common case,
 * which the loops over z take without the offsets. */
struct mesh_stencil {
  size_t offset[3][ORDER];
  double weight[3][ORDER];
  int z_consecutive;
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

static size_t field_floats(int side) {
  return (size_t)side * side * side * FIELDS;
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

/* The signed mode number of FFT index i: 0 .. N/2 - 1, then -N/2 .. -1. */
static int mode_number(int i, int side) {
  return i < side / 2 ? i : i - side;
}

/* The per-axis factors of green(k); the Nyquist index gets 0. */
static void fill_tables(struct pm_mesh *m, double box, double r_s, double G) {
  const int n = m->side;
  const double dk = 2.0 * PI / box, volume = box * box * box;
  m->green0 = 4.0 * PI * G * r_s * r_s / volume;
  m->green_c = -4.0 * PI * G / volume;
  for (int i = 0; i < n; i++) {
    const int mi = mode_number(i, n);
    const double k = dk * mi, s = PI * mi / n;
    const double sinc = mi == 0 ? 1.0 : sin(s) / s;
    const double w2 = pow(sinc, 2 * ORDER); /* assignment x interpolation */
    const int nyquist = i == n / 2;
    m->k[i] = nyquist ? 0.0 : k;
    m->filter[i] = nyquist ? 0.0 : truncation_mesh_filter(fabs(k), r_s) / w2;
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
  m->self_potential = G / (sqrt(PI) * r_s);
  m->grid = fftw_malloc(grid_doubles(side) * sizeof(double));
  m->modes = fftw_malloc(grid_doubles(side) * sizeof(double));
  m->field = malloc(field_floats(side) * sizeof(float));
  m->filter = malloc((size_t)side * sizeof(double));
  m->k = malloc((size_t)side * sizeof(double));
  if (!m->grid || !m->modes || !m->field || !m->filter || !m->k) {
    const size_t bytes = pm_mesh_memory_bytes(m);
    pm_mesh_free(m);
    return sph_fail(e, "the PM mesh (Gravity:mesh_side_length %d): no "
                    "memory for its %zu bytes", side, bytes);
  }
  fill_tables(m, box[0], r_s, G);
  if (make_plans(m, threads) != 0) {
    pm_mesh_free(m);
    return sph_fail(e, "the PM mesh (Gravity:mesh_side_length %d): FFTW "
                    "could not plan its transforms", side);
  }
  *mesh = m;
  return 0;
}

static size_t wrap(int i, int side) {
  return (size_t)(i < 0 ? i + side : i >= side ? i - side : i);
}

/* The PCS weights along one axis of coordinate x, taken modulo the box,
 * and the offsets (index times stride) of its points i - 1 .. i + 2, i the
 * cell holding x.  With f the fraction of a cell x lies beyond point i,
 * the points are 1 + f, f, 1 - f, 2 - f away, where the cubic B-spline is
 * (2 - |s|)^3 / 6 for 1 <= |s| < 2 and (4 - 6 s^2 + 3 |s|^3) / 6 below.
 * A non-finite x (or one so large that the modulo rounds out of the box)
 * lands in cell 0 rather than outside the array.  Returns whether the
 * points are consecutive (none wrapped around the box). */
static int pcs_axis(double x, double inv_cell, int side, size_t stride,
                    size_t offset[ORDER], double weight[ORDER]) {
  double u = x * inv_cell;
  if (!(u >= 0.0 && u < side)) { /* the modulo only where needed */
    u -= side * floor(u / side);
    if (!(u >= 0.0 && u < side)) u = 0.0;
  }
  const int i = (int)u;
  const double f = u - i, g = 1.0 - f, f2 = f * f;
  weight[0] = g * g * g * (1.0 / 6.0);
  weight[1] = 2.0 / 3.0 - f2 + 0.5 * f2 * f;
  weight[3] = f2 * f * (1.0 / 6.0);
  /* (4 - 6 g^2 + 3 g^3) / 6, as what makes the weights sum to 1: a
   * uniform lattice then gives a uniform mesh to rounding. */
  weight[2] = 1.0 - weight[0] - weight[1] - weight[3];
  const int consecutive = i >= 1 && i + ORDER - 1 <= side;
  for (int t = 0; t < ORDER; t++)
    offset[t] = (consecutive ? (size_t)(i - 1 + t) : wrap(i - 1 + t, side)) *
                stride;
  return consecutive;
}

static void locate(const struct pm_mesh *m, const double x[3],
                   const size_t stride[3], struct mesh_stencil *s) {
  for (int a = 0; a < 2; a++)
    pcs_axis(x[a], m->inv_cell, m->side, stride[a], s->offset[a],
             s->weight[a]);
  s->z_consecutive = pcs_axis(x[2], m->inv_cell, m->side, stride[2],
                              s->offset[2], s->weight[2]);
}

static void assign_mass(struct pm_mesh *m, const struct gpart *g) {
  const size_t stride[3] = {(size_t)m->side * m->row, m->row, 1};
  struct mesh_stencil s;
  locate(m, g->x, stride, &s);
  const double *wz = s.weight[2];
  for (int dx = 0; dx < ORDER; dx++)
    for (int dy = 0; dy < ORDER; dy++) {
      double *line = m->grid + s.offset[0][dx] + s.offset[1][dy];
      const double mxy = g->mass * s.weight[0][dx] * s.weight[1][dy];
      if (s.z_consecutive) {
        double *z = line + s.offset[2][0];
        for (int dz = 0; dz < ORDER; dz++) z[dz] += mxy * wz[dz];
      } else {
        for (int dz = 0; dz < ORDER; dz++)
          line[s.offset[2][dz]] += mxy * wz[dz];
      }
    }
}

static int position_is_finite(const struct gpart *g) {
  return isfinite(g->x[0]) && isfinite(g->x[1]) && isfinite(g->x[2]);
}

/* modes = M(k) green(k), M(k) the transform in grid. */
static void apply_green(struct pm_mesh *m) {
  const int n = m->side, nz = n / 2 + 1;
  const fftw_complex *mass = (const fftw_complex *)m->grid;
  fftw_complex *modes = (fftw_complex *)m->modes;
  size_t i = 0;
  for (int ix = 0; ix < n; ix++)
    for (int iy = 0; iy < n; iy++) {
      const double fxy = m->green_c * m->filter[ix] * m->filter[iy];
      const double kxy = m->k[ix] * m->k[ix] + m->k[iy] * m->k[iy];
      for (int iz = 0; iz < nz; iz++, i++) {
        const double k2 = kxy + m->k[iz] * m->k[iz];
        double green = k2 > 0.0 ? fxy * m->filter[iz] / k2 : 0.0;
        if (ix == 0 && iy == 0 && iz == 0) green = m->green0;
        modes[i][0] = green * mass[i][0];
        modes[i][1] = green * mass[i][1];
      }
    }
}

/* grid = field `component`'s transform: phi(k) for 0, -i k_a phi(k) for
 * a = component - 1. */
static void field_modes(struct pm_mesh *m, int component) {
  const int n = m->side, nz = n / 2 + 1;
  const fftw_complex *modes = (const fftw_complex *)m->modes;
  fftw_complex *out = (fftw_complex *)m->grid;
  const size_t count = (size_t)n * n * nz;
  if (component == 0) {
    memcpy(out, modes, count * sizeof *out);
    return;
  }
  size_t i = 0;
  for (int ix = 0; ix < n; ix++)
    for (int iy = 0; iy < n; iy++)
      for (int iz = 0; iz < nz; iz++, i++) {
        const double k = component == 1   ? m->k[ix]
                         : component == 2 ? m->k[iy]
                                          : m->k[iz];
        /* -i k (re + i im) = k im - i k re */
        out[i][0] = k * modes[i][1];
        out[i][1] = -k * modes[i][0];
      }
}

/* The backward transform in grid, as floats into the field's component. */
static void store_field(struct pm_mesh *m, int component) {
  const int n = m->side;
  float *to = m->field + component;
  for (int ix = 0; ix < n; ix++)
    for (int iy = 0; iy < n; iy++) {
      const double *from = m->grid + ((size_t)ix * n + iy) * m->row;
      for (int iz = 0; iz < n; iz++, to += FIELDS) *to = (float)from[iz];
    }
}

double *pm_mesh_density(struct pm_mesh *mesh, size_t *n) {
  *n = grid_doubles(mesh->side);
  return mesh->grid;
}

int pm_mesh_assign(struct pm_mesh *mesh, const struct gpart *g, size_t count,
                   struct sph_error *e) {
  memset(mesh->grid, 0, grid_doubles(mesh->side) * sizeof(double));
  for (size_t p = 0; p < count; p++) {
    if (!position_is_finite(&g[p]))
      return sph_fail(e, "the PM mesh: gpart %zu (id %lld) is at (%g, %g, "
                      "%g); positions must be finite", p, g[p].id,
                      g[p].x[0], g[p].x[1], g[p].x[2]);
    assign_mass(mesh, &g[p]);
  }
  return 0;
}

int pm_mesh_compute(struct pm_mesh *mesh, const struct gpart *g, size_t count,
                    struct sph_error *e) {
  if (pm_mesh_assign(mesh, g, count, e)) return -1;
  pm_mesh_solve(mesh);
  return 0;
}

void pm_mesh_solve(struct pm_mesh *mesh) {
  fftw_execute(mesh->forward);
  apply_green(mesh);
  for (int c = 0; c < FIELDS; c++) {
    field_modes(mesh, c);
    fftw_execute(mesh->backward);
    store_field(mesh, c);
  }
}

static void interpolate_one(const struct pm_mesh *m, struct gpart *g) {
  const size_t n = (size_t)m->side;
  const size_t stride[3] = {n * n * FIELDS, n * FIELDS, FIELDS};
  struct mesh_stencil s;
  locate(m, g->x, stride, &s);
  const double *wz = s.weight[2];
  double sum[FIELDS] = {0.0, 0.0, 0.0, 0.0};
  for (int dx = 0; dx < ORDER; dx++)
    for (int dy = 0; dy < ORDER; dy++) {
      const float *line = m->field + s.offset[0][dx] + s.offset[1][dy];
      const double wxy = s.weight[0][dx] * s.weight[1][dy];
      /* The row's 4 points, their 4 values each: 16 consecutive floats
       * unless the row wraps. */
      double row[FIELDS] = {0.0, 0.0, 0.0, 0.0};
      for (int dz = 0; dz < ORDER; dz++) {
        const float *v = s.z_consecutive ? line + s.offset[2][0] + dz * FIELDS
                                         : line + s.offset[2][dz];
        for (int c = 0; c < FIELDS; c++) row[c] += wz[dz] * v[c];
      }
      for (int c = 0; c < FIELDS; c++) sum[c] += wxy * row[c];
    }
  for (int a = 0; a < 3; a++) g->a_grav[a] += (float)sum[1 + a];
  g->potential += (float)(sum[0] + m->self_potential * g->mass);
}

void pm_mesh_interpolate(const struct pm_mesh *mesh, struct gpart *g,
                         int count, integertime_t now) {
  for (int p = 0; p < count; p++)
    if (gpart_is_active(&g[p], now)) interpolate_one(mesh, &g[p]);
}

size_t pm_mesh_memory_bytes(const struct pm_mesh *mesh) {
  return sizeof *mesh +
         (2 * grid_doubles(mesh->side) + 2 * (size_t)mesh->side) *
             sizeof(double) +
         field_floats(mesh->side) * sizeof(float);
}

void pm_mesh_free(struct pm_mesh *mesh) {
  if (!mesh) return;
  if (mesh->forward) fftw_destroy_plan(mesh->forward);
  if (mesh->backward) fftw_destroy_plan(mesh->backward);
  fftw_free(mesh->grid);
  fftw_free(mesh->modes);
  free(mesh->field);
  free(mesh->filter);
  free(mesh->k);
  free(mesh);
}
