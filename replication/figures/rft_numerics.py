"""The RFT scheme's numerics: convergence in step and element length, error against run time,
and a stability sweep over the dimensionless inputs.

Reads ``rft_convergence.nc`` and ``rft_stability.nc`` (made with Fig. 4's datasets by
:mod:`replication.runs.table1_rft`); draws nothing and runs nothing.  The tables and the
sweep's findings are :mod:`replication.report.rft_tables`'.  Reproduce:
``python -m replication figure 4``.
"""
from __future__ import annotations

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.report.rft_tables import convergence_lines, stability_lines

FILES = ("rft_convergence.nc", "rft_stability.nc")


def datasets(ctx) -> list:
    """The datasets this section reads, as Fig. 4's step made them (nothing is produced here)."""
    return [ctx.data_dir / f for f in FILES if (ctx.data_dir / f).is_file()]


def plot(ctx) -> Section:
    """The section: the convergence tables, then the stability sweep."""
    lines = []
    try:
        lines += ["Dataset `data/rft_convergence.nc`.", ""]
        lines += convergence_lines(read_dataset(ctx.data_dir / "rft_convergence.nc"))
    except DatasetError as exc:
        lines += [f"Convergence study not available: {exc}", ""]
    try:
        lines += stability_lines(read_dataset(ctx.data_dir / "rft_stability.nc"))
    except DatasetError as exc:
        lines += [f"Stability sweep not available: {exc}", ""]
    return Section("", "\n".join(lines))
