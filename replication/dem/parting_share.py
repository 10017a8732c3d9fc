"""The share of the paper pair's parting that a variant pair keeps, with its interval.

The paper pair of a mode parts by b: big minus small, the mean over its n bed seeds.  A variant
pair (``twin=exact`` or ``twin=law-similar``, ``replication.dem.knobs``), run on m seeds, parts
by a: its big minus small, the mean over its m pairs.  If the variant keeps a share s of the
paper pair's size effect, a = s b up to the seeds' noise, and s says what the variant's inputs
leave of the parting:

- the exact twin scales every DEM input, so s = 0 under an error-free harness;
- the law-similar pair keeps the paper big test's grains and bar but makes the law's groups
  the small test's, so s is the share that the grains' and the bar's size over L carry, and
  1 - s the share of the law's groups (docs/dem_twin.md#what-parts-the-pairs).

The interval is Fieller's for a ratio of two normal estimates (Fieller 1954, J. R. Stat. Soc.
B 16, 175): the s with (a - s b)^2 <= t^2 (var_a + s^2 var_b), where sigma^2 is one seed's
within-size variance pooled over the paper seeds (2 (n - 1) dof), var_b = 2 sigma^2 / n,
var_a = 2 sigma^2 / m, and t is Student's two-sided ``level`` quantile at those dof.  It is
bounded only where the paper pair's parting is resolved from zero (b^2 > t^2 var_b).

Two shares are given: of the steady mean, and of the phase block where the paper pair parts
most.  That block is chosen from the paper pair's own differences, which makes its b large by
selection; its interval is therefore one of the K blocks' simultaneous intervals (level
1 - (1 - level) / K, Bonferroni), which covers every block's share at once, the chosen one
included, with probability ``level`` at least.

The variant's tests are taken as draws independent of the paper seeds' tests.  They share a
bed seed with them (a twin's small test is its seed's small test, rerun), which may correlate
a variant's small test with the paper's of that seed; a positive correlation c adds
-2 s c sigma^2 / n to var(a - s b), so leaving it out widens the interval where s > 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from .seed_overlap import BLOCKS, seed_curves
from .statistics import LEVEL, Interval
from .twin_check import pooled_sd


def share_interval(a: float, b: float, var_a: float, var_b: float, dof: float,
                   level: float = LEVEL, n: tuple = ()) -> Interval:
    """Fieller's ``level`` interval for s = a / b, a and b independent normal estimates.

    Parameters
    ----------
    a, b : float
        The variant's and the paper pair's big minus small.
    var_a, var_b : float
        Their variances, estimated with ``dof`` degrees of freedom.
    n : tuple of int
        The samples behind it, stored in the interval.

    Returns
    -------
    Interval
        Unbounded (-inf, inf) where b is not resolved from zero.
    """
    t2 = float(stats.t.ppf(0.5 + level / 2, dof)) ** 2
    s = a / b if b != 0 else math.nan
    qa = b * b - t2 * var_b
    qb = a * b
    qc = a * a - t2 * var_a
    disc = qb * qb - qa * qc
    if qa <= 0 or disc < 0:
        return Interval(s, -math.inf, math.inf, dof, n)
    root = math.sqrt(disc)
    return Interval(s, (qb - root) / qa, (qb + root) / qa, dof, n)


@dataclass(frozen=True)
class Share:
    """The share of the paper pair's parting that one variant keeps, for one quantity.

    Attributes
    ----------
    variant : str
        E.g. "law-similar".
    seeds : int
        The variant pairs behind it (m).
    mean : Interval
        The share of the steady mean's big minus small.
    block : int
        The phase block where the paper pair parts most (by its seeds' means).
    at_block : Interval
        The share in that block, a simultaneous interval over the blocks (module docstring).
    """

    variant: str
    seeds: int
    mean: Interval
    block: int
    at_block: Interval


def _pair_difference(curves: dict) -> tuple[np.ndarray, float]:
    """(big minus small per block, of the steady mean), each the mean over the pairs."""
    return ((curves["big"] - curves["small"]).mean(0),
            float((curves["big_mean"] - curves["small_mean"]).mean()))


def share_of_curves(paper: dict, own: dict, label: str, level: float = LEVEL) -> Share:
    """:func:`parting_share` on the seeds' folded curves.

    Parameters
    ----------
    paper, own : dict
        :func:`.seed_overlap.seed_curves` of the paper pairs (two or more) and of the
        variant's pairs (one or more).
    label : str
        The variant's name.
    """
    n, m = len(paper["small"]), len(own["small"])
    if n < 2:
        raise ValueError(f"seeds: {n}; the share needs two or more paper pairs")
    if m < 1:
        raise ValueError(f"variant {label!r}: no pair; run it with --set twin=...")
    sd, dof = pooled_sd(paper["small"], paper["big"])
    sd_mean, _ = pooled_sd(paper["small_mean"][:, None], paper["big_mean"][:, None])
    b_block, b_mean = _pair_difference(paper)
    a_block, a_mean = _pair_difference(own)
    j = int(np.argmax(np.abs(b_block / sd)))

    def share(a, b, s, at):
        return share_interval(a, b, 2 * s * s / m, 2 * s * s / n, dof, at, (m, n))

    simultaneous = 1 - (1 - level) / len(b_block)
    return Share(label, m, share(a_mean, b_mean, sd_mean[0], level), j,
                 share(a_block[j], b_block[j], sd[j], simultaneous))


def parting_share(seeds, variant: list, quantity: str, label: str, blocks: int = BLOCKS,
                  level: float = LEVEL) -> Share:
    """The share of the paper pair's parting that the variant's pairs keep (module docstring).

    Parameters
    ----------
    seeds : list of xarray.Dataset
        The paper pair of one mode, one per bed seed (two or more).
    variant : list of xarray.Dataset
        The variant's pairs of the same mode, one per seed it was run on (one or more).
    quantity : {"P_tilde", "V_tilde"}
    label : str
        The variant's name.

    Raises
    ------
    ValueError
        With fewer than two paper seeds (no seed-to-seed spread) or no variant pair.
    """
    if not variant:
        raise ValueError(f"variant {label!r}: no pair; run it with --set twin=...")
    return share_of_curves(seed_curves(seeds, quantity, blocks),
                           seed_curves(variant, quantity, blocks), label, level)
