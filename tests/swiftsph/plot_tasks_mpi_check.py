"""plot_tasks_mpi_check.py - checks plot_tasks.py's tables of an MPI step.

    plot_tasks_mpi_check.py TABLE CSV DUMP...

TABLE is what `plot_tasks.py DUMP... --csv CSV` printed for the dumps of
each rank (task_dump_MPI-stepS.rankR.dat, R = 0, 1, ...).  Checked: a
section "rank R: DUMP: N tasks ..." per dump, in rank order, then "all K
ranks"; each section's count per type equals the dump's lines of that type
(names from task_types.txt beside the dumps, and the library's -2/-3); the
total's counts are the ranks' sums; in each section the shares of the task
types and idle add up to 100 % (the MPI types, share "-", outside them);
CSV has a rank column with each rank's rows and the total's ("all").
Exit status 1, with what is wrong, otherwise 0.
"""
import collections
import csv
import os
import re
import sys

HEADING = re.compile(r"^(rank (\d+): (\S+)|all (\d+) ranks): (\d+) tasks on ")
ROW = re.compile(r"^(\S+) +(\d+|-) +[0-9.-]+ +(-|[0-9.-]+%) +(-|[0-9.]+)$")


def dump_counts(path, names):
    """Type name -> the dump's data lines of that type."""
    counts = collections.Counter()
    with open(path) as f:
        for line in f:
            if not line.startswith("#") and line.strip():
                counts[names.get(line.split()[1], "type_" + line.split()[1])] += 1
    return counts


def sections(table_path):
    """[(heading match, {type: (count, share or None)})] in print order."""
    found = []
    with open(table_path) as f:
        for line in f:
            line = line.rstrip("\n")
            heading = HEADING.match(line)
            if heading:
                found.append((heading, {}))
                continue
            row = ROW.match(line)
            if row and found and row.group(1) != "type":
                share = row.group(3)
                found[-1][1][row.group(1)] = (
                    0 if row.group(2) == "-" else int(row.group(2)),
                    None if share == "-" else float(share[:-1]))
    return found


def main(table_path, csv_path, dumps):
    names = {"-2": "mpi_send", "-3": "mpi_recv"}
    with open(os.path.join(os.path.dirname(dumps[0]) or ".", "task_types.txt")) as f:
        names.update(line.split()[:2] for line in f if len(line.split()) >= 2)
    problems = []
    found = sections(table_path)
    if len(found) != len(dumps) + 1:
        sys.exit(f"{table_path}: {len(found)} sections, not one per rank "
                 f"({len(dumps)}) and the total")
    total = collections.Counter()
    for rank, (path, (heading, rows)) in enumerate(zip(dumps, found)):
        if heading.group(2) != str(rank) or heading.group(3) != path:
            problems.append(f"section {rank} is {heading.group(1)!r}, "
                            f"not rank {rank}: {path}")
        expected = dump_counts(path, names)
        total.update(expected)
        got = {n: c for n, (c, _) in rows.items() if n not in ("all", "idle")}
        if got != dict(expected):
            problems.append(f"rank {rank}: counts {got}, the dump has "
                            f"{dict(expected)}")
    heading, rows = found[-1]
    if heading.group(4) != str(len(dumps)):
        problems.append(f"the last section is {heading.group(1)!r}")
    got = {n: c for n, (c, _) in rows.items() if n not in ("all", "idle")}
    if got != dict(total):
        problems.append(f"total: counts {got}, the ranks' sum {dict(total)}")
    for heading, rows in found:
        shares = sum(s for n, (_, s) in rows.items() if s is not None and n != "all")
        if abs(shares - 100) > 0.05 * len(rows):
            problems.append(f"{heading.group(1)}: the shares add up to {shares} %")
    with open(csv_path) as f:
        ranks_in_csv = {r["rank"] for r in csv.DictReader(f)}
    if ranks_in_csv != {str(r) for r in range(len(dumps))} | {"all"}:
        problems.append(f"{csv_path}: ranks {sorted(ranks_in_csv)}")
    for p in problems:
        print(f"plot_tasks_mpi_check: {p}", file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f"plot_tasks_mpi_check: {len(dumps)} ranks' tables and their total agree "
          f"with the dumps")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
