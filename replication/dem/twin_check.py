"""Whether a twin pair collapses: its big test against its small one, in units of the seeds.

A twin pair (``twin=exact``, ``twin=law-similar``; ``replication.dem.knobs``) has one bed seed:
its small test and a big test that is, or is meant to be, a draw of the small test's process.
Its parting is judged against the seed-to-seed spread of the paper pair's seeds of the same mode
(``seeds``: one pair per bed seed), folded onto the half turn in ``BLOCKS`` phase blocks as in
:mod:`.seed_overlap`.

The statistic, per block j: the twin pairs' difference D_j = y_big,j - y_small,j (the mean
over the m twin pairs, one per bed seed they were run on) over s_j sqrt(2 / m), with s_j the
pooled within-size s.d. of one seed's block mean over the seeds.  Under the null (each big
test a draw of the small test's process, independent of it), D_j has variance
2 sigma_j^2 / m and the ratio is Student's t with the pooled s.d.'s 2 (n - 1) degrees of
freedom.  Sharing the small test's bed, as the exact twin does, only makes D_j smaller, so
the test is conservative for it.  The blocks are combined by Bonferroni, as in
:mod:`.seed_overlap`: the pair *parts* when some block's two-sided p is below
``(1 - level) / BLOCKS``, and otherwise *collapses*: it parts no more than two seeds do.

The steady means get the same test, with the s.d. of one seed's steady mean.  Differences are
given in units of one seed's s.d. (``effect``) and of the small test's RMS.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy import stats

from .seed_overlap import BLOCKS, overlap, seed_curves
from .statistics import LEVEL

#: the outcomes
COLLAPSES, PARTS = "collapses", "parts"


@dataclass(frozen=True)
class TwinParting:
    """The twin pair's parting of one quantity.

    Attributes
    ----------
    effect : ndarray
        D_j / s_j per phase block [seed s.d.].
    pairs : int
        The twin pairs behind D (m).
    p : ndarray
        Two-sided p of each block (not adjusted).
    mean_effect, mean_p : float
        The same for the steady means.
    mean_over_rms : float
        Big minus small of the steady mean over the small test's RMS [-].
    dof : float
        2 (n - 1), n the seeds.
    verdict : str
        ``COLLAPSES`` or ``PARTS``.
    """

    effect: np.ndarray
    pairs: int
    p: np.ndarray
    mean_effect: float
    mean_p: float
    mean_over_rms: float
    dof: float
    verdict: str

    @property
    def family_p(self) -> float:
        """The Bonferroni-adjusted p over the blocks."""
        return float(min(1.0, len(self.p) * np.min(self.p)))

    @property
    def parting(self) -> np.ndarray:
        """Indices of the blocks whose p is below the family's per-block level."""
        return np.flatnonzero(self.p < (1 - LEVEL) / len(self.p))


def pooled_sd(small: np.ndarray, big: np.ndarray) -> tuple[np.ndarray, float]:
    """Pooled within-size s.d. over the seeds (axis 0), and its degrees of freedom."""
    n = small.shape[0]
    ss = ((small - small.mean(0)) ** 2).sum(0) + ((big - big.mean(0)) ** 2).sum(0)
    dof = 2.0 * (n - 1)
    return np.sqrt(ss / dof), dof


def _p(ratio, dof: float):
    return 2.0 * stats.t.sf(np.abs(ratio), dof)


def twin_test(d, d_mean: float, small, big, small_mean, big_mean, level: float = LEVEL,
              pairs: int = 1) -> tuple[np.ndarray, np.ndarray, float, float, float]:
    """The test of the module docstring on arrays.

    Parameters
    ----------
    d : array_like, shape (blocks,)
        The twin pairs' big minus small folded curve (their mean).
    d_mean : float
        The same of the steady means.
    pairs : int
        The twin pairs behind ``d`` (m).
    small, big : array_like, shape (seeds, blocks)
        The seeds' folded curves of each size.
    small_mean, big_mean : array_like, shape (seeds,)
        The seeds' steady means.

    Returns
    -------
    (effect, p, mean_effect, mean_p, dof)
    """
    sd, dof = pooled_sd(np.asarray(small, float), np.asarray(big, float))
    sd_mean, _ = pooled_sd(np.asarray(small_mean, float)[:, None],
                            np.asarray(big_mean, float)[:, None])
    effect = np.asarray(d, float) / sd
    mean_effect = float(d_mean / sd_mean[0])
    scale = math.sqrt(2.0 / pairs)
    return (effect, _p(effect / scale, dof), mean_effect,
            float(_p(mean_effect / scale, dof)), dof)


