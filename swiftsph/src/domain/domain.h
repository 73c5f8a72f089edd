/* domain.h - swiftsph on several MPI ranks: who owns which top cell, and
 * what the ranks exchange.
 *
 * The top grid is the same on every rank; each top cell belongs to one
 * rank (owner[]), chosen by partition.c (METIS on the cell graph, or a grid
 * of blocks).  A rank holds the particles of its own cells in the space's
 * arrays and, in a second set of arrays, copies of the particles of the
 * foreign cells its tasks may meet (the proxies: hydro's neighbours, and
 * gravity's cells within reach): every interaction of a local particle
 * then finds its partners on the rank.  At each rebuild (exchange.c)
 * particles that left a rank's cells move to their new owner and the
 * proxies are copied afresh; during a step (proxy.c) send and receive
 * tasks of the step's graph refresh the gas of the proxies - after the
 * owner's drift, and the densities of the active ones after its ghost -
 * and before the step's graph (proxy_gravity.c) the top multipoles of all
 * cells and the gparts of the proxies that gravity's pairs meet arrive.
 * Apart from the rebuild and those, the only collectives are the
 * reductions at the ends of a step (engine.c) and the mesh's density.
 *
 * On one rank (or a program that never called MPI_Init, as the unit tests)
 * every function here does nothing or returns its input: nr_ranks == 1. */
#ifndef SWIFTSPH_DOMAIN_H
#define SWIFTSPH_DOMAIN_H

#include <mpi.h>
#include <stdint.h>

#include "error.h"

/* Message kinds per top cell (a message's tag is cell * DOMAIN_TAGS +
 * kind): positions, densities, gparts. */
#define DOMAIN_TAGS 3

struct space;
struct gravity_props;
struct engine;
struct cell;

/* SWIFT's DomainDecomposition:initial_type and repartition_type, in the
 * order of their choices in the parameter table (app/parameter_table.c). */
enum domain_initial {
  DOMAIN_INITIAL_GRID,
  DOMAIN_INITIAL_REGION,     /* METIS, every cell alike */
  DOMAIN_INITIAL_MEMORY,     /* METIS, cells weighted by their particles */
  DOMAIN_INITIAL_EDGEMEMORY  /* and the pairs by their particles */
};
enum domain_repartition {
  DOMAIN_REPARTITION_NONE,
  DOMAIN_REPARTITION_FULLCOSTS, /* cells' and pairs' measured times */
  DOMAIN_REPARTITION_EDGECOSTS, /* pairs' times only */
  DOMAIN_REPARTITION_MEMORY,    /* particle counts */
  DOMAIN_REPARTITION_TIMECOSTS  /* cells' times only */
};

/* One message buffer of a proxy cell (per top cell; empty when unused). */
struct domain_buffer {
  void *data;
  size_t bytes;
};

struct domain {
  int rank, nr_ranks;
  MPI_Comm comm;
  MPI_Datatype part_type, xpart_type, gpart_type; /* one struct of each */
  const struct gravity_props *grav; /* set with self-gravity: its reach
                                       makes the gravity proxies */

  /* DomainDecomposition: keys */
  enum domain_initial initial;
  enum domain_repartition repartition;
  double trigger, minfrac;
  int initial_grid[3]; /* 0 0 0: chosen from the number of ranks */

  /* the partition: owner[c] for the nr_owned top cells of grid cdim */
  int *owner;
  int nr_owned, cdim[3];
  int repartition_due; /* set when the measured imbalance passed trigger */
  long long last_repartition; /* the step that last asked for one */
  double last_balance;  /* (max - min) / mean of the ranks' last compared
                           task times */
  double *cell_cost, *pair_cost; /* the weights of the next partition:
                                    per top cell, per cell and neighbour
                                    slot (partition.h) */
  int *pending_owner;   /* that partition, made when it was asked for */
  double *acc_cell, *acc_pair, acc_busy; /* this rank's task times since the
                                            last repartition (repartition.c) */
  int acc_cells;        /* the top cells they are for (0: none yet) */

  /* per top cell: the ranks its proxies go to (bit r, up to 64 ranks
   * per word; nr_words words per cell) */
  uint64_t *send_to;
  int nr_words;
  /* per top cell: what this step sends or receives (proxy.c) */
  struct domain_buffer *xv, *rho;
  unsigned char *step_sends; /* bits SEND_XV, SEND_RHO (proxy.c) */
  unsigned char *gparts_here; /* per top cell: its gparts came this step
                                 (domain_exchange_gparts) */
  int tag_ub;           /* MPI_TAG_UB */
  long long migrated;   /* particles this rank sent to another at the
                           rebuilds after the first (the run's summary) */
  int distributions;    /* rebuilds so far */
  long long total_parts; /* gas particles of all ranks (at the rebuild) */
  long long messages, bytes_sent; /* this rank's step messages so far */

  /* The particles' order, kept as one process keeps it (exchange.c's
   * order keys): before the first rebuild, this rank's share of the
   * arrays every rank made alike (gas from gas_first of gas_total, dark
   * matter from dm_first); then each top cell's first local part and
   * gpart at the last rebuild (cell_first, nr_top + 1 of each). */
  long long gas_first, gas_total, dm_first;
  size_t *cell_first;
  int cell_first_n;     /* the top cells of that rebuild */
};

/* Fills d from MPI_COMM_WORLD when MPI is initialised, else one rank. */
int domain_init(struct domain *d, struct sph_error *err);

/* Frees the partition and the buffers. */
void domain_free(struct domain *d);

