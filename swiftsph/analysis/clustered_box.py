"""clustered_box.py - the clustered-box scene: a periodic unit box of dark
matter, a uniform background plus Plummer clumps, the test bed of the
mesh (PM) and the periodic tree forces.

From statistics.txt and the run's snapshots (PartType1) it prints:
  energy_error: (E(t_end) - E(0)) / |E(0)|, E = kinetic + potential
    (Kin. Energy and Pot. energy), and energy_error_max over the run;
  for the first and last snapshot, dense_mass_fraction_first/_last: the
    mass in the cells of a 32^3 grid holding more than 8 times the mean
    mass (the clumps; the background alone has none), and
    densest_cell_first/_last, the densest cell's mass over the mean;
    the clumps accrete the background, so both grow slowly;
  particles_outside: particles outside [0, 1)^3 in the last snapshot (a
    periodic wrap must keep it 0).
and writes z-projected (log) surface densities of every snapshot, and the
energy error against time, to PNGs.

Usage: clustered_box.py SNAPSHOT... [--stats statistics.txt]
                        [--out clustered_box]
"""
import os

import numpy as np

import common
import plummer

GRID = 32
DENSE = 8.0
PROJECTION = 128  # ~2 background particles per pixel at n = 32


def cell_masses(snap):
    """Mass per cell of a GRID^3 grid over the box."""
    edges = [np.linspace(0, snap["box"][d], GRID + 1) for d in range(3)]
    masses, _ = np.histogramdd(snap["x"], bins=edges, weights=snap["m"])
    return masses


def clumping(snap):
    """(mass fraction in cells above DENSE x the mean, densest / mean)."""
    masses = cell_masses(snap)
    mean = snap["m"].sum() / masses.size
    return masses[masses > DENSE * mean].sum() / snap["m"].sum(), masses.max() / mean


def projection(snap):
    """Surface density along z on a PROJECTION^2 grid."""
    box = snap["box"]
    sigma, _, _ = np.histogram2d(snap["x"][:, 0], snap["x"][:, 1],
                                 bins=PROJECTION, range=[[0, box[0]], [0, box[1]]],
                                 weights=snap["m"])
    return sigma * PROJECTION ** 2 / (box[0] * box[1])


def plot(out, snaps, t_stats, drift):
    fig, axes = common.figure(len(snaps))
    for ax, snap in zip(axes, snaps):
        sigma = projection(snap)
        floor = sigma[sigma > 0].min() if (sigma > 0).any() else 1
        ax.imshow(np.log10(np.maximum(sigma, floor)).T, origin="lower",
                  extent=[0, snap["box"][0], 0, snap["box"][1]], cmap="magma")
        ax.set_title(f"log10 surface density, t = {snap['time']:g}")
    common.save(fig, f"{out}_projections.png")
    fig, axes = common.figure(1)
    axes[0].plot(t_stats, drift)
    axes[0].set_xlabel("t")
    axes[0].set_ylabel("(E - E0) / |E0|")
    common.save(fig, f"{out}_energy.png")


def main():
    args = plummer.parser(__doc__, "clustered_box").parse_args()
    snaps = sorted((plummer.read_dark_matter(p) for p in args.snapshots),
                   key=lambda s: s["time"])
    first, last = clumping(snaps[0]), clumping(snaps[-1])
    x = snaps[-1]["x"]
    metrics = {"time": snaps[-1]["time"],
               "dense_mass_fraction_first": first[0],
               "dense_mass_fraction_last": last[0],
               "densest_cell_first": first[1], "densest_cell_last": last[1],
               "particles_outside": np.sum(np.any((x < 0) | (x >= snaps[-1]["box"]),
                                                  axis=1))}
    t_stats, drift = [], []
    if os.path.exists(args.stats):
        t_stats, kinetic, _, potential = plummer.energies(args.stats)
        drift = plummer.relative_drift(kinetic + potential)
        metrics["energy_error"] = drift[-1]
        metrics["energy_error_max"] = np.max(np.abs(drift))
    common.report(metrics)
    common.try_plot(plot, args.out, snaps, t_stats, drift)


if __name__ == "__main__":
    main()
