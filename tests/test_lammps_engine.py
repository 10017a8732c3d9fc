"""The LAMMPS engine: its binary collisions against the analytic restitution, and its smoke
scene through the same runner, specs and result schema as YADE's.

Analytic (linear spring-dashpot, never clipped; ``../shared/reference/dem.md``):
w0^2 = k_n / m_eff, t_c = pi / sqrt(w0^2 - gamma_n^2 / 4), e_n = exp(-gamma_n t_c / 2).
"""
import dataclasses
import json
import math

import numpy as np
import pytest

from replication.dem import collision_check, lammps_env, runner, tiers
from replication.dem.assemble import load_result
from replication.dem.specs import EngineOptions
from replication.tables import load_tables

pytestmark = pytest.mark.lammps
RHO, KN, GN = 2500.0, 16411.0, 184835.0  # kg/m^3, N/m, 1/s (the paper)
#: dem.md's table of the analytic restitution of the five pairs.
TABLE = {"r_min-r_min": 0.507, "r_max-r_max": 0.266, "r_min-r_max": 0.425, "r_min-bar": 0.377,
         "r_max-bar": 0.135}


@pytest.fixture(scope="module")
def lammps():
    try:
        return lammps_env.find_lammps()
    except lammps_env.LammpsMissing as exc:
        pytest.skip(str(exc))


def test_lammps_collisions_at_the_paper_tier_step_are_within_2_percent(lammps):
    """Every pair at three contact-start phases, at the paper tier's own step and contacts."""
    rows = collision_check.ladder("paper", [tiers.tier_of(load_tables(), "paper").dt_factor])
    assert len(rows) == len(collision_check.PAIRS) * len(collision_check.GAP_FRACTIONS)
    for r in rows:
        assert r["e_analytic"] == pytest.approx(TABLE[r["name"]], abs=1e-3)
        assert r["e_measured"] == pytest.approx(r["e_analytic"], rel=0.02), r
        assert r["t_contact_measured_s"] == pytest.approx(r["t_contact_analytic_s"], rel=0.02)


def test_a_step_beyond_the_ladders_choice_fails_the_check(lammps):
    """The check can fail: at twice the largest passing step some pair is off by more."""
    rows = collision_check.ladder("paper", [0.05])
    assert collision_check.largest_passing(rows) is None


@pytest.fixture(scope="module")
def smoke_lammps_pair(lammps, tmp_path_factory):
    """The smoke walking pair, moved to LAMMPS, run through the runner (beds included)."""
    tables = load_tables()
    version = lammps[1]
    runs = {}
    for size, r in tiers.run_specs(tables, "walking", "smoke").items():
        bed = dataclasses.replace(r.bed, engine=EngineOptions(name="lammps", version=version),
                                  rest_hold=1.0)
        runs[size] = dataclasses.replace(r, bed=bed, frame_interval_t_tilde=0.25)
    data = tmp_path_factory.mktemp("lammps_data")
    paths = runner.run_all(list(runs.values()), data, workers=2, progress=False,
                           log=lambda m: None, checkpoint_wall_s=1.0)
    return runs, dict(zip(runs, paths, strict=True)), data


def test_lammps_smoke_runs_keep_the_result_contract(smoke_lammps_pair):
    runs, paths, _ = smoke_lammps_pair
    for size, path in paths.items():
        run = runs[size]
        res = load_result(path)
        every = round(run.sample_interval_t_tilde * run.t_scale / run.bed.contact.dt)
        n = math.ceil(math.ceil(run.duration_t_tilde * run.t_scale / run.bed.contact.dt) / every)
        assert len(res["t"]) == n  # one sample per whole interval, the last at the end
        assert np.allclose(np.diff(res["t"]), every * run.bed.contact.dt)
        assert np.all(np.isfinite(res["P"])) and np.all(np.isfinite(res["x"]))
        # omega is imposed exactly (fix rigid, torque off): read back from the bar's spheres
        assert np.allclose(res["omega_y"], run.omega, rtol=1e-6)
        assert np.allclose(res["angle"], run.omega * res["t"], rtol=1e-6)
        assert res["P"] == pytest.approx(-run.omega * res["T_y"])
        meta = res["meta"]
        assert meta["engine"] == "lammps" and meta["stop_reason"] == "duration"
        assert sorted(res["snaps"]) == sorted(f"{t:g}" for t in run.snapshot_t_tilde)
        with np.load(path.parent / "frames.npz") as fr:
            assert len(fr["t"]) >= run.duration_t_tilde / run.frame_interval_t_tilde
            assert fr["grains"].dtype == np.float32


