# Feasibility of a flat-output trajectory: what the flatness map asks of the rotors along it, in one report.
"""``feasibility(traj, params)``: rotor speeds, thrust, tilt and body rates a trajectory needs, and whether it can fly."""

from dataclasses import dataclass, field
from math import acos, isfinite, sqrt

import numpy as np

from . import _generated as gen
from .flatness import FlatSample, _check_thrust, _fields, _solver
from .params import as_multirotor

__all__ = ["feasibility", "FeasibilityReport", "NEGATIVE_TOLERANCE"]

#: A squared speed counts as negative below -NEGATIVE_TOLERANCE times the largest |u| along the path
#: (rounding of the allocation solve, e.g. a rotor that must stop); u itself is reported unrounded.
NEGATIVE_TOLERANCE = 1e-12


def _fmt(value, digits=4):
    """A number for the report: ``digits`` significant figures, a typographic minus."""
    text = f"{value:.{digits}g}"
    return "\u2212" + text[1:] if text.startswith("-") else text


@dataclass(frozen=True)
class FeasibilityReport:
    """What a trajectory asks of the vehicle, sampled on a grid of times; see ``feasibility``.

    Times of extremes are those of the grid's samples (refine with more ``samples``). Rotors are
    numbered from 0 in the attributes (``rotor_speed_min``), from 1 in the text, as in the book.

    Attributes
    ----------
    feasible : bool
        Every squared speed >= 0 and, if the vehicle has ``speed_limits`` (omega_min, omega_max),
        every speed within them, at every sample.
    t_infeasible : float or None
        The first sample time [s] at which that fails; None if feasible.
    problems : tuple of str
        What fails, one sentence per kind (negative squared speed, below omega_min, above omega_max).
    speed_unit : str
        The vehicle's speed unit ("rpm" or "rad/s"); the speeds below are in it.
    speed_min, speed_max : float
        Least and largest rotor speed [speed_unit] over all rotors and samples. Where the squared
        speed u is negative the speed is counted as -sqrt(-u): a rotor that would have to push down.
    t_speed_min, t_speed_max : float
        Their times [s].
    rotor_speed_min, rotor_speed_max : int
        Which rotor (index from 0) has them.
    squared_speed_min, squared_speed_max : float
        Least and largest squared speed [speed_unit^2] (the model's input u).
    thrust_min, thrust_max : float
        Least and largest total rotor thrust, the size of the body force [N], and their times
        ``t_thrust_min``, ``t_thrust_max`` [s].
    tilt_max : float
        Largest angle [rad] between the body axis E_3 and the vertical e_3, at ``t_tilt_max`` [s].
    body_rate_max : float
        Largest size of the body angular velocity Omega [rad/s], at ``t_body_rate_max`` [s].
    speed_limits : None or tuple of float
        The vehicle's (omega_min, omega_max) [speed_unit] that were checked, or None.
    t : ndarray, shape (samples,)
        The sample times [s].
    u : ndarray, shape (samples, n)
        The squared rotor speeds [speed_unit^2] at them (the flatness map's feed-forward).
    """

    feasible: bool
    t_infeasible: object
    problems: tuple
    speed_unit: str
    speed_min: float
    speed_max: float
    t_speed_min: float
    t_speed_max: float
    rotor_speed_min: int
    rotor_speed_max: int
    squared_speed_min: float
    squared_speed_max: float
    thrust_min: float
    thrust_max: float
    t_thrust_min: float
    t_thrust_max: float
    tilt_max: float
    t_tilt_max: float
    body_rate_max: float
    t_body_rate_max: float
    speed_limits: object
    t: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)

    def __repr__(self):
        unit = self.speed_unit
        verdict = "feasible" if self.feasible else f"NOT feasible (first at t = {_fmt(self.t_infeasible, 3)} s)"
        limits = ("none given (only u >= 0 checked)" if self.speed_limits is None
                  else f"{_fmt(self.speed_limits[0])} to {_fmt(self.speed_limits[1])} {unit}")
        lines = [
            f"FeasibilityReport: {verdict}",
            f"  over t = {_fmt(self.t[0], 3)} to {_fmt(self.t[-1], 3)} s, {len(self.t)} samples",
            f"  rotor speed        {_fmt(self.speed_min)} to {_fmt(self.speed_max)} {unit} "
            f"(rotor {self.rotor_speed_min + 1} at t = {_fmt(self.t_speed_min, 3)} s; "
            f"rotor {self.rotor_speed_max + 1} at t = {_fmt(self.t_speed_max, 3)} s)",
            f"  thrust             {_fmt(self.thrust_min)} to {_fmt(self.thrust_max)} N "
            f"(t = {_fmt(self.t_thrust_min, 3)} s; t = {_fmt(self.t_thrust_max, 3)} s)",
            f"  largest tilt       {_fmt(np.degrees(self.tilt_max), 3)}\u00b0 at t = {_fmt(self.t_tilt_max, 3)} s",
            f"  largest body rate  {_fmt(self.body_rate_max, 3)} rad/s at t = {_fmt(self.t_body_rate_max, 3)} s",
            f"  speed limits       {limits}",
        ]
        lines += [f"  - {p}" for p in self.problems]
        return "\n".join(lines)

    __str__ = __repr__


