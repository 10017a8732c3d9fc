"""Table I in the RFT model: the paper's Fig. 4 slopes and Fig. 5 power ratio.

Expected values are the paper's claims (slopes within 3 % of 1; a dimensional power ratio of
2.45 for Pair C) read from paper_tables.yaml, and the exact-scaling identity (slope 1) when
the big inputs are recomputed from the small ones.
"""

import numpy as np
import pytest

from replication.runs import pairc_cycles, table1_rft
from replication.tables import load_tables

TABLES = load_tables()
XI = TABLES.modelling.rft_xi


def _slopes(batch):
    P = batch["P_tilde_mean"].values.reshape(3, 12, 2)
    V = batch["V_tilde_mean"].values.reshape(3, 12, 2)
    out = {}
    for k, key in enumerate("ABC"):
        # least squares through the origin, big (y) against small (x), written out here
        out[(key, "P")] = (P[k, :, 0] * P[k, :, 1]).sum() / (P[k, :, 1] ** 2).sum()
        out[(key, "V")] = (V[k, :, 0] * V[k, :, 1]).sum() / (V[k, :, 1] ** 2).sum()
    return out


@pytest.fixture(scope="module")
def table1():
    return table1_rft.run_batch(table1_rft.table1_inputs(TABLES), XI)


@pytest.fixture(scope="module")
def table1_exact():
    return table1_rft.run_batch(table1_rft.table1_inputs(TABLES, exact=True), XI)


def test_table1_has_72_converged_runs(table1):
    assert table1.sizes["run"] == 72
    assert (table1["newton_failures"].values == 0).all()
    assert (table1["valid"].values == 1).all()
    assert (table1["P_tilde_mean"].values > 0).all()
    assert (table1["V_tilde_mean"].values > 0).all()


def test_six_slopes_within_the_papers_three_percent(table1):
    tol = TABLES.claims.slope_tolerance
    slopes = _slopes(table1)
    assert len(slopes) == TABLES.claims.slope_datasets
    for key, slope in slopes.items():
        assert abs(slope - TABLES.claims.slope_predicted) < tol, (key, slope)


def test_exactly_scaled_inputs_give_slope_one(table1_exact):
    for key, slope in _slopes(table1_exact).items():
        assert slope == pytest.approx(1.0, abs=5e-3), key


def test_exact_scaling_recomputes_only_the_big_driving_inputs():
    table = table1_rft.table1_inputs(TABLES)
    exact = table1_rft.table1_inputs(TABLES, exact=True)
    for a, b in zip(table, exact, strict=True):
        assert (a["L"], a["D"], a["g"]) == (b["L"], b["D"], b["g"])
        if a["size"] == "small":
            assert (a["M"], a["omega"]) == (b["M"], b["omega"])
        else:  # Table I rounds the masses and speeds to three digits
            assert b["M"] == pytest.approx(a["M"], rel=0.02)
            assert b["omega"] == pytest.approx(a["omega"], rel=0.02)


def test_the_slopes_are_not_trivially_one(table1):
    # the means span a real range (otherwise a slope of 1 would say nothing)
    P = table1["P_tilde_mean"].values.reshape(3, 12, 2)
    assert (P.max(axis=1) / P.min(axis=1) > 1.5).all()


def test_fig5_dimensional_power_ratio():
    runs = pairc_cycles.fig5_runs(TABLES)
    assert [(r["mass_pair"], r["omega_pair"], r["size"]) for r in runs] == [
        (1, 1, "big"), (1, 1, "small"), (3, 4, "big"), (3, 4, "small")]
    batch = table1_rft.run_batch(runs, XI)
    P = batch["P_mean"].values.reshape(2, 2)
    for ratio in P[:, 0] / P[:, 1]:
        assert ratio == pytest.approx(TABLES.claims.fig5_power_ratio, rel=0.02)
    assert np.all(P > 0)
