"""End to end: the reduced Snakemake DAG (config/ci.yaml, run directory data/ci/).

One uninterrupted run (a fixture with scope="session") from an empty copy of the workflow;
the tests check its results (the lambda fit against the paper and against the committed full
run),
that a second run from scratch writes the same bytes, and that a run killed at a random
point recovers with the README's commands, keeps what was finished and ends with the same
bytes.  Slow: a few minutes each.
"""
import json
import os
import random
import signal
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from workflow_helpers import (ROOT, incomplete_outputs, science_hashes, snakemake,
                              stale_temporaries, workflow_copy)

CI = yaml.safe_load((ROOT / "config" / "ci.yaml").read_text())
RUN = Path("data") / CI["run"]


@pytest.fixture(scope="session")
def reduced_run(tmp_path_factory):
    """An uninterrupted run of the reduced configuration: (directory, seconds)."""
    where = workflow_copy(tmp_path_factory.mktemp("reduced"))
    t0 = time.perf_counter()
    proc = snakemake(where, "--cores", "2", "--configfile", "config/ci.yaml")
    seconds = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr[-4000:]
    return where, seconds


@pytest.mark.slow
def test_reduced_workflow_end_to_end(reduced_run):
    where, seconds = reduced_run
    print(f"reduced workflow: {seconds:.0f} s")
    out = where / RUN
    fit = json.loads((out / "fit" / "lambda.json").read_text())
    table = pd.read_csv(out / "tables" / "stationary.csv")
    assert len(table) == sum(len(c["bo"]) for c in CI["chains"])
    assert fit["n_states"] >= 12
    # the chosen definition reproduces the paper's value within the tolerance justified in
    # docs/lambda.md, and the committed full run's value within the measured CI offset
    full = json.loads((ROOT / "data" / "full" / "fit" / "lambda.json").read_text())
    assert fit["definitions"] == full["definitions"]
    assert abs(fit["lambda"] - fit["paper_lambda"]) <= CI["fit"]["lambda_tolerance"], fit
    assert abs(fit["lambda"] - full["lambda"]) <= CI["fit"]["full_run_tolerance"], (fit, full)
    assert fit["ci_low"] <= fit["lambda"] <= fit["ci_high"]
    assert set(fit["fits"]) == {"all", "paper_range"}
    # every state converged and conserves A and V
    assert (table.area_rel_error < 1e-10).all() and (table.volume_rel_error < 1e-10).all()
    assert (table.force_balance_error < 1e-8).all()
    assert table.tether_length_model_pole.notna().sum() >= fit["n_states"]
    for name in ("fig2_shapes", "fig3_profiles", "fig4_tension", "lambda_sensitivity"):
        assert (out / "figures" / f"{name}.pdf").stat().st_size > 1000
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000
    # the run wrote nothing outside its own run directory
    assert sorted(p.name for p in (where / "data").iterdir()) == [CI["run"]]
    # a figure alone is rebuilt from the cache without re-running any simulation, and it is
    # the same file
    fig4 = out / "figures" / "fig4_tension.pdf"
    before = fig4.read_bytes()
    fig4.unlink()
    proc = snakemake(where, str(RUN / "figures" / "fig4_tension.pdf"), "--cores", "1",
                     "--configfile", "config/ci.yaml")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "steady_state" not in proc.stdout + proc.stderr
    assert fig4.read_bytes() == before


@pytest.mark.slow
def test_two_runs_write_the_same_science_bytes(reduced_run, tmp_path):
    first, _ = reduced_run
    second = workflow_copy(tmp_path)
    proc = snakemake(second, "--cores", "2", "--configfile", "config/ci.yaml")
    assert proc.returncode == 0, proc.stderr[-4000:]
    a, b = science_hashes(first / RUN), science_hashes(second / RUN)
    # every state, the table, the fit JSON and its macros, the inference's leave-one-out
    # table and summary, five figures as PDF and PNG
    assert len(a) == sum(len(c["bo"]) for c in CI["chains"]) + 3 + 2 + 10, sorted(a)
    assert a == b, sorted(k for k in a if a[k] != b.get(k))


@pytest.mark.slow
def test_killed_workflow_recovers_with_the_documented_commands(reduced_run, tmp_path):
    reference, seconds = reduced_run
    seed = int(os.environ.get("TETHER_FAULT_SEED", time.time_ns() % 2 ** 31))
    delay = random.Random(seed).uniform(5.0, 0.8 * seconds)
    print(f"fault injection: seed {seed}, SIGKILL after {delay:.1f} s of {seconds:.0f} s")
    where = workflow_copy(tmp_path)
    proc = snakemake(where, "--cores", "2", "--configfile", "config/ci.yaml", wait=False)
    out = where / RUN
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < delay and proc.poll() is None:
        bad = incomplete_outputs(out)
        assert not bad, f"half-written outputs while running: {bad}"
        time.sleep(0.5)
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    time.sleep(0.5)        # the jobs of the killed group are gone with it
    assert not incomplete_outputs(out)
    finished = {p: p.stat().st_mtime_ns for p in sorted(out.glob("states/*/*.h5"))}
    # the recovery documented in the README
    unlock = snakemake(where, "--unlock", "--configfile", "config/ci.yaml")
    assert unlock.returncode == 0, unlock.stderr[-2000:]
    again = snakemake(where, "--cores", "2", "--configfile", "config/ci.yaml",
                      "--rerun-incomplete")
    assert again.returncode == 0, again.stderr[-4000:]
    for p, mtime in finished.items():
        assert p.stat().st_mtime_ns == mtime, f"{p} was recomputed"
    assert not stale_temporaries(where / "data")
    a, b = science_hashes(reference / RUN), science_hashes(out)
    assert a == b, sorted(k for k in a if a[k] != b.get(k))
    print(f"fault injection: {len(finished)} finished states kept")
