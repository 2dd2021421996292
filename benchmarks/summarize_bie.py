"""Markdown summary of the boundary-integral work-precision CSV (for BENCHMARKS.md).

For each aspect ratio and variant: the cheapest run that meets the drag target
(drag error <= 1e-10 for AR <= 10, <= 1e-8 beyond), and the most accurate run; the
benchmark's targets (TARGETS, ASSEMBLY_TARGET) against the cheapest run that meets them;
and the assembly of the single-layer matrix near 2,000 unknowns.
Usage: python benchmarks/summarize_bie.py data/full/benchmarks/bie_work_precision.csv OUT.md
"""
import sys

import pandas as pd

from tether.analysis.markdown import markdown_table
from tether.atomic import atomic_output

#: the benchmark's targets: drag error at most ``drag_error`` in at most ``seconds``
#: (assembly + solve, one core) at each of ``aspect_ratios``
TARGETS = ({"aspect_ratios": (1, 10), "drag_error": 1e-10, "seconds": 0.5},
           {"aspect_ratios": (200,), "drag_error": 1e-8, "seconds": 0.5})
#: assembly of the single-layer matrix of about ``unknowns`` (within 10 %) in ``seconds``
ASSEMBLY_TARGET = {"unknowns": 2000, "seconds": 0.5}


def drag_target(aspect_ratio):
    """The drag error the summary table asks of a spheroid of this aspect ratio."""
    return 1e-10 if aspect_ratio <= 10 else 1e-8


def cheapest_meeting(g, drag_error):
    """The fastest row of ``g`` whose drag error is at most ``drag_error``, or None."""
    ok = g[g.drag_rel_error <= drag_error].sort_values("seconds")
    return ok.iloc[0] if len(ok) else None


def target_rows(df):
    """(target, AR, cheapest run meeting its drag error, met) of every TARGETS entry."""
    rows = []
    for t in TARGETS:
        for ar in t["aspect_ratios"]:
            r = cheapest_meeting(df[df.aspect_ratio == ar], t["drag_error"])
            label = f"drag error <= {t['drag_error']:.0e} in <= {t['seconds']:g} s"
            if r is None:
                rows.append((label, ar, "none", "no"))
                continue
            rows.append((label, ar, f"{r.variant}: {int(r.unknowns)} unknowns, "
                         f"{r.drag_rel_error:.1e} in {r.seconds:.3f} s",
                         "yes" if r.seconds <= t["seconds"] else "no"))
    return rows


def summary(csv):
    """The lines of the summary of the CSV at ``csv``."""
    df = pd.read_csv(csv, comment="#")
    with open(csv) as f:
        header = f.readline().lstrip("# ").strip()
    rows = []
    for (ar, variant), g in df.groupby(["aspect_ratio", "variant"], sort=True):
        target = drag_target(ar)
        r = cheapest_meeting(g, target)
        meet = "not met" if r is None else (
            f"{int(r.unknowns)}, {r.drag_rel_error:.1e}, {r.traction_rel_error:.1e}, "
            f"{r.seconds:.3f}")
        b = g.sort_values(["drag_rel_error", "seconds"]).iloc[0]
        rows.append((ar, variant, target, meet,
                     f"{b.drag_rel_error:.1e} ({int(b.unknowns)}, {b.seconds:.3f})"))
    lines = [f"Source: `{csv}` ({header}).", ""]
    lines += markdown_table(
        ["AR", "variant", "target", "cheapest run meeting it: unknowns, drag error, traction "
         "error, time [s]", "best drag error (unknowns, time [s])"], rows,
        formats=["g", None, ".0e", None, None])
    lines += ["", "The targets, against the cheapest run of any variant:", ""]
    lines += markdown_table(["target", "AR", "cheapest run meeting the drag error", "met"],
                            target_rows(df), formats=[None, "g", None, None])
    n = ASSEMBLY_TARGET["unknowns"]
    big = df[(df.unknowns >= 0.9 * n) & (df.unknowns <= 1.1 * n)].sort_values(
        ["unknowns", "aspect_ratio"])
    worst = big.assembly_seconds.max()
    lines += ["", f"Assembly of the single-layer matrix near {n:,} unknowns (one core, median); "
              f"target <= {ASSEMBLY_TARGET['seconds']:g} s: "
              f"{'met' if worst <= ASSEMBLY_TARGET['seconds'] else 'not met'} "
              f"(at most {worst:.3f} s).", ""]
    lines += markdown_table(
        ["AR", "variant", "unknowns", "assembly [s]", "assembly + solve [s]", "drag error",
         "traction error"],
        [(r.aspect_ratio, r.variant, int(r.unknowns), r.assembly_seconds, r.seconds,
          r.drag_rel_error, r.traction_rel_error) for _, r in big.iterrows()],
        formats=["g", None, None, ".3f", ".3f", ".1e", ".1e"])
    return lines


def main(csv, out):
    lines = summary(csv)
    with atomic_output(out) as tmp:
        tmp.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
