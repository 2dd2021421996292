"""Fig. 1: settling from a prolate shape to the stationary tethered shape, shapes at
increasing times (time stamps in eta R0^3/kappa) with the stationary state of the same
(Delta, Bo) for comparison, and the approach to rest.

Usage: python figures/fig1_dynamics.py OUT.pdf OUT.png EVOLVE.h5 STEADY.h5
           [--rest REST.h5] [--times T1,T2,...] [--spectrum SPECTRUM.json]
           [--relative-velocity]

EVOLVE.h5 is a run of `tether evolve` from the prolate shape (the formation), REST.h5 a run
of the same case to rest (`--discretisation panels`): with --rest the shapes and histories
drawn are REST.h5's, and EVOLVE.h5's velocity is drawn dashed over its own times, the check
of the other discretisation.  Top: shapes to scale, side by side
(front pole at the bottom); the last one in red is the stationary solution of
`tether steady`.  Bottom, against time on a log axis: the settling velocity U, its distance
to the stationary value |U / U_steady - 1| with the slowest mode of the linearised
evolution e^(-t / tau) (--spectrum: the stability study's JSON, tether.dynamics.stability),
the tether radius, and the relative shape-change rate with the stationarity threshold.
--times shows only the snapshots nearest to these times (and the last one);
--relative-velocity marks the 1e-4 level on |U / U_steady - 1| (the target of the
long-time comparison of the benchmarks target).
"""
import argparse
import json

import h5py
import numpy as np
from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter

from _common import draw_shape, plt, read_profile, save


def read_run(path):
    """(attrs, snapshots [(t, r, z)], history {column: array}) of a tether evolve file."""
    with h5py.File(path, "r") as f:
        attrs = dict(f.attrs)
        snaps = [(float(g.attrs["time"]), g["r"][()], g["z"][()])
                 for _, g in sorted(f["snapshots"].items())]
        hist = {k: f["history"][k][()] for k in ("time", "velocity", "min_radius",
                                                 "shape_rate") if k in f["history"]}
    return attrs, snaps, hist


COLUMNS = ("time", "velocity", "min_radius", "shape_rate")


def slowest_mode(path, delta, bo):
    """(lambda, tau) of the slowest mode at (delta, bo) from the stability study's JSON
    on its finest mesh, or None."""
    with open(path) as f:
        study = json.load(f)
    for case in study.get("cases", []):
        if np.isclose(case["delta"], delta) and np.isclose(case["bo"], bo):
            lam = case["rows"][0]["eigenvalues"][0][0]
            return lam, -1.0 / lam
    return None


def main(pdf, png, evolve, steady, rest=None, times=None, spectrum=None,
         relative_velocity=False):
    formation = read_run(evolve)
    attrs, snaps, hist = read_run(rest) if rest else formation
    hist = {k: hist.get(k, np.full(len(hist["time"]), np.nan)) for k in COLUMNS}
    if times:
        snaps = nearest_snapshots(snaps, times)
    settings = json.loads(attrs["settings"])
    sa, _, rs, zs, _ = read_profile(steady)
    slow = slowest_mode(spectrum, float(attrs["delta"]), float(attrs["bo"])) \
        if spectrum else None
    fig = plt.figure(figsize=(9.6, 6.8))
    ax = fig.add_axes([0.02, 0.40, 0.96, 0.55])
    draw_shapes(ax, snaps, rs, zs)
    ax.set_title(title(attrs, formation[0] if rest else None, slow), fontsize=8)
    t = hist["time"]
    pos = t > 0
    axes = [fig.add_axes([0.07 + i * 0.245, 0.08, 0.17, 0.24]) for i in range(4)]
    a0, a1, a2, a3 = axes
    draw_velocity(a0, a1, t, pos, hist["velocity"], sa["velocity"], slow,
                  attrs.get("stationary"))
    if rest:
        draw_other_run(a0, a1, formation[2], sa["velocity"])
    a1.set_ylabel("|U / U$_{steady}$ - 1|")
    draw_neck_and_rate(a2, a3, t, pos, hist, sa, settings)
    if relative_velocity:
        draw_relative_velocity(a1)
    a2.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    a2.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    for a in (a1, a2):
        a.yaxis.set_minor_formatter(NullFormatter())
    for a in axes:
        a.set_xlabel("t")
        a.tick_params(labelsize=7)
    save(fig, pdf, png)


