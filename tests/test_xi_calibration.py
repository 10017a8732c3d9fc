"""The YADE calibration of the RFT constant xi, and its scaling with gravity.

Expected values come from the physics, not from the code under test:

- RFT (Li et al. 2013; ``../shared/reference/rft.md``): a horizontal plate pushed down feels
  sigma_z = xi * depth, so the force-depth curve is a straight line of positive slope;
- hydrostatics: the resistance of a plate can never be below the weight of the grains above
  it, so xi >= rho_bulk g with rho_bulk = phi (4/3)(r_mean / D) rho for discs of packing
  fraction phi >= 0.75 (a random planar packing of polydisperse discs is 0.80-0.84) made of
  spheres of radius r_mean in a slab of thickness D = 0.8 mm;
- the paper (Slonaker et al. 2017, Eq. 7): xi = rho g xi_hat, so xi(g) / xi(9.8) = g / 9.8.
"""
from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from replication.runs import xi_calibration as xc
from replication.tables import load_tables

TABLES = load_tables()
DATA = Path(__file__).resolve().parents[1] / "data"
#: Lowest packing fraction of a settled random planar packing of discs assumed [-].
PHI_MIN = 0.75
#: Coverage of the ratio test: the measured ratio must lie within this many standard errors
#: of the seed means (plus the largest shift of the ratio in the check runs) of g / 9.8.
SIGMAS = 2.0


def _hydrostatic_xi(g):
    m = TABLES.dem.material
    r_mean = 0.5 * (m.r_min + m.r_max)
    return PHI_MIN * 4.0 / 3.0 * r_mean / m.D * m.density * g  # [N/m^3]


def test_fit_of_rfts_exact_law_returns_xi():
    depth = np.linspace(0, 0.01, 200)  # [m]
    F = 3.0e5 * depth * 1e-5  # [N]: sigma = xi * depth on an area of 1e-5 m^2
    fit = xc.fit_xi(depth, F, 1e-5, (0.002, 0.008))
    assert fit["xi"] == pytest.approx(3.0e5, rel=1e-9)
    assert fit["xi_slope"] == pytest.approx(3.0e5, rel=1e-9)
    assert abs(fit["offset"]) < 1e-9 and fit["linearity"] < 1e-9


def test_free_line_keeps_its_slope_and_reports_the_offset():
    depth = np.linspace(0, 0.01, 200)  # [m]
    F = (3.0e5 * depth + 600.0) * 1e-5  # [N]: 600 Pa offset
    fit = xc.fit_xi(depth, F, 1e-5, (0.002, 0.008))
    assert fit["xi_slope"] == pytest.approx(3.0e5, rel=1e-9)
    assert fit["offset"] == pytest.approx(600.0 / (3.0e5 * 0.008 + 600.0), rel=1e-9)
    assert fit["xi"] > 3.0e5  # through the origin, the offset raises the slope


def test_ladder_fit_recovers_the_intercept_of_an_exact_line():
    # ratio(f) = 4 (1 - 0.2 * 0.001 / f): a first-order overlap bias vanishing at 1/f = 0
    f = np.array([0.001, 0.002, 0.004])
    ratio = 4.0 * (1.0 - 0.2 * 0.001 / f)
    a, a_err, b = xc.ladder_fit(1.0 / f, ratio, np.full(3, 0.1))
    assert a == pytest.approx(4.0, rel=1e-12)
    assert b == pytest.approx(-4.0 * 0.2 * 0.001, rel=1e-9)
    # two points of equal error 0.1 at x1 < x2: intercept error 0.1 sqrt(x1^2 + x2^2) / (x2 - x1)
    x1, x2 = 250.0, 1000.0
    _, a_err2, _ = xc.ladder_fit([x1, x2], [3.0, 2.0], [0.1, 0.1])
    assert a_err2 == pytest.approx(0.1 * math.hypot(x1, x2) / (x2 - x1), rel=1e-9)


def test_ladder_fit_refuses_missing_errors():
    assert all(math.isnan(v) for v in xc.ladder_fit([1.0, 2.0], [3.0, 3.5], [0.1, math.nan]))


