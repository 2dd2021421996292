"""The ``tether`` command line.

Subcommands:

* ``tether drag --axial A --equatorial B [--panels N] [--order Q] [--json]``: axial drag
  coefficient (eta = U = 1) of the rigid spheroid with those semi-axes, with the exact
  value and the relative error.
* ``tether steady --delta D --bo B --out FILE.h5 [--seed FILE.h5]``: one stationary
  settling vesicle, reached by continuation (from the seed, or from Bo = 0), written
  atomically to an HDF5 file (layout: :mod:`tether.io`).
* ``tether evolve --delta D --bo B --initial {prolate,FILE.h5} [--t-end T] --out FILE.h5``:
  the time-dependent settling from an initial shape (:mod:`tether.evolve`,
  :mod:`tether.cli_evolve`), until stationary or T.

Errors in the input are reported as one line naming the parameter, exit status 2.  A
solver that does not converge exits with status 3, writes nothing at the output path and
explains why on stderr.
"""
import argparse
import json
import math
import sys
import time

from . import __version__


class InputError(ValueError):
    """Bad user input: reported in one line with exit status 2."""


def _positive(name):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}")
        if not math.isfinite(v) or v <= 0:
            raise argparse.ArgumentTypeError(f"{name} must be positive and finite, got {text}")
        return v
    return parse


def _int_at_least(name, low):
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
    p.add_argument("--delta", type=_number("--delta", 0.0, strict=True), required=True,
                   help="excess area Delta > 0 (A = 4 pi + Delta)")
    p.add_argument("--bo", type=_number("--bo", 0.0), required=True,
                   help="Bond number Bo >= 0")


THREADS_HELP = ("numba and BLAS threads (default: all cores; BLAS variables already set in "
                "the environment win)")
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _limit_blas_threads(threads):
    """Bound the BLAS/LAPACK threads to ``threads`` before numpy is loaded.

    Why: OpenBLAS spins its threads; two jobs with 2 BLAS threads each on 2 cores made the
    evolve stage solve (n = 1056) 10x slower than with one thread each
    (benchmarks/blas_threads.py, BENCHMARKS.md section 4d).  Variables already set by the
    user are left alone.
    """
    import os
    if threads is None:
        return
    # (in-process callers that loaded numpy already keep their BLAS threads)
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, str(threads))


def _set_threads(threads):
    if threads is not None:
        import numba
        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


def cmd_drag(args):
    from .exact import spheroid_drag
    from .rigid import rigid_traction
    from .shapes import sphere, spheroid

    _set_threads(args.threads)
    t0 = time.perf_counter()
    rigid_traction(sphere(1.0, 2, n=args.order))  # load or compile the kernels
    jit_seconds = time.perf_counter() - t0
    t0 = time.perf_counter()
    mer = spheroid(args.axial, args.equatorial, n_uniform=args.panels, n=args.order)
    res = rigid_traction(mer)
    seconds = time.perf_counter() - t0
    exact = spheroid_drag(args.axial, args.equatorial)
    out = dict(drag=res.drag, exact=exact, rel_error=abs(res.drag - exact) / exact,
               axial=args.axial, equatorial=args.equatorial,
               aspect_ratio=max(args.axial, args.equatorial) / min(args.axial, args.equatorial),
               panels=mer.n_panels, base_panels=args.panels, order=args.order,
               nodes=mer.n_nodes, unknowns=res.n_unknowns, residual=res.residual,
               null_component=res.null_component,
               refinement_steps=res.refinement_steps, seconds=seconds, jit_seconds=jit_seconds,
               version=__version__)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"drag D = {res.drag:.15g}   (exact {exact:.15g}, relative error "
              f"{out['rel_error']:.2e})")
        print(f"{mer.n_panels} panels x {args.order} nodes = {mer.n_nodes} nodes, "
              f"{res.n_unknowns} unknowns, {seconds:.3f} s (kernel load {jit_seconds:.2f} s)")
    return 0


def _number(name, low=None, strict=False):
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


