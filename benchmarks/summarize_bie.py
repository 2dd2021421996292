"""Markdown summary of the boundary-integral work-precision CSV (for BENCHMARKS.md).

For each aspect ratio and variant: the cheapest run that meets the target
(drag error <= 1e-10 for AR <= 10, <= 1e-8 beyond), and the most accurate run.
Usage: python benchmarks/summarize_bie.py data/full/benchmarks/bie_work_precision.csv OUT.md
"""
import sys

import pandas as pd

from tether.analysis.markdown import markdown_table
from tether.atomic import atomic_output


def summary(csv):
    """The lines of the summary of the CSV at ``csv``."""
    df = pd.read_csv(csv, comment="#")
    with open(csv) as f:
        header = f.readline().lstrip("# ").strip()
    rows = []
    for (ar, variant), g in df.groupby(["aspect_ratio", "variant"], sort=True):
        target = 1e-10 if ar <= 10 else 1e-8
        ok = g[g.drag_rel_error <= target].sort_values("seconds")
        if len(ok):
            r = ok.iloc[0]
            meet = (f"{int(r.unknowns)}, {r.drag_rel_error:.1e}, {r.traction_rel_error:.1e}, "
                    f"{r.seconds:.3f}")
        else:
            meet = "not met"
        b = g.sort_values(["drag_rel_error", "seconds"]).iloc[0]
        rows.append((ar, variant, target, meet,
                     f"{b.drag_rel_error:.1e} ({int(b.unknowns)}, {b.seconds:.3f})"))
    lines = [f"Source: `{csv}` ({header}).", ""]
    lines += markdown_table(
        ["AR", "variant", "target", "cheapest run meeting it: unknowns, drag error, traction "
         "error, time [s]", "best drag error (unknowns, time [s])"], rows,
        formats=["g", None, ".0e", None, None])
    big = df[(df.unknowns >= 1800) & (df.unknowns <= 2200)]
    lines += ["", "Assembly of the single-layer matrix near 2,000 unknowns (one core, median):", ""]
    for _, r in big.sort_values("unknowns").iterrows():
        lines.append(f"- AR {r.aspect_ratio:g}, {r.variant}, {int(r.unknowns)} unknowns: "
                     f"assembly {r.assembly_seconds:.3f} s, assembly + solve {r.seconds:.3f} s")
    return lines


def main(csv, out):
    lines = summary(csv)
    with atomic_output(out) as tmp:
        tmp.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
