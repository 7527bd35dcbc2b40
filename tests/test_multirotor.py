"""The general multirotor: MultirotorParams, frames, allocation and hover, against independent routes.
The independent route is tests/reference.py, a Newton-Euler model on SO(3) written without
quadlib or derivations; the generated code must agree with it for layouts far from the paper's.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import quadlib
from quadlib import MultirotorParams
from quadlib.allocation import control_authority

from . import reference as ref

PAPER = quadlib.PAPER_PARAMS


def hexa():
    return quadlib.hexa_frame(0.365, 1.79e-7, 4.38e-9, 2.3, (0.045, 0.05, 0.085))


def tilted_hexa(height=0.0):
    return quadlib.ring_frame(6, 0.3, 1.6e-7, 4.0e-9, 2.0, (0.04, 0.042, 0.075), spin=quadlib.HEXA_SPIN_ALTERNATING,
                              tilt=np.radians(20), height=height)


def asymmetric_quad():
    """Unequal arms, hubs above and below the mass centre, a full inertia tensor (vertical axes: four
    tilted rotors could not cancel their lateral force and hover level)."""
    inertia = np.array([[0.021, 0.0015, -0.0008], [0.0015, 0.018, 0.0011], [-0.0008, 0.0011, 0.034]])
    positions = [[0.21, -0.17, 0.04], [-0.18, -0.22, -0.03], [0.25, 0.19, 0.05], [-0.2, 0.16, -0.06]]
    return MultirotorParams(1.4, 9.81, inertia, positions, [1, -1, -1, 1], [1.7e-7, 1.8e-7, 1.9e-7, 1.75e-7],
                            [4.0e-9, 4.4e-9, 4.2e-9, 4.1e-9])


VEHICLES = {"hexa": hexa, "tilted hexa": lambda: tilted_hexa(0.05), "asymmetric quad": asymmetric_quad,
            "crazyflie": lambda: quadlib.CRAZYFLIE_PARAMS, "y6": lambda: quadlib.y6_frame(
                0.3, 0.05, 1.7e-7, 4.2e-9, 2.0, (0.04, 0.04, 0.07))}


def reference_kwargs(p):
    """The reference's arguments, read off the parameters' stored numbers (no quadlib computation)."""
    return dict(m=p.m, g=p.g, inertia=p.inertia_matrix, positions=np.array(p.rotor_positions),
                axes=np.array(p.rotor_axes), spins=np.array(p.rotor_spin, float), kF=np.array(p.kF),
                kM=np.array(p.kM))


def random_state(rng, tilt=0.8):
    x = np.zeros(12)
    x[:3] = rng.normal(scale=1.5, size=3)
    x[3] = rng.uniform(-np.pi, np.pi)
    x[4:6] = rng.uniform(-tilt, tilt, 2)
    x[6:9] = rng.normal(size=3)
    x[9:] = rng.normal(size=3)
    return x


@pytest.mark.parametrize("name", sorted(VEHICLES))
def test_state_derivative_equals_newton_euler_reference(rng, name):
    p = VEHICLES[name]()
    kw = reference_kwargs(p)
    u0 = quadlib.hover_input(p)
    for _ in range(25):
        x = random_state(rng)
        u = u0 * rng.uniform(0.3, 1.7, p.n)
        expected = ref.state12_rhs(0.0, x, u, **kw)
        np.testing.assert_allclose(quadlib.state_derivative(0.0, x, u, p), expected, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name", ["hexa", "tilted hexa", "asymmetric quad"])
def test_trajectories_equal_newton_euler_on_so3(rng, name):
    """Both quadlib integrators against the reference integrated on SO(3), for a tumbling flight."""
    p = VEHICLES[name]()
    kw = reference_kwargs(p)
    u = quadlib.hover_input(p) * rng.uniform(0.8, 1.2, p.n)
    x0 = quadlib.hover_state(10.0)
    x0[:3] = [0.3, -0.4, 0.5]
    tf = 1.5
    y = solve_ivp(lambda t, y: ref.newton_euler_rhs(t, y, u, **kw), (0, tf), ref.state12_to_y(x0),
                  rtol=1e-11, atol=1e-11).y[:, -1]
    euler = quadlib.simulate(x0, u, (0, tf), p, rtol=1e-11, atol=1e-11).x[-1]
    so3 = quadlib.simulate_rotation_matrix(x0, u, (0, tf), p, rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(ref.state12_to_y(euler), y, rtol=1e-7, atol=1e-7)  # angles compared through R
    np.testing.assert_allclose(so3.R[-1].ravel(), y[6:15], atol=1e-8)
    np.testing.assert_allclose(so3.Omega[-1], y[15:18], atol=1e-7)
    np.testing.assert_allclose(so3.r[-1], y[0:3], atol=1e-7)


def test_plus_preset_equals_reference_plus_layout(rng):
    """The "+" quad: quadlib's layout equals the reference's transcription of the conventions page."""
    positions, axes, spins = ref.plus_layout(PAPER.L)
    layout = quadlib.rotor_layout(PAPER)
    np.testing.assert_array_equal(layout.positions, positions)
    np.testing.assert_array_equal(layout.axes, axes)
    np.testing.assert_array_equal(layout.spins, spins)
    for _ in range(20):
        x, u = random_state(rng), quadlib.hover_input() * rng.uniform(0.5, 1.5, 4)
        np.testing.assert_allclose(quadlib.state_derivative(0.0, x, u), ref.state12_rhs(0.0, x, u, **ref.kwargs_from(PAPER)),
                                   rtol=1e-10, atol=1e-10)


def test_quadparams_and_its_multirotor_give_the_same_model(rng):
    mp = PAPER.multirotor
    assert quadlib.plus_frame(PAPER.L, PAPER.kF, PAPER.kM, PAPER.m, (PAPER.I11, PAPER.I22, PAPER.I33), g=PAPER.g) == mp
    for _ in range(10):
        x, u = random_state(rng), quadlib.hover_input() * rng.uniform(0.5, 1.5, 4)
        np.testing.assert_array_equal(quadlib.state_derivative(0.0, x, u, mp), quadlib.state_derivative(0.0, x, u))


def test_full_tensor_path_reduces_to_principal_path(rng):
    from quadlib import _generated as gen

    p = quadlib.CRAZYFLIE_PARAMS
    assert p._principal is None  # Förster's tensor has products of inertia
    diag = replace(p, inertia=np.diag(p.inertia_matrix))
    for _ in range(10):
        x = random_state(rng).tolist()
        w = rng.normal(size=6).tolist()
        np.testing.assert_allclose(gen.state_derivative_scalar(x, w, diag._rigid),
                                   gen.state_derivative_principal_scalar(x, w, diag._principal), rtol=1e-13, atol=1e-13)


# ----------------------------------------------------------------------------------- allocation


def test_allocation_matrix_equals_its_derivation():
    import sympy as sp

    from derivations import multirotor as mr

    p = tilted_hexa()
    u = sp.symbols("u1:7")
    rotors = [mr.Rotor(sp.Matrix(r), sp.Matrix(a), s, kf, km)
              for r, a, s, kf, km in zip(p.rotor_positions, p.rotor_axes, p.rotor_spin, p.kF, p.kM)]
    A_sym = np.array(mr.allocation_matrix(rotors, u).evalf(), dtype=float)
    np.testing.assert_allclose(quadlib.allocation_matrix(p), A_sym, rtol=1e-14, atol=1e-20)
    np.testing.assert_array_equal(quadlib.thrust_torque_matrix(p), quadlib.allocation_matrix(p)[2:])


def test_x_frame_has_sqrt2_more_roll_authority_than_plus():
    """Full differential thrust (+-du on every rotor that rolls): the "x" frame's torque is sqrt(2) times the "+"'s."""
    args = (0.25, 1.8e-7, 4.4e-9, 1.5, (0.02, 0.02, 0.035))
    for frame in (quadlib.plus_frame, quadlib.x_frame):
        A = quadlib.allocation_matrix(frame(*args))
        assert np.allclose(A[:2], 0) and np.allclose(A[2], 1.8e-7)
    roll = lambda A: np.abs(A[3]).sum()  # noqa: E731  torque from +du on rotors with positive, -du on negative entries
    ratio = roll(quadlib.allocation_matrix(quadlib.x_frame(*args))) / roll(quadlib.allocation_matrix(quadlib.plus_frame(*args)))
    assert ratio == pytest.approx(np.sqrt(2), rel=1e-14)


def test_tilted_rotors_give_lateral_force_and_full_rank():
    flat, tilted = hexa(), tilted_hexa()
    assert np.linalg.matrix_rank(quadlib.allocation_matrix(flat)) == 4
    assert np.linalg.matrix_rank(quadlib.allocation_matrix(tilted)) == 6
    # the tilted hexacopter hovers level on equal speeds: the tilts cancel in force and torque
    u0 = quadlib.hover_input(tilted)
    np.testing.assert_allclose(u0, u0[0], rtol=1e-12)
    tilt = np.radians(20)
    np.testing.assert_allclose(u0[0], tilted.m * tilted.g / (6 * tilted.kF[0] * np.cos(tilt)), rtol=1e-12)


def test_hexa_hover_is_the_equal_share():
    p = hexa()
    np.testing.assert_allclose(quadlib.hover_input(p), p.m * p.g / (6 * p.kF[0]), rtol=1e-14)
    # an equilibrium to round-off (the hub positions are cos and sin of multiples of 60 degrees)
    np.testing.assert_allclose(quadlib.state_derivative(0.0, quadlib.hover_state(), quadlib.hover_input(p), p), 0.0,
                               atol=1e-13)


def test_least_norm_hover_is_optimal_with_a_bound_active():
    """A layout whose unconstrained least-norm hover has a negative entry: the returned u0 is
    feasible, non-negative, and no random feasible perturbation has a smaller norm."""
    from scipy.linalg import null_space

    rng = np.random.default_rng(3)
    positions = [[0.36, -0.23, 0], [0.26, -0.28, 0], [0.01, -0.29, 0], [0.15, 0.27, 0], [-0.06, 0.37, 0]]
    p = MultirotorParams(1.0, 9.81, (0.02, 0.02, 0.04), positions, [-1, 1, -1, -1, 1], 1e-7, 2e-9)
    A = quadlib.allocation_matrix(p)
    b = np.array([0, 0, p.m * p.g, 0, 0, 0])
    unconstrained = np.linalg.pinv(A) @ b
    assert unconstrained.min() < 0
    u0 = quadlib.hover_input(p)
    assert u0.min() >= 0 and (u0 == 0).any()
    np.testing.assert_allclose(A @ u0, b, atol=1e-9 * p.m * p.g)
    N = null_space(A)
    for _ in range(2000):
        v = u0 + N @ rng.normal(scale=0.05 * np.abs(u0).max(), size=N.shape[1])
        if v.min() >= 0:
            assert v @ v >= u0 @ u0 * (1 - 1e-12)


def test_a_layout_that_cannot_hover_is_refused():
    same_spin = quadlib.ring_frame(4, 0.2, 1e-7, 2e-9, 1.0, (0.01, 0.01, 0.02), spin=[1, 1, 1, 1])
    with pytest.raises(ValueError, match="cannot hover level"):
        quadlib.hover_input(same_spin)
    one_rotor = MultirotorParams(1.0, 9.81, (0.01, 0.01, 0.02), [[0.1, 0, 0]], [1], 1e-7, 2e-9)
    with pytest.raises(ValueError, match="cannot hover level"):
        quadlib.hover_input(one_rotor)


def test_rotor_failure_alternating_hexa_loses_authority_other_spins_keep_it():
    """Du et al. (2015): one rotor out leaves the alternating hexacopter at zero available control
    authority; the PPNNPN pattern keeps it positive for most single failures."""
    u_max = 8000.0**2
    alt = quadlib.hexa_frame(0.365, 1.79e-7, 4.38e-9, 2.3, (0.045, 0.045, 0.085))
    pp = quadlib.hexa_frame(0.365, 1.79e-7, 4.38e-9, 2.3, (0.045, 0.045, 0.085), spin=quadlib.HEXA_SPIN_PPNNPN)
    assert control_authority(alt, u_max) > 0.1
    for i in range(6):
        failed = quadlib.without_rotor(alt, i)
        assert np.linalg.matrix_rank(quadlib.thrust_torque_matrix(failed)) == 4  # rank alone does not see it
        assert abs(control_authority(failed, u_max)) < 1e-9
    kept = [control_authority(quadlib.without_rotor(pp, i), u_max) for i in range(6)]
    assert sum(k > 0.1 for k in kept) == 4


def test_control_authority_of_a_quad_by_hand():
    """For a "+" quad with hover at half the maximum, the nearest facet is thrust-only: the index is
    the smallest support margin, checked by brute force over the 16 vertices of the box."""
    from itertools import product

    u_max = 2 * quadlib.hover_input()[0]
    C = quadlib.thrust_torque_matrix()
    aci = control_authority(PAPER, u_max)
    vertices = np.array([C @ (u_max * np.array(v)) for v in product((0, 1), repeat=4)])
    target = np.array([PAPER.m * PAPER.g, 0, 0, 0])
    # inside: the point is a convex combination of vertices; every facet margin is >= aci
    assert aci > 0
    for k in range(4):
        e = np.eye(4)[k]
        assert (vertices @ e).max() - target @ e >= aci - 1e-12


# ----------------------------------------------------------------------------------- presets


def test_crazyflie_hover_speed_against_the_published_maps_and_measurements():
    """Förster's (2015) thrust map F(c) and speed map omega(c) give the hover command and speed;
    Bitcraze's thrust-stand table (RPM at which the four rotors lift 27 g) is an independent measure."""
    p = quadlib.CRAZYFLIE_PARAMS
    assert p.speed_unit == "rad/s" and p.n == 4
    a2, a1, a0 = 2.130295e-11, 1.032633e-6, 5.484560e-4
    b1, b0 = 0.04076521, 380.8359
    c = np.roots([a2, a1, a0 - p.m * p.g / 4]).max()
    omega = np.sqrt(quadlib.hover_input(p))
    np.testing.assert_allclose(omega, b1 * c + b0, rtol=1e-12)
    # Bitcraze: 24.4 g at 15924 rpm and 28.6 g at 17174 rpm (whole vehicle); 27 g lies between
    rpm_measured = np.interp(27.0, [24.4, 28.6], [15924.0, 17174.0])
    assert omega[0] * 60 / (2 * np.pi) == pytest.approx(rpm_measured, rel=0.08)


