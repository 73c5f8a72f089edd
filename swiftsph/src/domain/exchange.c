/* exchange.c - the rebuild's side of the domains: the partition, the
 * particles' moves to their cells' owners and the proxies' copies.
 *
 * Both exchanges are one MPI_Alltoallv of struct part and one of struct
 * xpart, in the order of the sender's arrays.  The order matters for the
 * proxies: the owner of a cell and every rank that holds its copy build
 * the cell's octree from the same particles in the same order with the
 * same stable sorts (space.c), so the copy's tree and order are the
 * owner's, and a step's messages (proxy.c) are the cell's slice of
 * particles, copied as they are. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "domain/domain.h"
#include "domain/partition.h"
#include "gravity/gravity_tasks.h"
#include "space/space.h"

/* The words of a rank set per top cell. */
static int alloc_rank_sets(struct domain *d, int nr_top) {
  free(d->send_to);
  d->nr_words = (d->nr_ranks + 63) / 64;
  d->send_to = calloc((size_t)nr_top * d->nr_words, sizeof *d->send_to);
  return d->send_to ? 0 : -1;
}

static int same_grid(const struct domain *d, const struct space *s) {
  return d->owner && d->nr_owned == s->nr_top && d->cdim[0] == s->cdim[0] &&
         d->cdim[1] == s->cdim[1] && d->cdim[2] == s->cdim[2];
}

/* The top cell at offset off from (i, j, k), wrapped in a periodic box;
 * -1 outside an open one.  (The cells themselves do not exist yet.) */
static int neighbour_index(const struct space *s, int i, int j, int k,
                           const int off[3]) {
  int n[3] = {i + off[0], j + off[1], k + off[2]};
  for (int d = 0; d < 3; d++) {
    if (n[d] < 0 || n[d] >= s->cdim[d]) {
      if (!s->periodic) return -1;
      n[d] = (n[d] + s->cdim[d]) % s->cdim[d];
    }
  }
  return (n[0] * s->cdim[1] + n[1]) * s->cdim[2] + n[2];
}

/* Whether the partition's weights are the measured costs or particle
 * counts (initial_type or repartition_type), with edges or without. */
struct weights {
  const double *cells, *edges; /* NULL: all alike */
};

/* Edge weights from particle counts: the product of two neighbours'
 * counts, as their pair interactions go. */
static int count_edges(const struct space *s, const double *count, double **edge) {
  *edge = calloc((size_t)s->nr_top * PARTITION_NEIGHBOURS, sizeof **edge);
  if (!*edge) return -1;
  for (int c = 0; c < s->nr_top; c++) {
    const int n1 = s->cdim[1], n2 = s->cdim[2];
    const int i = c / (n1 * n2), j = (c / n2) % n1, k = c % n2;
    for (int o = 0; o < 27; o++) {
      const int off[3] = {o / 9 - 1, (o / 3) % 3 - 1, o % 3 - 1};
      const int slot = partition_neighbour_index(off);
      const int nb = slot < 0 ? -1 : neighbour_index(s, i, j, k, off);
      if (nb >= 0) (*edge)[c * PARTITION_NEIGHBOURS + slot] = count[c] * count[nb];
    }
  }
  return 0;
}

/* A partition of the grid into owner[], made on rank 0 and broadcast:
 * every rank must hold the same.  By the measured costs when
 * `by_costs` (and repartition_type wants them), else as initial_type
 * says; count[c]: the particles of top cell c over all ranks. */
