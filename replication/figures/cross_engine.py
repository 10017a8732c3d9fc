"""LAMMPS against YADE from one bed, beside the seed noise (``data/dem_cross_engine_*.nc``).

Reads the datasets of :mod:`replication.runs.dem_cross_engine`; runs nothing.  Draws
``figures/dem_cross_engine.png`` (P~ and V~ of each case and size, both engines and the other
seed); the engine difference, the seed noise and the speeds are
:mod:`replication.dem.engine_compare`'s, their tables :mod:`replication.report.dem_tables`'.
"""
from __future__ import annotations

from pathlib import Path

import xarray as xr
from matplotlib.figure import Figure

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem.engine_compare import curve, differences, speeds
from replication.dem.fidelity_error import QUANTITIES
from replication.report.dem_tables import engines_table, speeds_table

#: The datasets this figure reads (``replication.runs.dem_cross_engine.DATASETS``).
DATASETS = ("dem_cross_engine_walking.nc", "dem_cross_engine_trudging.nc",
            "dem_cross_engine_paper.nc")

COMMAND = "python -m replication figure engines"
DOCS = "docs/reading_the_report.md#lammps-against-yade"
STYLE = {"lammps": ("C0", "-", 1.4), "yade": ("C3", "--", 1.4), "lammps_seed2": ("0.5", "-", 0.8)}


def draw(ds, path) -> None:
    """P~ and V~ against t~ of every run: a row per case, a column per size and quantity."""
    cases = list(ds["case"].values)
    fig = Figure(figsize=(11, 2.6 * len(cases)), layout="constrained")
    axes = fig.subplots(len(cases), 2 * len(ds["size"]), squeeze=False)
    for i, case in enumerate(cases):
        for j, (size, q) in enumerate((s, q) for s in ds["size"].values for q in QUANTITIES):
            ax = axes[i, j]
            for run in ds["run"].values:
                t, y = curve(ds, case, run, size, q)
                color, ls, lw = STYLE[run]
                ax.plot(t, y, color=color, ls=ls, lw=lw, label=run.replace("_", " "))
            ax.set_title(f"{case}, {size}", fontsize=9)
            ax.set_xlabel("t~")
            ax.set_ylabel(q.replace("_tilde", "~"))
    axes[0, 0].legend(fontsize=7)
    fig.savefig(path, dpi=110)


def plot(ctx) -> Section:
    """Draw ``figures/dem_cross_engine.png`` and return the report section."""
    found, missing = [], []
    for name in DATASETS:
        try:
            found.append(read_dataset(Path(ctx.data_dir) / name))
        except DatasetError as exc:
            missing.append(f"`data/{name}`: not available ({exc.reason})")
    if not found:
        return Section("", "Not available: " + "; ".join(missing) +
                       f". Reproduce: `{COMMAND}`.")
    ds = xr.concat(found, dim="case", join="outer") if len(found) > 1 else found[0]
    out = Path(ctx.fig_dir) / "dem_cross_engine.png"
    draw(ds, out)
    lines = [
        f"Datasets `data/dem_cross_engine_*.nc`; reproduce: `{COMMAND}`. Engine difference: YADE "
        "against LAMMPS on the same bed; seed noise: LAMMPS on the next seed's bed against "
        f"LAMMPS; the runs and the measures: {DOCS}.",
        *(["", "Missing: " + "; ".join(missing) + "."] if missing else []), "",
        *engines_table(differences(ds)),
        "", "Speed as the runs ran (particle-steps per second of one process; the cores "
        "were shared, so `nox -s bench` gives the side-by-side ratio):", "",
        *speeds_table(speeds(ds))]
    return Section("", "\n".join(lines), figures=[out])
