"""The cascaded PID: it holds three vehicles, its loops keep their margins, its sampling is a true
zero-order hold at three rates, its anti-windup works, and its mixer solves the prioritised
allocation that an independent linear programme states."""

import numpy as np
import pytest

import quadlib
from quadlib import CRAZYFLIE_PARAMS, HEXA_PARAMS, PAPER_PARAMS, CascadedPID, Mixer, simulate, simulate_batch

control = pytest.importorskip("control")

VEHICLES = {"paper": PAPER_PARAMS, "crazyflie": CRAZYFLIE_PARAMS, "hexa": HEXA_PARAMS}


@pytest.fixture(scope="module")
def controllers():
    return {name: CascadedPID(p) for name, p in VEHICLES.items()}


@pytest.mark.parametrize("name", list(VEHICLES))
def test_default_design_holds_from_tilt_and_offset(controllers, name):
    """From 20 degrees of roll and 1 m off in x, back to within 1 cm of the hover point after 5 s."""
    p = VEHICLES[name]
    ctrl = CascadedPID(p, rate_gains=controllers[name].gains["rate"], attitude_gains=controllers[name].gains["attitude"],
                       velocity_gains=controllers[name].gains["velocity"],
                       position_gains=controllers[name].gains["position"])
    x0 = ctrl.x_ref.copy()
    x0[5] = np.radians(20.0)
    x0[6] += 1.0
    res = simulate(x0, ctrl, (0.0, 5.0), p, sample_time=1 / ctrl.rates[0], rtol=1e-6, atol=1e-8)
    assert np.abs(res.r[-1] - ctrl.x_ref[6:9]).max() < 0.01
    assert np.abs(res.angles[-1, 1:]).max() < np.radians(0.5)


@pytest.mark.parametrize("name", list(VEHICLES))
def test_each_loop_keeps_45_degrees_of_phase_margin_at_its_crossover(controllers, name):
    from quadlib.pid_design import DEFAULT_CROSSOVERS

    loops = controllers[name].loops()
    assert len(loops) == 12
    for (loop, axis), L in loops.items():
        gm, pm, wg, wp = control.margin(L)
        assert pm >= 45.0, (loop, axis, pm)
        assert gm > 2.0, (loop, axis, gm)  # more than 6 dB
        assert wp == pytest.approx(DEFAULT_CROSSOVERS[loop][axis], rel=1e-6)
        # the closed loop is stable: every pole of L/(1+L) in the open left half-plane
        assert control.poles(control.feedback(L, 1)).real.max() < 0


def test_hold_lag_is_half_a_period():
    """The phase the design's hold model takes at w is w T / 2, checked on the rate loop."""
    ctrl = CascadedPID(PAPER_PARAMS)
    with_hold, without = ctrl.loops()[("rate", 0)], ctrl.loops(hold=False)[("rate", 0)]
    w, T = 30.0, 1 / ctrl.rates[0]
    lag = np.angle(complex(without(1j * w))) - np.angle(complex(with_hold(1j * w)))
    assert lag == pytest.approx(w * T / 2, rel=1e-6)


def _zoh_loop(ctrl, x0, params, T, n):
    """An independent sampled-data loop: the controller read at t_k, its output held over [t_k, t_k+1)."""
    x, xs, held = np.array(x0, dtype=float), [np.array(x0, dtype=float)], []
    for k in range(n):
        u = ctrl(k * T, x)
        held.append(ctrl.setpoints)
        x = simulate(x, u, (k * T, (k + 1) * T), params, rtol=1e-10, atol=1e-10).x[-1]
        xs.append(x)
    return np.array(xs), held


