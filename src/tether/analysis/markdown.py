"""Markdown tables of the generated reports (benchmark summaries, the write-up, the docs'
generated blocks): one writer, so that every table has the same form.

A table is a list of lines: ``| title | ... |``, the rule ``|---|...|`` and one line per
row, ``| cell | ... |``; the caller joins them with the rest of its page.
"""
import math

__all__ = ["finite", "markdown_table"]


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
