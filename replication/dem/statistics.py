"""Intervals that decide a DEM pair's claim: big/small ratios over seeds and half turns, and
the mode-level slope.

The samples.  The bar is symmetric, so its motion repeats every half turn; each whole half
turn of the steady window (``agreement.steady_window``) of each seed's pair gives one sample of
each test's steady mean (``agreement.half_turn_means``).  A quantity's samples over the seeds
and half turns of one size are treated as independent draws of that size's steady mean; the
half turns of one bed may be correlated, so the intervals are lower bounds on the uncertainty
when they are (``docs/statistics.md``).

The intervals are t-based, at 95 %:

- the ratio of the big test's mean to the small one's by Fieller's theorem for a ratio of two
  independent means (Fieller 1954, J. R. Stat. Soc. B 16, 175), with the Welch-Satterthwaite
  degrees of freedom.  It is unbounded when the small mean is not resolved from zero;
- the least-squares slope through the origin of big against small across the modes
  (``agreement.slope_through_origin``), to first order in the means' errors (the delta method),
  with Welch-Satterthwaite degrees of freedom.

A claim "within 3 % of 1" is resolved when the interval's half width is at most 3 %.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from .agreement import CLAIM_TOLERANCE, half_turn_means, phase_means, slope_through_origin

#: [-] the intervals' confidence level
LEVEL = 0.95


@dataclass(frozen=True)
class Interval:
    """An estimate and its ``LEVEL`` interval (``low``/``high`` may be -inf/inf: unbounded).

    Attributes
    ----------
    value : float
    low, high : float
    dof : float
        The t distribution's degrees of freedom.
    n : tuple of int
        The samples behind it (per size, or per mode and size).
    """

    value: float
    low: float
    high: float
    dof: float
    n: tuple

    @property
    def bounded(self) -> bool:
        return math.isfinite(self.low) and math.isfinite(self.high)

    def resolves(self, tolerance: float = CLAIM_TOLERANCE) -> bool:
        """Whether the interval is narrow enough to decide "within ``tolerance`` of 1": its
        half width relative to 1 is at most ``tolerance``."""
        return self.bounded and (self.high - self.low) / 2 <= tolerance

    def contains(self, x: float) -> bool:
        return self.low <= x <= self.high

    def text(self, digits: int = 3) -> str:
        """``"1.02 [0.97, 1.08]"``; an unbounded side is written as such."""
        if not self.bounded:
            return f"{self.value:.{digits}g} [unbounded]"
        return f"{self.value:.{digits}g} [{self.low:.{digits}g}, {self.high:.{digits}g}]"


def _welch_dof(parts) -> float:
    """Welch-Satterthwaite degrees of freedom of a sum of variances ``parts``: (var, dof)."""
    total = sum(v for v, _ in parts)
    denom = sum(v * v / d for v, d in parts if d > 0 and v > 0)
    return total * total / denom if denom > 0 else math.inf


def _mean_and_var(x) -> tuple[float, float, int]:
    """(mean, variance of the mean, n) of the finite values of ``x``."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size < 2:
        raise ValueError(f"samples: {x.size} finite value(s); an interval needs at least two "
                         "(seeds x half turns)")
    return float(x.mean()), float(x.var(ddof=1) / x.size), int(x.size)


def mean_interval(x, level: float = LEVEL) -> Interval:
    """The mean of the samples ``x`` with its t-based ``level`` interval (Student's t,
    n - 1 degrees of freedom)."""
    m, v, n = _mean_and_var(x)
    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * math.sqrt(v)
    return Interval(m, m - half, m + half, float(n - 1), (n,))


def ratio_interval(small, big, level: float = LEVEL) -> Interval:
    """Fieller's interval for mean(big) / mean(small), the samples independent.

    The ratio r satisfies (m_b - r m_s)^2 <= t^2 (v_b + r^2 v_s), with m the means, v the
    variances of the means and t the two-sided ``level`` quantile of Student's t; its roots
    bound r when m_s^2 > t^2 v_s (the small mean resolved from zero), else it is unbounded.

    Parameters
    ----------
    small, big : array_like
        The samples of each test's steady mean (seeds x half turns).
    """
    ms, vs, ns = _mean_and_var(small)
    mb, vb, nb = _mean_and_var(big)
    r = mb / ms if ms != 0 else math.nan
    dof = _welch_dof([(vb, nb - 1), ((r * r if math.isfinite(r) else 0.0) * vs, ns - 1)])
    t = float(stats.t.ppf(0.5 + level / 2, dof))
    a = ms * ms - t * t * vs
    b = mb * ms
    c = mb * mb - t * t * vb
    disc = b * b - a * c
    if a <= 0 or disc < 0:
        return Interval(r, -math.inf, math.inf, dof, (ns, nb))
    root = math.sqrt(disc)
    return Interval(r, (b - root) / a, (b + root) / a, dof, (ns, nb))


