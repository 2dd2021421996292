"""The drainage law: the relaxation time of the slowest mode of tethered stationary states
against the Poiseuille prediction of the flow through the tether's lumen
(``python -m tether.dynamics.drainage``; docs/dynamics.md).

Left: tau = -1/lambda (the linearisation on the collocation panels) and the Poiseuille
estimate tau_P = dV2 / (G d(dp)) with the lubrication conductance of the actual profile and
with a uniform tube of the tether's least radius and length, against Bo.  Right: the
ratio tau_P / tau against the tether's aspect ratio L / (2 r).

Usage: python figures/drainage.py OUT.pdf OUT.png DRAINAGE.json
"""
import json
import sys

import numpy as np

from _common import plt, save


def main(pdf, png, path):
    rows = json.load(open(path))["rows"]
    bo = np.array([r["bo"] for r in rows])
    tau = np.array([r["relaxation_time"] for r in rows])
    lub = np.array([r["tau_poiseuille"] for r in rows])
    uni = np.array([r["tau_poiseuille_uniform"] for r in rows])
    aspect = np.array([r["tether_length"] / (2 * r["tether_radius"]) for r in rows])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.6))
    ax.semilogy(bo, tau, "ko-", ms=4, label="slowest mode, -1/lambda")
    ax.semilogy(bo, lub, "s--", color="tab:blue", ms=4,
                label="Poiseuille, lubrication conductance")
    ax.semilogy(bo, uni, "^:", color="tab:orange", ms=4,
                label="Poiseuille, uniform tube pi r^4 / 8L")
    ax.set_xlabel("Bo")
    ax.set_ylabel("relaxation time")
    ax.set_title(f"Delta = {rows[0]['delta']:g}")
    ax.legend(fontsize=7)
    bx.semilogx(aspect, lub / tau, "s--", color="tab:blue", ms=4, label="lubrication")
    bx.semilogx(aspect, uni / tau, "^:", color="tab:orange", ms=4, label="uniform tube")
    bx.axhline(1.0, color="k", lw=0.5)
    bx.set_xlabel("aspect ratio L / (2 r)")
    bx.set_ylabel("tau_P / tau")
    bx.legend(fontsize=7)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
