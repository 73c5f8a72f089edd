/* grav_p2p.c - the direct particle-particle forces of the tree's leaves.
 *
 * Why: with leaves of up to Scheduler:cell_split_size gparts, most of a
 * force loop's time is spent here, so this is written for the vector
 * units.  How: the gparts of a leaf are gathered, in blocks of P2P_BLOCK,
 * into a single-precision structure of arrays with positions relative to a
 * reference point near the pair (float relative positions lose nothing
 * that matters against the FMM's 1e-3 errors) and the inverse supports
 * 1 / (3 eps).  Each sink row runs over the source block in chunks of
 * P2P_LANES with one accumulator per lane, so the loop has no reduction
 * the compiler must keep in order and no branch: Newton's and the softened
 * branch of softening.h are both computed and selected, the rows of a
 * self block skip j <= i by a zero weight, and blocks are padded with
 * massless particles far away.  The mutual form writes the reaction of
 * every pair into the source block (-f on one side, +f on the other, the
 * same float), so momentum is conserved to rounding.  Results are scattered
 * back, times G, into the active gparts only.  The kernel routine is
 * compiled twice (AVX2+FMA and the baseline) and picked at run time
 * (p2p_blocks), since the default build targets the baseline x86-64.
 *
 * Periodic boxes (r_s > 0, a cut-off r_cut): the tree's leaves are often
 * wider than r_cut (100 gparts of a uniform background span more than
 * r_cut_max r_s), so most pairs of two neighbouring leaves lie beyond it.
 * A pair beyond r_cut gets nothing (a zero weight, as in truncation.h's
 * convention that the mesh alone acts there), and the loops skip what
 * they can see is beyond it: the source block is bucketed (a counting
 * sort, O(n)) by the projection t on the axis between the two blocks'
 * bounding-box centres (a self block: its longest side), so each sink row
 * only runs over the buckets within r_cut of its own t, a contiguous
 * window since |t_i - t_j| <= |x_i - x_j|, and rows whose sink is beyond
 * r_cut of the source block's bounding box are skipped whole - the sorted
 * pair loop of SPH neighbour searches (Gonnet 2015, SIAM J. Sci. Comput.
 * 37, C95) applied to a cut-off kernel.  Blocks within r_cut of each
 * other throughout are not bucketed.  The windows only drop pairs the
 * weight zeroes anyway, so the result does not depend on them; every pair
 * is still computed once, for both sides. */
/* gcc assumes by default that floating-point operations may trap
 * (-ftrapping-math) and then keeps the selects of the kernel below as
 * branches, which leaves the loops scalar; nothing in swiftsph reads the
 * floating-point exception flags.  clang's default is already this. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif

#include <float.h>
#include <math.h>
#include <stddef.h>

#include "gravity/multipole.h"
#include "gravity/softening.h"

enum { P2P_LANES = 8, P2P_BLOCK = 512 }; /* P2P_BLOCK % P2P_LANES == 0 */

/* Padding particles sit this far (in units of the positions) from all
 * real ones: their r^-3 underflows to nothing but stays finite. */
static const float p2p_far = 1e15f;

struct p2p_block {
  _Alignas(32) float x[P2P_BLOCK];
  _Alignas(32) float y[P2P_BLOCK];
  _Alignas(32) float z[P2P_BLOCK];
  _Alignas(32) float m[P2P_BLOCK];
  _Alignas(32) float h_inv[P2P_BLOCK];
  _Alignas(32) float ax[P2P_BLOCK];
  _Alignas(32) float ay[P2P_BLOCK];
  _Alignas(32) float az[P2P_BLOCK];
  _Alignas(32) float pot[P2P_BLOCK];
  int idx[P2P_BLOCK];  /* the gpart (offset in the gathered range) in slot i */
  float lo[3], hi[3];  /* bounding box of the real particles */
  int n, n_pad;
  /* Buckets along an axis (block_bucket; cut-off only): the slots of
   * bucket k, keys t = axis . x in [t_min + k w, t_min + (k+1) w), are
   * [start[k], start[k+1]); inv_w = 1 / w. */
  float axis[3], t_min, inv_w;
  int nb, start[P2P_BLOCK + 1];
};


