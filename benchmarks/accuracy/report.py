"""report.py - accuracy.csv (sweep.py) to plots and a markdown report.

For every scene: a Pareto plot (wall time against the primary error, one
line per scheme through its resolutions, the non-dominated runs circled)
and a table of every run; the Pareto front as "for this time budget, this
setting gives the least error"; the fitted order of convergence of each
metric per scheme (least squares of ln error against ln n over the
scheme's resolutions, three or more; error ~ n^-order); the targets of
plan.py against the runs at the target resolution; and whether every run
kept its snapshots finite and its energy within the scene's bound.

Usage: report.py accuracy.csv --md accuracy.md [--png-dir DIR]
                 [--command TEXT] [--machine TEXT]
"""
import argparse
import collections
import csv
import math
import os

import numpy as np

import plan

# The resolution at which each target is judged: the set-up where
# it names one (sod n = 32, Sedov 64^3; square and high-mach-sod, which
# have no accuracy target, at their highest common resolution).  Noh and
# Kelvin-Helmholtz, for which the issue names none, are judged at the
# highest resolution the scene's shipped scheme ran (plan.py);
# Gresho by its order of convergence only.
TARGET_RESOLUTION = {"sod": 32, "sedov": 64, "gresho": None, "square": 32,
                     "high-mach-sod": 32}


def target_resolution(runs, scene):
    if scene in TARGET_RESOLUTION:
        return TARGET_RESOLUTION[scene]
    shipped = [k[2] for k in runs if k[0] == scene and k[1] == plan.shipped(scene)]
    return max(shipped) if shipped else None


def load(path):
    runs = collections.OrderedDict()
    with open(path) as f:
        for row in csv.DictReader(f):
            key = (row["scene"], row["scheme"], int(row["resolution"]))
            run = runs.setdefault(key, {"wall_s": float(row["wall_s"]),
                                        "revision": row.get("revision", ""),
                                        "particles": int(row["particles"]),
                                        "steps": int(row["steps"]),
                                        "threads": int(row["threads"]),
                                        "value": {}, "error": {}})
            if row["metric"] == "refused":
                run["refused"] = row["value"]
                continue
            run["value"][row["metric"]] = float(row["value"])
            run["error"][row["metric"]] = float(row["error"])
    refused = {k: r["refused"] for k, r in runs.items() if "refused" in r}
    return {k: r for k, r in runs.items() if "refused" not in r}, refused


