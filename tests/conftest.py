"""Shared fixtures and the suite's scheduling.  Helper functions live in helpers.py.

The suite runs on every core (pytest-xdist, ``-n auto`` in pyproject.toml): each worker,
and every command it starts, uses one BLAS and one numba thread (two workers with two
threads each on two cores spin against each other).  Numba kernels are cached on disk
(cache=True): on a fresh checkout the controller compiles them once, before the workers
start, instead of every worker and every workflow job compiling them at the same time.
The longest tests are scheduled first, the reduced workflow run (tests/test_pipeline.py)
before all, so that the other worker fills the time it leaves free.
"""
import os
import subprocess
import sys
import tempfile
from pathlib import Path

if os.environ.get("PYTEST_XDIST_WORKER"):
    for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                  "NUMBA_NUM_THREADS"):
        os.environ.setdefault(_name, "1")

import numpy as np
import pytest

# files whose tests take the longest (measured with --durations: BENCHMARKS.md,
# "The test suite"), longest first; every other test keeps its place after them
LONGEST_FIRST = ("test_pipeline.py", "test_evolve_run.py", "test_cli_faults.py",
                 "test_steady_solve.py", "test_workflow.py")


def _numba_cache_is_cold():
    import tether.bie

    return not any((Path(tether.bie.__file__).parent / "__pycache__").glob("*.nbi"))


def _warm_numba_cache():
    """Compile the kernels once (a drag solve and a few time steps) into numba's cache."""
    exe = [sys.executable, "-m", "tether.cli"]
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    with tempfile.TemporaryDirectory() as tmp:
        for args in (["drag", "--axial", "2", "--equatorial", "1"],
                     ["evolve", "--delta", "0.93", "--bo", "20", "--grid", "48", "--t-end",
                      "0.002", "--quiet", "--out", str(Path(tmp) / "run.h5")]):
            subprocess.run(exe + args, env=env, capture_output=True, timeout=600)


def pytest_configure(config):
    workers = getattr(config.option, "numprocesses", None)
    if workers and not hasattr(config, "workerinput") and _numba_cache_is_cold():
        _warm_numba_cache()


def pytest_collection_modifyitems(config, items):
    def rank(item):
        name = Path(str(item.fspath)).name
        return LONGEST_FIRST.index(name) if name in LONGEST_FIRST else len(LONGEST_FIRST)

    items.sort(key=rank)        # stable: the order within a file is kept


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20131)
