"""The stationary families over the experimental range: tether radius r, tether length L and
settling velocity U/Bo against Bo up to 5000, one line per excess area (the range run's
chains), with the default sweep's states.

Usage: python figures/range_reach.py OUT.pdf OUT.png RANGE_TABLE.csv SWEEP_TABLE.csv
           STATE.h5 [STATE.h5 ...]
The listed states of each chain are the markers; U/Bo is also drawn along every
continuation step that led to them (the ``path`` group of each state file).
"""
import sys

import h5py
import numpy as np
import pandas as pd

from _common import plt, save


def path_velocities(states):
    rows = []
    for p in states:
        with h5py.File(p, "r") as f:
            if "path" in f:
                g = f["path"]
                rows.append(pd.DataFrame(dict(delta=g["delta"][()], bo=g["bo"][()],
                                              velocity=g["velocity"][()])))
    return pd.concat(rows).drop_duplicates(subset=["delta", "bo"]) if rows else None


def main(pdf, png, table, sweep, *states):
    rng = pd.read_csv(table)
    sw = pd.read_csv(sweep)
    path = path_velocities(states)
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 8.0), sharex=True)
    for i, (delta, g) in enumerate(rng.groupby("delta")):
        c = f"C{i}"
        g = g.sort_values("bo")
        t = g[g.has_tether.astype(bool)]
        axes[0].loglog(t.bo, t.tether_radius, "o-", color=c, ms=3, lw=1.0,
                       label=f"$\\Delta$ = {delta:g} (to Bo {g.bo.max():g})")
        axes[1].semilogx(t.bo, t.tether_length, "o-", color=c, ms=3, lw=1.0)
        if path is not None:
            p = path[np.isclose(path.delta, delta) & (path.bo > 0)].sort_values("bo")
            axes[2].semilogx(p.bo, -p.velocity / p.bo, "-", color=c, lw=0.8)
        axes[2].semilogx(g.bo, -g.velocity / g.bo, "o", color=c, ms=3)
    st = sw[sw.has_tether.astype(bool)]
    axes[0].loglog(st.bo, st.tether_radius, ".", color="0.6", ms=3, label="default sweep")
    axes[1].semilogx(st.bo, st.tether_length, ".", color="0.6", ms=3)
    axes[2].semilogx(sw.bo, -sw.velocity / sw.bo, ".", color="0.6", ms=3)
    axes[0].axhline(1e-3, color="0.5", lw=0.6, ls=":")
    axes[0].set_ylabel("tether radius r")
    axes[1].set_ylabel("tether length L")
    axes[2].set_ylabel("$-U/\\mathrm{Bo}$")
    axes[2].axhline(2 / 9, color="0.5", lw=0.6, ls=":")
    axes[2].set_xlabel("Bo")
    axes[0].legend(fontsize=7)
    axes[0].set_title("Stationary families over the experimental range", fontsize=9)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
