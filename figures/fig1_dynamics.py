"""Fig. 1: settling from a prolate shape, shapes at increasing times (time stamps in
eta R0^3/kappa), with the stationary state of the same (Delta, Bo) for comparison.

Usage: python figures/fig1_dynamics.py OUT.pdf OUT.png EVOLVE.h5 STEADY.h5
           [--times T1,T2,...] [--relative-velocity] [--stability SPECTRA.json]
Top: shapes to scale, side by side (front pole at the bottom); the last one in red is the
stationary solution of `tether steady`.  Bottom: settling velocity U(t), minimum radius and
(files that record it) the relative shape-change rate max |(u - U e_z).n| kappa_max against
time, with the stationary values and the stationarity threshold as dashed lines.

--times shows only the snapshots nearest to these times (and the last one); with
--relative-velocity the first panel is |U(t) / U_steady - 1| on a log scale, for a run that
reaches the stationary state (the long-time comparison of the benchmarks target).
--stability adds, under the title, what the linear stability study
(studies/stability_spectra.py) says of the stationary state at this (Delta, Bo): its
leading and slowest decaying eigenvalues on every grid computed and whether the two finest
grids on which the state is a fixed point agree (tether.analysis.spectra), or that it was
not computed.
"""
import argparse
import json

import h5py
import numpy as np

from _common import draw_shape, plt, read_profile, save

from tether.analysis.spectra import spectrum_summary


def stability_line(path, delta, bo):
    """One line on the stationary state's spectrum (every grid computed) from the
    stability study's JSON."""
    with open(path) as f:
        summary = spectrum_summary(json.load(f), delta, bo)
    rows = summary["rows"]
    if not rows:
        return "linear stability of the stationary state: not computed"
    compared = " and ".join(str(n) for n in summary["compared"])
    verdict = {"converged": f"N = {compared} agree to 10 %",
               "not converged": f"not converged: N = {compared} differ",
               "one grid": "one grid with the state a fixed point"}[summary["verdict"]]
    return ("stationary state linearised, N = " + " / ".join(str(r["N"]) for r in rows)
            + ": leading eigenvalue " + " / ".join(f"{r['leading'][0]:+.3g}" for r in rows)
            + ", slowest decaying "
            + " / ".join(f"{r['slowest_decaying'][0]:.3g}" for r in rows) + f" ({verdict})")


def main(pdf, png, evolve, steady, times=None, relative_velocity=False, stability=None):
    with h5py.File(evolve, "r") as f:
        a = dict(f.attrs)
        snaps = [(float(g.attrs["time"]), g["r"][()], g["z"][()])
                 for _, g in sorted(f["snapshots"].items())]
        if times:
            all_t = np.array([t for t, _, _ in snaps])
            keep = sorted({int(np.argmin(np.abs(all_t - t))) for t in times}
                          | {len(snaps) - 1})
            snaps = [snaps[i] for i in keep]
        hist = {k: f["history"][k][()] for k in ("time", "velocity", "min_radius",
                                                 "shape_rate") if k in f["history"]}
        settings = json.loads(a["settings"])
    sa, _, rs, zs, _ = read_profile(steady)
    fig = plt.figure(figsize=(9.0, 6.6))
    ax = fig.add_axes([0.02, 0.36, 0.96, 0.6])
    x = 0.0
    for t, r, z in snaps:
        draw_shape(ax, r, z - z[0], x0=x)
        ax.text(x, -0.25, f"t = {t:.3g}", ha="center", va="top", fontsize=7)
        x += 2.3
    draw_shape(ax, rs, zs - zs[0], x0=x + 0.3, color="C3")
    ax.text(x + 0.3, -0.25, "stationary\n(tether steady)", ha="center", va="top", fontsize=7,
            color="C3")
    ax.set_aspect("equal")
    ax.axis("off")
    status = "stationary" if a.get("stationary") else "not yet stationary"
    ax.set_title(f"$\\Delta$ = {a['delta']:g}, Bo = {a['bo']:g}: settling from a prolate "
                 f"spheroid (time in $\\eta R_0^3/\\kappa$; {status} at t = "
                 f"{a['final_time']:.3g})"
                 + (f"\n{stability_line(stability, float(a['delta']), float(a['bo']))}"
                    if stability else ""), fontsize=9 if not stability else 8)
    rate = "shape_rate" in hist and np.any(np.isfinite(hist["shape_rate"]))
    width = 0.235 if rate else 0.38
    ax1 = fig.add_axes([0.07, 0.07, width, 0.22])
    if relative_velocity:
        ax1.semilogy(hist["time"], np.abs(hist["velocity"] / sa["velocity"] - 1.0), "k", lw=1)
        ax1.axhline(1e-4, color="C3", ls="--", lw=0.8)      # the target
        ax1.set_ylabel("|U / U_steady - 1|")
    else:
        ax1.plot(hist["time"], hist["velocity"], "k", lw=1)
        ax1.axhline(sa["velocity"], color="C3", ls="--", lw=0.8)
        ax1.set_ylabel("U")
    ax1.set_xlabel("t")
    gap = 0.095 if rate else 0.13
    ax2 = fig.add_axes([0.07 + width + gap, 0.07, width, 0.22])
    ax2.semilogy(hist["time"], hist["min_radius"], "k", lw=1)
    if np.isfinite(sa.get("tether_radius", np.nan)):
        ax2.axhline(sa["tether_radius"], color="C3", ls="--", lw=0.8)
    ax2.set_xlabel("t")
    ax2.set_ylabel("minimum radius")
    if rate:
        ax3 = fig.add_axes([0.07 + 2 * (width + gap), 0.07, width, 0.22])
        ax3.semilogy(hist["time"], hist["shape_rate"], "k", lw=1)
        ax3.axhline(settings["stat_rate"], color="0.5", ls="--", lw=0.8)
        ax3.set_xlabel("t")
        ax3.set_ylabel("shape-change rate [1/t]")
    save(fig, pdf, png)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("pdf")
    p.add_argument("png")
    p.add_argument("evolve")
    p.add_argument("steady")
    p.add_argument("--times", type=lambda v: [float(x) for x in v.split(",")])
    p.add_argument("--relative-velocity", action="store_true")
    p.add_argument("--stability", default=None)
    args = p.parse_args()
    main(args.pdf, args.png, args.evolve, args.steady, args.times, args.relative_velocity,
         args.stability)
