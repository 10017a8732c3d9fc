"""replication.dem.clearance: the bar's gap over its bed's floor, against hand geometry."""
import json
import math

import numpy as np
import pytest
import xarray as xr

from replication.dem import clearance

L = 0.02  # [m]
R_MIN, R_MAX = 0.000254, 0.000381  # [m] the paper's grain radii
SPHERE = 0.0008  # [m] the bar's sphere diameter


def _pair(z_over_L, angle, depth_L=1.0, snapshot_floor_L=None):
    """A pair dataset whose two tests hold the bar at ``z_over_L`` and ``angle`` throughout."""
    t = np.arange(0.05, 30.0001, 0.05)
    run = {"sphere_diameter": SPHERE,
           "bed": {"depth_L": depth_L, "contact": {"r_min": R_MIN, "r_max": R_MAX}}}
    data = {"t_tilde": (("size", "sample"), np.tile(t, (2, 1))),
            "z_over_L": (("size", "sample"), np.full((2, t.size), z_over_L)),
            "angle": (("size", "sample"), np.full((2, t.size), angle)),
            "L": (("size",), [L, L]),
            "g_tilde": (("size",), [14.8, 14.8])}
    if snapshot_floor_L is not None:
        r = np.full((2, 1, 3), R_MIN)
        data["snap_grain_r"] = (("size", "snapshot", "grain"), r)
        data["snap_grain_z"] = (("size", "snapshot", "grain"),
                                snapshot_floor_L * L + r + [0.0, 0.003, 0.006])
    return xr.Dataset(data, coords={"size": ["small", "big"]},
                      attrs={"mode": "trudging",
                             "spec_json": json.dumps({"runs": {"small": run, "big": run}})})


def test_a_vertical_bar_reaches_half_its_length_below_the_hub():
    c = clearance.floor_clearance(_pair(-0.45, math.pi / 2))["small"]
    assert c.lowest_L == pytest.approx(-0.95)
    assert c.floor_L == -1.0
    assert c.gap_grains == pytest.approx(0.05 * L / (R_MIN + R_MAX))  # 1.57 grain diameters
    assert c.near_fraction == 0.0


def test_a_level_bar_reaches_one_sphere_radius_below_the_hub():
    c = clearance.floor_clearance(_pair(-0.98, 0.0))["big"]
    assert c.lowest_L == pytest.approx(-0.98 - 0.5 * SPHERE / L)
    assert c.gap_grains == pytest.approx((0.02 - 0.5 * SPHERE / L) * L / (R_MIN + R_MAX))
    assert c.gap_grains < clearance.NEAR_FLOOR_GRAINS and c.near_fraction == 1.0


def test_the_floor_is_read_from_the_snapshots_where_there_are_some():
    c = clearance.floor_clearance(_pair(-0.45, math.pi / 2, depth_L=1.0,
                                        snapshot_floor_L=-0.98))["small"]
    assert c.floor_L == pytest.approx(-0.98)
    assert c.gap_grains == pytest.approx(0.03 * L / (R_MIN + R_MAX))
