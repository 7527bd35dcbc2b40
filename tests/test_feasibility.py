"""The feasibility report against independent computations: thrust, tilt, body rates and rotor inputs
rebuilt in the test from the acceleration and finite differences of the attitude; figure-eights that
need a negative input and ones that do not; the one-time warning of the flatness map."""

import copy
import warnings

import numpy as np
import pytest

import quadlib
from quadlib import PAPER_PARAMS, InfeasibleInputWarning, feasibility, minimum_snap

E3 = np.array([0.0, 0.0, 1.0])
PERIOD = 10.0  # [s], the chapter's figure-eight x = 2 sin(w t), y = sin(2 w t), w = 2 pi / PERIOD


def eight_waypoints(step=0.5):
    """The figure-eight sampled every ``step`` s over one period from its equations, with its velocities."""
    w = 2 * np.pi / PERIOD
    t = np.arange(round(PERIOD / step) + 1) * step
    W = np.column_stack([2 * np.sin(w * t), np.sin(2 * w * t), np.full(len(t), 3.0)])
    V = np.column_stack([2 * w * np.cos(w * t), 2 * w * np.cos(2 * w * t), np.zeros(len(t))])
    return t, W, V


def attitude(a, psi, g):
    """B from the thrust direction and the yaw, by cross products (Mellinger and Kumar's construction)."""
    z = (a + g * E3) / np.linalg.norm(a + g * E3)
    x = np.cross([-np.sin(psi), np.cos(psi), 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def body_rates(traj, t, g, h=1e-4):
    """Omega from (B^T dB/dt)^vee, dB/dt by central differences of the attitude built above."""
    B = attitude(traj(t).a, float(traj(t).psi), g)
    dB = (attitude(traj(t + h).a, float(traj(t + h).psi), g) - attitude(traj(t - h).a, float(traj(t - h).psi), g)) / (2 * h)
    W = B.T @ dB
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


def inputs(traj, t, params, h=1e-3):
    """u from Newton and Euler: force m |a + g e_3| along E_3, torque I dOmega/dt + Omega x I Omega with
    dOmega/dt by central differences (Richardson-extrapolated), solved through the allocation matrix
    (rows 2-5, four rotors)."""
    p = quadlib.as_multirotor(params)
    I = p.inertia_matrix
    Om = body_rates(traj, t, p.g)

    def central(step):
        return (body_rates(traj, t + step, p.g) - body_rates(traj, t - step, p.g)) / (2 * step)

    dOm = (4 * central(h / 2) - central(h)) / 3
    wrench = np.concatenate([[p.m * np.linalg.norm(traj(t).a + p.g * E3)], I @ dOm + np.cross(Om, I @ Om)])
    return np.linalg.solve(quadlib.allocation_matrix(p)[2:], wrench)


@pytest.fixture(scope="module")
def path():
    """A random minimum-snap path with yaw, and its report."""
    rng = np.random.default_rng(5)
    W = rng.uniform(-1.5, 1.5, size=(5, 3)) + [0, 0, 3]
    t = np.array([0.0, 1.3, 2.4, 3.9, 5.0]) * 1.5
    traj = minimum_snap(W, t, yaw=rng.uniform(-1, 1, size=5))
    return traj, feasibility(traj, PAPER_PARAMS, samples=401)


def test_thrust_and_tilt_from_the_acceleration(path):
    traj, rep = path
    p = PAPER_PARAMS
    c = traj(rep.t).a + p.g * E3
    thrust = p.m * np.linalg.norm(c, axis=1)
    tilt = np.arccos(c[:, 2] / np.linalg.norm(c, axis=1))
    np.testing.assert_allclose([rep.thrust_min, rep.thrust_max], [thrust.min(), thrust.max()], rtol=1e-10)
    assert rep.t_thrust_min == rep.t[thrust.argmin()] and rep.t_thrust_max == rep.t[thrust.argmax()]
    np.testing.assert_allclose(rep.tilt_max, tilt.max(), rtol=1e-9)
    assert rep.t_tilt_max == rep.t[tilt.argmax()]


def test_body_rate_from_differences_of_the_attitude(path):
    traj, rep = path
    k = int(np.flatnonzero(rep.t == rep.t_body_rate_max)[0])
    inner = rep.t[max(k - 2, 1):k + 3]  # around the largest, away from the ends
    rates = [np.linalg.norm(body_rates(traj, t, PAPER_PARAMS.g)) for t in inner]
    np.testing.assert_allclose(max(rates), rep.body_rate_max, rtol=1e-6)


def test_inputs_from_newton_and_euler(path):
    traj, rep = path
    hover = quadlib.hover_input(PAPER_PARAMS)[0]
    for k in range(20, 381, 40):  # the reported inputs, at a few samples
        np.testing.assert_allclose(rep.u[k], inputs(traj, rep.t[k], PAPER_PARAMS), atol=1e-5 * hover)
    speeds = np.sign(rep.u) * np.sqrt(np.abs(rep.u))
    assert rep.feasible and rep.squared_speed_min >= 0
    np.testing.assert_allclose([rep.speed_min, rep.speed_max], [speeds.min(), speeds.max()], rtol=1e-14)
    i, j = np.unravel_index(speeds.argmax(), speeds.shape)
    assert (rep.t_speed_max, rep.rotor_speed_max) == (rep.t[i], j)


def test_rest_to_rest_eight_needs_a_negative_input_the_closed_one_does_not():
    """Sampled every 0.5 s, started and stopped at rest, the figure-eight must brake from 1.3 m/s in a
    fraction of a second: a rotor would have to push down. Started at its own velocity it is easy."""
    t, W, V = eight_waypoints()
    rest = feasibility(minimum_snap(W, t), PAPER_PARAMS)
    assert not rest.feasible and rest.squared_speed_min < 0 and rest.speed_min < 0
    assert "negative squared speed" in rest.problems[0]
    # the first infeasible time, independently: u from Newton-Euler there is negative, not just before
    traj = minimum_snap(W, t)
    assert inputs(traj, rest.t_infeasible, PAPER_PARAMS).min() < 0
    assert inputs(traj, rest.t_infeasible - 0.01, PAPER_PARAMS).min() > 0
    ends = np.full_like(V, np.nan)
    ends[[0, -1]] = V[[0, -1]]
    for traj in (minimum_snap(W, t, closed=True), minimum_snap(W, t, velocities=ends)):
        rep = feasibility(traj, PAPER_PARAMS)
        assert rep.feasible and rep.t_infeasible is None and rep.problems == ()
        assert rep.speed_min > 0.9 * np.sqrt(quadlib.hover_input(PAPER_PARAMS)[0])


def test_closed_eight_is_tracked_to_a_centimetre_the_rest_to_rest_one_is_not():
    t, W, _ = eight_waypoints()
    tt = np.linspace(0.0, PERIOD, 201)
    closed = minimum_snap(W, t, closed=True)
    x0, _ = quadlib.flat_state(closed(0.0))
    run = quadlib.simulate(x0, quadlib.geometric_tracking(closed), (0.0, PERIOD), t_eval=tt, rtol=1e-7, atol=1e-9)
    assert np.linalg.norm(run.r - closed(tt).r, axis=1).max() < 1e-2
    # the rest-to-rest path: the controller clips the negative inputs and leaves the path within 1.5 s
    rest = minimum_snap(W, t)
    x0, _ = quadlib.flat_state(rest(0.0))
    short = tt[tt <= 1.5]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InfeasibleInputWarning)
        run = quadlib.simulate(x0, quadlib.geometric_tracking(rest), (0.0, 1.5), t_eval=short, rtol=1e-7, atol=1e-9)
    assert np.linalg.norm(run.r - rest(short).r, axis=1).max() > 5e-2


def test_flip_tilt_and_body_rate():
    """Heading 0: the flat attitude is R_y(theta), Omega = (0, dtheta/dt, 0), the tilt reaches pi at the top."""
    flip = quadlib.flip_trajectory(duration=1.0, params=PAPER_PARAMS)
    rep = feasibility(flip, PAPER_PARAMS, samples=401)
    assert rep.feasible
    np.testing.assert_allclose(rep.tilt_max, np.pi, rtol=1e-12)
    np.testing.assert_allclose(rep.body_rate_max, flip.pitch(rep.t)[:, 1].max(), rtol=1e-9)
    short = feasibility(quadlib.flip_trajectory(duration=0.5, params=PAPER_PARAMS), PAPER_PARAMS, samples=401)
    assert not short.feasible and short.speed_min < 0


def with_limits(params, limits):
    """The vehicle with ``speed_limits`` set (standing in for the field where the vehicle has none yet)."""
    if getattr(params, "speed_limits", None) is not None or "speed_limits" in getattr(type(params), "__dataclass_fields__", {}):
        try:
            import dataclasses
            return dataclasses.replace(params, speed_limits=limits)
        except (TypeError, ValueError):
            pass
    p = copy.copy(params)
    object.__setattr__(p, "speed_limits", limits)
    return p


def test_speed_limits_are_checked_in_the_vehicles_unit():
    flip = quadlib.flip_trajectory(duration=1.0, params=PAPER_PARAMS)
    free = feasibility(flip, PAPER_PARAMS, samples=401)
    lo, hi = free.speed_min, free.speed_max
    wide = feasibility(flip, with_limits(PAPER_PARAMS, (0.5 * lo, 1.1 * hi)), samples=401)
    assert wide.feasible and wide.speed_limits == (0.5 * lo, 1.1 * hi)
    capped = feasibility(flip, with_limits(PAPER_PARAMS, (0.0, 0.9 * hi)), samples=401)
    assert not capped.feasible and "above omega_max" in capped.problems[0]
    above = np.sqrt(free.u) > 0.9 * hi
    assert capped.t_infeasible == free.t[above.any(axis=1)][0]
    floored = feasibility(flip, with_limits(PAPER_PARAMS, (1.1 * lo, 2 * hi)), samples=401)
    assert not floored.feasible and "below omega_min" in floored.problems[0]


def test_the_report_reads_in_the_vehicles_unit():
    t, W, _ = eight_waypoints()
    rest = feasibility(minimum_snap(W, t), PAPER_PARAMS, samples=201)
    text = repr(rest)
    assert text.startswith("FeasibilityReport: NOT feasible") and "rpm" in text and "N" in text
    assert "np.float64" not in text and "array(" not in text
    assert f"{rest.speed_max:.4g} rpm" in text and "\u2212" in text  # a typographic minus for the negative speed
    hop = minimum_snap([[0, 0, 1.0], [0.3, 0, 1.2]], [0.0, 2.0])
    cf = feasibility(hop, quadlib.CRAZYFLIE_PARAMS, samples=101)
    assert cf.speed_unit == "rad/s" and "rad/s" in repr(cf).split("rotor speed")[1].split("\n")[0]


def test_refuses_bad_input():
    traj = minimum_snap([[0, 0, 1.0], [1, 0, 1.0]], [0.0, 1.0])
    with pytest.raises(ValueError, match="traj must be callable"):
        feasibility([1, 2], PAPER_PARAMS)
    for bad in (1, 2.5, True, "10"):
        with pytest.raises(ValueError, match="samples must be an integer >= 2"):
            feasibility(traj, PAPER_PARAMS, samples=bad)
    with pytest.raises(ValueError, match="t_span: a trajectory of type function"):
        feasibility(lambda t: traj(t), PAPER_PARAMS)
    with pytest.raises(ValueError, match="t_span must be two finite times"):
        feasibility(traj, PAPER_PARAMS, t_span=(1.0, 0.0))
    with pytest.raises(ValueError, match="params: give the vehicle"):
        feasibility(traj)
    with pytest.raises(ValueError, match="params: g = "):
        feasibility(quadlib.flip_trajectory(params=PAPER_PARAMS), quadlib.CRAZYFLIE_PARAMS)
    with pytest.raises(ValueError, match="traj: the sample at t = .* is singular"):
        fall = {"r": [0, 0, 0.0], "v": [0, 0, 0.0], "a": [0, 0, -PAPER_PARAMS.g], "j": [0, 0, 0.0], "s": [0, 0, 0.0]}
        feasibility(lambda t: fall, PAPER_PARAMS, t_span=(0.0, 1.0), samples=3)


def test_the_vehicle_the_trajectory_carries():
    """A trajectory built for a vehicle (``.params``) is checked against it, or supplies it."""
    base = minimum_snap([[0, 0, 1.0], [1, 0, 1.0]], [0.0, 1.0])

    class Carried:
        params = quadlib.CRAZYFLIE_PARAMS
        times = base.times

        def __call__(self, t):
            return base(t)

    rep = feasibility(Carried(), samples=51)
    assert rep.speed_unit == "rad/s"
    with pytest.raises(ValueError, match="params: differs from the vehicle the trajectory was built for"):
        feasibility(Carried(), PAPER_PARAMS)


def test_flat_state_warns_once_not_per_sample():
    t, W, _ = eight_waypoints()
    rest = minimum_snap(W, t)
    bad = np.linspace(0.02, 0.4, 30)  # every one needs a negative squared speed (see the report above)
    with warnings.catch_warnings(record=True) as log:
        warnings.simplefilter("default")
        for tk in bad:
            u = quadlib.flat_state(rest(tk))[1]
        for tk in bad:
            u = quadlib.flat_attitude(rest(tk))[3]
    assert u.min() < 0
    hits = [w for w in log if issubclass(w.category, InfeasibleInputWarning)]
    assert len(hits) == 2, [str(w.message) for w in hits]  # one per calling line
    assert {w.filename for w in hits} == {__file__}
    assert "flat_state" in str(hits[0].message) and "feasibility" in str(hits[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error", InfeasibleInputWarning)
        quadlib.flat_state(rest(5.0))  # a feasible sample: no warning
        quadlib.flat_attitude(rest(5.0))
        feasibility(rest, PAPER_PARAMS, samples=51)  # the report says it instead of warning
