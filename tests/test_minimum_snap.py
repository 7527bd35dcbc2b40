"""Minimum-snap trajectories: waypoints, continuity, the optimum against a direct minimisation, refusals."""

import numpy as np
import pytest
from numpy.polynomial import Polynomial
from scipy.linalg import null_space
from scipy.optimize import minimize

import quadlib
from quadlib.minimum_snap import minimum_snap


@pytest.fixture
def case():
    rng = np.random.default_rng(11)
    W = rng.normal(size=(5, 3)) + [0, 0, 3]
    t = np.cumsum(rng.uniform(0.5, 2.0, size=5)) - 0.3
    return W, t, minimum_snap(W, t, yaw=rng.normal(size=5))


def test_waypoints_are_hit_exactly(case):
    W, t, traj = case
    np.testing.assert_allclose(traj(t).r, W, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj(t).psi, traj.yaw, rtol=0, atol=1e-12)


def test_at_rest_at_both_ends(case):
    _, t, traj = case
    for k in (1, 2, 3):
        np.testing.assert_allclose(traj.derivative(t[[0, -1]], k), 0, atol=1e-9)


def segment_polynomials(traj, axis):
    """Each segment as a numpy Polynomial in absolute time, from the stored coefficients."""
    out = []
    for c, t0, t1 in zip(traj.coefficients[:, :, axis], traj.times[:-1], traj.times[1:]):
        T = t1 - t0
        out.append(Polynomial(c) (Polynomial([-t0 / T, 1 / T])))
    return out


def test_continuous_to_snap_and_smooth_to_order_six(case):
    """Derivatives 1-4 are constrained continuous; 5 and 6 are continuous only because the solution is
    the optimum (the Euler-Lagrange equation of the snap functional is d^8 p/dt^8 = 0 between knots)."""
    _, t, traj = case
    for axis in range(4):
        polys = segment_polynomials(traj, axis)
        for i in range(len(polys) - 1):
            for k in range(7):
                left, right = polys[i].deriv(k)(t[i + 1]), polys[i + 1].deriv(k)(t[i + 1])
                scale = max(1.0, abs(left))
                assert abs(left - right) < 1e-7 * scale, (axis, i, k, left, right)
            # the seventh derivative jumps: the continuity above is not a property of any polynomial
            assert abs(polys[i].deriv(7)(t[i + 1]) - polys[i + 1].deriv(7)(t[i + 1])) > 1e-6


def test_optimum_against_a_direct_numerical_minimisation():
    """Three waypoints, one axis: SLSQP on monomial coefficients in each segment's local time t - t_i,
    the cost by Gauss-Legendre quadrature (exact for the degree-6 integrand)."""
    W = np.array([[0.0, 0, 0], [1.0, 0, 0], [0.5, 0, 0]])
    t = np.array([0.0, 1.0, 2.5])
    T = np.diff(t)
    traj = minimum_snap(W, t)
    nodes, weights = np.polynomial.legendre.leggauss(6)

    def pieces(b):
        return [Polynomial(b[:8]), Polynomial(b[8:])]

    def cost(b):
        total = 0.0
        for q, Ti in zip(pieces(b), T):
            s = (nodes + 1) * Ti / 2
            total += Ti / 2 * weights @ q.deriv(4)(s) ** 2
        return total

    def constraints(b):
        p = pieces(b)
        out = [p[0](0) - W[0, 0], p[0](T[0]) - W[1, 0], p[1](0) - W[1, 0], p[1](T[1]) - W[2, 0]]
        out += [p[0].deriv(k)(0) for k in (1, 2, 3)] + [p[1].deriv(k)(T[1]) for k in (1, 2, 3)]
        out += [p[0].deriv(k)(T[0]) - p[1].deriv(k)(0) for k in (1, 2, 3, 4)]
        return np.array(out)

    # both are quadratic or linear: probe them once on unit vectors for exact gradients
    eye = np.eye(16)
    C = np.array([constraints(e) - constraints(0 * e) for e in eye]).T
    G = np.array([[(cost(ei + ej) - cost(ei) - cost(ej)) / 2 for ej in eye] for ei in eye])
    res = minimize(cost, np.zeros(16), jac=lambda b: 2 * G @ b, method="SLSQP",
                   constraints=[{"type": "eq", "fun": constraints, "jac": lambda b: C}],
                   options={"ftol": 1e-13, "maxiter": 2000})
    assert res.success, res.message
    assert np.abs(constraints(res.x)).max() < 1e-8
    ours = traj.snap_cost()[0]
    assert abs(ours - res.fun) < 1e-6 * res.fun
    assert ours <= res.fun * (1 + 1e-9)
    s = np.linspace(0, 2.5, 26)
    direct = np.where(s <= 1.0, Polynomial(res.x[:8])(s), Polynomial(res.x[8:])(s - 1.0))
    np.testing.assert_allclose(traj(s).r[:, 0], direct, atol=1e-4)


