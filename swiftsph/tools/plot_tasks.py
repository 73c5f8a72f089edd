#!/usr/bin/env python3
"""plot_tasks.py - the task timeline and per-type table of a swiftsph step.

Reads a task dump that `swiftsph -y N` writes (task_dump-stepS.dat in the run
directory, libquicksched's timing format: docs/timing-format.md), draws one
row per thread with one bar per task, coloured by task type, and prints a
table per task type: how many tasks ran, their total time, their share of
the step's thread time (threads x span, the span running from the start of
the scheduler's run to the end of its last task) and their mean duration.
The rest of the thread time is printed as "idle" (waiting for work, and the
scheduler's own cost).  docs/swiftsph/task-dumps.md explains the output.

An MPI run writes one dump per rank (task_dump_MPI-stepS.rankR.dat); given
several, the script draws one block of rows per rank (rank 0 at the top) on
one time axis and prints each rank's table, then the ranks' total.  Each
rank's times run from its own start of the step: the ranks' clocks are not
synchronised, so bars of different ranks line up only roughly.  One rank's
file alone is drawn as a dump of its own.

The library's MPI tasks (mpi_send, mpi_recv) last from posting the message
to a thread's noticing its completion; the thread works on other tasks
meanwhile, so their time is listed (share "-") but not counted as thread
time in "all" and "idle", and they are drawn as thin strips under their
thread's row.

Usage: plot_tasks.py DUMP [DUMP ...] [--out PNG] [--csv CSV] [--no-plot]
  --out PNG   the timeline (default: DUMP with .png for its extension; for
              several dumps the first one's name without .rankR)
  --csv CSV   also write the table as CSV (type,count,total_ms,share,mean_us;
              for several dumps rank,type,..., the total's rank "all")
  --no-plot   print the table only (no matplotlib needed)
"""
import argparse
import os
import re
import sys

import numpy as np

# The task types of swiftsph, indexed by the type number in the dump, each
# with its colour (an index into matplotlib's tab20 palette: a self task and
# its pair share a hue).  This is the script's only copy of enum task_type
# and of the names in the task table (swiftsph/src/engine/task_types.h,
# task_table.c): keep the order and the names the same as there.  A
# task_types.txt beside the dump (lines "NUMBER NAME", '#' comments) takes
# precedence for the names when it exists.
TASK_TYPES = (("drift", 14), ("sort", 0), ("density_self", 2),
              ("density_pair", 3), ("ghost", 4), ("force_self", 6),
              ("force_pair", 7), ("limiter", 12), ("kick2", 8),
              ("timestep", 10), ("kick1", 9), ("end_force", 13),
              ("grav_multipole", 16), ("grav_self", 10), ("grav_pair", 11), ("grav_long_range", 5),
              ("grav_mesh", 1), ("grav_down", 15), ("unpack_xv", 17),
              ("unpack_rho", 17), ("unpack_gparts", 17))
# Types that libquicksched reserves (docs/timing-format.md).
LIBRARY_TYPES = ((-2, "mpi_send", 18), (-3, "mpi_recv", 19))
COLOUR_INDEX = dict(TASK_TYPES + tuple((n, c) for _, n, c in LIBRARY_TYPES))
FORMAT_LINE = "libquicksched task timings, format 1"
# The rank and the step in the name of an MPI run's dump.
RANK_NAME = re.compile(r"\.rank(\d+)$")
STEP_NAME = re.compile(r"step(\d+)")


def parse_args(argv):
    p = argparse.ArgumentParser(
        description="Draw the per-thread task timeline of a swiftsph task "
                    "dump (or of one step's dumps of all MPI ranks) and "
                    "print the time per task type.")
    p.add_argument("dumps", nargs="+", metavar="DUMP",
                   help="task_dump-stepS.dat written by swiftsph -y N, or "
                        "the task_dump_MPI-stepS.rankR.dat of each rank")
    p.add_argument("--out", help="PNG to write (default: DUMP with .png; "
                                 "for several, the first without .rankR)")
    p.add_argument("--csv", help="also write the per-type table as CSV")
    p.add_argument("--no-plot", action="store_true",
                   help="only print the table")
    return p.parse_args(argv)


