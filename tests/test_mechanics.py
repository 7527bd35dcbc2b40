"""sympy.physics.mechanics (Kane, Lagrange) agrees with the Arnold-operator route."""

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

import quadlib
from derivations import angular_velocity as av
from derivations import euler, frames, lagrange, paper, state
from derivations import mechanics as mech
from derivations.symbols import (
    DPSI,
    DTHETA,
    I11,
    I22,
    I33,
    L,
    angle_rates,
    angles,
    g,
    kF,
    kM,
    m,
    phi,
    position,
    psi,
    r3,
    theta,
    to_state_symbols,
    u,
)

Q_COORDS = [*angles, *position]
B = frames.operator_B(psi, theta, phi)


def build(speeds):
    """The whole vehicle, from frames to Kane's equations, for one choice of speeds."""
    N, A = mech.body_frames(psi, theta, phi)
    O, G = mech.mass_centre(N, position)
    if speeds == "angle rates":
        w, kd = mech.angle_rate_speeds(Q_COORDS)
    else:
        w, kd = mech.body_rate_speeds(N, A, G, Q_COORDS)
    hubs = mech.rotor_points(G, N, A, L)
    body = mech.quadcopter_body(G, A, m, I11, I22, I33)
    loads = [mech.gravity(G, N, m, g), *mech.rotor_loads(hubs, A, kF, kM, u)]
    kane = mech.kane_equations(N, Q_COORDS, w, kd, body, loads)
    return dict(N=N, A=A, G=G, hubs=hubs, body=body, loads=loads, w=w, kane=kane)


@pytest.fixture(scope="module")
def rates():
    sys = build("angle rates")
    w = sys["w"]
    sys["M"] = mech.with_rates(sys["kane"].mass_matrix, w, Q_COORDS)
    sys["F"] = mech.with_rates(sys["kane"].forcing, w, Q_COORDS)
    return sys


@pytest.fixture(scope="module")
def body_rates():
    return build("body rates")


def _zero(M):
    return M.applyfunc(sp.expand).is_zero_matrix


def _rotor_torque():
    F, M = euler.rotor_forces(kF, kM, u)
    return euler.body_torque(L, F, M), euler.total_thrust(F)


def test_dcm_is_arnolds_operator():
    N, A = mech.body_frames(psi, theta, phi)
    assert _zero(N.dcm(A) - B)
    assert _zero(N.dcm(A) - paper.eq4_B())
    assert _zero(A.dcm(N) - B.T)


def test_sympy_angular_velocity_is_eq18():
    N, A = mech.body_frames(psi, theta, phi)
    assert _zero(A.ang_vel_in(N).to_matrix(A) - paper.eq18_Omega())


def test_rotor_hubs_and_spins_follow_the_layout(rates):
    A, G = rates["A"], rates["G"]
    for P, r_i in zip(rates["hubs"], euler.rotor_positions(L)):
        assert P.pos_from(G).to_matrix(A) == r_i
    assert mech.ROTOR_SPIN == euler.ROTOR_SPIN


def test_moment_of_the_loads_about_G_is_eq29(rates):
    A, G = rates["A"], rates["G"]
    moment = sum(
        ld.point.pos_from(G).cross(ld.force) if isinstance(ld, me.Force) else ld.torque
        for ld in rates["loads"][1:]
    )
    F, M = euler.rotor_forces(kF, kM, u)
    assert _zero(moment.to_matrix(A) - paper.eq29_T(L, F, M))


def test_mass_matrix_is_kinetic_matrix(rates):
    Omega = av.body_rates_from_omega(B, av.inertial_angular_velocity(psi, theta, phi))
    J = av.rate_matrix(Omega, angle_rates)
    I = euler.principal_inertia()
    M = rates["M"]
    assert (M[:3, :3] - to_state_symbols(J.T * I * J)).applyfunc(
        lagrange.trig_remainder).is_zero_matrix
    assert M[3:, 3:] == m * sp.eye(3)
    assert M[:3, 3:].is_zero_matrix and M[3:, :3].is_zero_matrix