def test_broadcasts_over_an_array_of_times(case):
    _, t, traj = case
    grid = np.linspace(t[0] - 0.5, t[-1] + 0.5, 12).reshape(3, 4)
    sample = traj(grid)
    assert sample.a.shape == (3, 4, 3) and sample.ddpsi.shape == (3, 4)
    for idx in np.ndindex(3, 4):
        one = traj(float(grid[idx]))
        for name in ("r", "v", "a", "j", "s", "psi", "dpsi", "ddpsi"):
            np.testing.assert_allclose(getattr(sample, name)[idx], getattr(one, name), rtol=1e-14, atol=1e-14)
    # before the start and after the end: at rest at the end waypoints
    np.testing.assert_allclose(traj(t[0] - 1.0).r, traj.waypoints[0], atol=1e-12)
    np.testing.assert_allclose(traj(t[-1] + 1.0).v, 0, atol=0)


def test_derivatives_are_consistent_by_finite_differences(case):
    _, t, traj = case
    s = np.linspace(t[0] + 0.1, t[-1] - 0.1, 40)
    h = 1e-5
    for k in range(4):
        fd = (traj.derivative(s + h, k) - traj.derivative(s - h, k)) / (2 * h)
        np.testing.assert_allclose(fd, traj.derivative(s, k + 1), rtol=1e-5, atol=1e-4)


def test_samples_feed_the_flatness_map(case):
    _, t, traj = case
    for ti in np.linspace(t[0], t[-1], 7):
        f = traj(ti)
        x, u = quadlib.flat_state(f)
        np.testing.assert_allclose(quadlib.state_derivative(ti, x, u)[9:], f.a, atol=1e-9)


def test_refuses_bad_input():
    W = [[0, 0, 0], [1, 0, 0], [1, 1, 0]]
    with pytest.raises(ValueError, match="waypoints"):
        minimum_snap([[0, 0, np.nan], [1, 0, 0]], [0, 1])
    with pytest.raises(ValueError, match="waypoints"):
        minimum_snap([[0, 0], [1, 0]], [0, 1])
    with pytest.raises(ValueError, match="waypoints"):
        minimum_snap([[0, 0, 0]], [0])
    with pytest.raises(ValueError, match="times"):
        minimum_snap(W, [0, 1])
    with pytest.raises(ValueError, match="times must be strictly increasing"):
        minimum_snap(W, [0, 1, 1])
    with pytest.raises(ValueError, match="times"):
        minimum_snap(W, [0, np.inf, 2])
    with pytest.raises(ValueError, match="yaw"):
        minimum_snap(W, [0, 1, 2], yaw=[0, 1])
    with pytest.raises(ValueError, match="t must be finite"):
        minimum_snap(W, [0, 1, 2])(np.nan)


# ---- fixed velocities and closed paths ---------------------------------------------------------------


def local_pieces(traj, axis):
    """Each segment as a Polynomial in its local time t - t_i (unscaled), from the stored coefficients."""
    T = np.diff(traj.times)
    return [Polynomial(c * Ti ** -np.arange(8.0)) for c, Ti in zip(traj.coefficients[:, :, axis], T)]


