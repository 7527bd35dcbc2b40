"""The estimation chapter's exercise solutions, each checked by a route of its own."""

import math
import sys

import numpy as np
import pytest

from .conftest import ROOT

sys.path.insert(0, str(ROOT / "book"))
import solutions_estimation as sol  # noqa: E402


def test_ex1_angle_random_walk_is_density_times_sqrt_time():
    """The sum of n independent samples of std N sqrt(f) times dt = 1/f has std N sqrt(n / f) = N sqrt(T)."""
    density, rate, T = 2e-3, 200.0, 5.0
    got = sol.est_ex1_angle_random_walk(density, rate, T, runs=2000)
    assert got == pytest.approx(density * math.sqrt(T), rel=0.05)  # ~1.6 % sampling error at 2000 runs


@pytest.mark.parametrize("wn, zeta", [(2.0, 0.7), (1.0, 0.5)])
def test_ex2_mahony_gains_place_the_error_poles(wn, zeta):
    out = sol.est_ex2_mahony_gains(wn, zeta)
    roots = np.roots([1.0, out["k_P"], out["k_I"]])
    np.testing.assert_allclose(np.abs(roots), wn, rtol=1e-12)  # natural frequency
    np.testing.assert_allclose(-roots.real / np.abs(roots), zeta, rtol=1e-12)  # damping ratio
    assert out["decay"] == pytest.approx(zeta * wn, rel=0.03)  # the filter's tilt error decays as exp(-zeta wn t)


def test_ex3_two_unobservable_directions_with_bias_g_per_radian():
    """At hover dv1/dt = g theta - b_a1 and dv2/dt = -g phi - b_a2 (typed here): theta = b_a1 / g and
    phi = -b_a2 / g change nothing the measurements see, so the null space is two-dimensional."""
    out = sol.est_ex3_unobservable_direction()
    assert out["dimension"] == 2
    assert out["ratio"] == pytest.approx(9.80665, rel=1e-9)
    v = np.zeros(15)
    v[1], v[12] = 1.0, 9.80665
    v2 = np.zeros(15)
    v2[2], v2[13] = 1.0, -9.80665
    B = out["basis"]
    for w in (v, v2):  # each lies in the span of the returned basis
        w = w / np.linalg.norm(w)
        assert np.linalg.norm(B.T @ (B @ w) - w) < 1e-9
