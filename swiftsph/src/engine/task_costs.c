/* task_costs.c - the hash table of measured task costs (task_costs.h).
 * Linear probing on a hash of the two cell addresses and the type; the
 * table doubles when it is half full. */
#include "engine/task_costs.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static size_t hash(int type, const struct cell *ci, const struct cell *cj) {
  uint64_t h = (uint64_t)(uintptr_t)ci * 0x9E3779B97F4A7C15ull;
  h ^= (uint64_t)(uintptr_t)cj * 0xC2B2AE3D27D4EB4Full + (uint64_t)type;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  return (size_t)(h ^ (h >> 32));
}

/* The slot of the key, or the empty slot where it would go. */
static struct task_cost_entry *find(const struct task_costs *t, int type,
                                    const struct cell *ci,
                                    const struct cell *cj) {
  size_t mask = t->capacity - 1;
  for (size_t i = hash(type, ci, cj) & mask;; i = (i + 1) & mask) {
    struct task_cost_entry *s = &t->slots[i];
    if (!s->ci || (s->ci == ci && s->cj == cj && s->type == type)) return s;
  }
}

float task_costs_get(const struct task_costs *t, int type, const struct cell *ci,
                     const struct cell *cj) {
  if (!t->capacity) return 0;
  const struct task_cost_entry *s = find(t, type, ci, cj);
  return s->ci ? s->cost : 0;
}

static int grow(struct task_costs *t) {
  size_t cap = t->capacity ? 2 * t->capacity : 4096;
  struct task_cost_entry *old = t->slots;
  size_t old_cap = t->capacity;
  t->slots = calloc(cap, sizeof *t->slots);
  if (!t->slots) {
    t->slots = old;
    return -1;
  }
  t->capacity = cap;
  for (size_t i = 0; i < old_cap; i++)
    if (old[i].ci) *find(t, old[i].type, old[i].ci, old[i].cj) = old[i];
  free(old);
  return 0;
}

int task_costs_set(struct task_costs *t, int type, const struct cell *ci,
                   const struct cell *cj, float cost) {
  if (2 * (t->used + 1) > t->capacity && grow(t)) return -1;
  struct task_cost_entry *s = find(t, type, ci, cj);
  if (!s->ci) t->used++;
  *s = (struct task_cost_entry){ci, cj, type, cost};
  return 0;
}

void task_costs_clear(struct task_costs *t) {
  if (t->slots) memset(t->slots, 0, t->capacity * sizeof *t->slots);
  t->used = 0;
}

void task_costs_free(struct task_costs *t) {
  free(t->slots);
  *t = (struct task_costs){NULL, 0, 0};
}
