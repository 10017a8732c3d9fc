"""Figures and tables of a DEM pair read the run specs its dataset stores, not today's tables.

``pair_summary.run_from_json`` reads back what ``WheelRunSpec.to_json`` wrote (the same JSON, so the
same hash); ``pair_summary.stored_runs`` gives a pair dataset's runs that way.  Each drawing of
a pair is fed a copy of a committed dataset whose stored spec was altered (a contact stiffness
factor, a movie's frame interval) and must follow the stored value.
"""
import dataclasses
import json
import shutil
from pathlib import Path

import pytest

from replication.context import RunContext
from replication.datasets import read_dataset, spec_of, write_dataset
from replication.dem import overlap, tiers
from replication.dem.errors import SpecError
from replication.dem.pair_summary import run_from_json, stored_runs
from replication.dem.variants import STUDIES, Variant, overview
from replication.figures import dem_pair_figure, dem_study, movie
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"
#: a stiffness factor no tier uses, to tell the stored spec from today's tables
ALTERED_F = 0.037


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def _ctx(tmp_path, tables, tier="quick"):
    return RunContext(tier=tier, force=False, data_dir=tmp_path / "data",
                      fig_dir=tmp_path / "figures", tables=tables)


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


def _altered(src: Path, dst: Path, change) -> Path:
    """A copy of the dataset ``src`` at ``dst`` with ``change(run JSON)`` applied to both of
    its stored run specs (the data as they are)."""
    ds = read_dataset(src)
    spec = spec_of(ds)
    for run in spec["runs"].values():
        change(run)
    dst.parent.mkdir(parents=True, exist_ok=True)
    return write_dataset(ds, dst, title=ds.attrs["title"], source=ds.attrs["source"], spec=spec,
                         wall_time_s=float(ds.attrs.get("wall_time_s", 0.0)))


def _stiffness(f):
    def change(run):
        run["bed"]["contact"]["stiffness_factor"] = f
    return change


def test_the_pair_figures_overlaps_follow_its_stored_stiffness(tmp_path, tables):
    name = "dem_walking_quick.nc"
    path = _altered(DATA / name, tmp_path / "data" / name, _stiffness(ALTERED_F))
    today = tiers.run_specs(tables, "walking", "quick")
    assert today["small"].bed.contact.stiffness_factor != ALTERED_F
    sec = dem_pair_figure.plot(_ctx(tmp_path, tables), "walking", "6")
    est = overlap.estimates(stored_runs(read_dataset(path))["big"])
    assert f"allowed by the tier's stiffness (f = {ALTERED_F:g};" in sec.markdown
    assert f"tip impact {overlap.estimates(today['small'])['impact']:.2%}" not in sec.markdown
    assert f"/ {est['impact']:.2%}." in sec.markdown


def test_a_study_names_and_sizes_its_own_pair_by_its_stored_spec(tmp_path, tables):
    """The stiffness study: the tier's own pair's f (``compared``) and its overlaps (the
    table's last columns) are the ones its dataset stores."""
    data = tmp_path / "data"
    _altered(DATA / "dem_walking_quick.nc", data / "dem_walking_quick.nc",
             _stiffness(ALTERED_F))
    shutil.copy(DATA / "dem_walking_f0.1_quick.nc", data)
    ctx = _ctx(tmp_path, tables)
    ds = read_dataset(data / "dem_walking_quick.nc")
    study = STUDIES["stiffness"]
    own = dem_study.compared(ctx, study, Variant("walking"), ds)
    assert own.get("stiffness_factor") == ALTERED_F
    assert dem_study.compared(ctx, study, Variant("walking")).get("stiffness_factor") != ALTERED_F
    sec = dem_study.plot(ctx, "stiffness")
    est = {s: overlap.estimates(r) for s, r in stored_runs(ds).items()}
    (row,) = [line for line in sec.markdown.splitlines()
              if line.startswith(f"| walking | {ALTERED_F:g} |")]
    assert row.rstrip(" |").endswith(f"{est['small']['impact']:.2%} / {est['big']['impact']:.2%}")


def test_the_drawbar_section_states_its_pairs_stored_stiffness(tmp_path, tables):
    data = tmp_path / "data"
    _altered(DATA / "dem_trudging_quick.nc", data / "dem_trudging_quick.nc",
             _stiffness(ALTERED_F))
    shutil.copy(DATA / "dem_trudging_pull0.1_quick.nc", data)
    sec = dem_study.plot(_ctx(tmp_path, tables), "drawbar")
    assert f"The pairs' contact stiffness: f = {ALTERED_F:g} (" in sec.markdown


def test_the_movie_draws_the_runs_its_pair_stores(tmp_path, tables):
    """The frames are looked up in the folders of the stored runs; with no dataset to read,
    the runs today's tables make."""
    ctx = _ctx(tmp_path, tables, "paper")
    today = tiers.run_specs(tables, "walking", "paper")
    assert movie.pair_runs(ctx, "walking") == today

    def change(run):
        run["frame_interval_t_tilde"] = 0.3
    name = "dem_walking_paper.nc"
    _altered(DATA / name, tmp_path / "data" / name, change)
    runs = movie.pair_runs(ctx, "walking")
    assert {r.frame_interval_t_tilde for r in runs.values()} == {0.3}
    assert runs["small"] == dataclasses.replace(today["small"], frame_interval_t_tilde=0.3)
    assert json.dumps(runs["big"].to_json(), sort_keys=True) != json.dumps(
        today["big"].to_json(), sort_keys=True)
