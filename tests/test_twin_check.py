"""The twin pair's test (``replication.dem.twin_check``) against what it promises.

Synthetic data as ``tests/test_seed_overlap.py`` makes it: every seed's half turns an AR(1)
process across the half turns, one series per phase block.  Under the null the twin pair's
big and small tests are two independent draws of the seeds' process, so each block's ratio
D / (s sqrt 2) is Student's t with 2 (n - 1) dof and the Bonferroni family over K
independent blocks rejects with probability 1 - (1 - a / K)^K = 0.04909 (a = 0.05, K = 4);
with m twin pairs their mean difference has variance 2 sigma^2 / m and its ratio over
s sqrt(2 / m) is the same t.
TRIALS = 4000 experiments; the rate must lie within 3 binomial standard errors of it
([0.0389, 0.0593]).  A twin that shares its small test's state (D = 0 up to a small part)
rejects less: at most that rate.  A shift of 6 true seed s.d. in one block is found with the power
of the noncentral t (noncentrality 6 / sqrt 2 at 2 (n - 1) = 6 dof, 4 seeds) in that block or
a false alarm in the other three, computed here.
"""
import math

import numpy as np
from scipy import stats
from test_seed_overlap import TRIALS, _ar1, _binomial_band, _fold_sd

from replication.dem import twin_check as tc

K = 4
ALPHA = 0.05


def _experiments(rng, seeds: int, shift: float = 0.0, shared_state: float = 0.0,
                 pairs: int = 1):
    """(rejections of the family, mean rejections) over TRIALS synthetic experiments, each
    with ``pairs`` twin pairs."""
    spread_s = _ar1(rng, TRIALS, seeds).mean(axis=2)
    spread_b = _ar1(rng, TRIALS, seeds).mean(axis=2)
    small = _ar1(rng, TRIALS, pairs).mean(axis=2)  # (trials, pairs, blocks)
    big = (shared_state * small
           + math.sqrt(1 - shared_state**2) * _ar1(rng, TRIALS, pairs).mean(axis=2))
    big = big + shift * _fold_sd() * np.eye(K)[0]  # in units of a folded block's true s.d.
    d = (big - small).mean(axis=1)
    family = means = 0
    for i in range(TRIALS):
        effect, p, _, mean_p, _ = tc.twin_test(
            d[i], d[i].mean(), spread_s[i], spread_b[i], spread_s[i].mean(1),
            spread_b[i].mean(1), pairs=pairs)
        family += bool(np.any(p < ALPHA / K))
        means += mean_p < ALPHA
    return family / TRIALS, means / TRIALS


def test_false_alarms_are_at_the_nominal_rate_for_an_independent_twin():
    family, _ = _experiments(np.random.default_rng(11), seeds=3)
    lo, hi = _binomial_band(1 - (1 - ALPHA / K) ** K)
    assert lo <= family <= hi, family


def test_false_alarms_are_at_the_nominal_rate_for_two_independent_twin_pairs():
    family, _ = _experiments(np.random.default_rng(14), seeds=4, pairs=2)
    lo, hi = _binomial_band(1 - (1 - ALPHA / K) ** K)
    assert lo <= family <= hi, family


def test_a_twin_that_shares_its_small_tests_state_alarms_less():
    family, _ = _experiments(np.random.default_rng(12), seeds=3, shared_state=0.9)
    _, hi = _binomial_band(1 - (1 - ALPHA / K) ** K)
    assert family <= hi, family


def test_a_shift_in_one_block_is_found_with_the_noncentral_t_power():
    seeds, shift = 4, 6.0
    dof = 2 * (seeds - 1)
    crit = stats.t.ppf(1 - ALPHA / K / 2, dof)
    lam = shift / math.sqrt(2.0)
    one = stats.nct.sf(crit, dof, lam) + stats.nct.cdf(-crit, dof, lam)
    expected = 1 - (1 - one) * (1 - ALPHA / K) ** (K - 1)
    family, _ = _experiments(np.random.default_rng(13), seeds=seeds, shift=shift)
    lo, hi = _binomial_band(expected)
    assert lo <= family <= hi, (family, expected)


def test_the_claims_row_reads_each_twin_pair_present(tmp_path):
    """Wiring: with a pair standing in for the walking twin, the row gives that mode's verdicts
    as ``twin_parting`` computes them; with none, it is "not measured"."""
    import shutil
    from pathlib import Path

    from replication.datasets import read_dataset
    from replication.report import claims
    from replication.tables import load_tables

    data = Path(__file__).resolve().parents[1] / "data"
    src = claims.Sources(tmp_path, load_tables(), "quick")
    row = next(c for c in claims.rows(src) if "rescaled" in c.claim)
    assert row.verdict == "not measured"
    for path in data.glob("dem_walking*_paper.nc"):
        shutil.copyfile(path, tmp_path / path.name)
    shutil.copyfile(data / "dem_walking_seed2_paper.nc", tmp_path / "dem_walking_twin_paper.nc")
    row = next(c for c in claims.rows(src) if "rescaled" in c.claim)
    seeds = [read_dataset(data / n) for n in ("dem_walking_paper.nc",
                                              "dem_walking_seed2_paper.nc")]
    twin = read_dataset(tmp_path / "dem_walking_twin_paper.nc")
    expected = ", ".join(f"walking {label} {tc.twin_parting(twin, seeds, q).verdict}"
                         for q, label in (("P_tilde", "P~"), ("V_tilde", "V~")))
    assert row.verdict == expected


def test_the_paper_pairs_parting_is_the_mean_of_its_seeds_as_twins():
    """Linearity: each seed's pair, taken as a twin, estimates the size effect from one seed;
    their mean over the seeds is the seed means' difference, the paper pair's estimate, in
    every block and in the steady mean (same pooled s.d.)."""
    from pathlib import Path

    from replication.dem.replicates import seed_pairs

    data = Path(__file__).resolve().parents[1] / "data"
    seeds = seed_pairs(data, "skipping", "paper")
    for quantity in ("P_tilde", "V_tilde"):
        paper, *as_twins = tc.attribution(
            seeds, {f"seed {k}": ds for k, ds in enumerate(seeds, 1)}, quantity)
        assert paper.pair == f"paper, {len(seeds)} seeds"
        np.testing.assert_allclose(np.mean([r.block_effect for r in as_twins], axis=0),
                                   paper.block_effect, rtol=1e-12, atol=1e-12)
        assert math.isclose(np.mean([r.mean_effect for r in as_twins]), paper.mean_effect,
                            rel_tol=1e-12, abs_tol=1e-12)


def test_a_run_paired_with_itself_as_its_rerun_does_not_part():
    """``rerun_pair`` of a dataset with itself pairs one realisation with itself: D = 0 in
    every block and in the steady mean, whatever the seeds' spread. Two datasets whose small
    tests are different runs are refused."""
    from pathlib import Path

    import pytest

    from replication.datasets import read_dataset
    from replication.dem.replicates import seed_pairs

    data = Path(__file__).resolve().parents[1] / "data"
    ds = read_dataset(data / "dem_walking_paper.nc")
    seeds = seed_pairs(data, "walking", "paper")
    for quantity in ("P_tilde", "V_tilde"):
        r = tc.twin_parting(tc.rerun_pair(ds, ds), seeds, quantity)
        np.testing.assert_array_equal(r.effect, 0.0)
        assert r.mean_effect == 0.0 and r.verdict == tc.COLLAPSES
    with pytest.raises(ValueError, match="run_spec_hash_small"):
        tc.rerun_pair(ds, read_dataset(data / "dem_walking_seed2_paper.nc"))
