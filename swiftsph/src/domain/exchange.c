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

/* A new partition, made on rank 0 and broadcast: every rank must hold the
 * same.  count[c]: the particles of top cell c over all ranks. */
static int partition(struct domain *d, const struct space *s,
                     const double *count, struct sph_error *err) {
  const int repartition = d->repartition_due && same_grid(d, s);
  int *owner = realloc(d->owner, (size_t)s->nr_top * sizeof *owner);
  if (!owner) return sph_fail(err, "out of memory for the domain partition");
  d->owner = owner;
  d->nr_owned = s->nr_top;
  memcpy(d->cdim, s->cdim, sizeof d->cdim);
  int rc = 0;
  if (d->rank == 0) {
    const struct partition_grid g = {{s->cdim[0], s->cdim[1], s->cdim[2]},
                                     s->periodic};
    const enum domain_repartition r = d->repartition;
    double *edges = NULL;
    struct weights w = {count, NULL};
    if (repartition && r != DOMAIN_REPARTITION_MEMORY) {
      w.cells = r == DOMAIN_REPARTITION_EDGECOSTS ? NULL : d->cell_cost;
      w.edges = r == DOMAIN_REPARTITION_TIMECOSTS ? NULL : d->pair_cost;
    } else if (!repartition && d->initial == DOMAIN_INITIAL_REGION) {
      w.cells = NULL;
    } else if (!repartition && d->initial == DOMAIN_INITIAL_EDGEMEMORY) {
      rc = count_edges(s, count, &edges);
      w.edges = edges;
    }
    if (rc) {
      rc = sph_fail(err, "out of memory for the partition's weights");
    } else if (!repartition && d->initial == DOMAIN_INITIAL_GRID) {
      const int *blocks = d->initial_grid[0] ? d->initial_grid : NULL;
      rc = partition_by_grid(&g, d->nr_ranks, blocks, owner, err);
    } else {
      rc = partition_by_metis(&g, d->nr_ranks, w.cells, w.edges, owner, err);
    }
    free(edges);
  }
  if (domain_agree(d, rc, err)) return -1;
  MPI_Bcast(owner, s->nr_top, MPI_INT, 0, d->comm);
  d->repartition_due = 0;
  return 0;
}