def test_crazyflie_is_an_x_frame_with_foersters_tensor():
    p = quadlib.CRAZYFLIE_PARAMS
    np.testing.assert_allclose(np.linalg.norm(p.positions, axis=1), 0.046)
    np.testing.assert_allclose(np.abs(p.positions[:, :2]), 0.046 / np.sqrt(2))
    assert p.inertia_matrix[1, 2] == pytest.approx(1.800197e-6)
    np.testing.assert_allclose(np.array(p.kM) / np.array(p.kF), 0.005964552)


# ----------------------------------------------------------------------------------- refused parameters

GOOD = dict(m=1.0, g=9.81, inertia=(0.01, 0.01, 0.02), rotor_positions=[[0.2, 0, 0], [-0.2, 0, 0]],
            rotor_spin=[1, -1], kF=1e-7, kM=2e-9)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"m": 0.0}, r"^m must be a positive finite number \[kg\], got 0.0"),
        ({"g": np.nan}, r"^g must be a positive finite number \[m/s\^2\]"),
        ({"inertia": (0.01, -0.01, 0.02)}, r"^inertia must hold three positive principal moments"),
        ({"inertia": np.ones((2, 2))}, r"^inertia must have shape \(3,\) or \(3, 3\)"),
        ({"inertia": [[0.01, 0.001, 0], [0, 0.01, 0], [0, 0, 0.02]]}, r"^inertia must be a symmetric"),
        ({"inertia": [[0.01, 0.02, 0], [0.02, 0.01, 0], [0, 0, 0.02]]}, r"^inertia must be positive definite"),
        ({"inertia": "heavy"}, r"^inertia must be a number or an array"),
        ({"rotor_positions": np.zeros((0, 3)), "rotor_spin": [], }, r"^rotor_positions must have shape \(n, 3\) with n >= 1"),
        ({"rotor_positions": [[0.2, 0], [-0.2, 0]]}, r"^rotor_positions must have shape \(n, 3\)"),
        ({"rotor_positions": [[np.inf, 0, 0], [-0.2, 0, 0]]}, r"^rotor_positions must be finite"),
        ({"rotor_spin": [1, -1, 1]}, r"^rotor_spin must have shape \(2,\)"),
        ({"rotor_spin": [1, 0]}, r"^rotor_spin must hold \+1 or -1 for each rotor, got \[1.0, 0.0\]"),
        ({"kF": [1e-7, 1e-7, 1e-7]}, r"^kF must be one number or shape \(2,\)"),
        ({"kF": -1e-7}, r"^kF\[0\] must be a positive finite number \[N/rpm\^2\]"),
        ({"kM": [2e-9, 0.0]}, r"^kM\[1\] must be a positive finite number \[N m/rpm\^2\]"),
        ({"rotor_axes": [[0, 0, 1]]}, r"^rotor_axes must have shape \(2, 3\)"),
        ({"rotor_axes": [[0, 0, 1], [0, 0, 0]]}, r"^rotor_axes\[1\] is the zero vector"),
        ({"rotor_axes": [[0, 0, 1], [0, 0.1, 1]]}, r"^rotor_axes\[1\] must be a unit vector, has norm 1.00498"),
        ({"speed_unit": "rps"}, r"^speed_unit must be one of \('rpm', 'rad/s'\)"),
    ],
)
def test_multirotor_params_refuses_bad_values_naming_them(change, message):
    with pytest.raises(ValueError, match=message):
        MultirotorParams(**{**GOOD, **change})


