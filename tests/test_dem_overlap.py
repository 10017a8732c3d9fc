"""The paper's claim for Figs. 6-8 at the paper tier, decided over the bed seeds.

Per mode and quantity, the committed pairs' folded curves (every seed present,
``replicates.seed_pairs``) are tested block by block with scipy's pooled two-sample t
(``scipy.stats.ttest_ind``), Bonferroni over the blocks: the expected verdict comes from the
data through scipy, and the claims table and ``seed_overlap`` must agree with it.  Where the
seeds part the curves, the parting block's simultaneous interval must exclude 0; where every
block's size effect is bounded inside one seed s.d., the curves overlap; where neither, the
seeds cannot decide, and the test is a strict xfail stating the interval, so that it fails the
day more seeds decide it without the test being revisited.

The steady means: big/small is formed only where the small mean's seed interval excludes 0;
it must then lie within 3 % of 1 where it resolves 3 %, else a strict xfail states it.
"""
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from replication.datasets import DatasetError
from replication.dem import seed_overlap as so
from replication.dem.agreement import half_turn_means, phase_means
from replication.dem.replicates import seed_pairs
from replication.report import claims
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"
ALPHA = 0.05
LABEL = {"P_tilde": "P~", "V_tilde": "V~"}
MODES = ("walking", "trudging", "skipping")


def _sets(mode, request):
    try:
        sets = seed_pairs(DATA, mode, "paper")
    except DatasetError as exc:
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"not measured: {exc}"))
        raise AssertionError(str(exc)) from None
    if len(sets) < 2:
        request.applymarker(pytest.mark.xfail(
            strict=True, reason=f"{mode}: one seed at the paper tier, no seed-to-seed spread"))
        raise AssertionError(f"{mode}: one seed")
    return sets


def _curves(sets, quantity):
    """(small, big), shape (seeds, blocks), straight from the folded datasets."""
    return tuple(np.array([[r[f"{quantity}_{size}"] for r in phase_means(ds, so.BLOCKS)]
                           for ds in sets]) for size in ("small", "big"))


def _row(mode):
    src = claims.Sources(DATA, load_tables(), "paper")
    builder = next(b for b in claims.CLAIMS if b.claim.endswith(f"paper's engine ({mode})"))
    return builder.row(src)


@pytest.mark.parametrize("quantity", ["P_tilde", "V_tilde"])
@pytest.mark.parametrize("mode", MODES)
def test_big_and_small_curves_overlap_or_part_beyond_the_seeds(mode, quantity, request):
    sets = _sets(mode, request)
    small, big = _curves(sets, quantity)
    p = stats.ttest_ind(big, small, axis=0, equal_var=True).pvalue
    found = so.overlap(sets, quantity)
    verdict = _row(mode).verdict
    label = LABEL[quantity]
    if np.nanmin(p) * so.BLOCKS < ALPHA:
        j = int(np.nanargmin(p))
        n_s, n_b = len(small), len(big)
        dof = n_s + n_b - 2
        sp = math.sqrt((small.var(0, ddof=1)[j] * (n_s - 1) + big.var(0, ddof=1)[j] * (n_b - 1))
                       / dof)
        half = stats.t.ppf(1 - ALPHA / (2 * so.BLOCKS), dof) * sp * math.sqrt(1 / n_s + 1 / n_b)
        diff = big[:, j].mean() - small[:, j].mean()
        assert abs(diff) > half, (diff, half)
        assert found.verdict == so.PARTS and j in found.test.parting
        assert f"{label} parts" in verdict
        assert f"{j / so.BLOCKS:.2f}-{(j + 1) / so.BLOCKS:.2f}" in verdict
        return
    bounds = found.test.effect_bounds
    if np.all(np.abs(bounds) < so.MARGIN):
        assert found.verdict == so.OVERLAPS and f"{label} overlaps" in verdict
        return
    k = int(np.nanargmin(p))
    request.applymarker(pytest.mark.xfail(strict=True, reason=(
        f"{mode}, {quantity}: the seeds cannot decide; nearest to parting at phase "
        f"{k / so.BLOCKS:.2f}-{(k + 1) / so.BLOCKS:.2f}, size effect [{bounds[k, 0]:.3g}, {bounds[k, 1]:.3g}] seed s.d. "
        f"(simultaneous 95 %), Bonferroni p {min(1, np.nanmin(p) * so.BLOCKS):.2g}")))
    assert f"{label} not resolved" in verdict
    assert found.verdict != so.UNRESOLVED, "not resolved"


@pytest.mark.parametrize("quantity", ["P_tilde", "V_tilde"])
@pytest.mark.parametrize("mode", MODES)
def test_steady_means_part_where_their_seed_t_test_says(mode, quantity, request):
    """One steady mean per seed (the mean of its half turns); the row says the steady means
    part exactly where scipy's pooled t over the seeds rejects at 5 %."""
    sets = _sets(mode, request)
    means = {size: [np.mean([r[f"{quantity}_{size}"] for r in half_turn_means(ds)])
                    for ds in sets] for size in ("small", "big")}
    p = stats.ttest_ind(means["big"], means["small"], equal_var=True).pvalue
    parts = f"steady mean <{LABEL[quantity]}> parts" in _row(mode).verdict
    assert parts == (p < ALPHA), p


@pytest.mark.parametrize("quantity", ["P_tilde", "V_tilde"])
@pytest.mark.parametrize("mode", MODES)
def test_steady_mean_ratio_over_the_seeds_is_within_3_percent_of_one(mode, quantity, request):
    sets = _sets(mode, request)
    found = so.overlap(sets, quantity)
    small = found.small_mean
    if small.contains(0.0):
        request.applymarker(pytest.mark.xfail(strict=True, reason=(
            f"{mode}, {quantity}: the small mean {small.text()} (95 %, over the seeds) is not "
            "resolved from 0, so big/small is not formed")))
    assert found.ratio is not None
    ratio = found.ratio
    if not ratio.resolves(claims.BAND):
        request.applymarker(pytest.mark.xfail(strict=True, reason=(
            f"{mode}, {quantity}: big/small {ratio.text()} (95 %, over the seeds) does not "
            f"resolve {100 * claims.BAND:g} %")))
    assert ratio.resolves(claims.BAND) and abs(ratio.value - 1) <= claims.BAND, ratio.text()
