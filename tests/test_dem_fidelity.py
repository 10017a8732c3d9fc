"""The fidelity ladder: its specs, error measures, overlap estimates and its dataset's assembly (no YADE run)."""
import dataclasses
import math

import numpy as np
import pytest
import xarray as xr

from replication.datasets import read_dataset
from replication.datasets.netcdf import _store_checksum
from replication.dem import fidelity, fidelity_error, overlap, tiers
from replication.tables import load_tables


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def test_rungs_change_only_what_they_say(tables):
    base = tiers.run_specs(tables, "walking", "quick")
    for r in fidelity.LADDER:
        specs = fidelity.rung_specs(tables, "walking", r)
        for size in ("small", "big"):
            s, q = specs[size], base[size]
            assert s.bed.contact.stiffness_factor == r.stiffness_factor
            assert s.bed.depth_L == r.bed_depth_L and s.bed.seed == r.seed
            assert s.window == r.window
            assert s.duration_t_tilde == r.duration_t_tilde <= fidelity.STUDY_DURATION_T_TILDE
            assert s.bed.stiffened_from == r.stiffened_from
            assert s.bed.rest_hold == r.rest_hold
            assert s.bed.settle_step_factor == r.settle_step_factor
            # the physics of the test is the quick tier's
            assert (s.M, s.omega, s.bed.g, s.bed.L) == (q.M, q.omega, q.bed.g, q.bed.L)
            assert s.hub_height_L == q.hub_height_L and s.start_x_L == q.start_x_L


def test_paper_rung_has_the_papers_contacts_on_the_references_beds_stiffened(tables):
    paper, ref = fidelity.rung(fidelity.PAPER), fidelity.rung(fidelity.REFERENCE)
    assert paper.stiffness_factor == 1.0 and paper.dt_factor == ref.dt_factor
    assert paper.stiffened_from == ref.stiffness_factor
    for mode in paper.modes:
        for size, spec in fidelity.rung_specs(tables, mode, paper).items():
            soft = fidelity.rung_specs(tables, mode, ref)[size].bed
            assert spec.bed.parent == soft  # the very bed the reference runs on, then stiffened


def test_held_paper_rung_holds_the_held_references_beds_stiffened(tables):
    """The held pair of references: the same soft bed; the paper rung stiffens it to f = 1 and
    then holds it, the reference holds it at f = 0.1, for the same time."""
    paper, ref = fidelity.rung(fidelity.PAPER_HELD), fidelity.rung(fidelity.REFERENCE_HELD)
    assert paper.stiffness_factor == 1.0 and paper.stiffened_from == ref.stiffness_factor
    assert paper.rest_hold == ref.rest_hold is not None
    assert paper.duration_t_tilde == fidelity.rung(fidelity.PAPER).duration_t_tilde
    for mode in paper.modes:
        for size, spec in fidelity.rung_specs(tables, mode, paper).items():
            held_soft = fidelity.rung_specs(tables, mode, ref)[size].bed
            stiff = spec.bed.parent
            assert spec.bed.builder == "rest_bed.py" and stiff.builder == "stiffen_bed.py"
            assert stiff.parent == held_soft.parent  # both start from the one soft bed
            assert stiff.parent == fidelity.rung_specs(
                tables, mode, fidelity.rung(fidelity.REFERENCE))[size].bed


def test_rung_names_are_unique_and_reference_is_a_rung():
    names = [r.name for r in fidelity.LADDER]
    assert len(set(names)) == len(names)
    assert fidelity.rung(fidelity.REFERENCE).group == "stiffness"
    with pytest.raises(ValueError, match="rung"):
        fidelity.rung("nope")


