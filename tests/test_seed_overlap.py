"""The seed-level overlap test of ``replication.dem.seed_overlap`` against what it promises.

Synthetic seeds: each seed's half turns are an AR(1) process across the half turns (lag-one
correlation ``PHI``), one series per phase block, the same process for big and small.  The
expected rates are analytic, never taken from the code:

- false alarms: blocks independent, each block's pooled t is Student's t with 2n - 2 dof, so
  the Bonferroni family rejects with probability 1 - (1 - a / K)^K (a = 0.05, K = 4 blocks:
  0.04909), and the steady mean's t interval misses the truth with probability a;
- power: a shift of ``SHIFT`` seed s.d. in one block is found with the noncentral t's power
  in that block (noncentrality SHIFT / sqrt(2 / n)) or a false alarm in the other K - 1.

Trials and intervals: ``TRIALS`` = 4000 synthetic experiments per rate; a rate's binomial
standard error is sqrt(p (1 - p) / TRIALS) (0.0034 for p = 0.049), and it must lie within
3 of them of its expected value (a 99.7 % interval: [0.0389, 0.0593] for p = 0.049,
[0.0397, 0.0603] for p = 0.05; [0.723, 0.764] for the power check's 0.744).  RNG seeds
fixed.
"""
import math

import numpy as np
import pytest
from scipy import stats

from replication.dem import seed_overlap as so

TRIALS = 4000
ALPHA = 0.05
K = so.BLOCKS
#: [-] lag-one correlation of the half turns of one seed
PHI = 0.8
#: half turns per seed
HALF_TURNS = 6
#: [seed s.d.] the shift of the power check, in one block
SHIFT = 3.0


def _binomial_band(p: float, trials: int = TRIALS) -> tuple[float, float]:
    se = math.sqrt(p * (1 - p) / trials)
    return p - 3 * se, p + 3 * se


def _ar1(rng, trials, seeds, shared: float = 0.0) -> np.ndarray:
    """AR(1) half turns, shape (trials, seeds, half turns, blocks); unit innovations, started
    stationary.  ``shared``: the fraction of each innovation's variance common to the blocks
    of one half turn (0: independent blocks)."""
    shape = (trials, seeds, HALF_TURNS, K)
    own = rng.standard_normal(shape)
    common = rng.standard_normal(shape[:3] + (1,))
    e = math.sqrt(1 - shared) * own + math.sqrt(shared) * common
    x = np.empty(shape)
    x[:, :, 0] = e[:, :, 0] / math.sqrt(1 - PHI**2)
    for h in range(1, HALF_TURNS):
        x[:, :, h] = PHI * x[:, :, h - 1] + e[:, :, h]
    return x


def _fold_sd() -> float:
    """The s.d. of a seed's folded block (mean of HALF_TURNS stationary AR(1) values)."""
    lags = np.abs(np.subtract.outer(np.arange(HALF_TURNS), np.arange(HALF_TURNS)))
    return math.sqrt((PHI**lags).sum() / (1 - PHI**2)) / HALF_TURNS


def _family_rate(n, shift=0.0, shared=0.0, seed=1) -> float:
    rng = np.random.default_rng(seed)
    small = _ar1(rng, TRIALS, n, shared)
    big = _ar1(rng, TRIALS, n, shared)
    big[..., 2] += shift * _fold_sd()
    hits = 0
    for s, b in zip(small, big, strict=True):
        hits += len(so.block_test(so.fold(s), so.fold(b)).parting) > 0
    return hits / TRIALS


@pytest.mark.parametrize("n", [2, 4])
def test_false_alarm_rate_is_nominal_with_correlated_half_turns(n):
    expected = 1 - (1 - ALPHA / K) ** K
    low, high = _binomial_band(expected)
    assert low <= _family_rate(n, seed=n) <= high


def test_blocks_correlated_within_a_half_turn_keep_the_rate_at_most_nominal():
    """Bonferroni holds for any correlation of the blocks: the rate may only fall."""
    assert _family_rate(4, shared=0.7, seed=7) <= _binomial_band(ALPHA)[1]


def test_a_known_shift_in_one_block_is_found_at_the_noncentral_t_power():
    n, dof = 4, 6
    c = stats.t.ppf(1 - ALPHA / (2 * K), dof)
    lam = SHIFT / math.sqrt(2 / n)
    power = stats.nct.sf(c, dof, lam) + stats.nct.cdf(-c, dof, lam)
    expected = 1 - (1 - power) * (1 - ALPHA / K) ** (K - 1)
    low, high = _binomial_band(expected)
    assert low <= _family_rate(n, shift=SHIFT, seed=11) <= high


