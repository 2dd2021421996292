"""How many threads the numerical libraries use: BLAS/LAPACK and numba, set in one place.

Why it matters: OpenBLAS spins its threads; two jobs with two BLAS threads each on two cores
made the evolve stage solve (n = 1056) 10 times slower than with one thread each
(benchmarks/blas_threads.py, BENCHMARKS.md section 4d), so every script and workflow job
uses one.

:func:`limit` acts on the libraries already loaded in the process (threadpoolctl), so it
works after numpy is imported: a script imports at the top and calls ``limit(1)`` before
it computes.  numpy's and scipy's wheels each bring their own OpenBLAS; both are loaded
here and limited.  A child process reads its threads from its environment when its BLAS
library loads (:func:`environment`); Snakemake gives every job's shell command
``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS`` and ``MKL_NUM_THREADS`` equal to the rule's
``threads``.
"""
import importlib
import os

import numba
from threadpoolctl import threadpool_info, threadpool_limits

#: the variables a BLAS or OpenMP library reads when it loads
BLAS_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _load_blas():
    """Load numpy's and scipy's BLAS libraries, so that threadpoolctl finds both."""
    importlib.import_module("numpy.linalg")
    importlib.import_module("scipy.linalg")


def limit(threads, blas=True):
    """Use at most ``threads`` threads in numba (bounded by the cores numba sees,
    ``numba.config.NUMBA_NUM_THREADS``) and, unless ``blas`` is false, in every BLAS library
    of the process.  ``threads`` is a positive integer; returns the numba threads set."""
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads must be a positive integer, got {threads!r}")
    if blas:
        _load_blas()
        threadpool_limits(limits=threads, user_api="blas")
    numba_threads = min(threads, numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(numba_threads)
    return numba_threads


def blas_threads():
    """{library file: threads} of the BLAS libraries loaded in the process."""
    return {lib["filepath"]: lib["num_threads"] for lib in threadpool_info()
            if lib["user_api"] == "blas"}


def blas_set_by_environment(environ=None):
    """Whether one of :data:`BLAS_VARIABLES` is set (in ``environ``, default os.environ)."""
    environ = os.environ if environ is None else environ
    return any(name in environ for name in BLAS_VARIABLES)


def environment(threads, base=None):
    """The environment of a child process that is to use ``threads`` BLAS and numba
    threads: ``base`` (default os.environ) with :data:`BLAS_VARIABLES` and
    ``NUMBA_NUM_THREADS`` set."""
    env = dict(os.environ if base is None else base)
    env.update({name: str(threads) for name in (*BLAS_VARIABLES, "NUMBA_NUM_THREADS")})
    return env