def _synthetic(ref, other, t):
    """A two-rung dataset with P_tilde = ref(t) / other(t), V_tilde = 1 + the same."""
    rungs = ["ref", "other"]
    shape = (2, 1, 1, len(t))
    P = np.stack([ref, other]).reshape(shape)
    ds = xr.Dataset(
        {"t_tilde": (("rung", "mode", "size", "sample"), np.broadcast_to(t, shape).copy()),
         "P_tilde": (("rung", "mode", "size", "sample"), P),
         "V_tilde": (("rung", "mode", "size", "sample"), 1.0 + P)},
        coords={"rung": rungs, "mode": ["walking"], "size": ["small"],
                "group": ("rung", ["stiffness", "stiffness"]),
                "stiffness_factor": ("rung", [1.0, 0.1]), "seed": ("rung", [1, 1])})
    ds.attrs["reference_rung"] = "ref"
    return ds


def test_error_measures_of_a_known_perturbation():
    t = np.linspace(0.05, 3.0, 60)
    ref = np.sin(2 * np.pi * t / 3.0) + 0.5  # mean 0.5 over whole periods (sampled)
    other = ref + 0.1  # a constant offset: mean error 0.1, curve error 0.1, all relative to ref
    ds = _synthetic(ref, other, t)
    e = fidelity_error.compare(ds, "other", "ref", "walking", "small", "P_tilde")
    rms = math.sqrt(np.mean(ref**2))
    assert e["mean_rel"] == pytest.approx(0.1 / abs(ref.mean()), rel=1e-12)
    assert e["mean_over_rms"] == pytest.approx(0.1 / rms, rel=1e-12)
    assert e["curve_rms"] == pytest.approx(0.1 / rms, rel=1e-12)
    same = fidelity_error.compare(ds, "ref", "ref", "walking", "small", "P_tilde")
    assert same["mean_rel"] == 0 and same["curve_rms"] == 0


def test_error_over_the_first_part_of_the_window():
    t = np.linspace(0.05, 3.0, 60)
    ref = np.ones_like(t)
    other = np.where(t <= 1.0, 1.2, 5.0)  # 20 % high up to t~ = 1, far off after
    e = fidelity_error.compare(_synthetic(ref, other, t), "other", "ref", "walking", "small",
                               "P_tilde", t_max=1.0)
    assert e["mean_rel"] == pytest.approx(0.2, rel=1e-12)
    assert e["curve_rms"] == pytest.approx(0.2, rel=1e-12)
    with pytest.raises(ValueError, match="t_max"):
        fidelity_error.compare(_synthetic(ref, other, t), "other", "ref", "walking", "small",
                               "P_tilde", t_max=0.06)


def test_a_sample_rounded_past_t_max_stays_in_the_window():
    """Rungs round the sample interval to whole steps: the paper rung's last sample falls at
    t~ = 1.0000033, a few steps past 1; it belongs to [0, 1], the next one does not."""
    t = np.arange(1, 41) * 0.05 * (1 + 3.3e-6)
    ref = np.ones_like(t)
    other = np.where(np.arange(40) < 20, 1.1, 9.0)  # 10 % high on the first 20 samples
    e = fidelity_error.compare(_synthetic(ref, other, t), "other", "ref", "walking", "small",
                               "P_tilde", t_max=1.0)
    assert e["mean_rel"] == pytest.approx(0.1, rel=1e-12)  # exactly the 20 samples to t~ = 1


def test_a_tier_run_is_compared_as_a_rung():
    """A DEM pair dataset's test against a ladder rung: the same measures as for a rung."""
    t = np.linspace(0.05, 3.0, 60)
    ref = np.sin(2 * np.pi * t / 3.0) + 0.5
    ds = _synthetic(ref, ref, t)
    long_t = np.linspace(0.05, 8.0, 160)  # the tier's run is longer than the rung
    y = np.where(long_t <= 3.0 + 1e-9, np.sin(2 * np.pi * long_t / 3.0) + 0.6, 7.0)
    pair = xr.Dataset({"t_tilde": (("size", "sample"), long_t[None, :]),
                       "P_tilde": (("size", "sample"), y[None, :])},
                      coords={"size": ["small"]}, attrs={"mode": "walking", "tier": "quick"})
    e = fidelity_error.compare_run(pair, ds, "ref", "small", "P_tilde", t_max=3.0)
    assert e["mean_rel"] == pytest.approx(0.1 / abs(ref.mean()), rel=1e-9)
    assert e["curve_rms"] == pytest.approx(0.1 / math.sqrt(np.mean(ref**2)), rel=1e-9)