/* After a new partition: how evenly the ranks hold the gas, on stdout. */
static int report_balance(const struct domain *d, const struct space *s) {
  double extremes[2] = {(double)s->nr_parts, -(double)s->nr_parts};
  if (domain_max_doubles(d, extremes, 2)) return -1;
  if (d->rank == 0)
    printf("[swiftsph] domains: %d ranks hold %.0f to %.0f gas particles "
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

/* Sends entry i of (parts, xparts) to every rank of dest(i) - for each
 * i, in order - and returns the received particles in *rparts, *rxparts
 * (rtotal of them).  dest fills a rank list and returns its length. */
typedef int (*destinations)(const struct domain *d, const struct space *s,
                            const int *key, size_t i, int *ranks);

static int exchange(struct domain *d, const struct space *s, const int *key,
                    size_t n, destinations dest, struct part **rparts,
                    struct xpart **rxparts, size_t *received,
                    struct sph_error *err) {
  struct plan p = {NULL, NULL, NULL, NULL, 0, 0};
  int *ranks = malloc((size_t)d->nr_ranks * sizeof *ranks);
  int rc = ranks && plan_alloc(&p, d->nr_ranks) == 0 ? 0 : -1;
  if (domain_agree(d, rc, err)) goto out;
  for (size_t i = 0; i < n; i++) {
    int m = dest(d, s, key, i, ranks);
    for (int k = 0; k < m; k++) p.count[ranks[k]]++;
  }
  plan_finish(d, &p);
  struct part *sparts = malloc(((size_t)p.total + 1) * sizeof *sparts);
  struct xpart *sxparts = malloc(((size_t)p.total + 1) * sizeof *sxparts);
  *rparts = malloc(((size_t)p.rtotal + 1) * sizeof **rparts);
  *rxparts = malloc(((size_t)p.rtotal + 1) * sizeof **rxparts);
  int *next = malloc((size_t)d->nr_ranks * sizeof *next);
  rc = sparts && sxparts && *rparts && *rxparts && next ? 0 : -1;
  /* every rank must enter the exchange, or none */
  if (domain_agree(d, rc, err) == 0) {
    memcpy(next, p.displ, (size_t)d->nr_ranks * sizeof *next);
    for (size_t i = 0; i < n; i++) {
      int m = dest(d, s, key, i, ranks);
      for (int k = 0; k < m; k++) {
        int slot = next[ranks[k]]++;
        sparts[slot] = s->parts[i];
        sxparts[slot] = s->xparts[i];
      }
    }
    MPI_Alltoallv(sparts, p.count, p.displ, d->part_type, *rparts, p.rcount,
                  p.rdispl, d->part_type, d->comm);
    MPI_Alltoallv(sxparts, p.count, p.displ, d->xpart_type, *rxparts,
                  p.rcount, p.rdispl, d->xpart_type, d->comm);
    *received = (size_t)p.rtotal;
    rc = 0;
  } else {
    free(*rparts);
    free(*rxparts);
    *rparts = NULL;
    *rxparts = NULL;
    rc = -1;
  }
  free(next);
  free(sparts);
  free(sxparts);
out:
  free(p.count);
  free(ranks);
  return rc;
}

static int to_owner(const struct domain *d, const struct space *s,
                    const int *key, size_t i, int *ranks) {
  (void)s;
  ranks[0] = d->owner[key[i]];
  return 1;
}

static int to_proxies(const struct domain *d, const struct space *s,
                      const int *key, size_t i, int *ranks) {
  (void)s;
  int m = 0;
  for (int r = 0; r < d->nr_ranks; r++)
    if (domain_sends_to(d, key[i], r)) ranks[m++] = r;
  return m;
}

/* send_to of every local cell: the ranks that own one of its neighbours. */
static void find_proxies(struct domain *d, const struct space *s) {
  const int *n = s->cdim;
  for (int i = 0; i < n[0]; i++)
    for (int j = 0; j < n[1]; j++)
      for (int k = 0; k < n[2]; k++) {
        int c = (i * n[1] + j) * n[2] + k;
        if (d->owner[c] != d->rank) continue;
        for (int o = 0; o < 27; o++) {
          const int off[3] = {o / 9 - 1, (o / 3) % 3 - 1, o % 3 - 1};
          int nb = neighbour_index(s, i, j, k, off);
          if (nb < 0) continue;
          int r = d->owner[nb];
          if (r != d->rank)
            d->send_to[(size_t)c * d->nr_words + r / 64] |= UINT64_C(1) << (r % 64);
        }
      }
}

static void top_keys(const struct space *s, const struct part *parts, size_t n,
                     int *key) {
  for (size_t i = 0; i < n; i++) key[i] = space_top_index(s, parts[i].x);
}

int domain_distribute(struct domain *d, struct space *s, struct sph_error *err) {
  free(s->foreign_parts);
  free(s->foreign_xparts);
  s->foreign_parts = NULL;
  s->foreign_xparts = NULL;
  s->nr_foreign = 0;
  if (d->nr_ranks == 1) return 0;
  domain_free_buffers(d);
  if (2 * s->nr_top > d->tag_ub)
    return sph_fail(err, "MPI: %d top cells need message tags up to %d, above "
                    "this MPI's MPI_TAG_UB %d (lower Scheduler:max_top_level_cells)",
                    s->nr_top, 2 * s->nr_top, d->tag_ub);
  int *key = malloc((s->nr_parts + 1) * sizeof *key);
  double *count = calloc((size_t)s->nr_top, sizeof *count);
  int rc = key && count && alloc_rank_sets(d, s->nr_top) == 0 ? 0 : -1;
  if (domain_agree(d, rc, err)) goto fail;
  d->total_parts = (long long)s->nr_parts;
  if (domain_sum_llongs(d, &d->total_parts, 1)) goto fail;
  top_keys(s, s->parts, s->nr_parts, key);
  const int partitioned = !same_grid(d, s) || d->repartition_due;
  if (partitioned) {
    for (size_t i = 0; i < s->nr_parts; i++) count[key[i]] += 1;
    if (domain_sum_doubles(d, count, s->nr_top) || partition(d, s, count, err))
      goto fail;
  }

  if (d->distributions++ > 0) /* the first one only spreads the share */
    for (size_t i = 0; i < s->nr_parts; i++) d->migrated += d->owner[key[i]] != d->rank;
  struct part *parts;
  struct xpart *xparts;
  size_t n;
  if (exchange(d, s, key, s->nr_parts, to_owner, &parts, &xparts, &n, err))
    goto fail;
  free(s->parts);
  free(s->xparts);
  s->parts = parts;
  s->xparts = xparts;
  s->nr_parts = n;
  if (partitioned && report_balance(d, s)) goto fail;

  find_proxies(d, s);
  int *new_key = realloc(key, (n + 1) * sizeof *key);
  if (domain_agree(d, new_key ? 0 : -1, err)) goto fail;
  key = new_key;
  top_keys(s, s->parts, n, key);
  if (exchange(d, s, key, n, to_proxies, &s->foreign_parts, &s->foreign_xparts,
               &s->nr_foreign, err))
    goto fail;
  free(key);
  free(count);
  return 0;
fail:
  if (!err->msg[0]) sph_fail(err, "out of memory distributing the particles");
  free(key);
  free(count);
  return -1;
}

int domain_gather(const struct domain *d, const struct space *s,
                  struct part **parts, struct xpart **xparts, size_t *n,
                  struct sph_error *err) {
  *parts = NULL;
  *xparts = NULL;
  int count = (int)s->nr_parts;
  int *counts = d->rank == 0 ? malloc((size_t)d->nr_ranks * 2 * sizeof *counts) : NULL;
  int rc = d->rank != 0 || counts ? 0 : -1;
  if (domain_agree(d, rc, err)) goto fail;
  MPI_Gather(&count, 1, MPI_INT, counts, 1, MPI_INT, 0, d->comm);
  int *displ = counts ? counts + d->nr_ranks : NULL;
  long long total = 0;
  for (int r = 0; counts && r < d->nr_ranks; r++) {
    displ[r] = (int)total;
    total += counts[r];
  }
  if (d->rank == 0) {
    *parts = malloc(((size_t)total + 1) * sizeof **parts);
    *xparts = malloc(((size_t)total + 1) * sizeof **xparts);
    rc = *parts && *xparts && total <= INT32_MAX ? 0 : -1;
  }
  if (domain_agree(d, rc, err)) goto fail;
  MPI_Gatherv(s->parts, count, d->part_type, *parts, counts, displ, d->part_type,
              0, d->comm);
  MPI_Gatherv(s->xparts, count, d->xpart_type, *xparts, counts, displ,
              d->xpart_type, 0, d->comm);
  *n = (size_t)total;
  free(counts);
  return 0;
fail:
  if (!err->msg[0]) sph_fail(err, "snapshot: out of memory gathering the particles on rank 0");
  free(counts);
  free(*parts);
  free(*xparts);
  *parts = NULL;
  *xparts = NULL;
  return -1;
}
