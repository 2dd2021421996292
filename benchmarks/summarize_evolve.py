"""Markdown table of the time-stepper work-precision CSV (for BENCHMARKS.md).

Usage: python benchmarks/summarize_evolve.py data/benchmarks/evolve_work_precision.csv OUT.md
"""
import sys

import pandas as pd


def main(csv, out):
    df = pd.read_csv(csv, comment="#")
    header = open(csv).readline().lstrip("# ").strip()
    lines = [f"Source: `{csv}` ({header}).", "",
             "| sweep | scheme | tol | N (final) | steps | rejected | seconds | err U | err shape [R0] "
             "| err centroid [R0] | area drift | volume drift |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in df.iterrows():
        ref = " (reference)" if bool(r.reference) else ""
        errs = ("-", "-", "-") if bool(r.reference) else (
            f"{r.velocity_error:.1e}", f"{r.shape_error:.1e}", f"{r.centroid_error:.1e}")
        scheme = r.scheme if "scheme" in df else "ros2"
        lines.append(f"| {r.sweep}{ref} | {scheme} | {r.tol:.0e} | {int(r.N)} | {int(r.steps)} | "
                     f"{int(r.rejected)} | {r.seconds:.1f} | {' | '.join(errs)} | "
                     f"{r.area_drift:.1e} | {r.volume_drift:.1e} |")
    open(out, "w").write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
