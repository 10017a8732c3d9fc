"""How close a pair's bar comes to the floor of its bed.

The paper's scaling is derived for a wheel in a granular half-space: the only lengths are the
wheel's.  A DEM bed has a rigid floor at ``depth_L`` L below its surface.  The floor scales with
L in both tests, so it does not by itself break the similarity of a pair, but where the bar comes
within a grain or two of it the floor, not the grains, bears the bar. That is a different
problem from the paper's, and there the grains' size, which the scaling neglects, counts most.

The bar is ``n`` touching spheres of diameter ``sphere_diameter`` spanning L about its hub, so
its lowest point is ``z_hub - (L/2 - r_s) |sin(angle)| - r_s``, with the angle measured from the
horizontal.  The floor is measured from the bed snapshots (the lowest grain's bottom) where a
dataset has them, and taken as ``-depth_L`` otherwise.  Reads datasets only.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from replication.datasets import spec_of
from replication.dem.agreement import steady_window

#: [mean grain diameters] a bar closer than this to the floor rests on (at most) one layer of
#: grains over it.
NEAR_FLOOR_GRAINS = 1.0


@dataclass(frozen=True)
class FloorClearance:
    """One test's closest approach of the bar to its bed's floor, over the steady window.

    Attributes
    ----------
    lowest_L : float
        [-] The bar's lowest point, z/L over the initial surface (negative: below it).
    floor_L : float
        [-] The floor, z/L over the initial surface.
    gap_grains : float
        [mean grain diameters] The smallest gap between the bar and the floor.
    near_fraction : float
        [-] The fraction of the steady window's samples with a gap under
        :data:`NEAR_FLOOR_GRAINS`.
    """

    lowest_L: float
    floor_L: float
    gap_grains: float
    near_fraction: float


def _floor_L(ds, size: str, depth_L: float) -> float:
    """The floor in z/L: the lowest bottom of any snapshot grain, or ``-depth_L``."""
    if "snap_grain_z" not in ds or "snap_grain_r" not in ds:
        return -depth_L
    bottoms = (ds["snap_grain_z"].sel(size=size) - ds["snap_grain_r"].sel(size=size)).values
    if not np.isfinite(bottoms).any():
        return -depth_L
    return float(np.nanmin(bottoms)) / float(ds["L"].sel(size=size))


def floor_clearance(ds) -> dict[str, FloorClearance]:
    """The bar's clearance over its bed's floor in both tests of a pair dataset.

    Parameters
    ----------
    ds : xarray.Dataset
        A DEM pair (``replication.dem.assemble``): ``z_over_L``, ``angle`` and ``t_tilde``
        by ``size`` and sample, and the run specs in its ``spec_json``.

    Returns
    -------
    dict
        ``{"small": FloorClearance, "big": FloorClearance}``.
    """
    runs = spec_of(ds)["runs"]
    start, end, _, _ = steady_window(ds)
    out = {}
    for size in ("small", "big"):
        run = runs[size]
        bed = run["bed"]
        L = float(ds["L"].sel(size=size))
        grain = bed["contact"]["r_min"] + bed["contact"]["r_max"]  # mean diameter [m]
        r_s = 0.5 * run["sphere_diameter"] / L
        t = ds["t_tilde"].sel(size=size).values
        z = ds["z_over_L"].sel(size=size).values
        a = ds["angle"].sel(size=size).values
        keep = np.isfinite(t) & np.isfinite(z) & np.isfinite(a) & (t >= start) & (t <= end)
        lowest = z[keep] - (0.5 - r_s) * np.abs(np.sin(a[keep])) - r_s
        floor = _floor_L(ds, size, bed["depth_L"])
        gap = (lowest - floor) * L / grain
        out[size] = FloorClearance(float(lowest.min()), floor, float(gap.min()),
                                   float(np.mean(gap < NEAR_FLOOR_GRAINS)))
    return out
