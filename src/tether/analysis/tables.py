"""Table of the stationary states: one row per HDF5 file of ``tether steady``.

Usage: python -m tether.analysis.tables OUT.csv STATE.h5 [STATE.h5 ...]
Columns: every scalar root attribute of the files (delta, bo, velocity, tether_radius, ...,
the alternative measurements, residuals) plus ``file``, except the timings and the code
version (``tether.steady.files.PROVENANCE_ATTRS``): those change from run to run and go to
the runtime table (tether.analysis.runtime), so that two runs of one configuration write the
same bytes here.  Rows are sorted by (delta, bo).  Written atomically.  A state file that is
damaged or of another format (tether.steady.files.state_problem) stops it with exit status 2
and one line naming the file, before anything is written.
"""
import sys

import numpy as np
import pandas as pd

from ..atomic import atomic_output
from ..steady.files import PROVENANCE_ATTRS, StateFileError, read_state_attrs


def build_table(paths):
    rows = []
    for p in paths:
        a = read_state_attrs(p)
        row = {k: v for k, v in a.items() if np.ndim(v) == 0 and k not in PROVENANCE_ATTRS}
        row["file"] = str(p)
        rows.append(row)
    df = pd.DataFrame(rows)
    if len(df):
        df = df.sort_values(["delta", "bo"]).reset_index(drop=True)
    return df


def damaged_state_message(exc):
    """The one line a table script prints for a state it cannot read."""
    if str(exc).endswith(": no such file"):
        return f"missing state file {exc}: compute it first (snakemake computes it)"
    return (f"cannot read the state file {exc}; remove it and run snakemake again to "
            "compute it again (the workflow sets damaged states aside itself when it starts)")


def write_csv(df, out):
    with atomic_output(out) as tmp:
        df.to_csv(tmp, index=False)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        table = build_table(argv[1:])
    except StateFileError as exc:
        print(damaged_state_message(exc), file=sys.stderr)
        return 2
    write_csv(table, argv[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
