"""End to end: the reduced Snakemake DAG (config/ci.yaml) from an empty data folder.

Runs the same rules as the full workflow on 12 stationary states, builds the table, the
lambda fit and Figs. 2-4, and checks lambda against the paper's 0.684 within the
tolerance written in config/ci.yaml (justified in the README).  Slow: a few minutes.
"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_reduced_workflow_end_to_end(tmp_path):
    for item in ("Snakefile", "config", "figures", "benchmarks", "envs"):
        src = ROOT / item
        if src.is_dir():
            shutil.copytree(src, tmp_path / item, ignore=shutil.ignore_patterns(
                "*.pdf", "*.png", "__pycache__"))
        else:
            shutil.copy(src, tmp_path / item)
    snakemake = [sys.executable, "-m", "snakemake"]
    # the rules call the `tether` console script installed next to this interpreter
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    proc = subprocess.run(snakemake + ["--cores", "2", "--configfile", "config/ci.yaml"],
                          cwd=tmp_path, capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr[-4000:]
    ci = yaml.safe_load(open(ROOT / "config" / "ci.yaml"))
    fit = json.load(open(tmp_path / "data" / "fit" / "lambda.json"))
    table = pd.read_csv(tmp_path / "data" / "tables" / "stationary.csv")
    n_states = sum(len(c["bo"]) for c in ci["chains"])
    assert len(table) == n_states
    assert fit["n_states"] >= 6
    assert abs(fit["lambda"] - fit["paper_lambda"]) <= ci["fit"]["lambda_tolerance"], fit
    # and against the committed fit of the full sweep (regression of the numerics)
    full = json.load(open(ROOT / "data" / "fit" / "lambda.json"))
    assert abs(fit["lambda"] - full["lambda"]) <= ci["fit"]["full_run_tolerance"], (fit, full)
    assert fit["ci_low"] <= fit["lambda"] <= fit["ci_high"]
    # every state converged and conserves A and V
    assert (table.area_rel_error < 1e-10).all() and (table.volume_rel_error < 1e-10).all()
    assert (table.force_balance_error < 1e-8).all()
    for name in ("fig2_shapes", "fig3_profiles", "fig4_tension"):
        assert (tmp_path / "figures" / f"{name}.pdf").stat().st_size > 1000
    # a figure alone is rebuilt from the cache without re-running any simulation
    (tmp_path / "figures" / "fig4_tension.pdf").unlink()
    # (the target first: --configfile takes several values)
    proc = subprocess.run(snakemake + ["figures/fig4_tension.pdf", "--cores", "1",
                                       "--configfile", "config/ci.yaml"], cwd=tmp_path,
                          capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "steady_state" not in proc.stdout + proc.stderr