static int make_partition(const struct domain *d, const struct space *s,
                          const double *count, int by_costs, int *owner,
                          struct sph_error *err) {
  int rc = 0;
  if (d->rank == 0) {
    const struct partition_grid g = {{s->cdim[0], s->cdim[1], s->cdim[2]},
                                     s->periodic};
    const enum domain_repartition r = d->repartition;
    double *edges = NULL;
    struct weights w = {count, NULL};
    if (by_costs && r != DOMAIN_REPARTITION_MEMORY) {
      w.cells = r == DOMAIN_REPARTITION_EDGECOSTS ? NULL : d->cell_cost;
      w.edges = r == DOMAIN_REPARTITION_TIMECOSTS ? NULL : d->pair_cost;
    } else if (!by_costs && d->initial == DOMAIN_INITIAL_REGION) {
      w.cells = NULL;
    } else if (!by_costs && d->initial == DOMAIN_INITIAL_EDGEMEMORY) {
      rc = count_edges(s, count, &edges);
      w.edges = edges;
    }
    if (rc) {
      rc = sph_fail(err, "out of memory for the partition's weights");
    } else if (!by_costs && d->initial == DOMAIN_INITIAL_GRID) {
      const int *blocks = d->initial_grid[0] ? d->initial_grid : NULL;
      rc = partition_by_grid(&g, d->nr_ranks, blocks, owner, err);
    } else {
      rc = partition_by_metis(&g, d->nr_ranks, w.cells, w.edges, owner, err);
    }
    free(edges);
  }
  if (domain_agree(d, rc, err)) return -1;
  MPI_Bcast(owner, s->nr_top, MPI_INT, 0, d->comm);
  return 0;
}

/* The partition of a rebuild that needs one: the pending repartition
 * when it was made for this grid, else a new one from the counts. */
static int partition(struct domain *d, const struct space *s,
                     const double *count, struct sph_error *err) {
  const int pending = d->pending_owner && same_grid(d, s);
  int *owner = pending ? d->pending_owner : malloc((size_t)s->nr_top * sizeof *owner);
  if (!owner) return sph_fail(err, "out of memory for the domain partition");
  if (!pending) {
    free(d->pending_owner);
    if (make_partition(d, s, count, d->repartition_due && same_grid(d, s), owner, err)) {
      free(owner);
      d->pending_owner = NULL;
      return -1;
    }
  }
  d->pending_owner = NULL;
  free(d->owner);
  d->owner = owner;
  d->nr_owned = s->nr_top;
  memcpy(d->cdim, s->cdim, sizeof d->cdim);
  d->repartition_due = 0;
  return 0;
}

int domain_plan_repartition(struct domain *d, const struct space *s,
                            struct sph_error *err) {
  free(d->pending_owner);
  d->pending_owner = NULL;
  if (d->repartition == DOMAIN_REPARTITION_MEMORY) return 1; /* counts: at the rebuild */
  int *owner = malloc((size_t)s->nr_top * sizeof *owner);
  if (domain_agree(d, owner ? 0 : -1, err) ||
      make_partition(d, s, NULL, 1, owner, err)) {
    free(owner);
    return -1;
  }
  if (!memcmp(owner, d->owner, (size_t)s->nr_top * sizeof *owner)) {
    free(owner);
    return 0;
  }
  d->pending_owner = owner;
  return 1;
}

/* After a new partition: how evenly the ranks hold the particles (gas
 * and dark matter), on stdout. */
static int report_balance(const struct domain *d, const struct space *s) {
  double n = (double)s->nr_parts;
  for (size_t i = 0; i < s->nr_gparts; i++) n += s->gparts[i].type != GPART_GAS;
  double extremes[2] = {n, -n};
  if (domain_max_doubles(d, extremes, 2)) return -1;
  if (d->rank == 0)
    printf("[swiftsph] domains: %d ranks hold %.0f to %.0f particles "
           "(lightest / heaviest %.3f)\n", d->nr_ranks, -extremes[1], extremes[0],
           extremes[0] > 0 ? -extremes[1] / extremes[0] : 1.0);
  return 0;
}

/* Per-rank counts and displacements of a send list. */
struct plan {
  int *count, *displ, *rcount, *rdispl;
  int total, rtotal;
};

