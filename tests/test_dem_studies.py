"""Every DEM study, row by row of ``replication.dem.variants.STUDIES``.

Each row names its datasets through the one naming function (the names below are the naming
rule, ``dem_<mode><tags>_<tier>.nc``, written out by hand), has its pipeline step and its part
of the report, and (where ``replication.report.studies`` declares it) its notes file, whose
text opens its part, and a table that builds from the committed datasets.  Each committed
variant is its base pair with the fields its knobs own changed, to the knobs' values, and
nothing else.  Then the statistics the studies' tables rest on, against known sets.
"""
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from replication import pipeline
from replication.context import RunContext, Section
from replication.datasets import is_current, read_dataset, spec_of
from replication.dem import tiers
from replication.dem.agreement import departure, half_turns_needed
from replication.dem.replicates import seed_spread
from replication.dem.variants import STUDIES
from replication.figures import dem_study
from replication.report import studies, template
from replication.runs import dem_pairs
from replication.tables import load_tables
from replication.vocabulary import TIERS

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data"
ROWS = list(STUDIES.values())
REPORTS = {r.name: r for r in studies.REPORTS}
#: The studies whose row names their step (not ``dem_<name>``).
OWN_STEP = {"drawbar": "drawbar_dem"}

#: {study: {tier: its datasets' names}}; a tier not named here has none of its variants.
NAMES = {
    "seeds": {t: [f"dem_walking_seed2_{t}.nc", f"dem_trudging_seed2_{t}.nc"]
              for t in ("smoke", "quick", "paper")},
    "stiffness": {"quick": ["dem_walking_f0.002_quick.nc", "dem_walking_f0.1_quick.nc",
                            "dem_walking_f0.05_d0.7_quick.nc", "dem_trudging_f0.1_quick.nc",
                            "dem_trudging_f0.05_hold5_quick.nc", "dem_skipping_f0.02_quick.nc"]},
    "duration": {"quick": ["dem_walking_t30_quick.nc", "dem_skipping_t30_quick.nc"]},
    "drawbar": {t: [f"dem_trudging_pull0.1_{t}.nc", f"dem_trudging_pull0.3_{t}.nc"]
                for t in ("smoke", "quick", "paper")},
    "depth": {"paper": ["dem_trudging_d1_paper.nc"]},
    "twin": {"paper": ["dem_walking_twin_paper.nc", "dem_trudging_twin_paper.nc",
                       "dem_skipping_twin_paper.nc", "dem_skipping_seed2_twin_paper.nc",
                       "dem_walking_lawsim_paper.nc",
                       "dem_walking_seed2_lawsim_paper.nc", "dem_trudging_lawsim_paper.nc",
                       "dem_trudging_seed2_lawsim_paper.nc", "dem_skipping_lawsim_paper.nc"]},
}


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def _name(study) -> str:
    return study.name


def test_every_row_is_named_here():
    assert list(NAMES) == list(STUDIES)
    assert set(REPORTS) == set(STUDIES)


@pytest.mark.parametrize("study", ROWS, ids=_name)
@pytest.mark.parametrize("tier", ["smoke", "quick", "paper"])
def test_a_row_names_its_datasets_through_the_one_function(study, tier):
    assert [v.path("", tier).name for v in study.at(tier)] == NAMES[study.name].get(tier, [])
    assert [v.path(DATA, tier) for v in study.at(tier)] == [
        dem_pairs.dataset_path(DATA, v.mode, tier, **v.kw) for v in study.at(tier)]


@pytest.mark.parametrize("study", ROWS, ids=_name)
def test_a_row_has_its_step(study):
    step = pipeline.STEPS[study.step]
    assert step.produce is dem_pairs.produce_study and step.produce_kwargs == {"study": study.name}
    assert step.in_all
    assert step.figure == OWN_STEP.get(study.name, f"dem_{study.name}")
    assert step.plot is dem_study.plot and step.plot_kwargs == {"study": study.name}
    assert step.title == REPORTS[study.name].title


def _rendered(tmp_path, key: str) -> str:
    """The report with one section of step ``key``: its part, from its heading to the next."""
    text = template.render(tier="quick", claims=[], sections=[Section("Title", "BODY", key=key)],
                           missing=[], fig_dir=tmp_path)
    assert "# Other sections" not in text, f"{key}: no part of the report places it"
    part = text.split("\n## ")[-1]  # the claims table's heading comes first, the section last
    return part.split("\n# ")[0]


@pytest.mark.parametrize("study", ROWS, ids=_name)
def test_a_row_has_its_part_of_the_report(study, tmp_path):
    part = _rendered(tmp_path, study.step)
    assert part.splitlines()[0].endswith("Title") and "BODY" in part


