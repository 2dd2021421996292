"""The headline numbers of a run, one source for the pages that quote them.

:func:`collect` reads them from the run's generated files (already loaded) and gives, for
each, its value, its printed form and the file it comes from (relative to the run
directory).  Each number's format is defined once, in :data:`NUMBERS`; a page that quotes a
number quotes its printed form, and tests/test_docs_numbers.py checks that it does.
:func:`macros` gives the same numbers as LaTeX macros (showyourwork's ``\\variable``
idea).  The files that a target other than the default builds (the run to rest, the
stability study, the benchmarks) are optional: their numbers are left out without them.
"""
import re

import numpy as np

#: source -> its path in the run directory
SOURCES = {
    "fit": "fit/lambda.json",
    "table": "tables/stationary.csv",
    "rest": "evolve/fig1_rest_status.json",
    "spectra": "stability/spectra.json",
    "bie": "benchmarks/bie_work_precision.csv",
}

#: name -> (source, format spec, meaning)
NUMBERS = {
    # the fit of lambda (tether.analysis.fit)
    "lambda": ("fit", ".3f", "lambda of the chosen definitions, every tethered state"),
    "lambda_ci_low": ("fit", ".3f", "its 95 % bootstrap interval, lower end"),
    "lambda_ci_high": ("fit", ".3f", "its 95 % bootstrap interval, upper end"),
    "lambda_n_states": ("fit", "d", "states of the fit (aspect ratio >= min_aspect_ratio)"),
    "lambda_paper_range": ("fit", ".3f", "lambda on the paper's stated range"),
    "lambda_paper_range_ci_low": ("fit", ".3f", "its interval, lower end"),
    "lambda_paper_range_ci_high": ("fit", ".3f", "its interval, upper end"),
    "lambda_paper_range_n_states": ("fit", "d", "states in the paper's stated range"),
    "paper_lambda": ("fit", ".3f", "the paper's value of lambda"),
    # the stationary table
    "n_states": ("table", "d", "stationary states"),
    "n_chains": ("table", "d", "continuation chains (one per Delta)"),
    "delta_min": ("table", "g", "smallest Delta"),
    "delta_max": ("table", "g", "largest Delta"),
    "bo_min": ("table", "g", "smallest Bo"),
    "bo_max": ("table", "g", "largest Bo"),
    "n_tethered": ("table", "d", "states with a tether"),
    "junction_balance_min": ("table", ".3f", "least 2 r^2 gamma_j over the tethered states"),
    "junction_balance_max": ("table", ".3f", "largest 2 r^2 gamma_j"),
    "daughter_balance_min": ("table", ".2f", "least 2 R2^2 gamma2 (rear-pole R2)"),
    "daughter_balance_max": ("table", ".2f", "largest 2 R2^2 gamma2"),
    "n_daughter_tension_negative": ("table", "d", "tethered states with gamma2 < 0"),
    "aspect_ratio_max": ("table", ".0f", "largest tether aspect ratio L/(2r)"),
    "tether_radius_min": ("table", ".4f", "thinnest tether radius r"),
    "n_nodes_min": ("table", "d", "fewest meridian nodes of a state"),
    "n_nodes_max": ("table", "d", "most meridian nodes of a state"),
    "n_nodes_median": ("table", ".0f", "median meridian nodes"),
    # the run to rest (tether.analysis.rest) and the stability study of its case
    "rest_stationary": ("rest", "", "the run passed the stationarity test"),
    "rest_final_time": ("rest", ".4g", "time at which the run to rest ended"),
    "rest_steps": ("rest", "d", "its steps"),
    "rest_velocity_gap": ("rest", ".1e", "relative difference of its end U from tether steady's"),
    "rest_shape_gap": ("rest", ".1e", "largest relative difference of its end r, L, R2"),
    "rest_efold": ("rest", ".4g", "e-folding time of abs(U / U_steady - 1) at the end"),
    "rest_relaxation_time": ("spectra", ".4g", "-1/lambda of the slowest mode, the run's case"),
    "rest_relaxation_converged": ("spectra", "", "the three slowest eigenvalues converged"),
    "rest_relaxation_resolutions": ("spectra", "d", "resolutions of the stability study"),
    # the boundary-integral work-precision benchmark (graded 16-node panels)
    "bie_unknowns_ar200": ("bie", "d", "fewest unknowns of graded 16-node panels with the drag "
                           "of a spheroid of aspect ratio 200 to 1e-15"),
}


def fit_values(fit):
    """The fit's numbers from ``fit`` (lambda.json)."""
    key = f"{fit['definitions']['length']}|{fit['definitions']['daughter_radius']}"
    paper = fit["fits"]["paper_range"][key]
    return {"lambda": fit["lambda"], "lambda_ci_low": fit["ci_low"],
            "lambda_ci_high": fit["ci_high"], "lambda_n_states": fit["n_states"],
            "lambda_paper_range": paper["value"], "lambda_paper_range_ci_low": paper["ci_low"],
            "lambda_paper_range_ci_high": paper["ci_high"],
            "lambda_paper_range_n_states": paper["n"], "paper_lambda": fit["paper_lambda"]}


