"""Eq. 7 at the paper's stiffness, the xi plate in LAMMPS on a stiffness ladder.

Expected values come from the paper and the contract, not from the code under test:

- Eq. 7 (Slonaker et al. 2017): xi = rho g xi_hat, so xi(g)/xi(9.8) = g / 9.8 (4 at 39.2,
  0.165 at 1.62);
- the ladder is the quick calibration's plate, depth window, speed and fit at the paper
  tier's engine, step and rest hold (``modelling.dem_tiers.paper``), cheapest first;
- synthetic runs whose force is xi depth exactly give back their xi, ratio and size changes.

The committed dataset's test is a strict xfail while the dataset is absent or where its
intervals exclude Eq. 7, stating what was measured (as ``test_dem_slopes.py``).
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from test_xi_calibration import DATA

from replication.datasets import dataset_problem, ensure_dataset
from replication.dem import tiers
from replication.dem.specs import SpecError
from replication.figures import xi_ladder as xi_ladder_figure
from replication.report import claims
from replication.runs import xi_calibration as xc
from replication.runs import xi_ladder as xl
from replication.tables import load_tables

TABLES = load_tables()
PAPER = TABLES.modelling.dem_tiers["paper"]
#: xi per unit g of the synthetic grains [N m-3 / (m s-2)]; each seed scales it by its factor.
XI_PER_G = 1.0e4
SEED_FACTOR = {1: 1.00, 2: 1.05, 3: 0.96}
#: xi of the synthetic size checks and of YADE's plates relative to the main run of their g
#: and seed [-].
SIZE_CHANGE = {"deep": 0.01, "wide": -0.02, "yade": 0.03}
#: The scripts of the scenes that make a bed (the rest are plates).
BED_SCRIPTS = ("build_bed.py", "import_bed.py")


def _report(scenes, paths, on_done):
    """``paths``, after ``on_done`` for each scene, as ``runner.run_scenes`` keeps its
    contract (the stand-ins below finish every scene at once)."""
    for scene, path in zip(scenes, paths, strict=True):
        on_done(scene, path)
    return paths


def test_rungs_run_cheapest_first_and_the_size_checks_last():
    groups = xl.rungs()
    fs = [{c["stiffness_factor"] for c in cs} for _, cs in groups]
    assert fs == [{0.01}, {0.1}, {0.01}, {1.0}, {1.0}, {1.0}]
    for _, cs in (*groups[:2], groups[3]):
        assert [c["g"] for c in cs] == [39.2] * 3 + [9.8] * 3 + [1.62] * 3
        assert [c["seed"] for c in cs] == [1, 2, 3] * 3
        assert {c["case"] for c in cs} == {"main"}
    cross = groups[2][1]
    assert [(c["case"], c["g"], c["seed"]) for c in cross] == [
        ("yade", g, s) for g in (39.2, 9.8) for s in (1, 2, 3)]
    checks = groups[4][1]
    assert [(c["case"], c["g"], c["seed"]) for c in checks] == [
        ("deep", 39.2, 1), ("deep", 9.8, 1), ("wide", 39.2, 1), ("wide", 9.8, 1)]
    assert [c["bed_L"] for c in checks] == [xc.DEEP_BED_L] * 2 + [xc.WIDE_BED_L] * 2
    wide = groups[5][1]
    assert [(c["case"], c["g"], c["seed"]) for c in wide] == [
        ("wide", g, s) for g in (39.2, 9.8) for s in (2, 3)]
    assert all(c["bed_L"] == xc.WIDE_BED_L for c in wide)


LAMMPS_CASES = [c for c in xl.cases() if c["case"] != xl.CROSS_ENGINE_CASE]
YADE_CASES = [c for c in xl.cases() if c["case"] == xl.CROSS_ENGINE_CASE]


def _id(c):
    return f"{c['case']}-f{c['stiffness_factor']:g}-g{c['g']:g}-s{c['seed']}"


@pytest.mark.parametrize("case", LAMMPS_CASES, ids=_id)
def test_every_plate_is_the_quick_plate_at_the_paper_tiers_engine_and_step(case):
    bed = xc.bed_of(TABLES, "paper", case)
    assert (bed.engine.name, bed.engine.version) == ("lammps", PAPER.engine_version)
    assert bed.contact.dt_factor == PAPER.dt_factor == 0.025
    assert bed.rest_hold == PAPER.rest_hold and bed.stiffened_from is None
    assert bed.contact.stiffness_factor == case["stiffness_factor"]
    assert xc.plate_kind(bed) == "lammps_xi"
    quick = next(c for c in xc.cases("quick") if c["case"] == "main" and c["g"] == case["g"])
    plate = xc.run_spec(TABLES, "paper", case)["plate"]
    assert plate.pop("x_centre_L") == 0.5 * case["bed_L"][0]  # the middle of its bed
    assert plate == {k: v for k, v in xc.run_spec(TABLES, "quick", quick)["plate"].items()
                     if k != "x_centre_L"}


@pytest.mark.parametrize("case", YADE_CASES, ids=_id)
def test_the_cross_engine_plates_are_yades_on_the_main_runs_lammps_beds(case):
    """The same plate and speed as the LAMMPS plate of the main case, on that case's bed."""
    main = xl.case(case["stiffness_factor"], case["g"], case["seed"])
    bed, lammps_bed = xc.bed_of(TABLES, "paper", case), xc.bed_of(TABLES, "paper", main)
    assert bed.engine.name == "yade" and bed.parent == lammps_bed
    assert xc.plate_kind(bed) == "imported_xi"
    assert xc.run_spec(TABLES, "paper", case)["plate"] == xc.run_spec(TABLES, "paper",
                                                                       main)["plate"]