@pytest.mark.parametrize("report", studies.REPORTS, ids=lambda r: r.name)
def test_a_declared_study_opens_its_part_with_its_notes(report, tmp_path):
    notes = REPO / report.notes
    assert notes.is_file(), f"{report.name}: write its notes, {report.notes}"
    prose = notes.read_text().strip()
    assert prose and not prose.startswith("#")  # the part's heading is the step's title
    part = _rendered(tmp_path, report.step)
    heading, body = part.split("\n", 1)
    assert re.fullmatch(r"Title" if report.after else r"B\.\d+ Title", heading)
    assert " ".join(body.split()).startswith(" ".join(prose.split()) + " BODY")


def test_a_study_placed_in_the_body_follows_the_part_its_entry_names(monkeypatch):
    """The drawbar study's part follows the RFT drawbar part, out of appendix B; an entry
    naming no part of the body is refused."""
    assert REPORTS["drawbar"].after == "drawbar"
    body = [p.key for p in template.body_parts()]
    appendix = [p.key for p in template.studies_parts()]
    for r in studies.REPORTS:
        if r.after:
            assert body[body.index(r.after) + 1] == r.step and r.step not in appendix
        else:
            assert r.step in appendix and r.step not in body
    stray = studies.StudyReport("stray", "Stray", str, "stray", list, after="no_such_part")
    monkeypatch.setattr(studies, "REPORTS", (*studies.REPORTS, stray))
    with pytest.raises(ValueError, match="stray"):
        template.body_parts()


def _section(report, tmp_path):
    ctx = RunContext(tier="quick", force=False, data_dir=DATA, fig_dir=tmp_path,
                     tables=load_tables(), log=lambda m: None)
    return dem_study.plot(ctx, report.name)


@pytest.mark.parametrize("report", studies.REPORTS, ids=lambda r: r.name)
def test_a_declared_studys_table_builds_from_the_committed_datasets(report, tmp_path):
    """At the quick tier, from the tier it is shown from: one row per committed pair of each
    mode with two or more (its own pair and its variants), and the others named as missing."""
    study = report.study
    tier = study.shown_at("quick")
    assert tier == ("quick" if study.at("quick") else "paper")
    section = _section(report, tmp_path)
    rows, absent = {}, []
    for mode, vs in study.by_mode(tier).items():
        got = [v for v in (vs[0].base(), *vs) if v.path(DATA, tier).is_file()]
        absent += [v.path("", tier).name for v in (vs[0].base(), *vs) if v not in got]
        if len(got) > 1:
            rows[mode] = len(got)
    if not rows:
        pytest.skip(f"{report.name}: no mode has two committed pairs at tier {tier}")
    lines = section.markdown.splitlines()
    opening = lines[0]
    assert opening.startswith(f"Tier `{tier}`; datasets ")
    assert all(f"`{n}`" in opening for n in NAMES[report.name][tier])
    assert opening.endswith(f"Reproduce: `python -m replication figure {report.step} --tier "
                            f"{tier}`.")
    first = lines[lines.index(next(x for x in lines if x.startswith("| "))):]
    by_mode = first[0].startswith("| mode |")  # else a table of one mode's pairs
    assert by_mode or len(rows) == 1
    first = first[2:first.index("") if "" in first else None]
    if by_mode:
        assert {m: sum(x.startswith(f"| {m} |") for x in first) for m in rows} == rows
    assert len(first) == sum(rows.values())
    missing = " ".join(x for x in lines if x.startswith("Missing:"))
    assert [n for n in absent if f"`{n}`" in missing] == absent
    assert section.figures == (tmp_path / f"dem_{report.name}.png",)
    assert section.figures[0].is_file()


def test_a_study_runs_only_at_its_tiers_and_is_shown_from_where_it_runs():
    for study in ROWS:
        for tier in TIERS:
            runs = study.tiers is None or tier in study.tiers
            assert bool(study.at(tier)) == runs
            assert study.shown_at(tier) == (tier if runs or study.drawn_from is None
                                            else study.drawn_from)
    assert STUDIES["depth"].shown_at("quick") == STUDIES["twin"].shown_at("quick") == "paper"
    assert STUDIES["stiffness"].shown_at("smoke") == "smoke"


#: The spec fields of a test (its run; "bed." its bed) each knob sets: the spec rules
#: (test_dem_knob_rules.py checks each on its own).
KNOB_FIELDS = {"seed": {"bed.seed"}, "stiffness_factor": {"bed.contact.stiffness_factor"},
               "bed_depth_L": {"bed.depth_L"}, "rest_hold": {"bed.rest_hold"},
               "duration_t_tilde": {"duration_t_tilde", "snapshot_t_tilde"},
               "drawbar_ratio": {"drawbar_force"}}
