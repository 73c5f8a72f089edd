/* test_partition.c - checks the domain decomposition of domain/partition.h.
 *
 * The neighbour slots; the block grid (valid owners, one box per rank,
 * widths within one cell, the most cubic factors, its errors); the cell
 * graph handed to METIS (symmetric, no self loops or duplicates, the same
 * neighbours as an independent enumeration, both directions' weights
 * summed, scaled totals in range); METIS's partitions (balance on uniform
 * and clustered weights, reproducibility, a cut far below a random
 * assignment's, edge weights steering the cut, every rank owning a cell,
 * one rank, bad input); and partition_balance on hand-made cases.
 *
 * partition.c is compiled into this file, so that its static graph builder
 * and empty-part repair can be checked directly; the linker then takes no
 * partition.o from swiftsph_core (nothing else the test links refers to
 * it).  Each failure prints one line; any failure makes the exit status 1. */
#include "domain/partition.c"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check_support.h"

/* Counts a failure unless value >= bound (a NaN fails); prints both. */
static void check_above(const char *what, double value, double bound) {
  const int ok = value >= bound;
  printf("%-58s %.3e  (bound %.3e) %s\n", what, value, bound, ok ? "ok" : "FAIL");
  if (!ok) check_failures++;
}

static int nr_cells(const struct partition_grid *g) {
  return g->cdim[0] * g->cdim[1] * g->cdim[2];
}

/* The test's own neighbour rule (not partition.c's): the cell at offset
 * (a, b, k) from cell c, wrapped when periodic, -1 outside an open box. */
static int ref_neighbour(const struct partition_grid *g, int c, int a, int b, int k) {
  int x[3] = {c / (g->cdim[1] * g->cdim[2]), (c / g->cdim[2]) % g->cdim[1],
              c % g->cdim[2]};
  const int o[3] = {a, b, k};
  for (int d = 0; d < 3; d++) {
    x[d] += o[d];
    if (g->periodic) x[d] = ((x[d] % g->cdim[d]) + g->cdim[d]) % g->cdim[d];
    else if (x[d] < 0 || x[d] >= g->cdim[d]) return -1;
  }
  return (x[0] * g->cdim[1] + x[1]) * g->cdim[2] + x[2];
}

/* The summed weight of the neighbour pairs (distinct cells) with different
 * owners, each pair once; w(c, slot) NULL: every pair weighs 1.  Only for
 * grids with >= 3 cells on each periodic axis, where each offset reaches a
 * different cell. */
static double edge_cut(const struct partition_grid *g, const int *owner,
                       const double *edge_weight) {
  double cut = 0;
  for (int c = 0; c < nr_cells(g); c++)
    for (int a = -1; a <= 1; a++)
      for (int b = -1; b <= 1; b++)
        for (int k = -1; k <= 1; k++) {
          const int o[3] = {a, b, k};
          const int slot = partition_neighbour_index(o);
          const int nb = ref_neighbour(g, c, a, b, k);
          if (slot < 0 || nb < 0 || owner[nb] == owner[c]) continue;
          /* A pair's weight is the sum of its two directions' (as in
           * partition.h); it is met from both of its cells, so each
           * meeting counts half. */
          cut += 0.5 * (edge_weight ? edge_weight[c * 26 + slot] + edge_weight[nb * 26 + 25 - slot]
                                    : 1.0);
        }
  return cut;
}

/* Every owner in 0..nr_ranks-1 and every rank owning a cell. */
static int owners_valid(int n, int nr_ranks, const int *owner) {
  int *count = calloc((size_t)nr_ranks, sizeof *count);
  int ok = count != NULL;
  for (int c = 0; ok && c < n; c++) {
    if (owner[c] < 0 || owner[c] >= nr_ranks) ok = 0;
    else count[owner[c]]++;
  }
  for (int r = 0; ok && r < nr_ranks; r++)
    if (!count[r]) ok = 0;
  free(count);
  return ok;
}

/* ---------------------------------------------------------------------- */

