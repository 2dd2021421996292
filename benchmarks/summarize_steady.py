"""Markdown table of the stationary work-precision CSV (for BENCHMARKS.md), and the
benchmark's targets (TARGETS) against it.

Usage: python benchmarks/summarize_steady.py data/full/benchmarks/steady_work_precision.csv
           OUT.md
"""
import sys

import numpy as np
import pandas as pd

from tether.analysis.markdown import finite, markdown_table
from tether.atomic import atomic_output

COLS = ("velocity", "tether_radius", "tether_length", "daughter_radius", "junction_tension",
        "daughter_tension")
#: the benchmark's targets: U, r, L, R2 and gamma_j to ``error`` (relative to the finest run)
#: at every mesh_tol in the tethered ``states``, and every state in ``seconds`` from its
#: neighbour on one core
TARGETS = {"states": ("tether (0.93, 304)", "thin tether (0.93, 500)"), "error": 1e-5,
           "quantities": COLS[:5], "seconds": 5.0}
HEADER = ["state", "mesh_tol", "panels", "nodes", "time from neighbour [s]", "outer its",
          "err U", "err r", "err L", "err R2", "err gamma_j", "err gamma2", "residual"]


def summary(csv):
    """The lines of the summary of the CSV at ``csv``."""
    df = pd.read_csv(csv, comment="#")
    with open(csv) as f:
        header = f.readline().lstrip("# ").strip()
    rows = [(r.state, r.mesh_tol, int(r.panels), int(r.nodes), r.seconds,
             int(r.outer_iterations), *(r.get(f"err_{c}", np.nan) for c in COLS), r.residual)
            for _, r in df[df.mesh_tol > 1e-12].iterrows()]
    lines = [f"Source: `{csv}` ({header}).", ""]
    lines += markdown_table(HEADER, rows, formats=[None, ".0e", None, None, ".2f", None,
                                                   *[finite(".1e")] * len(COLS), ".1e"])
    ref = df[df.mesh_tol <= 1e-12]
    lines += ["", "Reference values (mesh_tol 1e-12, tol 1e-10):", ""]
    for _, r in ref.iterrows():
        vals = ", ".join(f"{c} = {r[f'ref_{c}']:.10g}" for c in COLS
                         if np.isfinite(r.get(f"ref_{c}", np.nan)))
        lines.append(f"- {r.state}: {int(r.panels)} panels; {vals}")
    lines += ["", "The targets:", ""]
    lines += markdown_table(["state", "target", "measured", "met"], target_rows(df))
    return lines


def target_rows(df):
    """(state, target, measured, met) of TARGETS, from the work-precision rows ``df``."""
    runs = df[df.mesh_tol > 1e-12]
    cols = [f"err_{c}" for c in TARGETS["quantities"]]
    rows = []
    for name in TARGETS["states"]:
        g = runs[runs.state == name].sort_values("mesh_tol", ascending=False)
        worst = g[cols].max(axis=1)
        rows.append((name, f"U, r, L, R2, gamma_j to <= {TARGETS['error']:.0e}",
                     f"at most {worst.iloc[0]:.1e} at mesh_tol {g.mesh_tol.iloc[0]:.0e}, "
                     f"{worst.iloc[-1]:.1e} at {g.mesh_tol.iloc[-1]:.0e}",
                     "yes" if worst.max() <= TARGETS["error"] else "no"))
    for name in dict.fromkeys(runs.state):
        t = runs[runs.state == name].seconds
        rows.append((name, f"<= {TARGETS['seconds']:g} s from a neighbour, one core",
                     f"{t.min():.2f}-{t.max():.2f} s",
                     "yes" if t.max() <= TARGETS["seconds"] else "no"))
    return rows


def main(csv, out):
    lines = summary(csv)
    with atomic_output(out) as tmp:
        tmp.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
