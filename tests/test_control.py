"""quadlib.control: the LQR gain, the Riccati equation, and the nonlinear closed loop."""

import numpy as np
import pytest

import quadlib
from quadlib import PAPER_X0, MotorOffset, bryson_weights, lqr_hover, simulate

import control  # a hard dependency: a broken install must fail here, not skip

from . import reference as ref


def test_gain_equals_the_lqr_gain_in_the_original_units():
    """An independent route: scipy's CARE solver on inputs scaled uniformly (not by u0)."""
    from scipy.linalg import solve_continuous_are

    ctrl = lqr_hover()
    A, B = quadlib.linearize()
    Q, R = bryson_weights()
    s = 1e7  # u = s w: a different scaling from lqr_hover's diag(u0)
    P = solve_continuous_are(A, B * s, Q, R * s**2)
    K = np.linalg.solve(R, B.T @ P)  # the LQR gain of the unscaled problem
    np.testing.assert_allclose(ctrl.K, K, rtol=1e-7, atol=1e-9 * np.abs(K).max())
    np.testing.assert_allclose(ctrl.P, P, rtol=1e-7, atol=1e-9 * np.abs(P).max())


@pytest.mark.parametrize("integral", [False, True])
def test_riccati_residual_vanishes(integral):
    c = lqr_hover(integral=integral)
    A, B, P, Q, R = c.A, c.B, c.P, c.Q, c.R
    residual = A.T @ P + P @ A - P @ B @ np.linalg.solve(R, B.T @ P) + Q
    assert np.abs(residual).max() < 1e-8 * np.abs(Q).max()
    assert np.allclose(P, P.T) and np.linalg.eigvalsh(P).min() > 0


@pytest.mark.parametrize("integral", [False, True])
def test_closed_loop_is_stable_and_well_damped(integral):
    c = lqr_hover(integral=integral)
    # The closed loop rebuilt from finite differences of the independent Newton-Euler reference,
    # not from c.A and c.B (the expression that computed c.poles).
    kw = ref.kwargs_from(c.params)
    x0, u0, h = c.x_ref, c.u0, 1e-6
    f = lambda x, u: ref.state12_rhs(0.0, x, u, **kw)  # noqa: E731
    A = np.column_stack([(f(x0 + h * e, u0) - f(x0 - h * e, u0)) / (2 * h) for e in np.eye(12)])
    B = np.column_stack([(f(x0, u0 + d * e) - f(x0, u0 - d * e)) / (2 * d) for e, d in zip(np.eye(4), 1e-3 * u0)])
    if integral:
        C = np.zeros((4, 12))
        C[np.arange(4), [6, 7, 8, 3]] = 1.0  # integrals of r1, r2, r3 and psi
        A = np.block([[A, np.zeros((12, 4))], [C, np.zeros((4, 4))]])
        B = np.vstack([B, np.zeros((4, 4))])
    poles = np.linalg.eigvals(A - B @ c.K)
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(c.poles), rtol=1e-6, atol=1e-6)
    assert poles.real.max() < 0
    assert (-np.cos(np.angle(poles))).min() > 0.6  # damping ratio of every mode


def test_nonlinear_recovery_from_tilt_and_offset():
    c = lqr_hover()
    x0 = c.x_ref.copy()
    x0[4], x0[5], x0[6] = 0.3, -0.3, 1.0  # 0.3 rad pitch and roll, 1 m off in r1
    res = simulate(x0, c, (0.0, 10.0), t_eval=[10.0])
    err = res.x[-1] - c.x_ref
    assert np.abs(err[6:9]).max() < 1e-3  # 1 mm
    assert np.abs(err[3:6]).max() < 1e-3  # 1 mrad


def test_integral_action_removes_the_motor_2_offset():
    p_only = simulate(PAPER_X0, MotorOffset(lqr_hover()), (0.0, 30.0), t_eval=[30.0])
    with_i = simulate(PAPER_X0, MotorOffset(lqr_hover(integral=True)), (0.0, 30.0), t_eval=[30.0])
    offset_p = np.abs(p_only.x[-1] - PAPER_X0)[[3, 6, 7, 8]].max()
    offset_i = np.abs(with_i.x[-1] - PAPER_X0)[[3, 6, 7, 8]].max()
    assert offset_p > 1e-3  # proportional feedback alone leaves millimetres and milliradians
    assert offset_i < 1e-6
    assert with_i.z.shape == (1, 4)


