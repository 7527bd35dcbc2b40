"""One vehicle everywhere (issue 21): QuadParams is a MultirotorParams, converted once per public call;
controllers carry their vehicle and the simulators fly it; rotor limits act in the plant, and every
result reports saturation."""

import sys
import warnings
from dataclasses import replace

import numpy as np
import pytest

import quadlib
from quadlib import (
    CRAZYFLIE_PARAMS,
    HEXA_PARAMS,
    PAPER_PARAMS,
    PAPER_X0,
    MotorOffset,
    MultirotorParams,
    UnitWarning,
    hover_input,
    hover_state,
    lqr_hover,
    simulate,
    simulate_batch,
    simulate_rotation_matrix,
    state_derivative,
)

from . import reference_effects as refx


def _caught(f):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        out = f()
    return out, [x for x in w if issubclass(x.category, UnitWarning)]


# ------------------------------------------------------------------------------- one vehicle type

def test_quadparams_is_the_plus_multirotor_without_conversion():
    p = PAPER_PARAMS
    assert isinstance(p, MultirotorParams)
    assert quadlib.as_multirotor(p) is p
    plus = quadlib.plus_frame(p.L, p.kF, p.kM, p.m, (p.I11, p.I22, p.I33), g=p.g)
    assert p.same_vehicle(plus) and plus.same_vehicle(p)
    assert not p.same_vehicle(HEXA_PARAMS)
    # what the generated kernels take is the plus frame's, entry by entry
    np.testing.assert_array_equal(p._allocation, plus._allocation)
    assert p._rigid == plus._rigid


def _count_conversions(monkeypatch):
    """Wrap as_multirotor in every quadlib module that holds it; return the call counter."""
    calls = []
    original = quadlib.params.as_multirotor

    def counted(*args, **kwargs):
        calls.append(args[0] if args else kwargs.get("params"))
        return original(*args, **kwargs)

    for name, mod in list(sys.modules.items()):
        if (name == "quadlib" or name.startswith("quadlib.")) and getattr(mod, "as_multirotor", None) is original:
            monkeypatch.setattr(mod, "as_multirotor", counted)
    # the old name too, where it is the same function
    for name, mod in list(sys.modules.items()):
        if (name == "quadlib" or name.startswith("quadlib.")) and getattr(mod, "as_params", None) is original:
            monkeypatch.setattr(mod, "as_params", counted)
    return calls


@pytest.mark.parametrize("params", [None, PAPER_PARAMS, {"m": 1.7}], ids=["default", "vehicle", "mapping"])
def test_simulate_converts_the_vehicle_once(monkeypatch, params):
    ctrl = lqr_hover()
    x0 = ctrl.x_ref.copy()
    x0[5] = 0.1
    calls = _count_conversions(monkeypatch)
    res = simulate(x0, ctrl, (0.0, 0.5), params)
    assert len(calls) == 1
    assert res.params.m == (1.7 if isinstance(params, dict) else PAPER_PARAMS.m)


def test_the_other_simulators_convert_once(monkeypatch):
    calls = _count_conversions(monkeypatch)
    simulate_rotation_matrix(PAPER_X0, hover_input(), (0.0, 0.2), {"m": 1.7})
    assert len(calls) == 1
    calls.clear()
    simulate_batch(np.tile(PAPER_X0, (2, 1)), hover_input(), (0.0, 0.01), {"m": 1.7})
    assert len(calls) == 1


def test_unit_warnings_fire_for_every_vehicle():
    cf = CRAZYFLIE_PARAMS
    # positions in millimetres
    _, w = _caught(lambda: replace(cf, rotor_positions=np.asarray(cf.rotor_positions) * 1000))
    assert len(w) == 1 and "millimetres" in str(w[0].message)
    # a mass in grams
    _, w = _caught(lambda: replace(cf, m=cf.m * 1000))
    assert len(w) == 1 and "grams" in str(w[0].message)
    # an inertia in g cm^2 (1 kg m^2 = 1e7 g cm^2)
    _, w = _caught(lambda: replace(cf, inertia=np.asarray(cf.inertia) * 1e7))
    assert len(w) == 1 and "g cm^2" in str(w[0].message)
    # the presets and the paper's vehicle are plausible
    for p in (cf, HEXA_PARAMS, PAPER_PARAMS.multirotor, quadlib.without_rotor(HEXA_PARAMS, 0)):
        _, w = _caught(lambda p=p: replace(p))
        assert w == [], p
    # a QuadParams still names its arm L
    _, w = _caught(lambda: replace(PAPER_PARAMS, L=365.0))
    assert len(w) == 1 and "L = 365" in str(w[0].message)


