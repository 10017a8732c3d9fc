"""replication.scaling: twins keep every dimensionless group; pairs recover (q, r, s).

Expected values are analytic (the paper's Eqs. 1, 4, 8, 9 and its stated output ratios) or
computed here by hand from Table I, not taken from the code under test.
"""

import math

import numpy as np
import pytest

from replication import scaling
from replication.scaling import Locomotor, check_pair, scaled_twin
from replication.tables import load_tables
from replication.tables.consistency import dem_rows, fig5_rows, table1_rows

RNG = np.random.default_rng(20170501)
RANDOM_FACTORS = [tuple(10 ** RNG.uniform(-1.5, 1.5, size=3)) for _ in range(25)]


def _groups_by_hand(g, L, M, D, omega, F_d, xi, rho=2500.0):
    return {
        "g_tilde": g / (L * omega**2),
        "rho_tilde": rho * D * L**2 / M,
        "xi_tilde": xi * D * L**2 / (M * g),
        "F_tilde": F_d / (M * g),
    }


@pytest.mark.parametrize("q, r, s", RANDOM_FACTORS)
def test_scaled_twin_keeps_every_group(q, r, s):
    base = dict(g=9.81, L=0.1125, M=29.3, D=0.14, omega=0.2443, F_d=12.0, xi=2.02e6)
    twin = scaled_twin(q=q, r=r, s=s, **base)
    before = _groups_by_hand(**base)
    after = _groups_by_hand(twin.g, twin.L, twin.M, twin.D, twin.omega, twin.F_d, twin.xi)
    for key in before:
        assert after[key] == pytest.approx(before[key], rel=1e-12), key
    # the twin's own report agrees
    assert check_pair(Locomotor(**base), twin, rho=2500).worst_group_rel_diff < 1e-12


@pytest.mark.parametrize("q, r, s", RANDOM_FACTORS[:8])
def test_check_pair_recovers_factors_and_predicts_ratios(q, r, s):
    base = Locomotor(g=1.31, L=0.09, M=13.4, D=0.10, omega=0.27, F_d=3.0)
    check = check_pair(base, base.twin(q, r, s))
    assert (check.q, check.r, check.s) == pytest.approx((q, r, s), rel=1e-12)
    assert check.s_from_width == pytest.approx(s, rel=1e-12)
    assert check.width_ratio == pytest.approx(1, rel=1e-12)
    assert check.omega_ratio == pytest.approx(1, rel=1e-12)
    assert check.drawbar_ratio == pytest.approx(1, rel=1e-12)
    assert check.power_ratio == pytest.approx(q**1.5 * r**0.5 * s, rel=1e-12)
    assert check.velocity_ratio == pytest.approx(q**0.5 * r**0.5, rel=1e-12)


def test_dimensionless_helpers_by_hand():
    assert scaling.t_tilde(2.0, 9.8, 0.0168) == pytest.approx(2.0 * math.sqrt(9.8 / 0.0168))
    assert scaling.P_tilde(1e-3, 12.7e-6, 9.8, 0.0168) == pytest.approx(
        1e-3 / (12.7e-6 * 9.8 * math.sqrt(0.0168 * 9.8)))
    assert scaling.V_tilde(0.1, 9.8, 0.0168) == pytest.approx(0.1 / math.sqrt(0.0168 * 9.8))
    # Fig. 6 caption: the small walking test has rho~ = 44.4 and g~ = 14.8
    assert scaling.rho_tilde(2500, 0.8e-3, 0.0168, 12.7e-6) == pytest.approx(44.4, rel=2e-3)
    assert scaling.g_tilde(9.8, 0.0168, 6.28) == pytest.approx(14.8, rel=2e-3)


def test_effective_gravity_eq6_by_hand():
    # g = (M_T g_e - M_p g_e - F_c) / (M_T + M_p): 20 kg rig, 5 kg counter-mass, 66.7 N spring
    assert scaling.effective_gravity(20.0, 5.0, 66.7, 9.81) == pytest.approx(
        (196.2 - 49.05 - 66.7) / 25.0, rel=1e-12)
    with pytest.raises(ValueError, match="M_T must be > 0"):
        scaling.effective_gravity(0.0, 5.0, 66.7, 9.81)


@pytest.mark.parametrize("field, value, message", [
    ("M", -1.0, "Locomotor.M: must be > 0"),
    ("omega", float("nan"), "Locomotor.omega: must be finite"),
    ("F_d", -2.0, "Locomotor.F_d: must be >= 0 N"),
    ("L", "0.1", "Locomotor.L: must be a number"),
])
def test_locomotor_rejects_bad_inputs(field, value, message):
    kwargs = dict(g=9.8, L=0.1, M=1.0, D=0.1, omega=1.0)
    kwargs[field] = value
    with pytest.raises((ValueError, TypeError), match=message):
        Locomotor(**kwargs)


def test_twin_rejects_bad_factor():
    with pytest.raises(ValueError, match="r: must be a finite number > 0"):
        Locomotor(g=9.8, L=0.1, M=1.0, D=0.1, omega=1.0).twin(1.0, 0.0, 1.0)


# ------------------------------------------------------------------------------------------
# The consistency report against hand calculations from Table I
# ------------------------------------------------------------------------------------------


def test_table1_rounding_pair_a_mass():
    rows = {row.item: row for row in table1_rows(load_tables())}
    row = rows["Pair A M_b/M_s [1]"]
    assert row.tabulated == pytest.approx(35.9 / 14.9, rel=1e-12)          # 2.409
    assert row.required == pytest.approx((12.50 / 8.08) ** 2, rel=1e-12)   # 2.393
    row = rows["Pair C omega_b/omega_s [1]"]
    assert row.tabulated == pytest.approx(14.0 / 15.6, rel=1e-12)
    assert row.required == pytest.approx(1.25**-0.5, rel=1e-12)


def test_table1_rounding_is_below_one_percent():
    assert max(abs(row.rel_diff) for row in table1_rows(load_tables())) < 0.01


def test_fig5_ratio_follows_from_pair_c():
    # Pair C: q = 1, r = 11.25/9.00 = 1.25, s = (14/10) r^2 = 2.1875 -> q^3/2 r^1/2 s = 2.446
    first = fig5_rows(load_tables())[0]
    assert first.tabulated == pytest.approx(1.25**0.5 * 1.4 * 1.25**2, rel=1e-12)
    assert abs(first.tabulated / 2.45 - 1) < 0.005


def test_dem_quoted_groups_follow_from_inputs():
    rows = dem_rows(load_tables())
    assert len(rows) == 3 * (4 + 4)
    # rounding of the tabulated DEM inputs stays within 1 % of the quoted groups and factors
    assert max(abs(row.rel_diff) for row in rows) < 0.01
