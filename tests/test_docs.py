"""The headline numbers quoted in README.md are those of the committed generated files."""
import json
import re

import pandas as pd

from workflow_helpers import ROOT

FULL = ROOT / "data" / "full"


def test_readme_lambda_is_the_committed_fit():
    fit = json.loads((FULL / "fit" / "lambda.json").read_text())
    readme = (ROOT / "README.md").read_text()
    m = re.search(r"\*\*lambda = ([0-9.]+) \[([0-9.]+), ([0-9.]+)\]\*\* \(95 % bootstrap, "
                  r"(\d+) states\)", readme)
    assert m, "the lambda headline is missing from README.md"
    assert [float(v) for v in m.groups()[:3]] == [round(fit[k], 3) for k in
                                                   ("lambda", "ci_low", "ci_high")]
    assert int(m.group(4)) == fit["n_states"]
    paper = fit["fits"]["paper_range"][f"{fit['definitions']['length']}|"
                                       f"{fit['definitions']['daughter_radius']}"]
    assert f"{paper['value']:.3f} [{paper['ci_low']:.3f}, {paper['ci_high']:.3f}]" in readme
    assert "2 r^2 gamma_j in [" in readme
    table = pd.read_csv(FULL / "tables" / "stationary.csv")
    tethered = table[table.has_tether.astype(bool)]
    balance = 2 * tethered.tether_radius ** 2 * tethered.junction_tension
    assert f"[{balance.min():.3f}, {balance.max():.3f}] over {len(tethered)}" in readme


def test_tex_macros_carry_the_same_headline():
    fit = json.loads((FULL / "fit" / "lambda.json").read_text())
    tex = (FULL / "paper" / "lambda.tex").read_text()
    assert f"\\newcommand{{\\lambdafit}}{{{fit['lambda']:.3f}}}" in tex


def test_lambda_in_ci_quotes_the_committed_reduced_run():
    ci = json.loads((ROOT / "data" / "ci" / "fit" / "lambda.json").read_text())
    full = json.loads((FULL / "fit" / "lambda.json").read_text())
    text = (ROOT / "docs" / "lambda.md").read_text()
    section = " ".join(text[text.index("## lambda in CI"):].split())
    assert (f"lambda = {ci['lambda']:.4f} [{ci['ci_low']:.3f}, {ci['ci_high']:.3f}] "
            f"({ci['n_states']} states") in section
    assert f"{abs(ci['lambda'] - full['lambda']):.4f} from the full run" in section


def test_committed_digests_match_the_committed_outputs():
    # data/<run>/digests.json is written by the run that wrote the committed files: the ones
    # committed beside it (all but the states and runs, which are not) have its digests
    import hashlib

    for run in ("full", "ci"):
        digests = json.loads((ROOT / "data" / run / "digests.json").read_text())
        committed = [k for k in digests if (ROOT / "data" / run / k).is_file()]
        assert committed, run
        for k in committed:
            data = (ROOT / "data" / run / k).read_bytes()
            assert hashlib.sha256(data).hexdigest() == digests[k], f"data/{run}/{k}"
        # every committed science output of the default target is listed
        for k in ("tables/stationary.csv", "fit/lambda.json"):
            assert k in committed, (run, k)