static int plan_alloc(struct plan *p, int nr_ranks) {
  p->count = calloc(4 * (size_t)nr_ranks, sizeof *p->count);
  if (!p->count) return -1;
  p->displ = p->count + nr_ranks;
  p->rcount = p->displ + nr_ranks;
  p->rdispl = p->rcount + nr_ranks;
  return 0;
}

/* After count[] is filled: the displacements, the counts to receive. */
static void plan_finish(const struct domain *d, struct plan *p) {
  MPI_Alltoall(p->count, 1, MPI_INT, p->rcount, 1, MPI_INT, d->comm);
  p->total = p->rtotal = 0;
  for (int r = 0; r < d->nr_ranks; r++) {
    p->displ[r] = p->total;
    p->rdispl[r] = p->rtotal;
    p->total += p->count[r];
    p->rtotal += p->rcount[r];
  }
}

/* One array an exchange moves: n elements of `size` bytes at src, as
 * MPI type `type`; the received ones come in a new array *dst. */
struct stream {
  const void *src;
  size_t size;
  MPI_Datatype type;
  void **dst;
};

/* The ranks that element i (in top cell key[i]) goes to: fills ranks,
 * returns how many. */
typedef int (*destinations)(const struct domain *d, int cell, int *ranks);

/* Sends element i of every stream (the streams' elements go together) to
 * each rank of dest(key[i]), in the order of i, so that a receiver gets
 * each sender's elements in the sender's order; *received: how many came
 * (one new array per stream).  Collective: every rank enters both
 * MPI_Alltoallv, or (after a failed allocation anywhere) none does. */
static int exchange(struct domain *d, const int *key, size_t n, destinations dest,
                    const struct stream *streams, int nr_streams, size_t *received,
                    struct sph_error *err) {
  struct plan p = {NULL, NULL, NULL, NULL, 0, 0};
  int *ranks = malloc((size_t)d->nr_ranks * sizeof *ranks);
  int *next = malloc((size_t)d->nr_ranks * sizeof *next);
  char *send[3] = {NULL, NULL, NULL};
  int rc = ranks && next && plan_alloc(&p, d->nr_ranks) == 0 ? 0 : -1;
  if (domain_agree(d, rc, err)) goto out;
  for (size_t i = 0; i < n; i++) {
    int m = dest(d, key[i], ranks);
    for (int r = 0; r < m; r++) p.count[ranks[r]]++;
  }
  plan_finish(d, &p);
  for (int k = 0; k < nr_streams && !rc; k++) {
    send[k] = malloc(((size_t)p.total + 1) * streams[k].size);
    *streams[k].dst = malloc(((size_t)p.rtotal + 1) * streams[k].size);
    rc = send[k] && *streams[k].dst ? 0 : -1;
  }
  if (domain_agree(d, rc, err) == 0) {
    memcpy(next, p.displ, (size_t)d->nr_ranks * sizeof *next);
    for (size_t i = 0; i < n; i++) {
      int m = dest(d, key[i], ranks);
      for (int r = 0; r < m; r++) {
        const size_t slot = (size_t)next[ranks[r]]++;
        for (int k = 0; k < nr_streams; k++)
          memcpy(send[k] + slot * streams[k].size,
                 (const char *)streams[k].src + i * streams[k].size, streams[k].size);
      }
    }
    for (int k = 0; k < nr_streams; k++)
      MPI_Alltoallv(send[k], p.count, p.displ, streams[k].type, *streams[k].dst,
                    p.rcount, p.rdispl, streams[k].type, d->comm);
    *received = (size_t)p.rtotal;
  } else {
    for (int k = 0; k < nr_streams; k++) {
      free(*streams[k].dst);
      *streams[k].dst = NULL;
    }
    rc = -1;
  }
out:
  for (int k = 0; k < 3; k++) free(send[k]);
  free(next);
  free(p.count);
  free(ranks);
  return rc;
}

static int to_owner(const struct domain *d, int cell, int *ranks) {
  ranks[0] = d->owner[cell];
  return 1;
}

