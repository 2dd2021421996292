"""What the subcommands share: input validators, the --delta/--bo arguments, threads, the
output-path check.

Errors in the input are reported as one line naming the parameter and its accepted range,
exit status 2, before anything is computed or written.
"""
import argparse
import math
import sys
from pathlib import Path

from .. import scene
from ..atomic import writability_problem


class InputError(ValueError):
    """Bad user input: reported in one line with exit status 2."""


def _interval(low, high, low_open, high_open):
    lo = "(" if low_open else "["
    hi = ")" if high_open else "]"
    return f"{lo}{_bound(low)}, {_bound(high)}{hi}"


def _bound(v):
    return "inf" if v == math.inf else f"{v:g}"


def real_in(name, low, high, low_open=False, high_open=False):
    """argparse type: a finite real number in the interval [low, high] (ends open on
    request); every message names the option and the interval."""
    rng = _interval(low, high, low_open, high_open)

    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number in {rng}, got "
                                             f"{text!r}")
        if not (math.isfinite(v) and (v > low if low_open else v >= low)
                and (v < high if high_open else v <= high)):
            raise argparse.ArgumentTypeError(f"{name} must be a finite number in {rng}, "
                                             f"got {text}")
        return v
    parse.accepted = rng
    return parse


def int_in(name, low, high, multiple_of=1):
    """argparse type: an integer in [low, high] (a multiple of ``multiple_of``)."""
    what = f"an integer in [{low}, {high}]" + \
        (f", a multiple of {multiple_of}" if multiple_of > 1 else "")

    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be {what}, got {text!r}")
        if not low <= v <= high or v % multiple_of:
            raise argparse.ArgumentTypeError(f"{name} must be {what}, got {v}")
        return v
    parse.accepted = what
    return parse


def add_case_arguments(p):
    """--delta and --bo, shared by the subcommands that simulate one vesicle; their
    accepted ranges are those of :func:`tether.scene.check_case`."""
    p.add_argument("--delta", type=real_in("--delta", 0.0, scene.DELTA_MAX, low_open=True),
                   required=True,
                   help=f"excess area Delta in {scene.delta_range()} (A = 4 pi + Delta)")
    p.add_argument("--bo", type=real_in("--bo", 0.0, scene.BO_MAX), required=True,
                   help=f"Bond number Bo in {scene.bo_range()}")


#: --threads: at most this many (more than any machine this runs on has cores; numba's
#: threads are bounded by the cores it sees anyway)
THREADS_MAX = 1024
THREADS_HELP = ("numba and BLAS threads, an integer in [1, 1024] (default: all cores; BLAS "
                "variables already set in the environment win)")


def add_threads_argument(p):
    """--threads, shared by every subcommand."""
    p.add_argument("--threads", type=int_in("--threads", 1, THREADS_MAX), default=None,
                   help=THREADS_HELP)


def check_output_path(option, path):
    """Raise :class:`InputError` unless a file can be created at ``path`` (the directory
    exists or can be made, is writable, and ``path`` is not a directory).  Called before
    any computation, so that a long run does not end on an unwritable path.  Leaves
    nothing behind: the probe file it creates in the nearest existing directory is
    removed at once."""
    path = Path(path)
    what = f"{option} must be a file path in a writable directory"
    if path.is_dir():
        raise InputError(f"{what}; {path} is a directory")
    problem = writability_problem(path.parent)
    if problem:
        raise InputError(f"{what}; {problem}")


def set_threads(threads):
    """--threads: numba's and the BLAS libraries' threads (:func:`tether.threads.limit`);
    BLAS variables already set in the environment win (the libraries read them when
    they loaded).  Called by the subcommands once the input is checked: tether.threads
    loads numba and scipy, which ``tether --help`` does not need."""
    if threads is None:
        return
    from ..threads import blas_set_by_environment, limit
    limit(threads, blas=not blas_set_by_environment())


def end_time(t_end):
    """``tether evolve --t-end`` as the run records it: infinite when not given (the run
    goes on until stationary)."""
    return float(t_end) if t_end is not None else float("inf")


def exit_status_of_run(record, out, t_end):
    """0 when a written ``tether evolve`` run reached t_end (or, without one, a stationary
    shape); 4, with a line on stderr saying how to continue it, when a cap stopped it."""
    if record.complete:
        return 0
    what = "t_end" if math.isfinite(t_end) else "a stationary shape"
    print(f"tether evolve: a cap (--max-steps or --max-wall) was reached before {what}; "
          f"{out} is written with complete = False (continue it with --resume)",
          file=sys.stderr)
    return 4


def progress_printer(command, quiet):
    """A ``progress(msg)`` that prints ``[command] msg`` on stderr, or nothing if ``quiet``."""
    def progress(msg):
        if not quiet:
            print(f"[{command}] {msg}", file=sys.stderr, flush=True)
    return progress


def run_with_checkpoints(out, record, write, failure, advance):
    """Run ``advance(checkpoint)``, a run loop of ``record`` that returns its stepper and
    calls ``checkpoint(record, stepper)`` now and then; a checkpoint is written by
    ``write(path, record, stepper, final=False)`` to ``OUT.partial``
    (:func:`tether.evolve.resume.checkpoint_path`).  Returns the stepper, with the run
    written to ``out`` (``final=True``) and the checkpoint removed; on an exception of type
    ``failure``, a line on stderr, nothing written at ``out``, the last checkpoint kept,
    ``None``."""
    from ..evolve.resume import checkpoint_path

    partial = checkpoint_path(out)

    def checkpoint(rec, stepper):
        write(partial, rec, stepper, final=False)

    try:
        stepper = advance(checkpoint)
    except failure as exc:
        print(f"tether evolve: no output written: {exc}. The last checkpoint (if any) is "
              f"{partial}.", file=sys.stderr)
        return None
    write(out, record, stepper, final=True)
    if partial.exists():
        partial.unlink()
    return stepper
