"""lambda by measurement definition and sample, and per excess area, from the fit JSON.

Left: lambda with its 95 % bootstrap interval for every pair of a tether-length definition
and a daughter radius, on both samples of states (all tethered states; the paper's stated
range), the paper's 0.684 as a line.  Right: lambda per excess area Delta for the chosen
definition and for the neck-to-flare length, on all states: lambda is not a constant of
the family.

Usage: python figures/lambda_sensitivity.py OUT.pdf OUT.png LAMBDA.json
"""
import json
import sys

import numpy as np

from _common import DAUGHTER_LABELS, LENGTH_LABELS, plt, save

SAMPLE_STYLE = {"all": dict(color="k", marker="o"),
                "paper_range": dict(color="tab:orange", marker="s")}


def main(pdf, png, fit):
    res = json.load(open(fit))
    chosen = f"{res['definitions']['length']}|{res['definitions']['daughter_radius']}"
    keys = list(res["fits"]["all"])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.6, 4.2),
                                 gridspec_kw=dict(width_ratios=[1.35, 1]))
    ypos = np.arange(len(keys))[::-1]
    for j, (sample, style) in enumerate(SAMPLE_STYLE.items()):
        for y, key in zip(ypos, keys):
            f = res["fits"][sample][key]
            if not np.isfinite(f["value"]):
                continue
            yy = y + (0.17 if j == 0 else -0.17)
            ax.errorbar(f["value"], yy, xerr=[[f["value"] - f["ci_low"]],
                                              [f["ci_high"] - f["value"]]],
                        ms=4, lw=1, capsize=2, ls="none",
                        mfc="w" if key != chosen else style["color"], **style,
                        label=f"{sample.replace('_', ' ')} ({res['samples'][sample]['n']} "
                              "states)" if y == ypos[0] else None)
    labels = []
    for key in keys:
        length, daughter = key.split("|")
        labels.append(f"{LENGTH_LABELS[length]}\n{DAUGHTER_LABELS[daughter]}")
    ax.set_yticks(ypos, labels, fontsize=6.5)
    for tick, key in zip(ax.get_yticklabels(), keys):
        if key == chosen:
            tick.set_fontweight("bold")
    ax.axvline(res["paper_lambda"], color="tab:red", lw=1, ls="--",
               label=f"paper: {res['paper_lambda']}")
    ax.set_xlabel(r"$\lambda$ (95 % bootstrap interval)")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("by definition of $L$ and $R_2$ (filled: chosen)", fontsize=8.5)

    for key, style in ((chosen, dict(color="k", marker="o")),
                       ("tether_length|daughter_radius", dict(color="tab:blue", marker="^"))):
        per = res["by_delta"]["all"][key]
        d = np.array([float(k) for k in per])
        v = np.array([per[k]["value"] for k in per])
        lo = np.array([per[k]["ci_low"] for k in per])
        hi = np.array([per[k]["ci_high"] for k in per])
        length, daughter = key.split("|")
        bx.errorbar(d, v, yerr=[v - lo, hi - v], ms=4, lw=1, capsize=2,
                    label=f"{LENGTH_LABELS[length]}, {DAUGHTER_LABELS[daughter]}", **style)
    bx.axhline(res["paper_lambda"], color="tab:red", lw=1, ls="--")
    bx.set_xlabel(r"excess area $\Delta$")
    bx.set_ylabel(r"$\lambda$ per $\Delta$")
    bx.legend(fontsize=6.5, loc="lower right")
    bx.set_title("per excess area (all states)", fontsize=8.5)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
