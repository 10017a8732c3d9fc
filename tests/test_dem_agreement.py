"""Agreement measures of a DEM pair on synthetic curves whose answers follow by hand.

A pair with g_tilde = 1 has the half turn T_half = pi sqrt(g_tilde) = pi; a walking run of
5 + 2 pi in t_tilde has the transient 5 and a steady window of exactly two half turns.  The
small test's P~ is 0.5 + sin(2 t) (period pi, the half turn); the big test's is the same plus
0.3 in the third sixth of each half turn only.
"""
import math

import numpy as np
import pytest
import xarray as xr

from replication.dem.agreement import agreement, half_turn_means, phase_means, steady_window

T_END = 5.0 + 2.0 * math.pi
BUMP = 0.3


def _pair(n=20001):
    t = np.linspace(0.0, T_END, n)
    phase = np.floor((t - 5.0) / (math.pi / 6)).astype(int) % 6
    small = 0.5 + np.sin(2.0 * (t - 5.0))
    big = small + np.where((t > 5.0) & (phase == 2), BUMP, 0.0)
    z = np.cos(2.0 * (t - 5.0))
    data = {
        "P_tilde": (("size", "sample"), np.stack([small, big])),
        "V_tilde": (("size", "sample"), np.stack([small, small])),
        "z_over_L": (("size", "sample"), np.stack([z, z])),
        "g_tilde": (("size",), np.array([1.0, 1.0])),
    }
    coords = {"size": ["small", "big"], "t_tilde": (("size", "sample"), np.stack([t, t]))}
    return xr.Dataset(data, coords=coords, attrs={"mode": "walking"})


def test_window_is_two_half_turns_after_the_transient():
    start, end, k, T_half = steady_window(_pair(2001))
    assert (k, T_half) == (2, pytest.approx(math.pi))
    assert (start, end) == (pytest.approx(5.0), pytest.approx(T_END))


def test_phase_means_find_the_part_where_the_curves_part():
    ds = _pair()
    rows = phase_means(ds, 6)
    rms_s = math.sqrt(0.25 + 0.5)  # RMS of 0.5 + sin over whole periods
    w = math.pi / 6
    for j, r in enumerate(rows):
        # mean of 0.5 + sin(2 s) over s in [j w, (j + 1) w]
        expected = 0.5 + (math.cos(2 * j * w) - math.cos(2 * (j + 1) * w)) / (2 * w)
        assert r["P_tilde_small"] == pytest.approx(expected, abs=1e-3)
        assert r["dP_over_rms"] == pytest.approx(BUMP / rms_s if j == 2 else 0.0, abs=1e-3)
        assert r["start"] == pytest.approx(5.0 + j * w)
    mean_diff = agreement(ds)["P_tilde"]["mean_diff_over_rms"]
    assert mean_diff == pytest.approx(BUMP / 6 / rms_s, abs=1e-3)
    assert np.mean([r["dP_over_rms"] for r in rows]) == pytest.approx(mean_diff, abs=1e-3)


@pytest.mark.parametrize("bad", [0, -1, 2.5])
def test_phase_means_refuses_a_bad_part_count(bad):
    with pytest.raises(ValueError, match="parts"):
        phase_means(_pair(2001), bad)


def test_half_turn_means_split_the_window_and_average_to_its_mean():
    # The big test: the small one plus 0.2 in the second half turn only.  Over whole periods
    # sin averages to 0, so the small means are 0.5 in both half turns, the big ones 0.5 and
    # 0.7: ratios 1.0 and 1.4, and over the window (0.5 + 0.7) / 2 / 0.5 = 1.2.
    ds = _pair()
    t = ds["t_tilde"].sel(size="small").values
    small = ds["P_tilde"].sel(size="small").values
    big = small + np.where(t > 5.0 + math.pi, 0.2, 0.0)
    ds["P_tilde"] = (("size", "sample"), np.stack([small, big]))
    rows = half_turn_means(ds)
    assert [r["start"] for r in rows] == [pytest.approx(5.0), pytest.approx(5.0 + math.pi)]
    assert [r["end"] for r in rows] == [pytest.approx(5.0 + math.pi), pytest.approx(T_END)]
    assert [r["P_tilde_small"] for r in rows] == [pytest.approx(0.5, abs=1e-3)] * 2
    assert [r["P_tilde_ratio"] for r in rows] == [pytest.approx(1.0, abs=1e-3),
                                                  pytest.approx(1.4, abs=1e-3)]
    assert [r["V_tilde_ratio"] for r in rows] == [pytest.approx(1.0)] * 2
    assert agreement(ds)["P_tilde"]["ratio"] == pytest.approx(1.2, abs=1e-3)
