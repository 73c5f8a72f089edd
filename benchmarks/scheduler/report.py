#!/usr/bin/env python3
"""report.py - turns the scheduler benchmark suite's scheduler.csv into PNG
plots, a summary table on stdout and, optionally, a markdown report.

The CSV (benchmarks/run-scheduler.sh) has one row per measurement,

    system,case,threads,metric,value,rep,param

from the drivers sched_bench_<system> (driver.c says what each metric and
param is), from the QR and Barnes-Hut examples (metric seconds) and from
the scaling model (system qsched_model, simulate.c).  Every figure shown is
the median over the repetitions of one (system, case, threads, metric,
param), with its spread: min-max and (max - min) / median.  Where a
measurement has several params (the width of the graph, say), the one with
the most rows is shown, except for the efficiency sweeps, which are drawn
over their params (the task duration).  Systems or cases that are not in
the CSV are reported as not measured (skipped).

Sections: (a) per-task overhead, (b) METG, (c) conflicts, (d) QR and
Barnes-Hut, (e) the scaling model, and the targets, each checked against the
data.  Plots go to --plots-dir (default: beside the CSV); with --markdown,
they are also copied to --assets-dir (default: the markdown's path without
.md) and referenced from the markdown by relative path.

Needs numpy and matplotlib (Debian's /usr/bin/python3 has them; the suite
runs this script with it).

Usage: report.py CSV [--plots-dir DIR] [--markdown FILE] [--assets-dir DIR]
                     [--command TEXT] [--machine TEXT] [--date TEXT]
"""
import argparse
import csv
import math
import os
import shutil
import sys
from collections import defaultdict

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (after choosing the backend)
from matplotlib.ticker import LogFormatter  # noqa: E402

SYSTEMS = ["qsched", "openmp", "tbb", "starpu"]
OVERHEAD_CASES = ["trivial", "chain", "stencil_1d", "tree", "fft", "random_nearest"]
OVERHEAD_METRICS = ["build_run_ns_per_task", "rerun_ns_per_task"]
CONFLICT_CASES = ["conflict_pairs", "conflict_tree"]
APP_CASES = ["qr", "barnes_hut"]
APP_SYSTEMS = ["qsched", "openmp"]
THREADS = [1, 2]
MODEL = "qsched_model"
SKIPPED = "not measured (skipped)"
COLORS = {"qsched": "C0", "openmp": "C1", "tbb": "C2", "starpu": "C3"}


# ---- data --------------------------------------------------------------------


class Stat:
    """Median and spread of the repetitions of one measurement."""

    def __init__(self, values):
        self.median = float(np.median(values))
        self.lo, self.hi, self.n = min(values), max(values), len(values)

    @property
    def spread(self):
        return (self.hi - self.lo) / self.median if self.median else math.nan


class Data:
    """The CSV's rows as lists of values per (system, case, threads, metric, param)."""

    def __init__(self, path):
        self.rows = defaultdict(list)
        self.by_rep = defaultdict(dict)  # the same values by repetition
        self.nr_rows = 0
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                self.nr_rows += 1
                value = to_float(row["value"])
                if value is None or not math.isfinite(value):
                    continue
                key = (row["system"], row["case"], int(row["threads"]), row["metric"],
                       row.get("param") or "")
                self.rows[key].append(value)
                self.by_rep[key][row["rep"]] = value

    def params(self, system, case, threads, metric):
        """The params measured, with how many rows each."""
        return {k[4]: len(v) for k, v in self.rows.items()
                if k[:4] == (system, case, threads, metric)}

    def stat(self, system, case, threads, metric, param=None):
        """The Stat of a measurement, or None; param None: the most measured one."""
        if param is None:
            params = self.params(system, case, threads, metric)
            if not params:
                return None
            param = max(params, key=params.get)
        values = self.rows.get((system, case, threads, metric, param))
        return Stat(values) if values else None

    def has_system(self, system):
        return any(k[0] == system for k in self.rows)

    def model_cases(self):
        return sorted({k[1] for k in self.rows if k[0] == MODEL})


def to_float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


# ---- formatting --------------------------------------------------------------