def independent_solution(W, t, V, closed):
    """The same quadratic programme written afresh: monomials in each segment's local time, the cost
    as the exact integral of the squared snap (Polynomial products), the constraints from
    Polynomial.deriv, and the KKT system solved by least squares. Returns the coefficients per axis
    (segments, 8) and, for the optimality check, the cost matrix and the constraints."""
    T = np.diff(t)
    S = len(T)
    basis = [Polynomial(np.eye(8)[i]) for i in range(8)]

    def row(seg, k, tau):
        r = np.zeros(8 * S)
        r[8 * seg:8 * seg + 8] = [b.deriv(k)(tau) for b in basis]
        return r

    Q = np.zeros((8 * S, 8 * S))
    for seg, Ti in enumerate(T):
        for i in range(8):
            for j in range(8):
                Q[8 * seg + i, 8 * seg + j] = (basis[i].deriv(4) * basis[j].deriv(4)).integ()(Ti)
    out = []
    for axis in range(3):
        A, b = [], []
        for seg, Ti in enumerate(T):
            A += [row(seg, 0, 0.0), row(seg, 0, Ti)]
            b += [W[seg, axis], W[seg + 1, axis]]
        knots = [(i, i + 1) for i in range(S - 1)] + ([(S - 1, 0)] if closed else [])
        for left, right in knots:
            for k in range(1, 5):
                A.append(row(left, k, T[left]) - row(right, k, 0.0))
                b.append(0.0)
            if np.isfinite(V[right, axis]):
                A.append(row(right, 1, 0.0))
                b.append(V[right, axis])
        if not closed:
            for seg, tau, w in ((0, 0.0, 0), (S - 1, T[-1], S)):
                if np.isfinite(V[w, axis]):
                    A.append(row(seg, 1, tau))
                    b.append(V[w, axis])
                for k in (2, 3):
                    A.append(row(seg, k, tau))
                    b.append(0.0)
        A, b = np.array(A), np.array(b)
        m = len(b)
        K = np.block([[2 * Q, A.T], [A, np.zeros((m, m))]])
        sol = np.linalg.lstsq(K, np.concatenate([np.zeros(8 * S), b]), rcond=None)[0]
        out.append((sol[:8 * S].reshape(S, 8), Q, A, b))
    return out


@pytest.fixture
def cruise():
    """Six waypoints with velocities fixed at the first, the third and the last (one component free)."""
    rng = np.random.default_rng(3)
    W = rng.normal(size=(6, 3)) + [0, 0, 3]
    t = np.array([0.0, 0.8, 1.5, 2.7, 3.2, 4.4])
    V = np.full((6, 3), np.nan)
    V[0] = [1.0, 0.5, 0.0]
    V[2] = [-0.7, np.nan, 0.3]
    V[5] = [0.0, 1.2, -0.4]
    return W, t, V, minimum_snap(W, t, velocities=V)


def test_fixed_velocities_hold_and_the_rest_is_smooth(cruise):
    W, t, V, traj = cruise
    np.testing.assert_allclose(traj(t).r, W, atol=1e-12)
    v = traj(t).v
    fixed = np.isfinite(V)
    np.testing.assert_allclose(v[fixed], V[fixed], atol=1e-10)
    for k in (2, 3):  # steady flight at the ends: acceleration and jerk zero
        np.testing.assert_allclose(traj.derivative(t[[0, -1]], k)[:, :3], 0, atol=1e-9)
    for axis in range(3):
        polys = segment_polynomials(traj, axis)
        for i in range(len(polys) - 1):
            for k in range(5):
                left, right = polys[i].deriv(k)(t[i + 1]), polys[i + 1].deriv(k)(t[i + 1])
                assert abs(left - right) < 1e-7 * max(1.0, abs(left)), (axis, i, k)


def test_fixed_velocities_optimum_against_an_independent_kkt_solve(cruise):
    W, t, V, traj = cruise
    rng = np.random.default_rng(0)
    for axis, (coef, Q, A, b) in enumerate(independent_solution(W, t, V, closed=False)):
        ours = np.concatenate([p.coef for p in local_pieces(traj, axis)])
        np.testing.assert_allclose(A @ ours, b, atol=1e-9)
        np.testing.assert_allclose(ours, coef.ravel(), rtol=1e-7, atol=1e-7 * np.abs(coef).max())
        # no feasible direction lowers the cost: the gradient is orthogonal to the constraints' null space
        N = null_space(A)
        cost = ours @ Q @ ours
        assert np.abs(N.T @ (2 * Q @ ours)).max() < 1e-8 * max(cost, 1.0)
        for _ in range(5):
            d = N @ rng.normal(size=N.shape[1])
            d *= 1e-3 * np.linalg.norm(ours) / np.linalg.norm(d)
            assert (ours + d) @ Q @ (ours + d) >= cost * (1 - 1e-12)