def test_output_is_clipped_to_the_limits():
    c = lqr_hover(rpm_limits=(1000.0, 6000.0))
    x = c.x_ref.copy()
    x[8] -= 50.0  # far below the reference: the controller asks for full thrust
    assert np.all(c(0.0, x) == 6000.0**2)
    x[8] += 100.0
    assert np.all(c(0.0, x) == 1000.0**2)
    assert np.all(lqr_hover()(0.0, x) >= 0.0)


def test_x_ref_sets_position_and_yaw():
    x_ref = quadlib.hover_state(5.0)
    x_ref[3], x_ref[6] = 0.7, -2.0
    c = lqr_hover(x_ref=x_ref)
    np.testing.assert_allclose(c(0.0, x_ref), c.u0)
    res = simulate(PAPER_X0, c, (0.0, 15.0), t_eval=[15.0])
    np.testing.assert_allclose(res.x[-1], x_ref, atol=1e-3)


def test_batch_output_matches_scalar(rng):
    c = lqr_hover()
    X = c.x_ref + rng.normal(scale=0.1, size=(20, 12))
    np.testing.assert_allclose(c(0.0, X), np.array([c(0.0, x) for x in X]))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(Q=np.eye(11)), "^Q must have shape"),
        (dict(Q=np.triu(np.ones((12, 12)))), "Q must be symmetric"),
        (dict(Q=-np.eye(12)), "positive semi-definite"),
        (dict(R=np.eye(3)), "R must have shape"),
        (dict(R=np.diag([1.0, 1.0, 0.0, 1.0])), "positive definite"),
        (dict(R=np.array([[1.0, 2.0], [3.0, 4.0]])), "R must have shape"),
        (dict(R=np.diag([1.0, -1.0, 1.0, 1.0])), "positive definite"),
        (dict(R=np.array([[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])), "R must be symmetric"),
        (dict(Q=np.full((12, 12), np.nan)), "Q"),
        (dict(integral=True, Q=np.eye(12)), r"Q must have shape \(16, 16\)"),
        (dict(x_ref=np.ones(12)), "hover point"),
        (dict(x_ref=np.zeros(5)), "x_ref"),
        (dict(rpm_limits=(5000.0, 6000.0)), "rpm_limits"),
        (dict(params="paper"), "params"),
        (dict(params={"mass": 2.0}), "unknown fields"),
        (dict(rpm_limits=(1.0, 2.0, 3.0)), "rpm_limits must be a pair"),
        (dict(rpm_limits=6000.0), "rpm_limits must be a pair"),
        (dict(Q=np.zeros((12, 12))), "Q leaves a mode unweighted|no stabilising"),
        (dict(Q=np.diag([1.0] * 3 + [0.0] + [1.0] * 8)), "Q leaves a mode unweighted|no stabilising"),
    ],
)
def test_bad_weights_and_options_raise_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        lqr_hover(**kwargs)


def test_integral_controller_needs_its_state():
    with pytest.raises(ValueError, match="integrator state"):
        lqr_hover(integral=True)(0.0, PAPER_X0)


def test_yaw_error_is_taken_the_short_way_round():
    x_ref = quadlib.hover_state()
    x_ref[3] = np.pi - 0.05
    c = lqr_hover(x_ref=x_ref)
    x = x_ref.copy()
    x[3] = -np.pi + 0.05  # 0.1 rad away across +-pi
    res = simulate(x, c, (0.0, 15.0))
    turned = np.abs(np.diff(np.unwrap(res.psi))).sum()
    assert turned < 0.2
    x[3] = x_ref[3] + 2 * np.pi  # the same attitude
    np.testing.assert_allclose(c(0.0, x), c.u0, rtol=1e-12)


