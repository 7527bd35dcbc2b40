# Solutions of the exercises of the chapter "Flying a trajectory"; tests/test_exercises_trajectories.py checks them.
"""Exercise solutions for book/trajectories.md, each a function the chapter calls and displays."""

import warnings

import numpy as np
from scipy.optimize import minimize_scalar

import quadlib

__all__ = ["traj_ex1_rest_to_rest", "traj_ex2_circle_tilt", "figure_eight", "max_rotor_speed",
           "traj_ex3_fastest_eight", "flip_rotor_speeds", "traj_ex4_shortest_flip"]


def traj_ex1_rest_to_rest(distance=2.0, duration=3.0, samples=2001):
    """The peak speed and acceleration of a one-segment minimum-snap move between two rest points.

    Returns
    -------
    dict
        ``v_peak`` [m/s] and ``a_peak`` [m/s^2] along the move, the time ``t_v`` [s] of the peak
        speed, and the ratios ``v_peak T / d`` and ``a_peak T^2 / d`` (independent of d and T).
    """
    traj = quadlib.minimum_snap([[0, 0, 1.0], [distance, 0, 1.0]], [0.0, duration])
    t = np.linspace(0, duration, samples)
    s = traj(t)
    k = np.argmax(s.v[:, 0])
    v_peak, a_peak = s.v[k, 0], np.abs(s.a[:, 0]).max()
    return {"v_peak": v_peak, "a_peak": a_peak, "t_v": t[k], "v_ratio": v_peak * duration / distance,
            "a_ratio": a_peak * duration**2 / distance}


def traj_ex2_circle_tilt(radius=1.5, speed=3.0, params=quadlib.PAPER_PARAMS):
    """The tilt and the thrust that a level circle at constant speed needs, from the flatness map.

    The circle r = rho (cos w t, sin w t, h), w = V / rho, yaw zero, is a flat sample at every t;
    ``flat_state`` gives the attitude, whose tilt is the angle between E_3 and e_3.

    Returns
    -------
    dict
        ``tilt`` [rad] (largest over a lap, equal at every point by symmetry), ``tilt_spread`` [rad]
        (its range over the lap), and ``thrust_ratio``, the total thrust over the weight.
    """
    w = speed / radius
    tilts, thrusts = [], []
    A = quadlib.allocation_matrix(params)
    for t in np.linspace(0, 2 * np.pi / w, 37):
        c, s = np.cos(w * t), np.sin(w * t)
        sample = quadlib.FlatSample(
            r=radius * np.array([c, s, 0]) + [0, 0, 3.0], v=radius * w * np.array([-s, c, 0]),
            a=radius * w**2 * np.array([-c, -s, 0]), j=radius * w**3 * np.array([s, -c, 0]),
            s=radius * w**4 * np.array([c, s, 0]))
        x, u = quadlib.flat_state(sample, params)
        B = quadlib.rotation_matrix(*x[3:6])
        tilts.append(np.arccos(B[2, 2]))
        thrusts.append((A @ u)[2])
    weight = params.m * params.g
    return {"tilt": max(tilts), "tilt_spread": max(tilts) - min(tilts), "thrust_ratio": max(thrusts) / weight}


def figure_eight(period, size=2.0, altitude=3.0):
    """The chapter's figure-eight flown in ``period`` [s]: a minimum-snap trajectory through nine waypoints.

    The waypoints lie on x = A sin(w k), y = A sin(2 w k) / 2, w = 2 pi / 8, k = 0..8, at the height
    ``altitude`` [m], with A = ``size`` [m], passed at the times k ``period`` / 8; at rest at both ends.
    The chapter's ``eight`` is ``figure_eight(10.0)``.
    """
    k = np.arange(9)
    w = 2 * np.pi / 8
    W = np.column_stack([size * np.sin(w * k), size * np.sin(2 * w * k) / 2, np.full(9, altitude)])
    return quadlib.minimum_snap(W, k * period / 8)


def max_rotor_speed(traj, params=quadlib.PAPER_PARAMS, samples=401):
    """The largest feed-forward rotor speed [rpm] over ``traj``, and the least squared speed [rpm^2].

    The feed-forward is the flatness input ``flat_state(traj(t), params)[1]`` at ``samples`` times
    over the trajectory, as ``quadlib.feasibility`` samples it (which this returns two fields of).
    """
    report = quadlib.feasibility(traj, params, samples=samples)
    return report.speed_max, report.squared_speed_min