def test_lammps_bed_is_engine_neutral_and_held_at_rest(smoke_lammps_pair):
    runs, _, data = smoke_lammps_pair
    bed = runner.bed_scene(runs["small"].bed, data)
    with np.load(bed.result_path) as d:
        meta = json.loads(str(d["meta_json"]))
        assert {"x", "z", "r", "vx", "vz", "spin"} <= set(d.files)
        # inside its walls: no grain through the floor (a resting overlap is a few % of r at
        # the smoke tier's soft contacts), none beyond the cut at z = 0
        assert np.all(d["z"] - d["r"] >= meta["walls"]["floor"] - 0.05 * d["r"])
        assert np.all(d["z"] <= d["r"].max())
        assert np.all((d["x"] > meta["walls"]["rear"]) & (d["x"] < meta["walls"]["front"]))
    info = json.loads((bed.result_path.parent / "bed.json").read_text())
    assert info["settled"] and info["hold"]["attempts"][-1]["held"] >= 1


def test_lammps_run_is_reused_and_a_result_of_another_release_is_refused(smoke_lammps_pair):
    runs, paths, data = smoke_lammps_pair
    logs = []
    again = runner.run_all(list(runs.values()), data, progress=False, log=logs.append)
    assert [str(p) for p in again] == [str(p) for p in paths.values()]
    assert all(m.startswith("reused") for m in logs)
    other = dataclasses.replace(runs["small"], bed=dataclasses.replace(
        runs["small"].bed, engine=EngineOptions(name="lammps", version="19990101")))
    with pytest.raises(runner.SceneFailed, match="engine.version"):
        runner.run_all([other], data, workers=1, progress=False, log=lambda m: None)


@pytest.mark.yade
def test_yade_on_the_lammps_bed_starts_from_the_same_state(smoke_lammps_pair):
    """A YADE run on the LAMMPS bed read from its bed.npz places its bar where LAMMPS did: the
    same grains under it, so the same hub height to the last digit."""
    import shutil

    if shutil.which("yade") is None:
        pytest.skip("yade not installed")
    runs, paths, data = smoke_lammps_pair
    lam = runs["small"]
    yade_bed = dataclasses.replace(lam.bed, engine=EngineOptions(), imported_from=lam.bed.engine)
    yade_run = dataclasses.replace(lam, bed=yade_bed, frame_interval_t_tilde=None)
    assert yade_run.scene_kind == "imported_runs" and yade_bed.parent == lam.bed
    logs = []
    (path,) = runner.run_all([yade_run], data, workers=1, progress=False, log=logs.append)
    assert any(m.startswith("reused bed") and "(lammps)" in m for m in logs)  # not rebuilt
    y, lm = load_result(path), load_result(paths["small"])
    assert y["meta"]["z0"] == pytest.approx(lm["meta"]["z0"], rel=1e-12)
    assert y["meta"]["n_grains_end"] + y["meta"]["removed_grains"] == \
        lm["meta"]["n_grains_end"] + lm["meta"]["removed_grains"]
    assert np.all(np.isfinite(y["P"]))


def test_cross_engine_figure_names_the_producers_datasets():
    from replication.figures import cross_engine as fig
    from replication.runs import dem_cross_engine as runs

    assert tuple(runs.DATASETS) == fig.DATASETS
    assert runs.QUANTITIES == fig.QUANTITIES


def test_an_imported_bed_is_judged_by_its_parent(tmp_path):
    """A YADE bed read from a LAMMPS bed copies the file's own verdict; the runner judges the
    LAMMPS bed (its hold), so the imported scene is never refused on the copied verdict."""
    tables = load_tables()
    run = tiers.run_specs(tables, "walking", "smoke")["small"]
    lam = EngineOptions(name="lammps", version="20210929")
    imported = dataclasses.replace(run.bed, rest_hold=1.0, imported_from=lam)
    parent, scene = runner.bed_scenes(imported, tmp_path)
    assert scene.unsettled_ok and scene.engine == "yade"
    assert not parent.unsettled_ok and parent.engine == "lammps"