def slope_interval(pairs: dict, level: float = LEVEL) -> Interval:
    """The slope a of big = a * small through the origin across modes, with its interval.

    To first order, a = sum(s_i b_i) / S with S = sum(s_i^2) moves by s_i / S per unit of b_i
    and by (b_i - 2 a s_i) / S per unit of s_i; the variances of the means add with those
    weights squared, and the interval is t-based with the Welch-Satterthwaite degrees of freedom.

    Parameters
    ----------
    pairs : dict
        ``{mode: (small samples, big samples)}``.  A mode with fewer than two finite samples
        on either side gives the slope of the means with an unbounded interval.
    """
    finite = {m: tuple(x[np.isfinite(x)] for x in (np.asarray(s, float), np.asarray(b, float)))
              for m, (s, b) in pairs.items()}
    if any(min(x.size for x in sb) < 2 for sb in finite.values()):
        # a mode of one sample has no variance: the slope of the means, unbounded
        n = tuple(x.size for sb in finite.values() for x in sb)
        s, b = (np.array([np.mean(sb[k]) if sb[k].size else np.nan for sb in finite.values()])
                for k in (0, 1))
        return Interval(slope_through_origin(s, b), -math.inf, math.inf, 0.0, n)
    means = {m: (_mean_and_var(s), _mean_and_var(b)) for m, (s, b) in pairs.items()}
    s = np.array([v[0][0] for v in means.values()])
    b = np.array([v[1][0] for v in means.values()])
    a = slope_through_origin(s, b)
    S = float((s * s).sum())
    parts = []
    for (ms, vs, ns), (mb, vb, nb) in means.values():
        parts += [((ms / S) ** 2 * vb, nb - 1), (((mb - 2 * a * ms) / S) ** 2 * vs, ns - 1)]
    var = sum(v for v, _ in parts)
    dof = _welch_dof(parts)
    half = float(stats.t.ppf(0.5 + level / 2, dof)) * math.sqrt(var)
    n = tuple(x for (_, _, ns), (_, _, nb) in means.values() for x in (ns, nb))
    return Interval(a, a - half, a + half, dof, n)


def half_turn_samples(datasets, quantity: str) -> tuple[np.ndarray, np.ndarray]:
    """(small, big) samples of ``quantity``'s steady mean: one per half turn of the steady
    window of each dataset (one pair per seed)."""
    rows = [row for ds in datasets for row in half_turn_means(ds)]
    return (np.array([r[f"{quantity}_small"] for r in rows]),
            np.array([r[f"{quantity}_big"] for r in rows]))


def seed_samples(datasets, quantity: str) -> tuple[np.ndarray, np.ndarray]:
    """(small, big) samples of ``quantity``'s steady mean: one per seed's pair, the mean of
    its half turns' means.  The seeds are independent whatever the correlation of one bed's
    half turns."""
    means = [half_turn_samples([ds], quantity) for ds in datasets]
    return (np.array([np.nanmean(s) for s, _ in means]),
            np.array([np.nanmean(b) for _, b in means]))


#: how :func:`mode_slopes` may sample a mode's steady means: per half turn or per seed
SAMPLES = {"half turns": half_turn_samples, "seeds": seed_samples}


def pair_intervals(datasets) -> dict:
    """``{quantity: Interval}`` of the big/small ratio of P_tilde and V_tilde, over the seeds'
    pairs ``datasets`` of one mode."""
    return {q: ratio_interval(*half_turn_samples(datasets, q)) for q in ("P_tilde", "V_tilde")}


def mode_slopes(by_mode: dict, samples: str = "half turns") -> dict:
    """``{quantity: Interval}`` of the slope through the origin across modes.

    Parameters
    ----------
    by_mode : dict
        ``{mode: [datasets, one per seed]}``.
    samples : {"half turns", "seeds"}
        - ``"half turns"``: one sample per steady half turn of every seed (may be correlated);
        - ``"seeds"``: one sample per seed (:func:`seed_samples`), which needs two seeds or
          more per mode.
    """
    take = SAMPLES[samples]
    return {q: slope_interval({m: take(d, q) for m, d in by_mode.items()})
            for q in ("P_tilde", "V_tilde")}


def phase_curves(datasets, parts: int = 12) -> list[dict]:
    """The phase-averaged curves of both tests over the seeds' half turns, and their spread.

    Each row is a ``parts``-th of the half turn (``phase``: its start as a fraction of it),
    with, for q in P_tilde and V_tilde and each size, the mean over the seeds of each seed's
    phase mean (``"<q>_<size>"``) and the seed-to-seed standard deviation of those
    (``"<q>_<size>_sd"``, NaN with one seed); ``"<q>_parting"`` is the big curve minus the
    small one over the pooled seed spread sqrt(sd_s^2 + sd_b^2): beyond about 2, the curves
    part by more than the seeds do.
    """
    per_seed = [phase_means(ds, parts) for ds in datasets]
    rows = []
    for j in range(parts):
        row = {"phase": j / parts}
        for q in ("P_tilde", "V_tilde"):
            for size in ("small", "big"):
                vals = np.array([p[j][f"{q}_{size}"] for p in per_seed])
                row[f"{q}_{size}"] = float(np.nanmean(vals))
                row[f"{q}_{size}_sd"] = float(np.std(vals, ddof=1)) if len(vals) > 1 else math.nan
            spread = math.hypot(row[f"{q}_small_sd"], row[f"{q}_big_sd"])
            row[f"{q}_parting"] = ((row[f"{q}_big"] - row[f"{q}_small"]) / spread
                                   if spread > 0 else math.nan)
        rows.append(row)
    return rows
