"""The table of DEM variants: a knob and a study are each one row.

A synthetic knob (the hub's start height) and a synthetic study (walking at two of them) are
added as one row each, the study with one entry of ``replication.report.studies.REPORTS`` and
its notes; the dataset names, titles, the command line's ``--set``, the producer, the overview,
the pipeline's steps, the one study figure and the report's parts take them up with nothing else
changed.  The rows already there: ``test_dem_studies.py``.
"""
import dataclasses

import pytest

from replication import pipeline
from replication.context import RunContext
from replication.datasets import write_dataset
from replication.dem import knobs, tiers, variants
from replication.dem.variants import STUDIES, Study, Variant
from replication.figures import dem_study
from replication.report import studies, template
from replication.report.markdown import table
from replication.runs import dem_pairs
from replication.tables import load_tables

HUB = knobs.Knob("hub_height_L", "hub", float, lambda v: v > 0.0,
                 "give the hub's start height in units of L, > 0",
                 lambda v: f"_hub{v:g}", lambda v: f"hub {v:g} L up",
                 lambda v, base, got: {"run.hub_height_L": float(v)},
                 lambda spec: spec.hub_height_L)


@pytest.fixture
def with_hub_knob(monkeypatch):
    """The knob table with one more row, and a study of it."""
    table = knobs.KNOBS + (HUB,)
    monkeypatch.setattr(knobs, "KNOBS", table)
    monkeypatch.setattr(knobs, "BY_NAME", {k.name: k for k in table})
    monkeypatch.setattr(knobs, "BY_FLAG", {k.flag: k for k in table})
    study = Study("hub", "hub_height_L", (Variant.of("walking", hub_height_L=0.1),
                                          Variant.of("walking", hub_height_L=0.2, seed=3)))
    monkeypatch.setitem(STUDIES, "hub", study)
    return study


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def test_a_new_knob_is_one_row(tables, with_hub_knob):
    v = Variant.of("walking", hub_height_L=0.1, stiffness_factor=0.05)
    runs = v.specs(tables, "smoke")
    own = tiers.run_specs(tables, "walking", "smoke")
    for size in ("small", "big"):
        assert runs[size].hub_height_L == 0.1
        assert dataclasses.replace(runs[size], hub_height_L=own[size].hub_height_L,
                                   bed=own[size].bed) == own[size]
    assert v.path("d", "smoke").name == "dem_walking_f0.05_hub0.1_smoke.nc"
    assert v.words() == "stiffness factor 0.05, hub 0.1 L up"
    assert knobs.parse_settings(["hub=0.3", "seed=2"]) == {"hub_height_L": 0.3, "seed": 2}
    with pytest.raises(ValueError, match="hub_height_L: -1.0; give the hub's start height"):
        Variant.of("walking", hub_height_L=-1.0)


def test_a_new_study_is_one_row(tmp_path, monkeypatch, with_hub_knob):
    """The one producer makes the study's pairs and the tier's own pair they are set beside;
    the overview lists them after the other studies' rows."""
    asked = []
    monkeypatch.setattr(dem_pairs, "reuse_costly", lambda path, spec, **kw: asked.append(
        (path.name, spec)) or True)
    ctx = RunContext(tier="quick", force=False, data_dir=tmp_path, fig_dir=tmp_path,
                     tables=load_tables(), log=lambda m: None)
    paths = dem_pairs.produce_study(ctx, "hub")
    assert [p.name for p in paths] == ["dem_walking_hub0.1_quick.nc",
                                       "dem_walking_seed3_hub0.2_quick.nc"]
    assert [n for n, _ in asked] == ["dem_walking_quick.nc"] + [p.name for p in paths]
    hubs = [spec["runs"]["small"]["hub_height_L"] for _, spec in asked]
    assert hubs == [tiers.HUB_HEIGHT_L, 0.1, 0.2]
    rows = [v.path("", "quick").name for v in variants.overview("quick") if v.mode == "walking"]
    assert rows[-2:] == [p.name for p in paths]


def _hub_table(ctx, sets, agr) -> list[str]:
    return table(("mode", "hub", "P~ big/small"),
                 [(m, f"{v.get('hub_height_L'):g}", f"{a['P_tilde']['ratio']:.2f}")
                  for m, by in agr.items() for v, a in by.items()])


HUB_NOTES = "The walking pair started from two hub heights."


@pytest.fixture
def hub_report(monkeypatch, with_hub_knob):
    """The synthetic study's entry of ``REPORTS``, and its notes."""
    report = studies.StudyReport("hub", "Hub height", lambda v: f"hub {v.get('hub_height_L'):g} L",
                                 "pairs by hub", _hub_table)
    monkeypatch.setattr(studies, "REPORTS", (*studies.REPORTS, report))
    read = studies.read_notes
    monkeypatch.setattr(studies, "read_notes", lambda relative: HUB_NOTES
                        if relative == "docs/studies/hub.md" else read(relative))
    return report