def fmt(x):
    """3 significant digits, without exponents in the usual ranges."""
    if x is None or not math.isfinite(x):
        return "n/a"
    if x == 0 or 1e-3 <= abs(x) < 1e6:
        return f"{x:.3g}" if abs(x) < 1000 else f"{x:.0f}"
    return f"{x:.2e}"


def fmt_or_skipped(x):
    return SKIPPED if x is None else fmt(x)


def pct(x):
    return "n/a" if x is None or not math.isfinite(x) else f"{100 * x:.1f}%"


def plain_log_axis(axis):
    """A log axis labelled 200, 300, ... rather than 2 x 10^2."""
    axis.set_major_formatter(LogFormatter(labelOnlyBase=False))
    axis.set_minor_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(2, 0.5)))


def cell(stat):
    if stat is None:
        return SKIPPED
    spread = "n/a" if not math.isfinite(stat.spread) else f"{100 * stat.spread:.0f}%"
    return f"{fmt(stat.median)} ({fmt(stat.lo)}–{fmt(stat.hi)}, {spread}, n={stat.n})"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def present(data, systems):
    return [s for s in systems if data.has_system(s)]


# ---- (a) per-task overhead ---------------------------------------------------


def overhead_tables(data):
    lines = []
    for metric in OVERHEAD_METRICS:
        rows = [[case, t] + [cell(data.stat(s, case, t, metric)) for s in SYSTEMS]
                for case in OVERHEAD_CASES for t in THREADS]
        lines += [f"**{metric}** (ns per task, empty tasks; median (min–max, spread, reps))", ""]
        lines += table(["case", "threads"] + SYSTEMS, rows) + [""]
    return lines


def plot_overhead(data, path):
    fig, axes = plt.subplots(2, 2, figsize=(13, 8), sharey="row", squeeze=False)
    systems = present(data, SYSTEMS)
    x = np.arange(len(OVERHEAD_CASES))
    width = 0.8 / max(1, len(systems))
    for row, metric in enumerate(OVERHEAD_METRICS):
        for col, t in enumerate(THREADS):
            ax = axes[row][col]
            for i, s in enumerate(systems):
                bars(ax, x + (i - (len(systems) - 1) / 2) * width, width,
                     [data.stat(s, c, t, metric) for c in OVERHEAD_CASES], s)
            ax.set_xticks(x, OVERHEAD_CASES, rotation=20)
            ax.set_yscale("log")
            plain_log_axis(ax.yaxis)
            ax.set_title(f"{metric}, {t} thread{'s' if t > 1 else ''}")
            ax.set_ylabel("ns per task")
            ax.grid(axis="y", which="both", alpha=0.3)
    legend_above(fig, axes[0][0])
    save(fig, path)


def legend_above(fig, ax):
    fig.legend(*ax.get_legend_handles_labels(), loc="upper center", ncol=4)
    fig.tight_layout(rect=(0, 0, 1, 0.94))


def bars(ax, xs, width, stats, system):
    """Median bars with min-max error bars; missing ones are left out."""
    pts = [(x, st) for x, st in zip(xs, stats) if st is not None]
    if not pts:
        return
    med = np.array([st.median for _, st in pts])
    err = np.array([[st.median - st.lo for _, st in pts], [st.hi - st.median for _, st in pts]])
    ax.bar([x for x, _ in pts], med, width, yerr=err, capsize=2, label=system,
           color=COLORS.get(system))


def save(fig, path):
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---- (b) METG -----------------------------------------------------------------


def efficiency_curve(data, system, case, threads):
    """(granularity us, median efficiency) points of an efficiency sweep, by
    task duration (param); the x is the measured granularity where there is
    one, else the task duration."""
    points = []
    for param in data.params(system, case, threads, "efficiency"):
        eff = data.stat(system, case, threads, "efficiency", param)
        gran = data.stat(system, case, threads, "granularity_us", param)
        x = gran.median if gran else to_float(param)
        if x:
            points.append((x, eff.median))
    return sorted(points)


def sweeps(data):
    """(system, case, threads) of every efficiency sweep in the CSV."""
    return sorted({k[:3] for k in data.rows if k[3] == "efficiency" and k[0] in SYSTEMS},
                  key=lambda k: (SYSTEMS.index(k[0]), k[1], k[2]))


