"""Work-precision of the stationary solver: error in U, r, L, R2 and the tensions against time.

For each test state (a pear shape, the reference tethered state (0.93, 304), a thin
tether), a neighbouring state (Bo - dBo) is computed once at the finest resolution; then
the target state is solved FROM THAT NEIGHBOUR (the pipeline's situation) at a series of
mesh tolerances, on one core.  The reference values are the finest run (mesh_tol 1e-12,
tol 1e-10); errors are relative to them (absolute for tensions whose scale is O(1)).
Columns: state, mesh_tol, panels, nodes, seconds, outer_iterations, residual, and the
relative error of every quantity.  Usage:

    python benchmarks/steady_work_precision.py --out data/full/benchmarks/steady_work_precision.csv
"""
import argparse
import platform
import sys
import time
from dataclasses import replace

import numpy as np
import pandas as pd

from tether import code_version, threads
from tether.analysis.measure import measure, profile_from_state
from tether.atomic import atomic_output
from tether.steady.continuation import continuation
from tether.steady.solve import solve_state
from tether.steady.state import SteadySettings

CASES = {"pear (0.93, 59)": (0.93, 59.0, 10.0),
         "tether (0.93, 304)": (0.93, 304.0, 10.0),
         "thin tether (0.93, 500)": (0.93, 500.0, 10.0)}
QUANTITIES = ("velocity", "tether_radius", "tether_length", "daughter_radius",
              "junction_tension", "daughter_tension", "mother_radius")
MESH_TOLS = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)


def quantities(state):
    m = measure(profile_from_state(state))
    return dict(velocity=state.velocity, **{k: m[k] for k in QUANTITIES[1:]})


def run(cases, repeats):
    rows = []
    fine = SteadySettings(mesh_tol=1e-12, tol=1e-10)
    for name, (delta, bo, dbo) in cases.items():
        print(f"{name}: neighbour by continuation", file=sys.stderr, flush=True)
        neighbour, _ = continuation(delta, bo - dbo, settings=SteadySettings(mesh_tol=1e-12))
        ref = solve_state(delta, bo, seed=neighbour, settings=fine)
        qref = quantities(ref)
        for mt in MESH_TOLS:
            st = replace(SteadySettings(), mesh_tol=mt, tol=min(1e-9, max(1e-11, mt)))
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                s = solve_state(delta, bo, seed=neighbour, settings=st)
                times.append(time.perf_counter() - t0)
            q = quantities(s)
            row = dict(state=name, delta=delta, bo=bo, mesh_tol=mt, panels=s.mesh.n_panels,
                       nodes=s.info["n_nodes"], seconds=float(np.median(times)),
                       outer_iterations=s.info["outer_iterations"],
                       residual=s.info["residual"], reference_panels=ref.mesh.n_panels)
            for k in QUANTITIES:
                if np.isfinite(qref[k]):
                    row[f"err_{k}"] = abs(q[k] - qref[k]) / max(abs(qref[k]), 1.0)
                else:
                    row[f"err_{k}"] = np.nan
            row["max_err"] = np.nanmax([row[f"err_{k}"] for k in QUANTITIES])
            rows.append(row)
            print(f"  mesh_tol {mt:.0e}: {row['panels']} panels, {row['seconds']:.2f} s, "
                  f"max error {row['max_err']:.1e}", file=sys.stderr, flush=True)
        ref_row = dict(state=name, delta=delta, bo=bo, mesh_tol=1e-12, panels=ref.mesh.n_panels,
                       nodes=ref.info["n_nodes"], seconds=ref.info["wall_seconds"],
                       outer_iterations=ref.info["outer_iterations"],
                       residual=ref.info["residual"], reference_panels=ref.mesh.n_panels,
                       max_err=0.0, **{f"ref_{k}": v for k, v in qref.items()})
        rows.append(ref_row)
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="only the (0.93, 304) case")
    args = ap.parse_args(argv)
    threads.limit(1)
    cases = {k: v for k, v in CASES.items() if not args.quick or "304" in k}
    df = run(cases, args.repeats)
    with atomic_output(args.out) as tmp, open(tmp, "w") as fh:
        fh.write(f"# tether {code_version()} on {platform.machine()}, one thread, median of "
                 f"{args.repeats}; reference: mesh_tol 1e-12, tol 1e-10 from the same seed\n")
        df.to_csv(fh, index=False)


if __name__ == "__main__":
    main()
