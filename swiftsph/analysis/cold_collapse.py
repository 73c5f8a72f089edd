"""cold_collapse.py - the cold-collapse scene: a uniform sphere (G = M = R
= 1) at rest falls in homologously, every shell reaching the centre at
t_ff = pi / 2 sqrt(R^3 / (2 G M)) = 1.1107, bounces off a core of
~R N^(-1/3) and re-expands into a virialised halo (van Albada 1982;
Aarseth, Lin & Papaloizou 1988).  The bounce is the hard part: the
accelerations grow by ~N^(2/3) within a few hundredths of t_ff, and the
time steps and the tree must follow.

Before the bounce each shell follows the free-fall cycloid r = r0 cos^2 b,
t = t_ff (2 / pi) (b + sin b cos b).  From statistics.txt and the run's
snapshots (PartType1) it prints:
  energy_error (at the end), energy_error_max, and energy_error_bounce
    (the largest |E(t) - E(0)| / |E(0)| over 0.9 t_ff < t < 1.2 t_ff),
    E = kinetic + potential (Kin. Energy and Pot. energy), E(0) = -3/5;
  bounce_time_over_tff: the time of the deepest potential energy over
    t_ff (1 for a perfect collapse; discreteness and softening make the
    particles miss the centre slightly, and the bounce a little later);
  virial_ratio_final: 2 K / |W| at the end (about 1 once relaxed);
  freefall_r50_error: the largest |r50 / (r50(0) cos^2 b) - 1| of the 50%
    Lagrangian radius over the snapshots with t < 0.8 t_ff;
and writes the 10/50/90% Lagrangian radii (with the free-fall curves) and
the energy error against time to a PNG.

Usage: cold_collapse.py SNAPSHOT... [--stats statistics.txt]
                        [--out cold_collapse]
"""
import os

import numpy as np

import common
import plummer

T_FF = np.pi / (2 * np.sqrt(2))


def freefall_factor(t):
    """r / r0 of a shell of the cold uniform sphere at time t < t_ff."""
    b = np.linspace(0, np.pi / 2, 20001)
    times = T_FF * (2 / np.pi) * (b + np.sin(b) * np.cos(b))
    return np.cos(np.interp(t, times, b)) ** 2


def energy_metrics(stats_path):
    t, kinetic, _, potential = plummer.energies(stats_path)
    drift = plummer.relative_drift(kinetic + potential)
    near = (t > 0.9 * T_FF) & (t < 1.2 * T_FF)
    return {"energy_error": drift[-1],
            "energy_error_max": np.max(np.abs(drift)),
            "energy_error_bounce": np.max(np.abs(drift[near])) if near.any() else np.nan,
            "bounce_time_over_tff": t[np.argmin(potential)] / T_FF,
            "virial_ratio_final": 2 * kinetic[-1] / abs(potential[-1])}, t, drift


def plot(out, times, radii, t_stats, drift):
    fig, axes = common.figure(2)
    fine = np.linspace(0, 0.999 * T_FF, 200)
    for k, frac in enumerate(plummer.FRACTIONS):
        line, = axes[0].plot(times, radii[:, k], "o-", ms=3,
                             label=f"{100 * frac:.0f}%")
        axes[0].plot(fine, radii[0, k] * freefall_factor(fine), ":",
                     color=line.get_color())
    axes[0].axvline(T_FF, color="k", lw=0.5)
    axes[0].set_yscale("log")
    axes[0].set_xlabel("t")
    axes[0].set_ylabel("Lagrangian radius (dotted: free fall)")
    axes[0].legend()
    axes[1].plot(t_stats, drift)
    axes[1].axvline(T_FF, color="k", lw=0.5)
    axes[1].set_xlabel("t")
    axes[1].set_ylabel("(E - E0) / |E0|")
    common.save(fig, f"{out}.png")


def main():
    args = plummer.parser(__doc__, "cold_collapse").parse_args()
    times, radii = plummer.radii_over_time(args.snapshots)
    falling = times < 0.8 * T_FF
    predicted = radii[0, 1] * freefall_factor(times[falling])
    metrics = {"time": times[-1],
               "freefall_r50_error": np.max(np.abs(radii[falling, 1] / predicted - 1))}
    t_stats, drift = times, np.zeros_like(times)
    if os.path.exists(args.stats):
        energy, t_stats, drift = energy_metrics(args.stats)
        metrics.update(energy)
    common.report(metrics)
    common.try_plot(plot, args.out, times, radii, t_stats, drift)


if __name__ == "__main__":
    main()