def test_the_quick_dataset_keeps_its_spec():
    ctx = SimpleNamespace(tier="quick", tables=TABLES)
    spec = xc.dataset_spec(ctx, xc.cases("quick"))
    assert dataset_problem(DATA / "xi_calibration.nc", spec) is None


def test_a_tier_in_another_engine_is_refused():
    with pytest.raises(SpecError, match="tier: 'quick' runs yade; .*give --tier paper"):
        xl.check_tier(TABLES, "quick")


def test_cost_scales_with_the_root_of_f_the_travel_time_and_the_bed_area():
    base = xl.cost_s(xl.case(0.01, 9.8, 1))
    assert base == xl.BASE_COST_S
    c = xl.cost_s(xl.case(1.0, 39.2, 1, "wide", xc.WIDE_BED_L))
    scale = 10.0 * 0.5 * (5.0 * 1.2) / (3.5 * 1.2)
    assert c == pytest.approx({k: v * scale for k, v in base.items()}, rel=1e-12)
    yade = xl.cost_s(xl.yade_case(TABLES, "paper", 0.01, 9.8, 1))  # on the LAMMPS bed
    slower = tiers.THROUGHPUT["lammps"] / tiers.THROUGHPUT["yade"]
    assert yade == pytest.approx({"bed": 0.0, "plate": base["plate"] * slower}, rel=1e-12)


def _spec_of(groups) -> dict:
    """The ladder dataset's spec holding every run of ``groups`` (``rungs`` entries)."""
    return xl.dataset_spec(TABLES, "paper", [xc.run_spec(TABLES, "paper", c)
                                             for _, group in groups for c in group])


def _assert_the_whole_synthetic_ladder(path, groups, tmp_path):
    """The dataset at ``path`` holds every run of ``groups``, as the synthetic ladder."""
    assert dataset_problem(path, _spec_of(groups)) is None
    (tmp_path / "whole").mkdir()
    whole = xl.build_dataset(TABLES, "paper", *_synthetic_results(tmp_path / "whole"))
    got = xl.read_dataset(path)
    for name in ("xi", "ratio_to_ref", "ratio_low", "ratio_high", "size_check_rel"):
        np.testing.assert_allclose(got[name].values, whole[name].values, rtol=1e-12)


def _synthetic_xi(c):
    x = XI_PER_G * c["g"] * SEED_FACTOR[c["seed"]] * (1.0 + 0.1 * np.log10(c["stiffness_factor"]))
    return x * (1.0 + SIZE_CHANGE.get(c["case"], 0.0))


def _synthetic_results(tmp_path):
    """(specs, result paths) of every case with F_z = xi L D depth exactly."""
    L, D = xc.plate_length(TABLES), xc.plate_width(TABLES)
    depth = np.linspace(0.0, xc.MAX_DEPTH_L * L, 200)
    specs, paths = [], []
    for k, c in enumerate(xl.cases()):
        path = tmp_path / f"run{k}.npz"
        meta = {"dt": 1e-7, "n_grains": 3000, "wall_time_s": 1.0}
        np.savez(path, t=depth, z_plate=-depth, depth=depth, F_z=_synthetic_xi(c) * L * D * depth,
                 F_x=0 * depth, meta_json=np.array(json.dumps(meta)))
        specs.append(xc.run_spec(TABLES, "paper", c))
        paths.append(path)
    return specs, paths


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """(dataset, data folder holding it as ``xi_ladder_paper.nc``) of the synthetic runs."""
    tmp = tmp_path_factory.mktemp("ladder")
    ds = xl.build_dataset(TABLES, "paper", *_synthetic_results(tmp))
    ensure_dataset(xl.dataset_path(tmp, "paper"), {"kind": "synthetic"},
                   lambda: (ds, "synthetic ladder", "test"), log=lambda m: None)
    return ds, tmp


