"""kelvin_helmholtz.py - growth of the seeded mode of the kelvin-helmholtz
scene, measured with McNally, Lyra & Passy's (2012, ApJS 201, 18)
Fourier-integral amplitude:

    s_i = v_y,i sin(4 pi x_i) E_i,  c_i = v_y,i cos(4 pi x_i) E_i,
    E_i = exp(-4 pi |y_i - 0.25|) (y < 0.5), exp(-4 pi |(1 - y_i) - 0.25|)
    M = 2 sqrt( (sum s_i V_i / sum E_i V_i)^2 + (sum c_i V_i / sum E_i V_i)^2 )

with V_i = m_i / rho_i the particle volumes (the SPH form of their
integrals).  The seed (v_y = 0.01 sin 4 pi x) starts at M = 0.01.  Every
snapshot beside the given one with the same basename is measured:
mode_amplitude is the given snapshot's, mode_amplitude_t0 the first one's.

The reference is linear theory (kh_linear.py): growth_rate_linear_theory
is the growth rate of the most unstable k = 4 pi eigenmode of the scene's
smooth profile (2.832 for gamma = 5/3).  growth_rate is a least-squares
fit of ln M against t over the snapshots in FIT_WINDOW (see there),
growth_rate_rel_error = growth_rate / growth_rate_linear_theory - 1, and
growth_rate_linear_seed is the same fit of linear theory's M(t) for the
scene's seed (not an eigenmode): what a converged code would give on that
window (3.05, +8%).  Without 3 snapshots in the window only the theory is
printed.  layer_width_t0.5 and layer_width_t1 are the shear layers' ramp
width (layer_width) at the window's ends, and growth_rate_linear_at_width
linear theory's rate for their mean width: the particle noise of a
sheared glass diffuses the layers, and a wider layer grows more slowly.
The PNG has M(t) with linear theory and the fit, and a density map.

Usage: kelvin_helmholtz.py SNAPSHOT [--stats statistics.txt] [--out kelvin_helmholtz.png]
"""
import glob
import re

import numpy as np

import common
import kh_linear

# The fit window in t.  It starts at 0.5 because the seed is not the
# eigenmode: at t = 0 the growing modes (kh_linear.seed_response) carry
# 0.0029 of its M = 0.01, and in linear theory M first falls (0.0082 at
# t = 0.2) and hardly grows before t = 0.4; the other modes' share of M is
# 24% at t = 0.5 and 4% at 0.8.  It ends at 1.0, where linear theory's M
# is 0.05: the v_y amplitude (about 2 M) over sigma is a displacement with
# k eta ~ 0.4, short of roll-up (k eta ~ 0.8 at t = 1.2).  Six snapshots
# (every 0.1) average the transient's swing of the local rate (2.3 to 3.5
# between t = 0.5 and 0.8); the bias left is growth_rate_linear_seed.
FIT_WINDOW = (0.5, 1.0)


def mode_amplitude(snap):
    x, y, vy = snap["x"][:, 0], snap["x"][:, 1], snap["v"][:, 1]
    vol = snap["m"] / snap["rho"]
    weight = np.where(y < 0.5, np.exp(-4 * np.pi * np.abs(y - 0.25)),
                      np.exp(-4 * np.pi * np.abs(1 - y - 0.25)))
    norm = np.sum(weight * vol)
    s = np.sum(vy * np.sin(4 * np.pi * x) * weight * vol) / norm
    c = np.sum(vy * np.cos(4 * np.pi * x) * weight * vol) / norm
    return 2 * np.sqrt(s * s + c * c)


