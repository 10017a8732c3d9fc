"""The run-to-run noise of the DEM pairs, from replicates on beds of another seed.

Expected values: the sample statistics of a known set (analysis), and the replicate's spec
being the tier's pair spec with the bed seed alone changed (the replicate's definition).
"""
import math
from pathlib import Path

import pytest

from replication.dem.replicates import seed_spread
from replication.dem.variants import STUDIES
from replication.runs import dem_pairs
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"


def test_seed_spread_of_two_values():
    s = seed_spread([1.0, 1.2])
    assert s["mean"] == pytest.approx(1.1, rel=1e-12)
    assert s["sd"] == pytest.approx(0.2 / math.sqrt(2.0), rel=1e-12)  # |a - b| / sqrt(2)
    assert s["sem"] == pytest.approx(0.1, rel=1e-12)  # |a - b| / 2
    assert math.isnan(seed_spread([3.0])["sd"])


def test_replicate_dataset_name_carries_its_seed():
    assert dem_pairs.dataset_path(DATA, "walking", "quick", seed=2).name == "dem_walking_seed2_quick.nc"
    assert dem_pairs.dataset_path(DATA, "walking", "quick").name == "dem_walking_quick.nc"


@pytest.mark.parametrize("mode", STUDIES["seeds"].modes("quick"))
def test_committed_replicate_differs_from_its_pair_only_by_the_bed_seed(mode, committed_variant_beds):
    tables = load_tables()
    for seed in STUDIES["seeds"].values("quick", mode):
        beds = committed_variant_beds(tables, mode, "dem_seeds", seed=seed)
        for bed_a, bed_b in beds.values():
            assert bed_b.pop("seed") == seed and bed_a.pop("seed") != seed
            assert bed_a == bed_b
