/* partition.c - the top grid's decomposition over ranks (partition.h).
 *
 * partition_by_grid factors the ranks onto the grid as the most cubic
 * blocks.  partition_by_metis builds the cell graph in METIS's CSR form
 * (xadj/adjncy, both directions of each edge) with integer weights and
 * calls METIS's multilevel k-way partitioner: G. Karypis and V. Kumar, "A
 * fast and high quality multilevel scheme for partitioning irregular
 * graphs", SIAM J. Sci. Comput. 20(1), 359-392 (1998). */
#include "domain/partition.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <metis.h>

/* Each scaled weight total (vertices, edges) is made about this, and the
 * graph may have at most this many CSR entries, so with the rounding up to
 * 1 a total stays below 2^29: METIS keeps part weights and cuts in idx_t
 * (32 bits here) and its refinement adds two part weights and doubles the
 * sum, which must not overflow. */
#define WEIGHT_TOTAL (1 << 28)
#define MAX_ENTRIES (1 << 28)

/* The number of cells, or -1 (with err) when a side is below 1 or the
 * product does not fit an int. */
static long long grid_cells(const struct partition_grid *g, struct sph_error *err) {
  if (!g) return sph_fail(err, "partition: no grid given");
  long long n = 1;
  for (int d = 0; d < 3; d++) {
    if (g->cdim[d] < 1)
      return sph_fail(err, "partition: grid side %d is %d cells (must be >= 1)", d,
                      g->cdim[d]);
    n *= g->cdim[d];
    if (n > INT_MAX)
      return sph_fail(err, "partition: grid %d x %d x %d has too many cells",
                      g->cdim[0], g->cdim[1], g->cdim[2]);
  }
  return n;
}

static void cell_coords(const struct partition_grid *g, int c, int ijk[3]) {
  ijk[2] = c % g->cdim[2];
  ijk[1] = (c / g->cdim[2]) % g->cdim[1];
  ijk[0] = c / (g->cdim[2] * g->cdim[1]);
}

/* The cell at offset o from ijk, wrapped in a periodic box; -1 past the
 * edge of an open one. */
static int neighbour_cell(const struct partition_grid *g, const int ijk[3],
                          const int o[3]) {
  int n[3];
  for (int d = 0; d < 3; d++) {
    n[d] = ijk[d] + o[d];
    if (n[d] < 0 || n[d] >= g->cdim[d]) {
      if (!g->periodic) return -1;
      n[d] = (n[d] + g->cdim[d]) % g->cdim[d];
    }
  }
  return (n[0] * g->cdim[1] + n[1]) * g->cdim[2] + n[2];
}

int partition_neighbour_index(const int o[3]) {
  for (int d = 0; d < 3; d++)
    if (o[d] < -1 || o[d] > 1) return -1;
  const int raw = (o[0] + 1) * 9 + (o[1] + 1) * 3 + (o[2] + 1);
  /* raw 13 is the cell itself; -o has raw 26 - raw, hence slot 25 - n. */
  return raw < 13 ? raw : raw > 13 ? raw - 1 : -1;
}

/* ---------------------------------------------------------------------- */
/* The block grid. */

/* The factors p of nr_ranks onto the grid with the least block surface,
 * or -1 when none has every p[d] <= cdim[d].  The surface of a block
 * (c0/p0)(c1/p1) + (c1/p1)(c2/p2) + (c0/p0)(c2/p2), times p0*p1*p2 (the
 * same nr_ranks for every candidate), is an integer: compared exactly, so
 * ties (permutations on a cubic grid) go to the first candidate whatever
 * the rounding. */
static int choose_factors(const int cdim[3], int nr_ranks, int p[3]) {
  long long best = LLONG_MAX;
  for (int px = 1; px <= nr_ranks && px <= cdim[0]; px++) {
    if (nr_ranks % px) continue;
    const int rest = nr_ranks / px;
    for (int py = 1; py <= rest && py <= cdim[1]; py++) {
      if (rest % py) continue;
      const int pz = rest / py;
      if (pz > cdim[2]) continue;
      const long long s = (long long)cdim[0] * cdim[1] * pz +
                          (long long)cdim[1] * cdim[2] * px +
                          (long long)cdim[0] * cdim[2] * py;
      if (s < best) {
        best = s;
        p[0] = px, p[1] = py, p[2] = pz;
      }
    }
  }
  return best == LLONG_MAX ? -1 : 0;
}

/* The grid's cell count when a partition of it into nr_ranks can be
 * asked for, else -1 with err set. */
