"""A pair's test that a committed dataset already holds, taken from it instead of run again.

Two kinds of dataset hold tests: a pair's (``data/dem_*.nc``), and a test finished before its
pair (``data/dem_tests/dem_<mode>_<size>_<key>.nc``, :func:`write_test`).  The second kind
keeps a session's compute when the session ends between a pair's two tests and the run cache
does not survive: commit the file, and the next launch takes the test from it and runs only the
other one.  The pair's dataset, once written, holds the test, and the file is removed
(:func:`drop_tests`).

Variants share tests with the pairs already committed: the exact twin's and the law-similar
pair's small test is the tier's own small test on the same seed.  Run again, such a test costs
hours at the paper tier and is a new realisation, not the same trajectory (a LAMMPS run is
reproducible bit for bit only up to its first checkpoint, which splits it at a wall-clock-chosen
step; docs/known_problems.md).  So the pairs' producer takes it from the dataset that holds it.

A dataset holds a run when

- it is a DEM pair's or test's (its spec's ``kind``) and reads intact (its checksum,
  ``replication.datasets.read_dataset``);
- one of its two runs has exactly the run's spec (same ``spec_hash``);
- its code fingerprint is that of the scripts the run uses today (``cache.code_of``).  A pair
  whose other test used further scripts (a twin's scaled bed) has a fingerprint over those too
  and is passed over: it cannot show that the run's own scripts are unchanged.

The test is written back as ``data/cache/dem/committed/<key>/result.npz`` with the series and
metadata the dataset keeps, which is all that ``replication.dem.assemble`` reads: assembling it
again gives the dataset's arrays bit for bit (``tests/test_committed_runs.py``).  Its metadata
names the dataset (``taken_from``), and so does the new pair's dataset (attribute
``<size>_taken_from``).

Cost: reading the attributes of every ``dem_*.nc`` of the data folder, then one dataset per run
found (a few MB); nothing is run.
"""
from __future__ import annotations

import json
from pathlib import Path

import netCDF4
import numpy as np

from replication.datasets import (
    DatasetError,
    read_dataset,
    spec_hash,
    spec_of,
    write_atomic,
    write_dataset,
)

from . import engines
from .assemble import SERIES_UNITS, assemble
from .cache import _write_json, code_of, keyed_spec

#: The cache folder's kind for tests taken from committed datasets (no scene writes there).
KIND = "committed"
#: The pair datasets' file pattern in the data folder (``replication.dem.knobs.dataset_path``).
PATTERN = "dem_*.nc"
#: The data folder's subfolder of tests finished before their pair (:func:`write_test`).
TESTS_FOLDER = "dem_tests"
#: The spec kinds of the datasets that hold tests: a pair's, and one test's.
KINDS = ("dem_pair", "dem_test")


def _pair_spec(path: Path) -> dict | None:
    """The stored spec of a DEM pair's dataset, read from its attributes alone; None for a file
    that is no pair's or does not open."""
    try:
        with netCDF4.Dataset(path) as nc:
            spec = json.loads(nc.getncattr("spec_json"))
    except (OSError, AttributeError, ValueError, RuntimeError):
        return None
    return spec if isinstance(spec, dict) and spec.get("kind") in KINDS else None


def holder(run, data_dir: Path) -> tuple[Path, str] | None:
    """The committed dataset that holds ``run`` (a ``WheelRunSpec``) and the size it is there.

    Returns
    -------
    (Path, str) or None
        The first such dataset in name order, a pair's before a test's, and ``"small"`` or
        ``"big"``; None if none does (see the module docstring for the rule).
    """
    want = spec_hash(run.to_json())
    code = code_of([run])
    data_dir = Path(data_dir)
    for path in [*sorted(data_dir.glob(PATTERN)), *sorted((data_dir / TESTS_FOLDER).glob("*.nc"))]:
        spec = _pair_spec(path)
        if spec is None or spec.get("code") != code:
            continue
        for size, other in spec.get("runs", {}).items():
            if spec_hash(other) == want:
                return path, size
    return None


