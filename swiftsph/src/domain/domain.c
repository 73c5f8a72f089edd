/* domain.c - the ranks of a run: set-up, the reductions and the agreement
 * on failures (the rebuild's exchanges are in exchange.c, a step's
 * messages in proxy.c). */
#include "domain/domain.h"

#include <stdlib.h>
#include <string.h>

#include "gravity/gpart.h"
#include "hydro/part.h"

int domain_init(struct domain *d, struct sph_error *err) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  d->rank = 0;
  d->nr_ranks = 1;
  d->comm = MPI_COMM_NULL;
  if (!initialized) return 0;
  d->comm = MPI_COMM_WORLD;
  MPI_Comm_rank(d->comm, &d->rank);
  MPI_Comm_size(d->comm, &d->nr_ranks);
  void *ub;
  int found = 0;
  MPI_Comm_get_attr(d->comm, MPI_TAG_UB, &ub, &found);
  d->tag_ub = found ? *(int *)ub : 32767; /* the least MPI promises */
  if (MPI_Type_contiguous((int)sizeof(struct part), MPI_BYTE, &d->part_type) ||
      MPI_Type_commit(&d->part_type) ||
      MPI_Type_contiguous((int)sizeof(struct xpart), MPI_BYTE, &d->xpart_type) ||
      MPI_Type_commit(&d->xpart_type) ||
      MPI_Type_contiguous((int)sizeof(struct gpart), MPI_BYTE, &d->gpart_type) ||
      MPI_Type_commit(&d->gpart_type))
    return sph_fail(err, "MPI: cannot make the particles' datatypes");
  return 0;
}

void domain_free(struct domain *d) {
  domain_free_buffers(d);
  free(d->owner);
  free(d->send_to);
  free(d->cell_cost);
  free(d->pair_cost);
  free(d->cell_first);
  free(d->pending_owner);
  free(d->acc_cell);
  free(d->acc_pair);
  d->acc_cell = d->acc_pair = NULL;
  d->acc_cells = 0;
  d->cell_first = NULL;
  d->pending_owner = NULL;
  d->cell_cost = d->pair_cost = NULL;
  d->owner = NULL;
  d->send_to = NULL;
  d->nr_owned = 0;
  if (d->nr_ranks > 0 && d->comm != MPI_COMM_NULL) { /* domain_init ran */
    MPI_Type_free(&d->part_type);
    MPI_Type_free(&d->xpart_type);
    MPI_Type_free(&d->gpart_type);
    d->comm = MPI_COMM_NULL;
  }
}

static int reduce(const struct domain *d, void *v, int n, MPI_Datatype type,
                  MPI_Op op) {
  if (d->nr_ranks == 1 || n == 0) return 0;
  return MPI_Allreduce(MPI_IN_PLACE, v, n, type, op, d->comm) == MPI_SUCCESS ? 0 : -1;
}

int domain_sum_doubles(const struct domain *d, double *v, int n) {
  return reduce(d, v, n, MPI_DOUBLE, MPI_SUM);
}
int domain_sum_llongs(const struct domain *d, long long *v, int n) {
  return reduce(d, v, n, MPI_LONG_LONG, MPI_SUM);
}
int domain_max_doubles(const struct domain *d, double *v, int n) {
  return reduce(d, v, n, MPI_DOUBLE, MPI_MAX);
}
int domain_min_doubles(const struct domain *d, double *v, int n) {
  return reduce(d, v, n, MPI_DOUBLE, MPI_MIN);
}
int domain_min_times(const struct domain *d, int64_t *v, int n) {
  return reduce(d, v, n, MPI_INT64_T, MPI_MIN);
}
int domain_max_ints(const struct domain *d, int *v, int n) {
  return reduce(d, v, n, MPI_INT, MPI_MAX);
}

int domain_agree(const struct domain *d, int rc, struct sph_error *err) {
  if (d->nr_ranks == 1) return rc;
  /* the lowest failed rank, or nr_ranks when none failed */
  int failed = rc ? d->rank : d->nr_ranks;
  MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MIN, d->comm);
  if (failed == d->nr_ranks) return 0;
  if (!rc) sph_fail(err, "rank %d failed (its message is on its output)", failed);
  return -1;
}

void domain_share(const struct domain *d, size_t n, size_t *first,
                  size_t *count) {
  const size_t lo = n * (size_t)d->rank / (size_t)d->nr_ranks;
  const size_t hi = n * ((size_t)d->rank + 1) / (size_t)d->nr_ranks;
  *first = lo;
  *count = hi - lo;
}
