"""The committed pairs of a mode that repeat its tier's pair: other bed seeds, longer runs.

A replicate differs from the tier's own pair ``dem_<mode>_<tier>.nc`` only in the bed seed and
the run length; its dataset is any ``dem_<mode>_*_<tier>.nc`` whose runs say so.  The seeds'
pairs (the longest of each seed) are what ``replication.dem.statistics`` pools.
"""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np

from replication.datasets import DatasetError, read_dataset, spec_of
from replication.dem.agreement import half_turn_means

from .knobs import dataset_path


def _runs_key(spec: dict) -> dict:
    """A pair's runs without what replicates vary: the bed seed and the run length."""
    runs = copy.deepcopy(spec["runs"])
    for run in runs.values():
        for key in ("duration_t_tilde", "snapshot_t_tilde"):
            run.pop(key, None)
        run.get("bed", {}).pop("seed", None)
    return runs


def replicates(data_dir: Path | str, mode: str, tier: str) -> list:
    """The datasets of ``mode`` at ``tier`` that repeat its pair on other seeds or for longer:
    the tier's own pair first.

    Raises
    ------
    DatasetError
        If the tier's own pair is missing or unreadable.
    """
    base = read_dataset(dataset_path(data_dir, mode, tier))
    key = _runs_key(spec_of(base))
    found = [base]
    for path in sorted(Path(data_dir).glob(f"dem_{mode}_*_{tier}.nc")):
        try:
            ds = read_dataset(path)
        except DatasetError:
            continue
        if ds.attrs.get("tier") == tier and _runs_key(spec_of(ds)) == key:
            found.append(ds)
    return found


def per_seed(sets: list) -> list:
    """The longest pair (most steady half turns) of each bed seed among ``sets``."""
    longest = {}
    for ds in sets:
        seed = spec_of(ds)["runs"]["small"]["bed"]["seed"]
        if seed not in longest or len(half_turn_means(ds)) > len(half_turn_means(longest[seed])):
            longest[seed] = ds
    return list(longest.values())


def seed_pairs(data_dir: Path | str, mode: str, tier: str) -> list:
    """``per_seed(replicates(...))``: one pair per seed, the tier's seed first."""
    return per_seed(replicates(data_dir, mode, tier))


def seed_spread(values) -> dict:
    """Mean, sample standard deviation (ddof 1) and standard error of the mean of ``values``
    (``nan`` spread for a single value)."""
    x = np.asarray(values, float)
    sd = float(x.std(ddof=1)) if len(x) > 1 else math.nan
    return {"mean": float(x.mean()), "sd": sd, "sem": sd / math.sqrt(len(x)), "n": len(x)}