static void test_neighbour_index(void) {
  int seen[26] = {0}, ok = 1;
  for (int a = -1; a <= 1; a++)
    for (int b = -1; b <= 1; b++)
      for (int k = -1; k <= 1; k++) {
        const int o[3] = {a, b, k}, m[3] = {-a, -b, -k};
        const int n = partition_neighbour_index(o);
        if (!a && !b && !k) {
          ok &= n == -1;
          continue;
        }
        if (n < 0 || n > 25) {
          ok = 0;
          continue;
        }
        seen[n]++;
        ok &= partition_neighbour_index(m) == 25 - n;
        ok &= n == (a + 1) * 9 + (b + 1) * 3 + (k + 1) - (n >= 13);
      }
  for (int n = 0; n < 26; n++) ok &= seen[n] == 1;
  const int far[3] = {2, 0, 0};
  ok &= partition_neighbour_index(far) == -1;
  check_true(ok, "neighbour slots: 26 distinct in 0..25, -o at 25-n, (0,0,0) -1");
}

/* The bounding box of each rank's cells; 1 when each rank's cells fill
 * their box exactly (one rectangular block, hence connected). */
static int rank_boxes(const struct partition_grid *g, int nr_ranks, const int *owner,
                      int (*ext)[3], int *count) {
  int lo[64][3], hi[64][3];
  for (int r = 0; r < nr_ranks; r++) {
    count[r] = 0;
    for (int d = 0; d < 3; d++) lo[r][d] = INT_MAX, hi[r][d] = -1;
  }
  for (int c = 0; c < nr_cells(g); c++) {
    const int r = owner[c];
    const int x[3] = {c / (g->cdim[1] * g->cdim[2]), (c / g->cdim[2]) % g->cdim[1],
                      c % g->cdim[2]};
    count[r]++;
    for (int d = 0; d < 3; d++) {
      if (x[d] < lo[r][d]) lo[r][d] = x[d];
      if (x[d] > hi[r][d]) hi[r][d] = x[d];
    }
  }
  int ok = 1;
  for (int r = 0; r < nr_ranks; r++) {
    for (int d = 0; d < 3; d++) ext[r][d] = hi[r][d] - lo[r][d] + 1;
    ok &= count[r] == ext[r][0] * ext[r][1] * ext[r][2];
  }
  return ok;
}

static int cmp_int(const void *a, const void *b) {
  return *(const int *)a - *(const int *)b;
}

/* A grid decomposition of g on nr ranks: valid, one box per rank, widths
 * per axis within one cell (floor/ceil of side / factor), max/min cell
 * count <= max_ratio, and (when want is not NULL) every box's sorted
 * extents equal to want (the most cubic blocks). */
static void check_grid_case(const struct partition_grid *g, int nr, double max_ratio,
                            const int want[3]) {
  char what[128];
  const int n = nr_cells(g);
  int *owner = malloc((size_t)n * sizeof *owner);
  struct sph_error err = {""};
  snprintf(what, sizeof what, "grid %dx%dx%d on %d ranks", g->cdim[0], g->cdim[1],
           g->cdim[2], nr);
  if (partition_by_grid(g, nr, NULL, owner, &err)) {
    printf("FAIL %s: %s\n", what, err.msg);
    check_failures++;
    free(owner);
    return;
  }
  if (!owners_valid(n, nr, owner)) {
    printf("FAIL %s: an owner out of range or a rank without cells\n", what);
    check_failures++;
    free(owner);
    return;
  }
  int ext[64][3], count[64];
  char line[256];
  snprintf(line, sizeof line, "%s: each rank one box (block)", what);
  check_true(rank_boxes(g, nr, owner, ext, count), line);
  int ok = 1;
  for (int d = 0; d < 3; d++) {
    int emin = INT_MAX, emax = 0;
    for (int r = 0; r < nr; r++) {
      if (ext[r][d] < emin) emin = ext[r][d];
      if (ext[r][d] > emax) emax = ext[r][d];
    }
    ok &= emax - emin <= 1;
  }
  snprintf(line, sizeof line, "%s: widths within one cell per axis", what);
  check_true(ok, line);
  int cmin = INT_MAX, cmax = 0;
  for (int r = 0; r < nr; r++) {
    if (count[r] < cmin) cmin = count[r];
    if (count[r] > cmax) cmax = count[r];
  }
  snprintf(line, sizeof line, "%s: max/min cells", what);
  check_below(line, (double)cmax / cmin, max_ratio);
  if (want) {
    ok = 1;
    for (int r = 0; r < nr; r++) {
      int e[3] = {ext[r][0], ext[r][1], ext[r][2]};
      qsort(e, 3, sizeof e[0], cmp_int);
      ok &= e[0] == want[0] && e[1] == want[1] && e[2] == want[2];
    }
    snprintf(line, sizeof line, "%s: blocks %dx%dx%d (most cubic)", what, want[0],
             want[1], want[2]);
    check_true(ok, line);
  }
  free(owner);
}

