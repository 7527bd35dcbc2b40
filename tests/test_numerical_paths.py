"""The numerical paths between the checked points: the batch integrator's order of convergence, the
time-varying LQR between its stored knots, and every tracking controller's yaw across +-pi.

* ``simulate_batch`` claims classical fourth-order Runge-Kutta: its global error at a fixed time
  falls as h^4, so halving h divides it by 16. The reference is scipy's DOP853 at rtol = atol = 1e-13
  on the same state equation (the test checks the integrator, not the model), with an input that
  varies in time so that the stage times matter as well as the stage states.
* ``TrackingLQR`` stores K on a grid and interpolates linearly: between knots its gain must be the
  Riccati solution there, K = R^-1 B^T P with P integrated here by scipy from the same final
  condition (the algebraic solution at the end), up to the O(dt^2) error of linear interpolation,
  far below the O(dt) jump between neighbouring knots that holding or taking the nearest knot makes.
* Yaw is an angle: a state yawed by pi - eps against a reference at -pi + eps is 2 eps away, not
  2 pi - 2 eps, and the command must be the one for that small error.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_are

import quadlib
from quadlib.tvlqr import tvlqr_tracking

P = quadlib.PAPER_PARAMS


# ------------------------------------------------------------------------- simulate_batch: order 4

AMP = np.array([0.10, -0.08, 0.06, -0.04])
FREQ = np.array([7.0, 5.0, 9.0, 6.0])  # [rad/s]


def u_of_t(t):
    return quadlib.hover_input(P) * (1 + AMP * np.sin(FREQ * t))


def observed_orders(steps, T=1.0):
    x0 = np.array([0.6, -0.4, 0.8, 0.3, 0.2, -0.25, 0.0, 0.0, 3.0, 0.5, -0.3, 0.2])
    ref = solve_ivp(lambda t, x: quadlib.state_derivative(t, x, u_of_t(t), P), (0.0, T), x0, method="DOP853",
                    rtol=1e-13, atol=1e-13).y[:, -1]
    X0 = np.tile(x0, (2, 1))  # two members: the batch path, not a single-row special case
    errors = []
    for h in steps:
        res = quadlib.simulate_batch(X0, lambda t, X: u_of_t(t), (0.0, T), P, dt=h)
        assert (res.status == 0).all()  # every member ran to the end
        errors.append(np.abs(res.x[-1] - ref).max())
    errors = np.array(errors)
    return np.log(errors[:-1] / errors[1:]) / np.log(np.asarray(steps[:-1]) / np.asarray(steps[1:])), errors


def test_batch_integrator_converges_with_order_four():
    orders, errors = observed_orders([0.04, 0.02, 0.01])
    assert errors[-1] > 1e3 * 1e-13 * 3.0  # the reference is far more accurate than the finest run
    assert ((orders > 3.7) & (orders < 4.3)).all(), orders


# --------------------------------------------------------------------- TrackingLQR between the knots

DT = 0.2  # a coarse grid, so that the gain changes visibly from knot to knot


@pytest.fixture(scope="module")
def swoop():
    """A 3 s climb and sideways swoop: the linearisation, and so the gain, changes all along it."""
    traj = quadlib.minimum_snap([[0.0, 0.0, 3.0], [1.5, -1.0, 3.8], [3.0, 0.5, 3.2]], [0.0, 1.5, 3.0])
    return traj, tvlqr_tracking(traj, dt=DT)


def riccati_gains(traj, ctrl, times):
    """K(t) = R^-1 B(t)^T P(t), P from -dP/dt = A^T P + P A - P B R^-1 B^T P + Q backwards from the
    algebraic (infinite-horizon) solution at the final state; inputs scaled by the hover input D
    (B_v = B D, R_v = D R D: the same P, better conditioned)."""
    tf = float(traj.times[-1])
    D = np.diag(quadlib.hover_input(P))
    Q, R = ctrl.Q, ctrl.R
    Rv_inv = np.linalg.inv(D @ R @ D)

    def AB(t):
        x_d, u_d = quadlib.flat_state(traj(t), P)
        return quadlib.linearize(P, x_d, u_d)

    A_f, B_f = AB(tf)
    P_f = solve_continuous_are(A_f, B_f @ D, Q, D @ R @ D)

    def rhs(s, y):  # s = tf - t
        Pm = y.reshape(12, 12)
        A, B = AB(tf - s)
        Bv = B @ D
        return (A.T @ Pm + Pm @ A - Pm @ Bv @ Rv_inv @ Bv.T @ Pm + Q).ravel()

    s_eval = np.sort(tf - np.asarray(times))
    sol = solve_ivp(rhs, (0.0, tf - min(times)), P_f.ravel(), t_eval=s_eval, rtol=1e-10, atol=1e-10)
    out = {}
    for s, y in zip(sol.t, sol.y.T):
        t = tf - s
        _, B = AB(t)
        out[t] = np.linalg.inv(R) @ B.T @ y.reshape(12, 12)
    return [out[tf - s] for s in (tf - np.asarray(times))]


def test_gain_at_and_between_knots_is_the_riccati_gain_interpolated_linearly(swoop):
    """At a knot the stored gain is the Riccati gain there; a fraction f of the way to the next knot it is
    (1 - f) K(t_k) + f K(t_k+1) of those Riccati gains (the documented linear interpolation), which differs
    from holding K(t_k) or taking the nearest knot by about min(f, 1 - f) times the jump between knots."""
    traj, ctrl = swoop
    g = ctrl.t
    picks = [(3, 0.3), (6, 0.7), (9, 0.5), (12, 0.25)]  # (knot k, fraction f of the way to knot k + 1)
    times = [g[k] + f * (g[k + 1] - g[k]) for k, f in picks]
    knots = sorted({g[k] for k, _ in picks} | {g[k + 1] for k, _ in picks})
    exact = dict(zip(knots, riccati_gains(traj, ctrl, knots)))
    for (k, f), t in zip(picks, times):
        K0, K1 = exact[g[k]], exact[g[k + 1]]
        jump = np.abs(K1 - K0).max()
        assert jump > 1e-2 * np.abs(K0).max()  # the gain really changes between these knots
        np.testing.assert_allclose(ctrl.gain(g[k]), K0, rtol=0, atol=1e-5 * jump)
        err = np.abs(ctrl.gain(t) - ((1 - f) * K0 + f * K1)).max()
        assert err < 1e-4 * min(f, 1 - f) * jump, (t, err, jump)
    # outside the grid the gain is held at the end values
    np.testing.assert_array_equal(ctrl.gain(g[0] - 1.0), ctrl.K[0])
    np.testing.assert_array_equal(ctrl.gain(g[-1] + 1.0), ctrl.K[-1])


def test_command_between_knots_uses_the_interpolated_gain_and_the_exact_reference(swoop):
    """u(t, x_d(t) + e) = u_d(t) - K(t) e at an off-knot time, x_d, u_d the flatness map at t itself
    (not at a knot) and K(t) the linear interpolation of the Riccati gains at the neighbouring knots."""
    traj, ctrl = swoop
    rng = np.random.default_rng(25)
    k, f = 7, 0.37
    t = ctrl.t[k] + f * (ctrl.t[k + 1] - ctrl.t[k])
    K0, K1 = riccati_gains(traj, ctrl, [ctrl.t[k], ctrl.t[k + 1]])
    x_d, u_d = quadlib.flat_state(traj(t), P)
    e = rng.normal(scale=[0.05] * 3 + [0.02] * 3 + [0.03] * 6)
    expected = u_d - ((1 - f) * K0 + f * K1) @ e
    np.testing.assert_allclose(ctrl(t, x_d + e), expected, rtol=1e-6)


# -------------------------------------------------------------------------------- yaw across +-pi

EPS = 0.01


def test_tvlqr_yaw_error_is_taken_the_short_way_round():
    """Reference yaw -pi + eps, state yaw pi - eps: the error is -2 eps (as for a state at -pi - eps)."""
    traj = quadlib.minimum_snap([[0.0, 0.0, 3.0], [0.5, 0.2, 3.1]], [0.0, 2.0], yaw=-np.pi + EPS)
    ctrl = tvlqr_tracking(traj, dt=0.5)
    t = 0.8
    x_d, u_d = quadlib.flat_state(traj(t), P)
    assert x_d[3] == pytest.approx(-np.pi + EPS)
    across, direct = x_d.copy(), x_d.copy()
    across[3], direct[3] = np.pi - EPS, -np.pi - EPS
    np.testing.assert_allclose(ctrl(t, across), ctrl(t, direct), rtol=1e-9)
    # and the correction is the small one of -2 eps in yaw: linear in it, not clipped
    np.testing.assert_allclose(ctrl(t, direct) - u_d, -ctrl.gain(t)[:, 3] * (-2 * EPS), rtol=1e-9)


def test_hover_lqr_yaw_error_is_taken_the_short_way_round():
    ctrl = quadlib.lqr_hover()
    x_ref = ctrl.x_ref
    across, direct = x_ref.copy(), x_ref.copy()
    across[3], direct[3] = x_ref[3] + 2 * np.pi - 2 * EPS, x_ref[3] - 2 * EPS
    np.testing.assert_allclose(ctrl.command(0.0, across), ctrl.command(0.0, direct), rtol=1e-12)
    np.testing.assert_allclose(ctrl.command(0.0, direct) - ctrl.u0, -ctrl.K[:, 3] * (-2 * EPS), rtol=1e-9)


def test_geometric_controller_is_periodic_in_yaw():
    """The SE(3) controller works on rotation matrices: a yaw of pi - eps and one of -pi - eps are the
    same attitude, so the same command; against a reference at -pi + eps it corrects by a small torque."""
    traj = quadlib.minimum_snap([[0.0, 0.0, 3.0], [0.5, 0.2, 3.1]], [0.0, 2.0], yaw=-np.pi + EPS)
    ctrl = quadlib.geometric_tracking(traj)
    t = 0.8
    x_d, u_d = quadlib.flat_state(traj(t), P)
    across, direct = x_d.copy(), x_d.copy()
    across[3], direct[3] = np.pi - EPS, -np.pi - EPS
    np.testing.assert_allclose(ctrl(t, across), ctrl(t, direct), rtol=1e-9)
    # the state is 2 eps behind the reference in yaw (short way round): the command turns it towards
    # +yaw, a positive yaw torque sum s_i kM_i u_i (the long way round would turn it the other way)
    def yaw_torque(u):
        return float(np.dot(np.multiply(P.multirotor.rotor_spin, P.kM), u))

    assert yaw_torque(ctrl(t, across)) > yaw_torque(u_d) + 0.5 * abs(yaw_torque(u_d))
