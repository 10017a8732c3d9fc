"""The stiff and extreme DEM cases as a report table, from ``data/dem_extremes.nc``.

Reads the dataset made by :mod:`replication.runs.dem_extremes`; runs nothing.  One row per case
of ``replication.dem.extremes.CASES``: its inputs, how the run ended, whether it stayed finite,
the energy check (``replication.dem.energy``), the grains removed and the cost.
"""
from __future__ import annotations

from pathlib import Path

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem import extremes
from replication.runs.dem_extremes import FILENAME


def plot(ctx) -> Section:
    """The report section of the extreme cases (a table; no figure)."""
    try:
        ds = read_dataset(Path(ctx.data_dir) / FILENAME)
    except DatasetError as exc:
        return Section("", f"Not available: {exc}")
    lines = [f"Dataset `data/{FILENAME}`; reproduce: `python -m replication figure extremes`. "
             f"Each case runs {float(ds.attrs['duration_t_tilde']):g} units of sqrt(L/g) on a "
             f"{extremes.BED_LENGTH_L:g} x {extremes.BED_DEPTH_L:g} L fixed bed at the smoke tier's "
             "numerics unless the case sets them (see `replication.dem.extremes`); the step follows "
             "the spec's rule. Energy check: grains' potential gain + wheel's energy gain - motor "
             "work must be <= 0 (a necessary condition; the grains' final kinetic energy is not "
             "recorded).", "",
             "| case | f | g [m/s^2] | M [kg] | omega [rad/s] | dt [s] | ended by | finite | motor work [J] "
             "| excess / work | removed grains | wall [min] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in ds["case"].values:
        s = ds.sel(case=c)
        w = float(s["motor_work"])
        lines.append(f"| {c} | {float(s['stiffness_factor']):g} | {float(s['g']):g} | "
                     f"{float(s['M']):.3g} | {float(s['omega']):.3g} | {float(s['dt']):.3g} | "
                     f"{str(s['stop_reason'].values)} | {'yes' if int(s['finite']) else 'NO'} | "
                     f"{w:.3g} | {float(s['energy_excess']) / w:+.3f} | "
                     f"{int(s['removed_grains'])} | {float(s['run_wall_time']) / 60:.1f} |")
    return Section("", "\n".join(lines))
