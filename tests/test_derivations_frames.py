"""The derivation steps of the chapters on B and Omega, checked symbolically against the paper."""

import sympy as sp

from derivations import angular_velocity as av
from derivations import frames, paper
from derivations.symbols import angle_accels, angle_rates, phi, psi, t, theta

B = frames.operator_B(psi, theta, phi)


def is_zero_matrix(M):
    return all(sp.simplify(e) == 0 for e in M)


def test_product_of_elementary_rotations_is_eq4():
    assert (B - paper.eq4_B()).applyfunc(sp.expand) == sp.zeros(3, 3)


def test_columns_of_B_are_eqs_8_to_10():
    for ours, printed in zip(frames.base_vectors(B), paper.eq8_10_base_vectors()):
        assert (ours - printed).applyfunc(sp.expand) == sp.zeros(3, 1)


def test_B_is_a_rotation():
    assert frames.orthogonality_defect(B) == sp.zeros(3, 3)
    assert sp.trigsimp(sp.expand(B.det())) == 1


def test_elementary_rotations_turn_about_their_own_axis():
    a = sp.Symbol("a")
    for R, k in [(frames.rot_x(a), 0), (frames.rot_y(a), 1), (frames.rot_z(a), 2)]:
        axis = sp.eye(3)[:, k]
        assert R * axis == axis
        assert sp.simplify(R.det()) == 1


def test_BtBdot_is_skew_symmetric():
    S = av.body_rate_matrix(B)
    assert (S + S.T).applyfunc(sp.expand) == sp.zeros(3, 3)
    # and Omega read off it reproduces the matrix
    assert (av.skew(av.vee(S)) - S).applyfunc(sp.expand) == sp.zeros(3, 3)


def test_eq18_two_routes_and_print_agree():
    from_B = av.body_rates_from_B(B)
    from_omega = av.body_rates_from_omega(B, av.inertial_angular_velocity(psi, theta, phi))
    assert is_zero_matrix(from_B - from_omega)
    assert is_zero_matrix(from_B - paper.eq18_Omega())


def test_omega_is_B_Omega():
    """Eq. (12) read backwards: omega = B Omega, the stationary components of the same vector."""
    omega = av.inertial_angular_velocity(psi, theta, phi)
    Omega = av.body_rates_from_omega(B, omega)
    assert is_zero_matrix(B * Omega - omega)


def test_eq19_matches_print():
    Omega = av.body_rates_from_omega(B, av.inertial_angular_velocity(psi, theta, phi))
    assert is_zero_matrix(av.body_angular_acceleration(Omega) - paper.eq19_Omega_dot())


def test_rate_matrix_and_its_determinant():
    Omega = paper.eq18_Omega()
    J = av.rate_matrix(Omega, angle_rates)
    assert (J * angle_rates - Omega).applyfunc(sp.expand) == sp.zeros(3, 1)
    assert sp.trigsimp(J.det()) == -sp.cos(theta)
    assert not any(e.has(psi) for e in J)
    # J does not contain accelerations or rates: Omega is linear in the rates
    assert not any(e.has(*angle_accels) or e.has(*angle_rates) for e in J)


def test_skew_and_vee_are_inverse_and_give_cross_product():
    a = sp.Matrix(sp.symbols("a1:4"))
    b = sp.Matrix(sp.symbols("b1:4"))
    assert av.vee(av.skew(a)) == a
    assert (av.skew(a) * b - a.cross(b)).applyfunc(sp.expand) == sp.zeros(3, 1)


def test_time_is_the_dynamicsymbols_time():
    assert psi.diff(t) != 0