def test_fit_refuses_too_few_samples():
    with pytest.raises(xc.CalibrationError, match="samples"):
        xc.fit_xi([0.0, 1.0], [0.0, 1.0], 1.0, (0.5, 0.6))


@pytest.mark.yade
def test_smoke_calibration_gives_a_positive_linear_xi(tmp_path):
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (sudo apt-get install -y yade)")
    fit = xc.smoke_calibration(TABLES, tmp_path, log=lambda m: None)
    assert fit["xi"] > 0
    assert fit["xi"] > _hydrostatic_xi(xc.G_REF)
    assert fit["linearity"] < xc.SMOKE_LINEARITY_TOL
    assert fit["n"] >= xc.MIN_FIT_SAMPLES
    assert fit["meta"]["reached_max_depth"]


def _committed():
    path = DATA / "xi_calibration.nc"
    if not path.is_file():
        pytest.skip(f"{path} not produced yet (python -m replication figure xi)")
    from replication.datasets import read_dataset

    return read_dataset(path)


@pytest.mark.xfail(strict=True, reason=(
    "measured at the main runs' stiffness (f = 0.001, 1.2 L beds, 3 seeds): xi(39.2)/xi(9.8) = "
    "3.26 +- 0.12 against Eq. 7's 4, and xi(1.62)/xi(9.8) = 0.203 +- 0.008 (2 seeds) against "
    "0.165: the soft contacts' overlap (~ g / f) weakens the 4 g bed; the stiffness ladder "
    "(test below) brings the ratio to 4.47 +- 0.42 at f = 0.004 (figures/REPORT.md). "
    "Strict: remove this marker when the main runs are stiff enough to agree."))
def test_committed_xi_scales_with_gravity_within_its_uncertainty():
    """Eq. 7: xi(g) / xi(9.8) = g / 9.8 within SIGMAS standard errors of the seed means plus
    the largest shift of the ratio measured by a check run at both gravities."""
    ds = _committed()
    gs = ds["gravity"].values
    assert xc.G_REF in gs and len(gs) >= 2
    assert (ds["n_seeds"].values >= 2).all()
    sys_rel = float(ds.attrs["ratio_systematic_rel"])
    for j, g in enumerate(gs):
        if g == xc.G_REF:
            continue
        ratio, err = float(ds["ratio_to_ref"].values[j]), float(ds["ratio_to_ref_err"].values[j])
        assert math.isfinite(err) and err > 0
        allowed = SIGMAS * err + sys_rel * ratio
        assert abs(ratio - g / xc.G_REF) <= allowed, (g, ratio, err, sys_rel)


def test_committed_xi_is_positive_linear_and_above_hydrostatic():
    ds = _committed()
    main = ds["case"].values == "main"
    for i in np.where(main)[0]:
        g = float(ds["g"].values[i])
        assert ds["xi"].values[i] > _hydrostatic_xi(g)
        assert ds["linearity"].values[i] < float(ds.attrs["linearity_tolerance"])


def test_committed_ladder_ratio_rises_with_stiffness_to_eq7():
    """Eq. 7 is a statement about rigid grains: on the stiffness ladder the ratio
    xi(39.2)/xi(9.8) must grow as the contacts stiffen (less overlap, ~ g / f, at 4 g) and, at
    the stiffest rung, agree with the gravity ratio within SIGMAS of its standard error."""
    ds = _committed()
    if "ladder_ratio" not in ds:
        pytest.skip("the committed dataset has no stiffness ladder")
    f = ds["ladder_stiffness"].values
    ratio, err = ds["ladder_ratio"].values, ds["ladder_ratio_err"].values
    assert len(f) >= 2 and np.all(np.diff(f) > 0)
    assert np.all(np.isfinite(err)) and np.all(err > 0)
    assert np.all(np.diff(ratio) > 0), ratio
    predicted = float(ds["ladder_gravity"].values[1] / ds["ladder_gravity"].values[0])
    assert abs(ratio[-1] - predicted) <= SIGMAS * err[-1], (ratio[-1], err[-1])