def metg_tables(data):
    stats = {(s, t): data.stat(s, "stencil_1d", t, "metg50_us") for s in SYSTEMS for t in THREADS}
    rows = [[s, t, cell(st)] for (s, t), st in stats.items() if t == 2 or st]
    return (["**METG(50%)** on stencil_1d, µs (Task Bench's minimum effective task granularity: "
             "the task granularity at which efficiency falls to 50%; lower is better)", ""]
            + table(["system", "threads", "METG(50%) µs"], rows) + [""])


def plot_metg(data, path):
    fig, ax = plt.subplots(figsize=(8, 5))
    for system, case, threads in sweeps(data):
        pts = efficiency_curve(data, system, case, threads)
        if pts:
            ax.plot(*zip(*pts), "o-", color=COLORS.get(system),
                    label=f"{system} {case} {threads} threads")
    ax.axhline(0.5, color="k", ls="--", lw=1, label="50%")
    ax.set_xscale("log")
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("task granularity, µs (wall × threads / tasks)")
    ax.set_ylabel("efficiency")
    ax.set_title("METG: efficiency against task granularity")
    ax.grid(which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


# ---- (c) conflicts --------------------------------------------------------------


def conflict_tables(data):
    rows = [[case, t, metric] + [cell(data.stat(s, case, t, metric)) for s in SYSTEMS]
            for case in CONFLICT_CASES for t in THREADS
            for metric in ("tasks_per_s", "idle_fraction")]
    return (["**Conflicts**: tasks per second and idle fraction "
             "(1 - task time / (threads × wall))", ""]
            + table(["case", "threads", "metric"] + SYSTEMS, rows) + [""])


def grouped_bars(ax, data, groups, systems, metric):
    """Bars of one metric per group (case, threads), one per system."""
    shown = present(data, systems)
    x = np.arange(len(groups))
    width = 0.8 / max(1, len(shown))
    for i, s in enumerate(shown):
        bars(ax, x + (i - (len(shown) - 1) / 2) * width, width,
             [data.stat(s, c, t, metric) for c, t in groups], s)
    ax.set_xticks(x, [f"{c}\n{t} thr" for c, t in groups])
    ax.grid(axis="y", which="both", alpha=0.3)


def plot_conflicts(data, path):
    groups = [(c, t) for c in CONFLICT_CASES for t in THREADS]
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.5))
    grouped_bars(left, data, groups, SYSTEMS, "tasks_per_s")
    left.set_yscale("log")
    plain_log_axis(left.yaxis)
    left.set_ylabel("tasks per second")
    left.set_title("throughput")
    grouped_bars(right, data, groups, SYSTEMS, "idle_fraction")
    right.set_ylabel("idle fraction")
    right.set_title("idle fraction")
    legend_above(fig, left)
    save(fig, path)


# ---- (d) QR and Barnes-Hut ------------------------------------------------------


def speedup(data, system, case, threads):
    """Median time on 1 thread over that on `threads`, both taken over the
    repetitions that measured both (the full suite runs the paper's cases
    on 1 thread in fewer repetitions, and the machine's speed drifts)."""
    t1 = data.by_rep.get((system, case, 1, "seconds", ""), {})
    tp = data.by_rep.get((system, case, threads, "seconds", ""), {})
    reps = t1.keys() & tp.keys()
    if not reps:
        return None
    return float(np.median([t1[r] for r in reps]) / np.median([tp[r] for r in reps]))


def app_tables(data):
    rows = [[case, t] + [cell(data.stat(s, case, t, "seconds")) for s in APP_SYSTEMS]
            for case in APP_CASES for t in THREADS]
    rows += [[case, "speedup 1→2"] + [fmt_or_skipped(speedup(data, s, case, 2))
                                      for s in APP_SYSTEMS] for case in APP_CASES]
    return (["**QR and Barnes–Hut** (the QuickSched paper's examples), seconds per run", ""]
            + table(["case", "threads"] + APP_SYSTEMS, rows) + [""])