def test_the_steady_mean_interval_covers_no_difference_at_the_nominal_rate():
    rng = np.random.default_rng(3)
    small = _ar1(rng, TRIALS, 2).mean(axis=(2, 3))
    big = _ar1(rng, TRIALS, 2).mean(axis=(2, 3))
    misses = sum(not so.mean_difference(s, b).contains(0.0)
                 for s, b in zip(small, big, strict=True))
    low, high = _binomial_band(ALPHA)
    assert low <= misses / TRIALS <= high


def test_half_turns_taken_as_independent_samples_would_alarm_too_often():
    """The contrast: the pooled t over every half turn of the seeds ignores the AR(1)
    correlation and rejects far beyond the nominal rate."""
    rng = np.random.default_rng(5)
    small = _ar1(rng, TRIALS, 2)[..., 0].reshape(TRIALS, -1)
    big = _ar1(rng, TRIALS, 2)[..., 0].reshape(TRIALS, -1)
    p = stats.ttest_ind(big, small, axis=1).pvalue
    assert np.mean(p < ALPHA) > _binomial_band(ALPHA)[1] + 0.1


def test_the_effect_interval_inverts_the_noncentral_t():
    """At its bounds the observed t is the noncentral t's 97.5 % and 2.5 % quantile."""
    t_obs, dof, h = 2.5, 6.0, math.sqrt(0.5)
    low, high = so.effect_interval(t_obs, dof, h, 0.95)
    assert stats.nct.cdf(t_obs, dof, low / h) == pytest.approx(0.975, abs=1e-8)
    assert stats.nct.cdf(t_obs, dof, high / h) == pytest.approx(0.025, abs=1e-8)


@pytest.mark.parametrize(("t", "dof", "lam"), [(1.3, 3.0, 2.1), (-0.5, 2.0, -1.0), (4.0, 6.0, 5.0)])
def test_the_noncentral_t_mixture_is_scipys_where_scipys_is_finite(t, dof, lam):
    assert so.nct_mixture(t, dof, lam) == pytest.approx(stats.nct.cdf(t, dof, lam), abs=1e-9)


def test_the_noncentral_t_cdf_is_finite_where_scipys_is_not():
    """scipy's nct.cdf is NaN at (-1, 2, 18.4), deep in the lower tail: P(T <= -1) there is
    below P(Z <= -18.4) < 1e-70 (T <= -1 needs Z <= -18.4 - W, W >= 0), so 0 to quad's
    absolute tolerance."""
    assert 0.0 <= so.nct_cdf(-1.0, 2.0, 18.4) <= 1e-8


def test_identical_folded_curves_overlap_only_with_many_seeds():
    """No difference at all: two seeds cannot bound the effect within one seed s.d.; the
    curves then overlap once the seeds are enough."""
    rng = np.random.default_rng(9)
    few = rng.standard_normal((2, K))
    assert so.verdict(so.block_test(few, few - few.mean(0) + few.mean(0))) == so.UNRESOLVED
    many = rng.standard_normal((200, K))
    assert so.verdict(so.block_test(many, many[::-1])) == so.OVERLAPS


def test_hedges_factor_is_the_gamma_ratio():
    """At 2 dof: Gamma(1) / (1 * Gamma(1/2)) = 1 / sqrt(pi)."""
    assert so.hedges_factor(2.0) == pytest.approx(1 / math.sqrt(math.pi))
    assert so.hedges_factor(1e4) == pytest.approx(1.0, abs=1e-3)


def test_seeds_to_part_reach_the_asked_power_and_no_fewer_do():
    n = so.seeds_to_part(2.0)
    dof = 2 * n - 2
    c = stats.t.ppf(1 - ALPHA / (2 * K), dof)

    def power(n, dof, c):
        lam = 2.0 / math.sqrt(2 / n)
        return stats.nct.sf(c, dof, lam) + stats.nct.cdf(-c, dof, lam)

    assert power(n, dof, c) >= so.POWER
    assert power(n - 1, dof - 2, stats.t.ppf(1 - ALPHA / (2 * K), dof - 2)) < so.POWER


def test_the_smallest_permutation_p_counts_the_relabellings():
    assert so.smallest_permutation_p(2, 2) == pytest.approx(2 / 6)
    assert so.smallest_permutation_p(4, 4) == pytest.approx(2 / 70)
    assert so.smallest_permutation_p(2, 3) == pytest.approx(1 / 10)


def test_three_seeds_in_all_are_the_least_the_test_takes():
    with pytest.raises(ValueError, match="three seeds"):
        so.block_test(np.zeros((1, K)), np.zeros((1, K)))