def test_a_rung_the_dataset_predates_is_not_there():
    t = np.linspace(0.05, 3.0, 60)
    ds = _synthetic(np.ones_like(t), np.ones_like(t), t)
    assert fidelity_error.has_run(ds, "ref", "walking", "small")
    assert not fidelity_error.has_run(ds, "a rung added later", "walking", "small")


def test_the_quick_trudging_run_is_its_rung_from_the_committed_datasets(tables):
    """The quick tier's trudging scene is rung f=0.02 (paper_tables.yaml: f = 0.02, 0.7 L, as
    built): its committed 16 t~ run, read as a rung, has that rung's errors against the
    reference (YADE at one thread repeats a scene step for step)."""
    from replication.dem.fidelity_summary import quick_rung
    from replication.runs import dem_pairs

    assert quick_rung(tables, "trudging") == "f=0.02"
    assert quick_rung(tables, "walking") is None  # its beds are held; no rung holds them so
    from pathlib import Path

    data = Path(__file__).resolve().parents[1] / "data"
    ds = read_dataset(data / "dem_fidelity.nc")
    pair = read_dataset(dem_pairs.dataset_path(data, "trudging", "quick"))
    d = fidelity.rung(fidelity.REFERENCE).duration_t_tilde
    for size in ("small", "big"):
        for q in fidelity_error.QUANTITIES:
            tier = fidelity_error.compare_run(pair, ds, fidelity.REFERENCE, size, q, t_max=d)
            rung = fidelity_error.compare(ds, "f=0.02", fidelity.REFERENCE, "trudging", size, q)
            assert tier["mean_rel"] == pytest.approx(rung["mean_rel"], rel=1e-12, abs=1e-15)
            assert tier["curve_rms"] == pytest.approx(rung["curve_rms"], rel=1e-12)


def test_a_phase_shift_shows_in_the_curve_not_in_the_mean():
    t = np.linspace(0.0, 3.0, 61)[1:]
    ref = np.sin(2 * np.pi * t / 1.5)
    other = np.sin(2 * np.pi * t / 1.5 + 0.5)
    e = fidelity_error.compare(_synthetic(ref, other, t), "other", "ref", "walking", "small",
                               "P_tilde")
    assert abs(e["mean_over_rms"]) < 1e-9
    # sin(x + a) - sin(x) = 2 sin(a/2) cos(x + a/2): over whole periods its RMS is
    # 2 |sin(a/2)| times the RMS of sin(x)
    assert e["curve_rms"] == pytest.approx(2 * math.sin(0.25), rel=1e-6)


def test_different_sampling_is_refused():
    t = np.linspace(0.05, 3.0, 60)
    ds = _synthetic(np.ones_like(t), np.ones_like(t), t)
    ds["t_tilde"][1] = ds["t_tilde"][1] * 1.01
    with pytest.raises(ValueError, match="sample at different"):
        fidelity_error.compare(ds, "other", "ref", "walking", "small", "P_tilde")