static void test_grid(void) {
  const struct partition_grid g8 = {{8, 8, 8}, 1};
  /* The bound on max/min is the block rounding on 8 cells: 8 = 4+4 and
   * 8 = 2+2+2+2 split evenly, 8 on 3 is 3+3+2, so 3 and 6 ranks (1x2x3)
   * have 3/2 and the rest are exact.  want: the most cubic blocks
   * (sorted), which a factorisation that ignored the shape (e.g. 4 ranks
   * as 1x1x4 slabs of 8x8x2) would miss. */
  const int ranks[6] = {1, 2, 3, 4, 6, 8};
  const double ratio[6] = {1, 1, 1.5, 1, 1.5, 1};
  const int want[6][3] = {{8, 8, 8}, {4, 8, 8}, {3, 8, 8}, {4, 4, 8}, {3, 4, 8}, {4, 4, 4}};
  for (int i = 0; i < 6; i++) {
    /* 3 ranks on 8: widths 3, 3 and 2, so no single extent triple. */
    check_grid_case(&g8, ranks[i], ratio[i], ranks[i] == 3 || ranks[i] == 6 ? NULL : want[i]);
  }
  /* An elongated grid: 4 ranks cut only the long axis (blocks 2x2x4, the
   * least surface), and each p_d <= cdim[d] holds on thin axes. */
  const struct partition_grid thin = {{2, 2, 16}, 0};
  check_grid_case(&thin, 4, 1, (const int[3]){2, 2, 4});
  const struct partition_grid line = {{1, 1, 3}, 1};
  check_grid_case(&line, 3, 1, (const int[3]){1, 1, 1});
  /* 10 cells on 4 ranks: widths 2 and 3 (max/min 1.5); blocks of the
   * ceiling, 3+3+3+1, would break "within one cell". */
  const struct partition_grid ten = {{10, 1, 1}, 0};
  check_grid_case(&ten, 4, 1.5, NULL);

  /* Errors: more ranks than cells; a prime above every side; no ranks;
   * a bad side.  owner must stay untouched. */
  const struct partition_grid g3 = {{3, 3, 3}, 1}, g4 = {{4, 4, 4}, 1},
                              bad = {{4, 0, 4}, 1};
  int owner[64];
  struct {
    const struct partition_grid *g;
    int nr;
    const char *what;
  } cases[] = {{&g3, 1000, "grid: 1000 ranks on 3x3x3 fail"},
               {&g4, 7, "grid: 7 ranks on 4x4x4 (no factors) fail"},
               {&g4, 0, "grid: 0 ranks fail"},
               {&bad, 2, "grid: a side of 0 cells fails"},
               {NULL, 2, "grid: no grid fails"}};
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    struct sph_error err = {""};
    for (int c = 0; c < 64; c++) owner[c] = -7;
    const int rc = partition_by_grid(cases[i].g, cases[i].nr, NULL, owner, &err);
    int untouched = 1;
    for (int c = 0; c < 64; c++) untouched &= owner[c] == -7;
    check_true(rc == -1 && err.msg[0] && untouched, cases[i].what);
    if (rc == -1) printf("  (message: %s)\n", err.msg);
  }
}

/* ---------------------------------------------------------------------- */
/* The cell graph. */

/* The graph of g (weights 1, edge weights all 1 when with_edges) against
 * the test's own neighbour sets: no self loops or duplicates, the same
 * neighbours, symmetric with equal weights both ways, and degree
 * (every cell's) when degree >= 0. */
