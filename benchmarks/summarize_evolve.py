"""Markdown table of the time-stepper work-precision CSV (for BENCHMARKS.md).

Usage: python benchmarks/summarize_evolve.py data/full/benchmarks/evolve_work_precision.csv
           OUT.md
"""
import sys

import pandas as pd

from tether.analysis.markdown import markdown_table
from tether.atomic import atomic_output

HEADER = ["sweep", "scheme", "tol", "N (final)", "steps", "rejected", "seconds", "err U",
          "err shape [R0]", "err centroid [R0]", "area drift", "volume drift"]


def summary(csv):
    """The lines of the summary of the CSV at ``csv``."""
    df = pd.read_csv(csv, comment="#")
    with open(csv) as f:
        header = f.readline().lstrip("# ").strip()
    rows = []
    for _, r in df.iterrows():
        ref = bool(r.reference)
        errs = ("-", "-", "-") if ref else (
            f"{r.velocity_error:.1e}", f"{r.shape_error:.1e}", f"{r.centroid_error:.1e}")
        rows.append((f"{r.sweep}{' (reference)' if ref else ''}",
                     r.scheme if "scheme" in df else "ros2", r.tol, int(r.N), int(r.steps),
                     int(r.rejected), r.seconds, *errs, r.area_drift, r.volume_drift))
    return [f"Source: `{csv}` ({header}).", ""] + markdown_table(
        HEADER, rows, formats=[None, None, ".0e", None, None, None, ".1f", None, None, None,
                               ".1e", ".1e"])


def main(csv, out):
    lines = summary(csv)
    with atomic_output(out) as tmp:
        tmp.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
