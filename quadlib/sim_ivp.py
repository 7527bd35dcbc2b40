# simulate(): solve_ivp on the 12-state Euler-angle model, with a constant input, a feedback u(t, x),
# a controller with internal states, or a sampled-data controller held between samples.
"""The adaptive Euler-angle integrator ``simulate`` and its result ``SimulationResult``."""

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.integrate import solve_ivp

from ._sim_common import (
    HINT,
    SIMULATION_COS_THETA_MIN,
    CommandLog,
    Saturation,
    check_callback,
    check_method,
    check_span,
    check_tolerances,
    check_u_value,
    check_x0,
    gimbal_cross,
    gimbal_near,
    ground,
    input_function,
    resolve_vehicle,
    wind_function,
)
from ._warnings import check_squared_speeds
from .kinematics import body_rates
from .model import GimbalLockError, state_derivative
from .params import vehicle_of

__all__ = ["SimulationResult", "simulate"]


@dataclass(frozen=True)
class SimulationResult:
    """Trajectory of the 12-state model.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s].
    x : ndarray, shape (N, nx)
        States, one row per time, in the order of ``quadlib.state_derivative``: nx = 12, or
        12 + n with motor lag (the rotor speeds last).
    crash_time : float or None
        Time [s] at which r3 reached 0 when ``stop_at_ground`` was set; otherwise None.
    status : int
        solve_ivp's status: 0 reached the end, 1 stopped at the ground.
    message : str
        solve_ivp's message.
    nfev : int
        Number of right-hand-side evaluations.
    z : ndarray, shape (N, n) or None
        States of a dynamic controller (for example LQR integrators), if one was simulated.
    params : MultirotorParams
        The vehicle flown.
    controller_params : MultirotorParams or None
        The vehicle the controller (or trajectory) was built for, ``u.params``; None if it
        carries none. It differs from ``params`` only where an explicit ``params`` was passed
        (a robustness study): see ``vehicle_mismatch``.
    saturation : Saturation
        Per rotor, the fraction of the time its command sat at a limit of the vehicle's rotor
        speeds (``speed_limits``, or zero without them) and the first time it did.
    """

    t: np.ndarray
    x: np.ndarray
    crash_time: float | None
    status: int
    message: str
    nfev: int
    z: np.ndarray | None = None
    params: object = field(default=None, repr=False)
    controller_params: object = field(default=None, repr=False)
    saturation: Saturation | None = None

    @property
    def vehicle_mismatch(self):
        """True when the controller was built for another vehicle than the one flown."""
        return self.controller_params is not None and not self.params.same_vehicle(self.controller_params)

    @property
    def rates(self):
        """(dpsi, dtheta, dphi) [rad/s], shape (N, 3)."""
        return self.x[:, 0:3]

    @property
    def angles(self):
        """(psi, theta, phi) [rad], shape (N, 3)."""
        return self.x[:, 3:6]

    @property
    def psi(self):
        """Yaw [rad], shape (N,)."""
        return self.x[:, 3]

    @property
    def theta(self):
        """Pitch [rad], shape (N,)."""
        return self.x[:, 4]

    @property
    def phi(self):
        """Roll [rad], shape (N,)."""
        return self.x[:, 5]

    @property
    def r(self):
        """Position of the centre of mass (r1, r2, r3) [m], shape (N, 3)."""
        return self.x[:, 6:9]

    @property
    def v(self):
        """Velocity (dr1, dr2, dr3) [m/s], shape (N, 3)."""
        return self.x[:, 9:12]

    @property
    def omega(self):
        """Rotor speeds [speed_unit], shape (N, n), for parameters with motor lag; shape (N, 0) otherwise."""
        return self.x[:, 12:]

    @property
    def Omega(self):
        """Body angular velocity (Omega_1, Omega_2, Omega_3) of Eq. (18) [rad/s], shape (N, 3)."""
        return body_rates(self.x[:, :12])


