"""Markdown tables of the lambda fit for docs/lambda.md, which quotes them verbatim in include
blocks (tether.analysis.markdown).

Each renderer takes the parsed ``fit/lambda.json`` (written by ``tether.analysis.fit``) and
returns the lines of a page, every number read from it.  ``python -m
tether.analysis.doc_tables NAME OUT.md fit/lambda.json`` renders one (NAME one of
RENDERERS) and writes OUT.md atomically.
"""
import argparse
import json
import sys
from pathlib import Path

from ..atomic import write_text
from .fit import CHOSEN, DAUGHTERS, LENGTHS, definition_key
from .markdown import markdown_table

__all__ = ["LENGTH_LABELS", "DAUGHTER_LABELS", "PAPER_N_STATES", "RENDERERS",
           "lambda_by_delta", "lambda_definitions", "lambda_headline", "render"]

#: how each length definition of tether.analysis.fit.LENGTHS is read off a shape
LENGTH_LABELS = {
    "tether_length_model": "model: (z_max - z_min) - 2R - 2R2",
    "tether_length": "neck to flare, axial",
    "tether_length_arc": "neck to flare, along the meridian",
    "tether_length_sphere": "neck to the daughter's sphere",
    "tether_length_2r": "neck to r = 2 r_neck",
}
DAUGHTER_LABELS = {"daughter_radius_pole": "rear-pole curvature",
                   "daughter_radius": "equatorial"}
#: the number of stationary states the paper's fit of lambda is over (its text)
PAPER_N_STATES = 83


def _interval(fit, digits):
    return f"[{fit['ci_low']:.{digits}f}, {fit['ci_high']:.{digits}f}]"


def lambda_headline(d):
    """The chosen definition's lambda (all states) beside the paper's value."""
    fit = d["fits"]["all"][definition_key(*CHOSEN)]
    return markdown_table(
        ["", "lambda", "95 % bootstrap interval", "states"],
        [("this work (model length, rear-pole R2)", f"{fit['value']:.3f}", _interval(fit, 3),
          fit["n"]),
         ("paper", f"{d['paper_lambda']:.3f}", "-", PAPER_N_STATES)])


def lambda_definitions(d):
    """lambda [95 % interval] (states) for every pair of a length and a daughter radius,
    on all states and on the paper's stated range; the chosen pair in bold."""
    def cell(sample, key):
        fit = d["fits"][sample][key]
        return f"{fit['value']:.3f} {_interval(fit, 3)} ({fit['n']})"
    rows = []
    for length in LENGTHS:
        for daughter in DAUGHTERS:
            key = definition_key(length, daughter)
            names = [LENGTH_LABELS[length], DAUGHTER_LABELS[daughter]]
            if (length, daughter) == CHOSEN:
                names = [f"**{n}**" for n in names]
            rows.append((*names, cell("all", key), cell("paper_range", key)))
    return markdown_table(["L", "R2", "all states", "paper's range"], rows)


def lambda_by_delta(d):
    """lambda of the chosen definition for each excess area (all states): one column per
    Delta, rows lambda, its 95 % interval and the number of states."""
    fits = d["by_delta"]["all"][definition_key(*CHOSEN)]
    deltas = sorted(fits, key=float)
    return markdown_table(
        ["Delta", *(f"{float(k):g}" for k in deltas)],
        [("lambda", *(f"{fits[k]['value']:.3f}" for k in deltas)),
         ("95 % interval", *(_interval(fits[k], 2) for k in deltas)),
         ("states", *(fits[k]["n"] for k in deltas))])


RENDERERS = {"lambda_headline": lambda_headline,
             "lambda_definitions": lambda_definitions,
             "lambda_by_delta": lambda_by_delta}


def render(name, path):
    """The text of the page ``name`` of RENDERERS from the fit file ``path``."""
    d = json.loads(Path(path).read_text())
    return "\n".join([f"Source: `{path}`.", ""] + RENDERERS[name](d)) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(description="Render a table of the lambda fit "
                                "(fit/lambda.json) as a Markdown page.")
    p.add_argument("name", choices=sorted(RENDERERS))
    p.add_argument("out")
    p.add_argument("fit", help="the fit's JSON (tether.analysis.fit)")
    a = p.parse_args(argv)
    if not Path(a.fit).is_file():
        p.error(f"fit: no such file: {a.fit}")
    try:
        text = render(a.name, a.fit)
    except (KeyError, TypeError, ValueError) as exc:
        print(f"tether.analysis.doc_tables: fit: {a.fit} is not a fit of "
              f"tether.analysis.fit ({type(exc).__name__}: {exc})", file=sys.stderr)
        return 2
    write_text(a.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
