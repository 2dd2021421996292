"""Work-precision plot of the boundary-integral core from its benchmark CSV.

Usage: python figures/bie_work_precision.py data/full/benchmarks/bie_work_precision.csv
           OUT.pdf OUT.png
Left: relative drag error against median wall time (one core); right: max relative
traction error against unknowns.  One colour per aspect ratio, one marker per variant.
"""
import sys

import pandas as pd

from _common import plt, save


def main(csv, pdf, png):
    df = pd.read_csv(csv, comment="#")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    colors = {1.0: "C0", 10.0: "C1", 100.0: "C2", 200.0: "C3"}
    markers = {"graded n=16": "o-", "graded n=8": "s--", "uniform n=16": "^:"}
    for (ar, variant), g in df.groupby(["aspect_ratio", "variant"]):
        g = g.sort_values("unknowns").drop_duplicates("unknowns")
        kw = dict(color=colors.get(ar, "k"), ms=4, lw=1)
        axes[0].loglog(g.seconds, g.drag_rel_error, markers[variant], **kw,
                       label=f"AR {ar:g}, {variant}")
        axes[1].loglog(g.unknowns, g.traction_rel_error, markers[variant], **kw)
    axes[0].set_xlabel("wall time per solve [s] (assembly + LU, one core)")
    axes[0].set_ylabel("relative drag error")
    axes[0].axhline(1e-10, color="0.6", lw=0.8)
    axes[0].axhline(1e-8, color="0.6", lw=0.8, ls="--")
    axes[0].axvline(0.5, color="0.6", lw=0.8, ls=":")
    axes[1].set_xlabel("unknowns 2N")
    axes[1].set_ylabel("max relative traction error")
    axes[0].legend(fontsize=6.5, ncol=2)
    fig.suptitle("Rigid prolate spheroids translating along their axis: exact drag "
                 "(Oberbeck) and traction $t \\propto x\\cdot n$", fontsize=10)
    for ax in axes:
        ax.grid(True, which="major", alpha=0.3)
    save(fig, pdf, png, dpi=150)


if __name__ == "__main__":
    main(*sys.argv[1:4])
