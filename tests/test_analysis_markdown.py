"""tether.analysis.markdown: the Markdown table writer of the generated reports."""
import math

import pytest

from tether.analysis.markdown import finite, markdown_table


def test_header_rule_and_rows():
    lines = markdown_table(["a", "b [s]"], [(1, "x"), (2.5, "y")])
    assert lines == ["| a | b [s] |", "|---|---|", "| 1 | x |", "| 2.5 | y |"]


def test_formats_by_specification_callable_or_none():
    lines = markdown_table(["n", "err", "ok"], [(3, 1.234e-5, True), (10, 0.5, False)],
                           formats=["d", ".1e", lambda v: "yes" if v else "NO"])
    assert lines[2:] == ["| 3 | 1.2e-05 | yes |", "| 10 | 5.0e-01 | NO |"]
    assert markdown_table(["x"], [(0.1,)], formats=[None])[2] == "| 0.1 |"


def test_no_rows_is_header_and_rule():
    assert markdown_table(["a", "b", "c"], []) == ["| a | b | c |", "|---|---|---|"]


def test_finite_writes_missing_values_as_a_dash():
    cell = finite(".3f")
    assert [cell(v) for v in (1 / 3, math.nan, math.inf, None)] == ["0.333", "-", "-", "-"]
    assert finite(".0f", missing="n/a")(float("nan")) == "n/a"
    assert markdown_table(["r"], [(math.nan,), (0.01,)], formats=[finite(".4f")])[2:] == \
        ["| - |", "| 0.0100 |"]


def test_a_pipe_cannot_split_a_cell():
    lines = markdown_table(["a|b"], [("x | y",)])
    assert lines == ["| a\\|b |", "|---|", "| x \\| y |"]
    # every line has as many unescaped separators as the header
    assert len({line.replace("\\|", "").count("|") for line in lines}) == 1


@pytest.mark.parametrize("header, rows, formats, word", [
    (["a", "b"], [(1,)], None, "rows[0]: 1 cells for 2 columns"),
    (["a", "b"], [(1, 2), (1, 2, 3)], None, "rows[1]: 3 cells for 2 columns"),
    (["a", "b"], [], [".1f"], "formats: 1 entries for 2 columns"),
    ([], [], None, "at least one column"),
])
def test_a_ragged_table_is_refused(header, rows, formats, word):
    with pytest.raises(ValueError, match=word.replace("[", r"\[").replace("]", r"\]")):
        markdown_table(header, rows, formats)


def test_include_blocks_are_rewritten_from_their_files(tmp_path):
    from tether.analysis.markdown import include_files, included
    (tmp_path / "gen.md").write_text("| a |\n|---|\n| 1 |\n")
    page = ("intro\n<!-- include gen.md -->\nstale\n<!-- end of the included file -->\n"
            "outro\n")
    new = include_files(page, tmp_path)
    assert new == ("intro\n<!-- include gen.md -->\n| a |\n|---|\n| 1 |\n"
                   "<!-- end of the included file -->\noutro\n")
    assert included(new) == [("gen.md", "| a |\n|---|\n| 1 |\n")]
    assert include_files(new, tmp_path) == new
    with pytest.raises(FileNotFoundError):
        include_files(page.replace("gen.md", "missing.md"), tmp_path)
