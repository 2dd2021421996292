"""Continuation in Bo at fixed Delta: tether radius r, tether length L and settling velocity
U/Bo against Bo (the family is continuous: no jump), from the reach study's CSV files.

Usage: python figures/continuation_reach.py OUT.pdf OUT.png data/full/reach/d<Delta>.csv ...
Failed continuation attempts are marked with crosses at the Bo they aimed for; the title
of each column says how the continuation ended (status line of the CSV).
"""
import sys

import numpy as np
import pandas as pd

from _common import plt, save


def main(pdf, png, *csvs):
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 7.6), sharex=True)
    for i, path in enumerate(csvs):
        status = open(path).readline().lstrip("# ").strip()
        df = pd.read_csv(path, comment="#")
        ok = df[df.converged.astype(bool)]
        bad = df[~df.converged.astype(bool)]
        d = ok.delta.iloc[0] if len(ok) else df.delta.iloc[0]
        c = f"C{i}"
        ended = "reached" if status.startswith("status: reached") else "stalled"
        label = f"$\\Delta$ = {d:g}: to Bo {ok.bo.max():g} ({ended})"
        axes[0].semilogy(ok.bo, ok.tether_radius, "-", color=c, lw=1.2, label=label)
        axes[1].plot(ok.bo, ok.tether_length, "-", color=c, lw=1.2)
        axes[2].plot(ok.bo, -ok.velocity / ok.bo, "-", color=c, lw=1.2)
        if len(bad):
            axes[2].plot(bad.bo, np.interp(bad.bo, ok.bo, -ok.velocity / ok.bo), "x",
                         color=c, ms=4)
    axes[0].set_ylabel("tether radius r")
    axes[1].set_ylabel("tether length L")
    axes[2].set_ylabel("$-U/\\mathrm{Bo}$")
    axes[2].axhline(2 / 9, color="0.5", lw=0.6, ls=":")
    axes[2].set_xlabel("Bo")
    axes[0].legend(fontsize=7)
    axes[0].set_title("Stationary families by continuation in Bo (x: rejected steps)",
                      fontsize=9)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
