"""RFT forces on wheel shapes: symmetry, drag direction, thrust, exact depth integrals.

Expected values come from symmetry, from hand integration of xi * alpha * depth over simple
profiles, or from finite differences; not from the code under test.
"""

import numpy as np
import pytest

from rft_model import Wheel
from rft_model.forces import Geometry, submerged_depth_integral, wheel_load

XI = 2.0e6  # N/m^3
L, D = 0.1, 0.12  # m


def _load(wheel, *, theta=0.0, z=0.05, V=(0.0, 0.0), omega=0.0, v_reg=1e-9):
    g = Geometry.from_wheels([wheel])
    return wheel_load(g, np.array([theta]), np.array([z]), np.array([V], float),
                      np.array([omega]), np.array([XI * wheel.D]), np.array([v_reg]))


def test_cylinder_pushed_down_feels_a_vertical_force():
    load = _load(Wheel.cylinder(L=L, D=D, elements_per_L=48), z=0.06, V=(0.0, -0.01))
    fx, fz = load.force[0]
    assert fz > 0
    assert abs(fx) < 1e-9 * fz
    assert abs(load.torque[0]) < 1e-9 * fz * L


def test_cylinder_pushed_down_matches_hand_integral():
    # Leading half = lower half; each chord's normal is radial. Integrate the exact circle:
    # F_z = xi D int_{-a}^{a} alpha_z(beta(phi), pi/2) (L cos phi - z) L dphi, phi from the bottom.
    z = 0.06
    a = np.arccos(z / L)
    phi = np.linspace(-a, a, 200001)
    beta = phi  # outward normal at angle phi from straight down: n = (sin phi, -cos phi)
    from rft_model.coefficients import alpha_angles
    _, az = alpha_angles(beta, np.pi / 2)
    expected = XI * D * np.trapezoid(az * (L * np.cos(phi) - z) * L, phi)
    load = _load(Wheel.cylinder(L=L, D=D, elements_per_L=96), z=z, V=(0.0, -0.01))
    assert load.force[0, 1] == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("shape", ["cylinder", "lug", "bar"])
@pytest.mark.parametrize("direction", [+1.0, -1.0])
def test_sideways_translation_feels_drag_opposing_motion(shape, direction):
    wheel = getattr(Wheel, shape)(L=L, D=D)
    z = {"cylinder": 0.08, "lug": 0.03, "bar": 0.0}[shape]  # part of the profile submerged
    load = _load(wheel, theta=0.3, z=z, V=(direction * 0.02, 0.0))
    assert direction * load.force[0, 0] < 0
    assert load.dissipation[0] > 0


@pytest.mark.parametrize("shape", ["lug", "bar"])
def test_pure_spin_gives_forward_thrust_and_resisting_torque(shape):
    # theta = 0: a lug arm (and for the bar, theta = pi/2 puts it upright) reaches down into the
    # sand; spinning at +omega about +y moves the buried part backward, the sand pushes forward.
    theta = 0.0 if shape == "lug" else np.pi / 2
    omega = 0.5
    load = _load(getattr(Wheel, shape)(L=L, D=D), theta=theta, z=0.02, omega=omega)
    assert load.force[0, 0] > 0           # thrust toward +x
    power = -omega * load.torque[0]       # P = -omega T_y
    assert power > 0                      # the torque resists the spin
    assert power == pytest.approx(load.dissipation[0], rel=1e-9)  # V = 0: all power dissipated


def test_spinning_cylinder_sinking_is_pushed_forward():
    omega = 0.5
    load = _load(Wheel.cylinder(L=L, D=D), z=0.08, V=(0.0, -1e-3), omega=omega)
    assert load.force[0, 0] > 0
    assert -omega * load.torque[0] > 0


def test_horizontal_plate_pushed_down_exact():
    # A bar lying flat at depth h below the surface: alpha_z = 1, F_z = xi D L h exactly.
    h = 0.02
    load = _load(Wheel.bar(L=L, D=D, elements_per_L=3), z=-h, V=(0.0, -0.01))
    assert load.force[0, 1] == pytest.approx(XI * D * L * h, rel=1e-9)
    assert load.force[0, 0] == pytest.approx(0.0, abs=1e-9 * XI * D * L * h)


