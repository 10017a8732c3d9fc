"""The RFT cross-check of the DEM pairs takes its xi from the tier's own measurement: the YADE
calibration at the quick tier, the LAMMPS ladder's rung at the paper's stiffness (f = 1) at
the paper tier.

Expected values come from the synthetic ladder of ``test_xi_ladder`` (xi = 1e4 g times a seed
factor, times 1 + 0.1 log10 f), not from the code under test."""
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from test_xi_ladder import SEED_FACTOR, TABLES, XI_PER_G, _spec_of, _synthetic_results

from replication.context import RunContext
from replication.datasets import ensure_dataset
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
def test_each_tier_measures_xi_its_own_way(monkeypatch, tmp_path, tier, source):
    monkeypatch.setattr(rdp.xi_calibration, "produce", lambda ctx: [Path("calibration")])
    monkeypatch.setattr(rdp.xi_ladder, "produce", lambda ctx: [Path("ladder")])
    ctx = SimpleNamespace(tables=TABLES, tier=tier, data_dir=tmp_path, force=False)
    assert rdp.xi_source(ctx) == Path(source)


def test_a_ladder_holding_the_f_1_rung_is_used_without_its_size_checks(monkeypatch, ladder,
                                                                         tmp_path):
    """The pairs need the f = 1 rung only: a dataset of the groups up to it is read as it is,
    and the ladder (whose size checks would run next) is not launched; ``--force`` launches."""
    specs, results, _ = ladder
    groups = xl.rungs()[:4]
    assert groups[-1][0] == rdp.PAPER_RUNG
    n = sum(len(g) for _, g in groups)
    ds = xl.build_dataset(TABLES, "paper", specs[:n], results[:n])
    path = xl.dataset_path(tmp_path, "paper")
    ensure_dataset(path, _spec_of(groups),
                   lambda: (ds, "synthetic ladder to f = 1", "test"), log=lambda m: None)
    monkeypatch.setattr(rdp.xi_ladder, "produce", lambda ctx: [Path("launched")])
    ctx = SimpleNamespace(tables=TABLES, tier="paper", data_dir=tmp_path, force=False)
    assert rdp.xi_source(ctx) == path
    assert rdp.xi_source(SimpleNamespace(**{**vars(ctx), "force": True})) == Path("launched")
    partial = tmp_path / "partial"
    k = sum(len(g) for _, g in groups[:3])
    short = xl.build_dataset(TABLES, "paper", specs[:k], results[:k])
    ensure_dataset(xl.dataset_path(partial, "paper"), _spec_of(groups[:3]),
                   lambda: (short, "synthetic ladder to f = 0.1", "test"), log=lambda m: None)
    assert rdp.xi_source(SimpleNamespace(**{**vars(ctx), "data_dir": partial})) == Path(
        "launched")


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


def _dem_cells(markdown: str, mode: str, quantity: str) -> list[str]:
    """The cells of the RFT-against-DEM table row of ``mode`` and ``quantity``."""
    row = next(line for line in markdown.splitlines()
               if line.startswith(f"| {mode} | <{quantity}> |"))
    return [c.strip() for c in row.strip("|").split("|")]


def test_the_dem_side_pools_every_committed_seed(tmp_path):
    """With a second seed's pair beside the first, the DEM mean is the mean over both seeds'
    half turns: (n1 m1 + n2 m2) / (n1 + n2) of each seed's own mean and count."""
    data = tmp_path / "data"
    data.mkdir()
    shutil.copy(DATA / "rft_dem_pairs.nc", data)
    ctx = RunContext(tier="quick", force=False, data_dir=data, fig_dir=tmp_path / "fig",
                     tables=TABLES)
    seeds = {}
    for k, name in enumerate(("dem_walking_quick.nc", "dem_walking_seed2_quick.nc"), 1):
        alone = data / "alone"
        shutil.rmtree(alone, ignore_errors=True)
        alone.mkdir()
        shutil.copy(DATA / "rft_dem_pairs.nc", alone)
        shutil.copy(DATA / name, alone / "dem_walking_quick.nc")
        cells = _dem_cells(rft_dem.plot_pairs(
            RunContext(tier="quick", force=False, data_dir=alone, fig_dir=tmp_path / "fig",
                       tables=TABLES)).markdown, "walking", "P_tilde")
        n_seeds, n = (int(v) for v in cells[9].split(","))
        assert n_seeds == 1
        seeds[k] = (float(cells[6].split()[0]), n)
    shutil.rmtree(data / "alone")
    shutil.copy(DATA / "dem_walking_quick.nc", data)
    shutil.copy(DATA / "dem_walking_seed2_quick.nc", data)
    cells = _dem_cells(rft_dem.plot_pairs(ctx).markdown, "walking", "P_tilde")
    (m1, n1), (m2, n2) = seeds[1], seeds[2]
    assert cells[9] == f"2, {n1 + n2}"
    assert float(cells[6].split()[0]) == pytest.approx((n1 * m1 + n2 * m2) / (n1 + n2), rel=1e-3)
    assert cells[12] in ("yes", "no", "unbounded")