COMMITTED = [(s.name, tier, v) for s in ROWS for tier in ("quick", "paper") for v in s.at(tier)
             if set(v.kw) <= set(KNOB_FIELDS)]


def _leaves(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        out.update(_leaves(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


@pytest.mark.parametrize("name, tier, v", COMMITTED,
                         ids=[v.path("", t).name for _, t, v in COMMITTED])
def test_a_committed_variant_is_its_pair_with_its_knobs_fields_changed(tables, name, tier, v):
    path = v.path(DATA, tier)
    if not path.is_file():
        pytest.skip(f"{path.name} not produced (python -m replication figure "
                    f"{STUDIES[name].step} --tier {tier})")
    assert is_current(path, tiers.pair_spec(v.specs(tables, tier))), path.name
    own = tiers.pair_spec(v.base().specs(tables, tier))
    got = spec_of(read_dataset(path))
    expected = set().union(*(KNOB_FIELDS[k] for k in v.kw))
    for size in tiers.SIZES:
        a, b = _leaves(own["runs"][size]), _leaves(got["runs"][size])
        assert {k for k in set(a) | set(b) if a.get(k) != b.get(k)} == expected, size
        want = {"bed.seed": v.get("seed"), "bed.contact.stiffness_factor": v.get("stiffness_factor"),
                "bed.depth_L": v.get("bed_depth_L"), "duration_t_tilde": v.get("duration_t_tilde"),
                "bed.rest_hold": (v.get("rest_hold") or None)}
        for field in expected & set(want):
            assert b.get(field) == want[field], field
        if "duration_t_tilde" in v.kw:  # snapshots at the quarters of the run
            d = v.get("duration_t_tilde")
            assert b["snapshot_t_tilde"] == pytest.approx([d / 4, d / 2, 3 * d / 4, d])
        if "drawbar_ratio" in v.kw:  # F_d = F~ M g
            assert b["drawbar_force"] == pytest.approx(v.get("drawbar_ratio") * b["M"] * b["bed.g"],
                                                       rel=1e-4)


def test_seed_spread_of_two_values():
    s = seed_spread([1.0, 1.2])
    assert s["mean"] == pytest.approx(1.1, rel=1e-12)
    assert s["sd"] == pytest.approx(0.2 / math.sqrt(2.0), rel=1e-12)  # |a - b| / sqrt(2)
    assert s["sem"] == pytest.approx(0.1, rel=1e-12)  # |a - b| / 2
    assert math.isnan(seed_spread([3.0])["sd"])


def test_departure_is_zero_for_a_repeat_and_finds_where_a_run_parts():
    t = np.arange(0.0, 10.0, 0.05)
    y = np.sin(t)

    def ds(tt, yy):
        return xr.Dataset({"P_tilde": (("size", "sample"), np.stack([yy, yy]))},
                          coords={"size": ["small", "big"],
                                  "t_tilde": (("size", "sample"), np.stack([tt, tt]))})
    t_long = np.arange(0.0, 20.0, 0.05)
    y_long = np.sin(t_long)
    gap, t0 = departure(ds(t, y), ds(t_long, y_long), "small")
    assert gap == 0.0 and math.isnan(t0)
    y_long = y_long + np.where(t_long >= 6.0 - 1e-9, 0.1, 0.0)
    gap, t0 = departure(ds(t, y), ds(t_long, y_long), "big")
    assert gap == pytest.approx(0.1 / math.sqrt(np.mean(y**2)))
    assert t0 == pytest.approx(6.0)


def test_half_turns_needed_follows_the_standard_error_of_a_mean():
    # ratios 0.9 and 1.1: s.d. (ddof 1) = 0.2 / sqrt(2) = 0.14142, s.e. of two = 0.1, and a
    # 3 % standard error needs (0.14142 / 0.03)^2 = 22.2 -> 23 half turns
    n = half_turns_needed([0.9, 1.1], 0.03)
    assert n["k"] == 2
    assert n["sd"] == pytest.approx(0.2 / np.sqrt(2), rel=1e-12)
    assert n["standard_error"] == pytest.approx(0.1, rel=1e-12)
    assert n["needed"] == 23
    # identical half turns are already known to any tolerance with one
    assert half_turns_needed([1.0, 1.0, 1.0])["needed"] == 1
    # NaN half turns (a zero small mean) are left out
    assert half_turns_needed([0.9, float("nan"), 1.1])["k"] == 2


@pytest.mark.parametrize("ratios, tol, field", [([1.0], 0.03, "ratios"),
                                                ([1.0, float("nan")], 0.03, "ratios"),
                                                ([0.9, 1.1], 0.0, "tolerance")])
def test_half_turns_needed_refuses_what_it_cannot_measure(ratios, tol, field):
    with pytest.raises(ValueError, match=field):
        half_turns_needed(ratios, tol)