static void check_graph(const struct partition_grid *g, int with_edges, int degree,
                        const char *what) {
  const int n = nr_cells(g);
  if (n < 1 || n > 4096) return; /* the test's grids are small */
  double *ew = NULL;
  if (with_edges) {
    ew = malloc((size_t)n * 26 * sizeof *ew);
    if (!ew) return;
    for (int i = 0; i < n * 26; i++) ew[i] = 1;
  }
  struct cell_graph gr;
  struct sph_error err = {""};
  if (graph_build(g, n, NULL, ew, &gr, &err)) {
    printf("FAIL %s: %s\n", what, err.msg);
    check_failures++;
    free(ew);
    return;
  }
  int *mark = calloc((size_t)n, sizeof *mark);
  int ok = gr.xadj[0] == 0, self = 0, dup = 0, differ = 0, asym = 0, deg = 0;
  for (int c = 0; c < n; c++) {
    /* The reference set, marked c+1. */
    int ref = 0;
    for (int a = -1; a <= 1; a++)
      for (int b = -1; b <= 1; b++)
        for (int k = -1; k <= 1; k++) {
          const int nb = ref_neighbour(g, c, a, b, k);
          if (nb >= 0 && nb != c && mark[nb] != c + 1) mark[nb] = c + 1, ref++;
        }
    const int len = (int)(gr.xadj[c + 1] - gr.xadj[c]);
    if (len != ref) differ++;
    if (degree >= 0 && len != degree) deg++;
    for (idx_t e = gr.xadj[c]; e < gr.xadj[c + 1]; e++) {
      const idx_t v = gr.adjncy[e];
      if (v == c) self++;
      if (v < 0 || v >= n || mark[v] != c + 1) differ++;
      for (idx_t f = gr.xadj[c]; f < e; f++)
        if (gr.adjncy[f] == v) dup++;
      /* The reverse entry, with the same weight. */
      int back = 0;
      if (v >= 0 && v < n)
        for (idx_t f = gr.xadj[v]; f < gr.xadj[v + 1]; f++)
          if (gr.adjncy[f] == c && (!gr.adjwgt || gr.adjwgt[f] == gr.adjwgt[e])) back = 1;
      if (!back) asym++;
    }
  }
  char line[256];
  snprintf(line, sizeof line, "%s: no self loops (%d)", what, self);
  check_true(ok && !self, line);
  snprintf(line, sizeof line, "%s: no duplicate edges (%d)", what, dup);
  check_true(!dup, line);
  snprintf(line, sizeof line, "%s: the reference neighbours (%d differ)", what, differ);
  check_true(!differ, line);
  snprintf(line, sizeof line, "%s: symmetric, same weight both ways (%d)", what, asym);
  check_true(!asym, line);
  if (degree >= 0) {
    snprintf(line, sizeof line, "%s: every degree %d (%d not)", what, degree, deg);
    check_true(!deg, line);
  }
  free(mark);
  free(ew);
  graph_free(&gr);
}

