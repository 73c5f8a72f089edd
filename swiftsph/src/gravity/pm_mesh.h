/* pm_mesh.h - the particle-mesh (PM) solve of a periodic box's long-range
 * gravity.
 *
 * In a periodic box Newton's force is split at the scale r_s
 * (gravity/truncation.h): the tree sums the short range, and this mesh the
 * long range, whose Green's function -4 pi G exp(-k^2 r_s^2) / k^2 is
 * smooth enough for a mesh of a few cells per r_s (r_s = a_smooth * box /
 * side, a_smooth = 1.25 by default).  Once per step the engine calls
 * pm_mesh_compute, which turns every gpart's mass into the long-range
 * potential and acceleration on the mesh; then the force tasks call
 * pm_mesh_interpolate on slices of the gparts, which adds them to the
 * active ones.  The method and its accuracy:
 * docs/swiftsph/gravity_mesh.md.
 *
 * Positions are taken modulo the box, the cells starting at 0: a periodic
 * box's forces do not change when the mesh moves, so the space's origin
 * needs no argument (a gpart drifted a little out of the box before the
 * next rebuild is also fine).
 *
 * Threads: pm_mesh_compute runs on one thread (FFTW's own threads do the
 * transforms); pm_mesh_interpolate only reads the mesh and may run on many
 * threads at once on disjoint slices, but not during pm_mesh_compute. */
#ifndef SWIFTSPH_PM_MESH_H
#define SWIFTSPH_PM_MESH_H

#include <stddef.h>

#include "error.h"
#include "gravity/gpart.h"

struct pm_mesh;

/* The smallest and largest mesh side pm_mesh_create accepts.  Below 8 the
 * 4 points per axis that a particle's mass and fields touch (1 below its
 * cell to 2 above) would cover half the mesh, and the mesh would hold
 * under 4 modes per axis; 4096 is the parameter table's limit (2 TiB of
 * mesh). */
#define PM_MESH_MIN_SIDE 8
#define PM_MESH_MAX_SIDE 4096

/* Makes a mesh of side^3 cells over the periodic cubic box box[0] = box[1]
 * = box[2] (equal to 1e-12 relative), split scale r_s > 0, Newton's
 * constant G >= 0, its Fourier transforms on `threads` >= 1 threads.  side
 * must be even and in [PM_MESH_MIN_SIDE, PM_MESH_MAX_SIDE].  Plans the FFTs
 * and tabulates the Green's function once.  Returns 0 and sets *mesh, or
 * -1 with e naming the bad parameter and value (Gravity:mesh_side_length
 * for side, Header/BoxSize for a non-cubic box, r_s, G, threads) or the
 * failed allocation or plan; *mesh is then NULL. */
int pm_mesh_create(struct pm_mesh **mesh, int side, const double box[3],
                   double r_s, double G, int threads, struct sph_error *e);

/* Computes the long-range potential and acceleration of the count gparts
 * g on the mesh: PCS (cubic B-spline) mass assignment, FFT, Green's
 * function with the PCS deconvolution, inverse FFTs of the potential and
 * of the three components of -i k phi(k).  Every gpart's mass counts,
 * active or not.
 * Returns 0, or -1 with e naming the first gpart whose position is not
 * finite (the mesh then holds nothing usable). */
int pm_mesh_compute(struct pm_mesh *mesh, const struct gpart *g, size_t count,
                    struct sph_error *e);

/* pm_mesh_compute in two halves, for gparts spread over MPI ranks: each
 * rank assigns its own (pm_mesh_assign: the same checks), the ranks sum
 * the density grid (pm_mesh_density: its n doubles), and each solves. */
int pm_mesh_assign(struct pm_mesh *mesh, const struct gpart *g, size_t count,
                   struct sph_error *e);
double *pm_mesh_density(struct pm_mesh *mesh, size_t *n);
void pm_mesh_solve(struct pm_mesh *mesh);

/* Adds the long-range acceleration and potential of the last
 * pm_mesh_compute, PCS-interpolated, to a_grav and potential of each gpart
 * of g[0..count) that is active at `now` (gpart_is_active); others are
 * untouched.  The potential leaves out the gpart's long-range potential of
 * itself and keeps that of its periodic images.  Reads the mesh only:
 * threads may call it at once on disjoint slices. */
void pm_mesh_interpolate(const struct pm_mesh *mesh, struct gpart *g,
                         int count, integertime_t now);

/* The bytes the mesh holds (its arrays and the struct; FFTW's plans not
 * counted). */
size_t pm_mesh_memory_bytes(const struct pm_mesh *mesh);

/* Frees the mesh and its plans; NULL is fine. */
void pm_mesh_free(struct pm_mesh *mesh);

#endif
