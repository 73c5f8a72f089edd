/* sort.c - sorting a cell's particles along the 13 pair directions.
 *
 * A pair task between two cells that touch along direction u only needs
 * particle pairs whose projections on u differ by less than a kernel
 * support; with both cells sorted along u, each particle scans a short
 * window of the other cell (Gonnet 2015, "Efficient and scalable algorithms
 * for smoothed particle hydrodynamics on hybrid shared/distributed-memory
 * architectures", SIAM J. Sci. Comput. 37, C95).  Cells are small (hundreds
 * of particles), so an insertion sort finishes a quicksort of the slices. */
#include <math.h>
#include <stdlib.h>

#include "space/cell.h"

void sort_direction(int sid, float axis[3]) {
  int o[3] = {sid / 9 - 1, (sid / 3) % 3 - 1, sid % 3 - 1};
  float n = sqrtf((float)(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]));
  for (int k = 0; k < 3; k++) axis[k] = (float)o[k] / n;
}

int sort_direction_of_offset(const int offset[3], int *flip) {
  int index = (offset[0] + 1) * 9 + (offset[1] + 1) * 3 + (offset[2] + 1);
  *flip = index > 13;
  return *flip ? 26 - index : index;
}

static void insertion_sort(struct sort_entry *a, int n) {
  for (int i = 1; i < n; i++) {
    struct sort_entry x = a[i];
    int j = i - 1;
    while (j >= 0 && a[j].d > x.d) {
      a[j + 1] = a[j];
      j--;
    }
    a[j + 1] = x;
  }
}

static void quicksort(struct sort_entry *a, int n) {
  while (n > 24) {
    float pivot = a[n / 2].d;
    int i = 0, j = n - 1;
    while (i <= j) {
      while (a[i].d < pivot) i++;
      while (a[j].d > pivot) j--;
      if (i <= j) {
        struct sort_entry t = a[i];
        a[i++] = a[j];
        a[j--] = t;
      }
    }
    /* recurse on the smaller side, loop on the larger */
    if (j + 1 < n - i) {
      quicksort(a, j + 1);
      a += i;
      n -= i;
    } else {
      quicksort(a + i, n - i);
      n = j + 1;
    }
  }
  insertion_sort(a, n);
}

static void cell_sort_direction(struct cell *c, int sid) {
  float axis[3];
  sort_direction(sid, axis);
  struct sort_entry *s = cell_sort(c, sid);
  for (int i = 0; i < c->hydro.count; i++) {
    const double *x = c->hydro.parts[i].x;
    s[i].d = (float)((x[0] - c->loc[0]) * axis[0] +
                     (x[1] - c->loc[1]) * axis[1] +
                     (x[2] - c->loc[2]) * axis[2]);
    s[i].i = i;
  }
  quicksort(s, c->hydro.count);
}

static void cell_sort_subtree(struct cell *c) {
  for (int sid = 0; sid < SORT_DIRECTIONS; sid++)
    if (c->hydro.sort_mask & (1u << sid)) cell_sort_direction(c, sid);
  if (c->hydro.split)
    for (int k = 0; k < 8; k++)
      if (c->progeny[k]) cell_sort_subtree(c->progeny[k]);
}

void cell_sort_top(struct cell *T) {
  if (T->hydro.sorted && T->hydro.dx_max_sort <= 0.1 * cell_smallest_width(T, 1)) return;
  cell_sort_subtree(T);
  for (int i = 0; i < T->hydro.count; i++)
    for (int k = 0; k < 3; k++) T->hydro.xparts[i].x_diff_sort[k] = 0;
  T->hydro.dx_max_sort = 0;
  T->hydro.sorted = 1;
}
