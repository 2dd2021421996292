"""Hard cases of both solvers as one table (CSV and Markdown), from generated files only.

Usage: python benchmarks/hard_cases.py OUT.csv OUT.md STATIONARY.csv RUNTIME.csv EVOLVE.h5
           [REACH.csv ...] [HARD.json ...]

Rows: the thinnest tether and the largest aspect ratio of the sweep, the highest Bo reached
by each reach continuation (and how it ended), the smallest and largest Delta, and the
time-dependent run of Fig. 1 (stationary or not, conservation, divergence), and the
time-dependent hard cases (status files of benchmarks/evolve_hard.py: complete, capped by
the wall-time limit, or failed with the solver's diagnosis).  For each: converged or not,
residual, conservation errors, time (of a stationary state: its job's solver seconds,
runtime/runtime.csv); failures are listed as failures.  Pearls: the largest
number of necks (prominent interior minima of r(s)) in any snapshot of a time-dependent run.
"""
import json
import sys
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
from scipy.signal import find_peaks

from tether.analysis.markdown import finite, markdown_table
from tether.analysis.tables import write_csv
from tether.atomic import atomic_output


def max_necks(f, relative_prominence=0.25):
    """Largest number of necks over the snapshots of a run: interior local minima of r(s)
    whose prominence exceeds ``relative_prominence`` times their radius (so that the
    sampling ripples of a nearly cylindrical tether are not counted)."""
    best = 0
    for name in f["snapshots"]:
        r = f["snapshots"][name]["r"][()]
        idx, props = find_peaks(-r, prominence=0.0)
        necks = props["prominences"] > relative_prominence * r[idx]
        best = max(best, int(np.sum(necks)))
    return best


def evolve_row(label, path, extra_note=""):
    with h5py.File(path, "r") as f:
        a = f.attrs
        necks = max_necks(f)
        done = "stationary" if a["stationary"] else "NOT stationary"
        return dict(case=label, solver="evolve", delta=float(a["delta"]), bo=float(a["bo"]),
                    converged=bool(a["stationary"]),
                    tether_radius=float(a.get("tether_radius", np.nan)),
                    aspect_ratio=float(a.get("aspect_ratio", np.nan)),
                    residual=float(a.get("residual", np.nan)), force_balance_error=np.nan,
                    area_rel_error=float(a["area_drift"]),
                    volume_rel_error=float(a["volume_drift"]),
                    seconds=float(a["wall_seconds"]),
                    note=f"{extra_note}t = {float(a['final_time']):.3g}; max div_s u "
                         f"{float(a['max_surface_divergence']):.1e}; {done}; "
                         f"max necks in snapshots {necks}" + (" (pearls)" if necks >= 2 else ""))


def main(out_csv, out_md, table, runtime, evolve, *more):
    reach = [p for p in more if p.endswith(".csv")]
    hard = [p for p in more if p.endswith(".json")]
    st = pd.read_csv(table)
    solver_seconds = pd.read_csv(runtime).set_index(["delta", "bo"]).solver_seconds
    rows = []

    def from_state(label, r):
        rows.append(dict(case=label, solver="steady", delta=r.delta, bo=r.bo, converged=True,
                         tether_radius=r.tether_radius, aspect_ratio=r.aspect_ratio,
                         residual=r.residual, force_balance_error=r.force_balance_error,
                         area_rel_error=r.area_rel_error, volume_rel_error=r.volume_rel_error,
                         seconds=solver_seconds[(r.delta, r.bo)], note=""))

    tet = st[st.has_tether.astype(bool)]
    from_state("thinnest tether of the sweep", tet.loc[tet.tether_radius.idxmin()])
    from_state("largest aspect ratio of the sweep", tet.loc[tet.aspect_ratio.idxmax()])
    from_state("smallest Delta of the sweep, highest Bo", st[st.delta == st.delta.min()]
               .sort_values("bo").iloc[-1])
    from_state("largest Delta of the sweep, highest Bo", st[st.delta == st.delta.max()]
               .sort_values("bo").iloc[-1])
    for path in reach:
        status = open(path).readline().lstrip("# ").strip().replace("status: ", "")
        df = pd.read_csv(path, comment="#")
        ok = df[df.converged.astype(bool)]
        last = ok.iloc[-1]
        rows.append(dict(case=f"reach: Delta {last.delta:g} from Bo 0", solver="steady",
                         delta=last.delta, bo=last.bo, converged=status == "reached",
                         tether_radius=last.tether_radius, aspect_ratio=last.aspect_ratio,
                         residual=last.residual, force_balance_error=last.force_balance_error,
                         area_rel_error=np.nan, volume_rel_error=np.nan,
                         seconds=float(df.seconds.sum()),
                         note=f"{status}; {int((~df.converged.astype(bool)).sum())} rejected "
                              f"steps; min r {ok.tether_radius.min():.4g}"))
    rows.append(evolve_row("time-dependent run (Fig. 1)", evolve))
    for path in hard:
        status = json.load(open(path))
        label = "time-dependent hard case from prolate"
        if status["file"]:
            rows.append(evolve_row(label, status["file"], f"{status['outcome']}: "))
            if status["outcome"] != "complete":
                rows[-1]["note"] += f"; {status['reason']}"
        else:
            # no result file: the last checkpoint (if any) says how far the run got
            partial = Path(path).with_suffix(".h5.partial")
            row = dict(case=label, solver="evolve", delta=status["delta"], bo=status["bo"],
                       converged=False, tether_radius=np.nan, aspect_ratio=np.nan,
                       residual=np.nan, force_balance_error=np.nan, area_rel_error=np.nan,
                       volume_rel_error=np.nan, seconds=status["seconds"],
                       note=f"FAILED: {status['reason']}")
            if partial.exists():
                with h5py.File(partial, "r") as f:
                    a = f.attrs
                    row.update(area_rel_error=float(a["area_drift"]),
                               volume_rel_error=float(a["volume_drift"]))
                    necks = max_necks(f)
                    row["note"] += (f" Last checkpoint: t = {float(a['final_time']):.3g}, "
                                    f"N = {int(a['n_grid'])}, max div_s u "
                                    f"{float(a['max_surface_divergence']):.1e}, max necks "
                                    f"in snapshots {necks}"
                                    + (" (pearls)." if necks >= 2 else "."))
            rows.append(row)
    df = pd.DataFrame(rows)
    write_csv(df, out_csv)
    with atomic_output(out_md) as tmp:
        tmp.write_text("\n".join(markdown(df)) + "\n")


#: (title, column of the table, cell format) of the Markdown table
COLUMNS = (("case", "case", None), ("solver", "solver", None), ("Delta", "delta", "g"),
           ("Bo", "bo", "g"), ("converged", "converged", lambda ok: "yes" if ok else "NO"),
           ("r", "tether_radius", finite(".4f")), ("L/2r", "aspect_ratio", finite(".0f")),
           ("residual", "residual", finite(".1e")),
           ("force balance", "force_balance_error", finite(".1e")),
           ("area err", "area_rel_error", finite(".1e")),
           ("volume err", "volume_rel_error", finite(".1e")),
           ("time [s]", "seconds", finite(".0f")), ("note", "note", None))


def markdown(df):
    """The lines of the Markdown table of the hard cases ``df`` (one row each)."""
    return markdown_table([c[0] for c in COLUMNS],
                          df[[c[1] for c in COLUMNS]].itertuples(index=False),
                          formats=[c[2] for c in COLUMNS])


if __name__ == "__main__":
    main(*sys.argv[1:])