def plot_apps(data, path):
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.5))
    grouped_bars(left, data, [(c, t) for c in APP_CASES for t in THREADS], APP_SYSTEMS, "seconds")
    left.set_ylabel("seconds per run")
    left.set_title("time")
    shown = present(data, APP_SYSTEMS)
    x = np.arange(len(APP_CASES))
    width = 0.8 / max(1, len(shown))
    for i, s in enumerate(shown):
        pts = [(xi, speedup(data, s, c, 2)) for xi, c in zip(x, APP_CASES)]
        pts = [(xi + (i - (len(shown) - 1) / 2) * width, sp) for xi, sp in pts if sp]
        if pts:
            right.bar(*zip(*pts), width, label=s, color=COLORS.get(s))
    right.axhline(2, color="k", ls="--", lw=1)
    right.set_xticks(x, APP_CASES)
    right.set_ylabel("speedup, 2 threads over 1")
    right.set_title("speedup (dashed: ideal)")
    right.grid(axis="y", alpha=0.3)
    legend_above(fig, left)
    save(fig, path)


# ---- (e) the scaling model ------------------------------------------------------


def model_series(data, case, metric):
    """(P, median value) of the model's rows of one metric for one case."""
    return sorted((k[2], float(np.median(v))) for k, v in data.rows.items()
                  if k[0] == MODEL and k[1] == case and k[3] == metric)


def model_limits(data, case):
    """P -> the bound that limits (the param of model_bound_efficiency)."""
    return {k[2]: k[4] for k in data.rows
            if k[0] == MODEL and k[1] == case and k[3] == "model_bound_efficiency"}


def closest_param(params, target):
    """The param nearest target in log scale (or the first if target is unknown)."""
    numeric = [p for p in params if to_float(p)]
    if not numeric:
        return None
    if not target:
        return numeric[0]
    return min(numeric, key=lambda p: abs(math.log(to_float(p) / target)))


def measured_efficiency(data, case, threads, task_us):
    """libquicksched's measured efficiency for a modelled case, and how it was
    got: an efficiency sweep's point nearest the model's task size, else
    1 - idle fraction, else the speedup over 1 thread / threads."""
    for metric, how in (("efficiency", "efficiency"), ("idle_fraction", "1 - idle fraction")):
        param = closest_param(data.params("qsched", case, threads, metric), task_us)
        if param is not None:
            st = data.stat("qsched", case, threads, metric, param)
            value = st.median if metric == "efficiency" else 1 - st.median
            return value, f"{how} at {fmt(to_float(param))} µs tasks"
    sp = speedup(data, "qsched", case, threads)
    return (sp / threads, "speedup / threads") if sp else (None, None)


def task_us(data, case):
    st = data.stat(MODEL, case, 1, "model_task_us")
    return st.median if st else None


def plot_model(data, path):
    fig, ax = plt.subplots(figsize=(8, 5))
    for i, case in enumerate(data.model_cases()):
        color = f"C{i}"
        eff = model_series(data, case, "model_efficiency")
        bound = model_series(data, case, "model_bound_efficiency")
        if eff:
            ax.plot(*zip(*eff), "-", color=color, label=f"{case}: model")
        if bound:
            ax.plot(*zip(*bound), ":", color=color, label=f"{case}: bound")
        for t in THREADS:
            value, _ = measured_efficiency(data, case, t, task_us(data, case))
            if value is not None:
                ax.plot([t], [value], "o", color=color, ms=7, mec="k", label=f"{case}: measured")
    ax.set_xscale("log", base=2)
    cores = sorted({P for case in data.model_cases()
                    for P, _ in model_series(data, case, "model_efficiency")})
    if cores:
        ax.set_xticks(cores, [str(P) for P in cores])
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("cores P (1-2: measured, markers)")
    ax.set_ylabel("efficiency (task time / (P × makespan))")
    ax.set_title("Scaling model: simulated strong-scaling efficiency")
    ax.grid(which="both", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))  # one "measured" entry per case
    ax.legend(unique.values(), unique.keys(), fontsize=8)
    fig.tight_layout()
    save(fig, path)


def model_tables(data):
    lines = []
    for case in data.model_cases():
        lines += model_case_table(data, case)
    if not lines:
        lines = [f"Scaling model: {SKIPPED}.", ""]
    return lines