def pareto(points):
    """Indices of the points (time, error) no other point beats in both."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def front_of(runs, keys, metric, least):
    """The Pareto front of wall time against metric's error over the runs
    `keys`, leaving out the schemes that pair and the resolutions below
    `least`."""
    stable = [k for k in keys if k[1] not in plan.PAIRING and k[2] >= least]
    pts = [(runs[k]["wall_s"], runs[k]["error"].get(metric, math.nan)) for k in stable]
    return [stable[i] for i in pareto(pts) if math.isfinite(pts[i][1])]


def order_of(resolutions, errors):
    ok = [(n, e) for n, e in zip(resolutions, errors) if e > 0 and math.isfinite(e)]
    if len(ok) < 3:
        return math.nan
    n, e = np.log([p[0] for p in ok]), np.log([p[1] for p in ok])
    return -np.polyfit(n, e, 1)[0]


def fmt(x, digits=3):
    if isinstance(x, str):
        return x
    if not math.isfinite(x):
        return "–"
    return f"{x:.{digits}g}"


def plot_pareto(scene, runs, metric, front, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.8))
    keys = [k for k in runs if k[0] == scene]
    by_scheme = collections.defaultdict(list)
    for k in keys:
        by_scheme[k[1]].append(k)
    for scheme, ks in by_scheme.items():
        ks.sort(key=lambda k: k[2])
        xs = [runs[k]["wall_s"] for k in ks]
        ys = [runs[k]["error"].get(metric, math.nan) for k in ks]
        shipped = scheme == plan.shipped(scene)
        ax.plot(xs, ys, "k-o" if shipped else "-o", ms=4, lw=1.5 if shipped else 0.8,
                label=scheme + (" (shipped)" if shipped else "") +
                (" †pairs" if scheme in plan.PAIRING else ""))
        for x, y, k in zip(xs, ys, ks):
            ax.annotate(str(k[2]), (x, y), fontsize=6, xytext=(2, 2),
                        textcoords="offset points")
    ax.plot([runs[k]["wall_s"] for k in front],
            [runs[k]["error"][metric] for k in front], "o", mfc="none",
            mec="red", ms=10, label="Pareto front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall-clock time [s] (labels: resolution n)")
    ax.set_ylabel(f"error: {metric}")
    ax.set_title(f"{scene}: speed against error")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def scene_section(scene, runs, png_dir, md_dir):
    spec = plan.SCENES[scene]
    metrics = [m[0] for m in spec["metrics"]]
    keys = sorted((k for k in runs if k[0] == scene), key=lambda k: (k[1] != plan.shipped(scene), k[1], k[2]))
    if not keys:
        return [f"## {scene}", "", "No runs in the CSV.", ""], {}
    lines = [f"## {scene}", ""]
    primary = metrics[0]
    png = os.path.join(png_dir, f"accuracy-{scene}.png")
    least = spec.get("front_min_resolution", 0)
    front = front_of(runs, keys, primary, least)
    # A log-log plot needs a positive error (a --quick Kelvin-Helmholtz run
    # ends before the growth-rate window and has none).
    plottable = any(runs[k]["error"].get(primary, math.nan) > 0 for k in keys)
    try:
        if plottable:
            plot_pareto(scene, runs, primary, front, png)
            lines += [f"![{scene}]({os.path.relpath(png, md_dir)})", ""]
    except ImportError:
        pass
    lines += [f"Pareto front of `{primary}` (least error for a time budget; schemes "
              "marked † pair and are left out" +
              (f", and so are the runs below n = {least} (plan.py)" if least else "") +
              "):", "",
              "| wall [s] | scheme | n | " + primary + " |", "|---|---|---|---|"]
    for k in front:
        lines.append(f"| {fmt(runs[k]['wall_s'])} | {k[1]} | {k[2]} | "
                     f"{fmt(runs[k]['value'][primary])} |")
    lines += ["", "Every run (values as the analysis script prints them):", "",
              "| scheme | n | particles | steps | wall [s] | " + " | ".join(metrics) +
              " | energy_error | snapshots ok |",
              "|" + "---|" * (7 + len(metrics))]
    for k in keys:
        r = runs[k]
        vals = " | ".join(fmt(r["value"].get(m, math.nan)) for m in metrics)
        mark = " †" if k[1] in plan.PAIRING else ""
        lines.append(f"| {k[1]}{mark} | {k[2]} | {r['particles']} | {r['steps']} | "
                     f"{fmt(r['wall_s'])} | {vals} | {fmt(r['value'].get('energy_error', math.nan), 2)} | "
                     f"{'yes' if r['value'].get('snapshots_ok') == 1 else 'NO'} |")
    orders = {}
    lines += ["", "Fitted order of convergence (error ~ n^-order):", "",
              "| scheme | resolutions | " + " | ".join(metrics) + " |",
              "|" + "---|" * (2 + len(metrics))]
    for scheme in dict.fromkeys(k[1] for k in keys):
        ks = sorted((k for k in keys if k[1] == scheme), key=lambda k: k[2])
        if len(ks) < 3:
            continue
        ns = [k[2] for k in ks]
        row = [order_of(ns, [runs[k]["error"].get(m, math.nan) for k in ks]) for m in metrics]
        orders[scheme] = dict(zip(metrics, row))
        lines.append(f"| {scheme} | {', '.join(map(str, ns))} | " +
                     " | ".join(fmt(o, 2) for o in row) + " |")
    lines.append("")
    return lines, orders


def label(scene):
    """The scene's name in the targets table, with its own scheme when its
    defaults are not swiftsph's global ones."""
    own = plan.shipped(scene)
    return scene if own == plan.SHIPPED else f"{scene} (`{own}`)"


