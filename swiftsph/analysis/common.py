"""common.py - what the analysis scripts share: reading a swiftsph (SWIFT
format) snapshot with h5py, the energy error from statistics.txt, the
command line, printing metrics and saving figures.

Every script prints its results as `name=value` lines on stdout, so the
ctests (tests/swiftsph/scenes.cmake) and benchmarks can grep them.
"""
import argparse
import os
import re

import h5py
import numpy as np


def read_snapshot(path):
    """The gas of a snapshot as a dict of numpy arrays, plus its time, box
    and gamma."""
    with h5py.File(path, "r") as f:
        gas = f["PartType0"]
        snap = {key: gas[name][...].astype(float) for key, name in (
            ("x", "Coordinates"), ("v", "Velocities"), ("m", "Masses"),
            ("h", "SmoothingLengths"), ("u", "InternalEnergies"),
            ("rho", "Densities"), ("P", "Pressures"))}
        snap["id"] = gas["ParticleIDs"][...]
        snap["time"] = float(np.ravel(f["Header"].attrs["Time"])[0])
        snap["box"] = np.asarray(f["Header"].attrs["BoxSize"], dtype=float)
        snap["gamma"] = float(f["HydroScheme"].attrs["Adiabatic index"])
    return snap


def read_statistics(path):
    """The columns of a statistics.txt (swiftsph's or SWIFT's) as a dict
    from each column's label on the header's last line ("Time",
    "Kin. Energy", ...) to a numpy array.  The labels are separated by two
    or more spaces, as swiftsimio.load_statistics splits them."""
    header = None
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            header = line
    labels = [x for x in re.split(r"\s{2,}", header[1:].strip()) if x]
    data = np.atleast_2d(np.loadtxt(path))
    return {label: data[:, i] for i, label in enumerate(labels)}


def total_energy(stats):
    """Kinetic + internal + potential + radiated energy of each line of
    read_statistics' columns."""
    return (stats["Kin. Energy"] + stats["Int. Energy"] + stats["Pot. energy"]
            + stats["Rad. energy"])


def energy_error(stats_path, time):
    """(E(t) - E(0)) / |E(0)| of the total energy (total_energy), at the
    line of statistics.txt nearest to time."""
    stats = read_statistics(stats_path)
    energy = total_energy(stats)
    row = np.argmin(np.abs(stats["Time"] - time))
    return (energy[row] - energy[0]) / abs(energy[0])


def parser(description, default_png):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("snapshot", help="a snapshot (.hdf5) of the scene")
    p.add_argument("--stats", default=None,
                   help="statistics.txt (default: beside the snapshot, "
                        "else in the current directory)")
    p.add_argument("--out", default=default_png, help="PNG to write")
    return p


def stats_path(args):
    if args.stats:
        return args.stats
    beside = os.path.join(os.path.dirname(os.path.abspath(args.snapshot)),
                          "statistics.txt")
    return beside if os.path.exists(beside) else "statistics.txt"


def report(metrics):
    for name, value in metrics.items():
        print(f"{name}={value:.6g}")


def energy_metric(args, time):
    """{"energy_error": ...} at the snapshot's time, or {} without
    statistics.txt."""
    path = stats_path(args)
    return {"energy_error": energy_error(path, time)} if os.path.exists(path) else {}


def try_plot(plot, *args):
    """Calls plot(*args) when matplotlib exists; the metrics need only
    numpy and h5py, so without matplotlib the PNG is skipped."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("png=skipped (no matplotlib)")
        return
    plot(*args)


def figure(panels):
    """A matplotlib figure with `panels` side-by-side axes (Agg backend)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, panels, figsize=(4.5 * panels, 3.8))
    return fig, np.atleast_1d(axes)


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    print(f"wrote {path}")


def plot_radial(path, r, values, mid, profile, exact, exact_label, ylabel,
                time, xmax=0.5):
    """Saves a radial profile: the particles, their binned profile, and
    exact(r) on a fine grid, against r up to xmax."""
    fig, axes = figure(1)
    ax = axes[0]
    ax.plot(r, values, ".", ms=1, alpha=0.2, label="particles")
    ax.plot(mid, profile, "o-", ms=3, label="binned")
    fine = np.linspace(1e-3 * xmax, xmax, 1000)
    ax.plot(fine, exact(fine), "k-", label=exact_label)
    ax.set_xlim(0, xmax)
    ax.set_xlabel("r")
    ax.set_ylabel(ylabel)
    ax.set_title(f"t = {time:g}")
    ax.legend()
    save(fig, path)


def binned(r, values, edges):
    """Mean of values in each bin of r (NaN where a bin is empty)."""
    idx = np.digitize(r, edges) - 1
    ok = (idx >= 0) & (idx < len(edges) - 1)
    sums = np.bincount(idx[ok], weights=values[ok], minlength=len(edges) - 1)
    counts = np.bincount(idx[ok], minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def radius_from(snap, centre, axes=3):
    """Distance of each particle from centre over the first `axes` axes,
    with periodic images taken."""
    d = snap["x"][:, :axes] - np.asarray(centre)[:axes]
    box = snap["box"][:axes]
    d -= box * np.round(d / box)
    return np.sqrt(np.sum(d * d, axis=1)), d
