"""The share of the paper pair's parting a variant keeps (``replication.dem.parting_share``).

Synthetic data as ``tests/test_seed_overlap.py`` makes it: every seed's half turns an AR(1)
process across the half turns, one series per phase block, so neighbouring half turns are
correlated as the real ones are.  The paper pair's big test is shifted by ``SHIFT`` true
seed s.d. in every block, a variant's big test by ``TRUE_SHARE`` times that.  Each seed's
folded block mean is then normal, and the pooled within-size variance is independent of the
means with 2 (n - 1) dof, so Fieller's pivot (a - s b) / sqrt(var_a + s^2 var_b) is exactly
Student's t: the interval covers the true share with probability 0.95, bounded or not.
TRIALS = 4000 experiments; the coverage must lie within 3 binomial standard errors of 0.95
([0.9397, 0.9603]).  The share in the block where the paper pair parts most is chosen by the
data; its simultaneous (Bonferroni) interval must cover at 0.95 at least, here in the case
that favours selection most, the same parting in every block.  RNG seeds fixed.
"""
import math

import numpy as np
import pytest
from scipy import stats
from test_seed_overlap import TRIALS, _ar1, _binomial_band, _fold_sd

from replication.dem import parting_share as ps

LEVEL = 0.95
#: [seed s.d.] the paper pair's true parting in every block
SHIFT = 3.0
#: [-] the share of it the variant keeps
TRUE_SHARE = 0.5


def _curves(rng, pairs: int, shift: float) -> dict:
    """seed_curves-shaped folded curves of ``pairs`` synthetic pairs, big shifted by ``shift``
    true s.d. of a folded block."""
    small, big = _ar1(rng, TRIALS, pairs), _ar1(rng, TRIALS, pairs) + shift * _fold_sd()
    return {"small": small.mean(axis=2), "big": big.mean(axis=2),
            "small_mean": small.mean(axis=(2, 3)), "big_mean": big.mean(axis=(2, 3))}


def _coverage(rng, seeds: int, variant_seeds: int) -> tuple[float, float]:
    """(steady mean, widest block) coverage of the true share over TRIALS experiments."""
    paper = _curves(rng, seeds, SHIFT)
    own = _curves(rng, variant_seeds, TRUE_SHARE * SHIFT)
    hits = np.zeros(2)
    for i in range(TRIALS):
        r = ps.share_of_curves({k: v[i] for k, v in paper.items()},
                               {k: v[i] for k, v in own.items()}, "synthetic", LEVEL)
        hits += [r.mean.contains(TRUE_SHARE), r.at_block.contains(TRUE_SHARE)]
    return tuple(hits / TRIALS)


@pytest.mark.parametrize("seeds, variant_seeds", [(2, 1), (4, 2)])
def test_the_steady_means_share_covers_at_the_nominal_rate(seeds, variant_seeds):
    mean, _ = _coverage(np.random.default_rng(20 + seeds), seeds, variant_seeds)
    lo, hi = _binomial_band(LEVEL)
    assert lo <= mean <= hi, mean


@pytest.mark.parametrize("seeds, variant_seeds", [(2, 1), (4, 2)])
def test_the_widest_blocks_share_covers_at_least_at_the_nominal_rate(seeds, variant_seeds):
    _, block = _coverage(np.random.default_rng(30 + seeds), seeds, variant_seeds)
    lo, _ = _binomial_band(LEVEL)
    assert block >= lo, block


def test_the_interval_is_bounded_exactly_where_the_paper_parting_is_resolved():
    """Fieller: bounded iff b^2 > t^2 var_b (analysis, not the code's own branch)."""
    dof = 6.0
    t = stats.t.ppf(0.5 + LEVEL / 2, dof)
    var_b = 0.5
    for b in (0.9 * t * math.sqrt(var_b), 1.1 * t * math.sqrt(var_b)):
        iv = ps.share_interval(0.3, b, 1.0, var_b, dof, LEVEL)
        assert iv.bounded == (b * b > t * t * var_b)


def test_a_bounded_interval_holds_the_shares_its_pivot_accepts():
    """Every s inside passes |a - s b| <= t sqrt(var_a + s^2 var_b); just outside fails."""
    a, b, var_a, var_b, dof = 1.2, 4.0, 1.0, 0.5, 6.0
    t = stats.t.ppf(0.5 + LEVEL / 2, dof)
    iv = ps.share_interval(a, b, var_a, var_b, dof, LEVEL)
    assert iv.bounded and iv.low < a / b < iv.high

    def accepted(s):
        return abs(a - s * b) <= t * math.sqrt(var_a + s * s * var_b) + 1e-12

    assert accepted(iv.low) and accepted(iv.high)
    assert not accepted(iv.low - 1e-6) and not accepted(iv.high + 1e-6)


def test_too_few_seeds_is_one_clear_line():
    one = {"small": np.zeros((1, 4)), "big": np.zeros((1, 4)),
           "small_mean": np.zeros(1), "big_mean": np.zeros(1)}
    with pytest.raises(ValueError, match="seeds: 1"):
        ps.share_of_curves(one, one, "law-similar")