def test_overlap_scales_between_the_tests_of_a_pair(tables):
    """Same grains, 4 g, 4/3 L, M x 1.764 (the tabulated 16/9), omega x sqrt(3): the bed overlap
    grows as g L (16/3) and the bar's static one as M g; both are linear in 1/f."""
    specs = tiers.run_specs(tables, "trudging", "quick")
    s, b = (overlap.estimates(specs[k]) for k in ("small", "big"))
    pair = tables.dem.pairs["trudging"]
    assert b["bed"] / s["bed"] == pytest.approx(pair.big.g * pair.big.L / (pair.small.g * pair.small.L),
                                                rel=1e-12)
    assert b["bar_static"] / s["bar_static"] == pytest.approx(
        pair.big.M * pair.big.g / (pair.small.M * pair.small.g), rel=1e-12)
    f = specs["small"].bed.contact.stiffness_factor
    soft = dataclasses.replace(specs["small"].bed.contact, stiffness_factor=0.5 * f)
    s2 = overlap.estimates(dataclasses.replace(specs["small"],
                                               bed=dataclasses.replace(specs["small"].bed, contact=soft)))
    assert s2["bar_static"] / s["bar_static"] == pytest.approx(2.0, rel=1e-12)  # f / (f / 2)
    assert s2["impact"] / s["impact"] == pytest.approx(math.sqrt(2.0), rel=1e-12)


def test_bar_static_overlap_by_hand(tables):
    spec = tiers.run_specs(tables, "trudging", "quick")["big"]
    m = tables.dem.material
    k = m.k_n * spec.bed.contact.stiffness_factor
    d = m.r_min + m.r_max  # mean diameter of uniform radii
    assert overlap.estimates(spec)["bar_static"] == pytest.approx(224.0e-6 * 39.2 / 2 / k / d,
                                                                  rel=1e-3)


def test_settle_budget_grows_with_stiffness_and_weak_gravity(tables):
    # a soft bed (f = 0.002): the budget grows as 1 / settle_dt, i.e. as sqrt(1 / 0.002) = 22
    bed = tiers.run_specs(tables, "walking", "quick", stiffness_factor=0.002)["small"].bed
    stiff = dataclasses.replace(bed, contact=dataclasses.replace(bed.contact, stiffness_factor=1.0))
    moon = dataclasses.replace(bed, g=1.62)
    assert stiff.max_settle_steps > 10 * bed.max_settle_steps
    assert moon.max_settle_steps > bed.max_settle_steps
    assert bed.max_settle_steps >= 100_000


def test_committed_fidelity_dataset_matches_the_ladder(tables):
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "data" / "dem_fidelity.nc"
    if not path.is_file():
        pytest.skip("data/dem_fidelity.nc not produced (python -m replication figure fidelity)")
    ds = read_dataset(path)
    assert list(ds["rung"].values) == [r.name for r in fidelity.LADDER]
    assert ds.attrs["reference_rung"] == fidelity.REFERENCE
    missing = set() if ds.attrs["missing_runs"] == "none" else set(ds.attrs["missing_runs"].split("; "))
    for rung in ds["rung"].values:
        for mode in ds["mode"].values:
            for size in ds["size"].values:
                key = f"{rung}|{mode}|{size}"
                wall = float(ds["run_wall_time"].sel(rung=rung, mode=mode, size=size))
                if mode not in fidelity.rung(str(rung)).modes:  # not a run of this rung
                    assert key not in missing and not np.isfinite(wall), key
                    continue
                # a run is either in the dataset (with its cost) or named as missing
                assert (key in missing) == (not np.isfinite(wall)), key
                assert key in missing or wall > 0
    assert not any(k.startswith(f"{fidelity.REFERENCE}|") for k in missing)
    # every rung was sampled on the reference's clock, to within the tolerance of the measures
    t = ds["t_tilde"].values
    ref = t[[list(ds["rung"].values).index(fidelity.REFERENCE)]]
    n = min(t.shape[-1], int(np.isfinite(ref).sum(axis=-1).min()))
    drift = np.nanmax(np.abs(t[..., :n] - ref[..., :n]))
    assert drift < fidelity_error.SAMPLE_TOLERANCE * fidelity.STUDY_SAMPLE_T_TILDE


