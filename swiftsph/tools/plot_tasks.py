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

Usage: plot_tasks.py DUMP [--out PNG] [--csv CSV] [--no-plot]
  --out PNG   the timeline (default: DUMP with .png for its extension)
  --csv CSV   also write the table as CSV (type,count,total_ms,share,mean_us)
  --no-plot   print the table only (no matplotlib needed)
"""
import argparse
import os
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
              ("grav_mesh", 1), ("grav_down", 15))
# Types that libquicksched reserves (docs/timing-format.md).
LIBRARY_TYPES = ((-2, "mpi_send", 18), (-3, "mpi_recv", 19))
COLOUR_INDEX = dict(TASK_TYPES + tuple((n, c) for _, n, c in LIBRARY_TYPES))
FORMAT_LINE = "libquicksched task timings, format 1"


def parse_args(argv):
    p = argparse.ArgumentParser(
        description="Draw the per-thread task timeline of a swiftsph task "
                    "dump and print the time per task type.")
    p.add_argument("dump", help="task_dump-stepS.dat written by swiftsph -y N")
    p.add_argument("--out", help="PNG to write (default: DUMP with .png)")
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


def type_table(rows, threads, names):
    """Per-type rows (name, count, total_ms, share, mean_us), then 'all'
    and 'idle', and the step's span in ms."""
    span_ns = float(rows[:, 4].max())
    capacity_ns = max(threads * span_ns, 1.0)
    duration = (rows[:, 4] - rows[:, 3]).astype(float)
    table = []
    for t in np.unique(rows[:, 1]):
        d = duration[rows[:, 1] == t]
        table.append((name_of(names, t), d.size, d.sum() / 1e6,
                      d.sum() / capacity_ns, d.mean() / 1e3))
    busy = duration.sum()
    table.append(("all", duration.size, busy / 1e6, busy / capacity_ns,
                  duration.mean() / 1e3))
    table.append(("idle", 0, (capacity_ns - busy) / 1e6,
                  (capacity_ns - busy) / capacity_ns, float("nan")))
    return table, span_ns / 1e6


def print_table(path, table, threads, span_ms):
    print(f"{path}: {table[-2][1]} tasks on {threads} threads, "
          f"span {span_ms:.3f} ms")
    print(f"{'type':<14} {'count':>7} {'total ms':>10} {'share':>7} "
          f"{'mean us':>9}")
    for name, count, total, share, mean in table:
        count_text = f"{count:7d}" if name != "idle" else f"{'-':>7}"
        mean_text = f"{mean:9.2f}" if name != "idle" else f"{'-':>9}"
        print(f"{name:<14} {count_text} {total:10.3f} {100 * share:6.1f}% "
              f"{mean_text}")


def write_csv(path, table):
    with open(path, "w") as f:
        f.write("type,count,total_ms,share,mean_us\n")
        for name, count, total, share, mean in table:
            mean_text = "" if np.isnan(mean) else f"{mean:.3f}"
            f.write(f"{name},{count},{total:.6f},{share:.6f},{mean_text}\n")


def colour_of(type_number, name):
    """A fixed colour per type, so that plots of different steps match."""
    import matplotlib.pyplot as plt
    palette = plt.get_cmap("tab20").colors
    return palette[COLOUR_INDEX.get(name, type_number) % len(palette)]


def plot_timeline(path, out, rows, threads, names):
    import matplotlib
    matplotlib.use("Agg")  # a file, no display
    import matplotlib.pyplot as plt
    types = np.unique(rows[:, 1])
    # tall enough for one row per thread and one legend line per type
    fig, ax = plt.subplots(
        figsize=(12, max(1.5 + 0.5 * threads, 0.8 + 0.28 * types.size)))
    from matplotlib.patches import Patch
    start_ms, length_ms = rows[:, 3] / 1e6, (rows[:, 4] - rows[:, 3]) / 1e6
    legend = []
    for t in types:
        name = name_of(names, t)
        colour = colour_of(int(t), name)
        for thread in range(threads):
            sel = (rows[:, 1] == t) & (rows[:, 2] == thread)
            ax.broken_barh(list(zip(start_ms[sel], length_ms[sel])),
                           (thread - 0.4, 0.8), facecolors=colour)
        legend.append(Patch(color=colour, label=name))
    ax.set_xlabel("time since the start of the step's task run [ms]")
    ax.set_ylabel("thread")
    ax.set_yticks(range(threads))
    ax.set_ylim(threads - 0.5, -0.5)
    ax.set_xlim(0, rows[:, 4].max() / 1e6)
    ax.set_title(f"{os.path.basename(path)}: {rows.shape[0]} tasks on "
                 f"{threads} threads")
    ax.legend(handles=legend, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              fontsize="small")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"wrote {out}")


def main(argv):
    args = parse_args(argv)
    names = type_names(args.dump)
    threads, rows = read_dump(args.dump)
    table, span_ms = type_table(rows, threads, names)
    print_table(args.dump, table, threads, span_ms)
    if args.csv:
        write_csv(args.csv, table)
    if not args.no_plot:
        out = args.out or os.path.splitext(args.dump)[0] + ".png"
        plot_timeline(args.dump, out, rows, threads, names)


if __name__ == "__main__":
    main(sys.argv[1:])