static long long checked_cells(const struct partition_grid *g, int nr_ranks,
                               const int *owner, struct sph_error *err) {
  const long long n = grid_cells(g, err);
  if (n < 0) return -1;
  if (!owner) return sph_fail(err, "partition: no owner array given");
  if (nr_ranks < 1 || nr_ranks > n)
    return sph_fail(err, "partition: %d ranks for a grid of %lld cells (need 1 to %lld)",
                    nr_ranks, n, n);
  return n;
}

int partition_by_grid(const struct partition_grid *g, int nr_ranks,
                      const int blocks[3], int *owner, struct sph_error *err) {
  const long long n = checked_cells(g, nr_ranks, owner, err);
  if (n < 0) return -1;
  int p[3];
  if (blocks) {
    if ((long long)blocks[0] * blocks[1] * blocks[2] != nr_ranks ||
        blocks[0] < 1 || blocks[1] < 1 || blocks[2] < 1 || blocks[0] > g->cdim[0] ||
        blocks[1] > g->cdim[1] || blocks[2] > g->cdim[2])
      return sph_fail(err,
                      "DomainDecomposition:initial_grid: %d x %d x %d blocks do "
                      "not make %d ranks on %d x %d x %d top cells", blocks[0],
                      blocks[1], blocks[2], nr_ranks, g->cdim[0], g->cdim[1],
                      g->cdim[2]);
    memcpy(p, blocks, sizeof p);
  } else if (choose_factors(g->cdim, nr_ranks, p))
    return sph_fail(err,
                    "partition: %d ranks cannot be laid out as a block grid on "
                    "%d x %d x %d cells (need px*py*pz = %d with each p <= the side)",
                    nr_ranks, g->cdim[0], g->cdim[1], g->cdim[2], nr_ranks);
  for (int c = 0; c < (int)n; c++) {
    int ijk[3], b[3];
    cell_coords(g, c, ijk);
    for (int d = 0; d < 3; d++) b[d] = (int)((long long)ijk[d] * p[d] / g->cdim[d]);
    owner[c] = (b[0] * p[1] + b[1]) * p[2] + b[2];
  }
  return 0;
}

/* ---------------------------------------------------------------------- */
/* The METIS graph. */

/* The cell graph in METIS's CSR form: cell c's neighbours are
 * adjncy[xadj[c] .. xadj[c+1]-1], with weights adjwgt[] (NULL: all 1);
 * vwgt[c] is its weight. */
struct cell_graph {
  idx_t nvtxs;
  idx_t *xadj, *adjncy, *vwgt, *adjwgt;
};

static void graph_free(struct cell_graph *gr) {
  free(gr->xadj);
  free(gr->adjncy);
  free(gr->vwgt);
  free(gr->adjwgt);
  *gr = (struct cell_graph){0};
}

/* Whether w is a weight the API accepts. */
static int weight_ok(double w) { return isfinite(w) && w >= 0; }

/* out[i] = w[i] scaled so that the total is about WEIGHT_TOTAL, rounded,
 * and at least 1 (all 1 when every weight is 0).  Each out[i] <= w[i]*s + 1,
 * so the sum stays below WEIGHT_TOTAL + count. */
static void scale_weights(const double *w, size_t count, idx_t *out) {
  double total = 0;
  for (size_t i = 0; i < count; i++) total += w[i];
  const double s = total > 0 ? WEIGHT_TOTAL / total : 0;
  for (size_t i = 0; i < count; i++) {
    const long long r = llround(w[i] * s);
    out[i] = (idx_t)(r < 1 ? 1 : r);
  }
}

/* Appends neighbour nb of the current cell (whose list starts at
 * adjncy[start] and has *deg entries) with weight w, or adds w to nb's
 * entry when another offset already reached it (a periodic axis of 1 or 2
 * cells). */
static void add_edge(idx_t *adjncy, double *wsum, idx_t start, idx_t *deg, int nb,
                     double w) {
  for (idx_t e = start; e < start + *deg; e++)
    if (adjncy[e] == nb) {
      if (wsum) wsum[e] += w;
      return;
    }
  adjncy[start + *deg] = nb;
  if (wsum) wsum[start + *deg] = w;
  (*deg)++;
}

/* Builds the CSR graph of n cells from the API's weights (checked here);
 * 0, or -1 with err (gr is then empty). */