def model_case_table(data, case):
    series = {m: dict(model_series(data, case, m)) for m in
              ("model_efficiency", "model_bound_efficiency", "idle_fraction",
               "conflict_idle_fraction", "critical_path_fraction", "model_speedup")}
    limits = model_limits(data, case)
    rows = []
    for P, eff in sorted(series["model_efficiency"].items()):
        loss = losses(series, P)
        rows.append([P, fmt(series["model_speedup"].get(P)), pct(eff),
                     f"{pct(series['model_bound_efficiency'].get(P))} ({limits.get(P, 'n/a')})",
                     pct(loss["overhead"]), pct(loss["waiting for locks"]),
                     pct(loss["nothing ready"]), pct(series["critical_path_fraction"].get(P))])
    overhead = data.stat(MODEL, case, 1, "model_overhead_ns")
    lines = [f"**{case}** (mean task {fmt(task_us(data, case))} µs, "
             f"{fmt(overhead.median if overhead else None)} ns overhead charged per task)", ""]
    lines += table(["P", "speedup", "efficiency", "bound (limit)", "lost: overhead",
                    "lost: waiting for locks", "lost: nothing ready",
                    "critical path / makespan"], rows)
    lines += ["", model_summary(series, limits)]
    for t in THREADS:
        value, how = measured_efficiency(data, case, t, task_us(data, case))
        if value is not None:
            lines.append(f"Measured on {t} thread{'s' if t > 1 else ''}: {pct(value)} ({how}).")
    return lines + [""]


def losses(series, P):
    """Where the core time that is not task work goes, at P cores."""
    idle, locks = series["idle_fraction"].get(P, 0), series["conflict_idle_fraction"].get(P, 0)
    return {"overhead": 1 - series["model_efficiency"][P] - idle, "waiting for locks": locks,
            "nothing ready": idle - locks}


def model_summary(series, limits):
    """What limits the modelled scaling, in a sentence."""
    eff = sorted(series["model_efficiency"].items())
    if not eff:
        return ""
    low = [P for P, e in eff if e < 0.5]
    P = low[0] if low else eff[-1][0]
    where = f"falls below 50% at P = {P}" if low else f"stays above 50% up to P = {P}"
    loss = losses(series, P)
    parts = ", ".join(f"{pct(v)} {k}" for k, v in sorted(loss.items(), key=lambda kv: -kv[1]))
    return (f"Efficiency {where}; there the core time lost is {parts}, and the bound that "
            f"limits is {limits.get(P, 'n/a').replace('_', ' ')}.")


# ---- targets -------------------------------------------------------------------


def check(rows, name, ok, detail):
    """A row of the targets table; ok None means not measured."""
    verdict = SKIPPED if ok is None else ("holds" if ok else "does not hold")
    rows.append([name, detail if ok is not None else "", verdict])


def ratio(a, b):
    return a.median / b.median if a and b and b.median else None


def overhead_targets(data, rows):
    q = {(m, t): data.stat("qsched", "stencil_1d", t, m) for m in OVERHEAD_METRICS for t in THREADS}
    for metric, limit in zip(OVERHEAD_METRICS, (150, 100)):
        st = q[(metric, 1)]
        check(rows, f"qsched stencil_1d 1 thread {metric} ≤ {limit} ns",
              st and st.median <= limit, st and f"{fmt(st.median)} ns")
    for metric in OVERHEAD_METRICS:
        for t in THREADS:
            r = ratio(data.stat("tbb", "stencil_1d", t, metric), q[(metric, t)])
            check(rows, f"qsched faster than tbb, stencil_1d {t} thr {metric}", r and r > 1,
                  r and f"tbb / qsched = {fmt(r)}")
            r = ratio(data.stat("openmp", "stencil_1d", t, metric), q[(metric, t)])
            check(rows, f"qsched ≥ 3× faster than openmp, stencil_1d {t} thr {metric}",
                  r and r >= 3, r and f"openmp / qsched = {fmt(r)}")
        r = ratio(q[(metric, 2)], q[(metric, 1)])
        check(rows, f"qsched stencil_1d {metric}: 2 threads ≤ 1.5 × 1 thread", r and r <= 1.5,
              r and f"2 thr / 1 thr = {fmt(r)}")


def metg_targets(data, rows):
    q = data.stat("qsched", "stencil_1d", 2, "metg50_us")
    for other in ("openmp", "starpu"):
        o = data.stat(other, "stencil_1d", 2, "metg50_us")
        check(rows, f"qsched METG(50%) on stencil_1d below {other}'s (2 threads)",
              q and o and q.median < o.median,
              q and o and f"{fmt(q.median)} vs {fmt(o.median)} µs")