def _span(traj, t_span):
    """(t0, t1) [s]: given, or the trajectory's own (``times`` of a minimum-snap path, a flip's start and end)."""
    if t_span is None:
        if hasattr(traj, "times"):
            t_span = (traj.times[0], traj.times[-1])
        elif hasattr(traj, "t_start") and hasattr(traj, "t_end"):
            t_span = (traj.t_start, traj.t_end)
        else:
            raise ValueError(f"t_span: a trajectory of type {type(traj).__name__} has no times of its own; "
                             "give t_span=(t0, t1) [s]")
    try:
        t0, t1 = (float(v) for v in t_span)
    except (TypeError, ValueError):
        raise ValueError(f"t_span must be two finite times (t0, t1) [s] with t0 < t1, got {t_span!r}") from None
    if not (isfinite(t0) and isfinite(t1) and t0 < t1):
        raise ValueError(f"t_span must be two finite times (t0, t1) [s] with t0 < t1, got {t_span!r}")
    return t0, t1


def _vehicle(traj, params):
    """The vehicle, as given and converted: ``params``, or the trajectory's ``.params``; both given must
    agree (and a flip's g)."""
    own = getattr(traj, "params", None)
    if params is None and own is None:
        raise ValueError("params: give the vehicle (a MultirotorParams, QuadParams or mapping); "
                         f"the trajectory ({type(traj).__name__}) does not carry one")
    p = as_multirotor(params if params is not None else own)
    if params is not None and own is not None and as_multirotor(own) != p:
        raise ValueError("params: differs from the vehicle the trajectory was built for (traj.params); "
                         "pass that vehicle, or none")
    g = getattr(traj, "g", None)
    if isinstance(g, (int, float)) and abs(g - p.g) > 1e-12 * p.g:
        raise ValueError(f"params: g = {p.g!r} m/s^2 differs from the trajectory's g = {g!r} m/s^2 "
                         "(it was built for another vehicle)")
    return (params if params is not None else own), p


def _samples(traj, ts):
    """(a, j, s, (psi, dpsi, ddpsi)) per time, as lists: from one call on the array of times where the
    trajectory returns a ``FlatSample`` of arrays (quadlib's own), else one checked call per time."""
    try:
        batch = traj(ts)
    except (TypeError, ValueError):
        batch = None
    if isinstance(batch, FlatSample) and np.shape(batch.a) == (len(ts), 3) and np.shape(batch.psi) == ts.shape:
        yaw = np.column_stack([batch.psi, batch.dpsi, batch.ddpsi]).tolist()
        return zip(np.asarray(batch.a).tolist(), np.asarray(batch.j).tolist(), np.asarray(batch.s).tolist(), yaw)
    return ((a, j, s, yaw) for (r, v, a, j, s), yaw in (_fields(traj(tk)) for tk in ts.tolist()))


def _limits(given, p):
    """The vehicle's (omega_min, omega_max) [speed_unit] or None, read so that vehicles without the field work
    (from the converted vehicle, or the one given if the conversion does not carry it)."""
    limits = getattr(p, "speed_limits", None)
    if limits is None:
        limits = getattr(given, "speed_limits", None)
    if limits is None:
        return None
    lo, hi = (float(v) for v in limits)
    return lo, hi