/* Positions relative to origin (for a shifted cell: ref - shift), and,
 * when with_box (the cut-off's loops), their bounding box. */
static void block_gather(struct p2p_block *b, const struct gpart *g, int n,
                         const double origin[3], int with_box) {
  b->n = n;
  b->n_pad = (n + P2P_LANES - 1) / P2P_LANES * P2P_LANES;
  b->nb = 0;
  for (int k = 0; k < 3; k++) {
    b->lo[k] = FLT_MAX;
    b->hi[k] = -FLT_MAX;
  }
  for (int i = 0; i < b->n_pad; i++) {
    const int real = i < n;
    b->idx[i] = i;
    b->x[i] = real ? (float)(g[i].x[0] - origin[0]) : p2p_far;
    b->y[i] = real ? (float)(g[i].x[1] - origin[1]) : p2p_far;
    b->z[i] = real ? (float)(g[i].x[2] - origin[2]) : p2p_far;
    b->m[i] = real ? g[i].mass : 0.f;
    b->h_inv[i] = real ? (float)(1.0 / softening_support(g[i].epsilon)) : 0.f;
    b->ax[i] = b->ay[i] = b->az[i] = b->pot[i] = 0.f;
  }
  if (!with_box) return;
  for (int i = 0; i < n; i++) {
    const float v[3] = {b->x[i], b->y[i], b->z[i]};
    for (int k = 0; k < 3; k++) {
      b->lo[k] = v[k] < b->lo[k] ? v[k] : b->lo[k];
      b->hi[k] = v[k] > b->hi[k] ? v[k] : b->hi[k];
    }
  }
}

static inline float axis_key(const float axis[3], float x, float y, float z) {
  return axis[0] * x + axis[1] * y + axis[2] * z;
}

/* The bucket of key t, clamped to [0, nb). */
static inline int bucket_of(const struct p2p_block *b, float t) {
  const float f = (t - b->t_min) * b->inv_w;
  return !(f > 0.f) ? 0 : (f >= (float)(b->nb - 1) ? b->nb - 1 : (int)f); /* NaN: 0 */
}

/* Reorders the real particles of a gathered block by buckets of their key
 * along axis (a counting sort, O(n): n buckets, so that a window's ends
 * are within a bucket of its keys' reach). */
static void block_bucket(struct p2p_block *b, const float axis[3]) {
  const int n = b->n;
  float t[P2P_BLOCK], t_max = -FLT_MAX;
  for (int k = 0; k < 3; k++) b->axis[k] = axis[k];
  b->t_min = FLT_MAX;
  for (int i = 0; i < n; i++) {
    t[i] = axis_key(axis, b->x[i], b->y[i], b->z[i]);
    b->t_min = t[i] < b->t_min ? t[i] : b->t_min;
    t_max = t[i] > t_max ? t[i] : t_max;
  }
  b->nb = n > 0 ? n : 1;
  b->inv_w = t_max > b->t_min ? (float)b->nb / (t_max - b->t_min) : 0.f;
  int bucket[P2P_BLOCK];
  for (int k = 0; k <= b->nb; k++) b->start[k] = 0;
  for (int i = 0; i < n; i++) {
    bucket[i] = bucket_of(b, t[i]);
    b->start[bucket[i] + 1]++;
  }
  for (int k = 0; k < b->nb; k++) b->start[k + 1] += b->start[k];
  int fill[P2P_BLOCK + 1], order[P2P_BLOCK];
  for (int k = 0; k <= b->nb; k++) fill[k] = b->start[k];
  for (int i = 0; i < n; i++) order[fill[bucket[i]]++] = i;
  float tmp[P2P_BLOCK];
  float *arrays[5] = {b->x, b->y, b->z, b->m, b->h_inv};
  for (int a = 0; a < 5; a++) {
    for (int i = 0; i < n; i++) tmp[i] = arrays[a][order[i]];
    for (int i = 0; i < n; i++) arrays[a][i] = tmp[i];
  }
  for (int i = 0; i < n; i++) bucket[i] = b->idx[order[i]];
  for (int i = 0; i < n; i++) b->idx[i] = bucket[i];
}