def table_values(table):
    """The stationary table's numbers from ``table`` (a DataFrame of stationary.csv)."""
    tethered = table[table.has_tether.astype(bool)]
    junction = 2 * tethered.tether_radius ** 2 * tethered.junction_tension
    daughter = 2 * tethered.daughter_radius_pole ** 2 * tethered.daughter_tension
    return {"n_states": len(table), "n_chains": table.delta.nunique(),
            "delta_min": table.delta.min(), "delta_max": table.delta.max(),
            "bo_min": table.bo.min(), "bo_max": table.bo.max(), "n_tethered": len(tethered),
            "junction_balance_min": junction.min(), "junction_balance_max": junction.max(),
            "daughter_balance_min": daughter.min(), "daughter_balance_max": daughter.max(),
            "n_daughter_tension_negative": (daughter < 0).sum(),
            "aspect_ratio_max": tethered.aspect_ratio.max(),
            "tether_radius_min": tethered.tether_radius.min(),
            "n_nodes_min": table.n_nodes.min(), "n_nodes_max": table.n_nodes.max(),
            "n_nodes_median": table.n_nodes.median()}


def rest_values(status):
    """The run to rest's numbers from its status (tether.analysis.rest)."""
    rows = {r["quantity"]: r for r in status["end_state"]}
    return {"rest_stationary": status["stationary"], "rest_final_time": status["final_time"],
            "rest_steps": status["steps"],
            "rest_velocity_gap": rows["velocity"]["relative_difference"],
            "rest_shape_gap": max(rows[k]["relative_difference"] for k in
                                  ("tether_radius", "tether_length", "daughter_radius")),
            "rest_efold": status["closing_in"]["velocity_gap_efold"]}


def relaxation_values(spectra, delta, bo):
    """The slowest mode at (``delta``, ``bo``) from the stability study's ``spectra``;
    empty if the study has no such case."""
    case = next((c for c in spectra["cases"] if (c["delta"], c["bo"]) == (delta, bo)), None)
    if case is None:
        return {}
    return {"rest_relaxation_time": -1.0 / case["slowest"][0],
            "rest_relaxation_converged": case["convergence"]["converged"],
            "rest_relaxation_resolutions": len(case["rows"])}


def bie_values(bie):
    """The fewest unknowns of graded 16-node panels that give the drag of a spheroid of
    aspect ratio 200 to 1e-15 (bie_work_precision.csv); empty if no run does."""
    g = bie[(bie.variant == "graded n=16") & (bie.aspect_ratio == 200)
            & (bie.drag_rel_error <= 1e-15)]
    return {"bie_unknowns_ar200": g.unknowns.min()} if len(g) else {}


def _plain(value):
    """A JSON-ready Python scalar (numpy's and pandas' scalars converted)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    return float(value)


def entry(name, value):
    """{value, format, printed, source, meaning} of the number ``name`` (NUMBERS)."""
    source, spec, meaning = NUMBERS[name]
    value = _plain(value)
    printed = ("yes" if value else "no") if isinstance(value, bool) else format(value, spec)
    return {"value": value, "format": spec, "printed": printed, "source": SOURCES[source],
            "meaning": meaning}


def collect(fit, table, rest=None, spectra=None, bie=None):
    """{name: {value, format, printed, source, meaning}} of the run's numbers: ``fit``
    (lambda.json) and ``table`` (the stationary table) always; the run to rest's status
    ``rest`` with the stability study's ``spectra``, and the boundary-integral benchmark
    ``bie``, if given."""
    values = {**fit_values(fit), **table_values(table)}
    if rest is not None:
        values.update(rest_values(rest))
        if spectra is not None:
            values.update(relaxation_values(spectra, rest["delta"], rest["bo"]))
    if bie is not None:
        values.update(bie_values(bie))
    return {name: entry(name, values[name]) for name in NUMBERS if name in values}


def macro_name(name):
    r"""The LaTeX macro of the number ``name``: ``\num`` and its words capitalised, digits
    spelled (a macro name holds letters only)."""
    digits = dict(zip("0123456789", ["Zero", "One", "Two", "Three", "Four", "Five", "Six",
                                     "Seven", "Eight", "Nine"]))
    words = re.split(r"_|(?<=[a-z])(?=\d)", name)
    return "\\num" + "".join(w.capitalize() if not w.isdigit() else
                             "".join(digits[d] for d in w) for w in words)


def macros(numbers):
    """The LaTeX macros of ``numbers`` (from :func:`collect`), one ``\\newcommand`` a line."""
    lines = ["% generated by paper/build_numbers.py from the run's files: do not edit"]
    lines += [f"\\newcommand{{{macro_name(k)}}}{{{v['printed']}}}" for k, v in numbers.items()]
    return "\n".join(lines) + "\n"