static void test_graph(void) {
  check_graph(&(struct partition_grid){{3, 3, 3}, 1}, 1, 26, "graph 3^3 periodic");
  check_graph(&(struct partition_grid){{4, 5, 6}, 1}, 0, 26, "graph 4x5x6 periodic");
  check_graph(&(struct partition_grid){{3, 3, 3}, 0}, 1, -1, "graph 3^3 open");
  /* Periodic axes of 2 cells: -1 and +1 reach the same cell, 7 distinct
   * neighbours; with an axis of 1 every offset along it wraps onto the
   * cell's own column: 1x2x3 has 2*3-1 = 5. */
  check_graph(&(struct partition_grid){{2, 2, 2}, 1}, 1, 7, "graph 2^3 periodic");
  check_graph(&(struct partition_grid){{1, 2, 3}, 1}, 1, 5, "graph 1x2x3 periodic");
  check_graph(&(struct partition_grid){{1, 1, 1}, 1}, 1, 0, "graph 1^3 periodic");

  /* Degrees of an open 3^3: corner 7, edge 11, face 17, centre 26. */
  {
    const struct partition_grid g = {{3, 3, 3}, 0};
    struct cell_graph gr;
    graph_build(&g, 27, NULL, NULL, &gr, NULL);
    check_true(gr.xadj[1] - gr.xadj[0] == 7 && gr.xadj[2] - gr.xadj[1] == 11 &&
                   gr.xadj[5] - gr.xadj[4] == 17 && gr.xadj[14] - gr.xadj[13] == 26 &&
                   !gr.adjwgt,
               "graph 3^3 open: degrees 7/11/17/26, no edge weights when NULL");
    graph_free(&gr);
  }

  /* The two directions summed: on 4^3 periodic, pure-x pairs carry 1 one
   * way and 3 the other, every other pair 2 both ways, so every pair sums
   * to 4 and all scaled weights are equal (the larger direction, or their
   * mean over a merged count, would make the x pairs differ). */
  {
    const struct partition_grid g = {{4, 4, 4}, 1};
    const int xm = partition_neighbour_index((const int[3]){-1, 0, 0});
    const int xp = partition_neighbour_index((const int[3]){1, 0, 0});
    static double ew[64 * 26];
    for (int c = 0; c < 64; c++)
      for (int sl = 0; sl < 26; sl++) ew[c * 26 + sl] = sl == xm ? 1 : sl == xp ? 3 : 2;
    struct cell_graph gr;
    int equal = !graph_build(&g, 64, NULL, ew, &gr, NULL);
    for (idx_t e = 0; equal && e < gr.xadj[64]; e++) equal = gr.adjwgt[e] == gr.adjwgt[0];
    if (gr.xadj) graph_free(&gr);
    check_true(equal, "graph 4^3: unequal directions summed (1+3 == 2+2)");
  }

  /* Weights summed: on 2x3x3 periodic with every directed weight 1, a
   * neighbour across x is reached by both x offsets from each side (raw
   * 4), one in the same x plane once from each side (raw 2): after
   * scaling the ratio is 2 to rounding (weights ~1e5, so ~1e-5). */
  {
    const struct partition_grid g = {{2, 3, 3}, 1};
    const int n = 18;
    double ew[18 * 26], vw[18];
    for (int i = 0; i < n * 26; i++) ew[i] = 1;
    for (int c = 0; c < n; c++) vw[c] = c == 5 ? 0 : 1e-3 * c;
    struct cell_graph gr;
    struct sph_error err = {""};
    const int rc = graph_build(&g, n, vw, ew, &gr, &err);
    double across = 0, within = 0, wmax = 0;
    long long vtot = 0, etot = 0;
    int vmin = INT_MAX, emin = INT_MAX;
    if (!rc) {
      for (idx_t e = gr.xadj[0]; e < gr.xadj[1]; e++) {
        const double w = (double)gr.adjwgt[e];
        if (gr.adjncy[e] >= 9) across = w; /* the other x plane */
        else within = w;
        if (w > wmax) wmax = w;
      }
      for (int c = 0; c < n; c++) {
        vtot += gr.vwgt[c];
        if (gr.vwgt[c] < vmin) vmin = (int)gr.vwgt[c];
      }
      for (idx_t e = 0; e < gr.xadj[n]; e++) {
        etot += gr.adjwgt[e];
        if (gr.adjwgt[e] < emin) emin = (int)gr.adjwgt[e];
      }
      graph_free(&gr);
    }
    check_true(!rc, "graph 2x3x3: built");
    check_below("graph 2x3x3: |across/within - 2| (merged offsets summed)",
                fabs(across / within - 2), 1e-4);
    /* Cell 0 weighs 0 and cell 5 weighs 0: each still >= 1. */
    check_true(vmin >= 1 && emin >= 1, "graph 2x3x3: every scaled weight >= 1");
    /* The totals METIS sums must stay below 2^30 (2^29 by design). */
    check_below("graph 2x3x3: scaled vertex total / 2^30", vtot / 1073741824.0, 0.5);
    check_below("graph 2x3x3: scaled edge total / 2^30", etot / 1073741824.0, 0.5);
    check_above("graph 2x3x3: scaled vertex total / 2^28 (resolution kept)",
                vtot / 268435456.0, 0.99);
  }
}

/* ---------------------------------------------------------------------- */
/* METIS. */

/* Runs partition_by_metis; fills owner; prints and counts a failure. */
static int run_metis(const struct partition_grid *g, int nr, const double *vw,
                     const double *ew, int *owner, const char *what) {
  struct sph_error err = {""};
  if (partition_by_metis(g, nr, vw, ew, owner, &err)) {
    printf("FAIL %s: %s\n", what, err.msg);
    check_failures++;
    return -1;
  }
  if (!owners_valid(nr_cells(g), nr, owner)) {
    printf("FAIL %s: an owner out of range or a rank without cells\n", what);
    check_failures++;
    return -1;
  }
  return 0;
}