def feasibility(traj, params=None, *, samples=1001, t_span=None):
    """What a trajectory asks of the rotors, and whether the vehicle can fly it.

    At ``samples`` equally spaced times the flatness map on SO(3) (the one of ``flat_attitude``,
    regular through theta = +-pi/2, so also for a flip) gives the attitude B, the body rates Omega
    and the squared rotor speeds u of the rigid-body model. The report collects their extremes
    over the trajectory: rotor speeds, total thrust, tilt and body rate, each with its time. The
    trajectory is feasible if every u >= 0 (a rotor cannot push down) and, where the vehicle has
    ``speed_limits`` (omega_min, omega_max), omega_min^2 <= u <= omega_max^2. It says nothing about
    how well a controller tracks; a controller needs headroom beyond the feed-forward.

    Parameters
    ----------
    traj : callable
        ``traj(t)`` for t [s] a float returns a flat sample (``FlatSample`` or mapping with r, v, a,
        j, s and psi, dpsi, ddpsi): a ``minimum_snap`` path, a ``flip_trajectory``, or one's own.
    params : MultirotorParams, QuadParams or mapping, optional
        The vehicle. Default: the trajectory's own ``traj.params``; one of the two is required, and
        if both are given they must be the same vehicle (for a flip, the same g).
    samples : int, optional
        Number of sample times, >= 2 (default 1001).
    t_span : tuple of float, optional
        (t0, t1) [s], t0 < t1. Default: ``traj.times[0], traj.times[-1]`` for a minimum-snap path,
        ``traj.t_start, traj.t_end`` for a flip; required for other trajectories.

    Returns
    -------
    FeasibilityReport
        ``.feasible``, the extremes and their times, the sampled ``t`` and ``u``; printed, a short
        table with units (speeds in the vehicle's speed unit).

    Raises
    ------
    ValueError
        Naming the argument: ``traj`` not callable or a sample not a flat sample, or singular (free
        fall, or a thrust along the heading's side axis: no attitude there); no vehicle, or two that
        differ; ``samples`` not an integer >= 2; ``t_span`` not two increasing finite times.

    See Also
    --------
    flat_attitude : the map sampled here; ``flat_state`` warns (``InfeasibleInputWarning``) on a
        sample that needs a negative squared speed.

    References
    ----------
    Mellinger and Kumar (2011), Sec. III, for the flat outputs whose map gives the inputs; Isogai et
    al., Eqs. (29), (30) for the torque and force that the inputs must make.

    Examples
    --------
    A figure-eight through waypoints every 0.5 s, first at rest at both ends, then closed:

    >>> import numpy as np
    >>> from quadlib import PAPER_PARAMS, feasibility, minimum_snap
    >>> t = np.arange(21) * 0.5
    >>> W = np.column_stack([2 * np.sin(0.2 * np.pi * t), np.sin(0.4 * np.pi * t), np.full(21, 3.0)])
    >>> feasibility(minimum_snap(W, t), PAPER_PARAMS).feasible
    False
    >>> feasibility(minimum_snap(W, t, closed=True), PAPER_PARAMS).feasible
    True
    """
    if not callable(traj):
        raise ValueError(f"traj must be callable, traj(t) -> flat sample, got {type(traj).__name__}")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
        raise ValueError(f"samples must be an integer >= 2, got {samples!r}")
    given, p = _vehicle(traj, params)
    t0, t1 = _span(traj, t_span)
    limits = _limits(given, p)
    ts = np.linspace(t0, t1, int(samples))
    S = _solver(p)
    force = p._allocation[:3]  # body force per squared speed [N / unit^2]
    n = S.shape[0]
    u = np.empty((len(ts), n))
    tilt = np.empty(len(ts))
    rate = np.empty(len(ts))
    for k, (tk, (a, j, s, yaw)) in enumerate(zip(ts.tolist(), _samples(traj, ts))):
        try:
            _check_thrust(a, yaw[0], p.g)
        except ValueError as err:
            raise ValueError(f"traj: the sample at t = {tk:.6g} s is singular: {err}") from None
        out = gen.flat_attitude_scalar(a, j, s, yaw, p._rigid)
        u[k] = S @ out[15:]
        tilt[k] = acos(min(max(out[8], -1.0), 1.0))  # B[2, 2] = e_3 . E_3
        rate[k] = sqrt(out[9] ** 2 + out[10] ** 2 + out[11] ** 2)
    thrust = np.linalg.norm(u @ force.T, axis=1)
    speeds = np.sign(u) * np.sqrt(np.abs(u))
    problems, bad = [], np.zeros(len(ts), dtype=bool)
    unit = p.speed_unit

    def problem(mask_by_rotor, text):
        hit = mask_by_rotor.any(axis=1)
        if hit.any():
            bad[:] |= hit
            k = int(np.argmax(hit))
            rotors = ", ".join(str(i + 1) for i in np.flatnonzero(mask_by_rotor.any(axis=0)))
            problems.append(f"{text} (rotor {rotors}; first at t = {_fmt(ts[k], 3)} s)")

    negative = u < -NEGATIVE_TOLERANCE * max(float(np.abs(u).max()), 1e-300)
    problem(negative, f"a negative squared speed, down to {_fmt(u.min())} {unit}^2: a rotor would have to push down")
    if limits is not None:
        lo, hi = limits
        problem(~negative & (speeds < lo), f"below omega_min = {_fmt(lo)} {unit}, down to "
                f"{_fmt(max(speeds.min(), 0.0))} {unit}")
        problem(speeds > hi, f"above omega_max = {_fmt(hi)} {unit}, up to {_fmt(speeds.max())} {unit}")
    i_min, i_max = np.unravel_index(speeds.argmin(), speeds.shape), np.unravel_index(speeds.argmax(), speeds.shape)
    ts.setflags(write=False)
    u.setflags(write=False)
    return FeasibilityReport(
        feasible=not bad.any(), t_infeasible=float(ts[np.argmax(bad)]) if bad.any() else None,
        problems=tuple(problems), speed_unit=unit,
        speed_min=float(speeds[i_min]), speed_max=float(speeds[i_max]),
        t_speed_min=float(ts[i_min[0]]), t_speed_max=float(ts[i_max[0]]),
        rotor_speed_min=int(i_min[1]), rotor_speed_max=int(i_max[1]),
        squared_speed_min=float(u.min()), squared_speed_max=float(u.max()),
        thrust_min=float(thrust.min()), thrust_max=float(thrust.max()),
        t_thrust_min=float(ts[thrust.argmin()]), t_thrust_max=float(ts[thrust.argmax()]),
        tilt_max=float(tilt.max()), t_tilt_max=float(ts[tilt.argmax()]),
        body_rate_max=float(rate.max()), t_body_rate_max=float(ts[rate.argmax()]),
        speed_limits=limits, t=ts, u=u)