def test_a_mapping_may_set_any_field():
    p = quadlib.as_multirotor({"tau_m": 0.05, "m": 2.0})
    assert p.tau_m == 0.05 and p.m == 2.0 and p.nx == 16
    lim = quadlib.as_multirotor({"speed_limits": (1000.0, 6000.0)})
    assert lim.speed_limits == (1000.0, 6000.0)
    with pytest.raises(ValueError, match="unknown fields"):
        quadlib.as_multirotor({"tau": 0.05})
    # as python-control passes it: the update function gets the dict
    dx = state_derivative(0.0, hover_state(params=p), hover_input(p), {"tau_m": 0.05, "m": 2.0})
    np.testing.assert_allclose(dx, 0.0, atol=1e-9)


# ------------------------------------------------------------------- controllers carry their vehicle

def test_the_crazyflie_gain_flies_the_crazyflie():
    ctrl = lqr_hover(CRAZYFLIE_PARAMS, x_ref=hover_state(1.0))
    assert ctrl.params is CRAZYFLIE_PARAMS
    x0 = hover_state(1.0)
    x0[6] = 0.1  # 10 cm off
    res = simulate(x0, ctrl, (0.0, 3.0))
    assert res.params is CRAZYFLIE_PARAMS and not res.vehicle_mismatch
    assert np.abs(res.r[-1] - [0.0, 0.0, 1.0]).max() < 2e-3
    # an explicit, different vehicle is flown, and the result shows both
    study = simulate(x0, ctrl, (0.0, 1.0), PAPER_PARAMS)
    assert study.params is PAPER_PARAMS and study.controller_params is CRAZYFLIE_PARAMS and study.vehicle_mismatch
    assert study.r[-1, 2] < 0.0  # the Crazyflie's hover input cannot lift the paper's 1.656 kg
    rm = simulate_rotation_matrix(x0[:12], ctrl, (0.0, 3.0))
    assert rm.params is CRAZYFLIE_PARAMS and np.abs(rm.r[-1] - [0.0, 0.0, 1.0]).max() < 2e-3
    batch = simulate_batch(np.tile(x0, (2, 1)), ctrl, (0.0, 3.0), dt=1e-3)
    assert batch.params is CRAZYFLIE_PARAMS and np.abs(batch.x[-1, :, 6:9] - [0.0, 0.0, 1.0]).max() < 2e-3


def test_motor_offset_is_sized_by_the_vehicle():
    ctrl = lqr_hover(HEXA_PARAMS, integral=True)
    off = MotorOffset(ctrl)
    assert off.params is HEXA_PARAMS and len(off.speed_offset) == 6 and off.rpm_offset == off.speed_offset
    x0 = ctrl.x_ref
    res = simulate(x0, off, (0.0, 20.0))
    assert res.params is HEXA_PARAMS
    assert np.abs(res.r[-1] - x0[6:9]).max() < 1e-3  # the integrators remove the offset's drift
    with pytest.raises(ValueError, match=r"shape \(6,\)"):
        MotorOffset(ctrl, (0.0, 10.0, 0.0, 0.0))


def test_limits_and_offsets_are_in_the_vehicle_unit():
    u0 = hover_input(CRAZYFLIE_PARAMS)
    w0 = float(np.sqrt(u0).mean())  # rad/s
    ctrl = lqr_hover(CRAZYFLIE_PARAMS, speed_limits=(0.5 * w0, 1.5 * w0))
    assert ctrl.u_max == pytest.approx((1.5 * w0) ** 2) and ctrl.u_min == pytest.approx((0.5 * w0) ** 2)
    old = lqr_hover(CRAZYFLIE_PARAMS, rpm_limits=(0.5 * w0, 1.5 * w0))
    assert old.u_max == ctrl.u_max
    with pytest.raises(ValueError, match=r"rad/s"):
        lqr_hover(CRAZYFLIE_PARAMS, speed_limits=(2 * w0, 3 * w0))
    # the vehicle's own limits are the controller's default
    limited = replace(CRAZYFLIE_PARAMS, speed_limits=(0.5 * w0, 1.5 * w0))
    assert lqr_hover(limited).u_max == pytest.approx((1.5 * w0) ** 2)


# ------------------------------------------------------------------------- rotor limits in the plant

def _limited(p, lo_frac, hi_frac):
    w0 = float(np.sqrt(hover_input(p)).mean())
    return replace(p.multirotor, speed_limits=(lo_frac * w0, hi_frac * w0))


