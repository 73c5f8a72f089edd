"""report.py - the tables of benchmarks/run-mpi.sh, in Markdown.

Reads mpi.csv (scene,config,rep,metric,value) and mpi-meta.txt; prints,
per scene and configuration (ranks x threads), the median over the repetitions of the
process wall time, its ratio to one process of 2 threads measured in the
same run, the steps, the ranks' imbalance and idle share in the dumped
steps, and the messages' megabytes per step; then every repetition's wall
times, so that the noise is visible beside the medians.

Usage: report.py MPI_CSV META
"""
import csv
import statistics
import sys

CONFIGS = (("1x2", "1 rank x 2 threads"), ("2x1", "2 ranks x 1 thread"),
           ("2x2", "2 ranks x 2 threads (oversubscribed)"))


def load(path):
    """{scene: {(config, metric): [values]}}"""
    values = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            values.setdefault(row["scene"], {}).setdefault(
                (row["config"], row["metric"]), []).append(float(row["value"]))
    return values


def median(values, config, metric):
    v = values.get((config, metric))
    return statistics.median(v) if v else None


def cell(x, fmt):
    return "-" if x is None else format(x, fmt)


def table(scene, values):
    print(f"\n## {scene}\n")
    base = median(values, "1x2", "process_s")
    print("\n| configuration | process s (median) | / 1x2 | set-up s | steps s | waits and outputs s | steps | imbalance | idle share | MB per step |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for config, name in CONFIGS:
        s = median(values, config, "process_s")
        if s is None:
            continue
        ratio = s / base if base else None
        wall = median(values, config, "wall_s")
        steps_s = median(values, config, "steps_s")
        print(f"| {name} | {s:.1f} | {cell(ratio, '.2f')} | "
              f"{cell(s - wall if wall is not None else None, '.1f')} | "
              f"{cell(steps_s, '.1f')} | "
              f"{cell(wall - steps_s if wall is not None and steps_s is not None else None, '.1f')} | "
              f"{cell(median(values, config, 'steps'), '.0f')} | "
              f"{cell(median(values, config, 'imbalance'), '.3f')} | "
              f"{cell(median(values, config, 'idle_share'), '.3f')} | "
              f"{cell(median(values, config, 'mb_per_step'), '.2f')} |")
    print("\nEvery repetition's process wall time [s]:\n")
    for config, name in CONFIGS:
        v = values.get((config, "process_s"))
        if v:
            print(f"- {name}: " + ", ".join(f"{x:.1f}" for x in v))


def main(argv):
    if len(argv) != 2:
        raise SystemExit(__doc__)
    values = load(argv[0])
    print("# swiftsph on MPI ranks\n")
    with open(argv[1]) as f:
        for line in f:
            print(f"- {line.strip()}")
    for scene, v in values.items():
        table(scene, v)
    print("\nset-up: the process's time before the first step (the scene, "
          "the first rebuild); steps: rank 0's steps (timesteps.txt); waits and "
          "outputs: the rest of the run (snapshots, statistics, and rank 0 "
          "waiting in the end-of-step reductions for a slower rank).")
    print("\nimbalance: (max - min) / mean of the ranks' busy thread time in each "
          "dumped step, averaged; idle share: the thread time outside tasks "
          "(waiting for messages, dependencies, conflicts; MPI send/recv "
          "tasks count as idle), over all dumped steps.")


if __name__ == "__main__":
    main(sys.argv[1:])
