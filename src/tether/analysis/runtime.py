"""Cost table of the stationary jobs from Snakemake's ``benchmark:`` records.

Usage: python -m tether.analysis.runtime OUT.csv BENCHMARK_DIR STATE.h5 [STATE.h5 ...]
For each state file data/<run>/states/d<delta>/bo<bo>.h5 the record
BENCHMARK_DIR/d<delta>_bo<bo>.tsv (wall seconds, max RSS, CPU time; they include Python
start-up and the numba cache load) is joined with the solver's own timings stored in the
HDF5 file (continuation_seconds, continuation_steps, n_nodes, outer_iterations, the
boundary-integral and Newton seconds of the last step) and the code version that computed
the state.
"""
import sys
from pathlib import Path

import pandas as pd

from ..steady.files import StateFileError, read_state_attrs
from .tables import damaged_state_message, write_csv


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    out, bench_dir, states = argv[0], Path(argv[1]), argv[2:]
    rows = []
    for p in states:
        p = Path(p)
        try:
            a = read_state_attrs(p)
        except StateFileError as exc:
            print(damaged_state_message(exc), file=sys.stderr)
            return 2
        rec = dict(delta=a["delta"], bo=a["bo"], n_nodes=a["n_nodes"],
                   continuation_steps=a.get("continuation_steps"),
                   solver_seconds=a.get("continuation_seconds"),
                   last_step_seconds=a["wall_seconds"], bie_seconds=a.get("bie_seconds"),
                   newton_seconds=a.get("newton_seconds"),
                   outer_iterations=a["outer_iterations"], version=a.get("version"))
        tsv = bench_dir / f"{p.parent.name}_{p.stem}.tsv"
        if tsv.exists():
            b = pd.read_csv(tsv, sep="\t").iloc[-1]
            rec.update(job_seconds=float(b["s"]), max_rss_mb=float(b["max_rss"]),
                       cpu_seconds=float(b["cpu_time"]))
        rows.append(rec)
    write_csv(pd.DataFrame(rows).sort_values(["delta", "bo"]), out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