@pytest.mark.parametrize("lag", [0.0, 0.03])
def test_the_plant_clips_commands_like_an_independent_clipped_model(lag):
    p = replace(_limited(HEXA_PARAMS, 0.6, 1.2), tau_m=lag)
    lo, hi = p.u_limits
    veh = refx.vehicle_from(p)
    rng = np.random.default_rng(21)
    u0 = hover_input(p)
    for _ in range(5):
        x = hover_state(params=p)
        x[:12] += rng.normal(0.0, 0.1, 12)
        u = u0 * rng.uniform(-0.2, 2.0, p.n)  # below zero, inside and above the limits
        expected = refx.state_rhs(0.0, x, np.clip(u, lo, hi), veh)
        np.testing.assert_allclose(state_derivative(0.0, x, u, p), expected, rtol=1e-9, atol=1e-9)


def test_motor_lag_keeps_the_rotor_speeds_within_the_limits():
    p = replace(_limited(PAPER_PARAMS, 0.8, 1.1), tau_m=0.05)
    w_lo, w_hi = p.speed_limits
    x0 = hover_state(params=p)

    def bang(t, x):  # far beyond both limits, switching
        return hover_input(p) * (4.0 if int(t / 0.2) % 2 == 0 else 0.0) + 1.0

    res = simulate(x0, bang, (0.0, 0.6), p, rtol=1e-8, atol=1e-8)
    assert res.omega.min() >= w_lo * (1 - 1e-6) and res.omega.max() <= w_hi * (1 + 1e-6)
    assert res.omega.max() > w_hi * 0.99 and res.omega.min() < w_lo * 1.01  # and it reaches them
    sat = res.saturation
    assert sat.fraction.shape == (4,) and (sat.fraction > 0.99).all()  # always commanded past a limit
    np.testing.assert_allclose(sat.first_time, 0.0)


def test_a_constant_command_beyond_the_limit_saturates_for_the_whole_flight():
    p = _limited(PAPER_PARAMS, 0.5, 1.02)
    u = hover_input(p) * np.array([1.0, 1.5, 1.0, 1.0])  # rotor 2 asked for 22 % more speed
    res = simulate(PAPER_X0, u, (0.0, 1.0), p)
    np.testing.assert_array_equal(res.saturation.fraction, [0.0, 1.0, 0.0, 0.0])
    np.testing.assert_array_equal(np.isnan(res.saturation.first_time), [True, False, True, True])
    clipped = simulate(PAPER_X0, np.clip(u, *p.u_limits), (0.0, 1.0), p)
    np.testing.assert_allclose(res.x[-1], clipped.x[-1], rtol=0, atol=1e-12)
    unlimited = simulate(PAPER_X0, u, (0.0, 1.0), replace(p, speed_limits=None))
    assert not np.allclose(unlimited.x[-1], res.x[-1], atol=1e-3)


def test_a_flip_beyond_the_rotor_limit_no_longer_flies_perfectly():
    flip = quadlib.flip_trajectory([0.0, 0.0, 3.0], duration=1.0, min_thrust=0.5, t_start=0.5)
    grid = np.linspace(0.0, 2.0, 401)
    speeds = np.sqrt(np.array([quadlib.flat_state(flip(t))[1] for t in grid
                               if abs(np.cos(quadlib.flat_state(flip(t))[0][4])) > 0.05]).clip(0))
    peak = float(speeds.max())
    free = quadlib.geometric_tracking(flip)
    limited = replace(PAPER_PARAMS.multirotor, speed_limits=(0.0, 0.9 * peak))
    ctrl = quadlib.geometric_tracking(flip, limited)
    assert ctrl.params is limited
    ideal = simulate_rotation_matrix(PAPER_X0, free, (0.0, 2.0))
    real = simulate_rotation_matrix(PAPER_X0, ctrl, (0.0, 2.0))
    assert ideal.saturation.fraction.max() < 0.05  # the unlimited vehicle only touches zero briefly, if at all
    err_ideal = np.abs(ideal.r[-1] - flip(2.0).r).max()
    err_real = np.abs(real.r[-1] - flip(2.0).r).max()
    assert err_ideal < 0.02 and err_real > 5 * err_ideal
    sat = real.saturation
    assert sat.any and np.nanmin(sat.first_time) > 0.5  # not before the flip starts
    assert real.params is limited


