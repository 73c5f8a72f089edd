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
 * (p2p_blocks), since the default build targets the baseline x86-64. */
/* gcc assumes by default that floating-point operations may trap
 * (-ftrapping-math) and then keeps the selects of the kernel below as
 * branches, which leaves the loops scalar; nothing in swiftsph reads the
 * floating-point exception flags.  clang's default is already this. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif

#include <math.h>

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
  int n, n_pad;
};


/* Positions relative to origin (for a shifted cell: ref - shift). */
static void block_gather(struct p2p_block *b, const struct gpart *g, int n,
                         const double origin[3]) {
  b->n = n;
  b->n_pad = (n + P2P_LANES - 1) / P2P_LANES * P2P_LANES;
  for (int i = 0; i < b->n_pad; i++) {
    const int real = i < n;
    b->x[i] = real ? (float)(g[i].x[0] - origin[0]) : p2p_far;
    b->y[i] = real ? (float)(g[i].x[1] - origin[1]) : p2p_far;
    b->z[i] = real ? (float)(g[i].x[2] - origin[2]) : p2p_far;
    b->m[i] = real ? g[i].mass : 0.f;
    b->h_inv[i] = real ? (float)(1.0 / softening_support(g[i].epsilon)) : 0.f;
    b->ax[i] = b->ay[i] = b->az[i] = b->pot[i] = 0.f;
  }
}

static void block_scatter(const struct p2p_block *b, struct gpart *g, double G,
                          integertime_t now) {
  for (int i = 0; i < b->n; i++) {
    if (!gpart_is_active(&g[i], now)) continue;
    g[i].a_grav[0] += (float)(G * b->ax[i]);
    g[i].a_grav[1] += (float)(G * b->ay[i]);
    g[i].a_grav[2] += (float)(G * b->az[i]);
    g[i].potential += (float)(G * b->pot[i]);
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

/* One sink (xi, yi, zi, mi, hi) against B's particles j >= j_begin with
 * j > j_after; adds the sink's acceleration and potential to acc[4] and,
 * when react, the reactions to B. */
static inline __attribute__((always_inline)) void
p2p_row(struct p2p_block *B, int j_begin, int j_after, const float sink[5],
        int truncated, int react, double r_s, float acc[4]) {
  const float xi = sink[0], yi = sink[1], zi = sink[2], mi = sink[3],
              hi = sink[4];
  float ax[P2P_LANES] = {0}, ay[P2P_LANES] = {0}, az[P2P_LANES] = {0},
        pt[P2P_LANES] = {0};
  for (int j0 = j_begin; j0 < B->n_pad; j0 += P2P_LANES)
    for (int l = 0; l < P2P_LANES; l++) {
      const int j = j0 + l;
      const float dx = xi - B->x[j], dy = yi - B->y[j], dz = zi - B->z[j];
      const float r2 = dx * dx + dy * dy + dz * dz;
      const float h_inv = hi < B->h_inv[j] ? hi : B->h_inv[j];
      float f, phi;
      pair_kernel(r2, h_inv, truncated, r_s, &f, &phi);
      const float w = j > j_after ? 1.f : 0.f; /* 0: pair skipped */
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

/* Every sink of A against B (self: A == B, pairs j > i only). */
static inline __attribute__((always_inline)) void
p2p_rows(struct p2p_block *A, struct p2p_block *B, int self, int truncated,
         int react, double r_s) {
  for (int i = 0; i < A->n; i++) {
    const float sink[5] = {A->x[i], A->y[i], A->z[i], A->m[i], A->h_inv[i]};
    float acc[4] = {0.f, 0.f, 0.f, 0.f};
    const int j_begin = self ? (i + 1) / P2P_LANES * P2P_LANES : 0;
    p2p_row(B, j_begin, self ? i : -1, sink, truncated, react, r_s, acc);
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
             double r_s) {
  if (r_s > 0.0) {
    if (react)
      p2p_rows(A, B, self, 1, 1, r_s);
    else
      p2p_rows(A, B, self, 1, 0, r_s);
  } else {
    if (react)
      p2p_rows(A, B, self, 0, 1, r_s);
    else
      p2p_rows(A, B, self, 0, 0, r_s);
  }
}

/* The kernel compiled for AVX2 + FMA beside the baseline one, and the CPU
 * asked at each call (a load of a word the C library's start-up set):
 * explicit, rather than an ifunc (target_clones), whose resolver runs
 * before ThreadSanitizer's run time is up and crashes the TSan tests. */
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) static void
p2p_blocks_avx2(struct p2p_block *A, struct p2p_block *B, int self, int react,
                double r_s) {
  p2p_variants(A, B, self, react, r_s);
}
#endif

static void p2p_blocks(struct p2p_block *A, struct p2p_block *B, int self,
                       int react, double r_s) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    p2p_blocks_avx2(A, B, self, react, r_s);
    return;
  }
#endif
  p2p_variants(A, B, self, react, r_s);
}

static int any_active(const struct gpart *g, int n, integertime_t now) {
  for (int i = 0; i < n; i++)
    if (gpart_is_active(&g[i], now)) return 1;
  return 0;
}

static int min_int(int a, int b) { return a < b ? a : b; }

void gravity_p2p_self(double G, double r_s, struct gpart *g, int n,
                      integertime_t now) {
  if (n < 2 || !any_active(g, n, now)) return;
  struct p2p_block A, B;
  const double *ref = g[0].x;
  for (int i0 = 0; i0 < n; i0 += P2P_BLOCK) {
    block_gather(&A, g + i0, min_int(P2P_BLOCK, n - i0), ref);
    p2p_blocks(&A, &A, 1, 1, r_s);
    for (int j0 = i0 + P2P_BLOCK; j0 < n; j0 += P2P_BLOCK) {
      block_gather(&B, g + j0, min_int(P2P_BLOCK, n - j0), ref);
      p2p_blocks(&A, &B, 0, 1, r_s);
      block_scatter(&B, g + j0, G, now);
    }
    block_scatter(&A, g + i0, G, now);
  }
}

void gravity_p2p_pair(double G, double r_s, struct gpart *gi, int ni,
                      struct gpart *gj, int nj, const double shift[3],
                      integertime_t now) {
  const int ai = any_active(gi, ni, now), aj = any_active(gj, nj, now);
  if (!ai && !aj) return;
  if (!ai) { /* make the sink side the first */
    const double back[3] = {-shift[0], -shift[1], -shift[2]};
    gravity_p2p_pair(G, r_s, gj, nj, gi, ni, back, now);
    return;
  }
  const int react = aj;
  struct p2p_block A, B;
  const double *ref = gi[0].x;
  const double origin_j[3] = {ref[0] - shift[0], ref[1] - shift[1],
                              ref[2] - shift[2]};
  for (int i0 = 0; i0 < ni; i0 += P2P_BLOCK) {
    block_gather(&A, gi + i0, min_int(P2P_BLOCK, ni - i0), ref);
    for (int j0 = 0; j0 < nj; j0 += P2P_BLOCK) {
      block_gather(&B, gj + j0, min_int(P2P_BLOCK, nj - j0), origin_j);
      p2p_blocks(&A, &B, 0, react, r_s);
      if (react) block_scatter(&B, gj + j0, G, now);
    }
    block_scatter(&A, gi + i0, G, now);
  }
}
