"""Li et al. (2013) generic RFT coefficients: sanity values, symmetry, algebraic forms.

Expected numbers are the sanity values listed in the project's RFT reference (rft.md) or follow
from the printed coefficient table by hand; none is taken from the code under test.
"""

import numpy as np
import pytest

from rft_model import coefficients as co

PI = np.pi


@pytest.mark.parametrize("beta, gamma, ax_expected, az_expected", [
    (0.0, PI / 2, None, 1.000),      # horizontal plate pushed straight down
    (0.0, -PI / 2, None, -0.250),    # ... pulled straight up
    (0.0, 0.0, 0.136, None),         # horizontal plate moving toward -x: drag toward +x
    (PI / 2, 0.0, 0.370, 0.037),     # vertical plate moving toward -x
])
def test_sanity_values(beta, gamma, ax_expected, az_expected):
    ax, az = co.alpha_angles(beta, gamma)
    if ax_expected is not None:
        assert ax == pytest.approx(ax_expected, abs=5e-4)
    if az_expected is not None:
        assert az == pytest.approx(az_expected, abs=5e-4)


def test_vertical_push_is_exactly_one():
    # A00 + A10 + B11 + B01 + Bm11 = 0.206 + 0.169 + 0.212 + 0.358 + 0.055 = 1.000
    _, az = co.alpha_angles(0.0, PI / 2)
    assert az == pytest.approx(1.0, abs=1e-12)


def test_ranges_over_the_quarter_domain():
    b, g = np.meshgrid(np.linspace(-PI / 2, PI / 2, 361), np.linspace(-PI / 2, PI / 2, 361))
    ax, az = co.alpha_angles(b, g)
    assert az.min() == pytest.approx(-0.250, abs=2e-3)
    assert az.max() == pytest.approx(1.000, abs=2e-3)
    assert ax.min() == pytest.approx(-0.219, abs=2e-3)
    assert ax.max() == pytest.approx(0.411, abs=2e-3)


def test_mirror_symmetry():
    rng = np.random.default_rng(1)
    b = rng.uniform(-PI, PI, 500)
    g = rng.uniform(-PI, PI, 500)
    ax, az = co.alpha_angles(b, g)
    ax_m, az_m = co.alpha_angles(-b, PI - g)
    np.testing.assert_allclose(az_m, az, atol=1e-12)
    np.testing.assert_allclose(ax_m, -ax, atol=1e-12)


def test_pi_periodic_in_beta():
    rng = np.random.default_rng(2)
    b, g = rng.uniform(-PI, PI, (2, 200))
    np.testing.assert_allclose(co.alpha_angles(b + PI, g), co.alpha_angles(b, g), atol=1e-12)


def test_vector_form_matches_the_fourier_series():
    rng = np.random.default_rng(3)
    b, g = rng.uniform(-PI, PI, (2, 400))
    normal = np.stack([np.sin(b), np.cos(b)], axis=-1)       # beta = atan2(n_x, n_z)
    velocity = -np.stack([np.cos(g), np.sin(g)], axis=-1) * rng.uniform(0.1, 5, (400, 1))
    ax, az = co.alpha_angles(b, g)
    np.testing.assert_allclose(co.alpha_from_vectors(normal, velocity),
                               np.stack([ax, az], axis=-1), atol=1e-12)


def test_the_generic_fit_always_dissipates():
    # alpha . (cos g, sin g) > 0: the stress has a component against the motion everywhere.
    b, g = np.meshgrid(np.linspace(-PI, PI, 721), np.linspace(-PI, PI, 721))
    ax, az = co.alpha_angles(b, g)
    assert (ax * np.cos(g) + az * np.sin(g)).min() > 0.05