def test_batch_members_agree_with_simulate_under_limits():
    p = _limited(PAPER_PARAMS, 0.9, 1.05)
    ctrl = lqr_hover(p)
    X0 = np.tile(ctrl.x_ref, (2, 1))
    X0[:, 5] = [0.3, 0.0]
    res = simulate_batch(X0, ctrl, (0.0, 2.0), dt=1e-3)
    one = simulate(X0[0], ctrl, (0.0, 2.0), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(res.x[-1, 0], one.x[-1], atol=1e-5)
    assert res.saturation.fraction.shape == (2, 4)
    assert (res.saturation.fraction[0] > 0).any() and (res.saturation.fraction[1] == 0).all()
    # the first saturation time agrees with simulate's to a step
    np.testing.assert_allclose(np.nan_to_num(res.saturation.first_time[0], nan=-1),
                               np.nan_to_num(one.saturation.first_time, nan=-1), atol=2e-3)


def test_crazyflie_limits_come_from_foersters_speed_map():
    lo, hi = CRAZYFLIE_PARAMS.speed_limits
    # omega = 0.04076521 c + 380.8359 rad/s (Foerster 2015) at the full 16-bit command c = 65535
    assert hi == pytest.approx(0.04076521 * 65535 + 380.8359)
    assert lo == 0.0
    w0 = np.sqrt(hover_input(CRAZYFLIE_PARAMS))
    assert (lo < w0).all() and (w0 < hi).all()


# ------------------------------------------------------------------------------ the smaller bugs

def test_lqr_hover_on_a_vehicle_that_hovers_with_a_rotor_stopped():
    broken = quadlib.without_rotor(quadlib.hexa_frame(0.365, 1.79e-7, 4.38e-9, 2.3, (0.045, 0.045, 0.085)), 0)
    u0 = hover_input(broken)
    assert u0.min() < 1e-6 * u0.max()  # one remaining rotor must stop
    with pytest.raises(ValueError, match="no hover with a positive input on every rotor") as err:
        lqr_hover(broken)
    assert "R must be positive definite" not in str(err.value) and "pass your own weights" in str(err.value)
    Q, _ = quadlib.bryson_weights()
    R = np.eye(5) * 1e-14  # [1/rpm^4]
    ctrl = lqr_hover(broken, Q, R)
    assert ctrl.params is broken and ctrl.K.shape == (5, 12)


def test_hover_input_says_a_quad_without_a_rotor_cannot_hover_level():
    with pytest.raises(ValueError, match="cannot hover level") as err:
        hover_input(quadlib.without_rotor(PAPER_PARAMS, 0))
    assert "check rotor_spin and rotor_axes" not in str(err.value)


def test_state_derivative_without_t_says_so():
    x, u = hover_state(), hover_input()
    with pytest.raises(TypeError, match="time left out"):
        state_derivative(x, u)
    with pytest.raises(TypeError, match="time left out"):
        state_derivative(x, u, PAPER_PARAMS)
    np.testing.assert_allclose(state_derivative(np.float64(0.0), x, u), 0.0, atol=1e-12)


def test_tvlqr_reports_an_infeasible_input_where_it_first_occurs():
    def traj(t):  # a yaw acceleration beyond the rotors' reaction moments for the first 0.3 s, then hover
        zero = [0.0, 0.0, 0.0]
        return quadlib.FlatSample(r=[0.0, 0.0, 3.0], v=zero, a=zero, j=zero, s=zero, psi=0.0, dpsi=0.0,
                                  ddpsi=200.0 if t < 0.3 else 0.0)

    assert quadlib.flat_state(traj(0.0))[1].min() < 0 < quadlib.flat_state(traj(0.5))[1].min()

    with pytest.raises(ValueError, match=r"at t = 0 s"):
        quadlib.tvlqr_tracking(traj, t_span=(0.0, 0.8))



def test_the_two_stage_method_clips_and_reports_too():
    p = _limited(PAPER_PARAMS, 0.5, 1.02)
    u = hover_input(p) * np.array([1.0, 1.5, 1.0, 1.0])
    two = quadlib.simulate_two_stage(PAPER_X0, u, (0.0, 1.0), p)
    one = simulate(PAPER_X0, u, (0.0, 1.0), p, t_eval=two.t)
    np.testing.assert_allclose(two.x[-1], one.x[-1], atol=1e-6)
    np.testing.assert_array_equal(two.saturation.fraction, [0.0, 1.0, 0.0, 0.0])


def test_a_wrong_flat_sample_field_is_named_by_its_shape_not_printed():
    flat = {k: [0.0, 0.0, 0.0] for k in ("r", "v", "a", "j", "s")}
    flat["psi"] = np.zeros(401)
    with pytest.raises(ValueError, match=r"flat\.psi .*shape \(401,\)") as info:
        quadlib.flat_state(flat)
    assert len(str(info.value)) < 200