def test_motor_offset_with_a_plain_function_and_clipping():
    u0 = quadlib.hover_input()
    shifted = MotorOffset(lambda t, x: u0, (0.0, 10.0, 0.0, -1e5))
    out = shifted(0.0, PAPER_X0)
    np.testing.assert_allclose(out[:3], (np.sqrt(u0[:3]) + [0.0, 10.0, 0.0]) ** 2)
    assert out[3] == 0.0  # a motor cannot turn backwards
    res = simulate(PAPER_X0, shifted, (0.0, 0.1), rtol=1e-12, atol=1e-12)
    constant = simulate(PAPER_X0, out, (0.0, 0.1), rtol=1e-12, atol=1e-12)  # the offset input is constant here
    assert res.status == 0 and res.t[-1] == 0.1
    np.testing.assert_allclose(res.x[-1], constant.x[-1], rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="speed_offset must hold one rotor speed offset"):
        MotorOffset(lambda t, x: u0, (0.0, 10.0))
    with pytest.raises(ValueError, match="controller must be"):
        MotorOffset(3.0)


def test_settling_time_of_an_exponential_and_bad_input():
    t = np.linspace(0.0, 10.0, 100001)
    assert quadlib.settling_time(t, 3.0 * np.exp(-2.0 * t)) == pytest.approx(np.log(50.0) / 2.0, abs=2e-4)
    step_down = np.where(t < 1.0, 1.0, 0.0)
    assert quadlib.settling_time(t, step_down) == pytest.approx(1.0, abs=1e-4)
    assert quadlib.settling_time(t, np.ones_like(t)) == np.inf  # never decays
    assert quadlib.settling_time(t, 1.0 + t) == np.inf
    with pytest.raises(ValueError, match="error\\[0\\]"):
        quadlib.settling_time(t, t)
    with pytest.raises(ValueError, match="^band"):
        quadlib.settling_time(t, np.exp(-t), band=2.0)
    with pytest.raises(ValueError, match="same length"):
        quadlib.settling_time(t, np.exp(-t[:10]))


def test_identity_weights_work_and_equal_the_plain_lqr():
    """Q = I, R = I: control.lqr(A, B, I, I) solves it unscaled; lqr_hover must give the same gain."""
    A, B = quadlib.linearize()
    K_plain, P_plain, _ = control.lqr(A, B, np.eye(12), np.eye(4))
    c = lqr_hover(Q=np.eye(12), R=np.eye(4))
    np.testing.assert_allclose(c.K, K_plain, rtol=1e-6, atol=1e-9 * np.abs(K_plain).max())
    np.testing.assert_allclose(c.P, P_plain, rtol=1e-6, atol=1e-9 * np.abs(P_plain).max())
    assert c.poles.real.max() < 0


@pytest.mark.parametrize("r_scale", [1e-16, 1e-14, 1e-10, 1.0, 1e4])
def test_gain_satisfies_the_riccati_equation_over_many_input_weights(r_scale):
    c = lqr_hover(Q=np.eye(12), R=r_scale * np.eye(4))
    A, B, P, Q, R = c.A, c.B, c.P, c.Q, c.R
    residual = A.T @ P + P @ A - P @ B @ np.linalg.solve(R, B.T @ P) + Q
    assert np.abs(residual).max() < 1e-6 * max(1.0, np.abs(A.T @ P).max())
    np.testing.assert_allclose(c.K, np.linalg.solve(R, B.T @ P), rtol=1e-6, atol=1e-9 * np.abs(c.K).max())


def test_linearize_scaled_makes_the_plain_call_work():
    A, Bv, D = quadlib.linearize_scaled()
    A0, B0 = quadlib.linearize()
    np.testing.assert_array_equal(A, A0)
    np.testing.assert_allclose(Bv, B0 * quadlib.hover_input()[None, :])  # column j scaled by u0_j
    Q, R = bryson_weights()
    K_v, _, _ = control.lqr(A, Bv, Q, D @ R @ D)
    K = lqr_hover().K
    assert np.abs(D @ K_v - K).max() < 1e-9 * np.abs(K).max()
    with pytest.raises(ValueError, match="^u0 must be"):
        quadlib.linearize_scaled(u0=np.zeros(4))