/* Uniform and clustered weights on 12^3 periodic, 2 to 4 ranks: balance,
 * reproducibility and the cut against a random assignment. */
static void test_metis_balance(void) {
  const struct partition_grid g = {{12, 12, 12}, 1};
  const int n = nr_cells(&g);
  double *uniform = malloc((size_t)n * sizeof *uniform);
  double *clump = malloc((size_t)n * sizeof *clump);
  int *owner = malloc((size_t)n * sizeof *owner);
  int *again = malloc((size_t)n * sizeof *again);
  int *random = malloc((size_t)n * sizeof *random);
  /* An over-dense clump (a collapsing halo) around cell (3, 7, 5): weight
   * 1 + 1000 exp(-r^2 / (2 * 2^2)), r the periodic distance in cells.  The
   * heaviest cell (1001) is ~3% of a quarter of the total (~1.3e5), so
   * a balance of 0.9 can be reached with whole cells on 4 ranks. */
  const int centre[3] = {3, 7, 5};
  for (int c = 0; c < n; c++) {
    const int x[3] = {c / 144, (c / 12) % 12, c % 12};
    double r2 = 0;
    for (int d = 0; d < 3; d++) {
      int dx = abs(x[d] - centre[d]);
      if (dx > 6) dx = 12 - dx;
      r2 += dx * dx;
    }
    uniform[c] = 1;
    clump[c] = 1 + 1000 * exp(-r2 / (2 * 2.0 * 2.0));
  }
  for (int nr = 2; nr <= 4; nr++) {
    char what[128];
    /* Uniform: 1728 equal cells; METIS is asked for <= 1.02 x the mean on
     * the heaviest rank (measured balance 1.00, 0.964, 0.964 for 2, 3, 4
     * ranks; at 1.03 it was 0.944 for 3).  0.95 catches a partitioner
     * that gives up balance for cut (or METIS's default 1.03). */
    snprintf(what, sizeof what, "metis 12^3 uniform, %d ranks", nr);
    if (!run_metis(&g, nr, uniform, NULL, owner, what)) {
      char line[256];
      snprintf(line, sizeof line, "%s: balance", what);
      check_above(line, partition_balance(n, nr, owner, uniform, NULL), 0.95);
      /* A random assignment cuts (1 - 1/nr) of the 22464 pairs; a good
       * partition cuts a few planes' worth (2 planes of 144 cells x 9 pairs
       * for 2 slabs = 2592, 12%; measured ratios 0.23-0.30).  Half the
       * random cut is a loose bound that only a partition with no locality
       * fails. */
      srand(12345u + (unsigned)nr);
      for (int c = 0; c < n; c++) random[c] = rand() % nr;
      const double cut = edge_cut(&g, owner, NULL), rcut = edge_cut(&g, random, NULL);
      printf("  cut %.0f, random assignment %.0f\n", cut, rcut);
      snprintf(line, sizeof line, "%s: cut / random cut", what);
      check_below(line, cut / rcut, 0.5);
    }
    /* Clustered: SWIFT's default DomainDecomposition:minfrac is 0.9 (a
     * repartition is refused below it), so METIS must reach it. */
    snprintf(what, sizeof what, "metis 12^3 clump, %d ranks", nr);
    if (!run_metis(&g, nr, clump, NULL, owner, what)) {
      char line[256];
      double load[4];
      const double bal = partition_balance(n, nr, owner, clump, load);
      snprintf(line, sizeof line, "%s: balance (SWIFT minfrac 0.9)", what);
      check_above(line, bal, 0.9);
      /* Reproducible: the same seed, the same owners. */
      if (!run_metis(&g, nr, clump, NULL, again, what)) {
        snprintf(line, sizeof line, "%s: two calls give the same owners", what);
        check_true(!memcmp(owner, again, (size_t)n * sizeof *owner), line);
      }
      srand(777u + (unsigned)nr);
      for (int c = 0; c < n; c++) random[c] = rand() % nr;
      snprintf(line, sizeof line, "%s: cut / random cut", what);
      check_below(line, edge_cut(&g, owner, NULL) / edge_cut(&g, random, NULL), 0.5);
    }
  }
  free(uniform);
  free(clump);
  free(owner);
  free(again);
  free(random);
}

