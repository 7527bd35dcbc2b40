"""The frame builders produce the geometry their docstrings describe, written out here independently.

Positions come from angles and arm lengths (rotor i of a ring at first_angle + 2 pi (i - 1) / n,
anticlockwise seen from above, i.e. from +E_3), tilted axes from a rotation of E_3 about the rotor's
own arm (scipy's Rotation, not the builder's formula), the Y6's layers at +-h, and the spin patterns
as stated. ``without_rotor`` must keep every other rotor as it was, in order, and the rest of the vehicle.
"""

from dataclasses import replace

import numpy as np
import pytest
import sympy as sp
from scipy.spatial.transform import Rotation

import quadlib
from derivations import multirotor as mr

KF, KM, M, INERTIA = 1.7e-7, 4.2e-9, 1.9, (0.03, 0.032, 0.06)
E3 = np.array([0.0, 0.0, 1.0])


def ring(n, L, first_angle=0.0, height=0.0):
    """Hubs of n rotors on a circle of radius L at height ``height``, rotor 1 at first_angle, anticlockwise."""
    a = first_angle + np.radians(360.0 / n) * np.arange(n)
    return np.column_stack([L * np.cos(a), L * np.sin(a), np.full(n, height)])


def tilted_axis(position, tilt):
    """E_3 turned by ``tilt`` about the rotor's arm (the horizontal outward direction), in the sense that
    leans the thrust towards increasing ring angle: a right-handed turn about the arm by -tilt."""
    arm = np.array([position[0], position[1], 0.0])
    arm /= np.linalg.norm(arm)
    return Rotation.from_rotvec(-tilt * arm).apply(E3)