def type_names(dump_path):
    """Type number -> name, from task_types.txt beside the dump if any."""
    names = {number: name for number, (name, _) in enumerate(TASK_TYPES)}
    names.update((number, name) for number, name, _ in LIBRARY_TYPES)
    listing = os.path.join(os.path.dirname(dump_path) or ".", "task_types.txt")
    if os.path.exists(listing):
        with open(listing) as f:
            for line in f:
                fields = line.split("#", 1)[0].split()
                if len(fields) == 2:
                    names[int(fields[0])] = fields[1]
    return names


def name_of(names, type_number):
    return names.get(int(type_number), f"type_{type_number}")


def is_thread_time(type_numbers):
    """True where a task occupied its thread: every type but the library's
    (negative) MPI types, whose interval is a message in flight."""
    return np.asarray(type_numbers) >= 0


def read_dump(path):
    """(threads, rows): rows has columns task type thread start_ns end_ns."""
    try:
        with open(path) as f:
            first, second = f.readline(), f.readline()
    except OSError as e:
        sys.exit(f"plot_tasks: {path}: {e.strerror}")
    if FORMAT_LINE not in first:
        sys.exit(f"plot_tasks: {path}: not a libquicksched timing file "
                 f"(format 1); its first line is {first.strip()!r}")
    words = second.split()
    threads = int(words[words.index("threads") + 1])
    rows = np.loadtxt(path, comments="#", dtype=np.int64, ndmin=2)
    if rows.size == 0:
        sys.exit(f"plot_tasks: {path}: no task ran in this step")
    return max(threads, int(rows[:, 2].max()) + 1), rows


def rank_order(paths):
    """[(rank, path)] sorted by rank: the rank from each name's .rankR, or
    the position on the command line when a name has none."""
    ranks = []
    for position, path in enumerate(paths):
        found = RANK_NAME.search(os.path.splitext(path)[0])
        ranks.append((int(found.group(1)) if found else position, path))
    ranks.sort()
    for (r0, p0), (r1, p1) in zip(ranks, ranks[1:]):
        if r0 == r1:
            sys.exit(f"plot_tasks: {p0} and {p1} are both rank {r0}")
    # One step's files: ranks of different steps on one axis would mislead.
    steps = {}
    for _, path in ranks:
        found = STEP_NAME.search(os.path.basename(path))
        if found:
            steps.setdefault(int(found.group(1)), path)
    if len(steps) > 1:
        sys.exit("plot_tasks: the dumps are of different steps ("
                 + ", ".join(f"{p}: step {s}" for s, p in sorted(steps.items()))
                 + "); pass one step's file of each rank")
    return ranks


def table_rows(rows, capacity_ns, names):
    """Per-type rows (name, count, total_ms, share, mean_us), then 'all'
    and 'idle', the shares of capacity_ns (the thread time).  MPI types get
    share nan and stay out of 'all' and 'idle' (is_thread_time)."""
    capacity_ns = max(capacity_ns, 1.0)
    duration = (rows[:, 4] - rows[:, 3]).astype(float)
    table = []
    for t in np.unique(rows[:, 1]):
        d = duration[rows[:, 1] == t]
        share = d.sum() / capacity_ns if is_thread_time(t) else float("nan")
        table.append((name_of(names, t), d.size, d.sum() / 1e6, share,
                      d.mean() / 1e3))
    busy_d = duration[is_thread_time(rows[:, 1])]
    busy = busy_d.sum()
    table.append(("all", busy_d.size, busy / 1e6, busy / capacity_ns,
                  busy_d.mean() / 1e3 if busy_d.size else float("nan")))
    table.append(("idle", 0, (capacity_ns - busy) / 1e6,
                  (capacity_ns - busy) / capacity_ns, float("nan")))
    return table