def test_synthetic_runs_give_back_their_ratios_and_size_changes(synthetic):
    ds, _ = synthetic
    assert list(ds["stiffness"].values) == [0.01, 0.1, 1.0]
    assert list(ds["gravity"].values) == [1.62, 9.8, 39.2]
    assert (ds["n_seeds"].values == 3).all()
    g = ds["gravity"].values
    np.testing.assert_allclose(ds["ratio_to_ref"].values, np.broadcast_to(g / 9.8, (3, 3)),
                               rtol=1e-12)
    np.testing.assert_allclose(ds["ratio_predicted"].values, g / 9.8, rtol=1e-15)
    seeds = np.array(list(SEED_FACTOR.values()))
    np.testing.assert_allclose(ds["xi_seed_relative_sd"].values,
                               seeds.std(ddof=1) / seeds.mean(), rtol=1e-9)
    for i in range(3):
        for j in (0, 2):
            assert ds["ratio_low"].values[i, j] < g[j] / 9.8 < ds["ratio_high"].values[i, j]
    np.testing.assert_allclose(ds["size_check_rel"].values,
                               [[SIZE_CHANGE["deep"]] * 2, [SIZE_CHANGE["wide"]] * 2], rtol=1e-9)
    assert ds.attrs["size_checks_within_seed_scatter"] == 1
    # every seed scaled alike by its bed: the seed means' ratio is the size change exactly
    assert ds["size_check_n_seeds"].values.tolist() == [[1, 1], [3, 3]]
    wide = ds.sel(size_check="wide")
    np.testing.assert_allclose(wide["size_check_to_main"].values, 1 + SIZE_CHANGE["wide"],
                               rtol=1e-12)
    assert (wide["size_check_to_main_low"] < 1 + SIZE_CHANGE["wide"]).all()
    assert (wide["size_check_to_main_high"] > 1 + SIZE_CHANGE["wide"]).all()
    np.testing.assert_allclose(wide["size_check_ratio_to_ref"].values,
                               wide["check_gravity"].values / 9.8, rtol=1e-12)
    deep = ds.sel(size_check="deep")  # one seed: a ratio, no interval
    np.testing.assert_allclose(deep["size_check_to_main"].values,
                               (1 + SIZE_CHANGE["deep"]) / np.mean(seeds), rtol=1e-12)
    assert np.isnan(deep["size_check_to_main_low"].values).all()
    np.testing.assert_allclose(ds["cross_engine_rel"].values, SIZE_CHANGE["yade"], rtol=1e-9)
    assert ds.attrs["cross_engine_mean_rel"] == pytest.approx(SIZE_CHANGE["yade"], rel=1e-9)
    assert ds.attrs["cross_engine_beds"] == 6
    assert ds.attrs["cross_engine_within_seed_scatter"] == 1  # 3 % against a 4.5 % seed sd
    assert "xi_sem_pooled" not in ds and "ladder" not in ds.attrs  # one stiffness's summary


def _ladder_row(data_dir):
    return next(r for r in claims.rows(claims.Sources(data_dir, TABLES, "quick"))
                if "xi_ladder" in r.command)


def test_the_claim_reads_the_ladder_and_says_not_measured_without_it(synthetic, tmp_path):
    row = _ladder_row(tmp_path)
    assert row.verdict == "not measured" and "xi_ladder_paper.nc" in row.measured
    row = _ladder_row(synthetic[1])
    assert row.verdict == ("xi(39.2)/xi(9.8) consistent, xi(1.62)/xi(9.8) consistent, "
                           "xi(39.2)/xi(9.8) on the wide bed consistent")
    assert "f = 1, 3 seeds" in row.measured
    # the synthetic wide bed: 2 % lower on every seed, Eq. 7 on it exactly
    assert "the wide bed moves xi by -2.0 / -2.0 %" in row.measured
    assert "over 3 seeds its xi is 0.98 [" in row.measured
    assert "on it xi(39.2)/xi(9.8) = 4 [" in row.measured


