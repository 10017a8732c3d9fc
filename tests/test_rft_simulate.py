"""Driven-wheel dynamics: the paper's scaling law, bad inputs, stability and energy.

The scaling expectations are the paper's (Sec. Potential Extraplanetary Applications and
Eq. 9): for the twin (qg, rL, sM, s r^-2 D, q^1/2 r^-1/2 omega, xi' = q xi by Eq. 7,
F_d' = s q F_d), <P'> = q^3/2 r^1/2 s <P> and <V'> = q^1/2 r^1/2 <V>.
"""

import math
import warnings

import numpy as np
import pytest
import xarray as xr

from rft_model import RFTValidityWarning, Wheel, simulate, simulate_batch

XI = 2.02e6  # N/m^3
BASE = dict(g=1.31, L=0.1125, M=29.3, D=0.14, omega=math.radians(14.0))
RNG = np.random.default_rng(95052901)
FACTORS = [tuple(10 ** RNG.uniform(-1, 1, 3)) for _ in range(3)]
FAST = dict(periods=4, discard_periods=2, steps_per_period=100)


def _twin(b, q, r, s, F_d):
    return dict(g=q * b["g"], L=r * b["L"], M=s * b["M"], D=s * b["D"] / r**2,
                omega=math.sqrt(q / r) * b["omega"], xi=q * XI, F_d=s * q * F_d)


@pytest.fixture(scope="module")
def twins():
    cases = []
    for q, r, s in FACTORS:
        for F_tilde in (0.0, 0.05):
            F_d = F_tilde * BASE["M"] * BASE["g"]
            cases.append((q, r, s, dict(BASE, xi=XI, F_d=F_d), _twin(BASE, q, r, s, F_d)))
    runs = [c[3] for c in cases] + [c[4] for c in cases]
    ds = simulate_batch([Wheel.lug(L=u["L"], D=u["D"]) for u in runs],
                        mass=[u["M"] for u in runs], gravity=[u["g"] for u in runs],
                        omega=[u["omega"] for u in runs], xi=[u["xi"] for u in runs],
                        drawbar=[u["F_d"] for u in runs], **FAST)
    return cases, ds


def test_twins_follow_the_power_and_speed_laws(twins):
    cases, ds = twins
    n = len(cases)
    for k, (q, r, s, base, _) in enumerate(cases):
        P, P2 = ds["P_mean"].values[k], ds["P_mean"].values[n + k]
        V, V2 = ds["V_mean"].values[k], ds["V_mean"].values[n + k]
        assert P > 0 and V > 0
        assert P2 / P == pytest.approx(q**1.5 * r**0.5 * s, rel=5e-3), (q, r, s, base["F_d"])
        assert V2 / V == pytest.approx(q**0.5 * r**0.5, rel=5e-3), (q, r, s, base["F_d"])


def test_drawbar_slows_the_wheel(twins):
    cases, ds = twins
    V = ds["V_mean"].values
    assert V[1] < V[0]  # same wheel, F_d / (M g) = 0.05 against 0


def test_public_api_and_units():
    ds = simulate(Wheel.lug(L=0.1125, D=0.14), mass=29.3, gravity=1.31, omega=0.2443,
                  xi=2.02e6, periods=2, steps_per_period=50)
    for name in ("P", "V", "x", "z"):
        assert ds[name].dims == ("time",)
        assert "units" in ds[name].attrs
    assert ds["time"].attrs["units"] == "s"
    assert ds["P"].attrs["units"] == "W"
    assert np.isfinite(ds.attrs["P_tilde_mean"]) and ds.attrs["P_tilde_mean"] > 0
    assert np.isfinite(ds.attrs["V_tilde_mean"]) and ds.attrs["V_tilde_mean"] > 0
    # the means are the mean of the stored series over the averaging window
    t = ds["time"].values
    i0 = ds.attrs["discard_periods"] * ds.attrs["steps_per_period"]
    mean_P = np.trapezoid(ds["P"].values[i0:], t[i0:]) / (t[-1] - t[i0])
    assert ds.attrs["P_mean"] == pytest.approx(mean_P, rel=1e-12)
    assert ds.attrs["P_tilde_mean"] == pytest.approx(
        mean_P / (29.3 * 1.31 * math.sqrt(1.31 * 0.1125)), rel=1e-12)


