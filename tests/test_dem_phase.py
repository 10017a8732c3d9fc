"""The phase-averaged curves of Figs. 6-8 over the seeds, on synthetic pairs whose folded
curves follow by hand (``synthetic_pair`` of ``conftest``: g~ = 1, half turn pi, steady window
t~ 5 to 5 + 2 pi, two whole half turns)."""
import math

import numpy as np
import pytest

from replication.context import RunContext
from replication.datasets import write_dataset
from replication.dem import phase_fold
from replication.figures import dem_phase
from replication.runs import dem_pairs
from replication.tables import load_tables

BUMP_BLOCK = 5   # of dem_phase.PARTS = 12 blocks per half turn
BUMP = 1.0


def _ctx(tmp_path):
    return RunContext(tier="quick", force=False, data_dir=tmp_path / "data",
                      fig_dir=tmp_path / "figures", tables=load_tables(), log=lambda m: None)


def _write(ctx, pair, mode="walking", small_offset=0.0, big_offset=0.0, **where):
    """Write ``pair`` with its P~ shifted: small by ``small_offset``, big by ``big_offset`` and
    by ``BUMP`` in block ``BUMP_BLOCK`` of every steady half turn."""
    ds, spec = pair
    t = ds["t_tilde"].values[0]
    block = np.floor((t - 5.0) / (math.pi / dem_phase.PARTS)).astype(int) % dem_phase.PARTS
    bump = np.where((t > 5.0) & (block == BUMP_BLOCK), BUMP, 0.0)
    p = ds["P_tilde"].values.copy()
    p[0] += small_offset
    p[1] += small_offset + big_offset + bump
    ds = ds.assign(P_tilde=(ds["P_tilde"].dims, p, ds["P_tilde"].attrs)).assign_attrs(mode=mode, tier="quick")
    write_dataset(ds, dem_pairs.dataset_path(ctx.data_dir, mode, "quick", **where),
                  title="synthetic", source="test", spec=spec, wall_time_s=0.0)


def _rows(section):
    return {tuple(c.strip() for c in line.split("|")[1:3]): [c.strip() for c in line.split("|")]
            for line in section.markdown.splitlines() if line.startswith("| quick")}


def test_the_curves_part_where_both_seeds_part_and_only_there(tmp_path, synthetic_pair):
    """Seed 1: big = small + BUMP in one block.  Seed 2: small 0.2 higher, big 0.3 higher, the
    same bump.  Per block the seeds' s.d. are 0.2 / sqrt 2 (small) and 0.3 / sqrt 2 (big), the
    mean gap 0.05 plus the bump: parting (0.05 + BUMP) / sqrt(0.13 / 2) = 4.12 in the bump's
    block, 0.05 / sqrt(0.065) = 0.20 elsewhere."""
    ctx = _ctx(tmp_path)
    _write(ctx, synthetic_pair(1.0, 1.0, seed=1))
    _write(ctx, synthetic_pair(1.0, 1.0, seed=2), small_offset=0.2, big_offset=0.1, seed=2)
    section = dem_phase.plot(ctx)
    assert section.figures and section.figures[0].is_file()
    rows = _rows(section)
    assert list(rows) == [("quick", "walking")]  # no paper tier, trudging or skipping data
    row = rows[("quick", "walking")]
    # columns: tier, mode, seeds, half turns, P~ widest (phase), P~ blocks, V~ widest, V~ blocks
    assert row[3:5] == ["2", "4"]
    expected = (0.05 + BUMP) / math.sqrt(0.13 / 2)
    assert row[5] == f"{expected:+.2f} ({BUMP_BLOCK / dem_phase.PARTS:.2f})"
    assert row[6] == f"1 of {dem_phase.PARTS}"
    # V~ = small's curve in both tests and seeds: no spread, so no parting
    assert row[7:9] == ["none (no seed spread)", "-"]


def test_one_seed_draws_its_curves_without_a_parting(tmp_path, synthetic_pair):
    ctx = _ctx(tmp_path)
    _write(ctx, synthetic_pair(1.0, 1.0, seed=1), mode="skipping")
    row = _rows(dem_phase.plot(ctx))[("quick", "skipping")]
    assert row[3] == "1" and row[5:7] == ["none (no seed spread)", "-"]


def test_without_any_pair_the_section_says_what_to_run(tmp_path):
    section = dem_phase.plot(_ctx(tmp_path))
    assert not section.figures and "figure all --tier quick" in section.markdown


@pytest.mark.parametrize("parting, expected", [
    ([0.5, -3.0, 2.5, float("nan")], (-3.0, 1 / 4, 2)),
    ([float("nan")] * 4, (math.nan, math.nan, 0)),
])
def test_widest_parting_is_the_largest_magnitude_and_counts_beyond_two(parting, expected):
    rows = [{"phase": j / 4, "P_tilde_parting": p} for j, p in enumerate(parting)]
    got = phase_fold.widest_parting(rows, "P_tilde")
    assert got[2] == expected[2]
    assert got[:2] == pytest.approx(expected[:2], nan_ok=True)


def test_a_pair_without_a_whole_steady_half_turn_is_not_folded(tmp_path, synthetic_pair):
    """A run cut at t~ 3, shorter than one half turn (pi), as a smoke run is: folded, its
    blocks past t~ 3 would have no samples, so the pair is left out."""
    ctx = _ctx(tmp_path)
    ds, spec = synthetic_pair(1.0, 1.0, seed=1)
    short = ds.isel(sample=ds["t_tilde"].values[0] <= 3.0)
    _write(ctx, (short, spec))
    assert not phase_fold.whole_half_turn(short) and phase_fold.whole_half_turn(ds)
    section = dem_phase.plot(ctx)
    assert not section.figures and "whole half turn" in section.markdown
