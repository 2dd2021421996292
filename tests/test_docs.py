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
