"""A DEM pair run longer than its tier (how much does a half turn's mean scatter?).

What the spec rules fix: only the run length changes, and with it the snapshots (at the quarters
of the run) and the step count; beds, contacts, step, masses and speeds stay those of the tier.
The longer run's steady window holds whole half turns T_half = pi sqrt(g_tilde) after the
transient, so its length fixes how many.
"""
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from replication.dem import tiers
from replication.dem.agreement import TRANSIENT_T_TILDE, departure, half_turns_needed
from replication.dem.variants import STUDIES
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"
STUDY = STUDIES["duration"]
D_VARIANT = STUDY.values("quick", "walking")[0]


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def test_only_the_length_changes(tables):
    own = tiers.tier_of(tables, "quick", "walking").duration_t_tilde
    assert D_VARIANT > own
    base = tiers.run_specs(tables, "walking", "quick")
    long = tiers.run_specs(tables, "walking", "quick", duration_t_tilde=D_VARIANT)
    for size in tiers.SIZES:
        b, s = base[size], long[size]
        assert s.duration_t_tilde == D_VARIANT
        assert s.snapshot_t_tilde == tuple(q * D_VARIANT for q in (0.25, 0.5, 0.75, 1.0))
        assert s.n_steps == pytest.approx(b.n_steps * D_VARIANT / own, rel=1e-3)
        same = dataclasses.replace(s, duration_t_tilde=b.duration_t_tilde,
                                   snapshot_t_tilde=b.snapshot_t_tilde)
        assert same.to_json() == b.to_json()


@pytest.mark.parametrize(("mode", "long_k"), [("walking", 2), ("skipping", 12)])
def test_the_longer_window_holds_more_half_turns(tables, mode, long_k):
    pair = tables.dem.pairs[mode]
    # t~ = t sqrt(g / L) and g~ = g / (L omega^2): a half turn, pi / omega, is pi sqrt(g~) in t~
    g_tilde = pair.small.g / (pair.small.L * pair.small.omega**2)
    T_half = math.pi * math.sqrt(g_tilde)
    own = tiers.tier_of(tables, "quick", mode).duration_t_tilde
    (d,) = STUDY.values("quick", mode)
    # the window: the last k = max(1, floor((t_end - t_transient) / T_half)) half turns; at the
    # tier's length not one whole half turn follows the transient, so its one reaches back into it
    assert (own - TRANSIENT_T_TILDE[mode]) / T_half < 1
    assert math.floor((d - TRANSIENT_T_TILDE[mode]) / T_half) == long_k


def test_departure_is_zero_for_a_repeat_and_finds_where_a_run_parts():
    t = np.arange(0.0, 10.0, 0.05)
    y = np.sin(t)

    def ds(tt, yy):
        return xr.Dataset({"P_tilde": (("size", "sample"), np.stack([yy, yy]))},
                          coords={"size": ["small", "big"],
                                  "t_tilde": (("size", "sample"), np.stack([tt, tt]))})
    t_long = np.arange(0.0, 20.0, 0.05)
    y_long = np.sin(t_long)
    gap, t0 = departure(ds(t, y), ds(t_long, y_long), "small")
    assert gap == 0.0 and math.isnan(t0)
    y_long = y_long + np.where(t_long >= 6.0 - 1e-9, 0.1, 0.0)
    gap, t0 = departure(ds(t, y), ds(t_long, y_long), "big")
    assert gap == pytest.approx(0.1 / math.sqrt(np.mean(y**2)))
    assert t0 == pytest.approx(6.0)


def test_committed_longer_pair_differs_from_its_pair_only_by_the_length(tables,
                                                                       committed_variant_beds):
    for mode in STUDY.modes("quick"):
        for d in STUDY.values("quick", mode):
            beds = committed_variant_beds(tables, mode, "dem_duration", duration_t_tilde=d,
                                          outside=("duration_t_tilde", "snapshot_t_tilde"))
            for bed_a, bed_b in beds.values():
                assert bed_a == bed_b


def test_half_turns_needed_follows_the_standard_error_of_a_mean():
    # ratios 0.9 and 1.1: s.d. (ddof 1) = 0.2 / sqrt(2) = 0.14142, s.e. of two = 0.1, and a
    # 3 % standard error needs (0.14142 / 0.03)^2 = 22.2 -> 23 half turns
    n = half_turns_needed([0.9, 1.1], 0.03)
    assert n["k"] == 2
    assert n["sd"] == pytest.approx(0.2 / np.sqrt(2), rel=1e-12)
    assert n["standard_error"] == pytest.approx(0.1, rel=1e-12)
    assert n["needed"] == 23
    # identical half turns are already known to any tolerance with one
    assert half_turns_needed([1.0, 1.0, 1.0])["needed"] == 1
    # NaN half turns (a zero small mean) are left out
    assert half_turns_needed([0.9, float("nan"), 1.1])["k"] == 2


@pytest.mark.parametrize("ratios, tol, field", [([1.0], 0.03, "ratios"),
                                                ([1.0, float("nan")], 0.03, "ratios"),
                                                ([0.9, 1.1], 0.0, "tolerance")])
def test_half_turns_needed_refuses_what_it_cannot_measure(ratios, tol, field):
    with pytest.raises(ValueError, match=field):
        half_turns_needed(ratios, tol)