def test_two_faces_equal_one_two_sided_plate():
    # The same bar described as two one-sided faces with opposite normals
    bar = Wheel.bar(L=L, D=D)
    faces = Wheel("bar", L, D, np.pi, np.concatenate([bar.a, bar.a]),
                  np.concatenate([bar.b, bar.b]), np.concatenate([bar.normal, -bar.normal]),
                  np.zeros(2 * bar.n_elements, bool))
    for V in [(0.01, -0.02), (-0.03, 0.01), (0.0, 0.02)]:
        ref = _load(bar, theta=0.7, z=0.01, V=V, omega=0.3, v_reg=1e-7)
        two = _load(faces, theta=0.7, z=0.01, V=V, omega=0.3, v_reg=1e-7)
        np.testing.assert_allclose(two.force, ref.force, rtol=1e-5)
        np.testing.assert_allclose(two.torque, ref.torque, rtol=1e-5)


def test_depth_integral_is_exact_for_crossing_segments():
    rng = np.random.default_rng(4)
    za, zb = rng.uniform(-1, 1, (2, 300))
    length = rng.uniform(0.1, 2, 300)
    depth, sub = submerged_depth_integral(za, zb, length)
    t = np.linspace(0, 1, 20001)[:, None]
    z = za + t * (zb - za)
    np.testing.assert_allclose(depth, length * np.trapezoid(np.maximum(-z, 0), t, axis=0),
                               rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(sub, length * np.trapezoid((z < 0).astype(float), t, axis=0),
                               atol=2e-4)


@pytest.mark.parametrize("shape", ["cylinder", "lug"])
def test_jacobian_matches_finite_differences(shape):
    wheel = getattr(Wheel, shape)(L=L, D=D)
    args = dict(theta=0.4, z=0.04, V=(0.012, -0.004), omega=0.3, v_reg=1e-4)
    load = _load(wheel, **args)
    h = 1e-8
    for j in range(2):
        Vp, Vm = list(args["V"]), list(args["V"])
        Vp[j] += h
        Vm[j] -= h
        fd = (_load(wheel, **{**args, "V": Vp}).force - _load(wheel, **{**args, "V": Vm}).force)
        np.testing.assert_allclose(load.dF_dV[0, :, j], fd[0] / (2 * h), rtol=1e-4,
                                   atol=1e-6 * np.abs(load.dF_dV).max())
    if shape == "lug":  # the cylinder's chords move with z; its dF/dz is the Leibniz part only
        fd = (_load(wheel, **{**args, "z": 0.04 + h}).force
              - _load(wheel, **{**args, "z": 0.04 - h}).force) / (2 * h)
        np.testing.assert_allclose(load.dF_dz[0], fd[0], rtol=1e-4,
                                   atol=1e-6 * np.abs(load.dF_dz).max())


def test_lug_geometry_reading():
    w = Wheel.lug(L=L, D=D)
    lengths = np.linalg.norm(w.b - w.a, axis=1)
    assert lengths.sum() == pytest.approx(4 * L)                    # four plates of length L
    tip = np.linalg.norm(w.b, axis=1).max()
    assert tip == pytest.approx(L * np.cos(np.radians(15)), rel=1e-9)  # 150 deg elbow
    # leading bend: arm 0 points down; its tip leans toward the way the arm moves (-x)
    arm0_tip = w.b[np.argmin(w.b[:, 1])]
    assert arm0_tip[0] < 0
    trailing = Wheel.lug(L=L, D=D, bend="trailing")
    assert trailing.b[np.argmin(trailing.b[:, 1])][0] > 0


@pytest.mark.parametrize("kwargs, field", [
    (dict(L=-1.0, D=0.1), "L"), (dict(L=0.1, D=float("nan")), "D"),
    (dict(L=0.1, D=0.1, bend="sideways"), "bend"),
    (dict(L=0.1, D=0.1, elements_per_L=1), "elements_per_L"),
])
def test_bad_shape_inputs_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        Wheel.lug(**kwargs)
