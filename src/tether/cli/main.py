"""The ``tether`` command line: one module per subcommand.

* ``tether drag``: axial drag of a rigid spheroid (:mod:`tether.cli.drag`);
* ``tether steady``: one stationary settling vesicle (:mod:`tether.cli.steady`);
* ``tether evolve``: the time-dependent settling (:mod:`tether.cli.evolve`);
* ``tether stability``: the spectrum about a stationary state (:mod:`tether.cli.stability`);
* ``tether infer``: a tether's radius from measured quantities (:mod:`tether.cli.infer`).

Errors in the input are reported as one line naming the option and its accepted range,
exit status 2, before any computation and with nothing written (the ranges of Delta and Bo
are those of :mod:`tether.scene`; each subcommand's help gives the others).  A solver that
does not converge exits with status 3, writes nothing at the output path and explains why
on stderr.
"""
import argparse
import re
import sys

from .. import __version__
from . import drag, evolve, infer, stability, steady
from .common import InputError


def build_parser():
    parser = argparse.ArgumentParser(
        prog="tether", description="Settling vesicles and their tethers: axisymmetric "
        "boundary-integral solvers (units: R0, kappa, eta; see docs/conventions.md).")
    parser.add_argument("--version", action="version", version=f"tether {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    drag.add_parser(sub)
    steady.add_parser(sub)
    evolve.add_parser(sub)
    stability.add_parser(sub)
    infer.add_parser(sub)
    return parser


def attach_negative_numbers(argv):
    """``--opt -1e-9`` as ``--opt=-1e-9``: argparse takes "-1e-9", "-inf" for options
    (it recognises only plain negative numbers like "-1"), and would answer "expected one
    argument" instead of checking the value against the option's range.  Likewise a
    negative quantity with its unit (``--length -45um``): no option starts with a digit."""
    out = []
    for tok in argv:
        if (out and tok.startswith("-") and out[-1].startswith("--") and "=" not in out[-1]
                and (_is_number(tok) or re.match(r"-\.?[0-9]", tok))):
            out[-1] = f"{out[-1]}={tok}"
        else:
            out.append(tok)
    return out


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def main(argv=None):
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(attach_negative_numbers(argv))
    try:
        return args.func(args)
    except (InputError, ValueError) as exc:
        print(f"tether {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
