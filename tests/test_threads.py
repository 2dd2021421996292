"""tether.threads: the thread counts it sets are those the libraries then report.

Each check runs in a fresh interpreter with no thread variable in its environment, so that
the BLAS libraries start at their default (one thread per core) and the limit, not the
environment, is what is measured."""
import json
import os
import subprocess
import sys

import pytest

from tether import threads

CORES = os.cpu_count() or 1

REPORT = """
import json, numba
from tether.threads import blas_threads
print(json.dumps(dict(blas=blas_threads(), numba=numba.get_num_threads(),
                      numba_max=numba.config.NUMBA_NUM_THREADS)))
"""


def fresh(code, **env):
    """Run ``code`` + REPORT in a fresh interpreter; the report it prints."""
    base = {k: v for k, v in os.environ.items()
            if k not in (*threads.BLAS_VARIABLES, "NUMBA_NUM_THREADS")}
    proc = subprocess.run([sys.executable, "-c", code + REPORT], env={**base, **env},
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_default_is_one_thread_per_core():
    # the reference for the tests below: without a limit the libraries use every core
    rep = fresh("import numpy, scipy.linalg")
    assert rep["blas"] and set(rep["blas"].values()) == {CORES}
    assert rep["numba"] == CORES


@pytest.mark.skipif(CORES < 2, reason="one core: every library uses one thread anyway")
def test_limit_one_sets_every_blas_library_and_numba():
    rep = fresh("import numpy\nfrom tether import threads\nthreads.limit(1)")
    # numpy's and scipy's wheels each bring an OpenBLAS: both loaded, both limited
    assert len(rep["blas"]) >= 1 and set(rep["blas"].values()) == {1}, rep
    assert rep["numba"] == 1


@pytest.mark.skipif(CORES < 2, reason="needs two cores to tell 1 from 2")
def test_limit_two_and_more_than_the_cores():
    rep = fresh("from tether import threads\nthreads.limit(2)")
    assert set(rep["blas"].values()) == {2} and rep["numba"] == 2
    # numba's threads are bounded by the cores it sees; BLAS libraries bound their own
    rep = fresh("from tether import threads\nthreads.limit(1000)")
    assert rep["numba"] == rep["numba_max"] == CORES
    assert all(1 <= n <= 1000 for n in rep["blas"].values())


def test_limit_without_blas_leaves_blas_alone():
    rep = fresh("from tether import threads\nthreads.limit(1, blas=False)")
    assert set(rep["blas"].values()) == {CORES} and rep["numba"] == 1


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2", True, None])
def test_limit_refuses_what_is_not_a_positive_integer(bad):
    with pytest.raises(ValueError, match="threads must be a positive integer"):
        threads.limit(bad)


DRAG = ("from tether.cli.main import main\n"
        "assert main(['drag', '--axial', '2', '--equatorial', '1', '--panels', '4', "
        "'--threads', '1', '--json']) == 0\n")


@pytest.mark.skipif(CORES < 2, reason="needs two cores to tell 1 from 2")
def test_command_line_threads_option_sets_blas_and_numba():
    rep = fresh(DRAG)
    assert set(rep["blas"].values()) == {1} and rep["numba"] == 1


@pytest.mark.skipif(CORES < 2, reason="needs two cores to tell 1 from 2")
def test_command_line_leaves_blas_variables_of_the_environment_in_force():
    # documented in --threads' help: "BLAS variables already set in the environment win"
    rep = fresh(DRAG, OPENBLAS_NUM_THREADS="2")
    assert set(rep["blas"].values()) == {2} and rep["numba"] == 1


def test_environment_of_a_child_process():
    env = threads.environment(3, base={"PATH": "/bin", "OMP_NUM_THREADS": "8"})
    assert env["PATH"] == "/bin"
    for name in (*threads.BLAS_VARIABLES, "NUMBA_NUM_THREADS"):
        assert env[name] == "3"
    rep = fresh("import numpy, scipy.linalg", **{k: env[k] for k in threads.BLAS_VARIABLES})
    assert set(rep["blas"].values()) == {min(3, CORES)}
