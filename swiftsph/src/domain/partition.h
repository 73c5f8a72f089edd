/* partition.h - the domain decomposition: which MPI rank owns each cell of
 * the top-level grid.
 *
 * Pure functions of the grid, the cells' weights and the number of ranks,
 * with no MPI in them: every rank computes the same owners from the same
 * input (the METIS partition is seeded), so the engine only has to share
 * the weights.  Two decompositions, as in SWIFT: a regular block grid
 * (partition_by_grid, the initial one, needing no weights) and a graph
 * partition of the cells by METIS (partition_by_metis, for repartitioning
 * with measured costs); partition_balance measures either.  The cells'
 * adjacency is the 26-neighbour relation of the pair tasks. */
#ifndef SWIFTSPH_PARTITION_H
#define SWIFTSPH_PARTITION_H

#include "error.h"

/* The top grid: cdim[0] x cdim[1] x cdim[2] cells, cell id
 * (i*cdim[1]+j)*cdim[2]+k; each cell's 26 neighbours (wrapping when
 * periodic; in an open box the grid's edge has fewer). */
struct partition_grid {
  int cdim[3];
  int periodic;
};

/* The slots of a cell's neighbours in an edge-weight array
 * (edge_weight[c * PARTITION_NEIGHBOURS + n]). */
#define PARTITION_NEIGHBOURS 26

/* The slot n in 0..25 of the neighbour at offset o (each o[d] in -1..1):
 * (o[0]+1)*9 + (o[1]+1)*3 + (o[2]+1), less one above the cell itself
 * (0,0,0), which has no slot; -1 for (0,0,0) or an offset out of range.
 * The neighbour at -o has slot 25 - n. */
int partition_neighbour_index(const int o[3]);

/* SWIFT's initial "grid" decomposition: the ranks as a px*py*pz block grid
 * with px*py*pz == nr_ranks and each p_d <= cdim[d], the factors chosen so
 * that the blocks are as cubic as possible (the least surface of a block
 * cdim[0]/px x cdim[1]/py x cdim[2]/pz; the first such factorisation in
 * px, then py order on ties).  Block b_d along axis d holds the cells i with
 * floor(i * p_d / cdim[d]) == b_d, so block widths differ by at most one
 * cell; the rank of block (b0, b1, b2) is (b0*py + b1)*pz + b2.  Blocks
 * never wrap around a periodic box.  Fills owner[c] (size cdim product)
 * with the rank of cell c.  Returns 0, or -1 when nr_ranks < 1, exceeds the
 * number of cells or cannot be factored onto the grid (e.g. 7 ranks on
 * 4x4x4), or the grid is invalid (then err says so and owner is
 * untouched).  blocks (px, py, pz), when not NULL, is the user's choice
 * instead (SWIFT's DomainDecomposition:initial_grid): refused unless its
 * product is nr_ranks and each fits its side. */
int partition_by_grid(const struct partition_grid *g, int nr_ranks,
                      const int blocks[3], int *owner,
                      struct sph_error *err);

/* A METIS k-way partition (Karypis & Kumar 1998) of the cell graph: the
 * cells are the vertices, the 26-neighbour relation the edges (each
 * undirected edge stored once in each direction, no self loops, and a
 * neighbour met through several offsets on a periodic axis of 1 or 2 cells
 * listed once).
 *
 * vertex_weight[c] >= 0 is cell c's cost (NULL: all equal).  edge_weight
 * (NULL: all edges equal) holds edge_weight[c*26 + n] for c's neighbour in
 * slot n (partition_neighbour_index); slots without a neighbour (the edge
 * of an open box, the cell itself) are not read.  An edge's weight is the
 * sum of the weights of both its directions (and of every offset that
 * reaches the same neighbour), so one-sided weights are fine.  Weights
 * are scaled to METIS's integers with each total near 2^28, so well below
 * 2^30 (METIS sums and doubles them in 32-bit idx_t); every weight becomes
 * at least 1, so METIS still sees a cell or an edge of weight 0.
 *
 * METIS runs with a fixed seed (reproducible owners for the same input),
 * non-contiguous parts allowed and a requested imbalance of 1.02 (the
 * heaviest part over the mean; partition.c says why not METIS's 1.03).
 * METIS can leave a part empty on a tiny graph; then each empty rank in
 * turn is given one cell from the heaviest rank that has two or more cells
 * (the cell whose weight is nearest half that rank's load, the lowest id on
 * ties), so every rank owns at least one cell; METIS also prints a line on
 * stdout then.  nr_ranks == 1: every owner is 0, without calling METIS or
 * reading the weights.  Returns 0, or -1 with err (owner untouched) on bad
 * input (nr_ranks < 1 or above the number of cells, a negative or
 * non-finite weight, a grid too large for METIS's integers), out of memory
 * or a METIS failure. */
int partition_by_metis(const struct partition_grid *g, int nr_ranks,
                       const double *vertex_weight, const double *edge_weight,
                       int *owner, struct sph_error *err);

/* The balance of a partition: the lightest rank's summed weight over the
 * heaviest's, 1 when perfect (SWIFT's DomainDecomposition:minfrac compares
 * against this, and its trigger against 1 - this).  weight NULL: every cell
 * weighs 1 (the balance of cell counts).  load (size nr_ranks) may be NULL
 * or receives each rank's sum.  1 when every rank's sum is 0; -1 when
 * nr_cells < 0, nr_ranks < 1, an owner is outside 0..nr_ranks-1 or memory
 * runs out (load is then not meaningful). */
double partition_balance(int nr_cells, int nr_ranks, const int *owner,
                         const double *weight, double *load);

#endif
