"""Whether big and small fold onto one curve: a test over bed seeds of the overlap of Figs. 6-8.

The paper's claim for its DEM pairs is that P~(t~) and V~(t~) of the big and the small test
overlap.  Under the scaling the two tests are draws of one process, so the seed-mean curves of
the two sizes may differ only as much as the beds of one size do.  Here the bed seed is the
independent unit: each seed's steady half turns are folded onto one half turn in ``BLOCKS``
equal phase blocks (``agreement.phase_means``), whatever the correlation between the half turns
of one bed, and the seeds' folded curves of one size are the samples.

The statistic, per phase block j: the pooled two-sample t of the seed-mean difference,

    t_j = (mean_b - mean_s) / (s_j sqrt(1/n_s + 1/n_b)),

with s_j the pooled within-size s.d. of the seeds' block means.  Under the null (one process:
equal means and spreads, seeds independent, block means normal) t_j is Student's t with
n_s + n_b - 2 degrees of freedom, exactly.  The blocks of one half turn are correlated, so they
are combined by Bonferroni: the curves *part* when some block's two-sided p is below
``(1 - level) / BLOCKS``; the family's false-alarm rate is then at most ``1 - level`` for any
correlation between the blocks.  Hotelling's T^2 over the blocks would need
n_s + n_b - 2 >= BLOCKS; a permutation test over seeds has C(n_s + n_b, n_s) relabellings
(:func:`smallest_permutation_p`), too few with two seeds per size.

The size of a parting: delta_j = (mu_b - mu_s) / sigma_j, the difference in units of one
seed's s.d., with an exact interval by inverting the noncentral t (t_j has noncentrality
delta_j / sqrt(1/n_s + 1/n_b)).  The curves *overlap* when every block's simultaneous interval
of delta lies inside +- ``MARGIN``: the sizes part by less than one bed of a size scatters.

Differences are reported in units of the small test's RMS over its steady window (``rms``),
a fixed scale: it does not enter the tests.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import integrate, optimize, stats

from .agreement import _series, half_turn_means, phase_means, steady_window
from .statistics import LEVEL, Interval, mean_interval

#: [-] phase blocks per half turn in the test (quarters of the half turn)
BLOCKS = 4
#: [seed s.d.] the largest size effect that counts as an overlap: one seed's s.d. per block
MARGIN = 1.0
#: [-] the power at which :func:`seeds_to_part` and :func:`seeds_to_overlap` plan
POWER = 0.8
#: the test's outcomes
OVERLAPS, PARTS, UNRESOLVED = "overlaps", "parts", "not resolved"


@dataclass(frozen=True)
class BlockTest:
    """The per-block test of one quantity: arrays of length ``BLOCKS`` unless stated.

    Attributes
    ----------
    difference, low, high : ndarray
        Seed-mean big minus small [units of the data] and its simultaneous (Bonferroni)
        interval.
    sd : ndarray
        Pooled within-size s.d. of one seed's block mean [units of the data].
    t, p : ndarray
        The pooled t and its two-sided p (not adjusted).
    dof : float
        n_s + n_b - 2.
    n : tuple of int
        (n_s, n_b) seeds.
    level : float
        The family's confidence level.
    """

    difference: np.ndarray
    low: np.ndarray
    high: np.ndarray
    sd: np.ndarray
    t: np.ndarray
    p: np.ndarray
    dof: float
    n: tuple
    level: float

    @property
    def blocks(self) -> int:
        return len(self.difference)

    @property
    def family_p(self) -> float:
        """The Bonferroni-adjusted p of the family: min(1, blocks * min p)."""
        return float(min(1.0, self.blocks * np.nanmin(self.p)))

    @property
    def effect(self) -> np.ndarray:
        """delta = difference / sd per block [seed s.d.]."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.difference / self.sd

    @functools.cached_property
    def effect_bounds(self) -> np.ndarray:
        """The simultaneous intervals of delta, shape (blocks, 2) [seed s.d.]
        (:func:`effect_interval` at each block's level)."""
        n_s, n_b = self.n
        block_level = 1 - (1 - self.level) / self.blocks
        h = math.sqrt(1 / n_s + 1 / n_b)
        return np.array([effect_interval(float(x), self.dof, h, block_level) for x in self.t])

    @property
    def parting(self) -> np.ndarray:
        """Indices of the blocks whose simultaneous interval excludes 0."""
        return np.flatnonzero((self.low > 0) | (self.high < 0))