def simulate(x0, u, t_span, params=None, *, t_eval=None, method="RK45", rtol=1e-9, atol=1e-9,
             stop_at_ground=False, sample_time=None, wind=None):
    """Integrate the 12-state Euler-angle model with ``scipy.integrate.solve_ivp``.

    Parameters
    ----------
    x0 : array_like, shape (nx,)
        Initial state ``(dpsi, dtheta, dphi [rad/s], psi, theta, phi [rad], r1, r2, r3 [m],
        dr1, dr2, dr3 [m/s])``, followed by the n rotor speeds when ``params`` has motor lag
        (``params.nx = 12 + n``; ``hover_state(params=params)`` makes one).
    u : array_like, shape (n,), or callable, or dynamic controller
        Squared motor speeds [unit^2 of the vehicle's ``speed_unit``], either constant or a function ``u(t, x) -> (n,)`` such as
        a controller; it receives the whole state, shape (nx,). Values must be finite and non-negative. An object with ``n_states > 0``
        and methods ``output(t, x, z)`` and ``update(t, x, z)`` (a controller with internal
        state z, such as ``lqr_hover(integral=True)``) is integrated together with x, from z = 0.
    t_span : (float, float)
        Start and end time [s], with ``tf > t0``.
    params : MultirotorParams or mapping, optional
        The vehicle flown. Default: the vehicle the controller was built for, ``u.params``
        (``lqr_hover(CRAZYFLIE_PARAMS)`` flies the Crazyflie), else ``PAPER_PARAMS``. An explicit
        vehicle that differs from ``u.params`` is flown as given (a robustness study) and the
        result records both (``params``, ``controller_params``). A ``MultirotorParams`` may
        switch on the effects the paper neglects (motor lag, rotor inertia, drag) and
        ``speed_limits``, which the plant applies to every command.
    t_eval : array_like, shape (M,), optional
        Times [s] at which to store the solution; default: the solver's own steps.
    method : str, optional
        Any solve_ivp method ("RK45", the counterpart of MATLAB's ode45, "DOP853", "LSODA", ...).
    rtol, atol : float, optional
        Solver tolerances; default 1e-9 each.
    stop_at_ground : bool, optional
        Stop at the first ground contact, r3 = 0 [m], and record its time in ``crash_time``.
    sample_time : float, optional
        Run ``u`` as a sampled-data controller with this period Ts [s]: it is evaluated only at
        t0 + k Ts on the state there, and its output is held (zero-order hold) until the next
        sample; the integration restarts at each sample, and the ground and gimbal-lock events
        are still located inside the intervals. A controller with internal states updates them
        at the samples, ``z_{k+1} = z_k + Ts * update(t_k, x_k, z_k)`` (forward Euler, as a
        digital controller computes its integrators); ``z`` then holds the value in use.
        Default: ``u`` is evaluated wherever the solver asks, in continuous time. A callback
        that is not a function of (t, x) alone, such as one adding random sensor noise, must
        be run with a ``sample_time``: in continuous time the adaptive solver sees a
        right-hand side that changes between its evaluations, rejects step after step and
        may take hundreds of thousands of evaluations for one second.
    wind : array_like, shape (3,), or callable, optional
        Wind velocity in the stationary frame [m/s]: a constant vector or a function
        ``wind(t) -> (3,)``. It acts through the airspeed, on parameters with ``drag`` or
        ``rotor_drag``. Default: still air.

    Returns
    -------
    SimulationResult
        With ``t`` (N,), ``x`` (N, nx), named views, ``crash_time``, ``status``, ``message``,
        the vehicles (``params``, ``controller_params``) and ``saturation``.

    Raises
    ------
    ValueError
        For a non-finite or wrongly shaped ``x0`` or ``u``, a negative squared motor speed, a
        reversed or empty ``t_span``, bad tolerances, an unknown ``method``, a callback that
        cannot be called as ``u(t, x)``, a bad ``sample_time``, or a failed integration.
    GimbalLockError
        If the trajectory starts at or reaches ``abs(cos(theta)) < SIMULATION_COS_THETA_MIN``; the
        message gives the time. ``simulate_rotation_matrix`` has no such limit.

    Warns
    -----
    UnitWarning
        If ``u`` looks like speeds in rpm instead of their squares, or an angle of ``x0`` exceeds 2 pi.

    References
    ----------
    Isogai et al., Sec. 4 (MATLAB ode45 on Eqs. 30 and 32).

    Examples
    --------
    A constant hover input keeps the vehicle in place:

    >>> import numpy as np
    >>> from quadlib import PAPER_X0, hover_input, simulate
    >>> res = simulate(PAPER_X0, hover_input(), (0.0, 2.0))
    >>> bool(np.abs(res.x[-1] - PAPER_X0).max() < 1e-9)
    True

    An LQR sampled at 50 Hz, from 0.2 rad of roll:

    >>> from quadlib import lqr_hover
    >>> ctrl = lqr_hover()
    >>> x0 = ctrl.x_ref.copy(); x0[5] = 0.2
    >>> res = simulate(x0, ctrl, (0.0, 5.0), sample_time=0.02)
    >>> bool(abs(res.phi[-1]) < 1e-3)
    True
    """
    params, own = resolve_vehicle(u, params)  # the one conversion of the vehicle along this call
    x0 = check_x0(x0, params)
    t_span, t_eval = check_span(t_span, t_eval)
    check_tolerances(rtol, atol)
    method = check_method(method)
    nz = int(getattr(u, "n_states", 0) or 0)
    solver = dict(method=method, rtol=rtol, atol=atol, stop_at_ground=stop_at_ground, wind=wind_function(wind),
                  nx=x0.size)
    log = CommandLog()
    if sample_time is not None:
        res = _simulate_sampled(x0, u, nz, t_span, params, t_eval, _check_sample_time(sample_time), solver, log)
        return _finish(res, params, own, log, t_span[0])
    if nz:
        return _finish(_simulate_dynamic(x0, u, nz, t_span, params, t_eval, solver, log), params, own, log, t_span[0])
    u_of, u_const = input_function(u, params)
    wind_of = solver["wind"]

    def rhs(t, x):
        try:
            w = None if wind_of is None else wind_of(t)
            if u_const is not None:
                return state_derivative(t, x, u_const, params, w)
            uu = u_of(t, x)
            log.add(t, uu)
            return state_derivative(t, x, uu, params, w)
        except GimbalLockError as err:
            raise GimbalLockError(f"the trajectory reaches gimbal lock near t = {t:.6g} s ({err}); {HINT}",
                                 t=t) from None

    res = _result(_solve(rhs, t_span, x0, t_eval, solver), 0, x0.size)
    return _finish(res, params, own, log, t_span[0], u_const)


