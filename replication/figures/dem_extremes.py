"""The stiff and extreme DEM cases as a report table, from ``data/dem_extremes.nc``.

Reads the dataset made by :mod:`replication.runs.dem_extremes`; runs nothing.  One row per case
of ``replication.dem.extremes.CASES`` (:func:`replication.report.dem_tables.extremes_table`):
its inputs, how the run ended, whether it stayed finite, the energy check
(``replication.dem.energy``), the grains removed and the cost.
"""
from __future__ import annotations

from pathlib import Path

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem import extremes
from replication.report.dem_tables import extremes_table
from replication.runs.dem_extremes import FILENAME

DOCS = "docs/reading_the_report.md#stiff-and-extreme-cases"


def plot(ctx) -> Section:
    """The report section of the extreme cases (a table; no figure)."""
    try:
        ds = read_dataset(Path(ctx.data_dir) / FILENAME)
    except DatasetError as exc:
        return Section("", f"Not available: {exc}")
    lines = [f"Dataset `data/{FILENAME}`; reproduce: `python -m replication figure extremes`. "
             f"Each case runs {float(ds.attrs['duration_t_tilde']):g} units of sqrt(L/g) on a "
             f"{extremes.BED_LENGTH_L:g} x {extremes.BED_DEPTH_L:g} L fixed bed at the smoke tier's "
             "numerics unless the case sets them (see `replication.dem.extremes`). Energy check: "
             "grains' potential gain + wheel's energy gain - motor work must be <= 0; the cases "
             f"and the check: {DOCS}.", "", *extremes_table(ds)]
    return Section("", "\n".join(lines))
