"""The at-a-glance table of every DEM pair, on synthetic pairs whose ratios are set by hand
(``synthetic_pair`` of ``conftest``).
"""
import math

from replication.context import RunContext
from replication.datasets import write_dataset
from replication.figures import dem_overview
from replication.runs import dem_pairs
from replication.tables import load_tables


def _ctx(tmp_path):
    return RunContext(tier="quick", force=False, data_dir=tmp_path / "data",
                      fig_dir=tmp_path / "figures", tables=load_tables(), log=lambda m: None)


def _write(ctx, pair, tier="quick", **where):
    ds, spec = pair
    path = dem_pairs.dataset_path(ctx.data_dir, "walking", tier, **where)
    write_dataset(ds, path, title="synthetic", source="test", spec=spec, wall_time_s=0.0)


def test_ratios_spec_and_band_of_each_pair(tmp_path, synthetic_pair):
    ctx = _ctx(tmp_path)
    _write(ctx, synthetic_pair(1.02, 0.99))                             # within 3 % in both
    _write(ctx, synthetic_pair(1.5, 1.0, seed=2, held=False), seed=2)  # power off by 50 %
    section = dem_overview.plot(ctx)
    rows = [line for line in section.markdown.splitlines() if line.startswith("| walking")]
    assert len(rows) == 2
    own = [c.strip() for c in rows[0].split("|")]
    seed2 = [c.strip() for c in rows[1].split("|")]
    # columns: mode, tier, dataset, f, depth, beds, seed, run t~, pull, half turns, P ratio,
    # dP/RMS, V ratio, dV/RMS, hub gap
    assert own[2] == "quick" and own[3] == "`dem_walking_quick.nc`" and own[6] == "held"
    assert own[10] == "2"
    assert float(own[11]) == 1.02
    assert float(own[13]) == 0.99
    # (<P~>_b - <P~>_s) / RMS_s = 0.5 * 0.5 / sqrt(0.25 + 0.5)
    assert float(seed2[12]) == round(0.25 / math.sqrt(0.75), 3)
    assert seed2[6] == "as built" and seed2[7] == "2" and float(seed2[11]) == 1.5
    assert own[15] == "-0.010 to -0.010"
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


def test_rows_follow_the_studies():
    from replication.dem.variants import STUDIES

    rows = dem_overview.pairs("quick")
    assert rows[0] == ("walking", {})
    assert len(rows) == 3 + sum(len(s.at("quick")) for s in STUDIES.values())
    assert ("trudging", {"drawbar_ratio": STUDIES["drawbar"].values("quick", "trudging")[0]}) \
        in rows


def test_the_paper_tiers_pairs_lead_their_mode_where_committed(tmp_path, synthetic_pair):
    ctx = _ctx(tmp_path)
    _write(ctx, synthetic_pair(1.02, 0.99))
    _write(ctx, synthetic_pair(0.98, 1.01, f=1.0), tier="paper")
    section = dem_overview.plot(ctx)
    rows = [[c.strip() for c in line.split("|")] for line in section.markdown.splitlines()
            if line.startswith("| walking")]
    assert [(r[2], r[3], r[4]) for r in rows] == [
        ("paper", "`dem_walking_paper.nc`", "1"), ("quick", "`dem_walking_quick.nc`", "0.02")]
    t_end = f"{5 + 2 * math.pi:g}"  # the synthetic run's length
    assert f"walking: f 1, seed 1, {t_end} t~ (paper)" in section.markdown.split("Within the band")[1]
    missing = section.markdown.split("Missing:")[1].split("\n")[0]
    assert "paper" not in missing  # another tier's pairs are shown where there, never missed
