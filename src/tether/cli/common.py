"""What the subcommands share: input validators, the --delta/--bo arguments, threads.

Errors in the input are reported as one line naming the parameter, exit status 2.
"""
import argparse
import math
import os

# numba and numpy are imported by the subcommands' run functions, not here: the BLAS
# thread variables must be set (:func:`limit_blas_threads`) before numpy is first loaded


class InputError(ValueError):
    """Bad user input: reported in one line with exit status 2."""


def positive(name):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}")
        if not math.isfinite(v) or v <= 0:
            raise argparse.ArgumentTypeError(f"{name} must be positive and finite, got {text}")
        return v
    return parse


def int_at_least(name, low):
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r}")
        if v < low:
            raise argparse.ArgumentTypeError(f"{name} must be >= {low}, got {v}")
        return v
    return parse


def add_case_arguments(p):
    """--delta and --bo, shared by the subcommands that simulate one vesicle."""
    p.add_argument("--delta", type=number("--delta", 0.0, strict=True), required=True,
                   help="excess area Delta > 0 (A = 4 pi + Delta)")
    p.add_argument("--bo", type=number("--bo", 0.0), required=True,
                   help="Bond number Bo >= 0")


def number(name, low=None, strict=False):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}")
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text}")
        if low is not None and (v <= low if strict else v < low):
            rel = ">" if strict else ">="
            raise argparse.ArgumentTypeError(f"{name} must be {rel} {low:g}, got {text}")
        return v
    return parse


THREADS_HELP = ("numba and BLAS threads (default: all cores; BLAS variables already set in "
                "the environment win)")


def add_threads_argument(p):
    """--threads, shared by every subcommand."""
    p.add_argument("--threads", type=int_at_least("--threads", 1), default=None,
                   help=THREADS_HELP)


BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def limit_blas_threads(threads):
    """Bound the BLAS/LAPACK threads to ``threads`` before numpy is loaded.

    Why: OpenBLAS spins its threads; two jobs with 2 BLAS threads each on 2 cores made the
    evolve stage solve (n = 1056) 10x slower than with one thread each
    (benchmarks/blas_threads.py, BENCHMARKS.md section 4d).  Variables already set by the
    user are left alone.
    """
    if threads is None:
        return
    # (in-process callers that loaded numpy already keep their BLAS threads)
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, str(threads))


def set_threads(threads):
    """numba's threads, bounded by the cores numba sees (numba is loaded here, late)."""
    if threads is not None:
        import numba
        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))

