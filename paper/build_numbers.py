"""Write a run's headline numbers (tether.analysis.numbers): NUMBERS.json and its LaTeX
macros NUMBERS.tex, each atomically.  Usage:

    python paper/build_numbers.py NUMBERS.json NUMBERS.tex LAMBDA.json STATIONARY.csv
        [--rest FIG1_REST_STATUS.json] [--spectra SPECTRA.json] [--bie BIE_WP.csv]
"""
import argparse
import json
import sys

import pandas as pd

from tether.analysis.numbers import collect, macros
from tether.atomic import write_text


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("numbers_json")
    p.add_argument("numbers_tex")
    p.add_argument("fit", help="the fit of lambda (fit/lambda.json)")
    p.add_argument("table", help="the stationary table (tables/stationary.csv)")
    p.add_argument("--rest", help="the run to rest's status (evolve/fig1_rest_status.json)")
    p.add_argument("--spectra", help="the stability study (stability/spectra.json)")
    p.add_argument("--bie", help="the boundary-integral work-precision benchmark's CSV")
    return p.parse_args(argv)


def main(argv=None):
    args = parse(sys.argv[1:] if argv is None else argv)

    def load_json(path):
        return json.loads(open(path).read()) if path else None

    numbers = collect(load_json(args.fit), pd.read_csv(args.table),
                      rest=load_json(args.rest), spectra=load_json(args.spectra),
                      bie=pd.read_csv(args.bie, comment="#") if args.bie else None)
    write_text(args.numbers_json, json.dumps(numbers, indent=1) + "\n")
    write_text(args.numbers_tex, macros(numbers))
    return 0


if __name__ == "__main__":
    sys.exit(main())
