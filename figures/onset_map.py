"""Where a tether exists: the (Delta, Bo) plane with the smallest Bo at which the
stationary shape has a tether of aspect ratio L/(2r) >= 5 (tether.analysis.onset), the
states computed on the way (no tether: prolate or pear shapes; a tether shorter than 5
diameters; a tether) and the states of the default sweep and of the range run.

Usage: python figures/onset_map.py OUT.pdf OUT.png ONSET_TABLE.csv SWEEP_TABLE.csv
           RANGE_TABLE.csv ONSET.csv [ONSET.csv ...]
"""
import sys

import pandas as pd

from _common import plt, save
from tether.analysis.onset import read_onset


def main(pdf, png, onset_table, sweep, table, *onsets):
    on = pd.read_csv(onset_table)
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    first = {"none": True, "short": True, "tether": True}
    for path in onsets:
        rows, _ = read_onset(path)
        ar = rows.aspect_ratio.to_numpy()
        none = ~rows.has_tether.astype(bool).to_numpy()
        short = ~none & ~(ar >= 5)
        for sel, key, kw in ((none, "none", dict(marker="o", mfc="none", color="C0")),
                             (short, "short", dict(marker="o", color="0.6")),
                             (~none & ~short, "tether", dict(marker="o", color="C3"))):
            label = {"none": "no tether (prolate, pear)", "short": "tether, L/(2r) < 5",
                     "tether": "tether, L/(2r) >= 5"}[key] if first[key] and sel.any() else None
            if sel.any():
                first[key] = False
            ax.plot(rows.delta[sel], rows.bo[sel], ls="none", ms=2.5, label=label, **kw)
    ok = on.dropna(subset=["onset_bo"])
    ax.plot(ok.delta, ok.onset_bo, "k-", lw=1.2, label="onset: L/(2r) = 5")
    sw, rg = pd.read_csv(sweep), pd.read_csv(table)
    ax.plot(sw.delta, sw.bo, "x", color="0.3", ms=3, label="default sweep")
    ax.plot(rg.delta, rg.bo, "+", color="C2", ms=4, label="range run")
    ax.set_yscale("log")
    ax.set_xlabel("excess area $\\Delta$")
    ax.set_ylabel("Bo")
    ax.set_ylim(10, 6000)
    ax.legend(fontsize=6, loc="lower left")
    ax.set_title("Where a stationary tether exists", fontsize=9)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