static int to_proxies(const struct domain *d, int cell, int *ranks) {
  int m = 0;
  for (int r = 0; r < d->nr_ranks; r++)
    if (domain_sends_to(d, cell, r)) ranks[m++] = r;
  return m;
}

/* Whether top cells a and b (grid indices) are proxies of each other:
 * hydro's neighbours, and with gravity the cells whose particles may meet
 * (gravity_cells_may_pair, centres at their nearest periodic image). */
static int needs_proxy(const struct domain *d, const struct space *s, int a, int b) {
  const int n1 = s->cdim[1], n2 = s->cdim[2];
  const int ia[3] = {a / (n1 * n2), (a / n2) % n1, a % n2};
  const int ib[3] = {b / (n1 * n2), (b / n2) % n1, b % n2};
  int near = 1;
  double dx[3], w[3];
  for (int k = 0; k < 3; k++) {
    int o = ib[k] - ia[k]; /* to the nearest periodic image */
    if (s->periodic && o > s->cdim[k] / 2) o -= s->cdim[k];
    if (s->periodic && o < -s->cdim[k] / 2) o += s->cdim[k];
    near &= o >= -1 && o <= 1;
    w[k] = s->dim[k] / s->cdim[k];
    dx[k] = o * w[k];
  }
  return near || (d->grav && gravity_cells_may_pair(d->grav, dx, w, w));
}

/* send_to of every local cell: the ranks that own one of its proxies'
 * cells (all pairs of cells: a rebuild's cost, not a step's). */
static void find_proxies(struct domain *d, const struct space *s) {
  for (int c = 0; c < s->nr_top; c++) {
    if (d->owner[c] != d->rank) continue;
    for (int b = 0; b < s->nr_top; b++) {
      const int r = d->owner[b];
      if (r != d->rank && !domain_sends_to(d, c, r) && needs_proxy(d, s, c, b))
        d->send_to[(size_t)c * d->nr_words + r / 64] |= UINT64_C(1) << (r % 64);
    }
  }
}

static void part_keys(const struct space *s, const struct part *parts, size_t n,
                      int *key) {
  for (size_t i = 0; i < n; i++) key[i] = space_top_index(s, parts[i].x);
}

static void gpart_keys(const struct space *s, const struct gpart *gparts, size_t n,
                       int *key) {
  for (size_t i = 0; i < n; i++) key[i] = space_top_index(s, gparts[i].x);
}

/* ---- the order keys ----
 *
 * One process orders its particles at a rebuild by (new top cell, old top
 * cell, place in the old cell) - a stable sort of an array ordered by the
 * old cells - and that order decides the trees' sums and so, at rounding
 * level, which multipoles pass the criterion.  The ranks keep it: each
 * particle travels with the key (old cell, place in it) - at the first
 * rebuild its index in the arrays every rank made alike - the owner sorts
 * what it receives by key, and space.c's stable sort by cell then gives
 * one process's order, so a run on N ranks builds the trees of one. */

struct keyed {
  long long key;
  size_t i;
};

static int by_key(const void *a, const void *b) {
  const long long x = ((const struct keyed *)a)->key, y = ((const struct keyed *)b)->key;
  return (x > y) - (x < y);
}

/* The old-cell key of element i of a rank's array (first[]: the old
 * top cells' starts in it, nr_top + 1). */
static long long cell_key(const size_t *first, int nr_top, size_t i) {
  int lo = 0, hi = nr_top; /* the cell c with first[c] <= i < first[c + 1] */
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (first[mid] <= i) lo = mid; else hi = mid;
  }
  return ((long long)lo << 32) | (long long)(i - first[lo]);
}

static void part_order_keys(const struct domain *d, const struct space *s,
                            long long *key) {
  for (size_t i = 0; i < s->nr_parts; i++)
    key[i] = d->cell_first ? cell_key(d->cell_first, d->cell_first_n, i)
                           : d->gas_first + (long long)i;
}

