"""The friction prefactor of the paper's Eq. (9) state by state, lambda_i =
2 pi (1/r - 1/R2) / ((2/9) L Bo) with the model length and the rear-pole R2
(docs/lambda.md), against the tether's aspect ratio L/(2r): the default sweep's states and
the range run's, with the paper's 0.684 and the sweep's fit through the origin.

Usage: python figures/lambda_aspect.py OUT.pdf OUT.png RANGE_TABLE.csv SWEEP_TABLE.csv
           SWEEP_LAMBDA.json
"""
import json
import sys

import pandas as pd

from _common import plt, save
from tether.analysis.asymptotics import state_lambdas


def main(pdf, png, table, sweep, lam_json):
    fit = json.load(open(lam_json))
    fig, ax = plt.subplots(figsize=(6.0, 3.8))
    sw = state_lambdas(pd.read_csv(sweep), fit["min_aspect_ratio"])
    ax.semilogx(sw.aspect_ratio, sw.lambda_state, ".", color="0.6", ms=4,
                label="default sweep")
    rng = state_lambdas(pd.read_csv(table), fit["min_aspect_ratio"])
    for i, (delta, g) in enumerate(rng.groupby("delta")):
        g = g.sort_values("aspect_ratio")
        ax.semilogx(g.aspect_ratio, g.lambda_state, "o-", color=f"C{i}", ms=3, lw=0.8,
                    label=f"range, $\\Delta$ = {delta:g}")
    ax.axhline(fit["paper_lambda"], color="k", lw=0.8, ls="--",
               label=f"paper: {fit['paper_lambda']:g}")
    ax.axhline(fit["lambda"], color="k", lw=0.8, ls=":",
               label=f"sweep's fit: {fit['lambda']:.3f}")
    ax.set_xlabel("aspect ratio L/(2r)")
    ax.set_ylabel("$\\lambda_i$ (model length, rear-pole $R_2$)")
    ax.legend(fontsize=7)
    ax.set_title("Friction prefactor of each state against the tether's slenderness",
                 fontsize=9)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