def test_a_new_study_is_drawn_by_the_one_study_figure(tmp_path, hub_report, synthetic_pair):
    """The study figure reads each pair of the study's row beside the tier's own, names each by
    the compared knob's value (the tier's own read from the spec its dataset stores), draws
    ``dem_hub.png``, names what is missing and lays out the entry's table."""
    ctx = RunContext(tier="quick", force=False, data_dir=tmp_path / "data",
                     fig_dir=tmp_path / "figures", tables=load_tables(), log=lambda m: None)
    for v, factor in ((Variant("walking"), 1.1), (STUDIES["hub"].variants[0], 1.2)):
        ds, _ = synthetic_pair(factor, 1.0)
        write_dataset(ds, v.path(ctx.data_dir, "quick"), title="synthetic", source="test",
                      spec=tiers.pair_spec(v.specs(ctx.tables, "quick")), wall_time_s=0.0)
    section = dem_study.plot(ctx, "hub")
    lines = section.markdown.splitlines()
    assert lines[0] == ("Tier `quick`; datasets `dem_walking_hub0.1_quick.nc`, "
                        "`dem_walking_seed3_hub0.2_quick.nc` (`replication.runs.dem_pairs`). "
                        "Reproduce: `python -m replication figure dem_hub --tier quick`.")
    assert lines[2].startswith("Missing: walking hub 0.2 L: ")
    assert lines[4:] == ["| mode | hub | P~ big/small |", "|---|---|---|",
                         f"| walking | {tiers.HUB_HEIGHT_L:g} | 1.10 |", "| walking | 0.1 | 1.20 |"]
    assert section.figures[0].name == "dem_hub.png" and section.figures[0].is_file()


def test_a_new_study_has_its_step_and_its_part_of_the_report(hub_report, tmp_path):
    """Its step comes from its entry; its part of appendix B follows the other studies', with
    its notes as its prose, and the parts after it move down by one."""
    (step,) = pipeline.study_steps([hub_report]).values()
    assert (step.figure, step.title, step.produce, step.plot) == (
        "dem_hub", "Hub height", dem_pairs.produce_study, dem_study.plot)
    assert step.produce_kwargs == step.plot_kwargs == {"study": "hub"}
    parts = template.studies_parts()
    keys = [p.key for p in parts]
    n = sum(not r.after for r in studies.REPORTS)  # the overview, then appendix B's studies
    assert keys[n] == "dem_hub" and keys[n + 1:] == ["engines", "rft_dem"]
    assert [p.number for p in parts] == [f"B.{i}" for i in range(1, len(parts) + 1)]
    assert parts[n].intro == HUB_NOTES


@pytest.mark.parametrize("knob", [k for k in knobs.KNOBS if k.read], ids=lambda k: k.name)
def test_a_knob_reads_back_the_value_it_sets(tables, knob):
    value = {"seed": 3, "twin": "paper"}.get(knob.name, 0.5)
    spec = Variant.of("walking", **{knob.name: value}).specs(tables, "smoke")["small"]
    assert knob.read(spec) == (value if isinstance(value, str) else pytest.approx(value, rel=1e-12))


def test_the_extreme_cases_knobs_are_rows_too(tables):
    """Mass, omega and the gravity twin set both tests of a pair, from the command line too; the
    twin keeps each test's g~ = g / (L omega^2)."""
    assert knobs.parse_settings(["mass=10", "omega=3", "gravity=1.62"]) == {
        "mass_factor": 10.0, "omega_factor": 3.0, "gravity": 1.62}
    own = tiers.run_specs(tables, "walking", "smoke")
    faster = Variant.of("walking", mass_factor=10.0, omega_factor=3.0).specs(tables, "smoke")
    moon = Variant.of("walking", gravity=1.62)
    for size in tiers.SIZES:
        a, b, c = own[size], faster[size], moon.specs(tables, "smoke")[size]
        assert (b.M, b.omega) == (10.0 * a.M, 3.0 * a.omega)
        assert (c.bed.g, c.M, c.bed.L) == (pytest.approx(1.62), a.M, a.bed.L)
        assert c.bed.g / (c.bed.L * c.omega**2) == pytest.approx(
            a.bed.g / (a.bed.L * a.omega**2), rel=1e-12)
    assert moon.path("", "smoke").name == "dem_walking_g1.62_smoke.nc"
    assert moon.words() == "the scaled twin at g = 1.62 m/s^2"


def test_the_paper_tier_beds_trudging_twice_as_deep_as_the_other_modes(tables):
    depth = {m: {s: r.bed.depth_L for s, r in tiers.run_specs(tables, m, "paper").items()}
             for m in ("walking", "trudging", "skipping")}
    assert depth == {"walking": {"small": 1.0, "big": 1.0},
                     "trudging": {"small": 2.0, "big": 2.0},
                     "skipping": {"small": 1.0, "big": 1.0}}


