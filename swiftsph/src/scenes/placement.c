/* placement.c - lattices, glasses and random numbers for the built-in
 * scenes. */
#include "scenes/placement.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "params/params.h"
#include "scenes/glass.h"

double scene_eta(const struct params *p) {
  return params_double(p, "SPH:resolution_eta");
}

double scene_gamma(const struct params *p) {
  return params_double(p, "SPH:adiabatic_index");
}

int scene_arrangement(const struct params *p, uint64_t seed,
                      struct arrangement *a, struct sph_error *e) {
  a->glass = strcmp(params_string(p, "Scene:arrangement"), "glass") == 0;
  a->eta = scene_eta(p);
  a->perturbation = params_double(p, "Scene:perturbation");
  a->rng.state = seed;
  return kernel_from_name(params_string(p, "SPH:kernel"), &a->kernel, e);
}

double rng_uniform(struct rng *r) {
  uint64_t z = (r->state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return (double)(z >> 11) * 0x1.0p-53;
}

double rng_normal(struct rng *r) {
  double u1 = rng_uniform(r), u2 = rng_uniform(r);
  return sqrt(-2.0 * log(1.0 - u1)) * cos(6.283185307179586 * u2);
}

/* Grows out->parts by add particles, zeroed. */
static struct part *grow(struct scene_particles *out, size_t add,
                         struct sph_error *e) {
  struct part *p = realloc(out->parts, (out->count + add) * sizeof *p);
  if (!p) {
    sph_fail(e, "out of memory for %zu particles", out->count + add);
    return NULL;
  }
  out->parts = p;
  memset(p + out->count, 0, add * sizeof *p);
  return p + out->count;
}

/* A shift drawn uniformly from [-perturbation, perturbation) spacings; no
 * random number is drawn when perturbation is 0. */
static double jitter(double perturbation, struct rng *r) {
  return perturbation > 0 ? perturbation * (2 * rng_uniform(r) - 1) : 0;
}

/* Gives q, the particle appended at the end of out, its mass, h and id. */
static void complete(struct scene_particles *out, struct part *q, double m,
                     double h) {
  q->mass = (float)m;
  q->h = (float)h;
  q->id = (long long)out->count + 1;
  out->count++;
}

int lattice_append(struct scene_particles *out, const double lo[3],
                   const double size[3], const int n[3], double m,
                   double eta, double perturbation, struct rng *r,
                   struct sph_error *e) {
  struct part *q = grow(out, (size_t)n[0] * n[1] * n[2], e);
  if (!q) return -1;
  double spacing[3];
  for (int d = 0; d < 3; d++) spacing[d] = size[d] / n[d];
  double h = eta * cbrt(spacing[0] * spacing[1] * spacing[2]);
  for (int i = 0; i < n[0]; i++)
    for (int j = 0; j < n[1]; j++)
      for (int k = 0; k < n[2]; k++) {
        const int ijk[3] = {i, j, k};
        for (int d = 0; d < 3; d++)
          q->x[d] = lo[d] + (ijk[d] + 0.5 + jitter(perturbation, r)) * spacing[d];
        complete(out, q++, m, h);
      }
  return 0;
}

/* A glass region is the same periodic glass tile repeated: relaxing costs
 * about 4 microseconds per particle and a 64^3 region would take 30 s.
 * Along each axis the n particles are split into the most tiles of at least
 * GLASS_TILE_MIN particles each (n / tiles whole): 64 -> 4 x 16, 48 -> 3 x
 * 16, 24 -> 1 x 24.  16 spacings are six kernel supports of the default
 * kernel, so no particle sees a repeat of its own neighbourhood. */
#define GLASS_TILE_MIN 16

static int glass_tiles(int n) {
  int tiles = 1;
  for (int t = 2; n / t >= GLASS_TILE_MIN; t++)
    if (n % t == 0) tiles = t;
  return tiles;
}

static int glass_append(struct scene_particles *out, const double lo[3],
                        const double size[3], const int n[3], double m,
                        struct arrangement *a, struct sph_error *e) {
  int tiles[3], per[3];
  double tile[3];
  for (int d = 0; d < 3; d++) {
    tiles[d] = glass_tiles(n[d]);
    per[d] = n[d] / tiles[d];
    tile[d] = size[d] / tiles[d];
  }
  size_t in_tile = (size_t)per[0] * per[1] * per[2];
  double *x = malloc(3 * in_tile * sizeof *x);
  if (!x) return sph_fail(e, "out of memory for a glass of %zu particles", in_tile);
  struct part *q = NULL;
  if (glass_fill(x, in_tile, tile, &a->kernel, a->eta, &a->rng, NULL, e) == 0)
    q = grow(out, in_tile * tiles[0] * tiles[1] * tiles[2], e);
  if (!q) {
    free(x);
    return -1;
  }
  double spacing = cbrt(tile[0] * tile[1] * tile[2] / (double)in_tile);
  for (int i = 0; i < tiles[0]; i++)
    for (int j = 0; j < tiles[1]; j++)
      for (int k = 0; k < tiles[2]; k++)
        for (size_t s = 0; s < in_tile; s++, q++) {
          const int ijk[3] = {i, j, k};
          for (int d = 0; d < 3; d++) {
            double at = ijk[d] * tile[d] + x[3 * s + d] +
                        jitter(a->perturbation, &a->rng) * spacing;
            q->x[d] = lo[d] + fmod(at + size[d], size[d]);
          }
          complete(out, q, m, a->eta * spacing);
        }
  free(x);
  return 0;
}

int region_append(struct scene_particles *out, const double lo[3],
                  const double size[3], const int n[3], double m,
                  struct arrangement *a, struct sph_error *e) {
  if (a->glass) return glass_append(out, lo, size, n, m, a, e);
  return lattice_append(out, lo, size, n, m, a->eta, a->perturbation,
                        &a->rng, e);
}
