"""Stiff and extreme DEM cases: they finish, stay finite, create no energy.

The cheap cases (``replication.dem.extremes.CHEAP``) run here at the smoke tier's numerics
over 0.5 units of sqrt(L/g) on a 4 x 0.3 L fixed bed (about a minute in all);
``python -m replication figure extremes`` runs every case (the Moon twin and the stiff case
too) for longer into a dataset, checked in ``test_committed_extremes``; the cases, rows of knob values, give the very
run specs that dataset holds.  The stiff case (f = 10) runs on a bed stiffened from the soft
one, in the dataset only (tens of stages and steps too small for the suite); here its step rule
and its bed are checked.
"""
import dataclasses
import json
import math
import shutil

import numpy as np
import pytest

from replication.datasets import dataset_problem, read_dataset, spec_hash, spec_of
from replication.dem import energy, engines, extremes, runner
from replication.dem.assemble import load_result
from replication.runs import dem_extremes
from replication.tables import load_tables

DATASET = engines.YADE.scripts.parent / "data" / dem_extremes.FILENAME


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")
    return tmp_path_factory.mktemp("extremes")


def _run(spec, data_dir):
    path = runner.run_wheel(spec, data_dir, progress=False, log=lambda m: None)
    return load_result(path)


@pytest.mark.yade
@pytest.mark.parametrize("case", extremes.CHEAP)
def test_cheap_case_completes_finite_without_creating_energy(case, data_dir):
    tables = load_tables()
    spec = extremes.case_spec(tables, case)
    res = _run(spec, data_dir)
    assert res["meta"]["stop_reason"] == "duration"
    assert res["meta"]["dt"] == pytest.approx(spec.bed.contact.dt, rel=1e-12)
    bal = energy.energy_balance(spec, res)
    assert bal["finite"]
    assert bal["work"] > 0.0, "the motor must do work on the bed"
    # energy conservation: gains of grains and wheel cannot exceed the motor's work; 1 % of the
    # work allows for the wheel's z-velocity, taken by finite differences
    assert bal["excess"] <= 0.01 * bal["work"], bal
    assert bal["removed_fraction"] < 0.5, bal


def test_moon_twin_is_the_scaled_twin_of_the_small_walking_test():
    tables = load_tables()
    spec = extremes.case_spec(tables, "moon_twin")
    small = tables.dem.pairs["walking"].small
    q = 1.62 / 9.8
    assert spec.bed.g == pytest.approx(1.62)
    assert spec.bed.L == pytest.approx(small.L)
    assert spec.M == pytest.approx(small.M)
    assert spec.omega == pytest.approx(small.omega * math.sqrt(q))
    # the same g~ = g / (L omega^2) as the Earth test
    assert spec.bed.g / (spec.bed.L * spec.omega**2) == pytest.approx(
        small.g / (small.L * small.omega**2), rel=1e-12)


def test_stiff_case_step_follows_the_rule():
    """f = 10 gives a step sqrt(10) times smaller than f = 1 (dt ~ sqrt(m_min / k))."""
    tables = load_tables()
    stiff = extremes.case_spec(tables, "stiff_x10").bed.contact
    paper = dataclasses.replace(stiff, stiffness_factor=1.0)
    assert stiff.dt == pytest.approx(paper.dt / math.sqrt(10.0), rel=1e-12)
    m = tables.dem.material
    m_min = m.density * 4.0 / 3.0 * math.pi * m.r_min**3
    assert stiff.dt == pytest.approx(stiff.dt_factor * math.sqrt(m_min / (10.0 * m.k_n)), rel=1e-12)
    # its bed: the soft bed of the cheap cases, stiffened (a fill does not settle at f = 10)
    bed = extremes.case_spec(tables, "stiff_x10").bed
    soft = extremes.case_spec(tables, "moon_twin").bed.contact.stiffness_factor
    assert (bed.stiffened_from, bed.scene_kind) == (soft, "stiff_beds")
    assert [st["stiffness_factor"] for st in bed.stages()][-1] == 10.0


@pytest.mark.yade
def test_escaped_grains_are_removed_and_counted(data_dir):
    """With the exit height lowered to 0.1 L, the fast skipping bar throws grains out of the
    domain: the run still finishes, and grains at the end plus removed equal the settled bed."""
    tables = load_tables()
    spec = dataclasses.replace(extremes.case_spec(tables, "fast_skipping"), exit_height_L=0.1)
    res = _run(spec, data_dir)
    assert res["meta"]["stop_reason"] == "duration"
    removed = res["meta"]["removed_grains"]
    assert removed > 0
    bed_json = runner.cache_dir(data_dir, "beds", spec.bed.to_json()) / "bed.json"
    settled = json.loads(bed_json.read_text())["n_grains"]
    assert res["meta"]["n_grains_end"] + removed == settled
    assert np.all(np.isfinite(res["P"]))


committed = pytest.mark.skipif(
    not DATASET.is_file(),
    reason="data/dem_extremes.nc not produced (python -m replication figure extremes)")


@committed
def test_the_case_rows_give_the_committed_runs():
    """Each case's run spec is the one the committed dataset holds, field for field, so its
    raw run (keyed by the spec's hash) and the dataset are current."""
    runs = dem_extremes.specs(load_tables())
    stored = spec_of(read_dataset(DATASET))
    assert list(runs) == list(extremes.CASES)
    assert set(stored["runs"]) == set(runs)
    for case, spec in runs.items():
        assert json.loads(json.dumps(spec.to_json())) == stored["runs"][case], case
        assert spec_hash(spec.to_json()) == spec_hash(stored["runs"][case]), case
    spec = dem_extremes.dataset_spec(runs)
    assert spec["code"]["scenes"] == stored["code"]["scenes"]
    assert dataset_problem(DATASET, spec) is None


def test_an_unknown_case_is_named():
    with pytest.raises(ValueError, match="case: 'mars_twin' is not one of"):
        extremes.case_spec(load_tables(), "mars_twin")


@committed
def test_committed_extremes():
    ds = read_dataset(DATASET)
    assert set(ds["case"].values) == set(extremes.DATASET_CASES)
    for case in ds["case"].values:
        c = ds.sel(case=case)
        assert str(c["stop_reason"].values) == "duration", case
        assert bool(c["finite"].values), case
        assert float(c["energy_excess"]) <= 0.01 * float(c["motor_work"]), case
