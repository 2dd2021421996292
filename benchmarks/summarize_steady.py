"""Markdown table of the stationary work-precision CSV (for BENCHMARKS.md).

Usage: python benchmarks/summarize_steady.py data/benchmarks/steady_work_precision.csv OUT.md
"""
import sys

import numpy as np
import pandas as pd

COLS = ("velocity", "tether_radius", "tether_length", "daughter_radius", "junction_tension",
        "daughter_tension")


def main(csv, out):
    df = pd.read_csv(csv, comment="#")
    header = open(csv).readline().lstrip("# ").strip()
    lines = [f"Source: `{csv}` ({header}).", "",
             "| state | mesh_tol | panels | nodes | time from neighbour [s] | outer its | "
             "err U | err r | err L | err R2 | err gamma_j | err gamma2 | residual |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in df[df.mesh_tol > 1e-12].iterrows():
        errs = " | ".join("-" if not np.isfinite(r.get(f"err_{c}", np.nan)) else
                          f"{r[f'err_{c}']:.1e}" for c in COLS)
        lines.append(f"| {r.state} | {r.mesh_tol:.0e} | {int(r.panels)} | {int(r.nodes)} | "
                     f"{r.seconds:.2f} | {int(r.outer_iterations)} | {errs} | "
                     f"{r.residual:.1e} |")
    ref = df[df.mesh_tol <= 1e-12]
    lines += ["", "Reference values (mesh_tol 1e-12, tol 1e-10):", ""]
    for _, r in ref.iterrows():
        vals = ", ".join(f"{c} = {r[f'ref_{c}']:.10g}" for c in COLS
                         if np.isfinite(r.get(f"ref_{c}", np.nan)))
        lines.append(f"- {r.state}: {int(r.panels)} panels; {vals}")
    open(out, "w").write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
