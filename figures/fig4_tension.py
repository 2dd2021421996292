"""Fig. 4: tension at the tether/mother junction against 1/r^2 for all stationary states
with a developed tether, with the tether balance gamma = 1/(2 r^2); inset: the tether force
balance 2 pi (1/r - 1/R2) against (2/9) L Bo with the fitted slope lambda, for the
definitions of L and R2 that the fit JSON names as chosen (``definitions``).

Usage: python figures/fig4_tension.py OUT.pdf OUT.png TABLE.csv LAMBDA.json
"""
import json
import sys

import numpy as np
import pandas as pd

from _common import DAUGHTER_LABELS, LENGTH_LABELS, plt, save


def main(pdf, png, table, fit):
    res = json.load(open(fit))
    df = pd.read_csv(table)
    df = df[df.has_tether.astype(bool) & (df.aspect_ratio >= res["min_aspect_ratio"])]
    fig, ax = plt.subplots(figsize=(5.6, 4.4))
    sc = ax.scatter(1 / df.tether_radius ** 2, df.junction_tension, c=df.delta, s=14,
                    cmap="viridis", edgecolor="k", lw=0.3, zorder=3)
    xl = np.array([0.0, 1.05 * np.max(1 / df.tether_radius ** 2)])
    ax.plot(xl, 0.5 * xl, "k--", lw=0.9, label=r"$\gamma = 1/(2 r^2)$")
    ax.set_xlabel(r"$1/r^2$ [$R_0^{-2}$]")
    ax.set_ylabel(r"junction tension $\gamma_j$ [$\kappa/R_0^2$]")
    ax.set_xlim(0, xl[1])
    ax.set_ylim(0, 1.05 * 0.5 * xl[1])
    cb = fig.colorbar(sc, ax=ax, pad=0.01)
    cb.set_label(r"$\Delta$")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(f"{len(df)} stationary states with a tether (L/2r >= "
                 f"{res['min_aspect_ratio']:g})", fontsize=8.5)
    ins = ax.inset_axes([0.58, 0.1, 0.38, 0.36])
    defs = res["definitions"]
    x = (2 / 9) * df[defs["length_column"]] * df.bo
    y = 2 * np.pi * (1 / df.tether_radius - 1 / df[defs["daughter_radius"]])
    ins.scatter(x, y, s=5, c=df.delta, cmap="viridis", lw=0)
    xx = np.array([0, 1.05 * x.max()])
    ins.plot(xx, res["lambda"] * xx, "k-", lw=0.8)
    ins.set_xlabel(r"$(2/9)\,L\,\mathrm{Bo}$", fontsize=7)
    ins.set_ylabel(r"$2\pi(1/r - 1/R_2)$", fontsize=7)
    ins.tick_params(labelsize=6)
    ins.text(0.04, 0.95, f"$\\lambda$ = {res['lambda']:.3f} [{res['ci_low']:.3f}, "
             f"{res['ci_high']:.3f}]\n$L$: {LENGTH_LABELS[defs['length']]}\n"
             f"{DAUGHTER_LABELS[defs['daughter_radius']]}", transform=ins.transAxes,
             va="top", fontsize=5.5)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
