"""tether.analysis.doc_tables: the tables of the lambda fit that docs/lambda.md includes, and
that the committed pages are those of the committed fit."""
import json
import subprocess
import sys

import pytest

from tether.analysis import doc_tables as dt
from tether.analysis.fit import DAUGHTERS, LENGTHS
from workflow_helpers import ROOT

FIT = ROOT / "data" / "full" / "fit" / "lambda.json"


@pytest.mark.parametrize("name", sorted(dt.RENDERERS))
def test_committed_page_is_the_rendering_of_the_committed_fit(name, monkeypatch):
    monkeypatch.chdir(ROOT)
    page = FIT.with_name(f"{name}.md")
    assert page.read_text() == dt.render(name, "data/full/fit/lambda.json"), (
        f"python -m tether.analysis.doc_tables {name} {page.relative_to(ROOT)} "
        "data/full/fit/lambda.json")


def fake_fit():
    """A fit whose every value is distinct, so that a cell read from the wrong entry shows."""
    def entry(k):
        return dict(value=0.5 + k / 100, ci_low=0.4 + k / 100, ci_high=0.6 + k / 100, n=10 + k)
    keys = [f"{L}|{R2}" for L in LENGTHS for R2 in DAUGHTERS]
    return {"paper_lambda": 0.684,
            "fits": {s: {key: entry(k + 20 * j) for k, key in enumerate(keys)}
                     for j, s in enumerate(("all", "paper_range"))},
            "by_delta": {"all": {keys[0]: {"1": entry(1), "0.5": entry(2), "1.25": entry(3)}}}}


def test_definitions_table_reads_each_cell_from_its_fit():
    lines = dt.lambda_definitions(fake_fit())
    assert lines[0] == "| L | R2 | all states | paper's range |"
    assert len(lines) == 2 + len(LENGTHS) * len(DAUGHTERS)
    # the chosen pair first and in bold; row k: all states entry k, paper's range k + 20
    assert lines[2] == ("| **model: (z_max - z_min) - 2R - 2R2** | **rear-pole curvature** | "
                        "0.500 [0.400, 0.600] (10) | 0.700 [0.600, 0.800] (30) |")
    assert lines[5] == ("| neck to flare, axial | equatorial | 0.530 [0.430, 0.630] (13) | "
                        "0.730 [0.630, 0.830] (33) |")


def test_headline_and_by_delta_tables():
    fit = fake_fit()
    assert dt.lambda_headline(fit)[2:] == [
        "| this work (model length, rear-pole R2) | 0.500 | [0.400, 0.600] | 10 |",
        f"| paper | 0.684 | - | {dt.PAPER_N_STATES} |"]
    # columns in increasing Delta, printed as %g
    assert dt.lambda_by_delta(fit) == [
        "| Delta | 0.5 | 1 | 1.25 |", "|---|---|---|---|",
        "| lambda | 0.520 | 0.510 | 0.530 |",
        "| 95 % interval | [0.42, 0.62] | [0.41, 0.61] | [0.43, 0.63] |",
        "| states | 12 | 11 | 13 |"]


def test_cli_writes_the_page_and_refuses_bad_input(tmp_path):
    out = tmp_path / "page.md"

    def run(*args):
        return subprocess.run([sys.executable, "-m", "tether.analysis.doc_tables", *args],
                              capture_output=True, text=True)
    assert run("lambda_headline", str(out), str(FIT)).returncode == 0
    assert "| this work (model length, rear-pole R2) |" in out.read_text()
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"fits": {}}))
    for args, word in ((("lambda_nothing", str(tmp_path / "a.md"), str(FIT)), "name"),
                       (("lambda_headline", str(tmp_path / "b.md"), str(tmp_path / "no.json")),
                        "fit"),
                       (("lambda_headline", str(tmp_path / "c.md"), str(bad)), "fit")):
        p = run(*args)
        assert p.returncode == 2 and word in p.stderr and "Traceback" not in p.stderr, p.stderr
        assert not (tmp_path / args[1]).exists()