/* The slots [*lo, *hi) of B's buckets that can hold keys within rw of t. */
static inline void bucket_window(const struct p2p_block *B, float t, float rw,
                                 int *lo, int *hi) {
  *lo = B->start[bucket_of(B, t - rw)];
  *hi = B->start[bucket_of(B, t + rw) + 1];
}

static void block_scatter(const struct p2p_block *b, struct gpart *g, double G,
                          integertime_t now) {
  for (int i = 0; i < b->n; i++) {
    struct gpart *gi = &g[b->idx[i]];
    if (!gpart_is_active(gi, now)) continue;
    gi->a_grav[0] += (float)(G * b->ax[i]);
    gi->a_grav[1] += (float)(G * b->ay[i]);
    gi->a_grav[2] += (float)(G * b->az[i]);
    gi->potential += (float)(G * b->pot[i]);
  }
}

/* exp(-y) for y >= 0 in float, without a branch or a call, so that the
 * periodic kernel's loop stays vectorised (glibc's expf is a call unless
 * the build is -ffast-math): 2^-y/ln2 = 2^-k 2^-f with k the nearest
 * integer, |f| <= 1/2, and 2^-f = e^(-f ln 2) by its Taylor series to
 * degree 6, whose remainder (0.347^7 / 7!) is 1.3e-7 relative.  y is
 * capped at 80 (e^-80 = 1.8e-35, still a normal float). */
static inline __attribute__((always_inline)) float exp_minus(float y) {
  const float t = (y < 80.f ? y : 80.f) * 1.44269504f; /* log2 e */
  /* floorf, not a bare (int) cast: gcc 12 keeps the cast of a float
   * that could be out of range as control flow and leaves the loop
   * scalar; t + 0.5 >= 0, so both round the same. */
  const int k = (int)__builtin_floorf(t + 0.5f);
  const float g = (t - (float)k) * -0.693147181f; /* -f ln 2 */
  const float poly =
      1.f + g * (1.f + g * (0.5f + g * (1.f / 6 + g * (1.f / 24 +
                                                      g * (1.f / 120 + g * (1.f / 720))))));
  union { int i; float f; } scale = {(127 - k) << 23}; /* 2^-k */
  return poly * scale.f;
}

/* truncation.h's factors at x = r / (2 r_s) in float: erfc(x) by
 * Abramowitz & Stegun (1964) 7.1.26, absolute error below 1.5e-7 - against
 * the FMM's 1e-3 errors and at most 1e-5 of the force factor at the
 * tree's cut-off x = 2.25 (where the factor is 0.017). */
static inline __attribute__((always_inline)) void
truncation_factors_float(float x, float *pot, float *force) {
  const float e = exp_minus(x * x), t = 1.f / (1.f + 0.3275911f * x);
  const float erfc_x =
      t * (0.254829592f +
           t * (-0.284496736f + t * (1.421413741f + t * (-1.453152027f + t * 1.061405429f)))) *
      e;
  *pot = erfc_x;
  *force = erfc_x + 1.12837917f * x * e; /* 2 / sqrt(pi) */
}

/* softening.h's pair kernel without its branch: *f such that
 * a = -m f dx, *phi such that the potential is -m phi.  Both branches are
 * computed and one selected, so every term must stay finite: r2 gets a
 * tiny floor (coincident particles are in the softened branch whenever
 * epsilon > 0) and the polynomial is evaluated at min(u, 1). */
static inline __attribute__((always_inline)) void
pair_kernel(float r2, float h_inv, int truncated, double r_s, float *f,
            float *phi) {
  const float r = sqrtf(r2 + 1e-24f), r_inv = 1.f / r; /* r^-3 < FLT_MAX */
  const float u_raw = r * h_inv, u = u_raw < 1.f ? u_raw : 1.f, u2 = u * u;
  const float h_inv3 = h_inv * h_inv * h_inv;
  const float f_soft =
      (14.f + u2 * (-84.f + u * (140.f + u * (-90.f + 21.f * u)))) * h_inv3;
  const float p_soft =
      (3.f + u2 * (-7.f + u2 * (21.f + u * (-28.f + u * (15.f - 3.f * u))))) *
      h_inv;
  *f = u_raw < 1.f ? f_soft : r_inv * r_inv * r_inv;
  *phi = u_raw < 1.f ? p_soft : r_inv;
  if (truncated) {
    float pot_factor, force_factor;
    truncation_factors_float(r * (float)(0.5 / r_s), &pot_factor, &force_factor);
    *f *= force_factor;
    *phi *= pot_factor;
  }
}

