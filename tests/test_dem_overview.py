"""The at-a-glance table of every DEM pair, on synthetic pairs whose ratios are set by hand.

Each synthetic pair has g_tilde = 1 (half turn pi) and a walking run of 5 + 2 pi: its steady
window is two whole half turns, over which the small test's P~ = 0.5 + sin(2 t) averages 0.5.
The big test's curves are the small one's times a factor, so the big/small ratios of the steady
means are those factors.
"""
import math

import numpy as np
import pytest
import xarray as xr

from replication.context import RunContext
from replication.datasets import write_dataset
from replication.figures import dem_overview
from replication.runs import dem_pairs
from replication.tables import load_tables

T_END = 5.0 + 2.0 * math.pi


@pytest.fixture(autouse=True)
def studies_of_the_tiers_own_pair(monkeypatch):
    """Every study varies the tier's own pair unless a test says otherwise."""
    from replication.runs import dem_drawbar, dem_duration, dem_seeds

    for study in (dem_seeds, dem_duration, dem_drawbar):
        monkeypatch.setattr(study, "BASES", {})


def _pair(p_factor, v_factor, f=0.02, seed=1, held=True):
    t = np.linspace(0.0, T_END, 4001)
    small = 0.5 + np.sin(2.0 * (t - 5.0))
    z = 0.2 + 0.1 * np.cos(2.0 * (t - 5.0))
    two = lambda a, b: (("size", "sample"), np.stack([a, b]), {"units": "1"})  # noqa: E731
    ds = xr.Dataset(
        {"P_tilde": two(small, p_factor * small), "V_tilde": two(small, v_factor * small),
         "z_over_L": two(z, z - 0.01), "g_tilde": (("size",), np.ones(2), {"units": "1"})},
        coords={"size": ("size", ["small", "big"], {"units": "1"}),
                "t_tilde": (("size", "sample"), np.stack([t, t]), {"units": "1"})},
        attrs={"mode": "walking"})
    bed = {"contact": {"stiffness_factor": f}, "depth_L": 1.0, "seed": seed}
    if held:
        bed["rest_hold"] = 5.0
    run = {"bed": bed, "duration_t_tilde": T_END}
    return ds, {"kind": "test_pair", "runs": {"small": run, "big": run}}


def _ctx(tmp_path):
    return RunContext(tier="quick", force=False, data_dir=tmp_path / "data",
                      fig_dir=tmp_path / "figures", tables=load_tables(), log=lambda m: None)


def _write(ctx, pair, **where):
    ds, spec = pair
    path = dem_pairs.dataset_path(ctx.data_dir, "walking", "quick", **where)
    write_dataset(ds, path, title="synthetic", source="test", spec=spec, wall_time_s=0.0)


def test_ratios_spec_and_band_of_each_pair(tmp_path):
    ctx = _ctx(tmp_path)
    _write(ctx, _pair(1.02, 0.99))                                   # within 3 % in both
    _write(ctx, _pair(1.5, 1.0, seed=2, held=False), seed=2)        # power off by 50 %
    section = dem_overview.plot(ctx)
    rows = [line for line in section.markdown.splitlines() if line.startswith("| walking")]
    assert len(rows) == 2
    own = [c.strip() for c in rows[0].split("|")]
    seed2 = [c.strip() for c in rows[1].split("|")]
    # columns: mode, dataset, f, depth, beds, seed, run t~, pull, half turns, P ratio, dP/RMS,
    # V ratio, dV/RMS, hub gap
    assert own[2] == "`dem_walking_quick.nc`" and own[5] == "held" and own[9] == "2"
    assert float(own[10]) == 1.02
    assert float(own[12]) == 0.99
    # (<P~>_b - <P~>_s) / RMS_s = 0.5 * 0.5 / sqrt(0.25 + 0.5)
    assert float(seed2[11]) == round(0.25 / math.sqrt(0.75), 3)
    assert seed2[5] == "as built" and seed2[6] == "2" and float(seed2[10]) == 1.5
    assert own[14] == "-0.010 to -0.010"
    assert "Within the band in both power and velocity: walking: f 0.02, seed 1" in \
        section.markdown
    assert "seed 2" not in section.markdown.split("Within the band")[1]
    # every other pair of the tier is named as missing, not silently left out
    assert "dem_trudging_quick.nc" in section.markdown.split("Missing:")[1]
    assert section.figures[0].is_file()


def test_nothing_to_show_names_the_command(tmp_path):
    section = dem_overview.plot(_ctx(tmp_path))
    assert section.markdown.startswith("Not available: dem_walking_quick.nc")
    assert "python -m replication figure all --tier quick" in section.markdown
    assert section.figures == ()


def test_rows_follow_the_variant_lists():
    from replication.runs import dem_drawbar, dem_duration, dem_seeds, dem_stiffness

    rows = dem_overview.pairs("quick")
    assert rows[0] == ("walking", {})
    expected = (3 + len(dem_seeds.MODES) * len(dem_seeds.REPLICATE_SEEDS)
                + sum(map(len, dem_stiffness.variants("quick").values()))
                + sum(map(len, dem_duration.variants("quick").values()))
                + len(dem_drawbar.PULLS))
    assert len(rows) == expected
    assert ("trudging", {"drawbar_ratio": dem_drawbar.PULLS[0]}) in rows


def test_a_study_on_another_pair_lists_that_pair_once_before_its_variants(monkeypatch):
    from replication.runs import dem_drawbar, dem_duration, dem_seeds, dem_stiffness

    base = {"stiffness_factor": 0.02, "rest_hold": 0.0}
    monkeypatch.setattr(dem_stiffness, "VARIANTS", {"quick": {"trudging": ((0.02, {"rest_hold": 0.0}),)}})
    monkeypatch.setattr(dem_seeds, "BASES", {"quick": {"trudging": base}})
    monkeypatch.setattr(dem_duration, "VARIANTS", {})
    monkeypatch.setattr(dem_drawbar, "BASES", {"quick": {"trudging": base}})
    rows = [kw for mode, kw in dem_overview.pairs("quick") if mode == "trudging"]
    seeds = [{**base, "seed": s} for s in dem_seeds.REPLICATE_SEEDS]
    pulls = [{**base, "drawbar_ratio": r} for r in dem_drawbar.PULLS]
    assert rows == [{}, base, *seeds, *pulls]


def test_a_study_figure_reads_its_base_pair_not_the_tiers(tmp_path, monkeypatch):
    """The seeds figure of a study on another pair sets that pair's replicate beside that
    pair: a decoy at the tier's own dataset (ratio 3) must not enter."""
    from replication.figures import dem_seeds as seeds_figure
    from replication.runs import dem_seeds

    base = {"stiffness_factor": 0.05, "bed_depth_L": 0.7}
    monkeypatch.setattr(dem_seeds, "MODES", ("walking",))
    monkeypatch.setattr(dem_seeds, "BASES", {"quick": {"walking": base}})
    ctx = _ctx(tmp_path)
    _write(ctx, _pair(3.0, 3.0))                                      # the tier's own: decoy
    _write(ctx, _pair(1.1, 1.0, f=0.05), **base)
    _write(ctx, _pair(0.9, 1.0, f=0.05, seed=2), seed=2, **base)
    section = seeds_figure.plot(ctx)
    rows = [[c.strip() for c in line.split("|")] for line in section.markdown.splitlines()
            if line.startswith("| walking | 1 ") or line.startswith("| walking | 2 ")]
    assert [(r[2], r[6]) for r in rows] == [("1", "1.1000"), ("2", "0.9000")]
    assert "walking: stiffness factor 0.05, beds 0.7 L deep" in section.markdown