def nearest_snapshots(snaps, times):
    """The snapshots nearest to ``times``, and the last one, in order of time."""
    all_t = np.array([t for t, _, _ in snaps])
    keep = sorted({int(np.argmin(np.abs(all_t - t))) for t in times} | {len(snaps) - 1})
    return [snaps[i] for i in keep]


def draw_shapes(ax, snaps, rs, zs):
    """The snapshots side by side with their times, then the stationary shape in red."""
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


def title(attrs, formation=None, slow=None):
    """The figure's title: the case and how far the run got; ``formation``: the attributes
    of the grid run drawn dashed (with --rest); ``slow``: (lambda, tau) of the slowest
    mode."""
    status = (f"stationary at t = {attrs['final_time']:.4g}" if attrs.get("stationary")
              else f"not yet stationary at t = {attrs['final_time']:.3g}")
    text = (f"$\\Delta$ = {attrs['delta']:g}, Bo = {attrs['bo']:g}: settling from a prolate "
            f"spheroid (time in $\\eta R_0^3/\\kappa$; {status})")
    if formation is not None:
        text += (f"\nimplicit BDF steps on the collocation panels (dashed: the Fourier-grid "
                 f"run to t = {formation['final_time']:.3g})")
    if slow:
        text += (f"; slowest mode of the stationary state: $\\lambda$ = {slow[0]:.4g}, "
                 f"$\\tau$ = {slow[1]:.4g}")
    return text


def draw_velocity(a0, a1, t, pos, velocity, steady_velocity, slow, stationary):
    """U against t (a0) and |U / U_steady - 1| (a1), with the slowest mode's e^(-t/tau)
    fitted to the late half of a run that reached rest."""
    a0.semilogx(t[pos], velocity[pos], "k", lw=1)
    a0.axhline(steady_velocity, color="C3", ls="--", lw=0.8)
    a0.set_ylabel("U")
    gap = np.abs(velocity / steady_velocity - 1.0)
    a1.loglog(t[pos], gap[pos], "k", lw=1)
    if slow and stationary:
        late = pos & (t > 0.5 * t[-1])
        c = np.exp(np.mean(np.log(gap[late]) + t[late] / slow[1]))
        tt = np.geomspace(max(t[pos][0], 1e-3 * t[-1]), t[-1], 200)
        a1.loglog(tt, c * np.exp(-tt / slow[1]), color="C0", ls=":", lw=1.2,
                  label=f"$e^{{-t/\\tau}}$, $\\tau$ = {slow[1]:.3g}")
        a1.legend(fontsize=6, loc="lower left")


def draw_other_run(a0, a1, other, steady_velocity):
    """The other discretisation's U and |U / U_steady - 1| (history ``other``), dashed."""
    ok = other["time"] > 0
    a0.semilogx(other["time"][ok], other["velocity"][ok], color="C1", ls="--", lw=1)
    a1.loglog(other["time"][ok], np.abs(other["velocity"][ok] / steady_velocity - 1.0),
              color="C1", ls="--", lw=1)


def draw_neck_and_rate(a2, a3, t, pos, hist, sa, settings):
    """The neck radius against the stationary tether radius (a2), the shape-change rate
    against the run's stationarity threshold (a3; ``settings``: the run's)."""
    a2.loglog(t[pos], hist["min_radius"][pos], "k", lw=1)
    if np.isfinite(sa.get("tether_radius", np.nan)):
        a2.axhline(sa["tether_radius"], color="C3", ls="--", lw=0.8)
    a2.set_ylabel("tether radius (neck)")
    if "shape_rate" in hist and np.any(np.isfinite(hist["shape_rate"])):
        a3.loglog(t[pos], hist["shape_rate"][pos], "k", lw=1)
        a3.axhline(settings["stat_rate"], color="0.5", ls="--", lw=0.8)
        a3.set_ylabel("shape-change rate [1/t]")


def draw_relative_velocity(a1):
    """The benchmark's target on |U / U_steady - 1| (a1): the 1e-4 level
    (--relative-velocity)."""
    a1.axhline(1e-4, color="C3", ls="--", lw=0.8)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("pdf")
    p.add_argument("png")
    p.add_argument("evolve")
    p.add_argument("steady")
    p.add_argument("--rest", default=None)
    p.add_argument("--times", type=lambda v: [float(x) for x in v.split(",")])
    p.add_argument("--spectrum", default=None)
    p.add_argument("--relative-velocity", action="store_true")
    args = p.parse_args()
    main(args.pdf, args.png, args.evolve, args.steady, args.rest, args.times, args.spectrum,
         args.relative_velocity)