/* One sink (xi, yi, zi, mi, hi) against B's particles j_begin <= j <
 * j_end (multiples of P2P_LANES) with j > j_after and, when truncated,
 * r2 < rc2; adds the sink's acceleration and potential to acc[4] and,
 * when react, the reactions to B. */
static inline __attribute__((always_inline)) void
p2p_row(struct p2p_block *B, int j_begin, int j_end, int j_after,
        const float sink[5], int truncated, int react, double r_s, float rc2,
        float acc[4]) {
  const float xi = sink[0], yi = sink[1], zi = sink[2], mi = sink[3],
              hi = sink[4];
  float ax[P2P_LANES] = {0}, ay[P2P_LANES] = {0}, az[P2P_LANES] = {0},
        pt[P2P_LANES] = {0};
  for (int j0 = j_begin; j0 < j_end; j0 += P2P_LANES)
    for (int l = 0; l < P2P_LANES; l++) {
      const int j = j0 + l;
      const float dx = xi - B->x[j], dy = yi - B->y[j], dz = zi - B->z[j];
      const float r2 = dx * dx + dy * dy + dz * dz;
      const float h_inv = hi < B->h_inv[j] ? hi : B->h_inv[j];
      float f, phi;
      pair_kernel(r2, h_inv, truncated, r_s, &f, &phi);
      /* 0: pair skipped (j <= i in a self block, or beyond the cut-off) */
      const float w = j > j_after && (!truncated || r2 < rc2) ? 1.f : 0.f;
      const float mj_f = w * B->m[j] * f, mj_phi = w * B->m[j] * phi;
      ax[l] -= mj_f * dx;
      ay[l] -= mj_f * dy;
      az[l] -= mj_f * dz;
      pt[l] -= mj_phi;
      if (react) {
        const float mi_f = w * mi * f;
        B->ax[j] += mi_f * dx;
        B->ay[j] += mi_f * dy;
        B->az[j] += mi_f * dz;
        B->pot[j] -= w * mi * phi;
      }
    }
  for (int l = 0; l < P2P_LANES; l++) {
    acc[0] += ax[l];
    acc[1] += ay[l];
    acc[2] += az[l];
    acc[3] += pt[l];
  }
}

/* The cut-off of a block pair: rc2 = r_cut^2 for the pair weights, and
 * the windows' reach rw, r_cut with a margin for the float rounding of t
 * (so a window never drops a pair that the weight keeps). */
struct p2p_cut {
  float rc2, rw;
};

/* Squared distance of a point from the box [lo, hi]. */
static inline float box_dist2(const float p[3], const float lo[3],
                              const float hi[3]) {
  float d2 = 0.f;
  for (int k = 0; k < 3; k++) {
    const float d = p[k] < lo[k] ? lo[k] - p[k] : (p[k] > hi[k] ? p[k] - hi[k] : 0.f);
    d2 += d * d;
  }
  return d2;
}

/* Every sink of A against B (self: A == B, pairs j > i only).  With a
 * cut-off (truncated; B bucketed along an axis, block_bucket) each row
 * runs over B's buckets within rw of the sink's key, and rows beyond rc
 * of B's box are skipped. */