def test_the_claim_says_which_bed_moves_xi_beyond_its_interval(tmp_path, monkeypatch):
    """A wider bed 20 % lower on every seed (five times the seeds' 4.5 % scatter): its
    interval over the seeds excludes 1 at both gravities, while Eq. 7 holds on it."""
    monkeypatch.setitem(SIZE_CHANGE, "wide", -0.20)
    monkeypatch.setitem(SIZE_CHANGE, "deep", 0.10)
    ds = xl.build_dataset(TABLES, "paper", *_synthetic_results(tmp_path))
    ensure_dataset(xl.dataset_path(tmp_path, "paper"), {"kind": "synthetic"},
                   lambda: (ds, "synthetic ladder", "test"), log=lambda m: None)
    verdict = _ladder_row(tmp_path).verdict
    assert "the wide bed lowers xi at g = 39.2" in verdict
    assert "the wide bed lowers xi at g = 9.8" in verdict
    assert "xi(39.2)/xi(9.8) on the wide bed consistent" in verdict
    assert "the deep bed moves xi beyond the seeds' scatter (one seed)" in verdict


def test_the_figure_draws_the_ladder_and_names_its_command_without_it(synthetic, tmp_path):
    ctx = SimpleNamespace(data_dir=synthetic[1], fig_dir=tmp_path / "fig", tier="paper")
    section = xi_ladder_figure.plot(ctx)
    assert [p.name for p in section.figures] == ["xi_ladder.png"]
    assert section.figures[0].is_file() and "| 1 | 39.2 | 3 |" in section.markdown
    assert "g = 9.8: +3.0, +3.0, +3.0 %" in section.markdown
    assert "mean over 6 beds +3.0 % [+3.0, +3.0] (95 %)" in section.markdown
    empty = xi_ladder_figure.plot(SimpleNamespace(data_dir=tmp_path, fig_dir=tmp_path,
                                                  tier="paper"))
    assert not empty.figures and "figure xi_ladder --tier paper" in empty.markdown


@pytest.mark.parametrize("g", [39.2, 1.62])
def test_committed_ratio_at_the_paper_stiffness_is_eq7s(g, request):
    """Eq. 7 at f = 1: g / 9.8 inside the 95 % interval of xi(g)/xi(9.8) over the seeds."""
    src = claims.Sources(DATA, TABLES, "paper")
    predicted = g / xc.G_REF
    try:
        found, _, short = claims.eq7_ladder(src)
    except claims.Missing as exc:
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"not measured: {exc}"))
        raise AssertionError(str(exc)) from None
    if g in short:
        held, want = short[g]
        request.applymarker(pytest.mark.xfail(
            strict=True, reason=f"not measured: {held} of the {want} plates at g = {g:g}, f = 1"))
        raise AssertionError(f"{held} of {want} plates")
    iv = found[g]
    if not (iv.bounded and iv.contains(predicted)):
        request.applymarker(pytest.mark.xfail(
            strict=True, reason=f"measured at f = 1: xi({g:g})/xi(9.8) = {iv.text()} (95 %), "
            f"Eq. 7 {predicted:.3f}"))
    assert iv.bounded and iv.contains(predicted), iv.text()


@pytest.mark.parametrize("check", [name for name, _ in xl.SIZE_CHECKS])
@pytest.mark.parametrize("g", xl.SIZE_CHECK_GRAVITIES)
def test_committed_size_check_moves_xi_less_than_the_seeds_do(check, g, request):
    """the deeper and the wider bed at f = 1 move xi (against seed 1's main run)
    by less than the seeds scatter at that g; a strict xfail stating what was measured
    otherwise, or while the check is not run."""
    path = xl.dataset_path(DATA, "paper")
    ds = xl.read_dataset(path) if Path(path).is_file() else None
    if ds is None or "size_check_rel" not in ds:
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"{path.name} not produced"))
        raise AssertionError("no ladder dataset")
    rel = float(ds["size_check_rel"].sel(size_check=check).sel(check_gravity=g, method="nearest"))
    sd = float(ds["size_check_seed_sd"].sel(check_gravity=g, method="nearest"))
    if not (np.isfinite(rel) and abs(rel) < sd):
        reason = (f"the {check} bed not run at g = {g:g}" if not np.isfinite(rel) else
                  f"measured: the {check} bed moves xi by {100 * rel:+.1f} % at g = {g:g}, "
                  f"the seeds scatter by {100 * sd:.1f} %")
        request.applymarker(pytest.mark.xfail(strict=True, reason=reason))
    assert np.isfinite(rel) and abs(rel) < sd, (rel, sd)


