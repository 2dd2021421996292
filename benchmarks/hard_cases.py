"""Hard cases of both solvers as one table (CSV and Markdown), from generated files only.

Usage: python benchmarks/hard_cases.py OUT.csv OUT.md STATIONARY.csv EVOLVE.h5 REACH.csv ...

Rows: the thinnest tether and the largest aspect ratio of the sweep, the highest Bo reached
by each reach continuation (and how it ended), the smallest and largest Delta, and the
time-dependent run of Fig. 1 (stationary or not, conservation, divergence).  For each:
converged or not, residual, conservation errors, time; failures are listed as failures.
"""
import sys

import h5py
import numpy as np
import pandas as pd


def main(out_csv, out_md, table, evolve, *reach):
    st = pd.read_csv(table)
    rows = []

    def from_state(label, r):
        rows.append(dict(case=label, solver="steady", delta=r.delta, bo=r.bo, converged=True,
                         tether_radius=r.tether_radius, aspect_ratio=r.aspect_ratio,
                         residual=r.residual, force_balance_error=r.force_balance_error,
                         area_rel_error=r.area_rel_error, volume_rel_error=r.volume_rel_error,
                         seconds=r.continuation_seconds, note=""))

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
    with h5py.File(evolve, "r") as f:
        a = f.attrs
        rows.append(dict(case="time-dependent run (Fig. 1)", solver="evolve",
                         delta=float(a["delta"]), bo=float(a["bo"]),
                         converged=bool(a["stationary"]),
                         tether_radius=float(a.get("tether_radius", np.nan)),
                         aspect_ratio=float(a.get("aspect_ratio", np.nan)),
                         residual=float(a.get("residual", np.nan)), force_balance_error=np.nan,
                         area_rel_error=float(a["area_drift"]),
                         volume_rel_error=float(a["volume_drift"]),
                         seconds=float(a["wall_seconds"]),
                         note=f"t = {float(a['final_time']):.3g}; max div_s u "
                              f"{float(a['max_surface_divergence']):.1e}; "
                              + ("stationary" if a["stationary"] else "NOT stationary")))
    df = pd.DataFrame(rows)
    df.to_csv(out_csv, index=False)
    lines = ["| case | solver | Delta | Bo | converged | r | L/2r | residual | force balance | "
             "area err | volume err | time [s] | note |", "|" + "---|" * 13]
    for _, r in df.iterrows():
        def g(v, f=".1e"):
            return "-" if not np.isfinite(v) else format(v, f)
        lines.append(f"| {r.case} | {r.solver} | {r.delta:g} | {r.bo:g} | "
                     f"{'yes' if r.converged else 'NO'} | {g(r.tether_radius, '.4f')} | "
                     f"{g(r.aspect_ratio, '.0f')} | {g(r.residual)} | "
                     f"{g(r.force_balance_error)} | {g(r.area_rel_error)} | "
                     f"{g(r.volume_rel_error)} | {g(r.seconds, '.0f')} | {r.note} |")
    open(out_md, "w").write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:])