def test_benchmarks_quote_the_test_suite_record():
    # benchmarks/records/test_suite.txt is written by benchmarks/test_suite.py, and so is
    # BENCHMARKS.md's section on the test suite, from it
    import importlib.util

    spec = importlib.util.spec_from_file_location("test_suite_script",
                                                  ROOT / "benchmarks" / "test_suite.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    record = (ROOT / "benchmarks" / "records" / "test_suite.txt").read_text()
    assert script.section(record) in (ROOT / "BENCHMARKS.md").read_text()
    values, slowest = script.parse(record)
    assert " passed" in values["pytest_closing_line"]
    assert " failed" not in values["pytest_closing_line"]
    assert len(slowest) == 10
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert f"{values['pytest_cpu_seconds']} CPU-seconds from a fresh clone" in readme
    assert f"its wall time there, {values['pytest_seconds']} s," in readme


def test_every_included_generated_file_is_quoted_as_it_is():
    """The include blocks of the hand-written pages (tether.analysis.markdown) hold their
    files' text: rewrite them with python -m tether.analysis.markdown PAGE."""
    from tether.analysis.markdown import include_files, included

    pages = [ROOT / "README.md", ROOT / "BENCHMARKS.md", ROOT / "config" / "README.md",
             *sorted((ROOT / "docs").glob("*.md"))]
    stale = [f"{page.relative_to(ROOT)}: {path}" for page in pages
             for path, text in included(page.read_text())
             if include_files(f"<!-- include {path} -->\n{text}"
                              "<!-- end of the included file -->", ROOT)
             != f"<!-- include {path} -->\n{text}<!-- end of the included file -->"]
    assert not stale, f"rerun python -m tether.analysis.markdown on: {stale}"


def test_readme_results_table_quotes_the_committed_table():
    table = pd.read_csv(FULL / "tables" / "stationary.csv")
    tethered = table[table.has_tether.astype(bool)]
    readme = " ".join((ROOT / "README.md").read_text().split())
    g2 = 2 * tethered.daughter_radius_pole ** 2 * tethered.daughter_tension
    assert (f"2 R2^2 gamma2 (rear-pole R2) in [{g2.min():.2f}, {g2.max():.2f}]: negative in "
            f"{int((g2 < 0).sum())} of {len(tethered)} states") in readme
    assert (f"L/(2r) up to {tethered.aspect_ratio.max():.0f}, r down to "
            f"{tethered.tether_radius.min():.4f}") in readme
    assert (f"every chain (Delta {table.delta.min():g}-{table.delta.max():g}, Bo "
            f"{table.bo.min():g}-{table.bo.max():g})") in readme
    assert (f"the {len(table)} stationary states of {table.delta.nunique()} continuation "
            "chains") in readme


def fig1_row(status, spectra):
    """The README's Fig. 1 cell, from the run to rest's status and the stability study."""
    rows = {r["quantity"]: r for r in status["end_state"]}
    shape = max(rows[k]["relative_difference"]
                for k in ("tether_radius", "tether_length", "daughter_radius"))
    case = next(c for c in spectra["cases"]
                if (c["delta"], c["bo"]) == (status["delta"], status["bo"]))
    verdict = "converged" if case["convergence"]["converged"] else "not converged"
    passes = ("passes the stationarity test" if status["stationary"] else
              "has not passed the stationarity test")
    return (f"the tether forms by t ~ 0.1; on the collocation panels the run from the "
            f"prolate shape {passes} at t = {status['final_time']:.4g} after "
            f"{status['steps']} steps, its U within "
            f"{rows['velocity']['relative_difference']:.1e} of tether steady's and r, L, R2 "
            f"within {shape:.1e}; it closes in with an e-folding time of "
            f"{status['closing_in']['velocity_gap_efold']:.4g}, the slowest mode of the "
            f"linearisation has -1/lambda = {-1.0 / case['slowest'][0]:.4g} ({verdict} to "
            f"1 % over {len(case['rows'])} resolutions)")


def test_readme_fig1_row_quotes_the_run_to_rest_and_the_stability_study():
    status = json.loads((FULL / "evolve" / "fig1_rest_status.json").read_text())
    spectra = json.loads((FULL / "stability" / "spectra.json").read_text())
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert fig1_row(status, spectra) in readme, fig1_row(status, spectra)


def test_the_run_to_rest_cost_is_the_committed_record():
    record = pd.read_csv(ROOT / "benchmarks" / "records" / "evolve_fig1_rest.tsv", sep="\t")
    wall = f"{record.s.iloc[0]:,.0f} s"
    readme = " ".join((ROOT / "README.md").read_text().split())
    benchmarks = " ".join((ROOT / "BENCHMARKS.md").read_text().split())
    assert f"({wall} on one core," in readme
    assert (f"{wall} wall and {record.cpu_time.iloc[0]:,.0f} CPU-seconds on one core"
            in benchmarks)


def test_the_fig1_grid_run_cost_is_the_committed_record():
    record = pd.read_csv(ROOT / "benchmarks" / "records" / "evolve_fig1.tsv", sep="\t")
    benchmarks = " ".join((ROOT / "BENCHMARKS.md").read_text().split())
    assert (f"{record.s.iloc[0]:.0f} s wall and {record.cpu_time.iloc[0]:.0f} CPU-seconds "
            "with ROS34PW2") in benchmarks
    assert f"now {record.cpu_time.iloc[0]:.0f} s, 4b" in benchmarks


def test_the_fresh_clone_times_are_the_committed_record():
    values = dict(line.split() for line in
                  (ROOT / "benchmarks" / "records" / "fresh_clone.txt").read_text().splitlines()
                  if line and not line.startswith(("#", " ", "(")))
    readme = " ".join((ROOT / "README.md").read_text().split())
    benchmarks = " ".join((ROOT / "BENCHMARKS.md").read_text().split())
    pip, run = int(values["pip_install_seconds"]), int(values["snakemake_cores_2_seconds"])
    assert f"`pip install` {pip} s and `snakemake --cores 2` {run:,} s" in readme
    assert (f"({values['snakemake_jobs']} jobs) | {run:,} s wall, after {pip} s of "
            "`pip install`") in benchmarks