def app_targets(data, rows):
    for case in APP_CASES:
        q, o = data.stat("qsched", case, 2, "seconds"), data.stat("openmp", case, 2, "seconds")
        check(rows, f"{case} at 2 threads at least as fast as openmp",
              q and o and q.median <= o.median, q and o and f"{fmt(q.median)} vs {fmt(o.median)} s")


def targets(data):
    rows = []
    overhead_targets(data, rows)
    metg_targets(data, rows)
    app_targets(data, rows)
    return rows


# ---- the report ----------------------------------------------------------------

PLOTS = [("overhead.png", "Per-task overhead", plot_overhead, overhead_tables),
         ("metg.png", "METG", plot_metg, metg_tables),
         ("conflicts.png", "Conflicts", plot_conflicts, conflict_tables),
         ("apps.png", "QR and Barnes–Hut", plot_apps, app_tables),
         ("scaling.png", "Scaling model", plot_model, model_tables)]

MODEL_NOTE = ("The model (benchmarks/scheduler/simulate.c) replays task graphs recorded with "
              "measured task costs on P simulated cores under libquicksched's policy, charging "
              "each task a fixed scheduling overhead.  Efficiency is task time / (P × makespan); "
              "the bound is the best that max(work / P, critical path, conflicts) allows, and "
              "the lost core time is split into overhead, cores idle while a ready task waits "
              "for a lock, and cores idle with nothing ready.  The markers are measured on this "
              "machine (the way each is derived is given under its table).")


def sections(data, image_dir):
    """Markdown lines of every section; image_dir: the PNGs' path from the markdown."""
    lines = ["## Targets", ""] + table(["target", "measured", "verdict"], targets(data)) + [""]
    for png, title, _, tables in PLOTS:
        lines += [f"## {title}", ""]
        if image_dir is not None:
            lines += [f"![{title}]({image_dir}/{png})", ""]
        if png == "scaling.png":
            lines += [MODEL_NOTE, ""]
        lines += tables(data)
    return lines


def header(args, data):
    lines = ["# Scheduler benchmarks", ""]
    if args.command:
        lines.append(f"Command: `{args.command}`  ")
    if args.machine:
        lines.append(f"Machine: {args.machine}  ")
    if args.date:
        lines.append(f"Date: {args.date}  ")
    lines += [f"Data: {os.path.basename(args.csv)}, {data.nr_rows} rows.  Each cell is the median "
              "over repetitions (min–max, (max − min) / median, number of repetitions).", ""]
    return lines


def write_markdown(args, data, plots):
    md_dir = os.path.dirname(os.path.abspath(args.markdown))
    assets = args.assets_dir or os.path.splitext(args.markdown)[0]
    os.makedirs(assets, exist_ok=True)
    for path in plots:
        shutil.copy(path, assets)
    rel = os.path.relpath(os.path.abspath(assets), md_dir)
    with open(args.markdown, "w") as f:
        f.write("\n".join(header(args, data) + sections(data, rel)) + "\n")


def parse_args(argv):
    p = argparse.ArgumentParser(description="Plots and tables from the scheduler suite's CSV.")
    p.add_argument("csv", help="scheduler.csv")
    p.add_argument("--plots-dir", help="where the PNGs go (default: beside the CSV)")
    p.add_argument("--markdown", help="write the report here, e.g. docs/results/scheduler.md")
    p.add_argument("--assets-dir", help="copies of the PNGs for the markdown "
                   "(default: the markdown's path without .md)")
    p.add_argument("--command", help="the command that produced the CSV")
    p.add_argument("--machine", help="a description of the machine")
    p.add_argument("--date", help="when it was measured")
    return p.parse_args(argv)


def main(argv):
    args = parse_args(argv)
    data = Data(args.csv)
    plots_dir = args.plots_dir or os.path.dirname(os.path.abspath(args.csv))
    os.makedirs(plots_dir, exist_ok=True)
    plots = []
    for png, _, plot, _ in PLOTS:
        plots.append(os.path.join(plots_dir, png))
        plot(data, plots[-1])
    print("\n".join(header(args, data) + sections(data, None)))
    if args.markdown:
        write_markdown(args, data, plots)


if __name__ == "__main__":
    main(sys.argv[1:])