/* Before the first rebuild the gparts are this rank's gas's, in its
 * order, then its dark matter: after every rank's gas in one process. */
static void gpart_order_keys(const struct domain *d, const struct space *s,
                             long long *key) {
  const size_t *first = d->cell_first ? d->cell_first + d->cell_first_n + 1 : NULL;
  for (size_t g = 0; g < s->nr_gparts; g++)
    key[g] = first ? cell_key(first, d->cell_first_n, g)
         : g < s->nr_parts ? d->gas_first + (long long)g
                           : d->gas_total + d->dm_first + (long long)(g - s->nr_parts);
}

/* Reorders the n elements of each of the arrays (element sizes size[])
 * by key. */
static int sort_by_keys(const long long *key, size_t n, void **arrays,
                        const size_t *size, int nr_arrays) {
  struct keyed *k = malloc((n + 1) * sizeof *k);
  if (!k) return -1;
  for (size_t i = 0; i < n; i++) k[i] = (struct keyed){key[i], i};
  qsort(k, n, sizeof *k, by_key);
  for (int a = 0; a < nr_arrays; a++) {
    char *tmp = malloc((n + 1) * size[a]);
    if (!tmp) {
      free(k);
      return -1;
    }
    for (size_t i = 0; i < n; i++)
      memcpy(tmp + i * size[a], (char *)arrays[a] + k[i].i * size[a], size[a]);
    memcpy(arrays[a], tmp, n * size[a]);
    free(tmp);
  }
  free(k);
  return 0;
}

int domain_note_cells(struct domain *d, const struct space *s) {
  if (d->nr_ranks == 1) return 0;
  free(d->cell_first);
  d->cell_first = malloc(2 * ((size_t)s->nr_top + 1) * sizeof *d->cell_first);
  if (!d->cell_first) return -1;
  d->cell_first_n = s->nr_top;
  size_t *gfirst = d->cell_first + s->nr_top + 1, at = 0, gat = 0;
  for (int c = 0; c < s->nr_top; c++) {
    d->cell_first[c] = at;
    gfirst[c] = gat;
    if (s->top[c].local) {
      at += (size_t)s->top[c].hydro.count;
      gat += (size_t)s->top[c].grav.count;
    }
  }
  d->cell_first[s->nr_top] = at;
  gfirst[s->nr_top] = gat;
  return 0;
}

/* Every local particle (gas and gparts) to the owner of its cell
 * (dest to_owner), or the copies of the proxies' particles into the
 * foreign arrays (to_proxies).  The gas gparts keep the order of their
 * gas particles (the same keys, sent in the same order, received in the
 * same rank order), which the rebuild's link repair relies on. */
