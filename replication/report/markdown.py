"""The one Markdown-table writer of the report.

The report's table builders (``replication.report.dem_pair``, ``dem_tables``,
``fidelity_tables``, ``rft_tables``, ``xi_tables``) take the numbers the analysis gave and format
each cell (they know the precision a number deserves); :func:`table` only lays the cells out, so
every table of ``figures/REPORT.md`` has the same shape.  No figure module writes a table rule
by hand (``tests/test_figure_shape.py``).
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
