"""The same DEM scenes in LAMMPS and YADE from one bed, beside the seed-to-seed noise.

Each case is a pair (small and big test) of a tier, run for a short window:

- ``quick walking``, ``quick trudging``: the quick tier's pairs over the fidelity ladder's
  window (``fidelity.STUDY_DURATION_T_TILDE``), at the tier's softened contacts, on beds held
  at rest (``HELD``: trudging's LAMMPS beds, like the tier's walking ones; a bed as built may
  flow undamped, docs/known_problems.md) — datasets ``dem_cross_engine_walking.nc``,
  ``dem_cross_engine_trudging.nc``;
- ``paper walking``: the paper tier's pair at f = 1 over t~ in [0, ``PAPER_WINDOW_T_TILDE``]
  (on the paper tier's own LAMMPS beds) — dataset ``dem_cross_engine_paper.nc``.

Per case and size three runs: LAMMPS on its bed of the tier's seed; YADE on the same bed read
from its engine-neutral ``bed.npz`` (``BedSpec.imported_from``: the same grains, walls and
velocities, neither engine keeping a tangential history at t = 0); LAMMPS on a bed of another
seed, for the noise.  The engine difference (LAMMPS against YADE) and the seed noise (seed 2
against seed 1, both LAMMPS) are measured alike (``fidelity_error.compare_series``): window
means relative and in units of the curve's RMS, and the RMS of the curves' difference.

Both engines sample the same: interval means ending at t = k dt_sample, k >= 1.

Reproduce: ``replication figure engines``.  Cost: the YADE runs dominate; a YADE run costs
(grains x steps) / its particle-steps per second, and the paper window's steps are
sqrt(1 / f) = 7 times the quick tier's per unit t~.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import xarray as xr

from replication.datasets import is_current, write_dataset
from replication.dem import runner, tiers
from replication.dem.assemble import dimensionless_series, load_result
from replication.dem.fidelity import STUDY_DURATION_T_TILDE
from replication.dem.specs import EngineOptions

#: The paper-stiffness case's window [units of sqrt(L/g)].
PAPER_WINDOW_T_TILDE = 1.0
#: Rest hold of the cases' beds [units of sqrt(2 r_min / g)] where their tier has none.
HELD = 5.0
#: The datasets, each a list of cases: (name, tier, mode, window [t~]).
DATASETS = {
    "dem_cross_engine_walking.nc": (("quick walking", "quick", "walking",
                                     STUDY_DURATION_T_TILDE),),
    "dem_cross_engine_trudging.nc": (("quick trudging", "quick", "trudging",
                                      STUDY_DURATION_T_TILDE),),
    "dem_cross_engine_paper.nc": (("paper walking", "paper", "walking", PAPER_WINDOW_T_TILDE),),
}
#: The runs of a case, by name: (the bed seed's offset from the tier's, whether the run is
#: YADE's on LAMMPS's bed read into YADE): LAMMPS, YADE on LAMMPS's bed, LAMMPS on a bed of
#: the next seed.
RUNS = {"lammps": (0, False), "yade": (0, True), "lammps_seed2": (1, False)}
QUANTITIES = ("P_tilde", "V_tilde")


def case_runs(tables, tier: str, mode: str, window: float) -> dict:
    """``{run: {size: WheelRunSpec}}`` of one case (see the module docstring); LAMMPS at the
    paper tier's release."""
    version = tables.modelling.dem_tiers["paper"].engine_version
    lammps = EngineOptions(name="lammps", version=version)
    t = tiers.tier_of(tables, tier, mode)
    hold = None if t.rest_hold else HELD
    out = {name: {} for name in RUNS}
    for name, (offset, imported) in RUNS.items():
        for size, r in tiers.run_specs(tables, mode, tier, seed=t.seeds[0] + offset,
                                       duration_t_tilde=window, rest_hold=hold).items():
            bed = dataclasses.replace(r.bed, engine=lammps)
            if imported:
                bed = dataclasses.replace(r.bed, engine=EngineOptions(), imported_from=lammps)
            out[name][size] = dataclasses.replace(r, bed=bed, frame_interval_t_tilde=None)
    return out


def all_runs(tables, filename: str) -> dict:
    """``{case: case_runs(...)}`` of every case of one dataset."""
    return {case: case_runs(tables, tier, mode, w) for case, tier, mode, w in DATASETS[filename]}