def test_sampled_controller_is_a_zero_order_hold_at_three_rates():
    p = PAPER_PARAMS
    gains = CascadedPID(p).gains
    make = lambda: CascadedPID(p, **{f"{k}_gains": g for k, g in gains.items()})  # noqa: E731
    x0 = make().x_ref.copy()
    x0[4], x0[6], x0[0] = np.radians(15.0), 0.5, 0.3
    T, n = 1 / 500.0, 60
    ref, held = _zoh_loop(make(), x0, p, T, n)
    # the loops run at their own rates: the acceleration set point (50 Hz) changes only every
    # tenth sample, the rate set point (250 Hz) only every second
    for name, every in (("a_sp", 10), ("Omega_sp", 2)):
        for k in range(1, n):
            changed = not np.array_equal(held[k][name], held[k - 1][name])
            assert changed == (k % every == 0), (name, k)
    t_eval = T * np.arange(n + 1)
    res = simulate(x0, make(), (0.0, n * T), p, sample_time=T, t_eval=t_eval, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(res.x, ref, rtol=0, atol=1e-8)
    # the fixed-step batch integrator: RK4 takes its last stage at the next sample instant, where
    # the hold has switched already, an O(h) error: a quarter of the step, a quarter of the error
    err = []
    for sub in (1, 4):
        batch = simulate_batch(np.stack([x0, x0]), make(), (0.0, n * T), p, dt=T / sub, save_every=sub)
        np.testing.assert_array_equal(batch.x[:, 0], batch.x[:, 1])
        err.append(np.abs(batch.x[:, 0] - ref).max())
    assert err[1] < 0.02 and 3.0 < err[0] / err[1] < 5.0
    # an adaptive solver whose trial steps go back in time: the state rolls back with them, and
    # the result is close to the hold (the samples fall at the first stage after each instant)
    rm = quadlib.simulate_rotation_matrix(x0, make(), (0.0, n * T), p, t_eval=t_eval, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(rm.x[:, 3:12], ref[:, 3:12], rtol=0, atol=1e-2)
    np.testing.assert_allclose(rm.x[:, 6:9], ref[:, 6:9], rtol=0, atol=1e-3)


def _first_sample(ctrl, x):
    """The cascade's first output, computed here from the equations of the docstring."""
    p = quadlib.as_multirotor(ctrl.params)
    g = ctrl.gains
    v_sp = np.array(g["position"].kp) * (ctrl.x_ref[6:9] - x[6:9])
    a = np.array(g["velocity"].kp) * (v_sp - x[9:12])
    a_des = a + [0, 0, p.g]
    psi = ctrl.x_ref[3]
    b3 = a_des / np.linalg.norm(a_des)
    b2 = np.cross(b3, [np.cos(psi), np.sin(psi), 0])
    b2 /= np.linalg.norm(b2)
    R_d = np.column_stack([np.cross(b2, b3), b2, b3])
    R = quadlib.rotation_matrix(*x[3:6])
    from scipy.spatial.transform import Rotation

    rotvec = Rotation.from_matrix(R.T @ R_d).as_rotvec()
    angle = np.linalg.norm(rotvec)
    e_R = 2 * np.sin(angle / 2) * rotvec / angle
    Omega = quadlib.body_rates(x)
    tau = np.array(g["rate"].kp) * (np.array(g["attitude"].kp) * e_R - Omega)
    thrust = p.m * a_des @ R[:, 2]
    return np.linalg.pinv(quadlib.thrust_torque_matrix(ctrl.params)) @ np.r_[thrust, tau]


def test_first_sample_follows_the_stated_equations():
    ctrl = CascadedPID(PAPER_PARAMS)
    x = ctrl.x_ref.copy()
    x[3:6] = np.radians([2.0, -3.0, 2.5])
    x[6:9] += [0.1, -0.05, 0.08]
    x[0:3] = [0.01, -0.02, 0.015]
    expected = _first_sample(ctrl, x)
    assert expected.min() > 0  # inside the limits: the mixer is the plain inverse here
    np.testing.assert_allclose(ctrl(0.0, x), expected, rtol=1e-9)


def test_anti_windup_keeps_a_saturated_climb_from_overshooting():
    """A 2 m climb with the rotors limited to 115 % of hover speed: the thrust saturates for about a second."""
    p = PAPER_PARAMS
    w0 = float(np.sqrt(quadlib.hover_input(p))[0])
    limits = (0.5 * w0, 1.15 * w0)
    gains = CascadedPID(p).gains
    overshoot = {}
    for aw in (True, False):
        ctrl = CascadedPID(p, speed_limits=limits, anti_windup=aw, **{f"{k}_gains": g for k, g in gains.items()})
        x0 = ctrl.x_ref.copy()
        x0[8] -= 2.0
        res = simulate(x0, ctrl, (0.0, 4.0), p, sample_time=1 / ctrl.rates[0], rtol=1e-6, atol=1e-8)
        u = np.array([ctrl.mixer(np.r_[ctrl.mixer.thrust_range[1], 0, 0, 0])])
        assert np.allclose(u, limits[1] ** 2)  # the limit does bind: full thrust is every rotor at its top
        overshoot[aw] = (res.r[:, 2].max() - ctrl.x_ref[8]) / 2.0
    assert overshoot[True] < 0.10
    assert overshoot[False] > overshoot[True] + 0.02  # without it the integrator winds up and overshoots


def _prioritised_lp(M, w, lo, hi):
    """The prioritised allocation stated as three small linear programmes (scipy's HiGHS)."""
    from scipy.optimize import linprog

    P = np.linalg.pinv(M)
    d = P[:, 0]
    n = M.shape[1]
    # 1: the thrust nearest to T that fits the box with no torque
    t_lo = linprog(1, A_ub=np.r_[-d, d][:, None], b_ub=np.r_[-lo * np.ones(n), hi * np.ones(n)], bounds=[(None, None)]).x[0]
    t_hi = -linprog(-1, A_ub=np.r_[-d, d][:, None], b_ub=np.r_[-lo * np.ones(n), hi * np.ones(n)], bounds=[(None, None)]).fun
    u = np.clip(w[0], t_lo, t_hi) * d
    # 2 and 3: the largest share of roll/pitch, then of yaw, that fits
    for dirn in (P[:, 1:3] @ w[1:3], P[:, 3] * w[3]):
        res = linprog(-1, A_ub=np.r_[dirn, -dirn][:, None], b_ub=np.r_[hi - u, u - lo], bounds=[(0, 1)])
        u = u + res.x[0] * dirn
    return u


@pytest.mark.parametrize("name", ["paper", "hexa"])
def test_mixer_solves_the_prioritised_allocation(name):
    p = VEHICLES[name]
    w0 = float(np.sqrt(quadlib.hover_input(p))[0])
    mixer = Mixer(p, speed_limits=(0.3 * w0, 1.3 * w0))
    M = quadlib.thrust_torque_matrix(p)
    mg = quadlib.as_multirotor(p).m * quadlib.as_multirotor(p).g
    rng = np.random.default_rng(23)
    tau_scale = np.abs(M[1:] @ np.full(M.shape[1], w0**2 * 0.3)).max() + np.abs(M[1:]).max() * w0**2 * 0.3
    saturated = 0
    for _ in range(40):
        w = np.r_[mg * rng.uniform(0.3, 1.8), rng.normal(0, 1, 3) * tau_scale * rng.uniform(0.05, 1.5)]
        u = mixer(w)
        np.testing.assert_allclose(u, _prioritised_lp(M, w, mixer.u_min, mixer.u_max), rtol=1e-6,
                                   atol=1e-7 * mixer.u_max)
        assert mixer.u_min * (1 - 1e-12) <= u.min() and u.max() <= mixer.u_max * (1 + 1e-12)
        plain = np.linalg.lstsq(M, w, rcond=None)[0]
        if mixer.u_min <= plain.min() and plain.max() <= mixer.u_max:  # nothing saturates: the closed form
            np.testing.assert_allclose(u, plain, rtol=1e-9)
            np.testing.assert_allclose(M @ u, w, rtol=1e-9, atol=1e-12 * mg)
        else:
            saturated += 1
    assert saturated >= 10  # the draw exercises the limits


def test_yaw_is_given_up_before_roll():
    p = PAPER_PARAMS
    w0 = float(np.sqrt(quadlib.hover_input(p))[0])
    mixer = Mixer(p, speed_limits=(0.5 * w0, 1.2 * w0))
    M = quadlib.thrust_torque_matrix(p)
    mg = PAPER_PARAMS.m * PAPER_PARAMS.g
    roll = 0.5 * np.abs(M[1]).max() * w0**2  # within reach alone (a quarter of hover on two rotors)
    yaw = 2.0 * np.abs(M[3]).max() * (1.2 * w0) ** 2  # far out of reach
    got = M @ mixer(np.r_[mg, roll, 0.0, yaw])
    assert got[0] == pytest.approx(mg) and got[1] == pytest.approx(roll)
    assert 0 <= got[3] < yaw


def test_bad_input():
    with pytest.raises(ValueError, match="rates"):
        CascadedPID(PAPER_PARAMS, rates=(500.0, 300.0, 50.0))
    with pytest.raises(ValueError, match="speed_limits"):
        Mixer(PAPER_PARAMS, speed_limits=(5000.0, 6000.0))
    with pytest.raises(ValueError, match="x_ref"):
        x = quadlib.hover_state()
        x[4] = 0.1
        CascadedPID(PAPER_PARAMS, x_ref=x)