static int graph_build(const struct partition_grid *g, int n, const double *vertex_weight,
                       const double *edge_weight, struct cell_graph *gr,
                       struct sph_error *err) {
  *gr = (struct cell_graph){0};
  if ((long long)n * PARTITION_NEIGHBOURS > MAX_ENTRIES)
    return sph_fail(err, "partition: a grid of %d cells is too large for METIS's "
                    "integer weights", n);
  if (vertex_weight)
    for (int c = 0; c < n; c++)
      if (!weight_ok(vertex_weight[c]))
        return sph_fail(err, "partition: cell %d has weight %g (must be finite and >= 0)",
                        c, vertex_weight[c]);

  const size_t cap = (size_t)n * PARTITION_NEIGHBOURS;
  double *wsum = NULL;
  double *ones = NULL;
  gr->nvtxs = n;
  gr->xadj = malloc((size_t)(n + 1) * sizeof *gr->xadj);
  gr->adjncy = malloc(cap * sizeof *gr->adjncy);
  gr->vwgt = malloc((size_t)n * sizeof *gr->vwgt);
  if (edge_weight) {
    gr->adjwgt = malloc(cap * sizeof *gr->adjwgt);
    wsum = malloc(cap * sizeof *wsum);
  }
  if (!vertex_weight) ones = malloc((size_t)n * sizeof *ones);
  if (!gr->xadj || !gr->adjncy || !gr->vwgt || (edge_weight && (!gr->adjwgt || !wsum)) ||
      (!vertex_weight && !ones))
    goto out_of_memory;

  gr->xadj[0] = 0;
  for (int c = 0; c < n; c++) {
    int ijk[3];
    cell_coords(g, c, ijk);
    const idx_t start = gr->xadj[c];
    idx_t deg = 0;
    for (int a = -1; a <= 1; a++)
      for (int b = -1; b <= 1; b++)
        for (int k = -1; k <= 1; k++) {
          const int o[3] = {a, b, k};
          const int slot = partition_neighbour_index(o);
          if (slot < 0) continue; /* the cell itself */
          const int nb = neighbour_cell(g, ijk, o);
          if (nb < 0 || nb == c) continue; /* open edge, or wrapped onto itself */
          double w = 0;
          if (edge_weight) {
            const double there = edge_weight[(size_t)c * PARTITION_NEIGHBOURS + slot];
            const double back =
                edge_weight[(size_t)nb * PARTITION_NEIGHBOURS + (PARTITION_NEIGHBOURS - 1 - slot)];
            if (!weight_ok(there) || !weight_ok(back)) {
              const int bad_there = !weight_ok(there);
              sph_fail(err, "partition: edge weight of cell %d, neighbour slot %d is %g "
                       "(must be finite and >= 0)", bad_there ? c : nb,
                       bad_there ? slot : PARTITION_NEIGHBOURS - 1 - slot,
                       bad_there ? there : back);
              goto fail;
            }
            /* Both directions, so that the stored graph is symmetric
             * whatever each side's estimate. */
            w = there + back;
          }
          add_edge(gr->adjncy, wsum, start, &deg, nb, w);
        }
    gr->xadj[c + 1] = start + deg;
  }

  if (vertex_weight) {
    scale_weights(vertex_weight, (size_t)n, gr->vwgt);
  } else {
    for (int c = 0; c < n; c++) ones[c] = 1;
    scale_weights(ones, (size_t)n, gr->vwgt);
  }
  if (edge_weight) scale_weights(wsum, (size_t)gr->xadj[n], gr->adjwgt);
  free(wsum);
  free(ones);
  return 0;

out_of_memory:
  sph_fail(err, "partition: out of memory for the graph of %d cells", n);
fail:
  free(wsum);
  free(ones);
  graph_free(gr);
  return -1;
}

/* Gives every empty part one cell: from the heaviest part (by the graph's
 * weights, which METIS balanced) that has at least two, the cell whose
 * weight is nearest half that part's load, which best splits it.  One
 * exists while a part is empty, since nr_ranks <= cells.  Cells taken need
 * not touch the rest of their new part (METIS's parts need not be
 * contiguous either). */
