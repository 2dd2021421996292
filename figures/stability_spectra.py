"""Leading eigenvalues about stationary states in the complex plane, one panel per case,
every grid size (and the remeshing gauge where computed), with the leading mode's normal
displacement drawn on the shape, from the stability study's JSON.

Usage: python figures/stability_spectra.py data/full/benchmarks/stability_spectra.json
           OUT.pdf OUT.png
Both axes are linear within 1 and logarithmic beyond (symlog): the slow modes
(|lambda| ~ 0.1) and the fast ones (~100) on one axis.  Dashed: -1/tau of the relaxation
measured in the time-dependent runs.
"""
import json
import sys

import numpy as np

from _common import plt, save


def main(path, pdf, png):
    with open(path) as f:
        out = json.load(f)
    parts = out["parts"]
    cases = out["cases"]
    measured = out["measured"]
    n = len(cases)
    fig, axes = plt.subplots(n, 2, figsize=(7.2, 1.55 * n),
                             gridspec_kw=dict(width_ratios=[3.2, 1.0]))
    for i, (delta, bo, Ns) in enumerate(cases):
        ax, axs = axes[i]
        markers = ("o", "x", "d", "s")
        Ns = [N for N in Ns if f"d{delta:g}_bo{bo:g}_N{N}_normal.json" in parts]
        for j, N in enumerate(Ns):
            p = parts[f"d{delta:g}_bo{bo:g}_N{N}_normal.json"]
            lam = np.array([complex(*x) for x in p["eigenvalues"]])
            ax.plot(lam.real, lam.imag, markers[j], color=f"C{(0, 1, 3, 4)[j]}",
                    ms=5 if j != 1 else 6, mfc="none" if j != 1 else None, label=f"N = {N}")
        key = f"d{delta:g}_bo{bo:g}_N{Ns[0]}_remeshed.json"
        if key in parts:
            lam = np.array([complex(*x) for x in parts[key]["eigenvalues"]])
            ax.plot(lam.real, lam.imag, "+", color="C2", ms=7,
                    label=f"N = {Ns[0]}, remeshing gauge")
        m = measured.get(f"{delta:g}:{bo:g}")
        if m:
            ax.axvline(-1.0 / m["tau"], color="k", ls="--", lw=0.8,
                       label=f"measured $-1/\\tau$ = {-1.0 / m['tau']:.3g}")
        ax.axvline(0.0, color="0.6", lw=0.6)
        ax.set_xscale("symlog", linthresh=1.0)
        ax.set_xlim(-300, 100)
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_ylim(-300, 300)
        ax.set_ylabel("Im $\\lambda$")
        ax.text(0.01, 0.9, f"$\\Delta$ = {delta:g}, Bo = {bo:g}", transform=ax.transAxes,
                fontsize=8, va="top")
        ax.legend(fontsize=6, loc="lower left", ncol=2)
        # the leading mode on the shape (first grid size): r, z and the displacement
        p = parts[f"d{delta:g}_bo{bo:g}_N{Ns[0]}_normal.json"]
        r, z = np.array(p["grid_r"]), np.array(p["grid_z"])
        v = np.array(p["eigenvectors"][0])
        v = v / np.max(np.abs(v))
        sc = axs.scatter(r, z, c=v, s=3, cmap="coolwarm", vmin=-1, vmax=1)
        axs.scatter(-r, z, c=v, s=3, cmap="coolwarm", vmin=-1, vmax=1)
        axs.set_aspect("equal")
        axs.set_xticks([])
        axs.set_yticks([])
        lead = p["eigenvalues"][0][0]
        axs.set_title(f"mode of $\\lambda_1$ = {lead:.3g}", fontsize=7)
    axes[-1][0].set_xlabel("Re $\\lambda$ (time unit $\\eta R_0^3/\\kappa$)")
    fig.colorbar(sc, ax=axes[-1][1], orientation="horizontal", fraction=0.08,
                 label="normal displacement")
    fig.suptitle("Leading eigenvalues of the linearised evolution about stationary states",
                 fontsize=9)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