/* Edge weights: heavy pure-y pairs make METIS cut across x or z, and
 * weights given on one side only give the same owners as the same sums
 * split over both sides. */
static void test_metis_edges(void) {
  const struct partition_grid g = {{8, 8, 8}, 0};
  const int n = nr_cells(&g);
  const int ym = partition_neighbour_index((const int[3]){0, -1, 0});
  const int yp = partition_neighbour_index((const int[3]){0, 1, 0});
  double *sym = malloc((size_t)n * 26 * sizeof *sym);
  double *one = malloc((size_t)n * 26 * sizeof *one);
  double *yonly = malloc((size_t)n * 26 * sizeof *yonly);
  int *owner = malloc((size_t)n * sizeof *owner), *owner1 = malloc((size_t)n * sizeof *owner1);
  for (int c = 0; c < n; c++)
    for (int s = 0; s < 26; s++) {
      const int pure_y = s == ym || s == yp;
      const double w = pure_y ? 1000 : 1;
      sym[c * 26 + s] = w / 2;
      one[c * 26 + s] = s < 13 ? w : 0; /* slot s < 13 has its reverse >= 13 */
      yonly[c * 26 + s] = pure_y ? 0.5 : 0; /* 1 per pure-y pair */
    }
  if (!run_metis(&g, 2, NULL, sym, owner, "metis 8^3 open, heavy y pairs") &&
      !run_metis(&g, 2, NULL, one, owner1, "metis 8^3 open, one-sided weights")) {
    /* A cut across y severs 64 pure-y pairs, across x or z none.  Without
     * edge weights METIS 5.1 cuts across y here (measured: 64), so this
     * fails if the weights are lost; a few strays are allowed. */
    const double ycut = edge_cut(&g, owner, yonly);
    check_below("metis heavy y pairs: pure-y pairs cut (y plane: 64)", ycut, 8);
    check_true(!memcmp(owner, owner1, (size_t)n * sizeof *owner),
               "metis one-sided edge weights == split weights (directions summed)");
  }
  free(sym);
  free(one);
  free(yonly);
  free(owner);
  free(owner1);
}

/* Tiny graphs, where METIS can leave a part empty: every rank still owns
 * a cell; the repair itself on a hand-made partition; one rank. */
static void test_metis_tiny(void) {
  int owner[27];
  const struct partition_grid open3 = {{3, 3, 3}, 0};
  double w[27];
  for (int c = 0; c < 27; c++) w[c] = 1;
  /* run_metis fails the test when a rank owns no cell. */
  run_metis(&open3, 4, w, NULL, owner, "metis 3^3 open, 4 ranks");
  run_metis(&open3, 27, w, NULL, owner, "metis 3^3 open, 27 ranks (one cell each)");
  /* All the weight in one cell: METIS (5.1, measured) puts all 27 cells
   * in one part and leaves the other three empty (the "Cannot bisect a
   * graph with 0 vertices" on stdout is METIS's), so this exercises the
   * repair through the API. */
  for (int c = 0; c < 27; c++) w[c] = c == 13 ? 1e9 : 0;
  run_metis(&open3, 4, w, NULL, owner, "metis 3^3 open, one heavy cell, 4 ranks");
  run_metis(&(struct partition_grid){{2, 2, 2}, 1}, 8, NULL, NULL, owner,
            "metis 2^3 periodic, 8 ranks");
  run_metis(&(struct partition_grid){{1, 1, 5}, 1}, 5, NULL, NULL, owner,
            "metis 1x1x5 periodic, 5 ranks");

  /* The repair: every cell in part 0 of 4 (weights 1..27 on 3^3); each
   * empty part takes the cell nearest half the heaviest part's load. */
  {
    struct cell_graph gr;
    double vw[27];
    for (int c = 0; c < 27; c++) vw[c] = c + 1;
    graph_build(&open3, 27, vw, NULL, &gr, NULL);
    idx_t part[27] = {0};
    int ok = !fill_empty_parts(&gr, 4, part);
    int own[27], count[4] = {0};
    for (int c = 0; c < 27; c++) own[c] = (int)part[c], count[part[c]]++;
    ok &= owners_valid(27, 4, own);
    /* Part 1 takes the cell of weight nearest 378/2 = 189 of total 378
     * (weights are 1..27): the heaviest, cell 26; parts 2 and 3 then
     * each take one more cell: 3 cells moved, 24 stay. */
    ok &= count[0] == 24 && part[26] == 1;
    check_true(ok, "metis repair: empty parts filled from the heaviest");
    graph_free(&gr);
  }

  /* One rank: all owners 0 without METIS. */
  for (int c = 0; c < 27; c++) owner[c] = 5;
  struct sph_error err = {""};
  int rc = partition_by_metis(&open3, 1, NULL, NULL, owner, &err), zeros = 1;
  for (int c = 0; c < 27; c++) zeros &= owner[c] == 0;
  check_true(rc == 0 && zeros, "metis 1 rank: every owner 0");
}

