"""plummer.py - the plummer scene: an isolated Plummer (1911) sphere in
Henon units (G = M = 1, E = -1/4, a = 3 pi / 16) must stay in equilibrium.

Reads statistics.txt and the run's snapshots (PartType1) and prints:
  energy_error: (E(t_end) - E(0)) / |E(0)|, E = kinetic + potential
    (statistics.txt's Kin. Energy and Pot. energy), and energy_error_max,
    the largest |E(t) - E(0)| / |E(0)| of the run;
  lagr_rNN_initial, lagr_rNN_final, lagr_rNN_exact, lagr_rNN_drift for
    NN = 10, 50, 90: the radii holding NN% of the mass about the centre of
    mass in the first and last snapshot, the model's a / sqrt(m^(-2/3) - 1)
    (m = NN% of the scene's PLUMMER_MASS_CUT = 0.999 of the untruncated
    mass), and final / initial - 1.  Over t_end = 10 (3.5 crossing times,
    far below the relaxation time) the drift is the integrator's and the
    tree's error, not physics.
Writes PNGs of the Lagrangian radii and the energy error against time.

The helpers below (read_dark_matter, lagrangian_radii, energies) are the
gravity scenes' shared reading code: cold_collapse.py and clustered_box.py
import them.

Usage: plummer.py SNAPSHOT... [--stats statistics.txt] [--out plummer]
"""
import argparse
import os

import h5py
import numpy as np

import common

HENON_RADIUS = 3 * np.pi / 16
MASS_CUT = 0.999  # PLUMMER_MASS_CUT, scenes/gravity_scenes.h
FRACTIONS = (0.1, 0.5, 0.9)


def read_dark_matter(path):
    """The PartType1 particles of a snapshot (x, v, m) and its time and
    box."""
    with h5py.File(path, "r") as f:
        dm = f["PartType1"]
        snap = {"x": dm["Coordinates"][...].astype(float),
                "v": dm["Velocities"][...].astype(float),
                "m": dm["Masses"][...].astype(float)}
        snap["time"] = float(np.ravel(f["Header"].attrs["Time"])[0])
        snap["box"] = np.asarray(f["Header"].attrs["BoxSize"], dtype=float)
    return snap


def lagrangian_radii(x, m, fractions=FRACTIONS):
    """Radii about the centre of mass holding each fraction of the mass."""
    centre = np.sum(x * m[:, None], axis=0) / m.sum()
    r = np.sqrt(np.sum((x - centre) ** 2, axis=1))
    order = np.argsort(r)
    cumulative = np.cumsum(m[order]) / m.sum()
    return np.interp(fractions, cumulative, r[order])


def energies(stats_path):
    """Time, kinetic, internal and potential energy from statistics.txt
    (common.read_statistics)."""
    stats = common.read_statistics(stats_path)
    return (stats["Time"], stats["Kin. Energy"], stats["Int. Energy"],
            stats["Pot. energy"])


def relative_drift(total):
    """(E(t) - E(0)) / |E(0)| for every line."""
    return (total - total[0]) / abs(total[0])


def exact_radius(fraction):
    """The model's radius holding `fraction` of the scene's (cut) mass."""
    m = fraction * MASS_CUT
    return HENON_RADIUS / np.sqrt(m ** (-2.0 / 3.0) - 1)


def parser(description, default_out):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("snapshots", nargs="+", help="the run's snapshots (.hdf5)")
    p.add_argument("--stats", default="statistics.txt",
                   help="the run's statistics.txt")
    p.add_argument("--out", default=default_out, help="prefix of the PNGs")
    return p


def radii_over_time(paths):
    """Times and Lagrangian radii (one row per snapshot), time-ordered."""
    rows = []
    for path in paths:
        snap = read_dark_matter(path)
        rows.append((snap["time"], *lagrangian_radii(snap["x"], snap["m"])))
    rows.sort()
    data = np.array(rows)
    return data[:, 0], data[:, 1:]


def plot(out, times, radii, t_stats, drift):
    fig, axes = common.figure(2)
    for k, frac in enumerate(FRACTIONS):
        line, = axes[0].plot(times, radii[:, k], "o-", ms=3,
                             label=f"{100 * frac:.0f}%")
        axes[0].axhline(exact_radius(frac), color=line.get_color(), ls=":")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("t")
    axes[0].set_ylabel("Lagrangian radius (dotted: Plummer model)")
    axes[0].legend()
    axes[1].plot(t_stats, drift)
    axes[1].set_xlabel("t")
    axes[1].set_ylabel("(E - E0) / |E0|")
    common.save(fig, f"{out}.png")


def main():
    args = parser(__doc__, "plummer").parse_args()
    times, radii = radii_over_time(args.snapshots)
    metrics = {"time": times[-1]}
    t_stats, drift = times, np.zeros_like(times)
    if os.path.exists(args.stats):
        t_stats, kinetic, _, potential = energies(args.stats)
        drift = relative_drift(kinetic + potential)
        metrics["energy_error"] = drift[-1]
        metrics["energy_error_max"] = np.max(np.abs(drift))
    for k, frac in enumerate(FRACTIONS):
        name = f"lagr_r{100 * frac:.0f}"
        metrics[f"{name}_initial"] = radii[0, k]
        metrics[f"{name}_final"] = radii[-1, k]
        metrics[f"{name}_exact"] = exact_radius(frac)
        metrics[f"{name}_drift"] = radii[-1, k] / radii[0, k] - 1
    common.report(metrics)
    common.try_plot(plot, args.out, times, radii, t_stats, drift)


if __name__ == "__main__":
    main()
