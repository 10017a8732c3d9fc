"""Stiff and extreme DEM cases into ``data/dem_extremes.nc``.

Runs every case of ``replication.dem.extremes.DATASET_CASES`` for ``DURATION_T_TILDE`` units of sqrt(L/g)
(two at a time, reusing finished runs) and records, per case, how the run ended, whether every
series stayed finite, the energy check, the removed grains, the step and the cost.

Reproduce: ``python -m replication figure extremes`` (a few minutes of one core for the cheap
cases; the stiff case, f = 10, stiffens its bed first); its table in the report is drawn by
``replication.figures.dem_extremes``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from replication.datasets import code_fingerprint, reuse_costly, write_dataset
from replication.dem import energy, extremes, runner
from replication.dem.assemble import dimensionless_series, load_result
from replication.dem.yade_env import find_yade, yade_version

FILENAME = "dem_extremes.nc"
#: Length of each case's run [units of sqrt(L/g)].
DURATION_T_TILDE = 1.0


def specs(tables) -> dict:
    """``{case: WheelRunSpec}`` of the dataset's cases, ``DURATION_T_TILDE`` long."""
    return {c: extremes.case_spec(tables, c, DURATION_T_TILDE) for c in extremes.DATASET_CASES}


def dataset_spec(runs: dict) -> dict:
    """The dataset's spec: every case's run spec, the scene code that runs them and the code of
    the energy check that reduces them (``replication.dem.energy``)."""
    return {"kind": "dem_extremes", "runs": {c: s.to_json() for c, s in runs.items()},
            "code": {"scenes": runner.code_of(runs.values()),
                     "host": code_fingerprint(Path(energy.__file__))}}


def produce(ctx) -> list[Path]:
    """Run (or reuse) the extreme cases and write their dataset."""
    path = Path(ctx.data_dir) / FILENAME
    runs = specs(ctx.tables)
    spec = dataset_spec(runs)
    if reuse_costly(path, spec, force=ctx.force, log=ctx.log):
        return [path]
    paths = runner.run_all(list(runs.values()), ctx.data_dir, executor=ctx.executor, force=ctx.force,
                           log=ctx.log, progress=ctx.progress)
    cases = list(runs)
    results = [load_result(p) for p in paths]
    n = max(len(r["t"]) for r in results)
    series = {k: np.full((len(cases), n), np.nan) for k in ("t_tilde", "P_tilde", "V_tilde")}
    scal = {k: [] for k in ("motor_work", "energy_excess", "grain_potential_gain", "wheel_gain",
                            "removed_grains", "removed_fraction", "n_grains_end", "dt",
                            "stiffness_factor", "g", "L", "M", "omega", "run_wall_time")}
    stop, finite = [], []
    for i, (c, res) in enumerate(zip(cases, results, strict=True)):
        s = runs[c]
        g, L, M = s.bed.g, s.bed.L, s.M
        for name, v in dimensionless_series(res, g, L, M).items():
            series[name][i, :len(v)] = v
        bal = energy.energy_balance(s, res)
        meta = res["meta"]
        for key, v in (("motor_work", bal["work"]), ("energy_excess", bal["excess"]),
                       ("grain_potential_gain", bal["grain_potential_gain"]),
                       ("wheel_gain", bal["wheel_gain"]), ("removed_grains", meta["removed_grains"]),
                       ("removed_fraction", bal["removed_fraction"]),
                       ("n_grains_end", meta["n_grains_end"]), ("dt", meta["dt"]),
                       ("stiffness_factor", s.bed.contact.stiffness_factor), ("g", g), ("L", L),
                       ("M", M), ("omega", s.omega), ("run_wall_time", meta["wall_time_s"])):
            scal[key].append(float(v))
        stop.append(str(meta["stop_reason"]))
        finite.append(bal["finite"])
    units = {"motor_work": "J", "energy_excess": "J", "grain_potential_gain": "J", "wheel_gain": "J",
             "removed_grains": "1", "removed_fraction": "1", "n_grains_end": "1", "dt": "s",
             "stiffness_factor": "1", "g": "m s-2", "L": "m", "M": "kg", "omega": "rad s-1",
             "run_wall_time": "s"}
    data = {k: (("case", "sample"), v, {"units": "1"}) for k, v in series.items()}
    data.update({k: ("case", np.array(v), {"units": units[k]}) for k, v in scal.items()})
    data["energy_excess"][2]["long_name"] = "grain and wheel energy gain less the motor's work (<= 0)"
    data["stop_reason"] = ("case", np.array(stop), {"units": "1"})
    data["finite"] = ("case", np.array(finite, dtype=np.int8), {"units": "1", "long_name": "1: all finite"})
    ds = xr.Dataset(data, coords={"case": ("case", cases, {"units": "1"})})
    ds.attrs["duration_t_tilde"] = DURATION_T_TILDE
    write_dataset(ds, path, title="DEM bar wheel: stiff and extreme cases",
                  source=yade_version(find_yade(log=ctx.log)) + " via yade_scripts/bar_wheel.py",
                  spec=spec, wall_time_s=float(sum(scal["run_wall_time"])))
    ctx.log(f"computed {path}")
    return [path]