def twin_parting(twin, seeds, quantity: str, blocks: int = BLOCKS,
                 level: float = LEVEL) -> TwinParting:
    """The twin pair(s) ``twin`` of ``quantity`` against the seeds' pairs ``seeds`` of its mode.

    Parameters
    ----------
    twin : xarray.Dataset or list of xarray.Dataset
        The twin pair, or one per bed seed it was run on.
    seeds : list of xarray.Dataset
        The paper pair of the same mode and tier, one per bed seed (two or more).
    quantity : {"P_tilde", "V_tilde"}

    Raises
    ------
    ValueError
        With fewer than two seeds (no seed-to-seed spread).
    """
    if len(seeds) < 2:
        raise ValueError(f"seeds: {len(seeds)}; the twin's parting needs two or more pairs")
    twins = list(twin) if isinstance(twin, list | tuple) else [twin]
    spread = seed_curves(seeds, quantity, blocks)
    own = seed_curves(twins, quantity, blocks)
    d_mean = float((own["big_mean"] - own["small_mean"]).mean())
    effect, p, mean_effect, mean_p, dof = twin_test(
        (own["big"] - own["small"]).mean(0), d_mean, spread["small"], spread["big"],
        spread["small_mean"], spread["big_mean"], level, len(twins))
    verdict = PARTS if np.any(p < (1 - level) / blocks) else COLLAPSES
    return TwinParting(effect, len(twins), p, mean_effect, mean_p, d_mean / own["rms"], dof,
                       verdict)


@dataclass(frozen=True)
class Parting:
    """One pair's big minus small of one quantity, in units of one seed's s.d.

    Attributes
    ----------
    pair : str
        What the pair is, e.g. "paper, 3 seeds" or "exact twin, seed 1".
    mean_effect : float
        Big minus small of the steady mean [seed s.d.].
    block_effect : ndarray
        Big minus small per phase block [seed s.d.].
    verdict : str
        The pair's verdict: :mod:`.seed_overlap`'s for the paper pair, :func:`twin_parting`'s
        for a twin pair.
    """

    pair: str
    mean_effect: float
    block_effect: np.ndarray
    verdict: str

    @property
    def widest_block(self) -> int:
        """The block where big and small are furthest apart."""
        return int(np.argmax(np.abs(self.block_effect)))


def attribution(seeds, twins: dict, quantity: str, blocks: int = BLOCKS) -> list[Parting]:
    """The paper pair's parting beside each twin pair's, in units of the paper seeds' spread.

    Under the scaling each estimates the same size effect delta (big minus small over one
    seed's s.d.): the paper pair from its seed means, a twin pair from its one seed.  The exact
    twin differs from the paper's big test in every DEM input, so it must give 0; the
    law-similar pair differs from it in the grains' and the bar's size over L alone, so what
    it keeps of the paper pair's parting is what d/L carries, and the rest the law's groups.

    Parameters
    ----------
    seeds : list of xarray.Dataset
        The paper pair of one mode, one per bed seed (two or more).
    twins : dict
        {label: twin pair dataset} of the same mode.
    quantity : {"P_tilde", "V_tilde"}
    """
    spread = seed_curves(seeds, quantity, blocks)
    sd, _ = pooled_sd(spread["small"], spread["big"])
    sd_mean, _ = pooled_sd(spread["small_mean"][:, None], spread["big_mean"][:, None])
    block = (spread["big"].mean(0) - spread["small"].mean(0)) / sd
    mean = float((spread["big_mean"].mean() - spread["small_mean"].mean()) / sd_mean[0])
    out = [Parting(f"paper, {len(seeds)} seeds", mean, block,
                   overlap(seeds, quantity, blocks).verdict)]
    for label, twin in twins.items():
        r = twin_parting(twin, seeds, quantity, blocks)
        out.append(Parting(label, r.mean_effect, r.effect, r.verdict))
    return out


def rerun_pair(first, second):
    """Two realisations of one small test as a pair, the first's as "small", the second's as
    "big": judged by :func:`twin_parting`, the parting a rerun alone gives (a control for the
    exact twin's).

    Parameters
    ----------
    first, second : xarray.Dataset
        Pairs whose small tests have the same run spec (``run_spec_hash_small``).

    Raises
    ------
    ValueError
        If their small tests are different runs.
    """
    if first.attrs.get("run_spec_hash_small") != second.attrs.get("run_spec_hash_small"):
        raise ValueError("run_spec_hash_small: the two small tests are different runs; give two "
                         "datasets that hold the same small test")
    keep = [v for v in first.data_vars if "snapshot" not in first[v].dims]
    small = first[keep].isel(size=[0])
    big = second[keep].isel(size=[0]).assign_coords(size=["big"])
    pair = xr.concat([small, big], dim="size", join="outer")
    pair.attrs = dict(first.attrs)
    return pair
