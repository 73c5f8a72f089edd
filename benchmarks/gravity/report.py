"""report.py - gravity.csv (sweep.py) to Pareto plots and a markdown report.

Per scene: a table of every setting (MAC with theta_cr or epsilon_fmm):
the wall time per all-active step of swiftsph and of SWIFT at each thread
count (medians over the repetitions; the ratio swiftsph / SWIFT of the two
medians, both measured in this run), and each code's force error on step 1
(median, 90% and 99% of |a - a_exact| / |a_exact| of the checked
particles); the Pareto front of each code (time at the largest thread
count against the 99th percentile: the settings no other setting beats in
both); the time of the direct sum over all particles beside it (swiftsph:
measured, a step with exact forces for every particle minus the same step
checking none; SWIFT: its own force check's time scaled from the checked
particles to all, the median over its runs); a PNG per scene
(gravity-SCENE.png).  Runs that failed, steps that were not all active
and times missing are listed, not hidden.

Usage: report.py gravity.csv --md gravity.md [--png-dir DIR]
                 [--meta gravity-meta.json] [--command TEXT] [--machine TEXT]
"""
import argparse
import collections
import csv
import datetime
import json
import os
import statistics

import plan


def load(path):
    """{scene: {"n": particles, "runs": {(code, setting, threads):
    {metric: [values]}}, "direct": {...}}}."""
    scenes = collections.OrderedDict()
    with open(path) as f:
        for r in csv.DictReader(f):
            sc = scenes.setdefault(r["scene"], {"n": int(r["particles"]),
                                                "runs": collections.OrderedDict(),
                                                "direct": {}})
            if r["mac"] == "-":
                sc["direct"].setdefault(r["metric"], []).append(
                    (int(r["threads"]), float(r["value"])))
                continue
            setting = (r["mac"], float(r["theta_cr"]), float(r["epsilon_fmm"]))
            key = (r["code"], setting, int(r["threads"]))
            sc["runs"].setdefault(key, collections.defaultdict(list))[
                r["metric"]].append(float(r["value"]))
    return scenes


def med(values):
    return statistics.median(values) if values else None


def fmt(v, spec):
    return "–" if v is None else format(v, spec)


def settings_of(sc):
    return list(dict.fromkeys(k[1] for k in sc["runs"]))


def metric(sc, code, setting, threads, name):
    """Median of a metric; for the errors (measured once per setting,
    whatever the thread count) from any run of the setting."""
    if threads is None:
        vals = [v for (c, s, t), m in sc["runs"].items()
                if c == code and s == setting for v in m.get(name, [])]
        return med(vals)
    return med(sc["runs"].get((code, setting, threads), {}).get(name, []))


def pareto(points):
    """The points (time, error, label) that no other beats in both."""
    front = []
    for p in sorted(points):
        if not front or p[1] < front[-1][1]:
            front.append(p)
    return front


def table(header, lines):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return out + ["| " + " | ".join(line) + " |" for line in lines]


