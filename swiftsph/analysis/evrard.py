"""evrard.py - the evrard scene: Evrard's (1988) adiabatic collapse of a
cold gas sphere (G = M = R = 1, rho = 1 / (2 pi r), u = 0.05, at rest).

The sphere falls in, a shock forms at the centre and moves out through
the infall; by t = 0.8 the centre has bounced and about half the kinetic
energy has been thermalised.  From statistics.txt and a snapshot (t = 0.8
by default) it prints:
  energy_error: (E(t) - E(0)) / |E(0)| at the snapshot's time, E = kinetic
    + internal + potential (statistics.txt's Kin. Energy, Int. Energy and
    Pot. energy; E(0) = 0.05 - 2/3 = -0.617),
    and energy_error_max over the run;
  shock_radius: the centre of the bin of strongest infall (most negative
    mean radial velocity), just outside the shock, and infall_speed_max;
  central_density: the mean density of the 1% of the particles nearest
    the centre of mass;
and writes the radial density, radial velocity and entropy A = P / rho^gamma
profiles (log-spaced bins, 0.01 < r < 1) to a PNG.  The reference is the 1D
PPM solution of Steinmetz & Mueller (1993, A&A 268, 391); with --reference
FILE (columns r, rho, v_r, A) it is drawn as well.

Usage: evrard.py SNAPSHOT [--stats statistics.txt] [--reference FILE]
                 [--out evrard.png]
"""
import os

import numpy as np

import common
import plummer

EDGES = np.logspace(-2, 0, 31)


def profiles(snap):
    """r about the centre of mass, radial velocity and entropy A of every
    particle, and the binned rho, v_r, A at the bin centres."""
    m = snap["m"]
    centre = np.sum(snap["x"] * m[:, None], axis=0) / m.sum()
    d = snap["x"] - centre
    r = np.sqrt(np.sum(d * d, axis=1))
    v_r = np.sum(d * snap["v"], axis=1) / np.maximum(r, 1e-30)
    entropy = snap["P"] / snap["rho"] ** snap["gamma"]
    binned = [common.binned(r, q, EDGES) for q in (snap["rho"], v_r, entropy)]
    return r, v_r, entropy, np.sqrt(EDGES[1:] * EDGES[:-1]), binned


def plot(out, snap, r, v_r, entropy, mid, binned, reference):
    fig, axes = common.figure(3)
    labels = ("density", "radial velocity", "entropy P / rho^gamma")
    for ax, values, prof, label, col in zip(axes, (snap["rho"], v_r, entropy),
                                             binned, labels, (1, 2, 3)):
        ax.plot(r, values, ".", ms=1, alpha=0.2, label="particles")
        ax.plot(mid, prof, "o-", ms=3, label="binned")
        if reference is not None:
            ax.plot(reference[:, 0], reference[:, col], "k-", label="reference")
        ax.set_xscale("log")
        if col != 2:
            ax.set_yscale("log")
        ax.set_xlim(EDGES[0], EDGES[-1])
        ax.set_xlabel("r")
        ax.set_ylabel(label)
    axes[0].set_title(f"t = {snap['time']:g}")
    axes[0].legend()
    common.save(fig, out)


def main():
    p = common.parser(__doc__, "evrard.png")
    p.add_argument("--reference", default=None,
                   help="1D reference profile: columns r, rho, v_r, A")
    args = p.parse_args()
    snap = common.read_snapshot(args.snapshot)
    r, v_r, entropy, mid, binned = profiles(snap)
    nearest = np.argsort(r)[:max(1, len(r) // 100)]
    strongest = np.nanargmin(binned[1])
    metrics = {"time": snap["time"], "shock_radius": mid[strongest],
               "infall_speed_max": -binned[1][strongest],
               "central_density": snap["rho"][nearest].mean()}
    stats = common.stats_path(args)
    if os.path.exists(stats):
        t, kinetic, internal, potential = plummer.energies(stats)
        drift = plummer.relative_drift(kinetic + internal + potential)
        metrics["energy_error"] = drift[np.argmin(np.abs(t - snap["time"]))]
        metrics["energy_error_max"] = np.max(np.abs(drift))
    common.report(metrics)
    reference = np.loadtxt(args.reference) if args.reference else None
    common.try_plot(plot, args.out, snap, r, v_r, entropy, mid, binned,
                    reference)


if __name__ == "__main__":
    main()