def _finish(res, params, own, log, t0, u_const=None):
    """The result with its vehicles and its saturation report."""
    end = float(res.t[-1]) if res.t.size else t0
    return replace(res, params=params, controller_params=own, saturation=log.saturation(params, t0, end, u_const))


def _check_sample_time(sample_time):
    try:
        ts = float(sample_time)
    except (TypeError, ValueError):
        raise ValueError(f"sample_time must be a positive finite number [s], got {sample_time!r}") from None
    if not (np.isfinite(ts) and ts > 0):
        raise ValueError(f"sample_time must be a positive finite number [s], got {sample_time!r}")
    return ts


def _check_dynamic(ctrl):
    for name in ("output", "update"):
        method = getattr(ctrl, name, None)
        if not callable(method):
            raise ValueError(
                f"u has n_states = {ctrl.n_states} and so must have a method {name}(t, x, z); it has none"
            )
        check_callback(f"u.{name}", method, 3, f"{name}(t, x, z)")


def _simulate_dynamic(x0, ctrl, nz, t_span, params, t_eval, solver, log):
    """simulate() for a controller with nz internal states: integrate y = (x, z)."""
    _check_dynamic(ctrl)
    first = []
    mp = vehicle_of(params)
    nx, wind_of = solver["nx"], solver["wind"]

    def rhs(t, y):
        x, z = y[:nx], y[nx:]
        try:
            uu = check_u_value(f"the controller output at t = {t:.6g} s", ctrl.output(t, x, z), mp.n, mp.speed_unit,
                               mp.speed_limits is not None)
            log.add(t, uu)
            if not first:
                first.append(True)
                check_squared_speeds("the controller output", np.maximum(uu, 0.0), mp)
            dx = state_derivative(t, x, uu, params, None if wind_of is None else wind_of(t))
        except GimbalLockError as err:
            raise GimbalLockError(f"the trajectory reaches gimbal lock near t = {t:.6g} s ({err}); {HINT}",
                                 t=t) from None
        return np.concatenate([dx, np.asarray(ctrl.update(t, x, z), dtype=float)])

    return _result(_solve(rhs, t_span, np.concatenate([x0, np.zeros(nz)]), t_eval, solver), nz, nx)


