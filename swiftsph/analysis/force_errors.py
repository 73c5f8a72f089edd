"""force_errors.py - the error distribution of gravity force check files.

swiftsph --gravity-force-checks N writes gravity_checks_stepXXXX.txt
(gravity/force_checks.h, docs/swiftsph/force_checks.md): a '#' header, one
row per checked gpart (id, x, y, z, exact a, code a, exact potential, code
potential, |a - a_exact| / |a_exact|) and a '# summary:' line.  For each
file this prints, as name=value pairs on one line headed by the file name,
the number checked and the median, 90th and 99th percentiles of the
relative acceleration error and of the potential error (relative to
|phi_exact| in an open box, to the rms of phi_exact in a periodic one,
where the potential changes sign) - percentiles interpolated linearly, as
the C summary does - then writes a histogram of log10 of the relative
acceleration errors, one curve per file.  A file whose row count differs
from its header's is reported as incomplete (exit status 1).

Usage: force_errors.py FILE [FILE...] [--out force_errors.png]
Run it with the Python that swiftsph/tools/find_python prints.
"""
import argparse
import os
import re
import sys

import numpy as np

import common

PERCENTILES = (50, 90, 99)


def read_check_file(path):
    """The rows as a 2D array (13 columns), the header's checked count and
    whether the box is periodic."""
    checked, periodic, data = None, False, []
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                data.append(line)
                continue
            m = re.match(r"# checked (\d+) of", line)
            if m:
                checked = int(m.group(1))
            if line.startswith("# box: periodic"):
                periodic = True
    rows = np.loadtxt(data, ndmin=2) if data else np.zeros((0, 13))
    return rows, checked, periodic


def potential_errors(rows, periodic):
    """|phi - phi_exact| over |phi_exact| (open) or its rms (periodic)."""
    phi_exact, phi_code = rows[:, 10], rows[:, 11]
    diff = np.abs(phi_code - phi_exact)
    if periodic:
        rms = np.sqrt(np.mean(phi_exact ** 2)) if len(phi_exact) else 0.0
        return diff / rms if rms > 0 else diff
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(phi_exact != 0, diff / np.abs(phi_exact), 0.0)


def summary(rows, periodic):
    """{"checked": n, "a_median": ..., ..., "phi_p99": ...}."""
    result = {"checked": len(rows)}
    for name, errors in (("a", rows[:, 12]), ("phi", potential_errors(rows, periodic))):
        for p in PERCENTILES:
            key = f"{name}_median" if p == 50 else f"{name}_p{p}"
            result[key] = float(np.percentile(errors, p)) if len(errors) else 0.0
    return result


def print_summary(path, values):
    pairs = " ".join(f"{k}={v}" if k == "checked" else f"{k}={v:.6g}"
                     for k, v in values.items())
    print(f"{os.path.basename(path)}: {pairs}")


def plot(out, errors_by_file):
    fig, axes = common.figure(1)
    ax = axes[0]
    finite = [e[(e > 0) & np.isfinite(e)] for _, e in errors_by_file]
    values = np.concatenate(finite) if finite else np.zeros(0)
    lo, hi = (np.log10(values.min()), np.log10(values.max())) if len(values) else (-8, 0)
    edges = np.linspace(np.floor(lo), np.ceil(hi) + 1e-9, 60)
    for (path, _), e in zip(errors_by_file, finite):
        ax.hist(np.log10(e), bins=edges, histtype="step",
                label=f"{os.path.basename(path)} ({len(e)})")
    ax.set_xlabel("log10 |a - a_exact| / |a_exact|")
    ax.set_ylabel("particles")
    ax.set_title("gravity force checks")
    ax.legend(fontsize="small")
    common.save(fig, out)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("files", nargs="+", help="gravity_checks_stepXXXX.txt files")
    p.add_argument("--out", default="force_errors.png", help="PNG to write")
    args = p.parse_args()
    errors_by_file, complete = [], True
    for path in args.files:
        rows, checked, periodic = read_check_file(path)
        if checked is None or checked != len(rows):
            print(f"{os.path.basename(path)}: incomplete ({len(rows)} rows, header says "
                  f"{checked})")
            complete = False
            continue
        print_summary(path, summary(rows, periodic))
        errors_by_file.append((path, rows[:, 12]))
    if errors_by_file:
        common.try_plot(plot, args.out, errors_by_file)
    return 0 if complete else 1


if __name__ == "__main__":
    sys.exit(main())