def test_committed_eq7_ratio_holds_on_the_wider_bed(request):
    """Eq. 7 on the wider bed (5 x 1.2 L, three seeds at f = 1): 4 inside the 95 % interval
    of xi(39.2)/xi(9.8); a strict xfail stating what was measured otherwise."""
    path = xl.dataset_path(DATA, "paper")
    ds = xl.read_dataset(path) if Path(path).is_file() else None
    if ds is None or "size_check_ratio_to_ref" not in ds:
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"{path.name} not produced"))
        raise AssertionError("no ladder dataset with the wider bed's seeds")
    row = ds.sel(size_check=xl.WIDE_CHECK).sel(check_gravity=39.2, method="nearest")
    v, lo, hi = (float(row[f"size_check_ratio_to_ref{e}"]) for e in ("", "_low", "_high"))
    if not lo <= 4.0 <= hi:
        request.applymarker(pytest.mark.xfail(strict=True, reason=(
            f"measured on the wider bed: {v:.3g} [{lo:.3g}, {hi:.3g}]" if np.isfinite(lo)
            else "the wider bed's seeds are not all run")))
    assert lo <= 4.0 <= hi, (v, lo, hi)


def test_committed_ladder_is_absent_or_current():
    """A committed ladder holds the first groups of ``rungs`` as today's code makes them."""
    path = xl.dataset_path(DATA, "paper")
    if not Path(path).is_file():
        pytest.skip(f"{path} not produced yet (python -m replication figure xi_ladder "
                    "--tier paper)")
    assert xl.groups_done(DATA, "paper", TABLES)


