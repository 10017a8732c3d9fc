"""The RFT cross-check of the DEM pairs takes its xi from the tier's own measurement: the YADE
calibration at the quick tier, the LAMMPS ladder's rung at the paper's stiffness (f = 1) at
the paper tier (issue 26).

Expected values come from the synthetic ladder of ``test_xi_ladder`` (xi = 1e4 g times a seed
factor, times 1 + 0.1 log10 f), not from the code under test."""
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from test_xi_ladder import SEED_FACTOR, TABLES, XI_PER_G, _synthetic_results

from replication.context import RunContext
from replication.figures import rft_dem
from replication.runs import rft_dem_pairs as rdp
from replication.runs import xi_ladder as xl

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def ladder(tmp_path_factory):
    specs, results = _synthetic_results(tmp_path_factory.mktemp("ladder"))
    return specs, results, xl.build_dataset(TABLES, "paper", specs, results)


@pytest.mark.parametrize("g", [9.8, 39.2])
def test_the_paper_tier_takes_xi_from_the_ladder_at_f_1(ladder, g):
    xi = rdp.xi_by_gravity(ladder[2])
    expected = XI_PER_G * g * np.mean(list(SEED_FACTOR.values()))  # log10(1) = 0
    assert rdp.xi_at(xi, g, "calibrated") == pytest.approx(expected, rel=1e-12)
    assert rdp.xi_at(xi, 39.2, "proportional") == pytest.approx(
        4.0 * XI_PER_G * 9.8 * np.mean(list(SEED_FACTOR.values())), rel=1e-12)
    assert xi.attrs["xi_source"] == "LAMMPS xi ladder at f = 1, tier paper"


def test_a_ladder_short_of_f_1_is_refused_with_its_fix(ladder):
    specs, results, _ = ladder
    n = sum(len(g) for _, g in xl.rungs()[:3])  # f = 0.01, f = 0.1, the cross-engine check
    partial = xl.build_dataset(TABLES, "paper", specs[:n], results[:n])
    with pytest.raises(ValueError, match=r"xi ladder: reaches f = 0.1, not 1; finish it with "
                                         r"`python -m replication figure xi_ladder --tier paper`"):
        rdp.xi_by_gravity(partial)


@pytest.mark.parametrize(("tier", "source"), [("quick", "calibration"), ("paper", "ladder")])
def test_each_tier_measures_xi_its_own_way(monkeypatch, tier, source):
    monkeypatch.setattr(rdp.xi_calibration, "produce", lambda ctx: [Path("calibration")])
    monkeypatch.setattr(rdp.xi_ladder, "produce", lambda ctx: [Path("ladder")])
    assert rdp.xi_source(SimpleNamespace(tables=TABLES, tier=tier)) == Path(source)


def test_the_quick_report_leads_with_the_paper_tiers_rft_pairs(tmp_path):
    """The committed quick RFT pairs stand in for the paper tier's (the section reads any)."""
    data = tmp_path / "data"
    data.mkdir()
    shutil.copy(DATA / "rft_dem_pairs.nc", data)
    ctx = RunContext(tier="quick", force=False, data_dir=data, fig_dir=tmp_path / "fig",
                     tables=TABLES)
    alone = rft_dem.plot_pairs(ctx)
    assert [p.name for p in alone.figures] == [f"rft_dem_{m}.png" for m in rdp.MODES]
    assert "tier `paper`" not in alone.markdown
    shutil.copy(DATA / "rft_dem_pairs.nc", data / "rft_dem_pairs_paper.nc")
    both = rft_dem.plot_pairs(ctx)
    assert [p.name for p in both.figures] == (
        [f"rft_dem_{m}_paper.png" for m in rdp.MODES] + [f"rft_dem_{m}.png" for m in rdp.MODES])
    assert both.markdown.index("(tier `paper`)") < both.markdown.index("(tier `quick`)")
    assert "figure 6 --tier paper" in both.markdown  # the paper DEM pairs are not there