def cmd_steady(args):
    import logging

    from .io import read_state, write_state
    from .measure import measure, profile_from_state
    from .steady import ConvergenceError, ResolutionError, SteadySettings, continuation

    _set_threads(args.threads)
    settings = SteadySettings(n=args.order, mesh_tol=args.mesh_tol, tol=args.tol,
                              max_panels=args.max_panels)
    quiet = args.quiet

    def progress(msg):
        if not quiet:
            print(f"[tether steady] {msg}", file=sys.stderr, flush=True)

    logging.basicConfig(level=logging.WARNING)
    seed = None
    if args.seed:
        try:
            seed = read_state(args.seed)
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"--seed {args.seed}: cannot read a tether steady state ({exc})")
        if seed.n != settings.n:
            raise InputError(f"--seed has {seed.n} nodes per panel but --order is {settings.n}")
    t0 = time.perf_counter()
    try:
        state, path = continuation(args.delta, args.bo, seed=seed, settings=settings,
                                   bond_step=args.bo_step, progress=progress)
    except (ConvergenceError, ResolutionError) as exc:
        print(f"tether steady: no stationary state written: {exc}", file=sys.stderr)
        return 3
    m = measure(profile_from_state(state))
    total = time.perf_counter() - t0
    write_state(args.out, state, m, settings, path_record=path,
                extra=dict(continuation_seconds=total, continuation_steps=len(path),
                           seed=str(args.seed or "")))
    progress(f"wrote {args.out}: U = {state.velocity:.10g}, tether radius "
             f"{m['tether_radius']:.6g}, length {m['tether_length']:.6g}, residual "
             f"{state.info['residual']:.1e}, {total:.1f} s")
    return 0


def build_parser():
    parser = argparse.ArgumentParser(
        prog="tether", description="Settling vesicles and their tethers: axisymmetric "
        "boundary-integral solvers (units: R0, kappa, eta; see docs/conventions.md).")
    parser.add_argument("--version", action="version", version=f"tether {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("drag", help="axial drag of a rigid spheroid (eta = U = 1)",
                       description="Drag coefficient D of a rigid spheroid translating along "
                       "its axis with unit velocity in a fluid of unit viscosity (force "
                       "-D e_z), by the boundary-integral resistance solve, with the exact "
                       "value for comparison.")
    p.add_argument("--axial", type=_positive("--axial"), required=True,
                   help="semi-axis along the direction of motion")
    p.add_argument("--equatorial", type=_positive("--equatorial"), required=True,
                   help="equatorial semi-axis")
    p.add_argument("--panels", type=_int_at_least("--panels", 2), default=8,
                   help="uniform panels in the polar angle before refinement toward the "
                   "points of highest curvature (default 8); the output reports the total")
    p.add_argument("--order", type=_int_at_least("--order", 4), default=16,
                   help="Gauss-Legendre nodes per panel (default 16)")
    p.add_argument("--threads", type=_int_at_least("--threads", 1), default=None,
                   help=THREADS_HELP)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_drag)

    p = sub.add_parser("steady", help="one stationary settling vesicle (HDF5 output)",
                       description="Stationary shape, tension and velocity of a vesicle of "
                       "excess area Delta settling at Bond number Bo (BRIEF.md units), "
                       "reached by continuation in Bo (and Delta) from --seed or from the "
                       "Bo = 0 Helfrich shape.")
    add_case_arguments(p)
    p.add_argument("--out", required=True, help="output HDF5 file (written atomically)")
    p.add_argument("--seed", help="HDF5 state to continue from (a neighbouring state)")
    p.add_argument("--bo-step", type=_number("--bo-step", 0.0, strict=True), default=20.0,
                   help="initial continuation step in Bo (default 20; halved on failure)")
    p.add_argument("--order", type=_int_at_least("--order", 6), default=16,
                   help="Gauss-Legendre nodes per panel (default 16)")
    p.add_argument("--mesh-tol", type=_number("--mesh-tol", 0.0, strict=True), default=1e-10,
                   help="panel refinement tolerance on the Legendre tails of psi, H, gamma "
                   "(default 1e-10)")
    p.add_argument("--tol", type=_number("--tol", 0.0, strict=True), default=1e-9,
                   help="outer-iteration tolerance on the relative change of traction and "
                   "state (default 1e-9; the first-kind traction solve is noisy at ~1e-10)")
    p.add_argument("--max-panels", type=_int_at_least("--max-panels", 4), default=240,
                   help="refuse shapes that need more panels (default 240)")
    p.add_argument("--threads", type=_int_at_least("--threads", 1), default=None,
                   help=THREADS_HELP)
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=cmd_steady)

    from .cli_evolve import add_evolve_parser
    add_evolve_parser(sub)
    from .cli_stability import add_stability_parser
    add_stability_parser(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    _limit_blas_threads(getattr(args, "threads", None))
    try:
        return args.func(args)
    except (InputError, ValueError) as exc:
        print(f"tether {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
