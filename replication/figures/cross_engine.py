"""LAMMPS against YADE from one bed, beside the seed noise (``data/dem_cross_engine_*.nc``).

Reads the dataset of :mod:`replication.runs.dem_cross_engine`; runs nothing.  Draws
``figures/dem_cross_engine.png`` (P~ and V~ of each case and size, both engines and the other
seed) and tabulates, per case, size and quantity, the engine difference and the seed noise in
the measures of ``replication.dem.fidelity_error.compare_series``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem.fidelity_error import QUANTITIES, compare_series

#: The datasets this figure reads (``replication.runs.dem_cross_engine.DATASETS``).
DATASETS = ("dem_cross_engine_walking.nc", "dem_cross_engine_trudging.nc",
            "dem_cross_engine_paper.nc")

COMMAND = "python -m replication figure engines"
STYLE = {"lammps": ("C0", "-", 1.4), "yade": ("C3", "--", 1.4), "lammps_seed2": ("0.5", "-", 0.8)}


def _curve(ds, case, run, size, q):
    sel = dict(case=case, run=run, size=size)
    t, y = ds["t_tilde"].sel(**sel).values, ds[q].sel(**sel).values
    ok = np.isfinite(t) & np.isfinite(y)
    return t[ok], y[ok]


def differences(ds) -> list[dict]:
    """One row per (case, size, quantity): the engine difference and the seed noise."""
    rows = []
    for case in ds["case"].values:
        for size in ds["size"].values:
            for q in QUANTITIES:
                ref = _curve(ds, case, "lammps", size, q)
                if len(ref[0]) < 2:
                    continue
                row = {"case": str(case), "size": str(size), "q": q}
                for name, other in (("engine", "yade"), ("noise", "lammps_seed2")):
                    t, y = _curve(ds, case, other, size, q)
                    row[name] = (compare_series(t, y, *ref, what=f"{case} {size} {other}")
                                 if len(t) >= 2 else None)
                rows.append(row)
    return rows


def speeds(ds) -> list[dict]:
    """Particle-steps per second of each engine's runs, as they ran (shared cores)."""
    out = []
    for case in ds["case"].values:
        for size in ds["size"].values:
            row = {"case": str(case), "size": str(size)}
            for run in ("lammps", "yade"):
                s = ds.sel(case=case, run=run, size=size)
                row[run] = float(s["n_grains"] * s["n_steps"] / s["run_wall_time"])
            out.append(row)
    return out


def _fmt(m):
    if m is None:
        return "n/a | n/a | n/a"
    return (f"{100 * m['mean_rel']:+.1f} % | {m['mean_over_rms']:+.3f} | "
            f"{m['curve_rms']:.3f}")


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
    cases = list(ds["case"].values)
    fig = Figure(figsize=(11, 2.6 * len(cases)), layout="constrained")
    axes = fig.subplots(len(cases), 2 * len(ds["size"]), squeeze=False)
    for i, case in enumerate(cases):
        for j, (size, q) in enumerate((s, q) for s in ds["size"].values for q in QUANTITIES):
            ax = axes[i, j]
            for run in ds["run"].values:
                t, y = _curve(ds, case, run, size, q)
                color, ls, lw = STYLE[run]
                ax.plot(t, y, color=color, ls=ls, lw=lw, label=run.replace("_", " "))
            ax.set_title(f"{case}, {size}", fontsize=9)
            ax.set_xlabel("t~")
            ax.set_ylabel(q.replace("_tilde", "~"))
    axes[0, 0].legend(fontsize=7)
    out = Path(ctx.fig_dir) / "dem_cross_engine.png"
    fig.savefig(out, dpi=110)
    lines = [
        f"Datasets `data/dem_cross_engine_*.nc`; reproduce: `{COMMAND}`. Each case runs its pair in LAMMPS "
        "on a LAMMPS bed, in YADE on the same bed read from its engine-neutral `bed.npz`, and "
        "in LAMMPS on a bed of the next seed. Engine difference: YADE against LAMMPS; seed "
        "noise: the other seed against LAMMPS; each as the relative difference of the window "
        "means, that difference over the reference curve's RMS, and the RMS of the curves' "
        "difference over that RMS. An engine difference below the noise is not resolved.",
        *(["", "Missing: " + "; ".join(missing) + "."] if missing else []), "",
        "| case | size | quantity | engine: mean | engine: mean / RMS | engine: curve | "
        "noise: mean | noise: mean / RMS | noise: curve |",
        "|---|---|---|---|---|---|---|---|---|"]
    for r in differences(ds):
        lines.append(f"| {r['case']} | {r['size']} | {r['q'].replace('_tilde', '~')} | "
                     f"{_fmt(r['engine'])} | {_fmt(r['noise'])} |")
    lines += ["", "Speed as the runs ran (particle-steps per second of one process; the cores "
              "were shared, so `nox -s bench` gives the side-by-side ratio):", "",
              "| case | size | LAMMPS | YADE | ratio |", "|---|---|---|---|---|"]
    for r in speeds(ds):
        lines.append(f"| {r['case']} | {r['size']} | {r['lammps']:.3g} | {r['yade']:.3g} | "
                     f"{r['lammps'] / r['yade']:.1f} |")
    return Section("", "\n".join(lines), figures=[out])
