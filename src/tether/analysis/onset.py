"""Where a tether appears: the smallest Bo at which the stationary shape of excess area Delta
has a tether of aspect ratio L / (2 r) >= ``min_aspect`` (the paper: a tether forms
"provided the excess area and the Bond number are large enough").

Usage: python -m tether.analysis.onset --delta D --out OUT.csv [--min-aspect 5]
           [--bo-max 1500] [--resolution 1] [--step 20]
       python -m tether.analysis.onset --table TABLE.csv ONSET.csv [ONSET.csv ...]

The family is continued from the Bo = 0 Helfrich shape in steps of ``step`` until the
aspect ratio first reaches ``min_aspect`` (or Bo = ``bo_max``); the bracket is then halved,
continuing from its lower end, until it is narrower than ``resolution``.  Every state
computed is a row of OUT.csv (Bo, has_tether, aspect ratio, r, L, R2, U, the shape's own
aspect ratio, and whether it lies on the bracketing path or the initial sweep); the first
line of the file states the result: ``# onset: <bo_lo> <bo_hi>`` (the aspect ratio is below
the threshold at bo_lo and at or above it at bo_hi) or ``# onset: none below <bo_max>``.
The aspect ratio is NaN where the shape has no tether (a prolate or pear shape: no neck,
or a neck too short or too wide, tether.analysis.measure); those count as below.

With ``--table`` the files of several Delta become one table (:func:`onset_table`): per
Delta the bracket, ``onset_bo`` (its upper end: the smallest Bo computed with
L/(2r) >= the threshold), the tether there, and ``last_without_tether`` (the largest Bo
computed whose shape has no tether at all).
"""
import argparse
import sys

import numpy as np
import pandas as pd

from .. import threads
from ..atomic import atomic_output
from ..steady.continuation import walk
from ..steady.solve import solve_state
from ..steady.state import SteadySettings
from .measure import measure, profile_from_state


def _row(state, stage):
    m = measure(profile_from_state(state))
    return dict(delta=state.delta, bo=state.bond, stage=stage, has_tether=m["has_tether"],
                aspect_ratio=m["aspect_ratio"], tether_radius=m["tether_radius"],
                tether_length=m["tether_length"], daughter_radius=m["daughter_radius"],
                velocity=state.velocity, shape_aspect_ratio=m["shape_aspect_ratio"])


def _above(row, min_aspect):
    return bool(np.isfinite(row["aspect_ratio"]) and row["aspect_ratio"] >= min_aspect)


def tether_onset(delta, min_aspect=5.0, bo_max=1500.0, resolution=1.0, step=20.0,
                 settings=None, progress=None):
    """(rows, (bo_lo, bo_hi) or None): the states computed and the onset's bracket."""
    settings = settings or SteadySettings()
    state = solve_state(delta, 0.0, settings=settings)
    rows = [_row(state, "sweep")]
    prev = None
    lo_state, hi = None, None
    while state.bond < bo_max - 1e-9:
        nxt = min(bo_max, state.bond + step)
        new, _, _ = walk(state, nxt, "bond", settings, step, 0.25, step, None, [], prev,
                         predictor="aligned")
        prev, state = state, new
        rows.append(_row(state, "sweep"))
        if progress:
            progress(f"Delta {delta:g} Bo {state.bond:g}: L/(2r) = "
                     f"{rows[-1]['aspect_ratio']:.3g}")
        if _above(rows[-1], min_aspect):
            lo_state, hi = prev, state.bond
            break
    if hi is None:
        return rows, None
    lo_prev = None
    while hi - lo_state.bond > resolution:
        mid = 0.5 * (lo_state.bond + hi)
        new, _, _ = walk(lo_state, mid, "bond", settings, mid - lo_state.bond, 0.05,
                         mid - lo_state.bond, None, [], lo_prev, predictor="aligned")
        rows.append(_row(new, "bracket"))
        if _above(rows[-1], min_aspect):
            hi = mid
        else:
            lo_prev, lo_state = lo_state, new
    return rows, (float(lo_state.bond), float(hi))


def onset_table(paths):
    """One row per onset file (module docstring), sorted by Delta."""
    out = []
    for p in paths:
        rows, bracket = read_onset(p)
        delta = float(rows["delta"].iloc[0])
        rec = dict(delta=delta, bracket_lo=np.nan, bracket_hi=np.nan, onset_bo=np.nan)
        none = rows[~rows["has_tether"].astype(bool)]
        rec["last_without_tether"] = float(none["bo"].max()) if len(none) else np.nan
        if bracket:
            at = rows[np.isclose(rows["bo"], bracket[1])].iloc[0]
            rec.update(bracket_lo=bracket[0], bracket_hi=bracket[1], onset_bo=bracket[1],
                       tether_radius=at["tether_radius"], tether_length=at["tether_length"],
                       aspect_ratio=at["aspect_ratio"], velocity=at["velocity"])
        out.append(rec)
    return pd.DataFrame(out).sort_values("delta").reset_index(drop=True)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--table":
        if len(argv) < 3:
            print(__doc__, file=sys.stderr)
            return 2
        with atomic_output(argv[1]) as tmp:
            onset_table(argv[2:]).to_csv(tmp, index=False)
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--delta", type=float, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--min-aspect", type=float, default=5.0)
    ap.add_argument("--bo-max", type=float, default=1500.0)
    ap.add_argument("--resolution", type=float, default=1.0)
    ap.add_argument("--step", type=float, default=20.0)
    args = ap.parse_args(argv)
    threads.limit(1)
    rows, bracket = tether_onset(args.delta, args.min_aspect, args.bo_max, args.resolution,
                                 args.step, progress=lambda m: print(m, file=sys.stderr))
    head = (f"# onset: {bracket[0]:.10g} {bracket[1]:.10g}\n" if bracket
            else f"# onset: none below {args.bo_max:g}\n")
    with atomic_output(args.out) as tmp, open(tmp, "w") as fh:
        fh.write(head)
        pd.DataFrame(rows).sort_values("bo").to_csv(fh, index=False)
    return 0


def read_onset(path):
    """(rows, bracket or None) of a file written by :func:`main`."""
    head = open(path).readline().split()
    bracket = None if head[2] == "none" else (float(head[2]), float(head[3]))
    return pd.read_csv(path, comment="#"), bracket


if __name__ == "__main__":
    sys.exit(main())
