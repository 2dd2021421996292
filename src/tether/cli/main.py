"""The ``tether`` command line: one module per subcommand.

* ``tether drag``: axial drag of a rigid spheroid (:mod:`tether.cli.drag`);
* ``tether steady``: one stationary settling vesicle (:mod:`tether.cli.steady`);
* ``tether evolve``: the time-dependent settling (:mod:`tether.cli.evolve`).

Errors in the input are reported as one line naming the parameter, exit status 2.  A
solver that does not converge exits with status 3, writes nothing at the output path and
explains why on stderr.
"""
import argparse
import sys

from .. import __version__
from . import drag, evolve, steady
from .common import InputError, limit_blas_threads


def build_parser():
    parser = argparse.ArgumentParser(
        prog="tether", description="Settling vesicles and their tethers: axisymmetric "
        "boundary-integral solvers (units: R0, kappa, eta; see docs/conventions.md).")
    parser.add_argument("--version", action="version", version=f"tether {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    drag.add_parser(sub)
    steady.add_parser(sub)
    evolve.add_parser(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    limit_blas_threads(getattr(args, "threads", None))
    try:
        return args.func(args)
    except (InputError, ValueError) as exc:
        print(f"tether {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
