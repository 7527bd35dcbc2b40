"""quadlib.kinematics: generated code against sympy, against scipy's rotations, and as a rotation."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import quadlib
from derivations import codegen

SPECS = {s.name: s for s in codegen.specs()}
angle = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False)


def lambdified(name):
    spec = SPECS[name]
    return sp.lambdify(spec.flat_args, spec.expr, modules="mpmath")


def random_states(rng, n):
    x = rng.uniform(-3.0, 3.0, size=(n, 12))
    return x


@pytest.mark.parametrize("path", ["scalar", "batch"])
def test_rotation_matrix_equals_lambdify(rng, path):
    f = lambdified("rotation_matrix")
    angles = rng.uniform(-np.pi, np.pi, size=(50, 3))
    expected = np.array([np.array(f(*a).tolist(), dtype=float) for a in angles])
    if path == "scalar":
        got = np.array([quadlib.rotation_matrix(*a) for a in angles])
    else:
        got = quadlib.rotation_matrix(angles[:, 0], angles[:, 1], angles[:, 2])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("path", ["scalar", "batch"])
def test_body_rates_equal_lambdify(rng, path):
    f = lambdified("body_rates")
    x = random_states(rng, 50)
    expected = np.array([np.array(f(*row[:6]).tolist(), dtype=float).ravel() for row in x])
    got = np.array([quadlib.body_rates(row) for row in x]) if path == "scalar" else quadlib.body_rates(x)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


def test_rate_matrix_equals_lambdify_and_maps_rates(rng):
    f = lambdified("rate_matrix")
    x = random_states(rng, 50)
    J = quadlib.rate_matrix(x[:, 4], x[:, 5])
    expected = np.array([np.array(f(r[4], r[5]).tolist(), dtype=float) for r in x])
    np.testing.assert_allclose(J, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", J, x[:, :3]), quadlib.body_rates(x), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(J), -np.cos(x[:, 4]), atol=1e-12)


def test_rotation_matrix_agrees_with_scipy_intrinsic_zyx(rng):
    """An independent route: scipy composes intrinsic z-y'-x'' rotations, the paper's order."""
    angles = rng.uniform(-np.pi, np.pi, size=(100, 3))
    ours = quadlib.rotation_matrix(angles[:, 0], angles[:, 1], angles[:, 2])
    theirs = Rotation.from_euler("ZYX", angles).as_matrix()
    np.testing.assert_allclose(ours, theirs, atol=1e-14)


def test_body_rates_from_finite_differences_of_B(rng):
    """Omega = vee(B^T dB/dt) numerically, along a smooth angle trajectory."""
    for _ in range(10):
        a0, a1 = rng.uniform(-1.2, 1.2, size=3), rng.uniform(-2, 2, size=3)
        h = 1e-5
        Bp = quadlib.rotation_matrix(*(a0 + h * a1))
        Bm = quadlib.rotation_matrix(*(a0 - h * a1))
        S = quadlib.rotation_matrix(*a0).T @ (Bp - Bm) / (2 * h)
        np.testing.assert_allclose(S, -S.T, atol=1e-8)
        Omega_fd = np.array([S[2, 1], S[0, 2], S[1, 0]])
        np.testing.assert_allclose(quadlib.body_rates(np.r_[a1, a0]), Omega_fd, atol=1e-8)


@settings(deadline=None, max_examples=200)
@given(angle, angle, angle)
def test_B_is_orthonormal_with_unit_determinant(psi, theta, phi):
    B = quadlib.rotation_matrix(psi, theta, phi)
    np.testing.assert_allclose(B.T @ B, np.eye(3), atol=1e-14)
    assert np.linalg.det(B) == pytest.approx(1.0, abs=1e-14)


@settings(deadline=None, max_examples=200)
@given(angle, angle, angle, st.floats(-50, 50), st.floats(-50, 50), st.floats(-50, 50))
def test_B_Omega_is_the_sum_of_rates_along_their_axes(psi, theta, phi, dpsi, dtheta, dphi):
    """omega = B Omega equals Eq. (13): each angle rate along the axis it turns about."""
    Omega = quadlib.body_rates([dpsi, dtheta, dphi, psi, theta, phi])
    B = quadlib.rotation_matrix(psi, theta, phi)
    omega = B @ Omega
    e3 = np.array([0.0, 0.0, 1.0])
    E2m2 = quadlib.rotation_matrix(psi, 0.0, 0.0)[:, 1]
    E1m1 = quadlib.rotation_matrix(psi, theta, 0.0)[:, 0]
    np.testing.assert_allclose(omega, dpsi * e3 + dtheta * E2m2 + dphi * E1m1, atol=1e-11)


def test_batch_shapes_broadcast():
    assert quadlib.rotation_matrix(np.zeros((2, 5)), 0.1, np.zeros(5)).shape == (2, 5, 3, 3)
    assert quadlib.body_rates(np.zeros((4, 3, 6))).shape == (4, 3, 3)
    assert quadlib.rate_matrix(np.zeros(7), 0.0).shape == (7, 3, 3)


def test_body_rates_ignore_the_translational_states(rng):
    x = random_states(rng, 1)[0]
    y = x.copy()
    y[6:] = rng.normal(size=6)
    np.testing.assert_array_equal(quadlib.body_rates(x), quadlib.body_rates(y))
    np.testing.assert_array_equal(quadlib.body_rates(x), quadlib.body_rates(x[:6]))


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: quadlib.rotation_matrix(np.nan, 0, 0), "^psi must be finite"),
        (lambda: quadlib.rotation_matrix(0, np.inf, 0), "^theta must be finite"),
        (lambda: quadlib.rotation_matrix(0, 0, "x"), "^phi must be a real number"),
        (lambda: quadlib.rotation_matrix(np.zeros(3), np.zeros(4), 0), "broadcast"),
        (lambda: quadlib.body_rates(np.zeros(5)), "^x must have shape"),
        (lambda: quadlib.body_rates(np.zeros((3, 7))), "^x must have shape"),
        (lambda: quadlib.body_rates(1.0), "^x must have shape"),
        (lambda: quadlib.body_rates([0, 0, 0, 0, np.nan, 0]), "^x must be finite"),
        (lambda: quadlib.rate_matrix(0, -np.inf), "^phi must be finite"),
        (lambda: quadlib.euler_angles(np.eye(2)), "^B must have shape"),
    ],
)
def test_bad_input_raises_value_error_naming_it(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_euler_angles_inverts_rotation_matrix(rng):
    a = rng.uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi], size=(200, 3))
    B = quadlib.rotation_matrix(a[:, 0], a[:, 1], a[:, 2])
    np.testing.assert_allclose(quadlib.euler_angles(B), a, atol=1e-12)


def test_unit_conversions_round_trip(rng):
    rpm = rng.uniform(0, 10000, 20)
    np.testing.assert_allclose(quadlib.rad_s_to_rpm(quadlib.rpm_to_rad_s(rpm)), rpm, rtol=1e-15)
    assert float(quadlib.rpm_to_rad_s(60.0)) == pytest.approx(2 * np.pi, rel=1e-15)
    with pytest.raises(ValueError, match="^speed"):
        quadlib.rpm_to_rad_s(np.nan)