def layer_width(snap):
    """McNally et al.'s ramp width L that best fits the snapshot's v_x(y),
    averaged over x in bins of 0.005 with both layers folded onto y < 0.5
    (least squares over 0.1 < y < 0.4, the centre fitted too, by a grid
    search refined twice).  0.025 at t = 0; the shear layers' diffusion
    widens it, and linear theory's rate falls with it
    (kh_linear.mcnally_rate(width=...))."""
    y = snap["x"][:, 1]
    edges = np.linspace(0.1, 0.4, 61)
    profile = common.binned(np.where(y < 0.5, y, 1 - y), snap["v"][:, 0], edges)
    keep = np.isfinite(profile)
    centres = 0.5 * (edges[1:] + edges[:-1])[keep]
    mean_vx = profile[keep]
    best, widths, shifts = None, np.linspace(0.005, 0.1, 40), np.linspace(-0.02, 0.02, 41)
    for _ in range(3):
        for w in widths:
            for c in shifts:
                model = kh_linear.ramp(0.5, -0.5, w, 0.25 + c)(centres)
                misfit = np.sum((model - mean_vx) ** 2)
                if best is None or misfit < best[0]:
                    best = (misfit, w, c)
        dw, dc = widths[1] - widths[0], shifts[1] - shifts[0]
        widths = np.linspace(best[1] - dw, best[1] + dw, 21)
        shifts = np.linspace(best[2] - dc, best[2] + dc, 21)
    return best[1]


def siblings(path):
    base = re.sub(r"_\d{4}\.hdf5$", "", path)
    found = sorted(glob.glob(base + "_[0-9][0-9][0-9][0-9].hdf5"))
    return found or [path]


def fit_growth(times, amps):
    """Slope of a least-squares line through ln M over FIT_WINDOW, and the
    line's (t, M) ends; None with fewer than 3 snapshots there."""
    t, m = np.asarray(times), np.asarray(amps)
    keep = (t > FIT_WINDOW[0] - 1e-6) & (t < FIT_WINDOW[1] + 1e-6)
    if keep.sum() < 3:
        return None
    slope, offset = np.polyfit(t[keep], np.log(m[keep]), 1)
    ends = np.array(FIT_WINDOW)
    return slope, ends, np.exp(offset + slope * ends)


def main():
    args = common.parser(__doc__, "kelvin_helmholtz.png").parse_args()
    series = [common.read_snapshot(p) for p in siblings(args.snapshot)]
    times = [s["time"] for s in series]
    amps = [mode_amplitude(s) for s in series]
    snap = common.read_snapshot(args.snapshot)
    gamma = snap["gamma"]
    sigma = kh_linear.mcnally_rate(gamma=gamma)
    metrics = {"time": snap["time"], "mode_amplitude": mode_amplitude(snap),
               "mode_amplitude_t0": amps[0], "growth_rate_linear_theory": sigma}
    widths = {t: layer_width(s) for t, s in zip(times, series)
              if abs(t - FIT_WINDOW[0]) < 1e-6 or abs(t - FIT_WINDOW[1]) < 1e-6}
    for t, w in sorted(widths.items()):
        metrics[f"layer_width_t{t:g}"] = w
    if len(widths) == 2:
        metrics["growth_rate_linear_at_width"] = kh_linear.mcnally_rate(
            width=np.mean(list(widths.values())), gamma=gamma)
    fit = fit_growth(times, amps)
    if fit:
        theory = kh_linear.seed_response(np.asarray(times), gamma)[0]
        metrics.update(growth_rate=fit[0], growth_rate_rel_error=fit[0] / sigma - 1,
                       growth_rate_linear_seed=fit_growth(times, theory)[0])
    metrics.update(common.energy_metric(args, metrics["time"]))
    common.report(metrics)

    def draw():
        fig, axes = common.figure(2)
        fine = np.linspace(0, max(times), 200)
        total, growing = kh_linear.seed_response(fine, gamma)
        axes[0].semilogy(times, amps, "o-", label="M, snapshots")
        axes[0].semilogy(fine, total, "k--", lw=1, label="linear theory, seed")
        axes[0].semilogy(fine, growing, "k:", label=f"eigenmode, sigma = {sigma:.3g}")
        if fit:
            axes[0].semilogy(fit[1], fit[2], "r-", lw=2,
                             label=f"fit, rate = {fit[0]:.3g}")
        axes[0].set_ylim(top=max(3 * max(amps), 0.1))
        axes[0].set_xlabel("t")
        axes[0].set_ylabel("mode amplitude M")
        axes[0].legend(fontsize=8)
        sc = axes[1].scatter(snap["x"][:, 0], snap["x"][:, 1], c=snap["rho"], s=1,
                             cmap="viridis")
        fig.colorbar(sc, ax=axes[1], label="density")
        axes[1].set_aspect("equal")
        axes[1].set_title(f"t = {snap['time']:g}")
        common.save(fig, args.out)

    common.try_plot(draw)


if __name__ == "__main__":
    main()