static int move(struct domain *d, struct space *s, destinations dest,
                struct sph_error *err) {
  const int to_foreign = dest == to_proxies;
  const size_t n = s->nr_parts, gn = s->nr_gparts, most = (n > gn ? n : gn) + 1;
  int *key = malloc(most * sizeof *key);
  long long *order = malloc(most * sizeof *order);
  if (domain_agree(d, key && order ? 0 : -1, err)) {
    free(key);
    free(order);
    return -1;
  }
  struct part *parts = NULL;
  struct xpart *xparts = NULL;
  struct gpart *gparts = NULL;
  long long *orders = NULL, *gorders = NULL;
  size_t count = 0, gcount = 0;
  /* the proxies' copies keep their owner's order: no key */
  const struct stream gas[3] = {
      {s->parts, sizeof *s->parts, d->part_type, (void **)&parts},
      {s->xparts, sizeof *s->xparts, d->xpart_type, (void **)&xparts},
      {order, sizeof *order, MPI_LONG_LONG, (void **)&orders}};
  const struct stream grav[2] = {
      {s->gparts, sizeof *s->gparts, d->gpart_type, (void **)&gparts},
      {order, sizeof *order, MPI_LONG_LONG, (void **)&gorders}};
  part_keys(s, s->parts, n, key);
  part_order_keys(d, s, order);
  int rc = exchange(d, key, n, dest, gas, to_foreign ? 2 : 3, &count, err);
  if (!rc) {
    gpart_keys(s, s->gparts, gn, key);
    gpart_order_keys(d, s, order);
    rc = exchange(d, key, gn, dest, grav, to_foreign ? 1 : 2, &gcount, err);
  }
  free(key);
  free(order);
  if (!rc && !to_foreign) {
    void *gas_arrays[2] = {parts, xparts}, *grav_arrays[1] = {gparts};
    const size_t gas_sizes[2] = {sizeof *parts, sizeof *xparts};
    const size_t grav_sizes[1] = {sizeof *gparts};
    rc = sort_by_keys(orders, count, gas_arrays, gas_sizes, 2) ||
         sort_by_keys(gorders, gcount, grav_arrays, grav_sizes, 1);
    rc = domain_agree(d, rc, err);
  }
  free(orders);
  free(gorders);
  if (rc) {
    free(parts);
    free(xparts);
    free(gparts);
    return -1;
  }
  /* the new arrays replace the local ones, or fill the foreign ones
   * (which the rebuild emptied) */
  struct part **dst = to_foreign ? &s->foreign_parts : &s->parts;
  struct xpart **xdst = to_foreign ? &s->foreign_xparts : &s->xparts;
  struct gpart **gdst = to_foreign ? &s->foreign_gparts : &s->gparts;
  free(*dst);
  free(*xdst);
  free(*gdst);
  *dst = parts;
  *xdst = xparts;
  *gdst = gparts;
  *(to_foreign ? &s->nr_foreign : &s->nr_parts) = count;
  *(to_foreign ? &s->nr_foreign_gparts : &s->nr_gparts) = gcount;
  return 0;
}

/* The particles that leave this rank's cells at this rebuild. */
static long long leaving(const struct domain *d, const struct space *s) {
  long long n = 0;
  for (size_t i = 0; i < s->nr_parts; i++)
    n += d->owner[space_top_index(s, s->parts[i].x)] != d->rank;
  for (size_t i = 0; i < s->nr_gparts; i++)
    n += s->gparts[i].type != GPART_GAS &&
         d->owner[space_top_index(s, s->gparts[i].x)] != d->rank;
  return n;
}

int domain_distribute(struct domain *d, struct space *s, struct sph_error *err) {
  if (d->nr_ranks == 1) return 0;
  domain_free_buffers(d);
  if (DOMAIN_TAGS * (long long)s->nr_top > d->tag_ub)
    return sph_fail(err, "MPI: %d top cells need message tags up to %lld, above "
                    "this MPI's MPI_TAG_UB %d (lower Scheduler:max_top_level_cells)",
                    s->nr_top, DOMAIN_TAGS * (long long)s->nr_top, d->tag_ub);
  double *count = calloc((size_t)s->nr_top, sizeof *count);
  int rc = count && alloc_rank_sets(d, s->nr_top) == 0 ? 0 : -1;
  if (domain_agree(d, rc, err)) goto fail;
  d->total_parts = (long long)s->nr_parts;
  if (domain_sum_llongs(d, &d->total_parts, 1)) goto fail;
  /* a new grid (the supports grew, the cells with them) is partitioned
   * afresh: carrying the old partition over to it lost the balance (a
   * Sedov blast's ranks ended at 0.45 of each other) */
  const int partitioned = !same_grid(d, s) || d->repartition_due;
  if (partitioned) {
    /* the weight of a cell: its particles, gas and gravity */
    for (size_t i = 0; i < s->nr_parts; i++) count[space_top_index(s, s->parts[i].x)] += 1;
    for (size_t i = 0; i < s->nr_gparts; i++)
      if (s->gparts[i].type != GPART_GAS) count[space_top_index(s, s->gparts[i].x)] += 1;
    if (domain_sum_doubles(d, count, s->nr_top) || partition(d, s, count, err))
      goto fail;
  }
  if (d->distributions++ > 0) /* the first one only spreads the share */
    d->migrated += leaving(d, s);
  if (move(d, s, to_owner, err)) goto fail;
  if (partitioned && report_balance(d, s)) goto fail;
  find_proxies(d, s);
  if (move(d, s, to_proxies, err)) goto fail;
  free(count);
  return 0;
fail:
  if (!err->msg[0]) sph_fail(err, "out of memory distributing the particles");
  free(count);
  return -1;
}

