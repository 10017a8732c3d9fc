"""A pair's test taken from the committed dataset that holds it (``replication.dem.committed_runs``).

The expectations come from the committed datasets themselves, the pipeline's own earlier output:
taking both tests of a committed pair and assembling them again must give its arrays bit for
bit, with no run started; a dataset whose code fingerprint or contents do not vouch for the run
must not be used.
"""
from __future__ import annotations

import shutil
from concurrent.futures import Executor
from pathlib import Path

import netCDF4
import numpy as np
import pytest

from replication.context import RunContext
from replication.datasets import read_dataset
from replication.dem import committed_runs
from replication.dem.variants import Variant
from replication.runs import dem_launch, dem_pairs
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"
COMMITTED = DATA / "dem_walking_paper.nc"


class _NoRuns(Executor):
    def submit(self, fn, /, *args, **kwargs):
        raise AssertionError("a test held by a committed dataset was run")


@pytest.fixture(scope="module")
def tables():
    return load_tables()


@pytest.fixture
def copy_dir(tmp_path):
    """A data folder holding only a copy of the committed walking pair, under another name."""
    shutil.copy(COMMITTED, tmp_path / "dem_walking_copy_paper.nc")
    return tmp_path


def test_reassembled_from_a_committed_pair_is_bitwise_equal(tables, copy_dir):
    ctx = RunContext(tier="paper", force=False, data_dir=copy_dir, fig_dir=copy_dir,
                     tables=tables, executor=_NoRuns(), log=lambda msg: None)
    (path,) = dem_pairs.produce_variants(ctx, [Variant.of("walking")])
    again, committed = read_dataset(path), read_dataset(COMMITTED)
    assert set(again.variables) == set(committed.variables)
    for name in committed.variables:
        np.testing.assert_array_equal(again[name].values, committed[name].values, err_msg=name)
    assert again.attrs["spec_hash"] == committed.attrs["spec_hash"]
    for size in ("small", "big"):
        assert again.attrs[f"{size}_taken_from"] == "dem_walking_copy_paper.nc"


def test_the_twins_and_ladders_small_test_is_the_paper_pairs(tables):
    """By construction (docs/dem_twin.md) the exact twin and the law-similar pair change only the
    big test: their small test is the tier's own, held by its committed dataset; their big
    test is new, held by none (the twin's own datasets name the twin's scripts too)."""
    for twin in ("exact", "law-similar"):
        variant = Variant.of("walking", twin=twin)
        runs = variant.specs(tables, "paper")
        assert committed_runs.holder(runs["small"], DATA) == (COMMITTED, "small")
        found = committed_runs.holder(runs["big"], DATA)
        assert found is None or found == (variant.path(DATA, "paper"), "big")


def test_a_dataset_of_other_scripts_holds_nothing(tables, copy_dir):
    path = copy_dir / "dem_walking_copy_paper.nc"
    run = Variant.of("walking").specs(tables, "paper")["small"]
    assert committed_runs.holder(run, copy_dir) == (path, "small")
    with netCDF4.Dataset(path, "a") as nc:
        nc.setncattr("spec_json", nc.getncattr("spec_json").replace('"code":"', '"code":"0', 1))
    assert committed_runs.holder(run, copy_dir) is None


def test_a_damaged_holder_is_passed_over_with_a_line(tables, copy_dir):
    path = copy_dir / "dem_walking_copy_paper.nc"
    with netCDF4.Dataset(path, "a") as nc:
        nc["P"][0, 10] = nc["P"][0, 10] + 1.0
    run = Variant.of("walking").specs(tables, "paper")["small"]
    said = []
    assert committed_runs.take(run, copy_dir, log=said.append) is None
    assert len(said) == 1 and "dem_walking_copy_paper.nc" in said[0] and "run instead" in said[0]
    assert not list((copy_dir / "cache").rglob("result.npz"))