def test_generalised_active_forces_are_JT_T_and_thrust_minus_weight(rates):
    Omega = av.body_rates_from_omega(B, av.inertial_angular_velocity(psi, theta, phi))
    J = av.rate_matrix(Omega, angle_rates)
    T, thrust = _rotor_torque()
    weight = sp.Matrix([0, 0, -m * g])
    Q = sp.Matrix([*lagrange.rotational_forces(J, T),
                   *(lagrange.translational_forces(B, thrust) + weight)])
    fr = mech.with_rates(rates["kane"].fr, rates["w"], Q_COORDS)
    assert (fr - to_state_symbols(Q)).applyfunc(lagrange.trig_remainder).is_zero_matrix


def test_our_accelerations_solve_kanes_equations(rates):
    f = state.model().f
    a = sp.Matrix([*f[:3], *f[9:]])
    assert mech.kane_residual(rates["M"], rates["F"], a).is_zero_matrix


def test_residual_detects_a_slip(rates):
    """The zero test is not vacuous: a wrong gyroscopic term makes it fail."""
    f = state.model().f
    wrong = sp.Matrix([*f[:3], *f[9:]])
    wrong[2] += DPSI * DTHETA  # a spurious rate product in the roll acceleration
    residual = mech.kane_residual(rates["M"], rates["F"], wrong)
    assert not residual.is_zero_matrix


def test_lagranges_method_gives_kanes_equations(rates):
    lag = mech.lagranges_equations(rates["N"], rates["body"], Q_COORDS,
                                   rates["loads"][1:], m * g * r3)
    assert _zero(to_state_symbols(lag.mass_matrix) - rates["M"])
    diff = to_state_symbols(lag.forcing) - rates["F"]
    assert diff.applyfunc(lagrange.trig_remainder).is_zero_matrix


def test_body_rate_speeds_give_eulers_equation_and_J_inverse(body_rates):
    kane = body_rates["kane"]
    assert kane.mass_matrix == sp.diag(I11, I22, I33, m, m, m)
    W = sp.Matrix(body_rates["w"][:3])
    T, thrust = _rotor_torque()
    I = euler.principal_inertia()
    Omega_dot = kane.mass_matrix[:3, :3].inv() * kane.forcing[:3, :]
    assert _zero(Omega_dot - euler.angular_acceleration_from_torque(I, W, T))
    r_dd = kane.forcing[3:, :] / m
    assert _zero(r_dd - state.translational_accelerations(m, g, B, thrust))
    kdd = kane.kindiffdict()
    rates_b = sp.Matrix([kdd[qd] for qd in angle_rates])
    expected = state.inverse_rate_matrix(theta, phi) * W
    assert (rates_b - expected).applyfunc(lagrange.trig_remainder).is_zero_matrix


def _random_state(rng, max_pitch):
    x = np.concatenate([rng.normal(0, 2, 3),        # rates [rad/s]
                        rng.uniform(-1.3, 1.3, 3),  # angles [rad]
                        rng.normal(0, 5, 6)])       # position [m], velocity [m/s]
    x[4] = rng.uniform(-max_pitch, max_pitch)
    return x


@pytest.mark.parametrize("max_pitch_deg", [75, 85])
def test_kane_matches_quadlib_numerically(rates, rng, max_pitch_deg):
    M_num, F_num = mech.mass_forcing_functions(rates["M"], rates["F"])
    p = quadlib.PAPER_PARAMS
    for _ in range(200):
        x = _random_state(rng, np.radians(max_pitch_deg))
        u_x = quadlib.hover_input(p) * rng.uniform(0.5, 1.5, 4)
        M_x, F_x = M_num(x, u_x, p._args), np.ravel(F_num(x, u_x, p._args))
        a_kane = np.linalg.solve(M_x, F_x)
        a_gen = quadlib.state_derivative(0.0, x, u_x, p)[[0, 1, 2, 9, 10, 11]]
        for block in (slice(0, 3), slice(3, 6)):  # rad/s^2 and m/s^2 separately
            scale = np.abs(a_gen[block]).max()
            assert np.abs(a_kane[block] - a_gen[block]).max() <= 1e-12 * scale


def test_kane_hover_is_an_equilibrium(rates):
    """At the hover input and a level attitude at rest, Kane's accelerations vanish."""
    M_num, F_num = mech.mass_forcing_functions(rates["M"], rates["F"])
    p = quadlib.PAPER_PARAMS
    x0, u0 = quadlib.hover_state(), quadlib.hover_input(p)
    a = np.linalg.solve(M_num(x0, u0, p._args), np.ravel(F_num(x0, u0, p._args)))
    assert np.abs(a).max() <= 1e-12 * p.g