def result_arrays(ds, size: str, taken_from: str) -> dict:
    """The ``result.npz`` arrays of the test ``size`` of a pair's dataset ``ds``.

    The series are the dataset's up to its padding; each snapshot is packed as the scene packs
    it (``replication.dem.assemble.unpack_snapshot``); ``meta_json`` holds what the dataset
    keeps of the run's metadata, its segments and ``taken_from``.
    """
    one = ds.sel(size=size)
    n = int(np.isfinite(one["time"].values).sum())
    out = {"series_t": one["time"].values[:n]}
    for k in SERIES_UNITS:
        out[f"series_{k}"] = one[k].values[:n]
    for j, t in enumerate(ds["snapshot"].values):
        snap = one.isel(snapshot=j)
        if not np.isfinite(snap["snapshot_time"].values):
            continue
        grain = np.isfinite(snap["snap_grain_r"].values)
        member = np.isfinite(snap["snap_wheel_x"].values)
        out[f"snap_{t:g}"] = np.concatenate([
            [float(snap["snapshot_time"]), grain.sum(), member.sum()],
            *(snap[f"snap_grain_{k}"].values[grain] for k in ("x", "z", "r")),
            *(snap[f"snap_wheel_{k}"].values[member] for k in ("x", "z"))])
    meta = {"stop_reason": str(ds.attrs[f"stop_reason_{size}"]),
            "removed_grains": int(one["removed_grains"]), "n_grains_end": int(one["n_grains"]),
            "dt": float(one["dt"]), "wall_time_s": float(one["run_wall_time"]),
            "resumed": bool(one["resumed"]), "segments": int(one["run_segments"]),
            "taken_from": taken_from}
    out["meta_json"] = np.array(json.dumps(meta, sort_keys=True))
    return out


def take(run, data_dir: Path, log=print) -> Path | None:
    """Write the ``result.npz`` of ``run`` from the committed dataset that holds it.

    Returns
    -------
    Path or None
        The result's path (:func:`take_from`), or None if no dataset holds it, or the one that
        does, by its attributes, does not read intact (logged; the run is then run).
    """
    found = holder(run, data_dir)
    return None if found is None else take_from(run, *found, data_dir, log=log)


def take_from(run, path: Path, size: str, data_dir: Path, log=print) -> Path | None:
    """Write the ``result.npz`` of ``run`` from the test ``size`` of the dataset at ``path``.

    The caller vouches that the dataset's code is the run's (:func:`holder`, or the dataset is
    current for the pair being assembled again). The result goes to
    ``data_dir/cache/dem/committed/<key>/``, written atomically, afresh at each call.

    Returns
    -------
    Path or None
        The result's path, or None if the dataset does not read intact or its test ``size`` is
        not ``run`` (logged; the run is then run).
    """
    try:
        ds = read_dataset(path)
    except DatasetError as exc:
        log(f"{run.mode} {run.size}: {Path(path).name} holds its spec but does not read intact "
            f"({exc.reason}); it is run instead")
        return None
    if spec_hash(spec_of(ds)["runs"].get(size, {})) != spec_hash(run.to_json()):
        log(f"{run.mode} {run.size}: the {size} test of {Path(path).name} is another run; it is "
            "run instead")
        return None
    keyed = keyed_spec(run.scene_kind, run.to_json())
    folder = Path(data_dir) / "cache" / "dem" / KIND / spec_hash(keyed)[:16]
    arrays = result_arrays(ds, size, Path(path).name)

    def save(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)

    result = write_atomic(folder / "result.npz", save)
    _write_json(folder / "spec.json", keyed)
    log(f"taken {run.mode} {run.size} from {Path(path).name}: the {size} test it holds")
    return result


def take_all(runs, data_dir: Path, log=print) -> dict[int, Path]:
    """``{index in runs: result.npz}`` of every run a committed dataset holds (:func:`take`)."""
    out = {}
    for i, run in enumerate(runs):
        path = take(run, data_dir, log=log)
        if path is not None:
            out[i] = path
    return out


def test_path(run, data_dir: Path) -> Path:
    """Where the test ``run`` is kept when it finishes before its pair: named by its mode, size
    and cache key (``replication.dem.cache.cache_dir``)."""
    key = spec_hash(keyed_spec(run.scene_kind, run.to_json()))[:16]
    return Path(data_dir) / TESTS_FOLDER / f"dem_{run.mode}_{run.size}_{key}.nc"


def test_spec(run) -> dict:
    """The spec of a test's own dataset: its run, as a pair's spec names it, and the code
    fingerprint of the scripts it uses (what :func:`holder` checks)."""
    return {"kind": "dem_test", "runs": {run.size: run.to_json()}, "code": code_of([run])}


def write_test(run, result_path: Path, tier: str, data_dir: Path, log=print) -> Path:
    """Write the finished test ``run`` (its ``result.npz``) as its own dataset, the pair's
    layout with one size (``replication.dem.assemble``), at :func:`test_path`."""
    ds, wall = assemble(run.mode, tier, {run.size: run}, {run.size: result_path})
    path = write_dataset(ds, test_path(run, data_dir),
                         title=f"DEM bar wheel, the {run.size} test of a {run.mode} pair, "
                               f"finished before its pair, tier {tier}",
                         source=engines.source(run), spec=test_spec(run), wall_time_s=wall)
    log(f"kept {run.mode} {run.size} in {Path(path).relative_to(data_dir)} until its pair is "
        "written")
    return Path(path)


def drop_tests(runs, data_dir: Path) -> None:
    """Remove the test files of ``runs`` (a pair's, once its dataset holds them)."""
    for run in runs:
        test_path(run, data_dir).unlink(missing_ok=True)