def test_the_depth_study_changes_the_paper_trudging_bed_depth_alone(tables):
    (shallow,) = STUDIES["depth"].at("paper")
    assert STUDIES["depth"].at("quick") == ()
    assert shallow.path("", "paper").name == "dem_trudging_d1_paper.nc"
    own = tiers.run_specs(tables, "trudging", "paper")
    for size, spec in shallow.specs(tables, "paper").items():
        assert spec.bed.depth_L == 0.5 * own[size].bed.depth_L
        assert dataclasses.replace(spec, bed=dataclasses.replace(
            spec.bed, depth_L=own[size].bed.depth_L)) == own[size]


@pytest.mark.parametrize("knob", knobs.KNOBS, ids=lambda k: k.name)
def test_every_knob_refuses_a_bad_value_naming_itself(knob):
    bad = {"window": 3.0, "snapshots": (2.0,), "seed": -1}.get(knob.name, float("nan"))
    with pytest.raises(ValueError, match=f"^{knob.name}: "):
        knob.check(bad)


def test_an_unknown_knob_or_flag_is_named():
    with pytest.raises(ValueError, match="depth_cm"):
        Variant.of("walking", depth_cm=3.0)
    with pytest.raises(ValueError, match="--set 'size=2'"):
        knobs.parse_settings(["size=2"])


def test_a_tiers_pair_is_produced_on_every_seed_of_the_tier(monkeypatch):
    """Figs. 6-8 at a tier with two seeds (the paper tier) produce the pair on both beds."""
    import types

    from replication.runs import dem_pairs
    from replication.tables import load_tables

    seen = []
    monkeypatch.setattr(dem_pairs, "produce_variants", lambda ctx, vs: seen.extend(vs) or [])
    tables = load_tables()
    ctx = types.SimpleNamespace(tables=tables, tier="paper")
    dem_pairs.produce(ctx, "walking")
    seeds = tables.modelling.dem_tiers["paper"].seeds
    assert len(seeds) >= 2
    assert [v.get("seed") for v in seen] == [None, *seeds[1:]]
    assert seen[0] == Variant.of("walking")


#: A value each knob refuses, as typed after ``--set NAME=`` (every numeric knob refuses -1).
BAD_TEXT = {"twin": "approximate", "window": "1/2", "snapshots": "2"}
#: Pair knobs checked end to end: the ones `launch --set` offers a user.
PAIR_KNOBS = [k for k in knobs.KNOBS if k.read is not None or k.on_pair is not None
              or k.name == "grain_scale"]


@pytest.mark.parametrize("knob", knobs.KNOBS, ids=lambda k: k.name)
def test_every_knob_refuses_a_bad_typed_value_naming_itself(knob):
    text = BAD_TEXT.get(knob.name, "-1")
    with pytest.raises(ValueError, match=knob.flag if knob.name == "window" else knob.name):
        knobs.parse_settings([f"{knob.flag}={text}"])


@pytest.mark.parametrize("knob", PAIR_KNOBS, ids=lambda k: k.name)
def test_launch_refuses_a_bad_knob_before_running_anything(tmp_path, capsys, knob):
    from replication import cli

    text = BAD_TEXT.get(knob.name, "-1")
    assert cli.main(["launch", "--tier", "smoke", "--set", f"{knob.flag}={text}",
                     "--data-dir", str(tmp_path)]) == 2
    assert knob.name in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("knob, value, tag", [
    ("seed", 2, "_seed2"), ("stiffness_factor", 0.02, "_f0.02"), ("bed_depth_L", 1.0, "_d1"),
    ("rest_hold", 0.0, "_asbuilt"), ("rest_hold", 5.0, "_hold5"),
    ("duration_t_tilde", 30.0, "_t30"), ("drawbar_ratio", 0.1, "_pull0.1"),
    ("grain_scale", 0.75, "_grains0.75"), ("twin", "exact", "_twin"),
    ("twin", "law-similar", "_lawsim")])
def test_a_dataset_name_carries_each_knob(knob, value, tag):
    assert knobs.dataset_path("d", "walking", "quick", **{knob: value}).name == \
        f"dem_walking{tag}_quick.nc"


def test_a_dataset_name_carries_the_knobs_in_the_tables_order():
    name = dem_pairs.dataset_path("d", "walking", "quick", 0.1, duration_t_tilde=30.0,
                                  rest_hold=0.0, bed_depth_L=1.0, stiffness_factor=0.02,
                                  seed=2).name
    assert name == "dem_walking_pull0.1_seed2_f0.02_d1_asbuilt_t30_quick.nc"
    with pytest.raises(ValueError, match="depth"):
        dem_pairs.dataset_path("d", "walking", "quick", depth=1.0)


@pytest.mark.parametrize("field, bad", [
    *(("stiffness_factor", v) for v in (0.0, -0.02, float("nan"), float("inf"))),
    *(("duration_t_tilde", v) for v in (0.0, -3.0, float("nan"), float("inf"))),
    ("bed_depth_L", 0.0), ("bed_depth_L", float("nan")), ("bed_depth_L", -0.7),
    ("rest_hold", -1.0), ("rest_hold", float("inf"))])
def test_a_bad_knob_value_names_the_field_in_the_specs(tables, field, bad):
    with pytest.raises(ValueError, match=field):
        tiers.run_specs(tables, "walking", "quick", **{field: bad})