def _simulate_sampled(x0, u, nz, t_span, params, t_eval, ts, solver, log):
    """simulate() with u evaluated at t0 + k ts and held: one solve_ivp per sample interval."""
    t0, tf = t_span
    n = max(1, int(np.ceil((tf - t0) / ts - 1e-9)))
    edges = np.minimum(t0 + ts * np.arange(n + 1), tf)
    edges[-1] = tf
    mp = vehicle_of(params)
    nx = solver["nx"]
    if nz:
        _check_dynamic(u)
        z = np.zeros(nz)
    else:
        u_of, u_const = input_function(u, params)
    x = x0
    t_parts, x_parts, z_parts = [], [], []
    nfev = 0
    for k in range(n):
        a, b = float(edges[k]), float(edges[k + 1])
        if nz:
            uk = check_u_value(f"the controller output at t = {a:.6g} s", u.output(a, x, z), mp.n, mp.speed_unit,
                               mp.speed_limits is not None)
            if k == 0:
                check_squared_speeds("the controller output", np.maximum(uk, 0.0), mp)
        else:
            uk = u_const if u_const is not None else u_of(a, x)
        log.add(a, uk)

        def rhs(t, y, uk=uk):
            return _plant(t, y, uk, params, solver["wind"])

        sol = _solve(rhs, (a, b), x, None, solver, dense=t_eval is not None)
        nfev += sol.nfev
        if t_eval is None:
            t_k, x_k = _trajectory(sol, nx)
            if k:  # the interval's first point repeats the previous interval's last
                t_k, x_k = t_k[1:], x_k[1:]
        else:
            upper = sol.t[-1] if (k == n - 1 or sol.status == 1) else np.nextafter(b, -np.inf)
            t_k = t_eval[(t_eval >= a) & (t_eval <= upper)]
            x_k = sol.sol(t_k).T if t_k.size else np.empty((0, nx))
            if sol.status == 1 and (t_k.size == 0 or t_k[-1] < sol.t[-1]):
                t_k, x_k = np.append(t_k, sol.t[-1]), np.vstack([x_k, sol.y[:, -1]])
        t_parts.append(t_k)
        x_parts.append(x_k)
        if nz:
            z_parts.append(np.tile(z, (t_k.size, 1)))
        if sol.status == 1:
            break
        if nz:
            z = z + (b - a) * np.asarray(u.update(a, x, z), dtype=float)
        x = np.asarray(sol.y[:, -1], dtype=float)
    crash = float(sol.t_events[2][0]) if sol.status == 1 else None
    return SimulationResult(
        t=np.concatenate(t_parts), x=np.vstack(x_parts), crash_time=crash, status=sol.status,
        message=sol.message, nfev=nfev, z=np.vstack(z_parts) if nz else None,
    )


def _plant(t, x, u, params, wind_of):
    try:
        return state_derivative(t, x, u, params, None if wind_of is None else wind_of(t))
    except GimbalLockError as err:
        raise GimbalLockError(f"the trajectory reaches gimbal lock near t = {t:.6g} s ({err}); {HINT}",
                              t=t) from None


def _solve(rhs, t_span, y0, t_eval, solver, dense=False):
    """solve_ivp with the gimbal-lock (and ground) events; raises on failure or gimbal lock."""
    events = [gimbal_near, gimbal_cross] + ([ground] if solver["stop_at_ground"] else [])
    sol = solve_ivp(rhs, t_span, y0, method=solver["method"], t_eval=t_eval, rtol=solver["rtol"],
                    atol=solver["atol"], events=events, dense_output=dense)
    if sol.status < 0:
        raise ValueError(f"integration failed at t = {sol.t[-1]:.6g} s: {sol.message}")
    for k in (0, 1):
        if sol.t_events[k].size:
            raise GimbalLockError(
                f"the trajectory reaches gimbal lock at t = {sol.t_events[k][0]:.6g} s, where theta = "
                f"{sol.y_events[k][0][4]:.6g} rad and |cos(theta)| <= {SIMULATION_COS_THETA_MIN:g}; {HINT}",
                t=sol.t_events[k][0],
            )
    return sol


def _trajectory(sol, n):
    return np.asarray(sol.t, dtype=float), np.asarray(sol.y, dtype=float).reshape(n, -1).T


def _result(sol, nz, nx):
    crash = float(sol.t_events[2][0]) if len(sol.t_events) > 2 and sol.t_events[2].size else None
    t_out, y = _trajectory(sol, nx + nz)
    if crash is not None and (t_out.size == 0 or t_out[-1] < crash):
        # with t_eval the solver stores no point at the event itself: add the ground contact
        t_out = np.append(t_out, crash)
        y = np.vstack([y, sol.y_events[2][0]])
    if not np.isfinite(y).all():  # pragma: no cover - state_derivative refuses such states
        raise ValueError("integration produced non-finite states")
    return SimulationResult(t=t_out, x=y[:, :nx], crash_time=crash, status=sol.status, message=sol.message,
                            nfev=sol.nfev, z=y[:, nx:] if nz else None)