def scene_report(name, sc, threads, png):
    codes = [c for c in ("swiftsph", "swift") if any(k[0] == c for k in sc["runs"])]
    settings = settings_of(sc)
    md = [f"## {name}: {sc['n']:,} particles", ""]
    head = ["setting"]
    for t in threads:
        head += [f"swiftsph {t}T [ms]"] + ([f"SWIFT {t}T [ms]", f"ratio {t}T"]
                                            if "swift" in codes else [])
    for c in codes:
        head += [f"{'SWIFT' if c == 'swift' else c} median / 90% / 99%"]
    lines = []
    for s in settings:
        line = [plan.label(*s)]
        for t in threads:
            ours = metric(sc, "swiftsph", s, t, "ms_per_step")
            line.append(fmt(ours, ".1f"))
            if "swift" in codes:
                theirs = metric(sc, "swift", s, t, "ms_per_step")
                line.append(fmt(theirs, ".1f"))
                line.append(fmt(ours / theirs if ours and theirs else None, ".2f"))
        for c in codes:
            e = [metric(sc, c, s, None, k) for k in ("a_median", "a_p90", "a_p99")]
            line.append(" / ".join(fmt(v, ".2e") for v in e))
        lines.append(line)
    md += table(head, lines)
    md += ["", "Times: the median over the repetitions of each run's median "
           "\"Wall-clock time [ms]\" of its all-active steps 1..S (step 0 left "
           "out); ratio = swiftsph / SWIFT.  Errors: |a − a_exact| / |a_exact| "
           "on step 1 of the checked particles (swiftsph from its own "
           "check; SWIFT from its force-check build's files).", ""]

    t_max = max(threads)
    fronts = {}
    for c in codes:
        pts = [(metric(sc, c, s, t_max, "ms_per_step"), metric(sc, c, s, None, "a_p99"),
                plan.label(*s)) for s in settings]
        pts = [p for p in pts if p[0] is not None and p[1] is not None]
        fronts[c] = (pts, pareto(pts))
        md.append(f"Pareto front of {'SWIFT' if c == 'swift' else c} "
                  f"({t_max} thread{'s' if t_max > 1 else ''}, ms/step against "
                  f"99th-percentile error): " +
                  ("; ".join(f"{p[2]} ({p[0]:.1f} ms, {p[1]:.2e})" for p in fronts[c][1])
                   or "no complete setting") + ".")
        md.append("")

    direct = sc["direct"]
    if "direct_s" in direct:
        t, secs = direct["direct_s"][0]
        md.append(f"Direct summation over all {sc['n']:,} particles, swiftsph "
                  f"(`--gravity-force-checks 1`, {t} thread{'s' if t > 1 else ''}, "
                  f"measured as the process time of one step with it minus the same with "
                  f"`--gravity-force-checks 1000000000000`, which checks no particle): "
                  f"{secs:.2f} s.")
    def swift_values(key):
        return [v for (c, s, t), m in sc["runs"].items() if c == "swift"
                for v in m.get(key, [])]

    est = swift_values("direct_s_estimate")
    if est:
        md.append(f"SWIFT's own force check, scaled from its checked particles "
                  f"to all (median of {len(est)} runs at {t_max} thread"
                  f"{'s' if t_max > 1 else ''}): {med(est):.2f} s.")
    agree = swift_values("exact_agreement_p99")
    if agree:
        md.append(f"The two codes' exact forces (swiftsph's check and SWIFT's, for "
                  f"the same particles on step 1) differ by at most {max(agree):.1e} "
                  f"at the 99th percentile over the {len(agree)} settings: errors well "
                  f"above that are the codes' own, not their references'.")
    md.append("")

    notes = []
    for (c, s, t), m in sc["runs"].items():
        who = f"{'SWIFT' if c == 'swift' else c} {plan.label(*s)} at {t} thread(s)"
        if m.get("failed"):
            notes.append(f"{who}: {len(m['failed'])} run(s) failed "
                         f"(exit status {', '.join(str(int(v)) for v in m['failed'])})")
        if m.get("all_active") and min(m["all_active"]) < 1:
            notes.append(f"{who}: a measured step did not update every particle")
    for c in codes:
        flags = [(sum(m.get("rebuild_flags", [])), sum(m.get("steps", [])))
                 for (cc, s, t), m in sc["runs"].items() if cc == c and "ms_per_step" in m]
        if flags:
            what = ("steps that rebuilt the tree" if c == "swift"
                    else "steps that rebuilt the cells")
            md.append(f"{'SWIFT' if c == 'swift' else c}: {int(sum(f for f, _ in flags))} "
                      f"of {int(sum(n for _, n in flags))} timed steps are {what} "
                      f"(bit 0 of timesteps.txt's Props).")
    md.append("")
    if notes:
        md += ["Notes:", ""] + [f"- {n}" for n in notes] + [""]

    if png:
        plot(name, sc, fronts, t_max, png)
        md += [f"![{name}]({os.path.basename(png)})", ""]
    return md