@pytest.mark.parametrize("field, value", [
    ("mass", -1.0), ("mass", float("nan")), ("omega", 0.0), ("gravity", 0.0), ("xi", -2.0),
    ("periods", 0), ("periods", 2.5), ("drawbar", -1.0), ("steps_per_period", 3),
])
def test_bad_inputs_raise_one_clear_error(field, value):
    kwargs = dict(mass=29.3, gravity=1.31, omega=0.2443, xi=2.02e6, periods=2)
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        simulate(Wheel.lug(L=0.1125, D=0.14), **kwargs)


def test_batch_rejects_mismatched_lengths():
    with pytest.raises(ValueError, match="mass"):
        simulate_batch([Wheel.lug(L=0.1, D=0.1)] * 2, mass=[1.0, 2.0, 3.0], gravity=9.8,
                       omega=1.0, xi=XI, periods=2)


def _stability_case(rho_tilde, g_tilde, L=0.1, D=0.1, g=9.81):
    M = XI * D * L**2 / (rho_tilde * g)
    omega = math.sqrt(g / (L * g_tilde))
    return dict(mass=M, gravity=g, omega=omega)


@pytest.fixture(scope="module")
def sweep():
    cases = [(rho, gt) for rho in (1e4, 1e2, 1.0) for gt in (1e3, 1e1, 1e-1)]
    par = [_stability_case(*c) for c in cases]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = simulate_batch([Wheel.lug(L=0.1, D=0.1, elements_per_L=16)] * len(cases),
                            mass=[p["mass"] for p in par], gravity=9.81,
                            omega=[p["omega"] for p in par], xi=XI, periods=3,
                            discard_periods=1, steps_per_period=100)
    return cases, ds, caught


def test_stable_over_four_decades(sweep):
    cases, ds, _ = sweep
    assert ds.sizes["run"] == 9
    for name in ("P_tilde_mean", "V_tilde_mean", "motor_work", "sand_dissipation"):
        assert np.isfinite(ds[name].values).all(), name
    # no energy created: the sand only dissipates, and the mechanical energy gained never
    # exceeds the motor's work; the energy identity W_motor = W_sand + dE, evaluated with the
    # trapezoidal rule on the stored steps, closes to within its O(dt) quadrature error
    assert (ds["sand_dissipation"].values > 0).all()
    assert (ds["mechanical_energy_gain"].values
            <= ds["motor_work"].values + 1e-3 * np.abs(ds["motor_work"].values)).all()
    assert (ds["energy_balance_error"].values < 5e-2).all()


def test_light_wheel_barely_sinks_and_heavy_wheel_is_flagged(sweep):
    cases, ds, caught = sweep
    reach = 0.1 * math.cos(math.radians(15))  # tip distance from the hub [m]
    light = [k for k, c in enumerate(cases) if c[0] == 1e4]
    heavy = [k for k, c in enumerate(cases) if c[0] == 1.0]
    for k in light:  # sinks less than half an arm
        assert reach - ds["z_min"].values[k] < 0.5 * reach
    assert all(ds["z_min"].values[k] < 0 for k in heavy)       # the hub went under
    assert all(ds["valid"].values[k] == 0 for k in heavy)
    assert any(issubclass(w.category, RFTValidityWarning) and "hub sank" in str(w.message)
               for w in caught)


def test_fast_spin_is_integrated_stably(sweep):
    # g_tilde = 0.1 spins ten times faster than gravity can pull the wheel down in a turn; the
    # run stays finite, converges at every step and its power grows with the spin rate.
    cases, ds, _ = sweep
    for rho in (1e4, 1e2):
        fast, slow = cases.index((rho, 1e-1)), cases.index((rho, 1e1))
        n = int(ds["n_steps"].values[fast])
        assert np.isfinite(ds["z"].values[fast, : n + 1]).all()
        assert ds["newton_failures"].values[fast] == 0
        assert ds["P_tilde_mean"].values[fast] > ds["P_tilde_mean"].values[slow] > 0


def test_dataset_is_xarray_with_units():
    ds = simulate(Wheel.cylinder(L=0.1, D=0.1), mass=10.0, gravity=3.71, omega=0.3, xi=XI,
                  periods=2, steps_per_period=40)
    assert isinstance(ds, xr.Dataset)
    for name, var in ds.variables.items():
        assert "units" in var.attrs, name