def assert_rotors(p, positions, axes, spins):
    np.testing.assert_allclose(p.positions, positions, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(p.axes, axes, rtol=1e-14, atol=1e-15)
    assert list(p.rotor_spin) == list(spins)


# ------------------------------------------------------------------------------------------ quads


def test_plus_frame():
    """Rotor 1 on -E_2, 2 on -E_1, 3 on +E_1, 4 on +E_2; spins (+1, -1, -1, +1); vertical axes."""
    L = 0.27
    p = quadlib.plus_frame(L, KF, KM, M, INERTIA)
    assert_rotors(p, [[0, -L, 0], [-L, 0, 0], [L, 0, 0], [0, L, 0]], [E3] * 4, [1, -1, -1, 1])
    assert p.m == M and p.kF == (KF,) * 4 and p.kM == (KM,) * 4 and p.speed_unit == "rpm"


def test_x_frame_is_the_plus_frame_turned_by_45_degrees():
    L = 0.27
    plus = quadlib.plus_frame(L, KF, KM, M, INERTIA)
    x = quadlib.x_frame(L, KF, KM, M, INERTIA)
    turned = Rotation.from_euler("z", 45, degrees=True).apply(plus.positions)
    d = L / np.sqrt(2)
    # 1 front right (+E_1, -E_2), 2 rear right, 3 front left, 4 rear left
    assert_rotors(x, [[d, -d, 0], [-d, -d, 0], [d, d, 0], [-d, d, 0]], [E3] * 4, plus.rotor_spin)
    np.testing.assert_allclose(x.positions, turned, atol=1e-15)
    # the diagonal pairs (1, 4) and (2, 3) spin alike
    s = x.rotor_spin
    assert s[0] == s[3] and s[1] == s[2] and s[0] == -s[1]


def test_h_frame():
    a, b = 0.21, 0.13
    p = quadlib.h_frame(a, b, KF, KM, M, INERTIA)
    x = quadlib.x_frame(1.0, KF, KM, M, INERTIA)
    assert_rotors(p, [[a, -b, 0], [-a, -b, 0], [a, b, 0], [-a, b, 0]], [E3] * 4, x.rotor_spin)
    # "in the order of x_frame": each rotor in the same quadrant as x_frame's rotor of that number
    np.testing.assert_array_equal(np.sign(p.positions[:, :2]), np.sign(x.positions[:, :2]))


# ------------------------------------------------------------------------------------------ rings


@pytest.mark.parametrize("n", [3, 4, 6, 8])
def test_ring_frame_positions_numbering_and_spins(n):
    L, first, height = 0.31, 0.4, -0.02
    spin = [(-1) ** (i // 2) for i in range(n)]  # any pattern: it must be kept as given
    p = quadlib.ring_frame(n, L, KF, KM, M, INERTIA, spin=spin, first_angle=first, height=height)
    assert_rotors(p, ring(n, L, first, height), [E3] * n, spin)
    # numbered anticlockwise seen from above: each hub follows the previous one by +2 pi / n about +E_3
    for i in range(n):
        (a1, a2), (b1, b2) = p.positions[i, :2], p.positions[(i + 1) % n, :2]
        assert a1 * b2 - a2 * b1 == pytest.approx(L**2 * np.sin(2 * np.pi / n), rel=1e-12)
    np.testing.assert_allclose(p.positions[:, 2], height)


def test_ring_frame_tilted_axes():
    """Each axis turned by tilt about its own arm, rotor 1 leaning towards increasing angle, the sign
    alternating from rotor to rotor: perpendicular to the arm, at the angle tilt from E_3."""
    n, L, tilt, first = 6, 0.3, np.radians(20.0), np.radians(15.0)
    p = quadlib.ring_frame(n, L, KF, KM, M, INERTIA, spin=quadlib.HEXA_SPIN_ALTERNATING, tilt=tilt,
                           first_angle=first, height=0.05)
    pos = ring(n, L, first, 0.05)
    axes = [tilted_axis(pos[i], tilt if i % 2 == 0 else -tilt) for i in range(n)]
    assert_rotors(p, pos, axes, quadlib.HEXA_SPIN_ALTERNATING)
    for i in range(n):
        arm = pos[i, :2] / L
        increasing = np.array([-arm[1], arm[0], 0.0])  # d(position)/d(angle), unit
        assert p.axes[i] @ np.array([*arm, 0.0]) == pytest.approx(0.0, abs=1e-15)
        assert p.axes[i] @ E3 == pytest.approx(np.cos(tilt), rel=1e-14)
        assert p.axes[i] @ increasing == pytest.approx((1 if i % 2 == 0 else -1) * np.sin(tilt), rel=1e-14)


def test_hexa_and_octo_frames():
    L = 0.4
    hexa = quadlib.hexa_frame(L, KF, KM, M, INERTIA)
    assert_rotors(hexa, ring(6, L), [E3] * 6, [1, -1, 1, -1, 1, -1])
    pp = quadlib.hexa_frame(L, KF, KM, M, INERTIA, spin=quadlib.HEXA_SPIN_PPNNPN)
    assert list(pp.rotor_spin) == [1, 1, -1, -1, 1, -1]
    tilt = np.radians(10.0)
    tilted = quadlib.hexa_frame(L, KF, KM, M, INERTIA, tilt=tilt)
    pos = ring(6, L)
    assert_rotors(tilted, pos, [tilted_axis(pos[i], tilt * (-1) ** i) for i in range(6)], hexa.rotor_spin)
    octo = quadlib.octo_frame(L, KF, KM, M, INERTIA)
    assert_rotors(octo, ring(8, L), [E3] * 8, [1, -1] * 4)


def test_y6_frame_layers_arms_and_spins():
    """Three arms 120 degrees apart, arm 1 on +E_1, numbered anticlockwise; rotors 1-3 upper at +h,
    4-6 lower at -h, rotor k + 3 under rotor k, each coaxial pair spinning oppositely."""
    L, h = 0.33, 0.045
    p = quadlib.y6_frame(L, h, KF, KM, M, INERTIA)
    arms = ring(3, L)[:, :2]
    np.testing.assert_allclose(p.positions[:3], np.column_stack([arms, np.full(3, h)]), atol=1e-15)
    np.testing.assert_allclose(p.positions[3:], np.column_stack([arms, np.full(3, -h)]), atol=1e-15)
    np.testing.assert_allclose(p.axes, [E3] * 6)
    s = p.rotor_spin
    assert all(s[k] == -s[k + 3] for k in range(3))
    # the pairs cancel their reaction moments, so the frame can hover level with all rotors alike
    assert sum(s) == 0


# ---------------------------------------------------------------------------------- without_rotor


def busy_vehicle():
    """Tilted, raised, with a different kF and kM on every rotor and every effect switched on."""
    p = quadlib.ring_frame(6, 0.3, [1.6e-7, 1.7e-7, 1.8e-7, 1.9e-7, 2.0e-7, 2.1e-7],
                           [4.0e-9, 4.1e-9, 4.2e-9, 4.3e-9, 4.4e-9, 4.5e-9], 2.0, (0.04, 0.042, 0.075),
                           spin=quadlib.HEXA_SPIN_PPNNPN, tilt=np.radians(20), height=0.04, first_angle=0.3)
    return replace(p, tau_m=0.03, rotor_inertia=2e-5, drag=(0.1, 0.2, 0.3), rotor_drag=(1e-6, 2e-6))


@pytest.mark.parametrize("i", range(6))
def test_without_rotor_keeps_the_others_in_order(i):
    p = busy_vehicle()
    q = quadlib.without_rotor(p, i)
    keep = [k for k in range(6) if k != i]
    assert q.n == 5
    np.testing.assert_array_equal(q.positions, p.positions[keep])
    np.testing.assert_array_equal(q.axes, p.axes[keep])
    assert q.rotor_spin == tuple(p.rotor_spin[k] for k in keep)
    assert q.kF == tuple(p.kF[k] for k in keep) and q.kM == tuple(p.kM[k] for k in keep)
    # the rest of the vehicle is the same vehicle: mass, gravity, inertia, units and its effects
    for name in ("m", "g", "inertia", "speed_unit", "tau_m", "rotor_inertia", "drag", "rotor_drag"):
        assert getattr(q, name) == getattr(p, name), name


def test_without_rotor_of_the_paper_quad():
    """A QuadParams is the "+" quad of the paper: removing rotor 2 (index 1) leaves rotors 1, 3, 4."""
    L = quadlib.PAPER_PARAMS.L
    q = quadlib.without_rotor(quadlib.PAPER_PARAMS, 1)
    assert_rotors(q, [[0, -L, 0], [L, 0, 0], [0, L, 0]], [E3] * 3, [1, -1, 1])


# ------------------------------------------------------------------------- the symbolic builders agree


def numeric(rotors, L_value):
    L = sp.Symbol("L")
    pos = np.array([[float(sp.sympify(c).subs(L, L_value)) for c in r.position] for r in rotors])
    axes = np.array([[float(c) for c in r.axis] for r in rotors])
    return pos, axes, [r.spin for r in rotors]


def test_symbolic_ring_rotors():
    L = sp.Symbol("L")
    n = 6
    spins = quadlib.HEXA_SPIN_PPNNPN
    pos, axes, s = numeric(mr.ring_rotors(n, L, [1] * n, [1] * n, spins, first_angle=sp.pi / 7), 0.3)
    np.testing.assert_allclose(pos, ring(n, 0.3, np.pi / 7), atol=1e-15)
    np.testing.assert_allclose(axes, [E3] * n)
    assert list(s) == list(spins)


def test_symbolic_plus_and_x_rotors_are_quadlibs_frames():
    """Two routes to the same layouts: derivations' symbolic rotors and quadlib's frame builders."""
    L = sp.Symbol("L")
    for symbolic, builder in ((mr.plus_rotors, quadlib.plus_frame), (mr.x_rotors, quadlib.x_frame)):
        pos, axes, s = numeric(symbolic(L, [1] * 4, [1] * 4), 0.3)
        p = builder(0.3, KF, KM, M, INERTIA)
        assert_rotors(p, pos, axes, s)