@dataclass(frozen=True)
class Overlap:
    """The overlap test of one quantity of one mode over its seeds.

    Attributes
    ----------
    test : BlockTest
    verdict : str
        ``OVERLAPS``, ``PARTS`` or ``UNRESOLVED`` (:func:`verdict`).
    rms : float
        The small test's RMS over its steady window, root mean square over the seeds
        [units of the quantity].
    mean_difference : Interval
        Big minus small of the steady mean over ``rms`` [-], t interval over the seeds.
    small_mean : Interval
        The small test's steady mean over the seeds (Student's t, n_s - 1 dof).
    ratio : Interval or None
        Big/small of the steady means over the seeds (Fieller), only when ``small_mean``
        excludes 0.
    """

    test: BlockTest
    verdict: str
    rms: float
    mean_difference: Interval
    small_mean: Interval
    ratio: Interval | None


def fold(half_turns) -> np.ndarray:
    """Each seed's folded curve: the mean over its half turns.

    Parameters
    ----------
    half_turns : array_like, shape (seeds, half turns, blocks)
        Block means of each half turn; NaN where a half turn is missing.

    Returns
    -------
    ndarray, shape (seeds, blocks)
    """
    return np.nanmean(np.asarray(half_turns, float), axis=1)


def _pooled_sd(small: np.ndarray, big: np.ndarray) -> np.ndarray:
    """Pooled within-size s.d. over the seeds (axis 0) of ``small`` and ``big``."""
    ss = ((small - small.mean(0)) ** 2).sum(0) + ((big - big.mean(0)) ** 2).sum(0)
    return np.sqrt(ss / (len(small) + len(big) - 2))


def nct_cdf(t: float, dof: float, lam: float) -> float:
    """P(T <= t) for T noncentral t with ``dof`` degrees of freedom and noncentrality lam.

    scipy's ``nct.cdf``, or where it returns NaN (it does far in its tails) the mixture
    E[Phi(t W - lam)] over W = sqrt(chi2_dof / dof), integrated numerically.
    """
    cdf = float(stats.nct.cdf(t, dof, lam))
    return cdf if math.isfinite(cdf) else nct_mixture(t, dof, lam)


def nct_mixture(t: float, dof: float, lam: float) -> float:
    """P(T <= t) of the noncentral t as E[Phi(t W - lam)], W = sqrt(chi2_dof / dof),
    integrated numerically over chi2_dof."""
    def integrand(x):
        return stats.chi2.pdf(x, dof) * stats.norm.cdf(t * math.sqrt(x / dof) - lam)

    return float(integrate.quad(integrand, 0.0, math.inf, limit=200)[0])


def _nct_root(t_obs: float, dof: float, tail: float) -> float:
    """The noncentrality lam with P(T <= t_obs | dof, lam) = tail (decreasing in lam)."""
    def f(lam):
        return nct_cdf(t_obs, dof, lam) - tail

    width = 10.0 + 2.0 * abs(t_obs)
    while f(t_obs - width) < 0 or f(t_obs + width) > 0:
        width *= 2.0
        if width > 1e6:
            return math.nan
    return float(optimize.brentq(f, t_obs - width, t_obs + width, xtol=1e-10))


def effect_interval(t_obs: float, dof: float, h: float, level: float) -> tuple[float, float]:
    """The ``level`` interval of delta = (mu_b - mu_s) / sigma from the pooled t.

    t_obs is noncentral t with ``dof`` degrees of freedom and noncentrality delta / h,
    h = sqrt(1/n_s + 1/n_b); the bounds are the noncentralities at which t_obs is the
    (1 + level) / 2 and (1 - level) / 2 quantile, times h.
    """
    if not math.isfinite(t_obs):
        return math.nan, math.nan
    tail = (1 - level) / 2
    return _nct_root(t_obs, dof, 1 - tail) * h, _nct_root(t_obs, dof, tail) * h