def targets_section(runs, orders):
    lines = ["## Targets", "",
             f"Judged on the shipped scheme (`{plan.SHIPPED}`, swiftsph's defaults; "
             "a scene whose own defaults differ names its scheme in the first column) at "
             "the scene's target resolution (convergence orders over all its "
             "resolutions).", "",
             "| scene | n | metric | measured | error | target (error) | holds |",
             "|---|---|---|---|---|---|---|"]
    for scene, spec in plan.SCENES.items():
        n = target_resolution(runs, scene)
        for name, _, target in spec["metrics"] + [("energy_error", "abs", spec["energy_bound"])]:
            if target is None or n is None:
                continue
            r = runs.get((scene, plan.shipped(scene), n))
            if r is None:
                lines.append(f"| {label(scene)} | {n} | {name} | not run | | ≤ {fmt(target)} | – |")
                continue
            err = r["error"].get(name, math.nan)
            holds = "yes" if err <= target else ("NO" if math.isfinite(err) else "–")
            lines.append(f"| {label(scene)} | {n} | {name} | {fmt(r['value'].get(name, math.nan))} | "
                         f"{fmt(err)} | ≤ {fmt(target)} | {holds} |")
    for scene, metric, minimum in (("sod", "L1_rho", 0.7), ("gresho", "L1_vphi", 0.5)):
        o = orders.get(scene, {}).get(plan.shipped(scene), {}).get(metric, math.nan)
        holds = "yes" if o >= minimum else ("NO" if math.isfinite(o) else "–")
        lines.append(f"| {label(scene)} | all | order of {metric} | {fmt(o, 2)} | | ≥ {minimum} | {holds} |")
    lines.append("")
    return lines


def stability_section(runs):
    lines = ["## Stability", "",
             "Every run: snapshots finite with h > 0 and u, rho ≥ 0 "
             "(check_snapshot.py on every snapshot), and the largest |energy error| "
             "over the runs against the scene's bound, the shipped scheme's "
             "largest, and the runs over the bound.", "",
             "| scene | runs | all snapshots ok | largest energy error | shipped scheme's | bound | over the bound |",
             "|---|---|---|---|---|---|---|"]
    for scene, spec in plan.SCENES.items():
        ks = [k for k in runs if k[0] == scene]
        if not ks:
            continue
        ok = all(runs[k]["value"].get("snapshots_ok") == 1 for k in ks)
        worst = max(runs[k]["error"].get("energy_error", math.nan) for k in ks)
        shipped = [runs[k]["error"].get("energy_error", math.nan) for k in ks
                   if k[1] == plan.shipped(scene)]
        over = [f"{k[1]} n={k[2]}" for k in ks
                if runs[k]["error"].get("energy_error", 0) > spec["energy_bound"]]
        lines.append(f"| {scene} | {len(ks)} | {'yes' if ok else 'NO'} | {fmt(worst, 2)} | "
                     f"{fmt(max(shipped), 2) if shipped else '–'} | "
                     f"{fmt(spec['energy_bound'])} | {', '.join(over) or 'none'} |")
    lines.append("")
    return lines


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv")
    p.add_argument("--md", required=True, help="markdown report to write")
    p.add_argument("--png-dir", default=None, help="default: beside the CSV")
    p.add_argument("--command", default="", help="the command that made the CSV")
    p.add_argument("--machine", default="", help="where it ran")
    args = p.parse_args()
    runs, refused = load(args.csv)
    png_dir = os.path.abspath(args.png_dir or os.path.dirname(os.path.abspath(args.csv)))
    md_dir = os.path.dirname(os.path.abspath(args.md))
    os.makedirs(png_dir, exist_ok=True)
    threads = sorted({r["threads"] for r in runs.values()})
    lines = ["# swiftsph: speed against error", "",
             f"Made by `{args.command}`, with the runs of earlier sweeps it reused "
             "(source revisions below)" + (f", on {args.machine}" if args.machine else "") +
             f"; threads per run: {', '.join(map(str, threads))}.  Wall times are of "
             "whole runs measured one after another, not side by side: read them as "
             "costs to within the machine's noise (tens of percent).  Schemes: "
             "benchmarks/accuracy/plan.py.", ""]
    revisions = collections.Counter(r["revision"] or "unrecorded" for r in runs.values())
    lines += ["Source revisions of the runs (a sweep reuses earlier runs with the "
              "same swiftsph arguments): " +
              ", ".join(f"{rev} ({count} runs)" for rev, count in sorted(revisions.items())) +
              ".", ""]
    body, all_orders = [], {}
    for scene in plan.SCENES:
        section, orders = scene_section(scene, runs, png_dir, md_dir)
        no = sorted((k for k in refused if k[0] == scene), key=lambda k: (k[1], k[2]))
        if no:
            section += ["Refused by swiftsph before the first step (" +
                        refused[no[0]].rstrip(".") + "): " +
                        ", ".join(f"{k[1]} n={k[2]}" for k in no) + ".", ""]
        body += section
        all_orders[scene] = orders
    lines += targets_section(runs, all_orders) + stability_section(runs) + body
    with open(args.md + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(args.md + ".tmp", args.md)
    print(f"report: wrote {args.md}")


if __name__ == "__main__":
    main()