def spec_of(runs) -> dict:
    """The dataset's spec: every run's spec and the scene code that runs it."""
    flat = [r for c in runs.values() for by_size in c.values() for r in by_size.values()]
    return {"kind": "dem_cross_engine",
            "runs": {c: {n: {s: r.to_json() for s, r in by_size.items()}
                         for n, by_size in case.items()} for c, case in runs.items()},
            "code": runner.code_of(flat)}


def produce(ctx, datasets=None) -> list[Path]:
    """Run (or reuse) the cases of each of ``datasets`` and write it; its path each.

    Default: the quick cases, and the paper case too when ``ctx.tier`` is ``"paper"`` (its
    YADE runs at f = 1 cost hours, which a quick-tier ``figure all`` does not spend).
    """
    if datasets is None:
        datasets = [n for n in DATASETS if ctx.tier == "paper" or "paper" not in n]
    return [produce_one(ctx, name) for name in datasets]


def produce_one(ctx, filename: str) -> Path:
    """Run (or reuse) the cases of one dataset of ``DATASETS`` and write it."""
    path = Path(ctx.data_dir) / filename
    runs = all_runs(ctx.tables, filename)
    spec = spec_of(runs)
    if not ctx.force and is_current(path, spec):
        ctx.log(f"reused {path}")
        return path
    order = [(c, n, s) for c in runs for n in RUNS for s in tiers.SIZES]
    paths = runner.run_all([runs[c][n][s] for c, n, s in order], ctx.data_dir,
                           executor=ctx.executor, log=ctx.log, progress=ctx.progress)
    results = {key: load_result(p) for key, p in zip(order, paths, strict=True)}
    ds = assemble(runs, results, filename)
    wall = float(np.nansum(ds["run_wall_time"].values))
    write_dataset(ds, path, title="DEM bar wheel: LAMMPS against YADE from one bed",
                  source="LAMMPS via lammps_scripts/bar_wheel.py; YADE via "
                         "yade_scripts/bar_wheel.py on the LAMMPS bed (import_bed.py)",
                  spec=spec, wall_time_s=wall)
    ctx.log(f"computed {path}")
    return path


def assemble(runs: dict, results: dict, filename: str) -> xr.Dataset:
    """The dataset: (case, run, size, sample) curves of t~, P~, V~; per run its cost."""
    cases = list(runs)
    series = {}
    for key, res in results.items():
        c, n, s = key
        spec = runs[c][n][s]
        series[key] = dimensionless_series(res, spec.bed.g, spec.bed.L, spec.M)
    n = max(len(v["t_tilde"]) for v in series.values())
    shape = (len(cases), len(RUNS), len(tiers.SIZES))
    data = {q: np.full(shape + (n,), np.nan) for q in ("t_tilde",) + QUANTITIES}
    scal = {k: np.full(shape, np.nan) for k in ("run_wall_time", "n_grains", "n_steps",
                                                  "dt", "stiffness_factor")}
    for (c, nm, s), v in series.items():
        i, j, k = cases.index(c), list(RUNS).index(nm), tiers.SIZES.index(s)
        for q, arr in v.items():
            data[q][i, j, k, :len(arr)] = arr
        meta = results[(c, nm, s)]["meta"]
        spec = runs[c][nm][s]
        scal["run_wall_time"][i, j, k] = meta["wall_time_s"]
        scal["n_grains"][i, j, k] = meta["n_grains_end"]
        scal["n_steps"][i, j, k] = spec.n_steps
        scal["dt"][i, j, k] = meta["dt"]
        scal["stiffness_factor"][i, j, k] = spec.bed.contact.stiffness_factor
    dims = ("case", "run", "size", "sample")
    units = {"run_wall_time": "s", "n_grains": "1", "n_steps": "1", "dt": "s",
             "stiffness_factor": "1"}
    ds = xr.Dataset(
        {**{q: (dims, a, {"units": "1"}) for q, a in data.items() if q != "t_tilde"},
         **{k: (dims[:3], a, {"units": units[k]}) for k, a in scal.items()}},
        coords={"case": ("case", cases, {"units": "1"}), "run": ("run", list(RUNS), {"units": "1"}),
                "size": ("size", list(tiers.SIZES), {"units": "1"}),
                "t_tilde": (dims, data["t_tilde"], {"units": "1",
                                                   "long_name": "t sqrt(g/L)"})})
    ds["P_tilde"].attrs["long_name"] = "P / (M g sqrt(L g)), mean over the sample interval"
    ds["V_tilde"].attrs["long_name"] = "V_mean / sqrt(L g)"
    ds.attrs["window_t_tilde"] = ", ".join(f"{c}: {w:g}" for c, _, _, w in DATASETS[filename])
    return ds
