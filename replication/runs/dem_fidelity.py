"""The DEM fidelity ladder as one dataset, ``data/dem_fidelity.nc``.

``produce(ctx)`` runs (or reuses) every rung of ``replication.dem.fidelity.LADDER`` for walking
and trudging, both sizes, and writes their series along dimensions ``rung``, ``mode``, ``size``
and ``sample``, with each run's wall time, grains and steps (the cost axis of the error-against-
run-time figure).  The runs are long (the ``f=1 (paper)`` rung costs about 11 min of one core per run
here); launch them in the background with ``replication fidelity run`` and this step then only
assembles.

Reproduce: ``python -m replication figure fidelity``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from replication.datasets import (
    DatasetError,
    read_dataset,
    reuse_costly,
    spec_hash,
    spec_of,
    write_dataset,
)
from replication.dem import fidelity, runner
from replication.dem.assemble import dimensionless_series, load_result
from replication.dem.yade_env import find_yade, yade_version
from replication.vocabulary import SIZES

FILENAME = "dem_fidelity.nc"


def dataset_path(data_dir: Path) -> Path:
    return Path(data_dir) / FILENAME


def study_spec(tables) -> dict:
    """The dataset's spec: every run's spec and the scene code that runs them."""
    ladder = list(fidelity.ladder_specs(tables))
    return {"kind": "dem_fidelity",
            "runs": {f"{r.name}|{m}|{s}": spec.to_json() for r, m, s, spec in ladder},
            "code": runner.code_of(spec for *_, spec in ladder)}


def assemble(tables, result_paths: dict, previous: xr.Dataset | None = None,
             reuse=frozenset()) -> xr.Dataset:
    """Dataset from ``{(rung name, mode, size): result.npz}`` of every run of the ladder.

    A run without a result (path ``None``) is NaN, unless its key is in ``reuse``: its series
    and scalars are then taken from ``previous``, an earlier ``dem_fidelity.nc`` that holds the
    same run (``reusable_runs``)."""
    rungs = [r.name for r in fidelity.LADDER]
    modes = list(fidelity.STUDY_MODES)
    shape = (len(rungs), len(modes), len(SIZES))
    res = {}
    n_samples = 0
    for key, path in result_paths.items():
        if path is None:  # the run did not finish (its bed did not settle): NaN in the dataset
            continue
        res[key] = load_result(Path(path))
        n_samples = max(n_samples, len(res[key]["t"]))
    reuse = {k for k in reuse if result_paths.get(k) is None}
    if reuse:  # a run reused from the earlier dataset keeps its whole series
        n_samples = max(n_samples, previous.sizes["sample"])
    series = {k: np.full(shape + (n_samples,), np.nan)
              for k in ("t_tilde", "P_tilde", "V_tilde", "x_over_L", "z_over_L")}
    scalars = {k: np.full(shape, np.nan) for k in
               ("run_wall_time", "n_grains", "n_steps", "dt", "removed_grains", "g", "L", "M",
                "omega")}
    for i, r in enumerate(fidelity.LADDER):
        for j, m in enumerate(modes):
            if m not in r.modes:
                continue
            specs = fidelity.rung_specs(tables, m, r)
            for k, s in enumerate(SIZES):
                if (r.name, m, s) in reuse:
                    old = previous.sel(rung=r.name, mode=m, size=s)
                    for name in series:
                        v = old[name].values
                        series[name][i, j, k, :len(v)] = v
                    for name in scalars:
                        scalars[name][i, j, k] = float(old[name])
                    continue
                if (r.name, m, s) not in res:
                    continue
                spec, out = specs[s], res[(r.name, m, s)]
                g, L, M = spec.bed.g, spec.bed.L, spec.M
                n = len(out["t"])
                for name, v in dimensionless_series(out, g, L, M).items():
                    series[name][i, j, k, :n] = v
                series["x_over_L"][i, j, k, :n] = out["x"] / L
                series["z_over_L"][i, j, k, :n] = out["z"] / L
                meta = out["meta"]
                scalars["run_wall_time"][i, j, k] = meta["wall_time_s"]
                scalars["n_grains"][i, j, k] = meta["n_grains_end"]
                scalars["n_steps"][i, j, k] = spec.n_steps
                scalars["dt"][i, j, k] = meta["dt"]
                scalars["removed_grains"][i, j, k] = meta["removed_grains"]
                for name, v in (("g", g), ("L", L), ("M", M), ("omega", spec.omega)):
                    scalars[name][i, j, k] = v
    dims = ("rung", "mode", "size")
    units = {"t_tilde": "1", "P_tilde": "1", "V_tilde": "1", "x_over_L": "1", "z_over_L": "1",
             "run_wall_time": "s", "n_grains": "1", "n_steps": "1", "dt": "s",
             "removed_grains": "1", "g": "m s-2", "L": "m", "M": "kg", "omega": "rad s-1"}
    long = {"t_tilde": "t sqrt(g/L)", "P_tilde": "P / (M g sqrt(L g)), mean over the interval",
            "V_tilde": "V_mean / sqrt(L g)", "run_wall_time": "wall time of the run, one core",
            "n_grains": "grains in the scene at the end of the run"}
    data = {k: (dims + ("sample",), v, {"units": units[k], "long_name": long.get(k, k)})
            for k, v in series.items()}
    data.update({k: (dims, v, {"units": units[k], "long_name": long.get(k, k)})
                 for k, v in scalars.items()})
    lad = fidelity.LADDER
    coords = {
        "rung": ("rung", rungs, {"units": "1", "long_name": "numerical variant"}),
        "mode": ("mode", modes, {"units": "1"}),
        "size": ("size", list(SIZES), {"units": "1"}),
        "group": ("rung", [r.group for r in lad], {"units": "1", "long_name": "what the rung varies"}),
        "stiffness_factor": ("rung", [r.stiffness_factor for r in lad],
                             {"units": "1", "long_name": "k used / k paper"}),
        "dt_factor": ("rung", [r.dt_factor for r in lad],
                      {"units": "1", "long_name": "dt / sqrt(m_min / k used)"}),
        "bed_depth_L": ("rung", [r.bed_depth_L for r in lad], {"units": "1"}),
        "bed_length_L": ("rung", [r.bed_length_L for r in lad], {"units": "1"}),
        "window_behind_L": ("rung", [np.nan if r.window is None else r.window.behind_L
                                     for r in lad], {"units": "1", "long_name": "NaN: fixed bed"}),
        "window_ahead_L": ("rung", [np.nan if r.window is None else r.window.ahead_L
                                    for r in lad], {"units": "1", "long_name": "NaN: fixed bed"}),
        "seed": ("rung", [r.seed for r in lad], {"units": "1"}),
        "stiffened_from": ("rung", [np.nan if r.stiffened_from is None else r.stiffened_from
                                    for r in lad],
                           {"units": "1", "long_name": "f the bed settled at before it was "
                                                       "stiffened (NaN: settled at its own f)"}),
        "duration_t_tilde": ("rung", [r.duration_t_tilde for r in lad],
                             {"units": "1", "long_name": "run length in t sqrt(g/L)"}),
        "rest_hold": ("rung", [np.nan if r.rest_hold is None else r.rest_hold for r in lad],
                      {"units": "1", "long_name": "time the bed was held at rest before the run, "
                                                  "in sqrt(2 r_min / g) (NaN: as built)"}),
    }
    ds = xr.Dataset(data, coords=coords)
    missing = sorted("|".join(k) for k, p in result_paths.items() if p is None and k not in reuse)
    kept = sorted("|".join(k) for k in reuse)
    if kept:  # write_finished's log line reads this attribute
        ds.attrs["runs_from_previous_dataset"] = (
            f"{'; '.join(kept)} (from the dataset of commit "
            f"{previous.attrs.get('git_commit', '?')}; their raw results were not in the cache)")
    ds.attrs.update({"missing_runs": "; ".join(missing) if missing else "none",
                     "reference_rung": fidelity.REFERENCE,
                     "study_duration_t_tilde": fidelity.STUDY_DURATION_T_TILDE,
                     "base_tier": fidelity.BASE_TIER})
    return ds


def _result_paths(tables, data_dir: Path) -> dict:
    return {(r.name, m, s): runner.cache_dir(data_dir, spec.scene_kind, spec.to_json()) / "result.npz"
            for r, m, s, spec in fidelity.ladder_specs(tables)}


def produce(ctx) -> list[Path]:
    """Run (or reuse) the ladder and write ``data/dem_fidelity.nc``."""
    path = dataset_path(ctx.data_dir)
    spec = study_spec(ctx.tables)
    if reuse_costly(path, spec, force=ctx.force, log=ctx.log):
        return [path]
    reusable = (None, set()) if ctx.force else reusable_runs(ctx.tables, path)
    todo = [(r, m, s) for r, m, s in fidelity.study_runs(ctx.tables)
            if (r.name, m, s.size) not in reusable[1]]
    try:
        runner.run_all([s for _, _, s in todo], ctx.data_dir, executor=ctx.executor,
                       force=ctx.force, log=ctx.log, progress=ctx.progress)
    except runner.SceneFailed as exc:  # keep what finished; the dataset names what did not
        ctx.log(f"some fidelity runs did not finish; assembling the others: {exc}")
    return [write_finished(ctx.tables, ctx.data_dir, log=ctx.log, reusable=reusable)]


def reusable_runs(tables, path: Path) -> tuple[xr.Dataset | None, set]:
    """(the dataset at ``path``, the (rung, mode, size) keys of the runs it holds that the
    ladder still asks for): the same run spec, not among its missing runs, and the scripts
    these runs use unchanged (their fingerprint equal to the one the dataset was made with).

    The raw results live in the cache, which a fresh clone lacks; this lets a changed or added
    rung rerun alone while the others come from the committed dataset."""
    try:
        previous = read_dataset(path)
    except DatasetError:
        return None, set()
    before = spec_of(previous)
    missing = set(previous.attrs.get("missing_runs", "none").split("; "))
    rungs = set(previous["rung"].values)
    same = {}
    for r, m, s, run in fidelity.ladder_specs(tables):
        key = f"{r.name}|{m}|{s}"
        old = before.get("runs", {}).get(key)
        if old is not None and r.name in rungs and spec_hash(old) == spec_hash(run.to_json()):
            same[(r.name, m, s)] = run
    if not same or runner.code_of(same.values()) != before.get("code"):
        return previous, set()
    return previous, {k for k in same if "|".join(k) not in missing}


def write_finished(tables, data_dir: Path, log=print, reusable=None) -> Path:
    """Write ``data/dem_fidelity.nc`` from the runs that have finished, naming the others in
    its ``missing_runs`` (``replication fidelity assemble``: no run is started).

    A run whose result is not in the cache is taken from the dataset already there when that
    holds the same run (``reusable_runs``, or ``reusable``, its answer when the caller has it
    already); the dataset says which in ``runs_from_previous_dataset``."""
    path = dataset_path(data_dir)
    spec = study_spec(tables)
    paths = {k: (p if runner.result_problem(p) is None else None)
             for k, p in _result_paths(tables, data_dir).items()}
    previous, reuse = reusable_runs(tables, path) if reusable is None else reusable
    ds = assemble(tables, paths, previous, reuse)
    if "runs_from_previous_dataset" in ds.attrs:
        log(f"fidelity runs taken from the existing {path.name} (the same spec; not in the "
            f"cache): {ds.attrs['runs_from_previous_dataset']}")
    wall = float(np.nansum(ds["run_wall_time"].values))
    write_dataset(ds, path, title="DEM bar wheel: error against run time (fidelity ladder)",
                  source=yade_version(find_yade(log=log)) + " via yade_scripts/bar_wheel.py",
                  spec=spec, wall_time_s=wall)
    log(f"computed {path}")
    return path


def plan_lines(tables, rungs=fidelity.LADDER) -> list[str]:
    """One line per run of ``rungs``, most expensive first: its expected wall time."""
    return [f"{r.name:>26} {m:>8} {s.size:>5}: about {fidelity.cost(s) / 60:6.1f} min at 1.2e6 "
            f"particle-steps/s" for r, m, s in fidelity.study_runs(tables, rungs)]


def run_rungs(tables, data_dir: Path, rungs=fidelity.LADDER, *, executor=None, log=print,
              progress=True, checkpoint_wall_s=300.0) -> list[Path]:
    """Run (or reuse) every run of ``rungs``, most expensive first; the dataset is written by
    ``write_finished`` (or the pipeline step) afterwards."""
    return runner.run_all([s for _, _, s in fidelity.study_runs(tables, rungs)], data_dir,
                          executor=executor, log=log, progress=progress,
                          checkpoint_wall_s=checkpoint_wall_s)