def type_table(rows, threads, names):
    """Per-type rows (name, count, total_ms, share, mean_us), then 'all'
    and 'idle', and the step's span in ms."""
    span_ns = float(rows[:, 4].max())
    return table_rows(rows, threads * span_ns, names), span_ns / 1e6


def total_table(ranks, names):
    """The ranks' table together: their tasks over their summed thread time
    (each rank's threads x its own span)."""
    capacity_ns = sum(threads * float(rows[:, 4].max())
                      for _, _, threads, rows in ranks)
    rows = np.concatenate([rows for _, _, _, rows in ranks])
    return table_rows(rows, capacity_ns, names)


def print_table(path, table, threads, span_ms):
    """The table under its heading: PATH: N tasks on T threads, span S ms."""
    tasks = sum(count for _, count, *_ in table[:-2])
    print(f"{path}: {tasks} tasks on {threads} threads, "
          f"span {span_ms:.3f} ms")
    print(f"{'type':<14} {'count':>7} {'total ms':>10} {'share':>7} "
          f"{'mean us':>9}")
    for name, count, total, share, mean in table:
        count_text = f"{count:7d}" if name != "idle" else f"{'-':>7}"
        share_text = f"{'-':>7}" if np.isnan(share) else f"{100 * share:6.1f}%"
        mean_text = f"{mean:9.2f}" if not np.isnan(mean) else f"{'-':>9}"
        print(f"{name:<14} {count_text} {total:10.3f} {share_text} "
              f"{mean_text}")
    if any(np.isnan(share) for _, _, _, share, _ in table):
        print("(share -: MPI messages in flight, from posting to a thread's "
              "noticing completion; not thread time, not in all or idle)")


def print_ranks(ranks, tables, total):
    """Each rank's table, headed 'rank R: PATH: ...', then the total,
    headed 'all N ranks: ...' (the span there: the longest rank's)."""
    for (rank, path, threads, _), (table, span_ms) in zip(ranks, tables):
        print_table(f"rank {rank}: {path}", table, threads, span_ms)
        print()
    print_table(f"all {len(ranks)} ranks", total,
                sum(threads for _, _, threads, _ in ranks),
                max(span_ms for _, span_ms in tables))
    print("(all ranks: the shares are of the ranks' summed thread time, "
          "each rank's threads x its own span)")


def write_csv(path, tables):
    """tables: [(rank, table)]; rank None (one dump) leaves out the rank
    column, else a rank's number or 'all'."""
    with_rank = tables[0][0] is not None
    with open(path, "w") as f:
        f.write(("rank," if with_rank else "")
                + "type,count,total_ms,share,mean_us\n")
        for rank, table in tables:
            for name, count, total, share, mean in table:
                share_text = "" if np.isnan(share) else f"{share:.6f}"
                mean_text = "" if np.isnan(mean) else f"{mean:.3f}"
                f.write((f"{rank}," if with_rank else "")
                        + f"{name},{count},{total:.6f},{share_text},"
                        f"{mean_text}\n")


def colour_of(type_number, name):
    """A fixed colour per type, so that plots of different steps match."""
    import matplotlib.pyplot as plt
    palette = plt.get_cmap("tab20").colors
    return palette[COLOUR_INDEX.get(name, type_number) % len(palette)]


def draw_rows(ax, rows, threads, first_row, names, legend):
    """One rank's (or the one dump's) bars, its thread T in row first_row+T;
    legend: name -> colour, filled in."""
    start_ms, length_ms = rows[:, 3] / 1e6, (rows[:, 4] - rows[:, 3]) / 1e6
    mpi = not is_thread_time(rows[:, 1]).all()
    for t in np.unique(rows[:, 1]):
        name = name_of(names, t)
        colour = colour_of(int(t), name)
        # The tasks fill the row; with MPI tasks, the upper part, and each
        # MPI type a thin strip below (a message in flight, not work).
        if is_thread_time(t):
            low, height = (-0.4, 0.56) if mpi else (-0.4, 0.8)
        else:
            low, height = (0.17, 0.1) if t == -2 else (0.29, 0.1)
        for thread in range(threads):
            sel = (rows[:, 1] == t) & (rows[:, 2] == thread)
            ax.broken_barh(list(zip(start_ms[sel], length_ms[sel])),
                           (first_row + thread + low, height),
                           facecolors=colour)
        legend.setdefault(name, colour)