def test_status_lists_every_bed_and_plate_and_runs_nothing(tmp_path, capsys):
    from replication.cli import main

    assert main(["status", "--tier", "paper", "--xi-ladder", "--data-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    heads = [line for line in out if line.startswith("xi ladder, ")]
    assert [h.split(":")[0] for h in heads] == [f"xi ladder, {label}" for label, _ in xl.rungs()]
    assert all(h.endswith(f"0 of {len(g)} plates done") for h, (_, g) in zip(heads, xl.rungs(),
                                                                            strict=True))
    scenes = [line for line in out if line.startswith("  ")]
    assert len(scenes) == 2 * len(xl.cases()) and all("not started" in s for s in scenes)
    assert not any(tmp_path.iterdir())
    assert main(["status", "--tier", "quick", "--xi-ladder", "--data-dir", str(tmp_path)]) == 2
    assert "tier: 'quick' runs yade" in capsys.readouterr().err


def test_produce_runs_one_group_after_another_and_writes_the_dataset(tmp_path, monkeypatch):
    """The engines replaced by the synthetic results: each group is one sweep, the beds
    before the plates, in the order of ``rungs``; the dataset is the synthetic one's."""
    _, results = _synthetic_results(tmp_path)
    sweeps, made = [], iter(results)

    def run_scenes(scenes, on_done, **kw):
        sweeps.append([s.name for s in scenes])
        return _report(scenes, [s.result_path if s.script in BED_SCRIPTS else next(made)
                                for s in scenes], on_done)

    monkeypatch.setattr(xl.runner, "run_scenes", run_scenes)
    monkeypatch.setattr(xl.xc, "engine_source", lambda engines, log: "LAMMPS (test)")
    ctx = SimpleNamespace(tier="paper", tables=TABLES, data_dir=tmp_path, force=False,
                          executor=None, progress=False, log=lambda m: None)
    (path,) = xl.produce(ctx)
    # a LAMMPS plate's bed; a YADE plate's LAMMPS bed and its import into YADE
    beds = [len(g) * (2 if g[0]["case"] == xl.CROSS_ENGINE_CASE else 1) for _, g in xl.rungs()]
    assert [len(s) for s in sweeps] == [b + len(g) for b, (_, g) in zip(beds, xl.rungs(), strict=True)]
    for names, n_beds, (_, group) in zip(sweeps, beds, xl.rungs(), strict=True):
        assert all(n.startswith("bed ") for n in names[:n_beds])
        assert [n.split(" (")[0] for n in names[n_beds:]] == [
            f"xi {c['case']} g={c['g']:g} seed={c['seed']}" for c in group]
        assert all(f"f={group[0]['stiffness_factor']:g}" in n for n in names)
    assert path == xl.dataset_path(tmp_path, "paper")
    assert dataset_problem(path, _spec_of(xl.rungs())) is None


def test_a_stop_keeps_the_finished_groups_and_a_relaunch_reads_them_not_the_cache(
        tmp_path, monkeypatch):
    """The first sweep finishes, the second is stopped: the dataset holds the first group;
    with every run result then deleted (the cache lost), a relaunch takes that group from the
    dataset, runs only the others, and ends with the whole ladder of the synthetic runs."""
    _, results = _synthetic_results(tmp_path)
    groups = xl.rungs()
    sizes = [len(g) for _, g in groups]
    by_group = [results[sum(sizes[:k]):sum(sizes[:k + 1])] for k in range(len(groups))]
    swept = []

    class Stop(Exception):
        pass

    def run_scenes(scenes, on_done, **kw):
        k = len(swept)
        swept.append(k)
        if k == stop_at:
            raise Stop
        made = iter(by_group[k])
        return _report(scenes, [s.result_path if s.script in BED_SCRIPTS else next(made)
                                for s in scenes], on_done)

    monkeypatch.setattr(xl.runner, "run_scenes", run_scenes)
    monkeypatch.setattr(xl.xc, "engine_source", lambda engines, log: "LAMMPS (test)")
    ctx = SimpleNamespace(tier="paper", tables=TABLES, data_dir=tmp_path, force=False,
                          executor=None, progress=False, log=lambda m: None)
    stop_at = 1
    with pytest.raises(Stop):
        xl.produce(ctx)
    path = xl.dataset_path(tmp_path, "paper")
    assert xl.groups_done(tmp_path, "paper", TABLES) == [groups[0][0]]
    assert dataset_problem(path, _spec_of(groups[:1])) is None
    for p in by_group[0]:
        p.unlink()
    stop_at, swept[:] = None, [0]  # the relaunch's sweeps continue from the second group
    (again,) = xl.produce(ctx)
    assert swept == list(range(len(groups)))
    _assert_the_whole_synthetic_ladder(again, groups, tmp_path)


def test_a_stop_inside_a_group_keeps_its_finished_plates(tmp_path, monkeypatch):
    """The second sweep finishes two plates, then stops: the dataset holds the first group
    and those two plates; with the run results then deleted (the cache lost), the relaunch's
    sweep of that group holds only its other plates (and their beds), and the ladder ends
    as the synthetic one."""
    specs, results = _synthetic_results(tmp_path)
    by_hash = {xl.spec_hash(s): r for s, r in zip(specs, results, strict=True)}
    groups = xl.rungs()
    stopped, finished_first = groups[1][1], 2
    plates_swept = []

    class Stop(Exception):
        pass

    def run_scenes(scenes, on_done=None, **kw):
        plates = [s for s in scenes if s.script not in BED_SCRIPTS]
        plates_swept.append(len(plates))
        for k, s in enumerate(plates):
            if stop and len(plates_swept) == 2 and k == finished_first:
                raise Stop
            on_done(s, by_hash[folders[str(s.folder)]])
        return [s.result_path if s.script in BED_SCRIPTS else by_hash[folders[str(s.folder)]]
                for s in scenes]

    folders = {}
    for c in xl.cases():
        spec, _, plate = xl.scenes(TABLES, "paper", c, tmp_path)
        folders[str(plate.folder)] = xl.spec_hash(spec)
    monkeypatch.setattr(xl.runner, "run_scenes", run_scenes)
    monkeypatch.setattr(xl.xc, "engine_source", lambda engines, log: "LAMMPS (test)")
    ctx = SimpleNamespace(tier="paper", tables=TABLES, data_dir=tmp_path, force=False,
                          executor=None, progress=False, log=lambda m: None)
    stop = True
    with pytest.raises(Stop):
        xl.produce(ctx)
    path = xl.dataset_path(tmp_path, "paper")
    kept = [xc.run_spec(TABLES, "paper", c) for _, g in groups[:1] for c in g] + [
        xc.run_spec(TABLES, "paper", c) for c in stopped[:finished_first]]
    assert dataset_problem(path, xl.dataset_spec(TABLES, "paper", kept)) is None
    assert xl.groups_done(tmp_path, "paper", TABLES) == [groups[0][0]]
    for r in results:
        r.unlink()
    heads = [line for line in xl.status_lines(TABLES, "paper", tmp_path)
             if line.startswith("xi ladder, ")]
    assert heads[0].endswith(f"{len(groups[0][1])} of {len(groups[0][1])} plates done")
    assert heads[1].endswith(f"{finished_first} of {len(stopped)} plates done")
    assert heads[2].endswith(f"0 of {len(groups[2][1])} plates done")
    (tmp_path / "again").mkdir()
    specs, results = _synthetic_results(tmp_path / "again")
    by_hash = {xl.spec_hash(s): r for s, r in zip(specs, results, strict=True)}
    stop, plates_swept[:] = False, []
    (again,) = xl.produce(ctx)
    assert plates_swept == [len(stopped) - finished_first] + [len(g) for _, g in groups[2:]]
    _assert_the_whole_synthetic_ladder(again, groups, tmp_path)


def test_plates_the_run_cache_holds_are_taken_without_their_beds_in_one_write(
        tmp_path, monkeypatch):
    """No dataset yet, the run cache holding the first group's plates: the relaunch sweeps
    none of that group's scenes (its beds neither), writes the dataset once for those plates
    and then once per plate it runs, and the ladder ends as the synthetic one."""
    specs, results = _synthetic_results(tmp_path)
    by_hash = {xl.spec_hash(s): r for s, r in zip(specs, results, strict=True)}
    groups = xl.rungs()
    folders, first_group = {}, set()
    for k, c in enumerate(xl.cases()):
        spec, beds, plate = xl.scenes(TABLES, "paper", c, tmp_path)
        folders[str(plate.folder)] = xl.spec_hash(spec)
        if k < len(groups[0][1]):
            first_group |= {str(plate.folder)} | {str(b.folder) for b in beds}
            plate.result_path.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(by_hash[xl.spec_hash(spec)], plate.result_path)
    cached = {f for f in first_group if f in folders}
    swept, writes = [], []

    def run_scenes(scenes, on_done, **kw):
        swept.append({str(s.folder) for s in scenes})
        return _report(scenes, [s.result_path if s.script in BED_SCRIPTS
                                else by_hash[folders[str(s.folder)]] for s in scenes], on_done)

    def ensure_dataset(path, spec, compute, **kw):
        writes.append(len(spec["runs"]))
        return real_ensure(path, spec, compute, **kw)

    real_ensure = xl.ensure_dataset
    monkeypatch.setattr(xl.runner, "scene_reusable", lambda s: str(s.folder) in cached)
    monkeypatch.setattr(xl.runner, "run_scenes", run_scenes)
    monkeypatch.setattr(xl, "ensure_dataset", ensure_dataset)
    monkeypatch.setattr(xl.xc, "engine_source", lambda engines, log: "LAMMPS (test)")
    ctx = SimpleNamespace(tier="paper", tables=TABLES, data_dir=tmp_path, force=False,
                          executor=None, progress=False, log=lambda m: None)
    (path,) = xl.produce(ctx)
    assert len(swept) == len(groups) - 1
    assert not swept[0] & first_group
    assert not any(sweep & cached for sweep in swept)
    n = len(groups[0][1])
    assert writes == list(range(n, len(xl.cases()) + 1))
    _assert_the_whole_synthetic_ladder(path, groups, tmp_path)


def test_a_ladder_short_of_f_1_is_not_measured_and_says_how_far_it_got(tmp_path):
    specs, results = _synthetic_results(tmp_path)
    n = sum(len(g) for _, g in xl.rungs()[:3])  # f = 0.01, f = 0.1, the cross-engine check
    ds = xl.build_dataset(TABLES, "paper", specs[:n], results[:n])
    ensure_dataset(xl.dataset_path(tmp_path, "paper"), {"kind": "synthetic"},
                   lambda: (ds, "synthetic ladder", "test"), log=lambda m: None)
    row = _ladder_row(tmp_path)
    assert row.verdict == "not measured"
    assert "reaches f = 0.1 so far (xi(39.2)/xi(9.8) 4" in row.measured
    assert "f = 1 rung is not done" in row.measured


def test_a_ladder_inside_its_f_1_rung_is_not_measured_and_counts_its_plates(tmp_path):
    specs, results = _synthetic_results(tmp_path)
    """Before the g = 9.8 plates are all in, nothing; then each ratio whose plates are all
    in, and how far the others have got (the f = 1 rung runs 39.2, 9.8, then 1.62)."""
    n = sum(len(g) for _, g in xl.rungs()[:3])  # f = 0.01, f = 0.1, the cross-engine check
    for extra, measured, verdict in (
            (5, "holds 2 of the 3 plates at g = 9.8 of its f = 1 rung", "not measured"),
            (8, "xi(39.2)/xi(9.8) 4 [", "xi(39.2)/xi(9.8) consistent, xi(1.62)/xi(9.8) not "
                                        "measured")):
        ds = xl.build_dataset(TABLES, "paper", specs[:n + extra], results[:n + extra])
        assert xl.plates_done(ds, 1.0) == (extra, 9)
        # the f = 1 rung runs 39.2, 9.8, then 1.62, three seeds each
        assert [xl.plates_done(ds, 1.0, g) for g in xl.GRAVITIES] == [
            (min(max(extra - 3 * k, 0), 3), 3) for k in range(3)]
        folder = tmp_path / str(extra)
        ensure_dataset(xl.dataset_path(folder, "paper"), {"kind": "synthetic"},
                       lambda ds=ds: (ds, "synthetic ladder", "test"), log=lambda m: None)
        row = _ladder_row(folder)
        assert row.verdict == verdict
        assert measured in row.measured
    assert "xi(1.62)/xi(9.8): 2 of its 3 plates at g = 1.62 so far" in row.measured


def test_a_group_added_to_the_ladder_runs_alone_and_the_others_come_from_the_dataset(
        tmp_path, monkeypatch):
    """A dataset made before the cross-engine check was in the ladder: a relaunch sweeps that
    group only and takes every other one from the dataset, whichever its place."""
    specs, results = _synthetic_results(tmp_path)
    by_hash = {xl.spec_hash(s): r for s, r in zip(specs, results, strict=True)}
    full = xl.rungs()
    without = [g for g in full if g[0] != f"cross-engine f={xl.CROSS_ENGINE_STIFFNESS:g}"]
    swept = []

    def run_scenes(scenes, on_done, **kw):
        plates = [s for s in scenes if s.script not in BED_SCRIPTS]
        swept.append({s.name.split(" ")[1] for s in plates})
        made = iter(by_hash[xl.spec_hash(xc.run_spec(TABLES, "paper", c))]
                    for c in current[len(swept) - 1][1])
        return _report(scenes, [s.result_path if s.script in BED_SCRIPTS else next(made)
                                for s in scenes], on_done)

    monkeypatch.setattr(xl.runner, "run_scenes", run_scenes)
    monkeypatch.setattr(xl.xc, "engine_source", lambda engines, log: "LAMMPS (test)")
    ctx = SimpleNamespace(tier="paper", tables=TABLES, data_dir=tmp_path, force=False,
                          executor=None, progress=False, log=lambda m: None)
    current = without
    monkeypatch.setattr(xl, "rungs", lambda tables=None, tier="paper": without)
    xl.produce(ctx)
    assert len(swept) == len(without)
    swept.clear()
    current = [g for g in full if g not in without]
    monkeypatch.setattr(xl, "rungs", lambda tables=None, tier="paper": full)
    (path,) = xl.produce(ctx)
    assert swept == [{xl.CROSS_ENGINE_CASE}]
    assert xl.groups_done(tmp_path, "paper", TABLES) == [label for label, _ in full]
    assert dataset_problem(path, _spec_of(full)) is None


@pytest.mark.parametrize("tier, measured_by", [("paper", "xi_ladder"), ("quick", "xi_calibration"),
                                               ("smoke", "xi_calibration")])
def test_figure_xi_measures_on_the_ladder_at_a_lammps_tier(tier, measured_by, tmp_path,
                                                           monkeypatch):
    """``figure xi`` at the paper tier (LAMMPS) is the ladder, not the YADE calibration's
    soft-contact stiffness ladder run at f = 1; at a YADE tier it is the calibration; the
    section drawn is the one of the dataset produced."""
    from replication.pipeline import STEPS
    from replication.runs import xi_measurement

    called = []
    for name in ("xi_ladder", "xi_calibration"):
        monkeypatch.setattr(getattr(xi_measurement, name), "produce",
                            lambda ctx, workers=None, name=name: called.append(name) or [])
    ctx = SimpleNamespace(tier=tier, tables=TABLES, data_dir=tmp_path, fig_dir=tmp_path,
                          force=False, executor=None, progress=False, log=lambda m: None)
    assert STEPS["xi"].run_produce(ctx) == []
    assert called == [measured_by]
    # the section reads the dataset the measure wrote (here absent: it names that file)
    text = STEPS["xi"].run_plot(ctx).markdown
    other = {"xi_ladder": "xi_calibration", "xi_calibration": "xi_ladder"}[measured_by]
    assert measured_by in text and other not in text, text