def _committed_copy(tmp_path, edit=None):
    """A copy of the committed dem_fidelity.nc in an empty data folder (no cache), its
    ``spec_json`` edited by ``edit(spec)`` if given; skips without the dataset or YADE."""
    import json
    import shutil
    from pathlib import Path

    from replication.runs import dem_fidelity

    src = Path(__file__).resolve().parents[1] / "data" / "dem_fidelity.nc"
    if not src.is_file():
        pytest.skip("data/dem_fidelity.nc not produced (python -m replication figure fidelity)")
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (the dataset's source names its version)")
    ds = read_dataset(src)
    if edit is not None:
        spec = json.loads(ds.attrs["spec_json"])
        edit(spec)
        ds.attrs["spec_json"] = json.dumps(spec)
    ds.to_netcdf(dem_fidelity.dataset_path(tmp_path))
    _store_checksum(dem_fidelity.dataset_path(tmp_path))  # read_dataset refuses a file without
    return read_dataset(src)


def test_assembly_without_the_cache_keeps_the_runs_of_the_dataset_there(tables, tmp_path):
    """No raw result in the cache: every finished run comes back from the dataset unchanged,
    and the runs it lacked stay missing."""
    from replication.runs import dem_fidelity

    before = _committed_copy(tmp_path)
    after = read_dataset(dem_fidelity.write_finished(tables, tmp_path, log=lambda m: None))
    assert after.attrs["missing_runs"] == before.attrs["missing_runs"]
    assert after.attrs["spec_hash"] == before.attrs["spec_hash"]
    for name in ("P_tilde", "V_tilde", "run_wall_time", "n_steps"):
        np.testing.assert_array_equal(after[name].values, before[name].values, err_msg=name)
    kept = after.attrs["runs_from_previous_dataset"]
    assert f"{fidelity.REFERENCE}|walking|small" in kept
    # each rung says whether its beds were held, and for how long
    holds = after["rest_hold"].sel(rung=["f=0.05 held", fidelity.REFERENCE]).values
    assert holds[0] == 5.0 and np.isnan(holds[1])


def test_a_run_whose_spec_or_code_changed_is_not_taken_from_the_dataset(tables, tmp_path):
    from replication.runs import dem_fidelity

    key = f"{fidelity.REFERENCE}|walking|small"

    def longer(spec):
        spec["runs"][key]["duration_t_tilde"] += 1.0

    _committed_copy(tmp_path, longer)
    after = read_dataset(dem_fidelity.write_finished(tables, tmp_path, log=lambda m: None))
    assert key in after.attrs["missing_runs"].split("; ")
    assert np.isnan(after["P_tilde"].sel(rung=fidelity.REFERENCE, mode="walking",
                                          size="small").values).all()

    def other_code(spec):
        spec["code"] = {"bar_wheel.py": "another scene"}

    _committed_copy(tmp_path, other_code)
    after = read_dataset(dem_fidelity.write_finished(tables, tmp_path, log=lambda m: None))
    assert "runs_from_previous_dataset" not in after.attrs
    assert np.isnan(after["P_tilde"].values).all()


def test_the_cheapest_stiffness_rung_within_the_target_is_named():
    """The reference and the paper's rung are left out; the others come cheapest first with
    their largest |mean rel| and their cost relative to the reference's."""
    from replication.dem import fidelity
    from replication.dem.fidelity_summary import TARGET, rung_costs

    def row(rung, steps, err, group="stiffness"):
        return {"rung": rung, "group": group, "particle_steps": steps,
                "P_tilde": {"mean_rel": err}, "V_tilde": {"mean_rel": -err / 2}}

    rows = [row(fidelity.REFERENCE, 100.0, 0.0), row(fidelity.PAPER, 300.0, 0.0),
            row("cheap", 10.0, 2 * TARGET), row("dear", 50.0, TARGET / 2),
            row("seed", 1.0, 0.0, group="seed")]
    rungs, cheapest = rung_costs(rows)
    assert rungs == [("cheap", 2 * TARGET, 10.0), ("dear", TARGET / 2, 2.0)]
    assert cheapest == "dear"
    assert rung_costs(rows[:3])[1] is None