def plot(name, sc, fronts, t_max, path):
    import warnings
    with warnings.catch_warnings():  # a pip matplotlib beside Debian's warns about Axes3D
        warnings.simplefilter("ignore")
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    style = {"swiftsph": ("C0", "o"), "swift": ("C3", "s")}
    for c, (pts, front) in fronts.items():
        colour, marker = style[c]
        who = "SWIFT" if c == "swift" else c
        ax.scatter([p[1] for p in pts], [p[0] for p in pts], color=colour,
                   marker=marker, label=who, zorder=3)
        for p in pts:
            ax.annotate(p[2], (p[1], p[0]), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
        if front:
            ax.plot([p[1] for p in front], [p[0] for p in front], color=colour,
                    lw=1, zorder=2, label=f"{who} Pareto front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("99th percentile of |a − a_exact| / |a_exact| (step 1)")
    ax.set_ylabel(f"wall time per all-active step [ms], {t_max} thread(s)")
    ax.set_title(f"{name}, {sc['n']:,} particles")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("--md", required=True)
    ap.add_argument("--png-dir")
    ap.add_argument("--meta")
    ap.add_argument("--command", default="benchmarks/run-gravity.sh")
    ap.add_argument("--machine", default="")
    a = ap.parse_args()
    meta = json.load(open(a.meta)) if a.meta and os.path.exists(a.meta) else {}
    scenes = load(a.csv)
    threads = sorted({k[2] for sc in scenes.values() for k in sc["runs"]})
    md = ["# Gravity benchmark: swiftsph and SWIFT on the same initial conditions", "",
          f"Measured {datetime.date.today()} with `{a.command}` on {a.machine}.", ""]
    if meta.get("load_start") is not None:
        md += [f"1-minute load average of the machine at the start and the end "
               f"of the sweep: {meta['load_start']:.2f} and {meta.get('load_end', 0):.2f} "
               f"(on {os.cpu_count()} CPUs; other work running beside the sweep "
               f"slows both codes' runs alike only on average).", ""]
    ver = meta.get("swift_version", {})
    if meta.get("swiftsph_version"):
        rev = f", source tree {meta['revision']}" if meta.get("revision") else ""
        md.append(f"- swiftsph: {meta['swiftsph_version']} ({meta.get('swiftsph', '')}{rev})")
    if ver:
        md.append(f"- SWIFT: {ver.get('Version', '?')}, revision {ver.get('Revision', '?')}, "
                  f"configured with {ver.get('Config. options', '?')} "
                  f"({meta.get('swift', '')}; force errors from "
                  f"{meta.get('swift_checks') or 'no force-check build'})")
    for sname, s in meta.get("scenes", {}).items():
        md.append(f"- {sname}: `{s['ics']}`, {s['particles']:,} particles, "
                  f"{'periodic with the PM mesh' if s['periodic'] else 'open box'}, "
                  f"TimeIntegration:dt_max {s['dt_max']:g} (every particle active "
                  f"every step), steps 1..{s['steps']} timed, {s['reps']} repetition(s)")
    cmds = meta.get("commands", {})
    if cmds:
        md += ["", "Runs (in each run's directory, from the same IC file; the "
               "parameter files are written by benchmarks/gravity/params.py):", ""]
        md += [f"- {k}: `{v}`" for k, v in cmds.items()]
    md.append("")
    if a.png_dir:
        os.makedirs(a.png_dir, exist_ok=True)
    for name, sc in scenes.items():
        png = os.path.join(a.png_dir, f"gravity-{name}.png") if a.png_dir else None
        md += scene_report(name, sc, threads, png)
    if meta.get("failures"):
        md += ["## Failures", ""] + [f"- {f}" for f in meta["failures"]] + [""]
    if a.png_dir:
        rel = os.path.relpath(a.png_dir, os.path.dirname(os.path.abspath(a.md)))
        if rel != ".":
            md = [line.replace("](gravity-", f"]({rel}/gravity-") for line in md]
    text = "\n".join(md) + "\n"
    with open(a.md, "w") as f:
        f.write(text)
    print(text, end="")


if __name__ == "__main__":
    main()
