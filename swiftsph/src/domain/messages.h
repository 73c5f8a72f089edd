/* messages.h - what the step's message tasks of proxy.c (gas) and
 * proxy_gravity.c (gparts) share: tags, priority, buffers.  Internal to
 * domain/. */
#ifndef SWIFTSPH_DOMAIN_MESSAGES_H
#define SWIFTSPH_DOMAIN_MESSAGES_H

#include "domain/domain.h"
#include "engine/engine.h"

/* The kinds of a top cell's messages (DOMAIN_TAGS of them). */
enum { KIND_XV, KIND_RHO, KIND_GPARTS };

/* Sends and receives are the first things a step's critical path waits
 * for on the other rank: they go ahead of any other ready task. */
#define MESSAGE_PRIORITY ((int64_t)1 << 40)

static inline int message_tag(int cell, int kind) { return DOMAIN_TAGS * cell + kind; }

static inline int top_index(const struct engine *e, const struct cell *T) {
  return (int)(T - e->space.top);
}

/* Buffer c of the set (nr_top of them, made at first use) holding at
 * least `bytes`; NULL when out of memory. */
struct domain_buffer *domain_buffer_ensure(struct domain_buffer **set, int nr_top,
                                           int c, size_t bytes);

#endif