static inline __attribute__((always_inline)) void
p2p_rows(struct p2p_block *A, struct p2p_block *B, int self, int truncated,
         int react, double r_s, const struct p2p_cut *cut) {
  for (int i = 0; i < A->n; i++) {
    const float sink[5] = {A->x[i], A->y[i], A->z[i], A->m[i], A->h_inv[i]};
    float acc[4] = {0.f, 0.f, 0.f, 0.f};
    int j_begin = self ? (i + 1) / P2P_LANES * P2P_LANES : 0;
    int j_end = B->n_pad;
    if (truncated && B->nb) {
      if (!self && box_dist2(sink, B->lo, B->hi) > cut->rc2) continue;
      int lo, hi;
      bucket_window(B, axis_key(B->axis, sink[0], sink[1], sink[2]), cut->rw,
                    &lo, &hi);
      if (!self) j_begin = lo / P2P_LANES * P2P_LANES;
      j_end = (hi + P2P_LANES - 1) / P2P_LANES * P2P_LANES;
      if (j_end <= j_begin) continue;
    }
    p2p_row(B, j_begin, j_end, self ? i : -1, sink, truncated, react, r_s,
            truncated ? cut->rc2 : 0.f, acc);
    A->ax[i] += acc[0];
    A->ay[i] += acc[1];
    A->az[i] += acc[2];
    A->pot[i] += acc[3];
  }
}

/* The four variants of the row loop, each with its flags constant so
 * that the compiler drops what the variant does not need. */
static inline __attribute__((always_inline)) void
p2p_variants(struct p2p_block *A, struct p2p_block *B, int self, int react,
             double r_s, const struct p2p_cut *cut) {
  if (r_s > 0.0) {
    if (react)
      p2p_rows(A, B, self, 1, 1, r_s, cut);
    else
      p2p_rows(A, B, self, 1, 0, r_s, cut);
  } else {
    if (react)
      p2p_rows(A, B, self, 0, 1, r_s, cut);
    else
      p2p_rows(A, B, self, 0, 0, r_s, cut);
  }
}

/* The kernel compiled for AVX2 + FMA beside the baseline one, and the CPU
 * asked at each call (a load of a word the C library's start-up set):
 * explicit, rather than an ifunc (target_clones), whose resolver runs
 * before ThreadSanitizer's run time is up and crashes the TSan tests. */
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) static void
p2p_blocks_avx2(struct p2p_block *A, struct p2p_block *B, int self, int react,
                double r_s, const struct p2p_cut *cut) {
  p2p_variants(A, B, self, react, r_s, cut);
}
#endif

static void p2p_blocks(struct p2p_block *A, struct p2p_block *B, int self,
                       int react, double r_s, const struct p2p_cut *cut) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    p2p_blocks_avx2(A, B, self, react, r_s, cut);
    return;
  }
#endif
  p2p_variants(A, B, self, react, r_s, cut);
}

static int any_active(const struct gpart *g, int n, integertime_t now) {
  for (int i = 0; i < n; i++)
    if (gpart_is_active(&g[i], now)) return 1;
  return 0;
}

static int min_int(int a, int b) { return a < b ? a : b; }

/* The cut-off's constants for truncated kernels (r_s > 0; r_cut <= 0: no
 * pair left out), or NULL for Newton's, which has none. */
static const struct p2p_cut *make_cut(double r_s, double r_cut,
                                      struct p2p_cut *cut) {
  if (r_s <= 0.0) return NULL;
  if (r_cut <= 0.0) {
    cut->rc2 = cut->rw = FLT_MAX;
    return cut;
  }
  cut->rc2 = (float)(r_cut * r_cut);
  cut->rw = (float)(r_cut * (1.0 + 1e-5)); /* float t: ~6e-8 relative */
  return cut;
}

/* The sort axis of a cut-off pair: the unit vector between the centres of
 * the two blocks' boxes (relative to the same origin), or, where these
 * nearly coincide, the longest side of their joint box. */