def traj_ex3_fastest_eight(rpm_limit=8000.0, lo=2.0, hi=20.0, tol=1e-3):
    """The shortest period [s] of the figure-eight whose feed-forward keeps every rotor below ``rpm_limit``.

    The peak speed falls as the period grows (accelerations scale as 1/T^2), so bisection applies.

    Returns
    -------
    dict
        ``period`` [s], ``rpm`` (the peak rotor speed there) and ``v_max`` [m/s] (the peak flight speed).
    """
    while hi - lo > tol:
        mid = (lo + hi) / 2
        if max_rotor_speed(figure_eight(mid))[0] <= rpm_limit:
            hi = mid
        else:
            lo = mid
    traj = figure_eight(hi)
    t = np.linspace(0, hi, 401)
    return {"period": hi, "rpm": max_rotor_speed(traj)[0], "v_max": float(np.linalg.norm(traj(t).v, axis=1).max())}


def flip_rotor_speeds(duration, min_thrust=0.5, params=quadlib.PAPER_PARAMS,
                      samples=401):
    """The least and the largest feed-forward rotor speed [rpm] of the chapter's flip.

    From ``quadlib.feasibility`` (the map of ``flat_attitude``), at ``samples`` times over the
    flip (which starts at t = 0).
    The least is negative (minus the square root of -u) where a rotor would have to
    push down.
    """
    flip = quadlib.flip_trajectory(duration=duration, min_thrust=min_thrust,
                                   params=params)
    report = quadlib.feasibility(flip, params, samples=samples)
    return report.speed_min, report.speed_max


def traj_ex4_shortest_flip(rpm_limit=8000.0, min_thrust=0.5, lo=0.2, hi=2.0, tol=1e-4):
    """The shortest flip [s] whose feed-forward keeps every rotor in [0, ``rpm_limit``].

    The thrust profile c / g does not depend on the duration T; the pitch acceleration,
    and with it the torque, grows as 1 / T^2: a shorter flip only widens the spread of
    the rotor speeds, so bisection applies.

    Returns
    -------
    dict
        ``duration`` [s], ``rpm_min`` and ``rpm_max`` there [rpm], ``limit`` (the bound
        reached: "0 rpm" or the ``rpm_limit``), ``rate`` [rad/s], the peak pitch rate,
        and where the slowest rotor is slowest: ``t_min`` [s], the pitch ``pitch_min``
        [rad] and the thrust ``thrust_ratio_min`` (c / g) there.
    """
    while hi - lo > tol:
        mid = (lo + hi) / 2
        low, high = flip_rotor_speeds(mid, min_thrust)
        if low >= 0.0 and high <= rpm_limit:
            hi = mid
        else:
            lo = mid
    low, high = flip_rotor_speeds(hi, min_thrust)
    # the bound that the slightly shorter flip breaks
    below = flip_rotor_speeds(lo, min_thrust)[0] < 0.0
    limit = "0 rpm" if below else f"{rpm_limit:.0f} rpm"
    flip = quadlib.flip_trajectory(duration=hi, min_thrust=min_thrust)
    report = quadlib.feasibility(flip, quadlib.PAPER_PARAMS, samples=2001)
    t = report.t
    # where the slowest rotor is slowest, on the grid; then refined between neighbours
    k = report.u.min(axis=1).argmin()
    with warnings.catch_warnings():  # the refinement may step just below zero, which is what it looks for
        warnings.simplefilter("ignore", quadlib.InfeasibleInputWarning)
        t_min = minimize_scalar(lambda ti: quadlib.flat_attitude(flip(ti))[3].min(),
                                bounds=(t[k - 1], t[k + 1]), method="bounded",
                                options={"xatol": 1e-9}).x
    return {"duration": hi, "rpm_min": low, "rpm_max": high, "limit": limit,
            "rate": float(flip.pitch(t)[:, 1].max()), "t_min": float(t_min),
            "pitch_min": float(flip.pitch(t_min)[0]),
            "thrust_ratio_min": float(flip.thrust(t_min)[0] / flip.g)}