def test_multirotor_params_is_frozen_hashable_and_checked_under_replace():
    p = MultirotorParams(**GOOD)
    with pytest.raises(AttributeError):
        p.m = 2.0
    assert hash(p) == hash(MultirotorParams(**GOOD))
    assert p.unit("kF") == "N/rpm^2" and replace(p, speed_unit="rad/s").unit("kM") == "N m/(rad/s)^2"
    with pytest.raises(ValueError, match="^m must"):
        replace(p, m=-1.0)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda p: quadlib.state_derivative(0, quadlib.hover_state(), np.ones(4), p), r"^u must have shape \(6,\)"),
        (lambda p: quadlib.state_derivative(0, quadlib.hover_state(), -np.ones(6), p), r"\[rpm\^2\] and must be non-negative"),
        (lambda p: quadlib.state_derivative(0, np.zeros((3, 12)), np.ones((3, 4)), p), r"^u must have shape \(\.\.\., 6\)"),
        (lambda p: quadlib.linearize(p, None, np.ones(4)), r"^u0 must have shape \(6,\)"),
        (lambda p: quadlib.simulate(quadlib.PAPER_X0, np.ones(4), (0, 1), p), r"^u must have shape \(6,\)"),
        (lambda p: quadlib.without_rotor(p, 6), r"^i must be a rotor index in 0..5"),
        (lambda p: control_authority(p, -1.0), r"^u_max must be a positive"),
        (lambda p: quadlib.state_derivative(0, quadlib.hover_state(), np.ones(6), "hexa"), r"^params must be"),
    ],
)
def test_functions_refuse_inputs_of_the_wrong_size_for_the_layout(call, message):
    with pytest.raises(ValueError, match=message):
        call(hexa())