static void pair_axis(const float lo_i[3], const float hi_i[3],
                      const float lo_j[3], const float hi_j[3],
                      float axis_f[3]) {
  double d2 = 0.0, ext[3], axis[3];
  for (int k = 0; k < 3; k++) {
    axis[k] = 0.5 * (lo_j[k] + hi_j[k] - lo_i[k] - hi_i[k]);
    d2 += axis[k] * axis[k];
    ext[k] = fmax(hi_i[k], hi_j[k]) - fmin(lo_i[k], lo_j[k]);
  }
  const double e_max = fmax(ext[0], fmax(ext[1], ext[2]));
  if (d2 > 0.01 * e_max * e_max) {
    const double inv = 1.0 / sqrt(d2);
    for (int k = 0; k < 3; k++) axis_f[k] = (float)(axis[k] * inv);
    return;
  }
  const int k_max = ext[0] >= ext[1] && ext[0] >= ext[2] ? 0 : (ext[1] >= ext[2] ? 1 : 2);
  for (int k = 0; k < 3; k++) axis_f[k] = k == k_max ? 1.f : 0.f;
}

/* Buckets B along the pair axis of A and B (cut-off only), unless every
 * pair of the two boxes is within rc (a clump's leaves): then B->nb = 0
 * and the rows run over all of B. */
static void bucket_for(const struct p2p_block *A, struct p2p_block *B,
                       const struct p2p_cut *cut) {
  float far2 = 0.f;
  for (int k = 0; k < 3; k++) {
    const float a = B->hi[k] - A->lo[k], b = A->hi[k] - B->lo[k];
    const float d = a > b ? a : b;
    far2 += d * d;
  }
  if (far2 < cut->rc2) {
    B->nb = 0;
    return;
  }
  float axis[3];
  pair_axis(A->lo, A->hi, B->lo, B->hi, axis);
  block_bucket(B, axis);
}

void gravity_p2p_self(double G, double r_s, double r_cut, struct gpart *g,
                      int n, integertime_t now) {
  if (n < 2 || !any_active(g, n, now)) return;
  struct p2p_block A, B;
  struct p2p_cut cut_store;
  const struct p2p_cut *cut = make_cut(r_s, r_cut, &cut_store);
  const double *ref = g[0].x;
  for (int i0 = 0; i0 < n; i0 += P2P_BLOCK) {
    block_gather(&A, g + i0, min_int(P2P_BLOCK, n - i0), ref, cut != NULL);
    if (cut) bucket_for(&A, &A, cut);
    p2p_blocks(&A, &A, 1, 1, r_s, cut);
    for (int j0 = i0 + P2P_BLOCK; j0 < n; j0 += P2P_BLOCK) {
      block_gather(&B, g + j0, min_int(P2P_BLOCK, n - j0), ref, cut != NULL);
      if (cut) bucket_for(&A, &B, cut);
      p2p_blocks(&A, &B, 0, 1, r_s, cut);
      block_scatter(&B, g + j0, G, now);
    }
    block_scatter(&A, g + i0, G, now);
  }
}

void gravity_p2p_pair(double G, double r_s, double r_cut, struct gpart *gi,
                      int ni, struct gpart *gj, int nj, const double shift[3],
                      integertime_t now) {
  if (ni <= 0 || nj <= 0) return;
  const int ai = any_active(gi, ni, now), aj = any_active(gj, nj, now);
  if (!ai && !aj) return;
  if (!ai) { /* make the sink side the first */
    const double back[3] = {-shift[0], -shift[1], -shift[2]};
    gravity_p2p_pair(G, r_s, r_cut, gj, nj, gi, ni, back, now);
    return;
  }
  const int react = aj;
  struct p2p_block A, B;
  struct p2p_cut cut_store;
  const struct p2p_cut *cut = make_cut(r_s, r_cut, &cut_store);
  const double *ref = gi[0].x;
  const double origin_j[3] = {ref[0] - shift[0], ref[1] - shift[1],
                              ref[2] - shift[2]};
  for (int i0 = 0; i0 < ni; i0 += P2P_BLOCK) {
    block_gather(&A, gi + i0, min_int(P2P_BLOCK, ni - i0), ref, cut != NULL);
    for (int j0 = 0; j0 < nj; j0 += P2P_BLOCK) {
      block_gather(&B, gj + j0, min_int(P2P_BLOCK, nj - j0), origin_j, cut != NULL);
      if (cut) bucket_for(&A, &B, cut);
      p2p_blocks(&A, &B, 0, react, r_s, cut);
      if (react) block_scatter(&B, gj + j0, G, now);
    }
    block_scatter(&A, gi + i0, G, now);
  }
}
