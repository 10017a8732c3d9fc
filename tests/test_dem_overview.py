"""The at-a-glance table of every DEM pair, on synthetic pairs whose ratios are set by hand.

Each synthetic pair has g_tilde = 1 (half turn pi) and a walking run of 5 + 2 pi: its steady
window is two whole half turns, over which the small test's P~ = 0.5 + sin(2 t) averages 0.5.
The big test's curves are the small one's times a factor, so the big/small ratios of the steady
means are those factors.
"""
import math

import numpy as np
import xarray as xr

from replication.context import RunContext
from replication.datasets import write_dataset
from replication.figures import dem_overview
from replication.runs import dem_pairs
from replication.tables import load_tables

T_END = 5.0 + 2.0 * math.pi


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


def test_rows_follow_the_studies():
    from replication.dem.variants import STUDIES

    rows = dem_overview.pairs("quick")
    assert rows[0] == ("walking", {})
    assert len(rows) == 3 + sum(len(s.at("quick")) for s in STUDIES.values())
    assert ("trudging", {"drawbar_ratio": STUDIES["drawbar"].values("quick", "trudging")[0]}) \
        in rows
