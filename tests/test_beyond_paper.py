"""Beyond the paper in the RFT model: drawbar scaling, plan/predict, reduced weight.

Expected values: the paper's predicted ratios (Eq. 9 and Sec. Potential Extraplanetary
Applications), and for the reduced-weight control the sign that follows from Eq. 7 (weaker grains
in low gravity make the target sink deeper than its Earth stand-in).
"""

import warnings

import numpy as np
import pytest

import rft_model
from replication.planner import plan_lab_test
from replication.runs import gravity_transfer
from replication.scaling import Locomotor, power_ratio, velocity_ratio

FAST = {"periods": 8, "discard_periods": 4, "steps_per_period": 100}  # lug: quarter turns
RNG = np.random.default_rng(9)
# Pair B small wheel, second mass and speed pair, with a drawbar pull of F_d / (M g) = 1
BASE = Locomotor(g=1.31, L=0.075, M=15.5, D=0.14, omega=np.deg2rad(20.8), F_d=15.5 * 1.31,
                 xi=2.02e6)


def _means(locos):
    wheels = [rft_model.Wheel.lug(L=lo.L, D=lo.D) for lo in locos]
    ds = rft_model.simulate_batch(
        wheels, mass=[lo.M for lo in locos], gravity=[lo.g for lo in locos],
        omega=[lo.omega for lo in locos], xi=[lo.xi for lo in locos],
        drawbar=[lo.F_d for lo in locos], **FAST)
    assert ds["valid"].values.all()
    return ds["P_mean"].values, ds["V_mean"].values


def test_random_drawbar_twins_follow_predicted_ratios():
    factors = [tuple(10 ** RNG.uniform(-0.8, 0.8, size=3)) for _ in range(4)]
    pulls = RNG.uniform(0.0, 3.0, size=4)  # F_d/(M g), below the stall pull (about 5.7)
    bases = [Locomotor(**{**BASE.__dict__, "F_d": f * BASE.M * BASE.g}) for f in pulls]
    twins = [b.twin(*f) for b, f in zip(bases, factors, strict=True)]
    P, V = _means(bases + twins)
    for k, (q, r, s) in enumerate(factors):
        assert P[4 + k] / P[k] == pytest.approx(power_ratio(q, r, s), rel=5e-3)
        assert V[4 + k] / V[k] == pytest.approx(velocity_ratio(q, r), rel=5e-3)


def test_plan_then_predict_reproduces_direct_mars_run():
    xi_earth, g_earth, g_mars = 2.02e6, 9.81, 3.71
    target = Locomotor(g=g_mars, L=0.1125, M=10.0, D=0.14, omega=np.deg2rad(17.0),
                       xi=xi_earth * g_mars / g_earth)       # Eq. 7: xi follows gravity
    plan = plan_lab_test(Locomotor(**{**target.__dict__, "xi": None}), g_earth,
                         {"L": 0.075, "D": 0.14})
    lab = Locomotor(**{**plan.lab.__dict__, "xi": xi_earth})
    (P_t, P_lab), (V_t, V_lab) = _means([target, lab])
    predicted = plan.predict(P_lab=P_lab, V_lab=V_lab)
    assert predicted["P"] == pytest.approx(P_t, rel=5e-3)
    assert predicted["V"] == pytest.approx(V_t, rel=5e-3)


def test_reduced_weight_underestimates_low_gravity_sinkage():
    target = Locomotor(g=1.62, L=0.125, M=30.0, D=0.15, omega=np.deg2rad(14.0),
                       xi=2.02e6 * 1.62 / 9.81)
    tests = gravity_transfer.earth_tests(target)
    with warnings.catch_warnings():
        warnings.simplefilter("error", rft_model.RFTValidityWarning)
        truth = gravity_transfer.run_one(target, "cylinder")
        reduced = gravity_transfer.run_one(tests["reduced_weight"], "cylinder")
        twin = gravity_transfer.run_one(tests["scaled_twin"], "cylinder")
    assert reduced["sinkage"] < truth["sinkage"]
    q = 9.81 / 1.62
    assert twin["sinkage"] == pytest.approx(truth["sinkage"], rel=5e-3)
    assert twin["P"] / q**1.5 == pytest.approx(truth["P"], rel=5e-3)
    assert twin["V"] / q**0.5 == pytest.approx(truth["V"], rel=5e-3)


def test_lowest_point_depth_of_a_bar_by_hand():
    bar = rft_model.Wheel.bar(L=0.02, D=0.001)
    import xarray as xr

    theta = np.array([0.0, np.pi / 2, np.pi / 6])
    ds = xr.Dataset({"theta": ("time", theta), "z": ("time", np.array([0.0, 0.005, 0.0]))})
    depth = gravity_transfer.lowest_point_depth(bar, ds)
    # horizontal bar at the surface: depth 0; vertical bar, hub 5 mm up: tip 5 mm deep;
    # bar tilted 30 deg: the low end is L/2 sin 30 = 5 mm deep
    np.testing.assert_allclose(depth, [0.0, 0.005, 0.005], atol=1e-12)
