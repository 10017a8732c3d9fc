"""The one Markdown-table writer of the report.

A figure module computes its numbers and formats each cell (it knows the precision a number
deserves); :func:`table` only lays the cells out, so every table of ``figures/REPORT.md`` has
the same shape.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence


def _cell(value) -> str:
    text = value if isinstance(value, str) else f"{value}"
    return text.replace("|", "\\|").replace("\n", " ")


def table(header: Sequence[str], rows: Iterable[Sequence]) -> list[str]:
    """The lines of a GitHub Markdown table: ``header``, the rule, one line per row.

    Parameters
    ----------
    header : sequence of str
        The column titles.
    rows : iterable of sequences
        One sequence of cells per row, as many as the header has columns; a cell that is not a
        string is written with ``format(value)``; ``|`` in a cell is escaped.

    Raises
    ------
    ValueError
        A row whose length differs from the header's (the row is named by its index).
    """
    header = [_cell(h) for h in header]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for i, row in enumerate(rows):
        cells = [_cell(c) for c in row]
        if len(cells) != len(header):
            raise ValueError(f"row {i}: {len(cells)} cells for {len(header)} columns "
                             f"({header}); give one cell per column")
        lines.append("| " + " | ".join(cells) + " |")
    return lines
