"""Work-precision plot of the time stepper from its benchmark CSV.

Usage: python figures/evolve_work_precision.py
           data/full/benchmarks/evolve_work_precision.csv OUT.pdf OUT.png
Left: errors at T (velocity, shape, centroid) against the number of accepted steps as the
local error tolerance varies (adaptive grid; steps are the machine-independent cost, the
wall times are in the CSV and BENCHMARKS.md), for ROS2 (filled) and ROS34PW2 (open), with
the slopes of a second- and a third-order method;
right: the same errors against the Fourier grid size N at a fixed tolerance.  References:
the finest run of each sweep (marked in the CSV).
"""
import sys

from matplotlib.ticker import NullFormatter
import numpy as np
import pandas as pd

from _common import plt, save

ERRORS = {"velocity_error": ("U (relative)", "o-"),
          "shape_error": ("shape [R0]", "s--"),
          "centroid_error": ("centroid [R0]", "^:")}


def main(csv, pdf, png):
    df = pd.read_csv(csv, comment="#")
    df = df[~df.reference.astype(bool)]
    scheme = df.scheme if "scheme" in df else pd.Series("ros2", index=df.index)
    tol = df[(df.sweep == "tolerance") & (scheme == "ros2")].sort_values("tol",
                                                                         ascending=False)
    tol3 = df[(df.sweep == "tolerance") & (scheme == "ros34pw2")].sort_values(
        "tol", ascending=False)
    res = df[df.sweep == "resolution"].sort_values("N")
    meta = df.iloc[0]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    for col, (label, style) in ERRORS.items():
        axes[0].loglog(tol.steps, tol[col], style, ms=4, lw=1, label=label)
        axes[1].semilogy(res.N, res[col], style, ms=4, lw=1, label=label)
        if len(tol3):
            # markers only: at loose tolerances ROS34PW2's step is not set by the
            # tolerance (docs/dynamics.md), so its points are not ordered in steps
            line = axes[0].lines[-1]
            axes[0].loglog(tol3.steps, tol3[col], style[0], ms=5, mfc="none",
                           color=line.get_color(), label=f"{label}, ROS34PW2")
    for _, r in tol.iterrows():
        axes[0].annotate(f"{r.tol:.0e}", (r.steps, r.shape_error), fontsize=6,
                         textcoords="offset points", xytext=(3, 3))
    n0, e0 = tol.steps.iloc[0], tol.shape_error.iloc[0]
    n = np.array([n0, tol.steps.iloc[-1]], dtype=float)
    axes[0].loglog(n, 0.5 * e0 * (n / n0) ** -2.0, color="0.5", lw=0.8,
                   label="slope -2 (second order)")
    if len(tol3):
        for _, r in tol3.iterrows():
            axes[0].annotate(f"{r.tol:.0e}", (r.steps, r.shape_error), fontsize=6,
                             textcoords="offset points", xytext=(3, -8), color="C1")
        tight = tol3.sort_values("steps").tail(3)
        n0, e0 = tight.steps.iloc[0], tight.shape_error.iloc[0]
        n = np.array([n0, tight.steps.iloc[-1]], dtype=float)
        axes[0].loglog(n, 0.5 * e0 * (n / n0) ** -3.0, color="0.5", lw=0.8, ls="--",
                       label="slope -3 (third order)")
    axes[0].set_xlabel("accepted steps to T")
    axes[0].xaxis.set_minor_formatter(NullFormatter())
    axes[0].set_ylabel("error at T against the finest run")
    axes[0].set_title("local error tolerance (labels), adaptive grid", fontsize=9)
    axes[1].set_xlabel("Fourier grid size N (fixed)")
    axes[1].set_title(f"grid size at tol = {res.tol.iloc[0]:.0e}", fontsize=9)
    axes[0].legend(fontsize=7)
    for ax in axes:
        ax.grid(True, which="major", alpha=0.3)
    fig.suptitle(f"tether evolve: Delta = {meta.delta:g}, Bo = {meta.bo:g} from the prolate "
                 f"spheroid, errors at T = {meta.t_end:g}", fontsize=10)
    save(fig, pdf, png, dpi=150)


if __name__ == "__main__":
    main(*sys.argv[1:4])
