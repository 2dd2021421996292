"""Work-precision plot of the stationary solver from its benchmark CSV.

Usage: python figures/steady_work_precision.py
           data/full/benchmarks/steady_work_precision.csv OUT.pdf OUT.png
One panel per test state: the largest relative error over U, r, L, R2 and the tensions
(against the finest run, mesh_tol 1e-12) and the independent residual, against the
collocation nodes, as the panel tolerance mesh_tol goes from 1e-5 to 1e-10; each point is
labelled with mesh_tol and the wall time of the solve from the neighbouring state (one
core).  The time hardly depends on the mesh (the outer iteration count dominates), so the
nodes are the clearer axis.  Errors at rounding level are drawn at 1e-16.
"""
import sys

import numpy as np
import pandas as pd

from _common import plt, save

ERRS = ("err_velocity", "err_tether_radius", "err_tether_length", "err_daughter_radius",
        "err_junction_tension", "err_daughter_tension")


def main(csv, pdf, png):
    df = pd.read_csv(csv, comment="#")
    df = df[df.mesh_tol > 1e-12]
    states = list(dict.fromkeys(df.state))
    fig, axes = plt.subplots(1, len(states), figsize=(4.0 * len(states), 3.8),
                             constrained_layout=True, sharey=True)
    for ax, name in zip(np.atleast_1d(axes), states):
        g = df[df.state == name].sort_values("mesh_tol", ascending=False)
        err = np.maximum(g[list(ERRS)].max(axis=1, skipna=True).to_numpy(), 1e-16)
        ax.semilogy(g.nodes, err, "o-", ms=4, lw=1, label="max error of U, r, L, R2, tensions")
        ax.semilogy(g.nodes, g.residual, "s--", ms=4, lw=1, label="independent residual")
        for (_, r), e in zip(g.iterrows(), err):
            ax.annotate(f"{r.mesh_tol:.0e}, {r.seconds:.1f} s", (r.nodes, e), fontsize=6,
                        textcoords="offset points", xytext=(3, 3))
        ax.set_title(f"{name}: {int(g.panels.min())}-{int(g.panels.max())} panels", fontsize=9)
        ax.set_xlabel("collocation nodes")
        ax.grid(True, which="major", alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("relative error against mesh_tol 1e-12")
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.suptitle("tether steady: accuracy against resolution (labels: mesh_tol, wall time "
                 "from the neighbouring state, one core)", fontsize=10)
    save(fig, pdf, png, dpi=150)


if __name__ == "__main__":
    main(*sys.argv[1:4])
