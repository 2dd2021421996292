"""Markdown tables of the generated reports (benchmark summaries, the write-up, the docs'
generated blocks): one writer, so that every table has the same form.

A table is a list of lines: ``| title | ... |``, the rule ``|---|...|`` and one line per
row, ``| cell | ... |``; the caller joins them with the rest of its page.

Hand-written pages (README.md, docs/, BENCHMARKS.md) quote a generated Markdown file of a
run verbatim between two marker lines,

    <!-- include data/full/stability/spectra.md -->
    ...the file's text...
    <!-- end of the included file -->

so that its numbers have one source: ``python -m tether.analysis.markdown PAGE ...``
rewrites the blocks from the files (paths relative to the repository root, the working
directory), and tests/test_docs.py checks that every block is its file's text.
"""
import argparse
import math
import re
from pathlib import Path

from ..atomic import atomic_output

__all__ = ["finite", "included", "include_files", "markdown_table"]

#: an included file's block: its begin line (group 1, the path), text (group 2), end line
INCLUDE = re.compile(r"^<!-- include (\S+) -->\n(.*?)^<!-- end of the included file -->$",
                     re.S | re.M)


def finite(spec, missing="-"):
    """A cell format: ``format(value, spec)``, or ``missing`` for a value that is None,
    NaN or infinite."""
    def cell(value):
        if value is None or not math.isfinite(value):
            return missing
        return format(value, spec)
    return cell


def _formatter(fmt):
    if fmt is None:
        return str
    if callable(fmt):
        return fmt
    return lambda value: format(value, fmt)


def _line(cells):
    return "| " + " | ".join(cells) + " |"


def markdown_table(header, rows, formats=None):
    """The lines of a Markdown table with the column titles ``header`` and ``rows``.

    ``rows``: sequences of cells, one per column.  ``formats``: one per column (None: every
    cell by ``str``), each a format specification for :func:`format` (``".1e"``), a callable
    that returns the cell's text, or None (``str``).  A ``|`` in a title or a cell is
    written ``\\|``, so that it cannot split the cell.  ValueError if ``formats`` or a row
    does not have one entry per column.
    """
    header = [str(h) for h in header]
    n = len(header)
    if not n:
        raise ValueError("header: a table needs at least one column")
    formats = [None] * n if formats is None else list(formats)
    if len(formats) != n:
        raise ValueError(f"formats: {len(formats)} entries for {n} columns")
    cell_text = [_formatter(f) for f in formats]
    lines = [_line(h.replace("|", "\\|") for h in header), "|" + "---|" * n]
    for k, row in enumerate(rows):
        row = list(row)
        if len(row) != n:
            raise ValueError(f"rows[{k}]: {len(row)} cells for {n} columns")
        lines.append(_line(text(v).replace("|", "\\|") for text, v in zip(cell_text, row)))
    return lines


def included(text):
    """[(path, the block's text)] of the include blocks of a page, in order."""
    return [(m.group(1), m.group(2)) for m in INCLUDE.finditer(text)]


def include_files(text, root="."):
    """The page ``text`` with every include block's text replaced by its file's
    (``root`` / path); FileNotFoundError names a missing file."""
    root = Path(root)

    def block(m):
        body = (root / m.group(1)).read_text()
        end = "" if body.endswith("\n") else "\n"
        return (f"<!-- include {m.group(1)} -->\n{body}{end}"
                "<!-- end of the included file -->")
    return INCLUDE.sub(block, text)


def main(argv=None):
    p = argparse.ArgumentParser(description="Rewrite the include blocks of Markdown pages "
                                "from the generated files they quote.")
    p.add_argument("pages", nargs="+")
    a = p.parse_args(argv)
    for page in a.pages:
        text = Path(page).read_text()
        new = include_files(text)
        if new != text:
            with atomic_output(page) as tmp:
                Path(tmp).write_text(new)
            print(f"{page}: include blocks rewritten")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
