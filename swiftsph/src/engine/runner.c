/* runner.c - the scheduler's callback: runs one task of a step by its row
 * of the task table (task_types.h).  Every task touches only the particles
 * of its own cells (plus, for the ghost's few recomputed densities, reads of
 * positions that no task of this phase writes). */
#include "engine/runner.h"

#include "engine/engine.h"
#include "engine/task_types.h"

void runner_run_task(void *ctx, int type, void *data) {
  task_type(type)->run(ctx, data);
}
