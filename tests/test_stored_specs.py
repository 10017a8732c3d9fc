"""The run specs a DEM pair's dataset stores, read back as specs.

``pair_summary.run_from_json`` reads back what ``WheelRunSpec.to_json`` wrote (the same JSON, so the
same hash); ``pair_summary.stored_runs`` gives a pair dataset's runs that way.
"""
from pathlib import Path

import pytest

from replication.datasets import read_dataset, spec_of
from replication.dem import tiers
from replication.dem.errors import SpecError
from replication.dem.pair_summary import run_from_json, stored_runs
from replication.dem.variants import STUDIES, overview
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def _every_made_run(tables):
    """Every run spec the studies and the overview make at every tier (a variant a tier's
    engine refuses, the exact twin on YADE beds, is left out)."""
    for tier in tables.modelling.dem_tiers:
        pairs = set(overview(tier))
        for s in STUDIES.values():
            pairs |= set(s.pairs(tier)) | set(s.pairs(s.shown_at(tier)))
        for v in sorted(pairs, key=repr):
            try:
                runs = v.specs(tables, tier)
            except SpecError:
                continue
            yield from runs.values()


def _wheel_runs(spec):
    """Every ``dem_bar_wheel`` spec nested anywhere in a dataset's spec."""
    if isinstance(spec, dict):
        if spec.get("kind") == "dem_bar_wheel":
            yield spec
        else:
            for v in spec.values():
                yield from _wheel_runs(v)
    elif isinstance(spec, list):
        for v in spec:
            yield from _wheel_runs(v)


def test_every_run_the_studies_make_reads_back_to_its_json(tables):
    runs = list(_every_made_run(tables))
    assert len(runs) > 50
    kinds = set()
    for r in runs:
        back = run_from_json(r.to_json())
        assert back.to_json() == r.to_json()
        assert back.hash == r.hash
        kinds.add((r.bed.engine.name, r.bed.scaled_from is not None, r.drawbar_force > 0))
    # LAMMPS and YADE beds, a scaled (twin) bed and a pulled run are among them
    assert {("lammps", True, False), ("yade", False, True), ("yade", False, False)} <= kinds


@pytest.mark.parametrize("path", sorted(DATA.glob("dem_*.nc")), ids=lambda p: p.name)
def test_every_committed_run_spec_reads_back_to_what_is_stored(path):
    stored = list(_wheel_runs(spec_of(read_dataset(path))["runs"]))
    assert stored
    for d in stored:
        assert run_from_json(d).to_json() == d


def test_stored_runs_are_a_pairs_runs_as_stored(tables):
    ds = read_dataset(DATA / "dem_trudging_paper.nc")
    runs = stored_runs(ds)
    assert set(runs) == {"small", "big"}
    assert {s: r.to_json() for s, r in runs.items()} == spec_of(ds)["runs"]
    assert runs == tiers.run_specs(tables, "trudging", "paper")  # committed and current
