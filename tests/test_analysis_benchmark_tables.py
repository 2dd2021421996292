"""tether.analysis.benchmark_tables and the benchmarks' summarize scripts: the Markdown
pages of the benchmark results, and that the committed pages are those of the committed
result files."""
import importlib.util
import json
import subprocess
import sys

import pandas as pd
import pytest

from tether.analysis import benchmark_tables as bt
from workflow_helpers import ROOT

FULL = ROOT / "data" / "full"
BENCH = FULL / "benchmarks"
RENDERED = {  # page: (renderer, its inputs), as the rules benchmark_table and reach_table
    BENCH / f"{name}.md": (name, [BENCH / f"{name}.{ext}"])
    for name, ext in (("blas_threads", "csv"), ("step_profile", "json"),
                      ("stepper_variants", "json"), ("fig1_diagnosis", "json"),
                      ("slow_manifold_step", "json"), ("exact_jacobian_probe", "json"))}
RENDERED[BENCH / "fig1_targets.md"] = ("fig1_targets", [BENCH / "fig1_schemes.json"])
RENDERED[FULL / "reach" / "reach.md"] = ("reach", [FULL / "reach" / f"d{d}.csv"
                                                   for d in ("0.2", "0.93", "1.5")])


def script(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("page", sorted(RENDERED), ids=lambda p: p.name)
def test_committed_page_is_the_rendering_of_the_committed_file(page, monkeypatch):
    name, inputs = RENDERED[page]
    rel = [str(p.relative_to(ROOT)) for p in inputs]
    monkeypatch.chdir(ROOT)
    text = bt.render(name, rel)
    assert page.read_text() == text, (f"python -m tether.analysis.benchmark_tables {name} "
                                      f"{page.relative_to(ROOT)} {' '.join(rel)}")


@pytest.mark.parametrize("name, csv", [("summarize_bie", "bie_work_precision"),
                                       ("summarize_steady", "steady_work_precision"),
                                       ("summarize_evolve", "evolve_work_precision")])
def test_committed_summary_is_that_of_the_committed_csv(name, csv, monkeypatch):
    monkeypatch.chdir(ROOT)
    lines = script(name).summary(f"data/full/benchmarks/{csv}.csv")
    summary = {"summarize_bie": "bie_summary", "summarize_steady": "steady_summary",
               "summarize_evolve": "evolve_summary"}[name]
    assert (BENCH / f"{summary}.md").read_text() == "\n".join(lines) + "\n"


def test_blas_threads_cells_are_milliseconds_by_competitor_and_threads():
    df = pd.DataFrame({"n": [10, 10, 10, 10], "blas_threads": [1, 2, 1, 2],
                       "competitor_threads": [0, 0, 2, 2],
                       "median_seconds": [0.001, 0.0005, 0.002, 0.04]})
    lines = bt.blas_threads(df)
    assert lines[2] == ("| n | alone, 1 thread | alone, 2 threads | beside 2, 1 thread | "
                        "beside 2, 2 threads |")
    assert lines[4] == "| 10 | 1 | 0.5 | 2 | 40 |"


def reach_csv(delta, rows):
    cols = ["delta", "bo", "converged", "seconds", "velocity", "has_tether", "tether_radius",
            "aspect_ratio"]
    return pd.DataFrame([dict(zip(cols, (delta, *r))) for r in rows])


def test_reach_row_counts_failed_steps_and_reads_the_last_converged_state():
    nan = float("nan")
    df = reach_csv(0.9, [(10, True, 1.0, -2.0, False, nan, nan),
                         (30, False, 5.0, nan, nan, nan, nan),
                         (20, True, 2.0, -3.0, True, 0.05, 20.0),
                         (25, True, 2.0, -5.0, True, 0.02, 60.0)])
    lines = bt.reach([("stalled after Bo=25", df)])
    assert lines[2] == ("| 0.9 | 20 | 25 | 0.02 | 60 | -0.2000 | 1 | 10 | "
                        "stalled after Bo=25 |")


def test_reach_without_a_tether_says_none():
    df = reach_csv(0.2, [(10, True, 1.0, -2.0, False, float("nan"), float("nan"))])
    assert bt.reach([("reached", df)])[2] == \
        "| 0.2 | none | 10 | - | - | -0.2000 | 0 | 1 | reached |"


def test_bie_targets_say_whether_the_cheapest_run_meets_them():
    bie = script("summarize_bie")
    df = pd.DataFrame({"aspect_ratio": [1, 1, 10, 200], "variant": ["a", "b", "a", "a"],
                       "unknowns": [10, 20, 30, 40], "drag_rel_error": [1e-12, 1e-11, 1e-9, 1e-9],
                       "seconds": [0.2, 0.1, 0.1, 0.7]})
    rows = bie.target_rows(df)
    assert rows[0] == ("drag error <= 1e-10 in <= 0.5 s", 1, "b: 20 unknowns, 1.0e-11 in 0.100 s",
                       "yes")
    assert rows[1][2:] == ("none", "no")  # AR 10: no run meets 1e-10
    assert rows[2][3] == "no"  # AR 200: meets the drag error, but in 0.7 s


def test_steady_targets_fail_on_a_large_error_or_a_slow_state():
    steady = script("summarize_steady")
    errs = {f"err_{c}": 1e-8 for c in steady.TARGETS["quantities"]}
    df = pd.DataFrame([dict(state=s, mesh_tol=t, seconds=1.0, **errs)
                       for s in steady.TARGETS["states"] for t in (1e-5, 1e-10)])
    assert all(r[3] == "yes" for r in steady.target_rows(df))
    df.loc[0, "err_tether_length"] = 2e-5
    df.loc[3, "seconds"] = 6.0
    rows = steady.target_rows(df)
    assert [r[3] for r in rows] == ["no", "yes", "yes", "no"]


def test_cli_writes_the_page_atomically_and_refuses_bad_input(tmp_path):
    csv = tmp_path / "b.csv"
    pd.DataFrame({"n": [4], "blas_threads": [1], "competitor_threads": [0],
                  "median_seconds": [0.001]}).to_csv(csv, index=False)
    out = tmp_path / "b.md"

    def run(*args):
        return subprocess.run([sys.executable, "-m", "tether.analysis.benchmark_tables",
                               *map(str, args)], capture_output=True, text=True)
    assert run("blas_threads", out, csv).returncode == 0
    assert out.read_text() == bt.render("blas_threads", [str(csv)])
    for args, word in ((("nonsense", tmp_path / "x.md", csv), "name"),
                       (("blas_threads", tmp_path / "x.md", csv, csv), "inputs"),
                       (("blas_threads", tmp_path / "x.md", tmp_path / "none.csv"), "inputs")):
        p = run(*args)
        assert p.returncode == 2 and word in p.stderr, p.stderr
        assert not (tmp_path / "x.md").exists()
    assert sorted(f.name for f in tmp_path.iterdir()) == ["b.csv", "b.md"]


def test_every_json_renderer_reads_its_committed_file():
    # the renderers name what the JSON holds; a renamed key would raise here
    for name in ("step_profile", "stepper_variants", "fig1_diagnosis", "slow_manifold_step",
                 "exact_jacobian_probe"):
        d = json.loads((BENCH / f"{name}.json").read_text())
        lines = bt.RENDERERS[name][0](d)
        assert any(line.startswith("|---") for line in lines), name


def test_fig1_targets_mark_a_missed_target():
    run = {"area_drift": 5e-7, "volume_drift": 2e-6, "max_divergence": 1e-10,
           "wall_seconds": 100.0}
    d = {"runs": [dict(run, scheme="ros2", wall_seconds=400.0), dict(run, scheme="ros34pw2")],
         "summary": {"velocity_relative_difference": 2e-5}}
    rows = {line.split(" | ")[0].lstrip("| "): line for line in bt.fig1_targets(d)[2:]}
    assert rows["area drift"].endswith("| 5.0e-07: yes | 5.0e-07: yes |")
    assert rows["volume drift"].endswith("| 2.0e-06: **no** | 2.0e-06: **no** |")
    assert rows["U(1) against ROS2's"].endswith("| - | 2.0e-05: **no** |")
    assert rows["wall time to t = 1, one core, the other busy"].endswith(
        "| 400 s | 100 s: yes |")