def block_test(small, big, level: float = LEVEL) -> BlockTest:
    """The per-block pooled t test of big against small, Bonferroni over the blocks.

    Parameters
    ----------
    small, big : array_like, shape (seeds, blocks)
        Each seed's folded curve (:func:`fold`, :func:`seed_curves`); at least one seed per
        size and three seeds in all.
    level : float
        The family's confidence level; each block is tested at 1 - (1 - level) / blocks.
    """
    small, big = np.atleast_2d(np.asarray(small, float)), np.atleast_2d(np.asarray(big, float))
    n_s, n_b = len(small), len(big)
    if n_s + n_b < 3:
        raise ValueError(f"seeds: {n_s} small and {n_b} big; a seed-to-seed spread needs "
                         "three seeds in all (add a seed: replication launch --seeds)")
    dof = float(n_s + n_b - 2)
    h = math.sqrt(1 / n_s + 1 / n_b)
    diff = big.mean(0) - small.mean(0)
    sd = _pooled_sd(small, big)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = diff / (sd * h)
    p = 2 * stats.t.sf(np.abs(t), dof)
    block_level = 1 - (1 - level) / small.shape[1]
    half = stats.t.ppf(0.5 + block_level / 2, dof) * sd * h
    return BlockTest(diff, diff - half, diff + half, sd, t, p, dof, (n_s, n_b), level)


def verdict(test: BlockTest, margin: float = MARGIN) -> str:
    """``PARTS`` when some block's simultaneous interval of the difference excludes 0;
    ``OVERLAPS`` when every block's interval of delta lies inside +- ``margin``;
    ``UNRESOLVED`` otherwise."""
    if len(test.parting):
        return PARTS
    low, high = test.effect_bounds.T
    if np.all(low > -margin) and np.all(high < margin):
        return OVERLAPS
    return UNRESOLVED


def mean_difference(small, big, level: float = LEVEL) -> Interval:
    """Big minus small of the seeds' steady means, pooled t interval (n_s + n_b - 2 dof).

    Parameters
    ----------
    small, big : array_like
        One steady mean per seed of each size.
    """
    s, b = np.asarray(small, float), np.asarray(big, float)
    test = block_test(s[:, None], b[:, None], level)
    n = test.n
    return Interval(float(test.difference[0]), float(test.low[0]), float(test.high[0]),
                    test.dof, n)


def smallest_permutation_p(n_s: int, n_b: int) -> float:
    """The smallest two-sided p a permutation test over seeds can give: 2 / C(n_s + n_b, n_s)
    for a statistic symmetric in the sizes when n_s = n_b (the relabelling and its swap tie),
    else 1 / C(n_s + n_b, n_s)."""
    splits = math.comb(n_s + n_b, n_s)
    return (2.0 if n_s == n_b else 1.0) / splits


def _power_part(effect: float, n: int, blocks: int, level: float) -> float:
    """Power of one block's Bonferroni t test, n seeds per size, true delta ``effect``."""
    dof = 2 * n - 2
    lam = abs(effect) / math.sqrt(2 / n)
    c = stats.t.ppf(1 - (1 - level) / (2 * blocks), dof)
    return 1.0 - nct_cdf(c, dof, lam) + nct_cdf(-c, dof, lam)


def _power_overlap(effect: float, n: int, blocks: int, level: float, margin: float) -> float:
    """Probability that one block's simultaneous interval of delta lies inside +- margin,
    n seeds per size, true delta ``effect``: |t| below the (1 - level) / (2 blocks) quantile
    of the noncentral t at delta = margin."""
    dof = 2 * n - 2
    h = math.sqrt(2 / n)
    q = stats.nct.ppf((1 - level) / (2 * blocks), dof, margin / h)
    if q <= 0:
        return 0.0
    lam = effect / h
    return nct_cdf(q, dof, lam) - nct_cdf(-q, dof, lam)


def seeds_to_part(effect: float, blocks: int = BLOCKS, level: float = LEVEL,
                  power: float = POWER, most: int = 1000) -> int | None:
    """Seeds per size at which one block with true delta ``effect`` [seed s.d.] parts with
    probability ``power``; ``None`` beyond ``most`` (or for no effect)."""
    if not (math.isfinite(effect) and effect != 0):
        return None
    return next((n for n in range(2, most + 1)
                 if _power_part(effect, n, blocks, level) >= power), None)


def seeds_to_overlap(effects, blocks: int = BLOCKS, level: float = LEVEL,
                     margin: float = MARGIN, power: float = POWER,
                     most: int = 1000) -> int | None:
    """Seeds per size at which every block's interval of delta lies inside +- ``margin``
    with probability ``power``, the blocks' true deltas ``effects`` [seed s.d.] and their
    estimates independent; ``None`` beyond ``most`` (or if some |effect| >= margin)."""
    e = np.abs(np.asarray(effects, float))
    if not (np.isfinite(e).all() and (e < margin).all()):
        return None
    for n in range(2, most + 1):
        if np.prod([_power_overlap(x, n, blocks, level, margin) for x in e]) >= power:
            return n
    return None


