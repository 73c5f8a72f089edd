"""run_metrics.py - the metrics of one run of benchmarks/run-mpi.sh.

Prints `metric value` lines for the run in DIR: process_s and peak_rss_mb
(timed_run.py's result.txt), wall_s and steps (swiftsph's last line:
wall_s runs from the end of the set-up to the end of the run), steps_s
(the steps' own times in timesteps.txt: rank 0's, from the start of its
step's rebuild and graph to the end of its tasks; what wall_s has beyond
them is the outputs and, on several ranks, rank 0 waiting in the
end-of-step reductions for the others),
messages and mb_per_step (the summary line of a run on several ranks), and
from the task dumps in DIR (task_dump-stepS.dat, or one
task_dump_MPI-stepS.rankR.dat per rank):
  busy_ms_rankR  the thread time rank R's tasks took, over all dumped steps
                 (sends and receives excluded: they only wait)
  imbalance      (max - min) / mean of the ranks' busy times per dumped
                 step, averaged over the steps (0 on one rank)
  idle_share     the share of the ranks' thread time (threads x each
                 step's span) not in tasks: waiting for messages,
                 dependencies or conflicts, and the scheduler itself

Usage: run_metrics.py DIR
"""
import glob
import os
import re
import sys


def read_dump(path):
    """(busy ns of non-MPI tasks, span ns, threads) of one dump."""
    busy, span, threads = 0, 0, 1
    with open(path) as f:
        for line in f:
            m = re.match(r"# library \S+ threads (\d+)", line)
            if m:
                threads = int(m.group(1))
            if not line[:1].isdigit():  # the comment lines
                continue
            _, type_, _, start, end = line.split()
            start, end = int(start), int(end)
            span = max(span, end)
            if int(type_) >= 0:
                busy += end - start
    return busy, span, threads


def dumps_by_step(directory):
    steps = {}
    for path in glob.glob(os.path.join(directory, "task_dump*-step*.dat")):
        m = re.search(r"step(\d+)(?:\.rank(\d+))?\.dat$", path)
        steps.setdefault(int(m.group(1)), {})[int(m.group(2) or 0)] = path
    return steps


def main(argv):
    if len(argv) != 1:
        raise SystemExit(__doc__)
    d = argv[0]
    with open(os.path.join(d, "result.txt")) as f:
        print(f.read().strip())
    log = open(os.path.join(d, "run.log")).read()
    m = re.search(r"\[swiftsph\] (\d+) steps, ([0-9.]+) s wall-clock", log)
    if not m:
        raise SystemExit(f"{d}/run.log lacks swiftsph's last line")
    print(f"steps {m.group(1)}\nwall_s {m.group(2)}")
    with open(os.path.join(d, "timesteps.txt")) as f:
        ms = sum(float(l.split()[12]) for l in f if l.strip() and not l.startswith("#"))
    print(f"steps_s {ms / 1e3:.3f}")
    m = re.search(r"the steps sent (\d+) messages, ([0-9.e+]+) MB \(([0-9.e+]+) MB per step\)", log)
    if m:
        print(f"messages {m.group(1)}\nmb_per_step {m.group(3)}")
    busy_total, imbalances, idle, capacity = {}, [], 0.0, 0.0
    for step, ranks in sorted(dumps_by_step(d).items()):
        busy = []
        for rank, path in sorted(ranks.items()):
            b, span, threads = read_dump(path)
            busy_total[rank] = busy_total.get(rank, 0) + b
            busy.append(b)
            idle += threads * span - b
            capacity += threads * span
        mean = sum(busy) / len(busy)
        imbalances.append((max(busy) - min(busy)) / mean if mean > 0 else 0.0)
    for rank, b in sorted(busy_total.items()):
        print(f"busy_ms_rank{rank} {b / 1e6:.3f}")
    if imbalances:
        print(f"imbalance {sum(imbalances) / len(imbalances):.4f}")
        print(f"idle_share {idle / capacity:.4f}")


if __name__ == "__main__":
    main(sys.argv[1:])