/* Gathers n elements of `size` bytes (MPI type `type`) from every rank
 * into *all on rank 0; displ[r] gets rank r's first index there. */
static int gather_array(const struct domain *d, const void *src, int n, size_t size,
                        MPI_Datatype type, void **all, long long *total, int *displ,
                        struct sph_error *err) {
  int *counts = d->rank == 0 ? malloc((size_t)d->nr_ranks * sizeof *counts) : NULL;
  int rc = d->rank != 0 || counts ? 0 : -1;
  if (domain_agree(d, rc, err)) return -1;
  MPI_Gather(&n, 1, MPI_INT, counts, 1, MPI_INT, 0, d->comm);
  *total = 0;
  for (int r = 0; counts && r < d->nr_ranks; r++) {
    displ[r] = (int)*total;
    *total += counts[r];
  }
  *all = NULL;
  if (d->rank == 0) {
    *all = malloc(((size_t)*total + 1) * size);
    rc = *all && *total <= INT32_MAX ? 0 : -1;
  }
  if (domain_agree(d, rc, err)) {
    free(counts);
    return -1;
  }
  MPI_Gatherv(src, n, type, *all, counts, displ, type, 0, d->comm);
  free(counts);
  return 0;
}

int domain_gather(const struct domain *d, const struct space *s,
                  struct gathered *all, struct sph_error *err) {
  *all = (struct gathered){NULL, NULL, NULL, 0, 0};
  int *displ = calloc(3 * (size_t)d->nr_ranks, sizeof *displ);
  if (domain_agree(d, displ ? 0 : -1, err)) {
    free(displ);
    return -1;
  }
  int *gdispl = displ + d->nr_ranks, *unused = gdispl + d->nr_ranks;
  long long n = 0, gn = 0;
  int rc = gather_array(d, s->parts, (int)s->nr_parts, sizeof *s->parts, d->part_type,
                        (void **)&all->parts, &n, displ, err) ||
           gather_array(d, s->xparts, (int)s->nr_parts, sizeof *s->xparts,
                        d->xpart_type, (void **)&all->xparts, &n, unused, err) ||
           gather_array(d, s->gparts, (int)s->nr_gparts, sizeof *s->gparts,
                        d->gpart_type, (void **)&all->gparts, &gn, gdispl, err);
  if (!rc && d->rank == 0) {
    /* each rank's links are indices into its own arrays: shift them */
    for (int r = 0; r < d->nr_ranks; r++) {
      const long long end = r + 1 < d->nr_ranks ? displ[r + 1] : n;
      for (long long i = displ[r]; i < end; i++)
        if (all->xparts[i].gpart >= 0) all->xparts[i].gpart += gdispl[r];
      const long long gend = r + 1 < d->nr_ranks ? gdispl[r + 1] : gn;
      for (long long g = gdispl[r]; g < gend; g++)
        if (all->gparts[g].part >= 0) all->gparts[g].part += displ[r];
    }
    all->nr_parts = (size_t)n;
    all->nr_gparts = (size_t)gn;
  }
  free(displ);
  if (rc) {
    if (!err->msg[0]) sph_fail(err, "snapshot: out of memory gathering the particles on rank 0");
    free(all->parts);
    free(all->xparts);
    free(all->gparts);
    *all = (struct gathered){NULL, NULL, NULL, 0, 0};
  }
  return rc ? -1 : 0;
}