def test_a_current_pair_assembled_again_from_its_own_tests(tables, tmp_path):
    """``launch --assemble-only`` on a current dataset takes its two tests from it: the same
    arrays, except the twin's big rho~, which the assembler now takes from the big bar's own
    sphere diameter. The exact twin scales D and L by r and M by r^3, so rho D L^2 / M is the
    small test's (docs/dem_twin.md)."""
    name = "dem_walking_twin_paper.nc"
    shutil.copy(DATA / name, tmp_path / name)
    specs = dem_launch.pair_specs(tables, "paper", ["walking"], {"twin": "exact"})
    assert dem_launch.assemble_only(specs, "paper", {"twin": "exact"}, tmp_path,
                                    log=lambda msg: None) == 1
    again, committed = read_dataset(tmp_path / name), read_dataset(DATA / name)
    for var in set(committed.variables) - {"rho_tilde"}:
        np.testing.assert_array_equal(again[var].values, committed[var].values, err_msg=var)
    rho = again["rho_tilde"].values
    assert rho[1] == pytest.approx(rho[0], rel=1e-12)
    assert rho[0] == committed["rho_tilde"].values[0]
    assert again.attrs["spec_hash"] == committed.attrs["spec_hash"]
    assert again.attrs["history"].startswith(committed.attrs["history"])
    assert again.attrs["history"].endswith(dem_pairs.AGAIN_NOTE)
    assert not [k for k in again.attrs if k.endswith("_taken_from")]


def test_tests_kept_alone_make_their_pair_and_are_then_removed(tables, copy_dir):
    """A session that ends between a pair's two tests keeps each finished one as its own
    dataset; a later launch takes both from those files, runs nothing, writes the pair bit for
    bit, and removes the files its dataset now holds."""
    runs = Variant.of("walking").specs(tables, "paper")
    kept = []
    for run in runs.values():
        result = committed_runs.take(run, copy_dir, log=lambda msg: None)
        kept.append(committed_runs.write_test(run, result, "paper", copy_dir, log=lambda m: None))
        assert kept[-1] == committed_runs.test_path(run, copy_dir)
    (copy_dir / "dem_walking_copy_paper.nc").unlink()
    shutil.rmtree(copy_dir / "cache")
    for size, run in runs.items():
        assert committed_runs.holder(run, copy_dir) == (committed_runs.test_path(run, copy_dir), size)
    ctx = RunContext(tier="paper", force=False, data_dir=copy_dir, fig_dir=copy_dir,
                     tables=tables, executor=_NoRuns(), log=lambda msg: None)
    (path,) = dem_pairs.produce_variants(ctx, [Variant.of("walking")])
    again, committed = read_dataset(path), read_dataset(COMMITTED)
    for name in committed.variables:
        np.testing.assert_array_equal(again[name].values, committed[name].values, err_msg=name)
    assert not [p for p in kept if p.exists()]


def test_a_sweep_keeps_each_test_as_it_finishes(tables, copy_dir):
    """The sweep's ``on_done`` writes a finished test's file, named by the run's cache key, and
    passes over the beds."""
    from replication.dem import runner

    run = Variant.of("walking").specs(tables, "paper")["small"]
    ctx = RunContext(tier="paper", force=False, data_dir=copy_dir, fig_dir=copy_dir,
                     tables=tables, executor=_NoRuns(), log=lambda msg: None)
    keep = dem_pairs._keeper(ctx, [run])
    keep(runner.bed_scene(run.bed, copy_dir.resolve()), copy_dir / "bed.npz")
    assert not (copy_dir / committed_runs.TESTS_FOLDER).exists()
    keep(runner.wheel_scene(run, copy_dir.resolve()),
         committed_runs.take(run, copy_dir, log=lambda msg: None))
    path = committed_runs.test_path(run, copy_dir)
    assert path.name.endswith(f"{runner.wheel_scene(run, copy_dir).folder.name}.nc")
    kept = read_dataset(path)
    assert list(kept["size"].values) == ["small"]
    np.testing.assert_array_equal(kept["P"].values[0],
                                  read_dataset(COMMITTED)["P"].sel(size="small").values)


def test_the_launch_says_which_tests_it_takes_and_runs_nothing_for_them(tables, copy_dir):
    specs = dem_launch.pair_specs(tables, "paper", ["walking"], {})
    costs = dem_launch.cost_lines(specs, copy_dir)
    assert costs == [f"walking {size}: taken from dem_walking_copy_paper.nc (its {size} test), "
                     "not run" for size in ("small", "big")]
    said = []
    dem_launch.status(specs, copy_dir, 300.0, log=said.append)
    runs = [line for line in said if line.startswith("walking ")]
    assert len(runs) == 2 and all("taken from dem_walking_copy_paper.nc, not run" in line
                                  for line in runs)
    assert not (copy_dir / "cache").exists()  # the status reads; it writes nothing