/* Whether rank r is in the send_to set of top cell c. */
static inline int domain_sends_to(const struct domain *d, int c, int r) {
  return (d->send_to[(size_t)c * d->nr_words + r / 64] >> (r % 64)) & 1u;
}

/* ---- reductions over the ranks (in place; nothing on one rank) ---- */
int domain_sum_doubles(const struct domain *d, double *v, int n);
int domain_sum_llongs(const struct domain *d, long long *v, int n);
int domain_max_doubles(const struct domain *d, double *v, int n);
int domain_min_doubles(const struct domain *d, double *v, int n);
int domain_min_times(const struct domain *d, int64_t *v, int n);
int domain_max_ints(const struct domain *d, int *v, int n);

/* Whether every rank succeeded: rc is this rank's result (0 or -1); on
 * several ranks the result is -1 if any rank failed, and a rank that did
 * not fail gets err filled with "rank R failed" unless it has a message of
 * its own.  Collective. */
int domain_agree(const struct domain *d, int rc, struct sph_error *err);

/* The share of n particles, made alike on every rank (a scene, an IC
 * file), that this rank keeps until the first rebuild sends each to its
 * cell's owner: [*first, *first + *count).  On one rank all of them. */
void domain_share(const struct domain *d, size_t n, size_t *first,
                  size_t *count);

/* ---- the rebuild (exchange.c) ---- */

/* After the space's grid is chosen (space.c): partitions the grid if it is
 * new or a repartition is due, sends every particle to its cell's owner and
 * fills the space's foreign arrays with the proxies of this rank's
 * neighbouring cells.  Collective. */
int domain_distribute(struct domain *d, struct space *s, struct sph_error *err);

/* Makes the partition of the measured costs (cell_cost, pair_cost) for
 * the current grid, to be taken at the next rebuild: returns 1, or 0 when
 * it is the partition the ranks have (nothing would move), -1 on failure.
 * With repartition_type memory the partition waits for the rebuild's
 * counts: 1.  Collective. */
int domain_plan_repartition(struct domain *d, const struct space *s,
                            struct sph_error *err);

/* After a step (repartition.c): whether the ranks' task times differ by
 * more than DomainDecomposition:trigger; if so the step's task times are
 * kept as the weights of a new partition and repartition_due is set (the
 * engine then rebuilds before the next step).  Collective. */
int domain_check_balance(struct engine *e, struct sph_error *err);

/* After a rebuild's cells are made (space.c): where each top cell's
 * local particles start, the order keys of the next rebuild. */
int domain_note_cells(struct domain *d, const struct space *s);

/* Rank 0 receives every rank's particles (in rank order) in new arrays,
 * the gas's links to its gparts made right for them; the other ranks get
 * NULL arrays.  For outputs that are one file (a snapshot).  Collective. */
struct gathered {
  struct part *parts;
  struct xpart *xparts;
  struct gpart *gparts;
  size_t nr_parts, nr_gparts;
};
int domain_gather(const struct domain *d, const struct space *s,
                  struct gathered *all, struct sph_error *err);

/* ---- a step's communication (proxy.c) ---- */

/* Foreign top cell T, touched by this rank's tasks this step: receives
 * its particles as its owner drifted them (straight into its slice) and
 * adds the unpack task that makes them usable (h_max, step ends, sorts
 * to redo); sets T->t_drift to it, and T's integrator tasks to none. */
int domain_add_foreign_cell_tasks(struct engine *e, struct cell *T, int touched);

/* After every top cell's tasks: the sends of the local cells that a
 * foreign rank's tasks need this step (positions after their drift,
 * densities after their ghost), and the densities' receives and unpacks
 * of the active foreign cells (which become their T->hydro.t_ghost). */
int domain_add_comm_tasks(struct engine *e);

/* The pack, done at the end of the drift and the ghost of local top cell
 * T when it sends this step: copies its particles into the message. */
void domain_pack_xv(struct engine *e, struct cell *T);
void domain_pack_rho(struct engine *e, struct cell *T);

/* ---- gravity (proxy_gravity.c) ---- */

/* After every local top cell's multipoles are built: every rank gets the
 * top-level tensors of every top cell from its owner (one
 * MPI_Allgatherv), so that far cells need no particles.  Collective. */
int domain_share_top_tensors(struct engine *e, struct sph_error *err);

/* Whether the active gparts of top cell `sink` need the gparts of top
 * cell `source` this step (their top multipoles fail the criterion):
 * then, across ranks, source's owner sends them to sink's. */
int domain_gravity_needs(const struct engine *e, const struct cell *sink,
                         const struct cell *source);

/* After domain_share_top_tensors: the gparts of the foreign top cells
 * that local pair tasks need this step come from their owners, and their
 * multipoles below the top are built, in a graph of its own (sends,
 * receives and unpacks); this rank's such cells go to the ranks that need
 * them.  Before the step's graph is built, which then finds every tree
 * it meets as one process has it. */
int domain_exchange_gparts(struct engine *e, struct sph_error *err);

/* Whether foreign top cell T's gparts came this step (after
 * domain_exchange_gparts): local pair tasks meet it. */
static inline int domain_gparts_here(const struct domain *d, int T) {
  return d->nr_ranks > 1 && d->gparts_here && d->gparts_here[T];
}

/* The unpack tasks' functions (rows of task_types.h). */
struct task_args;
void domain_task_unpack_xv(struct engine *e, const struct task_args *a);
void domain_task_unpack_rho(struct engine *e, const struct task_args *a);
void domain_task_unpack_gparts(struct engine *e, const struct task_args *a);

/* Frees the message buffers (before the cells change). */
void domain_free_buffers(struct domain *d);

#endif