def test_zero_end_velocities_are_the_rest_to_rest_default(case):
    W, t, traj = case
    V = np.full((len(t), 3), np.nan)
    V[[0, -1]] = 0.0
    again = minimum_snap(W, t, yaw=traj.yaw, velocities=V)
    np.testing.assert_allclose(again.coefficients, traj.coefficients, rtol=1e-9, atol=1e-9)


@pytest.fixture
def loop():
    rng = np.random.default_rng(8)
    W = rng.normal(size=(6, 3)) + [0, 0, 3]
    W[-1] = W[0]
    t = np.cumsum(rng.uniform(0.6, 1.5, size=6))
    return W, t, minimum_snap(W, t, yaw=np.linspace(0, 2 * np.pi, 6), closed=True)


def test_closed_path_is_smooth_at_every_knot_including_the_wrap(loop):
    """Derivatives 1-4 are constrained continuous at every knot (the wrap too); 5 and 6 follow from
    optimality; the seventh jumps. Yaw from 0 to a whole turn: its derivatives are periodic too."""
    W, t, traj = loop
    P = t[-1] - t[0]
    for axis in range(4):
        polys = segment_polynomials(traj, axis)
        knots = [(polys[i], polys[i + 1], t[i + 1], t[i + 1]) for i in range(len(polys) - 1)]
        knots.append((polys[-1], polys[0], t[-1], t[0]))  # the end joins the start
        for left_p, right_p, tl, tr in knots:
            for k in range(7):
                left, right = left_p.deriv(k)(tl), right_p.deriv(k)(tr)
                if axis == 3 and k == 0 and tl != tr:
                    left -= 2 * np.pi  # the yaw returns a whole turn further on
                assert abs(left - right) < 1e-7 * max(1.0, abs(left)), (axis, tl, k, left, right)
            assert abs(left_p.deriv(7)(tl) - right_p.deriv(7)(tr)) > 1e-6
    # called beyond its last time, it repeats
    s = np.linspace(t[0], t[-1], 17)
    for name in ("r", "v", "a", "j", "s"):
        np.testing.assert_allclose(getattr(traj(s + P), name), getattr(traj(s), name), atol=1e-9)
        np.testing.assert_allclose(getattr(traj(s - 2 * P), name), getattr(traj(s), name), atol=1e-9)


def test_closed_optimum_against_an_independent_kkt_solve(loop):
    W, t, traj = loop
    V = np.full((len(t), 3), np.nan)
    V[3] = [0.4, -0.2, 0.0]
    traj = minimum_snap(W, t, velocities=V, closed=True)
    np.testing.assert_allclose(traj(t[3]).v, V[3], atol=1e-10)
    for axis, (coef, Q, A, b) in enumerate(independent_solution(W, t, V, closed=True)):
        ours = np.concatenate([p.coef for p in local_pieces(traj, axis)])
        np.testing.assert_allclose(ours, coef.ravel(), rtol=1e-7, atol=1e-7 * np.abs(coef).max())
        N = null_space(A)
        assert np.abs(N.T @ (2 * Q @ ours)).max() < 1e-8 * max(ours @ Q @ ours, 1.0)


def test_refuses_bad_velocities_and_open_loops():
    W = [[0, 0, 1.0], [1, 0, 1.0], [1, 1, 1.0], [0, 0, 1.0]]
    t = [0, 1, 2, 3]
    with pytest.raises(ValueError, match=r"velocities must have shape \(4, 3\)"):
        minimum_snap(W, t, velocities=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="velocities must be finite or NaN"):
        minimum_snap(W, t, velocities=np.full((4, 3), np.inf))
    with pytest.raises(ValueError, match="velocities must be an array"):
        minimum_snap(W, t, velocities="fast")
    with pytest.raises(ValueError, match="the last waypoint must equal the first"):
        minimum_snap(W[:3], t[:3], closed=True)
    with pytest.raises(ValueError, match="K >= 3"):
        minimum_snap([[0, 0, 1.0], [0, 0, 1.0]], [0, 1], closed=True)
    V = np.full((4, 3), np.nan)
    V[0], V[-1] = [1, 0, 0], [0, 1, 0]
    with pytest.raises(ValueError, match="first and last rows are the same point"):
        minimum_snap(W, t, velocities=V, closed=True)
    with pytest.raises(ValueError, match="closed must be True or False"):
        minimum_snap(W, t, closed="yes")