def test_rad_s_units_reach_the_messages():
    with pytest.raises(ValueError, match=r"\[\(rad/s\)\^2\] and must be non-negative"):
        # without speed_limits (a vehicle with them clips any command, a negative one included)
        unlimited = replace(quadlib.CRAZYFLIE_PARAMS, speed_limits=None)
        quadlib.state_derivative(0, quadlib.hover_state(), -np.ones(4), unlimited)


# ----------------------------------------------------------------------------------- control and batch


def test_lqr_hover_for_the_crazyflie_and_a_hexacopter_stabilises(rng):
    for p in (quadlib.CRAZYFLIE_PARAMS, hexa()):
        ctrl = quadlib.lqr_hover(p)
        assert ctrl.K.shape == (p.n, 12) and ctrl.poles.real.max() < 0
        x0 = ctrl.x_ref.copy()
        x0[4:6] = [0.15, -0.1]
        x0[6:8] = [0.3, -0.2]
        run = quadlib.simulate(x0, ctrl, (0, 15), p)
        np.testing.assert_allclose(run.x[-1], ctrl.x_ref, atol=1e-3)


def test_batch_equals_scalar_for_a_hexacopter(rng):
    p = tilted_hexa()
    X = np.array([random_state(rng) for _ in range(20)])
    U = quadlib.hover_input(p) * rng.uniform(0.5, 1.5, (20, p.n))
    np.testing.assert_allclose(quadlib.state_derivative(0.0, X, U, p),
                               [quadlib.state_derivative(0.0, x, u, p) for x, u in zip(X, U)], rtol=1e-12, atol=1e-12)
    res = quadlib.simulate_batch(np.tile(quadlib.hover_state(), (3, 1)), quadlib.hover_input(p), (0, 0.5), p)
    np.testing.assert_allclose(res.x[-1], np.tile(quadlib.hover_state(), (3, 1)), atol=1e-12)