def _rms(ds, quantity: str) -> float:
    """The small test's RMS of ``quantity`` over the steady window of ``ds``."""
    start, end, _, _ = steady_window(ds)
    t, y = _series(ds, quantity, "small")
    return float(np.sqrt(np.mean(y[(t > start) & (t <= end)] ** 2)))


def seed_curves(datasets, quantity: str, blocks: int = BLOCKS) -> dict:
    """Each seed's folded curve and steady mean of ``quantity``, per size.

    Parameters
    ----------
    datasets : list of xarray.Dataset
        One pair per bed seed (``replicates.seed_pairs``).
    quantity : {"P_tilde", "V_tilde"}

    Returns
    -------
    dict
        ``"small"``, ``"big"``: arrays (seeds, blocks) of block means; ``"small_mean"``,
        ``"big_mean"``: arrays (seeds,) of the mean over the steady half turns; ``"rms"``:
        the small test's RMS over the seeds (root mean square of each seed's).
    """
    out = {"rms": float(np.sqrt(np.mean([_rms(ds, quantity) ** 2 for ds in datasets])))}
    for size in ("small", "big"):
        out[size] = np.array([[r[f"{quantity}_{size}"] for r in phase_means(ds, blocks)]
                              for ds in datasets])
        out[f"{size}_mean"] = np.array([np.mean([r[f"{quantity}_{size}"]
                                                 for r in half_turn_means(ds)])
                                        for ds in datasets])
    return out


def _scaled(iv: Interval, scale: float) -> Interval:
    return Interval(iv.value / scale, iv.low / scale, iv.high / scale, iv.dof, iv.n)


def overlap(datasets, quantity: str, blocks: int = BLOCKS, level: float = LEVEL,
            margin: float = MARGIN) -> Overlap:
    """The overlap test of ``quantity`` over the seeds' pairs ``datasets`` of one mode,
    with the steady means' difference and, where the small mean is resolved from zero,
    their ratio.

    Raises
    ------
    ValueError
        With fewer than two seeds (no seed-to-seed spread).
    """
    from .statistics import ratio_interval

    if len(datasets) < 2:
        raise ValueError(f"seeds: {len(datasets)}; the overlap test needs two or more pairs")
    c = seed_curves(datasets, quantity, blocks)
    test = block_test(c["small"], c["big"], level)
    small = mean_interval(c["small_mean"], level)
    ratio = (ratio_interval(c["small_mean"], c["big_mean"], level)
             if not small.contains(0.0) else None)
    diff = _scaled(mean_difference(c["small_mean"], c["big_mean"], level), c["rms"])
    return Overlap(test, verdict(test, margin), c["rms"], diff, small, ratio)


def hedges_factor(dof: float) -> float:
    """The factor that makes a standardized difference d = difference / pooled s.d. unbiased
    for delta (Hedges 1981, J. Educ. Stat. 6, 107): Gamma(dof/2) / (sqrt(dof/2)
    Gamma((dof - 1)/2)); it tends to 1 with many seeds."""
    return math.exp(math.lgamma(dof / 2) - math.lgamma((dof - 1) / 2)) / math.sqrt(dof / 2)


def seeds_needed(found: Overlap, power: float = POWER) -> dict:
    """Seeds per size that would decide ``found`` at the measured spread, with ``power``.

    Returns
    -------
    dict
        ``"block"``: the block nearest to parting (largest |t|); ``"part"``: seeds to part
        there if its true delta is the measured one; ``"part_unbiased"``: the same with the
        measured delta times :func:`hedges_factor` (the measured one is biased away from 0,
        more so as the block is picked for its |t|); ``"overlap"``: seeds to overlap in
        every block if the sizes were one process (delta = 0).  ``None``: beyond 1000.
    """
    test = found.test
    j = int(np.nanargmax(np.abs(test.t)))
    d = float(test.effect[j])
    return {"block": j, "part": seeds_to_part(d, test.blocks, test.level, power),
            "part_unbiased": seeds_to_part(d * hedges_factor(test.dof), test.blocks,
                                           test.level, power),
            "overlap": seeds_to_overlap(np.zeros(test.blocks), test.blocks, test.level,
                                        power=power)}
