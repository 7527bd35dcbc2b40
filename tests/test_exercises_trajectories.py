"""The exercises of "Flying a trajectory": each answer of book/solutions_trajectories.py checked another way."""

import sys

import numpy as np
import pytest
from numpy.polynomial import Polynomial

import quadlib

from . import reference as ref
from .conftest import ROOT

sys.path.insert(0, str(ROOT / "book"))
import solutions_trajectories as sol  # noqa: E402


def test_ex1_one_segment_is_the_rest_to_rest_septic():
    """With one segment the constraints leave no freedom: p(s) = 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7 (s = t / T),
    the one degree-7 polynomial from 0 to 1 with zero velocity, acceleration and jerk at both ends."""
    p = Polynomial([0, 0, 0, 0, 35, -84, 70, -20])
    assert p(1) == 1 and all(p.deriv(k)(e) == 0 for k in (1, 2, 3) for e in (0, 1))
    s = np.linspace(0, 1, 200001)
    d, T = 2.0, 3.0
    ans = sol.traj_ex1_rest_to_rest(d, T)
    assert ans["v_ratio"] == pytest.approx(p.deriv(1)(0.5), rel=1e-9)  # 35/16
    assert ans["v_ratio"] == pytest.approx(35 / 16, rel=1e-9)
    assert ans["a_ratio"] == pytest.approx(np.abs(p.deriv(2)(s)).max(), rel=1e-5)
    assert ans["t_v"] == pytest.approx(T / 2, abs=1e-9)


def test_ex2_tilt_is_the_arctangent_of_the_centripetal_acceleration():
    rho, V = 1.5, 3.0
    ans = sol.traj_ex2_circle_tilt(rho, V)
    ratio = V**2 / (rho * quadlib.PAPER_PARAMS.g)
    assert ans["tilt"] == pytest.approx(np.arctan(ratio), abs=1e-12)
    assert ans["tilt_spread"] < 1e-12
    assert ans["thrust_ratio"] == pytest.approx(np.hypot(1.0, ratio), rel=1e-12)


def test_ex3_fastest_eight_is_at_the_limit_and_its_input_flies_the_path():
    ans = sol.traj_ex3_fastest_eight()
    assert ans["rpm"] <= 8000.0
    faster = sol.figure_eight(ans["period"] - 0.01)
    assert sol.max_rotor_speed(faster)[0] > 8000.0
    # the feed-forward inputs make the independent Newton-Euler model fly the path's acceleration
    traj = sol.figure_eight(ans["period"])
    kw = ref.kwargs_from(quadlib.PAPER_PARAMS)
    for t in np.linspace(0, ans["period"], 9):
        f = traj(t)
        x, u = quadlib.flat_state(f)
        np.testing.assert_allclose(ref.state12_rhs(t, x, u, **kw)[9:12], f.a, atol=1e-9)


def _plus_frame_speeds(duration):
    """The flip's least and largest u [rpm^2] on the paper's plus frame, by hand: the pitch torque I22 ddtheta
    comes from the two rotors on the pitch axis, L kF (u_a - u_b); zero roll and yaw torque leave every pair
    with half the thrust m c / kF, so u = m c / (4 kF) +- I22 ddtheta / (2 L kF)."""
    p = quadlib.PAPER_PARAMS
    flip = quadlib.flip_trajectory(duration=duration)
    t = np.linspace(0.0, duration, 4001)
    c, ddth = flip.thrust(t)[:, 0], flip.pitch(t)[:, 2]
    mean, spread = p.m * c / (4 * p.kF[0]), p.I22 * np.abs(ddth) / (2 * p.L * p.kF[0])
    return (mean - spread).min(), (mean + spread).max()


def test_ex4_shortest_flip_is_where_a_rotor_stops():
    ans = sol.traj_ex4_shortest_flip()
    assert ans["limit"] == "0 rpm"
    low, high = _plus_frame_speeds(ans["duration"])
    assert 0 <= low < (300.0) ** 2 and high < 8000.0**2  # at the answer: one rotor nearly stopped, none above
    assert _plus_frame_speeds(ans["duration"] - 0.005)[0] < 0  # a shorter flip needs a rotor to push down
    assert ans["rpm_max"] == pytest.approx(np.sqrt(high), rel=1e-3)
    # the thrust profile c / g is the same for every duration; the pitch acceleration scales as 1 / T^2
    a, b = quadlib.flip_trajectory(duration=1.0), quadlib.flip_trajectory(duration=0.5)
    tau = np.linspace(0, 1, 11)
    np.testing.assert_allclose(a.thrust(tau)[:, 0], b.thrust(0.5 * tau)[:, 0], rtol=1e-13)
    np.testing.assert_allclose(4 * a.pitch(tau)[:, 2], b.pitch(0.5 * tau)[:, 2], rtol=1e-12, atol=1e-9)



def test_figure_eight_is_the_chapters_lemniscate():
    # the chapter's path: nine points on x = 2 sin(w t), y = sin(2 w t), w = 2 pi / 10 s, at 3 m
    traj = sol.figure_eight(10.0)
    t = np.arange(9) * 10.0 / 8
    w = 2 * np.pi / 10.0
    np.testing.assert_allclose(traj(t).r, np.column_stack([2 * np.sin(w * t), np.sin(2 * w * t), np.full(9, 3.0)]),
                               atol=1e-9)
    np.testing.assert_allclose(traj(np.array([0.0, 10.0])).v, 0.0, atol=1e-9)  # at rest at both ends
