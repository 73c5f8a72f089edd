/* task_costs.h - the measured cost of each task, kept between steps.
 *
 * A task is known by (type, cell, other cell): the same interaction in the
 * next step finds the time it took in this one and uses it as its priority
 * cost.  An open-addressing hash table, emptied when the cells are rebuilt
 * (the cells it names are then gone); it grows as tasks appear, so no
 * module has a fixed number of slots. */
#ifndef SWIFTSPH_TASK_COSTS_H
#define SWIFTSPH_TASK_COSTS_H

#include <stddef.h>

struct cell;

struct task_cost_entry {
  const struct cell *ci, *cj; /* cj NULL for one-cell tasks; ci NULL: empty */
  int type;
  float cost;
};

struct task_costs {
  struct task_cost_entry *slots;
  size_t capacity, used; /* capacity a power of two */
};

/* The recorded cost, or 0 when the task has not run since the rebuild. */
float task_costs_get(const struct task_costs *t, int type, const struct cell *ci,
                     const struct cell *cj);

/* Records a cost; -1 when the table cannot grow (the cost is then lost,
 * which only makes the next step's priorities an estimate). */
int task_costs_set(struct task_costs *t, int type, const struct cell *ci,
                   const struct cell *cj, float cost);

/* Forgets every cost (after a rebuild), keeping the memory. */
void task_costs_clear(struct task_costs *t);

void task_costs_free(struct task_costs *t);

#endif
