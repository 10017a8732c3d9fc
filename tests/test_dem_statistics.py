"""The intervals of ``replication.dem.statistics``, checked against what they promise.

Expected values are analytic or from simulation of known truths, never from the code: a 95 %
interval must cover the true ratio (or slope) of synthetic normal samples in 95 % of draws,
and, for small errors, agree with the normal-theory interval of the log ratio.
"""
import math

import numpy as np
import pytest

from replication.dem.statistics import Interval, mean_interval, ratio_interval, slope_interval

#: Draws per coverage check; the binomial standard error of a 95 % coverage is then 0.0034.
DRAWS = 4000
#: Coverage band: 95 % within 3 binomial standard errors, plus 1 % for the t approximation of
#: Welch-Satterthwaite (exact only for equal variances).
BAND = (0.95 - 3 * 0.0034 - 0.01, 0.95 + 3 * 0.0034 + 0.01)


def test_fieller_interval_covers_the_true_ratio_95_percent_of_the_time():
    rng = np.random.default_rng(1)
    true = 2.2 / 2.0
    hits = 0
    for _ in range(DRAWS):
        small = rng.normal(2.0, 0.3, 10)
        big = rng.normal(2.2, 0.5, 12)
        hits += ratio_interval(small, big).contains(true)
    assert BAND[0] <= hits / DRAWS <= BAND[1]


def test_fieller_interval_with_small_errors_is_the_log_ratio_interval():
    """For errors small against the means, Fieller's interval tends to the delta method's
    r exp(+-z sqrt(v_b / m_b^2 + v_s / m_s^2)) (z the normal quantile: many samples)."""
    rng = np.random.default_rng(2)
    small, big = rng.normal(5.0, 0.2, 4000), rng.normal(6.0, 0.3, 4000)
    iv = ratio_interval(small, big)
    r = big.mean() / small.mean()
    se = math.sqrt(big.var(ddof=1) / big.size / big.mean() ** 2
                   + small.var(ddof=1) / small.size / small.mean() ** 2)
    assert iv.value == pytest.approx(r)
    assert iv.low == pytest.approx(r * math.exp(-1.95996 * se), rel=1e-4)
    assert iv.high == pytest.approx(r * math.exp(1.95996 * se), rel=1e-4)


def test_a_small_mean_not_resolved_from_zero_gives_an_unbounded_ratio():
    rng = np.random.default_rng(3)
    iv = ratio_interval(rng.normal(0.05, 1.0, 6), rng.normal(1.0, 0.1, 6))
    assert not iv.bounded and not iv.resolves()
    assert "unbounded" in iv.text()


def test_two_samples_are_the_least_an_interval_takes():
    with pytest.raises(ValueError, match="at least two"):
        ratio_interval([1.0], [1.0, 1.1])


def test_slope_interval_covers_the_true_slope_95_percent_of_the_time():
    """Three modes, big = 1.04 small in the mean, different spreads and sample counts."""
    rng = np.random.default_rng(4)
    modes = {"a": (1.0, 0.15, 8), "b": (2.5, 0.3, 10), "c": (0.6, 0.2, 6)}
    hits = 0
    for _ in range(DRAWS):
        pairs = {m: (rng.normal(mu, sd, n), rng.normal(1.04 * mu, 1.3 * sd, n))
                 for m, (mu, sd, n) in modes.items()}
        hits += slope_interval(pairs).contains(1.04)
    assert BAND[0] <= hits / DRAWS <= BAND[1]


def test_resolving_3_percent_means_a_half_width_of_at_most_3_percent():
    assert Interval(1.0, 0.971, 1.029, 10, (5, 5)).resolves()
    assert not Interval(1.0, 0.96, 1.04, 10, (5, 5)).resolves()
    assert not Interval(1.0, -math.inf, math.inf, 10, (5, 5)).resolves()


def test_mean_interval_is_students_t_over_n_minus_1_degrees_of_freedom():
    """[1, 2, 3]: mean 2, standard error 1 / sqrt(3), t(0.975, 2) = 4.3027 (Student's table)."""
    iv = mean_interval([1.0, 2.0, 3.0])
    half = 4.302653 / 3 ** 0.5
    assert (iv.value, iv.dof, iv.n) == (2.0, 2.0, (3,))
    assert iv.low == pytest.approx(2.0 - half, rel=1e-6)
    assert iv.high == pytest.approx(2.0 + half, rel=1e-6)


def _folded_pair(small_offset: float, big_offset: float, bump: float):
    """A walking pair with g~ = 1 (half turn pi) over 5 + 2 pi: small P~ = 0.5 + sin(2 t) +
    ``small_offset``; big P~ the same plus ``big_offset``, plus ``bump`` in the third of six
    blocks of each half turn.  V~ is 1 in both tests."""
    import xarray as xr

    t = np.linspace(0.0, 5.0 + 2.0 * math.pi, 20001)
    block = np.floor((t - 5.0) / (math.pi / 6)).astype(int) % 6
    small = 0.5 + np.sin(2.0 * (t - 5.0)) + small_offset
    big = small + big_offset + np.where((t > 5.0) & (block == 2), bump, 0.0)
    ones = np.ones_like(t)
    two = lambda a, b: (("size", "sample"), np.stack([a, b]))  # noqa: E731
    return xr.Dataset({"P_tilde": two(small, big), "V_tilde": two(ones, ones),
                       "z_over_L": two(0 * t, 0 * t), "g_tilde": (("size",), np.ones(2))},
                      coords={"size": ["small", "big"], "t_tilde": two(t, t)},
                      attrs={"mode": "walking"})


def test_phase_curves_average_the_seeds_and_part_by_the_pooled_seed_spread():
    """Seed 1: big = small + 0.3 in block 2.  Seed 2: small 0.2 higher, big 0.3 higher than
    seed 1's.  By hand, per block j: mean small = s_j + 0.1 with s.d. 0.2 / sqrt 2; mean big
    = s_j + bump_j + 0.15 with s.d. 0.3 / sqrt 2; parting = (bump_j + 0.05) / sqrt(0.13 / 2)."""
    from replication.dem.agreement import phase_means
    from replication.dem.statistics import phase_curves

    seeds = [_folded_pair(0.0, 0.0, 0.3), _folded_pair(0.2, 0.1, 0.3)]
    s = [r["P_tilde_small"] for r in phase_means(seeds[0], 6)]  # seed 1's small curve
    rows = phase_curves(seeds, 6)
    assert [r["phase"] for r in rows] == pytest.approx([j / 6 for j in range(6)])
    for j, r in enumerate(rows):
        bump = 0.3 if j == 2 else 0.0
        assert r["P_tilde_small"] == pytest.approx(s[j] + 0.1, abs=1e-9)
        assert r["P_tilde_big"] == pytest.approx(s[j] + bump + 0.15, abs=1e-9)
        assert r["P_tilde_small_sd"] == pytest.approx(0.2 / math.sqrt(2), abs=1e-9)
        assert r["P_tilde_big_sd"] == pytest.approx(0.3 / math.sqrt(2), abs=1e-9)
        assert r["P_tilde_parting"] == pytest.approx((bump + 0.05) / math.sqrt(0.13 / 2),
                                                     abs=1e-6)
        assert r["V_tilde_small_sd"] == 0.0 and math.isnan(r["V_tilde_parting"])


def test_phase_curves_of_one_seed_have_no_spread():
    from replication.dem.statistics import phase_curves

    rows = phase_curves([_folded_pair(0.0, 0.0, 0.3)], 6)
    assert all(math.isnan(r["P_tilde_small_sd"]) and math.isnan(r["P_tilde_parting"])
               for r in rows)
