"""The ``tether`` command line.

Subcommands:

* ``tether drag --axial A --equatorial B [--panels N] [--order Q] [--json]``: axial drag
  coefficient (eta = U = 1) of the rigid spheroid with those semi-axes, with the exact
  value and the relative error.

Errors in the input are reported as one line naming the parameter, exit status 2.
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
                   help="numba threads (default: all cores)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_drag)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (InputError, ValueError) as exc:
        print(f"tether {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