static void test_metis_errors(void) {
  const struct partition_grid g = {{3, 3, 3}, 1};
  double vw[27], neg[27], nan_w[27], ew[27 * 26];
  for (int c = 0; c < 27; c++) vw[c] = 1, neg[c] = c == 4 ? -1 : 1, nan_w[c] = c ? 1 : NAN;
  for (int i = 0; i < 27 * 26; i++) ew[i] = i == 100 ? -2 : 1;
  struct {
    const struct partition_grid *g;
    int nr;
    const double *vw, *ew;
    const char *what;
  } cases[] = {{&g, 0, vw, NULL, "metis: 0 ranks fail"},
               {&g, 28, vw, NULL, "metis: 28 ranks on 27 cells fail"},
               {&g, -3, vw, NULL, "metis: -3 ranks fail"},
               {&g, 2, neg, NULL, "metis: a negative cell weight fails"},
               {&g, 2, nan_w, NULL, "metis: a NaN cell weight fails"},
               {&g, 2, vw, ew, "metis: a negative edge weight fails"},
               {NULL, 2, vw, NULL, "metis: no grid fails"}};
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    int owner[27];
    for (int c = 0; c < 27; c++) owner[c] = -7;
    struct sph_error err = {""};
    const int rc = partition_by_metis(cases[i].g, cases[i].nr, cases[i].vw, cases[i].ew,
                                      owner, &err);
    int untouched = 1;
    for (int c = 0; c < 27; c++) untouched &= owner[c] == -7;
    check_true(rc == -1 && err.msg[0] && untouched, cases[i].what);
    if (rc == -1) printf("  (message: %s)\n", err.msg);
  }
}

/* ---------------------------------------------------------------------- */

static void test_balance(void) {
  /* Loads 1+2 = 3, 3+4 = 7, 5+0.5 = 5.5: balance 3/7. */
  const int owner[6] = {0, 0, 1, 1, 2, 2};
  const double w[6] = {1, 2, 3, 4, 5, 0.5};
  double load[3] = {-1, -1, -1};
  const double b = partition_balance(6, 3, owner, w, load);
  check_below("balance: |hand case - 3/7|", fabs(b - 3.0 / 7.0), 1e-15);
  check_true(load[0] == 3 && load[1] == 7 && load[2] == 5.5, "balance: loads 3, 7, 5.5");
  check_true(partition_balance(6, 3, owner, NULL, NULL) == 1,
             "balance: NULL weights count cells (2, 2, 2: 1)");
  /* A rank with nothing: balance 0. */
  const int skew[4] = {0, 0, 0, 1};
  check_true(partition_balance(4, 3, skew, NULL, NULL) == 0, "balance: an empty rank gives 0");
  const double zero[6] = {0};
  check_true(partition_balance(6, 3, owner, zero, NULL) == 1, "balance: all weight 0 gives 1");
  const int bad[6] = {0, 1, 2, 3, 0, 1};
  check_true(partition_balance(6, 3, bad, w, NULL) == -1 &&
                 partition_balance(6, 0, owner, w, NULL) == -1,
             "balance: owner out of range or no ranks gives -1");
}

int main(void) {
  test_neighbour_index();
  test_grid();
  test_graph();
  test_metis_balance();
  test_metis_edges();
  test_metis_tiny();
  test_metis_errors();
  test_balance();
  if (check_failures) printf("%d check(s) failed\n", check_failures);
  return check_status();
}
