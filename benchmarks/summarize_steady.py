"""Markdown table of the stationary work-precision CSV (for BENCHMARKS.md).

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
    return lines


def main(csv, out):
    lines = summary(csv)
    with atomic_output(out) as tmp:
        tmp.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
