"""The long-time limit of a time-dependent run against the stationary solver
(the comparison: :mod:`tether.evolve.long_time`).

Usage: python studies/long_time_comparison.py --evolve RUN.h5 --steady STATE.h5
           --out OUT.json [--md OUT.md]

RUN.h5 is a `tether evolve` run from the prolate spheroid to stationarity; STATE.h5 is the
`tether steady` state at the same (Delta, Bo).
"""
import argparse
import sys

from tether.atomic import write_json_and_markdown
from tether.evolve.long_time import compare, markdown


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--evolve", required=True)
    p.add_argument("--steady", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--md")
    a = p.parse_args(argv)
    res = compare(a.evolve, a.steady)
    write_json_and_markdown(res, a.out, a.md, markdown)
    for r in res["rows"]:
        print(f"{r['quantity']}: {r['relative_difference']:.1e} (target {r['target']:g})",
              file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
