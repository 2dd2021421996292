"""tether.analysis.tables and tether.analysis.runtime: one row per state file, provenance kept
apart."""
import h5py
import numpy as np
import pandas as pd

from tether.analysis import runtime, tables
from tether.steady.files import (ALWAYS_ATTRS, FORMAT, PROFILE_DATASETS, PROVENANCE_ATTRS,
                                 SOLVER_DATASETS)


def fake_state(path, delta, bo, **extra):
    """A file with everything tether steady always writes (the readers check it), made-up
    values."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, "w") as f:
        attrs = dict(dict.fromkeys(ALWAYS_ATTRS, 0.0), format=FORMAT, delta=delta, bo=bo,
                     velocity=-bo / 4.5, tether_radius=0.03, n_nodes=300,
                     outer_iterations=12, wall_seconds=1.5, bie_seconds=0.4,
                     newton_seconds=0.9, continuation_seconds=7.0, version="0.1.0+gabc",
                     has_tether=True, **extra)
        for k, v in attrs.items():
            f.attrs[k] = v
        for name in PROFILE_DATASETS + SOLVER_DATASETS:     # not scalars: not columns
            f.create_dataset(name, data=np.linspace(0, 1, 5))
        f["solver"].attrs["n"] = 16


def test_rows_sorted_and_provenance_left_out(tmp_path):
    paths = [tmp_path / "d1.1" / "bo300.h5", tmp_path / "d0.5" / "bo600.h5",
             tmp_path / "d0.5" / "bo450.h5"]
    for p, (d, b) in zip(paths, [(1.1, 300), (0.5, 600), (0.5, 450)]):
        fake_state(p, d, b)
    df = tables.build_table(paths)
    assert list(zip(df.delta, df.bo)) == [(0.5, 450), (0.5, 600), (1.1, 300)]
    assert not set(PROVENANCE_ATTRS) & set(df.columns)
    assert "r" not in df.columns and df.file.iloc[0].endswith("bo450.h5")
    out = tmp_path / "t.csv"
    assert tables.main([str(out), *map(str, paths)]) == 0
    first = out.read_bytes()
    # the same states give the same bytes, whatever their timings
    for p, (d, b) in zip(paths, [(1.1, 300), (0.5, 600), (0.5, 450)]):
        fake_state(p, d, b, **{})
        with h5py.File(p, "a") as f:
            f.attrs["wall_seconds"] = 99.0
            f.attrs["version"] = "0.2.0"
    tables.main([str(out), *map(str, paths)])
    assert out.read_bytes() == first


def test_runtime_table_joins_benchmark_records(tmp_path):
    p = tmp_path / "states" / "d0.93" / "bo304.h5"
    fake_state(p, 0.93, 304)
    bench = tmp_path / "runtime"
    bench.mkdir()
    (bench / "d0.93_bo304.tsv").write_text("s\th:m:s\tmax_rss\tcpu_time\n"
                                           "2.5\t0:00:02\t300.0\t2.1\n")
    out = tmp_path / "runtime.csv"
    assert runtime.main([str(out), str(bench), str(p)]) == 0
    row = pd.read_csv(out).iloc[0]
    assert row.job_seconds == 2.5 and row.cpu_seconds == 2.1 and row.max_rss_mb == 300.0
    assert row.solver_seconds == 7.0 and row.version == "0.1.0+gabc"


def test_usage_without_arguments(capsys):
    assert tables.main([]) == 2
    assert "Usage" in capsys.readouterr().err