static int fill_empty_parts(const struct cell_graph *gr, int nr_ranks, idx_t *part) {
  long long *load = calloc((size_t)nr_ranks, sizeof *load);
  int *count = calloc((size_t)nr_ranks, sizeof *count);
  if (!load || !count) {
    free(load);
    free(count);
    return -1;
  }
  for (idx_t c = 0; c < gr->nvtxs; c++) {
    load[part[c]] += gr->vwgt[c];
    count[part[c]]++;
  }
  for (int p = 0; p < nr_ranks; p++) {
    if (count[p]) continue;
    int h = -1;
    for (int q = 0; q < nr_ranks; q++)
      if (count[q] >= 2 && (h < 0 || load[q] > load[h])) h = q;
    idx_t best = -1;
    long long best_gap = LLONG_MAX;
    for (idx_t c = 0; c < gr->nvtxs; c++) {
      if (part[c] != h) continue;
      const long long gap = llabs(2 * (long long)gr->vwgt[c] - load[h]);
      if (gap < best_gap) best_gap = gap, best = c;
    }
    part[best] = p;
    load[h] -= gr->vwgt[best], load[p] += gr->vwgt[best];
    count[h]--, count[p]++;
  }
  free(load);
  free(count);
  return 0;
}

static const char *metis_status(int status) {
  switch (status) {
  case METIS_ERROR_INPUT: return "bad input";
  case METIS_ERROR_MEMORY: return "out of memory";
  default: return "error";
  }
}

int partition_by_metis(const struct partition_grid *g, int nr_ranks,
                       const double *vertex_weight, const double *edge_weight,
                       int *owner, struct sph_error *err) {
  const long long n = checked_cells(g, nr_ranks, owner, err);
  if (n < 0) return -1;
  if (nr_ranks == 1) {
    for (long long c = 0; c < n; c++) owner[c] = 0;
    return 0;
  }

  struct cell_graph gr;
  if (graph_build(g, (int)n, vertex_weight, edge_weight, &gr, err)) return -1;
  idx_t *part = malloc((size_t)n * sizeof *part);
  if (!part) {
    graph_free(&gr);
    return sph_fail(err, "partition: out of memory for %lld cells", n);
  }

  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_OBJTYPE] = METIS_OBJTYPE_CUT;
  options[METIS_OPTION_NUMBERING] = 0;
  options[METIS_OPTION_CONTIG] = 0;
  options[METIS_OPTION_SEED] = 0; /* the same owners on every rank and run */
  /* The heaviest part <= 1.02 x the mean.  METIS bounds only the heaviest,
   * while partition_balance (and SWIFT's minfrac) is the lightest over the
   * heaviest: at METIS's default 1.03 the lightest of 3 ranks on a uniform
   * 12^3 grid came out at 0.944 of the heaviest, at 1.02 at 0.964, for a
   * cut 2% larger. */
  options[METIS_OPTION_UFACTOR] = 20;
  idx_t ncon = 1, nparts = nr_ranks, edgecut = 0;
  const int status = METIS_PartGraphKway(&gr.nvtxs, &ncon, gr.xadj, gr.adjncy, gr.vwgt,
                                         NULL, gr.adjwgt, &nparts, NULL, NULL, options,
                                         &edgecut, part);
  int rc = 0;
  if (status != METIS_OK) {
    rc = sph_fail(err, "partition: METIS_PartGraphKway failed (%s) on %lld cells, %d ranks",
                  metis_status(status), n, nr_ranks);
  } else {
    for (long long c = 0; c < n && !rc; c++)
      if (part[c] < 0 || part[c] >= nr_ranks)
        rc = sph_fail(err, "partition: METIS put cell %lld in part %lld of %d", c,
                      (long long)part[c], nr_ranks);
    if (!rc && fill_empty_parts(&gr, nr_ranks, part))
      rc = sph_fail(err, "partition: out of memory for %d ranks", nr_ranks);
    if (!rc)
      for (long long c = 0; c < n; c++) owner[c] = (int)part[c];
  }
  free(part);
  graph_free(&gr);
  return rc;
}

/* ---------------------------------------------------------------------- */

double partition_balance(int nr_cells, int nr_ranks, const int *owner,
                         const double *weight, double *load) {
  if (nr_cells < 0 || nr_ranks < 1 || (nr_cells > 0 && !owner)) return -1;
  double *sum = load ? load : malloc((size_t)nr_ranks * sizeof *sum);
  if (!sum) return -1;
  for (int r = 0; r < nr_ranks; r++) sum[r] = 0;
  double result = 0;
  for (int c = 0; c < nr_cells; c++) {
    if (owner[c] < 0 || owner[c] >= nr_ranks) {
      result = -1;
      break;
    }
    sum[owner[c]] += weight ? weight[c] : 1;
  }
  if (result == 0) {
    double lo = sum[0], hi = sum[0];
    for (int r = 1; r < nr_ranks; r++) {
      if (sum[r] < lo) lo = sum[r];
      if (sum[r] > hi) hi = sum[r];
    }
    result = hi > 0 ? lo / hi : 1;
  }
  if (!load) free(sum);
  return result;
}