def plot_timeline(path, out, rows, threads, names):
    plot_ranks(out, [(None, path, threads, rows)], names,
               f"{os.path.basename(path)}: {rows.shape[0]} tasks on "
               f"{threads} threads")


def plot_ranks(out, ranks, names, title):
    """ranks: [(rank, path, threads, rows)]; rank None: a single dump, its
    rows labelled by thread alone."""
    import matplotlib
    matplotlib.use("Agg")  # a file, no display
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    total_rows = sum(threads for _, _, threads, _ in ranks)
    types = np.unique(np.concatenate([rows[:, 1] for *_, rows in ranks]))
    # tall enough for one row per thread and one legend line per type
    fig, ax = plt.subplots(
        figsize=(12, max(1.5 + 0.5 * total_rows, 0.8 + 0.28 * types.size)))
    legend, labels, first_row = {}, [], 0
    for rank, _, threads, rows in ranks:
        draw_rows(ax, rows, threads, first_row, names, legend)
        labels += [str(t) if rank is None else f"rank {rank} thread {t}"
                   for t in range(threads)]
        if first_row > 0:
            ax.axhline(first_row - 0.5, color="black", linewidth=0.8)
        first_row += threads
    several = len(ranks) > 1
    ax.set_xlabel("time since the start of " +
                  ("each rank's task run (its own clock) [ms]" if several
                   else "the step's task run [ms]"))
    ax.set_ylabel("rank, thread" if several else "thread")
    ax.set_yticks(range(total_rows))
    ax.set_yticklabels(labels)
    ax.set_ylim(total_rows - 0.5, -0.5)
    ax.set_xlim(0, max(rows[:, 4].max() for *_, rows in ranks) / 1e6)
    ax.set_title(title)
    ax.legend(handles=[Patch(color=c, label=n) for n, c in legend.items()],
              loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"wrote {out}")


def main_one(args):
    """One dump: the table and the timeline as they always were."""
    dump = args.dumps[0]
    names = type_names(dump)
    threads, rows = read_dump(dump)
    table, span_ms = type_table(rows, threads, names)
    print_table(dump, table, threads, span_ms)
    if args.csv:
        write_csv(args.csv, [(None, table)])
    if not args.no_plot:
        out = args.out or os.path.splitext(dump)[0] + ".png"
        plot_timeline(dump, out, rows, threads, names)


def main_ranks(args):
    """One dump per rank: each rank's table, the total, one timeline."""
    order = rank_order(args.dumps)
    # task_types.txt is written by rank 0 only; all ranks share the types.
    names = type_names(args.dumps[0])
    ranks = [(rank, path) + read_dump(path) for rank, path in order]
    tables = [type_table(rows, threads, names) for _, _, threads, rows in ranks]
    total = total_table(ranks, names)
    print_ranks(ranks, tables, total)
    if args.csv:
        write_csv(args.csv, [(rank, table) for (rank, *_), (table, _)
                             in zip(ranks, tables)] + [("all", total)])
    if not args.no_plot:
        first = os.path.splitext(order[0][1])[0]
        out = args.out or RANK_NAME.sub("", first) + ".png"
        step = STEP_NAME.search(os.path.basename(first))
        plot_ranks(out, ranks, names,
                   f"{'step ' + step.group(1) + ': ' if step else ''}"
                   f"{sum(rows.shape[0] for *_, rows in ranks)} tasks on "
                   f"{len(ranks)} ranks; each rank's times from its own "
                   f"start of the step (their clocks are not synchronised)")


def main(argv):
    args = parse_args(argv)
    if len(args.dumps) == 1:
        main_one(args)
    else:
        main_ranks(args)


if __name__ == "__main__":
    main(sys.argv[1:])
