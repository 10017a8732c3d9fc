"""Figs. 6-8 in the quick report: the paper tier's pair first wherever it is committed, drawn
with the quick tier's pair beside it; the quick tier's own section after it.

The committed smoke pair stands in for a paper-tier dataset (the figure reads any pair)."""
import shutil
from pathlib import Path

import pytest

from replication.context import RunContext
from replication.figures import dem_pair_figure
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"


def _ctx(tmp_path, tier="quick"):
    return RunContext(tier=tier, force=False, data_dir=tmp_path / "data",
                      fig_dir=tmp_path / "figures", tables=load_tables())


@pytest.fixture
def data_dir(tmp_path):
    (tmp_path / "data").mkdir()
    shutil.copy(DATA / "dem_walking_quick.nc", tmp_path / "data")
    return tmp_path / "data"


def test_quick_report_shows_only_the_quick_pair_without_a_paper_dataset(tmp_path, data_dir):
    sec = dem_pair_figure.plot(_ctx(tmp_path), "walking", "6")
    assert [p.name for p in sec.figures] == ["fig6.png"]
    assert "tier `paper`" not in sec.markdown
    assert "Pale lines" not in sec.markdown


def test_a_committed_paper_pair_comes_first_with_the_quick_pair_beside(tmp_path, data_dir):
    shutil.copy(DATA / "dem_walking_smoke.nc", data_dir / "dem_walking_paper.nc")
    sec = dem_pair_figure.plot(_ctx(tmp_path), "walking", "6")
    assert [p.name for p in sec.figures] == ["fig6_paper.png", "fig6.png"]
    assert all(p.is_file() for p in sec.figures)
    paper, quick = sec.markdown.split("### The quick tier")
    assert "dataset `dem_walking_paper.nc`" in paper
    assert "Pale lines: the quick tier's pair (YADE, f = 0.02; `dem_walking_quick.nc`)" in paper
    assert "dataset `dem_walking_quick.nc`" in quick and "Pale lines" not in quick


def test_the_paper_tier_alone_draws_its_pair_beside_the_quick_one(tmp_path, data_dir):
    shutil.copy(DATA / "dem_walking_smoke.nc", data_dir / "dem_walking_paper.nc")
    sec = dem_pair_figure.plot(_ctx(tmp_path, "paper"), "walking", "6")
    assert [p.name for p in sec.figures] == ["fig6_paper.png"]
    assert "### The quick tier" not in sec.markdown and "Pale lines" in sec.markdown
