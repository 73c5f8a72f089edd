"""report.py - turns run-hydro.sh's hydro.csv and hydro-meta.txt into the
markdown of hydro.md (also printed).

One table of every metric: a column per thread count and code, each cell
the runs' values in the order they ran (median first when there are more
than two), and with both codes a column swiftsph / SWIFT of the medians.
Then the share of each task type in swiftsph's dumped step.

Usage: report.py HYDRO.csv HYDRO-META.txt HYDRO.md DUMP_STEP
"""
import csv
import statistics
import sys

NAMES = {"swiftsph": "swiftsph", "swift": "SWIFT"}
METRICS = [("process wall time, set-up and outputs included [s]", "process_s", ".1f"),
           ("… inside the steps (timesteps.txt) [s]", "steps_wall_s", ".1f"),
           ("swiftsph's own wall time (its last line) [s]", "wall_s", ".1f"),
           ("steps", "steps", ".0f"),
           ("particle updates / s / core (in the steps)", "updates_per_s_per_core", ".3g"),
           ("steps with every particle active", "full_steps", ".0f"),
           ("… their particle updates / s / core",
            "full_updates_per_s_per_core", ".3g"),
           ("peak resident memory [MB]", "peak_rss_mb", ".0f"),
           ("binned density peak at t_end", "peak_density", ".3f"),
           ("… its radius", "peak_radius", ".3f"),
           ("… against the Sedov–Taylor shock radius", "peak_radius_rel_error", "+.1%"),
           ("L1 of the binned density", "L1_rho_binned", ".3f"),
           ("total energy error at t_end", "energy_error", "+.2%")]
# Metrics where a ratio between the codes says something.
RATIOS = {"process_s", "steps_wall_s", "steps", "updates_per_s_per_core",
          "full_updates_per_s_per_core", "peak_rss_mb", "peak_density"}


def load(csv_path, meta_path):
    rows = list(csv.DictReader(open(csv_path)))
    meta = {}
    for line in open(meta_path):
        key, _, value = line.rstrip("\n").partition(" ")
        meta[key] = value
    return rows, meta


def values(rows, code, threads, metric):
    """The metric's values in the order the repetitions ran."""
    found = [(int(r["rep"]), float(r["value"])) for r in rows
             if r["code"] == code and int(r["threads"]) == threads
             and r["metric"] == metric]
    return [v for _, v in sorted(found)]


def cell(v, fmt):
    if not v:
        return "-"
    text = ", ".join(format(x, fmt) for x in v)
    return f"{format(statistics.median(v), fmt)} ({text})" if len(v) > 2 else text


def table(header, lines):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return out + ["| " + " | ".join(line) + " |" for line in lines]


def metrics_table(rows, codes, threads):
    header = ["metric"]
    for t in threads:
        header += [f"{NAMES[c]}, {t} thread{'s' if t > 1 else ''}" for c in codes]
        if len(codes) == 2:
            header.append(f"swiftsph / SWIFT, {t}")
    lines = []
    present = {r["metric"] for r in rows}
    for name, metric, fmt in METRICS:
        if metric not in present:
            continue
        line = [name]
        for t in threads:
            got = {c: values(rows, c, t, metric) for c in codes}
            line += [cell(got[c], fmt) for c in codes]
            if len(codes) == 2:
                ours, peer = got["swiftsph"], got["swift"]
                ratio = (f"{statistics.median(ours) / statistics.median(peer):.2f}"
                         if metric in RATIOS and ours and peer else "")
                line.append(ratio)
        lines.append(line)
    return table(header, lines)


def shares_table(rows, threads, dump_step):
    # In plot_tasks.py's order: the step's task types, then "all" and "idle".
    shares = list(dict.fromkeys(r["metric"][6:] for r in rows
                                if r["metric"].startswith("share_")))
    if not shares:
        return []
    head = [f"{t} thread{'s' if t > 1 else ''}" for t in threads]
    lines = [[n] + [cell(values(rows, "swiftsph", t, "share_" + n), ".1%")
                    for t in threads] for n in shares]
    return (["", f"swiftsph's share of the threads' time in step {dump_step}, "
                 "per task type:", ""] + table(["task type"] + head, lines))


def machine_lines(meta):
    lines = [f"- command: `{meta['command']}`, {meta['date']}",
             f"- machine: {meta['cpu']}, {meta['cores']} cores, "
             f"{meta['flags']}; {meta['system']}",
             f"- `uptime` before: `{meta['uptime_before'].strip()}`",
             f"- `uptime` after: `{meta['uptime_after'].strip()}`",
             f"- swiftsph: {meta['swiftsph']}, run with {meta['swiftsph_config']}"]
    if "swift" in meta:
        lines += [f"- SWIFT: {meta['swift']}, version {meta.get('swift_Version', '?')} "
                  f"(its --help: \"Revision: {meta.get('swift_Revision', '?')}\"), "
                  f"configured {meta.get('swift_configure', '?')}, scheme "
                  f"\"{meta.get('swift_scheme', '?')}\"",
                  f"- SWIFT's CFLAGS: {meta.get('swift_CFLAGS', '?')}"]
    return lines


def main():
    if len(sys.argv) != 5:
        raise SystemExit(__doc__)
    csv_path, meta_path, md_path, dump_step = sys.argv[1:]
    rows, meta = load(csv_path, meta_path)
    config, resolution = rows[0]["config"], rows[0]["resolution"]
    codes = [c for c in ("swift", "swiftsph") if any(r["code"] == c for r in rows)]
    threads = sorted({int(r["threads"]) for r in rows})
    md = [f"# Hydro benchmark: Sedov blast, {resolution}³, {config}", ""]
    md += machine_lines(meta)
    md += ["", "Each cell: the runs' values in the order they ran "
               "(the median first when more than two).", ""]
    md += metrics_table(rows, codes, threads)
    md += shares_table(rows, threads, dump_step)
    text = "\n".join(md) + "\n"
    open(md_path, "w").write(text)
    print(text, end="")


if __name__ == "__main__":
    main()
