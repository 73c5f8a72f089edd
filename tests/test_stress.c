/*
 * test_stress.c - randomized stress test of libquicksched's scheduling rules.
 *
 * Each of thousands of random graphs has a random hierarchical resource tree
 * (random depth and fan-out), a random DAG of static tasks (random density,
 * task ids created out of dependency order), tasks that lock 0-3 and use 0-2
 * random resources, skipped tasks, and tasks that create dynamic tasks while
 * they run (with locks, skip flags, dependencies among themselves and on
 * not-yet-ready tasks; some of those create tasks again).  A few graphs get a
 * back edge and must fail with QSCHED_ERR_CYCLE without running anything.
 * Each graph runs 1-4 times on 1-4 threads, with skip flags and costs
 * changed between runs.
 *
 * Every task takes a value of one global atomic counter when it starts and
 * when it ends, and counts its executions.  After each run the checker fails
 * the graph if a non-skipped task did not run exactly once (skipped or never
 * created ones: zero times), if a task started before a task it depends on
 * ended (directly, through skipped tasks, or through its creator), or if two
 * tasks whose locked resources are equal or ancestor/descendant overlapped.
 * Inside the tasks, each lock also marks its resource and all ancestors in
 * atomic counters, so that a conflicting pair is caught while it happens.
 * With timers the recorded timings must agree with the dependencies too.
 *
 * Usage: test_stress [--seed S] [--graphs N] [--quick]   (default seed 1)
 */
#define _POSIX_C_SOURCE 200809L

#include <quicksched.h>

#include <inttypes.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAX_STATIC 400
#define MAX_NODES 1024
#define MAX_RES 48
#define MAX_EDGES 40000
#define MAX_LOCKS 3
#define MAX_USES 2
#define MAX_CHILDREN 3
#define MAX_DEPTH 2 /* static tasks, their children, their grandchildren */
#define NR_SCHEDULERS 4
#define WATCHDOG_SECONDS 60
#define MESSAGES_PER_KIND 5

/* ---- Random numbers (splitmix64) ----------------------------------------------- */