@pytest.mark.parametrize(
    "weights, states",
    [(np.diag([1.0] * 3 + [0.0] + [1.0] * 8), "psi"), (np.diag([1.0] * 6 + [0.0, 0.0] + [1.0] * 4), "r1, r2")],
)
def test_no_stabilising_lqr_names_the_unweighted_states(weights, states):
    with pytest.raises(ValueError, match=rf"in the states {states}, is not weighted in Q"):
        lqr_hover(Q=weights)


def test_weights_passed_as_params_get_lqr_hovers_hint():
    with pytest.raises(ValueError, match=r"lqr_hover takes params first") as info:
        lqr_hover(np.eye(12), np.eye(4))
    assert "linearize" not in str(info.value)


def overshoot(ctrl, step, t_end=30.0):
    """Largest overshoot of r3 past x_ref, as a fraction of a climb of ``step`` metres to it."""
    x0 = ctrl.x_ref.copy()
    x0[8] -= step
    res = simulate(x0, ctrl, (0.0, t_end), t_eval=np.linspace(0.0, t_end, 3001), rtol=1e-8, atol=1e-8)
    return float((res.r[:, 2] - ctrl.x_ref[8]).max() / step)


def test_anti_windup_removes_the_overshoot_of_a_saturated_climb():
    """A 2.2 m climb with motors limited to 3000-5200 rpm: the thrust saturates for seconds."""
    plain = lqr_hover(integral=True, rpm_limits=(3000.0, 5200.0), anti_windup=False)
    guarded = lqr_hover(integral=True, rpm_limits=(3000.0, 5200.0))
    unlimited = lqr_hover(integral=True)
    assert overshoot(plain, 2.2) > 1.3 * overshoot(unlimited, 2.2)  # the wound-up integrators overshoot
    assert overshoot(guarded, 2.2) < 0.05
    assert guarded.tracking_time == pytest.approx(1.0 / -guarded.poles.real.min())


def test_anti_windup_is_inactive_while_nothing_saturates(rng):
    c = lqr_hover(integral=True)
    x = c.x_ref + rng.normal(scale=0.05, size=12)
    z = rng.normal(scale=0.05, size=4)
    assert np.all((c.command(0.0, x, z) > c.u_min) & (c.command(0.0, x, z) < c.u_max))
    np.testing.assert_allclose(c.update(0.0, x, z), (x - c.x_ref)[[6, 7, 8, 3]], rtol=0, atol=1e-15)
    # saturated: the correction drives the unclipped command back towards the limit
    lim = lqr_hover(integral=True, rpm_limits=(3000.0, 5200.0))
    x = lim.x_ref.copy()
    x[8] -= 5.0
    z = np.zeros(4)
    u = lim.command(0.0, x, z)
    excess = np.clip(u, lim.u_min, lim.u_max) - u
    dz = lim.update(0.0, x, z) - (x - lim.x_ref)[[6, 7, 8, 3]]
    du = -lim.K[:, 12:] @ dz  # the command's rate from the correction
    np.testing.assert_allclose(du, excess / lim.tracking_time, rtol=1e-9)
    with pytest.raises(ValueError, match="anti_windup"):
        lqr_hover(integral=True, anti_windup=-1.0)


def test_wrong_callback_signature_and_bad_method_say_what_is_expected():
    with pytest.raises(ValueError, match=r"u must be callable as u\(t, x\)"):
        simulate(PAPER_X0, lambda x: quadlib.hover_input(), (0.0, 1.0))

    class Half:
        n_states = 2

        def output(self, t, x):
            return quadlib.hover_input()

        def update(self, t, x, z):
            return np.zeros(2)

    with pytest.raises(ValueError, match=r"u.output must be callable as output\(t, x, z\)"):
        simulate(PAPER_X0, Half(), (0.0, 1.0))
    with pytest.raises(ValueError, match=r"^method must be one of 'RK45'.*OdeSolver subclass, got 'rk45'"):
        simulate(PAPER_X0, quadlib.hover_input(), (0.0, 1.0), method="rk45")
    res = simulate(PAPER_X0, quadlib.hover_input(), (0.0, 0.1), method="DOP853")
    assert res.status == 0