static uint64_t rng_next(uint64_t *state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

static int rng_below(uint64_t *state, int n) {
  return n <= 1 ? 0 : (int)(rng_next(state) % (uint64_t)n);
}

static double rng_real(uint64_t *state) { return (double)(rng_next(state) >> 11) * 0x1.0p-53; }

static int rng_chance(uint64_t *state, double p) { return rng_real(state) < p; }

/* ---- The model of one graph ---------------------------------------------------- */

struct node {
  int creator; /* -1 for static tasks */
  int depth;
  int type;
  int skip;
  int64_t cost;
  int spin;
  int nr_locks, locks[MAX_LOCKS];
  int nr_uses, uses[MAX_USES];
  int first_child, nr_children; /* dynamic tasks it creates, contiguous */
  int first_edge, nr_edges;     /* edges it adds while running, contiguous */
  /* Per run. */
  int id; /* qsched task id, -1 until created */
  atomic_int runs;
  long start, end;
  int thread;
};

struct edge {
  int before, after;
  int added_by; /* -1: static, else the node that adds it while running */
};

struct payload {
  int node;
  uint32_t magic;
};

struct graph {
  struct qsched *s;
  unsigned int flags;
  int nr_queues;
  int index;
  int nr_threads;
  int nr_static, nr_nodes, nr_res, nr_edges;
  int nr_static_edges; /* the first edges: the generated static ones */
  int res_parent[MAX_RES];
  int pos[MAX_STATIC]; /* static edges go from lower to higher pos */
  unsigned char anc_or_self[MAX_RES][MAX_RES]; /* [a][b]: a is b or above it */
  struct node nodes[MAX_NODES];
  struct edge edges[MAX_EDGES];
  int out_start[MAX_NODES + 1], out_list[MAX_EDGES]; /* static edges by before */
  int in_start[MAX_NODES + 1], in_list[MAX_EDGES];   /* all edges by after */
  /* Live, during a run. */
  atomic_long clock;
  atomic_int locked[MAX_RES]; /* locks held exactly on the resource */
  atomic_int marked[MAX_RES]; /* locks held on it or below it */
};

static struct graph g;

/* What the options ask for, and totals for the summary. */
static struct {
  uint64_t seed;
  int nr_graphs;
  int quick;
  int graphs_done;
  long runs, executed, dynamic, cycles;
} opt = {.seed = 1, .nr_graphs = -1};

/* ---- Reporting ------------------------------------------------------------------ */

/* The kinds of broken rules, counted apart; the first few of each print. */
enum kind {
  K_CALL, K_RUNS, K_ORDER, K_CONFLICT, K_LIVE_CONFLICT, K_TASK_ARGS, K_TIMINGS, K_STATE, NR_KINDS
};
static const char *const kind_names[NR_KINDS] = {
    "failed calls", "wrong execution counts", "dependencies broken", "lock conflicts",
    "lock conflicts seen live", "wrong task arguments", "wrong timings", "wrong state after a run"};
static atomic_int violations[NR_KINDS];

static void violation(enum kind kind, const char *fmt, ...) {
  if (atomic_fetch_add(&violations[kind], 1) >= MESSAGES_PER_KIND) return;
  char msg[256];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  fprintf(stderr, "graph %d (seed %" PRIu64 "): %s\n", g.index, opt.seed, msg);
}

static char watchdog_msg[160];

static void on_watchdog(int sig) {
  (void)sig;
  if (write(STDERR_FILENO, watchdog_msg, strlen(watchdog_msg)) < 0) _exit(2);
  _exit(2);
}

static void arm_watchdog(void) {
  snprintf(watchdog_msg, sizeof watchdog_msg,
           "test_stress: graph %d (seed %" PRIu64 ") hung for %d s on %d threads\n", g.index,
           opt.seed, WATCHDOG_SECONDS, g.nr_threads);
  alarm(WATCHDOG_SECONDS);
}

/* ---- Generating a graph ----------------------------------------------------------- */

static void gen_resources(uint64_t *rng) {
  double p_root = 0.05 + 0.4 * rng_real(rng);
  double p_chain = rng_real(rng);
  g.nr_res = rng_chance(rng, 0.1) ? 0 : 1 + rng_below(rng, MAX_RES);
  for (int r = 0; r < g.nr_res; r++) {
    if (r == 0 || rng_chance(rng, p_root))
      g.res_parent[r] = QSCHED_RES_NONE;
    else
      g.res_parent[r] = rng_chance(rng, p_chain) ? r - 1 : rng_below(rng, r);
    for (int a = 0; a < g.nr_res; a++) g.anc_or_self[a][r] = 0;
    for (int a = r; a != QSCHED_RES_NONE; a = g.res_parent[a]) g.anc_or_self[a][r] = 1;
  }
}

static int related(int a, int b) { return g.anc_or_self[a][b] || g.anc_or_self[b][a]; }

static int has(const int *list, int n, int value) {
  for (int i = 0; i < n; i++)
    if (list[i] == value) return 1;
  return 0;
}

/* Up to max distinct random resources into out[]; returns how many. */
static int pick_resources(uint64_t *rng, int max, int *out) {
  int n = 0, want = rng_below(rng, max + 1);
  if (want > g.nr_res) want = g.nr_res;
  while (n < want) {
    int r = rng_below(rng, g.nr_res);
    if (!has(out, n, r)) out[n++] = r;
  }
  return n;
}

static void init_node(uint64_t *rng, struct node *n, int creator, int max_locks, int max_uses,
                      int max_spin) {
  memset(n, 0, sizeof *n);
  n->creator = creator;
  n->depth = creator < 0 ? 0 : g.nodes[creator].depth + 1;
  n->type = rng_below(rng, 16);
  n->cost = rng_chance(rng, 0.1) ? 0 : rng_below(rng, 1000);
  n->spin = rng_below(rng, max_spin + 1);
  n->nr_locks = pick_resources(rng, max_locks, n->locks);
  n->nr_uses = pick_resources(rng, max_uses, n->uses);
  n->id = -1;
}

static int size_of_graph(uint64_t *rng) {
  int max = opt.quick ? MAX_STATIC / 2 : MAX_STATIC;
  int roll = rng_below(rng, 100);
  int n = roll < 70 ? 1 + rng_below(rng, 40) : roll < 95 ? 40 + rng_below(rng, 160)
                                                        : 200 + rng_below(rng, 200);
  return n < max ? n : max;
}

static void gen_static_nodes(uint64_t *rng, int max_spin) {
  double p_skip = rng_chance(rng, 0.5) ? 0 : 0.3 * rng_real(rng);
  g.nr_static = g.nr_nodes = size_of_graph(rng);
  for (int i = 0; i < g.nr_static; i++) {
    init_node(rng, &g.nodes[i], -1, MAX_LOCKS, MAX_USES, max_spin);
    g.nodes[i].skip = rng_chance(rng, p_skip);
  }
}

static int add_edge(int before, int after, int added_by) {
  if (g.nr_edges == MAX_EDGES) return 0;
  g.edges[g.nr_edges++] = (struct edge){before, after, added_by};
  return 1;
}

/* Edges a -> b whenever a comes before b in a random order, with a random
 * probability; a few of them twice. */
static void gen_static_edges(uint64_t *rng) {
  int n = g.nr_static, *pos = g.pos;
  double p = n <= 30 && rng_chance(rng, 0.2) ? 0.5 : 8.0 * rng_real(rng) / n;
  for (int i = 0; i < n; i++) pos[i] = i;
  for (int i = n - 1; i > 0; i--) {
    int j = rng_below(rng, i + 1), t = pos[i];
    pos[i] = pos[j];
    pos[j] = t;
  }
  g.nr_edges = 0;
  for (int a = 0; a < n; a++)
    for (int b = 0; b < n; b++)
      if (pos[a] < pos[b] && rng_chance(rng, p)) {
        add_edge(a, b, -1);
        if (rng_chance(rng, 0.02)) add_edge(a, b, -1);
      }
  g.nr_static_edges = g.nr_edges;
}

/* Static edges grouped by their before node. */
static void index_static_edges(void) {
  memset(g.out_start, 0, sizeof g.out_start);
  for (int e = 0; e < g.nr_static_edges; e++) g.out_start[g.edges[e].before + 1]++;
  for (int i = 0; i < g.nr_static; i++) g.out_start[i + 1] += g.out_start[i];
  int fill[MAX_STATIC];
  memcpy(fill, g.out_start, sizeof fill);
  for (int e = 0; e < g.nr_static_edges; e++) g.out_list[fill[g.edges[e].before]++] = e;
}

static int is_strict_ancestor(int a, int x) {
  for (x = g.nodes[x].creator; x >= 0; x = g.nodes[x].creator)
    if (x == a) return 1;
  return 0;
}

/* Whether edge e exists while node c runs, whatever else ran before. */
static int edge_exists_for(int e, int c) {
  return g.edges[e].added_by < 0 || is_strict_ancestor(g.edges[e].added_by, c);
}

/* Appends v to the breadth-first queue of waiting_for once. */
static void enqueue_once(int v, unsigned char *seen, int *queue, int *n) {
  if (seen[v]) return;
  seen[v] = 1;
  queue[(*n)++] = v;
}

/* The tasks that surely wait for c while c runs (so are not yet ready):
 * those reachable from c by edges that exist by then. */
static int waiting_for(int c, int *out) {
  static unsigned char seen[MAX_NODES];
  static int queue[MAX_NODES];
  int head = 0, n = 0;
  memset(seen, 0, (size_t)g.nr_nodes);
  enqueue_once(c, seen, queue, &n);
  while (head < n) {
    int u = queue[head++];
    if (u < g.nr_static)
      for (int k = g.out_start[u]; k < g.out_start[u + 1]; k++)
        enqueue_once(g.edges[g.out_list[k]].after, seen, queue, &n);
    for (int e = g.nr_static_edges; e < g.nr_edges; e++)
      if (g.edges[e].before == u && edge_exists_for(e, c))
        enqueue_once(g.edges[e].after, seen, queue, &n);
  }
  memcpy(out, queue + 1, sizeof(int) * (size_t)(n - 1));
  return n - 1;
}

/* The dynamic tasks node c creates, and the edges it adds for them: from an
 * earlier sibling to a later one, and from a child to a task waiting for c. */
static void gen_children_of(uint64_t *rng, int c, int max_spin) {
  static int targets[MAX_NODES];
  struct node *cn = &g.nodes[c];
  int nr_targets = waiting_for(c, targets);
  cn->first_child = g.nr_nodes;
  cn->nr_children = 1 + rng_below(rng, MAX_CHILDREN);
  if (g.nr_nodes + cn->nr_children > MAX_NODES) cn->nr_children = 0;
  cn->first_edge = g.nr_edges;
  for (int k = 0; k < cn->nr_children; k++) {
    int x = g.nr_nodes++;
    init_node(rng, &g.nodes[x], c, 2, 1, max_spin);
    g.nodes[x].skip = rng_chance(rng, 0.12);
    for (int j = 0; j < k; j++)
      if (rng_chance(rng, 0.3)) add_edge(cn->first_child + j, x, c);
    if (nr_targets > 0 && rng_chance(rng, 0.4)) add_edge(x, targets[rng_below(rng, nr_targets)], c);
  }
  cn->nr_edges = g.nr_edges - cn->first_edge;
}

static void gen_dynamic(uint64_t *rng, int max_spin) {
  double p_spawn = rng_chance(rng, 0.4) ? 0 : 0.3 * rng_real(rng);
  for (int c = 0; c < g.nr_nodes; c++) {
    double p = g.nodes[c].depth == 0 ? p_spawn : p_spawn / 2;
    if (g.nodes[c].depth < MAX_DEPTH && rng_chance(rng, p)) gen_children_of(rng, c, max_spin);
  }
}

/* All edges grouped by their after node (for the dependency check). */
static void index_all_edges(void) {
  memset(g.in_start, 0, sizeof g.in_start);
  for (int e = 0; e < g.nr_edges; e++) g.in_start[g.edges[e].after + 1]++;
  for (int i = 0; i < g.nr_nodes; i++) g.in_start[i + 1] += g.in_start[i];
  static int fill[MAX_NODES + 1];
  memcpy(fill, g.in_start, sizeof fill);
  for (int e = 0; e < g.nr_edges; e++) g.in_list[fill[g.edges[e].after]++] = e;
}

static void generate_graph(uint64_t *rng) {
  int max_spin = opt.quick ? 200 : rng_chance(rng, 0.3) ? 0 : rng_below(rng, 3000);
  gen_resources(rng);
  gen_static_nodes(rng, max_spin);
  gen_static_edges(rng);
  index_static_edges();
  gen_dynamic(rng, max_spin);
  index_all_edges();
}

/* ---- Handing the graph to the scheduler ------------------------------------------ */

static int expect_ok(int rc, const char *what, int node) {
  if (rc != QSCHED_OK)
    violation(K_CALL, "%s for task %d returned %d (%s)", what, node, rc, qsched_strerror(rc));
  return rc == QSCHED_OK;
}

static struct payload payload_of(int x) {
  return (struct payload){x, (uint32_t)x * 2654435761u ^ (uint32_t)g.index};
}

/* Adds node x as a task, with its locks and uses; n->id is its id. */
static void submit_node(int x) {
  struct node *n = &g.nodes[x];
  struct payload p = payload_of(x);
  n->id = qsched_addtask(g.s, n->type, n->skip ? QSCHED_TASK_SKIP : 0, &p, sizeof p, n->cost);
  if (n->id < 0) {
    violation(K_CALL, "qsched_addtask for task %d returned %d", x, n->id);
    return;
  }
  for (int i = 0; i < n->nr_locks; i++)
    expect_ok(qsched_addlock(g.s, n->id, n->locks[i]), "addlock", x);
  for (int i = 0; i < n->nr_uses; i++)
    expect_ok(qsched_adduse(g.s, n->id, n->uses[i]), "adduse", x);
}

static void submit_graph(uint64_t *rng) {
  qsched_reset(g.s);
  for (int r = 0; r < g.nr_res; r++) {
    int owner = rng_below(rng, g.nr_queues + 1) - 1;
    int id = qsched_addres(g.s, owner, g.res_parent[r]);
    if (id != r) violation(K_CALL, "qsched_addres gave %d for resource %d", id, r);
  }
  int start = rng_below(rng, g.nr_static);
  for (int k = 0; k < g.nr_static; k++) submit_node((start + k) % g.nr_static);
  for (int e = 0; e < g.nr_static_edges; e++)
    expect_ok(qsched_addunlock(g.s, g.nodes[g.edges[e].before].id, g.nodes[g.edges[e].after].id),
              "addunlock", g.edges[e].before);
}

/* ---- The task function ---------------------------------------------------------------- */

static int own_locks_below(const struct node *n, int r) {
  int k = 0;
  for (int i = 0; i < n->nr_locks; i++) k += g.anc_or_self[r][n->locks[i]];
  return k;
}

static int own_locks_on(const struct node *n, int r) {
  int k = 0;
  for (int i = 0; i < n->nr_locks; i++) k += n->locks[i] == r;
  return k;
}

/* Marks n's locks, then looks for another task holding a lock on the same
 * resource, below it, or above it. */
static void mark_locks(int x) {
  const struct node *n = &g.nodes[x];
  for (int i = 0; i < n->nr_locks; i++) {
    atomic_fetch_add(&g.locked[n->locks[i]], 1);
    for (int a = n->locks[i]; a != QSCHED_RES_NONE; a = g.res_parent[a])
      atomic_fetch_add(&g.marked[a], 1);
  }
  for (int i = 0; i < n->nr_locks; i++) {
    int r = n->locks[i];
    if (atomic_load(&g.marked[r]) > own_locks_below(n, r))
      violation(K_LIVE_CONFLICT,
                "task %d locked resource %d while another task held it or one below it", x, r);
    for (int a = g.res_parent[r]; a != QSCHED_RES_NONE; a = g.res_parent[a])
      if (atomic_load(&g.locked[a]) > own_locks_on(n, a))
        violation(K_LIVE_CONFLICT,
                  "task %d locked resource %d while another task held its ancestor %d", x, r, a);
  }
}

static void unmark_locks(int x) {
  const struct node *n = &g.nodes[x];
  for (int i = 0; i < n->nr_locks; i++) {
    atomic_fetch_sub(&g.locked[n->locks[i]], 1);
    for (int a = n->locks[i]; a != QSCHED_RES_NONE; a = g.res_parent[a])
      atomic_fetch_sub(&g.marked[a], 1);
  }
}

/* The node index in a task's data, or -1 if the data is not as submitted. */
static int node_of(const void *data) {
  struct payload p;
  /* Aligned as qsched_addtask promises: 8 bytes for a payload of up to 8. */
  if (data == NULL || (uintptr_t)data % (sizeof p <= 8 ? 8 : 16) != 0) return -1;
  memcpy(&p, data, sizeof p);
  if (p.node < 0 || p.node >= g.nr_nodes) return -1;
  struct payload want = payload_of(p.node);
  return p.magic == want.magic ? p.node : -1;
}

static void spin(int iterations) {
  for (volatile int i = 0; i < iterations; i++) {
  }
}

/* Creates node c's children, then adds the edges c is to add. */
static void spawn_children(int c) {
  const struct node *cn = &g.nodes[c];
  for (int k = 0; k < cn->nr_children; k++) submit_node(cn->first_child + k);
  for (int e = cn->first_edge; e < cn->first_edge + cn->nr_edges; e++)
    expect_ok(qsched_addunlock(g.s, g.nodes[g.edges[e].before].id, g.nodes[g.edges[e].after].id),
              "addunlock from a running task", c);
}

static void stress_fun(void *ctx, int type, void *data) {
  int x = node_of(data);
  int tid = qsched_thread_id();
  if (ctx != &g || x < 0) {
    violation(K_TASK_ARGS, "a task got ctx %p and data %p that it was not given", ctx, data);
    return;
  }
  struct node *n = &g.nodes[x];
  if (type != n->type)
    violation(K_TASK_ARGS, "task %d got type %d instead of %d", x, type, n->type);
  if (tid < 0 || tid >= g.nr_threads)
    violation(K_TASK_ARGS, "task %d saw qsched_thread_id() %d", x, tid);
  atomic_fetch_add(&n->runs, 1);
  mark_locks(x);
  n->start = atomic_fetch_add(&g.clock, 1);
  n->thread = tid;
  spin(n->spin);
  spawn_children(x);
  spin(n->spin);
  n->end = atomic_fetch_add(&g.clock, 1);
  unmark_locks(x);
  if (node_of(data) != x) violation(K_TASK_ARGS, "task %d's data changed while it ran", x);
}

/* ---- Checking a run ------------------------------------------------------------------- */

static unsigned char present[MAX_NODES], executed[MAX_NODES];

/* Which tasks existed in the run (dynamic ones only if their creator ran) and
 * which of them had to execute. */
static void compute_expected(void) {
  for (int x = 0; x < g.nr_nodes; x++) {
    int c = g.nodes[x].creator;
    present[x] = c < 0 || executed[c];
    executed[x] = present[x] && !g.nodes[x].skip;
  }
}

static int edge_existed(int e) { return g.edges[e].added_by < 0 || executed[g.edges[e].added_by]; }

static void check_counts(void) {
  for (int x = 0; x < g.nr_nodes; x++) {
    int runs = atomic_load(&g.nodes[x].runs);
    if (runs != executed[x])
      violation(K_RUNS, "task %d (%s%s) ran %d times", x,
                g.nodes[x].creator < 0 ? "static" : "dynamic",
                g.nodes[x].skip ? ", skipped" : "", runs);
  }
}

/* What check_waits_of walks: skipped tasks whose own waits count for v. */
static int walk_stack[MAX_NODES], walk_seen[MAX_NODES], walk_stamp, walk_top;

/* v waited for w: w ended before v started, or w was skipped and v waited
 * for what w waited for. */
static void waited_for(int v, int w) {
  if (w < 0 || walk_seen[w] == walk_stamp) return;
  walk_seen[w] = walk_stamp;
  if (!executed[w])
    walk_stack[walk_top++] = w;
  else if (g.nodes[w].end > g.nodes[v].start)
    violation(K_ORDER, "task %d started (at %ld) before task %d it waits for ended (at %ld)", v,
              g.nodes[v].start, w, g.nodes[w].end);
}

/* Every task that v had to wait for, directly or through skipped tasks (a
 * creator counts as a dependency of the tasks it created), ended before v
 * started. */
static void check_waits_of(int v) {
  walk_stamp++;
  walk_top = 0;
  walk_stack[walk_top++] = v;
  while (walk_top > 0) {
    int u = walk_stack[--walk_top];
    for (int k = g.in_start[u]; k < g.in_start[u + 1]; k++)
      if (edge_existed(g.in_list[k])) waited_for(v, g.edges[g.in_list[k]].before);
    waited_for(v, g.nodes[u].creator);
  }
}

static void check_dependencies(void) {
  for (int v = 0; v < g.nr_nodes; v++)
    if (executed[v] && atomic_load(&g.nodes[v].runs) == 1) check_waits_of(v);
}

static int overlap(int a, int b) {
  return g.nodes[a].start < g.nodes[b].end && g.nodes[b].start < g.nodes[a].end;
}

/* No two executed tasks with related locks overlapped. */
static void check_conflicts(void) {
  static int holders[MAX_RES][MAX_NODES], nr_holders[MAX_RES];
  memset(nr_holders, 0, sizeof nr_holders);
  for (int x = 0; x < g.nr_nodes; x++)
    for (int i = 0; executed[x] && i < g.nodes[x].nr_locks; i++) {
      int r = g.nodes[x].locks[i];
      holders[r][nr_holders[r]++] = x;
    }
  for (int r1 = 0; r1 < g.nr_res; r1++)
    for (int r2 = r1; r2 < g.nr_res; r2++) {
      if (!related(r1, r2)) continue;
      for (int i = 0; i < nr_holders[r1]; i++)
        for (int j = r1 == r2 ? i + 1 : 0; j < nr_holders[r2]; j++) {
          int a = holders[r1][i], b = holders[r2][j];
          if (a != b && overlap(a, b))
            violation(K_CONFLICT, "tasks %d (lock %d) and %d (lock %d) overlapped", a, r1, b, r2);
        }
    }
}

/* With timers: executed static tasks have sane timings that respect the
 * static dependencies; skipped ones have none. */
static void check_timings(void) {
  static int64_t start[MAX_STATIC], end[MAX_STATIC];
  static unsigned char timed[MAX_STATIC];
  for (int x = 0; x < g.nr_static; x++) {
    int thread = -5, rc = qsched_task_timing(g.s, g.nodes[x].id, &start[x], &end[x], &thread);
    timed[x] = expect_ok(rc, "qsched_task_timing", x) && executed[x];
    if (rc != QSCHED_OK) continue;
    if (!executed[x] && (thread != -1 || start[x] != 0 || end[x] != 0))
      violation(K_TIMINGS, "skipped task %d has timing %" PRId64 "..%" PRId64 " on thread %d", x,
                start[x], end[x], thread);
    if (executed[x] && (start[x] < 0 || end[x] < start[x] || thread != g.nodes[x].thread))
      violation(K_TIMINGS, "task %d has timing %" PRId64 "..%" PRId64 " on thread %d (ran on %d)",
                x, start[x], end[x], thread, g.nodes[x].thread);
  }
  for (int e = 0; e < g.nr_edges; e++) {
    int a = g.edges[e].before, b = g.edges[e].after;
    if (g.edges[e].added_by < 0 && timed[a] && timed[b] && end[a] > start[b])
      violation(K_TIMINGS,
                "timings: task %d started at %" PRId64 " before task %d ended at %" PRId64, b,
                start[b], a, end[a]);
  }
}

static void check_run(void) {
  compute_expected();
  check_counts();
  check_dependencies();
  check_conflicts();
  for (int r = 0; r < g.nr_res; r++)
    if (atomic_load(&g.locked[r]) != 0 || atomic_load(&g.marked[r]) != 0)
      violation(K_STATE, "resource %d still marked after the run", r);
  /* The run's dynamic tasks are still counted until the graph next changes. */
  int nr_present = 0;
  for (int x = 0; x < g.nr_nodes; x++) nr_present += present[x];
  if (qsched_nr_tasks(g.s) != nr_present)
    violation(K_STATE, "qsched_nr_tasks is %d after the run, not %d", qsched_nr_tasks(g.s),
              nr_present);
  if (g.flags & (QSCHED_FLAG_TIMERS | QSCHED_FLAG_MEASURED_COSTS)) check_timings();
  for (int x = 0; x < g.nr_nodes; x++) opt.executed += executed[x];
  for (int x = g.nr_static; x < g.nr_nodes; x++) opt.dynamic += executed[x];
}

/* ---- Running ----------------------------------------------------------------------- */

static void clear_run_records(void) {
  atomic_store(&g.clock, 0);
  for (int x = 0; x < g.nr_nodes; x++) {
    struct node *n = &g.nodes[x];
    atomic_store(&n->runs, 0);
    n->start = n->end = -1;
    n->thread = -2;
    if (n->creator >= 0) n->id = -1;
  }
}

static int run_graph(uint64_t *rng) {
  g.nr_threads = 1 + rng_below(rng, 4);
  clear_run_records();
  arm_watchdog();
  int rc = qsched_run(g.s, g.nr_threads, stress_fun, &g);
  alarm(0);
  opt.runs++;
  return rc;
}

/* Between runs: flip a skip flag, change a cost, add a dependency (in the
 * order that keeps the graph acyclic) or add a lock. */
static void mutate_one(uint64_t *rng) {
  int x = rng_below(rng, g.nr_static), y = rng_below(rng, g.nr_static);
  int r = rng_below(rng, g.nr_res);
  struct node *n = &g.nodes[x];
  switch (rng_below(rng, 4)) {
    case 0:
      n->skip = !n->skip;
      expect_ok(qsched_task_setskip(g.s, n->id, n->skip), "qsched_task_setskip", x);
      break;
    case 1:
      n->cost = rng_below(rng, 5000);
      expect_ok(qsched_task_setcost(g.s, n->id, n->cost), "qsched_task_setcost", x);
      break;
    case 2:
      if (g.pos[x] < g.pos[y] && add_edge(x, y, -1))
        expect_ok(qsched_addunlock(g.s, n->id, g.nodes[y].id), "addunlock between runs", x);
      break;
    default:
      if (g.nr_res > 0 && n->nr_locks < MAX_LOCKS && !has(n->locks, n->nr_locks, r)) {
        n->locks[n->nr_locks++] = r;
        expect_ok(qsched_addlock(g.s, n->id, r), "addlock between runs", x);
      }
  }
}

static void mutate(uint64_t *rng) {
  int changes = rng_below(rng, 1 + g.nr_static / 4);
  for (int k = 0; k < changes; k++) mutate_one(rng);
  index_all_edges();
}

/* A back edge closes a cycle: the run must fail without running anything. */
static void run_cyclic_graph(uint64_t *rng) {
  const struct edge *e = &g.edges[rng_below(rng, g.nr_static_edges)];
  expect_ok(qsched_addunlock(g.s, g.nodes[e->after].id, g.nodes[e->before].id),
            "addunlock (back edge)", e->after);
  int rc = run_graph(rng);
  if (rc != QSCHED_ERR_CYCLE) violation(K_CALL, "a graph with a cycle ran with result %d", rc);
  for (int x = 0; x < g.nr_nodes; x++)
    if (atomic_load(&g.nodes[x].runs) != 0)
      violation(K_RUNS, "task %d ran in a graph with a cycle", x);
  opt.cycles++;
}

static void run_acyclic_graph(uint64_t *rng) {
  int nr_runs = rng_chance(rng, 0.3) ? 2 + rng_below(rng, 3) : 1;
  for (int k = 0; k < nr_runs; k++) {
    if (k > 0) mutate(rng);
    int rc = run_graph(rng);
    if (rc != QSCHED_OK) {
      violation(K_CALL, "qsched_run returned %d (%s)", rc, qsched_strerror(rc));
      return;
    }
    check_run();
  }
}

static struct qsched *schedulers[NR_SCHEDULERS];
static const unsigned int scheduler_flags[NR_SCHEDULERS] = {
    QSCHED_FLAG_NONE, QSCHED_FLAG_TIMERS, QSCHED_FLAG_MEASURED_COSTS, QSCHED_FLAG_NONE};

/* Scheduler k has k + 1 queues; now and then one is destroyed and made anew. */
static void pick_scheduler(uint64_t *rng) {
  int k = rng_below(rng, NR_SCHEDULERS);
  if (schedulers[k] != NULL && rng_chance(rng, 0.02)) {
    qsched_destroy(schedulers[k]);
    schedulers[k] = NULL;
  }
  if (schedulers[k] == NULL) schedulers[k] = qsched_create(k + 1, scheduler_flags[k]);
  if (schedulers[k] == NULL) {
    fprintf(stderr, "test_stress: qsched_create(%d, %u) failed\n", k + 1, scheduler_flags[k]);
    exit(1);
  }
  g.s = schedulers[k];
  g.flags = scheduler_flags[k];
  g.nr_queues = k + 1;
}

static void stress_one(int index) {
  uint64_t rng = opt.seed ^ ((uint64_t)index * 0xd1b54a32d192ed03ull);
  rng_next(&rng);
  g.index = index;
  pick_scheduler(&rng);
  generate_graph(&rng);
  submit_graph(&rng);
  if (g.nr_static_edges > 0 && rng_chance(&rng, 0.02))
    run_cyclic_graph(&rng);
  else
    run_acyclic_graph(&rng);
}

static void usage(void) {
  fprintf(stderr, "usage: test_stress [--seed S] [--graphs N] [--quick]\n");
  exit(2);
}

static void parse_args(int argc, char **argv) {
  for (int i = 1; i < argc; i++) {
    char *end = NULL;
    if (strcmp(argv[i], "--quick") == 0) {
      opt.quick = 1;
    } else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      opt.seed = strtoull(argv[++i], &end, 0);
      if (*end != '\0') usage();
    } else if (strcmp(argv[i], "--graphs") == 0 && i + 1 < argc) {
      opt.nr_graphs = (int)strtol(argv[++i], &end, 0);
      if (*end != '\0' || opt.nr_graphs < 0) usage();
    } else {
      usage();
    }
  }
  if (opt.nr_graphs < 0) opt.nr_graphs = opt.quick ? 1500 : 4000;
}

int main(int argc, char **argv) {
  parse_args(argc, argv);
  signal(SIGALRM, on_watchdog);
  printf("test_stress: seed %" PRIu64 ", %d graphs%s\n", opt.seed, opt.nr_graphs,
         opt.quick ? " (quick)" : "");
  fflush(stdout);
  for (; opt.graphs_done < opt.nr_graphs; opt.graphs_done++) stress_one(opt.graphs_done);
  for (int k = 0; k < NR_SCHEDULERS; k++) qsched_destroy(schedulers[k]);
  int bad = 0;
  for (int k = 0; k < NR_KINDS; k++) {
    int n = atomic_load(&violations[k]);
    if (n > 0) printf("test_stress: %d %s\n", n, kind_names[k]);
    bad += n;
  }
  printf("test_stress: %s: %d graphs, %ld runs, %ld tasks executed (%ld dynamic), %ld cycles "
         "detected, %d violations (seed %" PRIu64 ")\n",
         bad ? "FAILED" : "ok", opt.graphs_done, opt.runs, opt.executed, opt.dynamic, opt.cycles,
         bad,
         opt.seed);
  return bad ? 1 : 0;
}
