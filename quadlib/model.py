# The quadcopter model: state equation, drift, input matrix, hover and linearisation, from generated code.
"""The 12-state multirotor model (Isogai et al., Eqs. 29-41, for any rotor layout) around the generated code.

State ``x``, shape (12,)::

    x = (dpsi, dtheta, dphi [rad/s], psi, theta, phi [rad], r1, r2, r3 [m], dr1, dr2, dr3 [m/s])

The first six entries are the paper's attitude state of Eq. (33). Input ``u``, shape (n,): the
squared rotor speeds ``u_i = omega_i^2`` of Eq. (35) in the parameters' ``speed_unit`` (rpm^2 for
the paper's quad). The generated code takes the body wrench w = A u, with A the (6, n) allocation
matrix of the parameters, so any layout runs through the same generated functions.
"""

import math
from math import cos

import numpy as np

from . import _generated as gen
from ._effects import check_wind, effects_derivative, effects_jacobians
from ._validate import finite_array, state_array
from .allocation import hover_input
from .params import PAPER_PARAMS, MultirotorParams, vehicle_of

__all__ = [
    "COS_THETA_MIN",
    "GimbalLockError",
    "HOVER_ALTITUDE",
    "state_derivative",
    "drift",
    "input_matrix",
    "hover_input",
    "hover_state",
    "linearize",
]

#: The model refuses states with ``abs(cos(theta))`` below this: there J^-1 (and so the state
#: equation) has entries above 1e6 and the Euler-angle description is numerically useless.
COS_THETA_MIN = 1e-6

#: Altitude r3 [m] of the default hover point, the paper's initial height in Sec. 4.
HOVER_ALTITUDE = 3.0


class GimbalLockError(ValueError):
    """The pitch angle is at (or within COS_THETA_MIN of) +-90 degrees, where Eq. (32) is singular.

    Attributes
    ----------
    t : float or None
        The time [s] at which a simulation reached gimbal lock; None where no time applies
        (an initial state or a single evaluation of the state equation).
    """

    def __init__(self, message, t=None):
        super().__init__(message)
        self.t = None if t is None else float(t)


def _gimbal_error(theta):
    return GimbalLockError(
        f"theta = {float(theta):.4f} rad ({math.degrees(float(theta)):.3f}°) is within "
        f"|cos(theta)| < {COS_THETA_MIN:g} of ±π/2 (gimbal lock): "
        "the Euler-angle state equation is singular there"
    )


_F64 = np.dtype(np.float64)
_S12 = (12,)


def _vector(name, value, n):
    """``value`` as a list of n floats, checked finite; fast for a float ndarray of shape (n,)."""
    if type(value) is np.ndarray and value.dtype is _F64 and value.shape == (n,):
        xs = value.tolist()
    else:
        arr = finite_array(name, value)
        if arr.shape != (n,):
            raise ValueError(f"{name} must have shape ({n},), got shape {arr.shape}")
        return arr.tolist()
    s = sum(xs)
    if s - s != 0.0 and not np.isfinite(value).all():  # only a NaN or inf makes s - s nonzero
        raise ValueError(f"{name} must be finite (no NaN or inf), got {value!r}")
    return xs


class _Missing:
    def __repr__(self):
        return "<missing>"


_MISSING = _Missing()


def _slip(t, u):
    """TypeError for a call that left out t: state_derivative(x, u) or state_derivative(x, u, params)."""
    if u is _MISSING:
        return TypeError("state_derivative takes (t, x, u[, params]); it got two arguments, which looks like "
                         "state_derivative(x, u) with the time left out: call state_derivative(0.0, x, u)")
    return TypeError(f"t must be the time [s], a number, but got an array of shape {np.shape(t)}: this looks like "
                     "state_derivative(x, u, params) with the time left out; call state_derivative(0.0, x, u, params)")


def _clip_u(u, lo, hi):
    """The squared speeds the plant applies: the command clipped to the vehicle's [lo, hi] [unit^2]."""
    try:
        return np.clip(np.asarray(u, dtype=float), lo, hi)
    except (TypeError, ValueError):
        return u  # left to the checks, which name the argument


def _is_batch(x, u):
    return (type(x) is np.ndarray and x.ndim > 1) or (type(u) is np.ndarray and u.ndim > 1) or (
        type(x) is not np.ndarray and np.ndim(x) > 1
    )


def state_derivative(t, x, u=_MISSING, params=PAPER_PARAMS, wind=None):
    """Right-hand side f(x, u) of the state equation: attitude (Eqs. 29, 32) and position (Eq. 30).

    With the parameters' effects switched on (``MultirotorParams`` ``tau_m``, ``rotor_inertia``,
    ``drag``, ``rotor_drag``) the same equations carry the terms the paper neglects, and with
    ``tau_m > 0`` the state has the n rotor speeds appended (chapter "What the paper leaves out").

    The argument order ``(t, x, u, params)`` is python-control's, so the function works with
    ``scipy.integrate.solve_ivp`` (``lambda t, x: state_derivative(t, x, u, p)``) and as the
    update function of ``control.nlsys``.

    Parameters
    ----------
    t : float
        Time [s]. The model is autonomous; ``t`` is accepted for the solvers' sake. A call that
        leaves it out (``state_derivative(x, u)``) raises a TypeError that says so.
    x : array_like, shape (nx,) or (..., nx)
        ``(dpsi, dtheta, dphi [rad/s], psi, theta, phi [rad], r1, r2, r3 [m], dr1, dr2, dr3 [m/s])``,
        followed by the rotor speeds ``omega_1 .. omega_n`` [speed_unit] when the parameters have
        motor lag (``params.nx`` is 12 or 12 + n). A batch of states takes the vectorised path.
    u : array_like, shape (n,) or (..., n)
        Squared rotor speeds ``omega_i^2`` in the parameters' unit (rpm^2 for the paper's quad),
        non-negative; broadcast against ``x``. n is the number of rotors of ``params``. With
        motor lag these are the commands, which the rotor speeds follow. A vehicle with
        ``speed_limits`` applies the command clipped to [omega_min^2, omega_max^2] (any command,
        negative ones included, is then accepted: the motors saturate).
    params : MultirotorParams or mapping, optional
        The vehicle (default ``PAPER_PARAMS``; a ``QuadParams`` is one). A mapping, as
        python-control passes its ``params`` dict, overrides fields of ``PAPER_PARAMS``: any
        field of ``MultirotorParams`` (``tau_m``, ``drag``, ``speed_limits``, ...) or of
        ``QuadParams`` (``m``, ``L``, ``I11``, ...). To give python-control another vehicle,
        close over it: ``control.nlsys(lambda t, x, u, params: state_derivative(t, x, u, CF),
        states=CF.nx, inputs=CF.n)``; its ``params`` dict cannot hold a vehicle.
    wind : array_like, shape (3,) or (..., 3), optional
        Wind velocity in the stationary frame [m/s]; default still air. It acts through the
        airspeed, so only on parameters with ``drag`` or ``rotor_drag``.

    Returns
    -------
    dx : ndarray, shape (nx,) or (..., nx)
        Time derivative of ``x``: angular accelerations [rad/s^2], angle rates [rad/s],
        velocity [m/s] and acceleration [m/s^2] (and rotor accelerations [speed_unit/s]).

    Raises
    ------
    ValueError
        If ``x``, ``u`` or ``wind`` has the wrong shape or is not finite, or ``u`` has a negative
        entry. (Rotor speeds in the state are used as given: see ``simulate`` for their check.)
    GimbalLockError
        If ``|cos(theta)| < COS_THETA_MIN`` (a subclass of ValueError).

    References
    ----------
    Isogai et al., Eqs. (29), (30), (32)-(37).

    Examples
    --------
    Hover is an equilibrium:

    >>> import numpy as np
    >>> from quadlib import hover_input, hover_state, state_derivative
    >>> bool(np.allclose(state_derivative(0.0, hover_state(), hover_input()), 0.0, atol=1e-12))
    True
    """
    if not isinstance(t, (float, int)) and (u is _MISSING or np.ndim(t) > 0):
        raise _slip(t, u)
    p = params if isinstance(params, MultirotorParams) else vehicle_of(params)
    if p._u_limits is not None:
        u = _clip_u(u, *p._u_limits)
    if p._effects is not None:
        return effects_derivative(x, u, p, wind, _gimbal_error, COS_THETA_MIN)
    if wind is not None:  # still validated: it has no effect without drag
        check_wind(wind) if np.ndim(wind) <= 1 else finite_array("wind", wind)
    kernel, W, kargs, ushape = p._kernel
    # Fast path: float ndarrays of the right shape, as solve_ivp passes them.
    if type(x) is np.ndarray and x.shape == _S12 and x.dtype is _F64:
        xs = x.tolist()
    elif _is_batch(x, u):
        return _state_derivative_batch(x, u, p)
    else:
        xs = _vector("x", x, 12)
    if type(u) is np.ndarray and u.dtype is _F64 and u.shape == ushape:
        us = u.tolist()
    elif _is_batch(x, u):
        return _state_derivative_batch(x, u, p)
    else:
        us = _vector("u", u, ushape[0])
    if W is None:  # four vertical rotors: the kernel multiplies u by the thrust-torque matrix itself
        s = sum(xs) + sum(us)
    else:  # the body wrench (or its non-zero rows) from the strided W: no fused multiply-adds
        ws = W.dot(u if type(u) is np.ndarray and u.shape == ushape else np.array(us)).tolist()
        s = sum(xs) + sum(ws)
    if s - s != 0.0:  # a NaN or inf somewhere (or an overflowing sum, which _vector lets pass)
        xs, us = _vector("x", x, 12), _vector("u", u, ushape[0])
    if min(us) < 0.0:
        raise ValueError(f"u holds squared rotor speeds [{p.u_unit}] and must be non-negative, got {u!r}")
    if abs(cos(xs[4])) < COS_THETA_MIN:
        raise _gimbal_error(xs[4])
    if W is None:
        return kernel(xs, us, kargs[0], kargs[1])
    return kernel(xs, ws, kargs)


def _state_derivative_batch(x, u, p):
    x = state_array("x", x, sizes=(12,))
    u = finite_array("u", u)
    n = p.n
    if u.ndim == 0 or u.shape[-1] != n:
        raise ValueError(f"u must have shape (..., {n}), got shape {u.shape}")
    if (u < 0).any():
        raise ValueError(f"u holds squared rotor speeds [{p.u_unit}] and must be non-negative")
    _check_gimbal(x[..., 4])
    w = u @ p._wrench_matrix.T  # strided: no fused multiply-adds, see MultirotorParams
    return gen.state_derivative_batch(np.moveaxis(x, -1, 0), np.moveaxis(w, -1, 0), p._rigid)


def _attitude_args(x, params):
    """Checked (x, params) for the attitude functions: a 6- or 12-state array away from gimbal lock."""
    x = state_array("x", x)
    _check_gimbal(x[..., 4])
    return x, vehicle_of(params)


def _check_gimbal(theta):
    bad = np.abs(np.cos(theta)) < COS_THETA_MIN
    if np.any(bad):
        raise _gimbal_error(float(np.asarray(theta)[bad].flat[0]))


def drift(x, params=PAPER_PARAMS):
    """The drift F(x) of the paper's attitude state equation, Eq. (36).

    Parameters
    ----------
    x : array_like, shape (6,), (12,), (..., 6) or (..., 12)
        State beginning with ``(dpsi, dtheta, dphi [rad/s], psi, theta, phi [rad])``.
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        Only the inertia tensor enters F.

    Returns
    -------
    F : ndarray, shape (6,) or (..., 6)
        ``(f_psi, f_theta, f_phi [rad/s^2], dpsi, dtheta, dphi [rad/s])``: the attitude
        derivative with all motors off.

    Raises
    ------
    ValueError, GimbalLockError
        As for ``state_derivative``.

    References
    ----------
    Isogai et al., Eqs. (32), (36).

    Examples
    --------
    >>> from quadlib import drift
    >>> drift([0.0, 0, 0, 0, 0, 0]).tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    x, p = _attitude_args(x, params)
    if x.ndim == 1:
        return gen.attitude_drift_scalar(x[:6].tolist(), p._rigid)
    return gen.attitude_drift_batch(np.moveaxis(x[..., :6], -1, 0), p._rigid)


def input_matrix(x, params=PAPER_PARAMS):
    """The input matrix B_G(x) of Eq. (37): the attitude derivative is F(x) + B_G(x) u.

    Parameters
    ----------
    x : array_like, shape (6,), (12,), (..., 6) or (..., 12)
        State; only theta and phi (entries 4 and 5) enter B_G.
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        Vehicle parameters (default ``PAPER_PARAMS``); a mapping overrides its fields.

    Returns
    -------
    B_G : ndarray, shape (6, n) or (..., 6, n)
        Rows: ``(ddpsi, ddtheta, ddphi)`` per unit of ``u_i`` [rad/(s^2 unit^2)], then three zero
        rows: J^-1 I^-1 times the torque rows of ``allocation_matrix(params)``.

    Raises
    ------
    ValueError, GimbalLockError
        As for ``state_derivative``.

    References
    ----------
    Isogai et al., Eqs. (37), (39)-(41).

    Examples
    --------
    At level attitude only rotors 1 and 4 roll the vehicle:

    >>> from quadlib import input_matrix
    >>> (input_matrix([0.0] * 6)[2] != 0).tolist()
    [True, False, False, True]
    """
    x, p = _attitude_args(x, params)
    torque_rows = p._allocation[3:]
    if x.ndim == 1:
        G = gen.attitude_torque_map_scalar(float(x[4]), float(x[5]), p._rigid)
    else:
        G = gen.attitude_torque_map_batch(x[..., 4], x[..., 5], p._rigid)
    top = G @ torque_rows
    return np.concatenate([top, np.zeros(top.shape)], axis=-2)


def hover_state(altitude=HOVER_ALTITUDE, params=None):
    """The hover state: level, at rest, at ``r = (0, 0, altitude)`` [m].

    Parameters
    ----------
    altitude : float, optional
        r3 [m]; default 3 m.
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        Only needed for parameters with motor lag (``tau_m > 0``), whose state also holds the
        rotor speeds: they are then set to the hover speeds sqrt(hover_input(params)).

    Returns
    -------
    ndarray, shape (12,) or (12 + n,)

    Examples
    --------
    >>> from quadlib import hover_state
    >>> float(hover_state()[8])
    3.0
    """
    h = finite_array("altitude", altitude)
    if h.ndim != 0:
        raise ValueError(f"altitude must be a single number [m], got shape {h.shape}")
    x = np.zeros(12)
    x[8] = float(h)
    if params is not None:
        p = vehicle_of(params)
        if p.tau_m:
            x = np.concatenate([x, np.sqrt(hover_input(p))])
    return x


def linearize(params=PAPER_PARAMS, x0=None, u0=None, wind=None):
    """Jacobians A = df/dx and B = df/du at (x0, u0), from the generated symbolic Jacobians.

    With the parameters' effects switched on, from the generated state equation with the effects
    by the complex step (``quadlib._effects.effects_jacobians``), exact to rounding as well.

    Parameters
    ----------
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        Vehicle parameters (default ``PAPER_PARAMS``); a mapping overrides its fields.
    x0 : array_like, shape (nx,), optional
        Operating point; default ``hover_state(params=params)`` (level, at rest, r = (0, 0, 3) m,
        and with motor lag the rotors at their hover speeds).
    u0 : array_like, shape (n,), optional
        Operating input [unit^2]; default ``hover_input(params)``.
    wind : array_like, shape (3,), optional
        Steady wind [m/s] at the operating point; default still air.

    Returns
    -------
    A : ndarray, shape (nx, nx)
        In the units of x per unit of x per second.
    B : ndarray, shape (nx, n)
        Per unit of u (rpm^2 for the paper's quad, whose entries are of order 1e-7: scale the
        inputs, for example by u0, before rank tests or Riccati solves). It is df/dw, generated,
        times the allocation matrix.

    Raises
    ------
    ValueError, GimbalLockError
        As for ``state_derivative``.

    References
    ----------
    Isogai et al., Eq. (38), extended to the 12-state.

    Examples
    --------
    >>> from quadlib import linearize
    >>> A, B = linearize()
    >>> A.shape, B.shape
    ((12, 12), (12, 4))
    """
    p = vehicle_of(params)
    if p._effects is not None:
        x0 = hover_state(params=p) if x0 is None else finite_array("x0", x0)
        u0 = hover_input(p) if u0 is None else finite_array("u0", u0)
        state_derivative(0.0, x0, u0, p, wind)  # the checks, with the messages of state_derivative
        A, B, _ = effects_jacobians(x0, u0, p, check_wind(wind))
        return A, B
    if wind is not None:
        check_wind(wind)
    xs = _vector("x0", hover_state() if x0 is None else x0, 12)
    us = _vector("u0", hover_input(p) if u0 is None else u0, p.n)
    if min(us) < 0.0:
        raise ValueError(f"u0 holds squared rotor speeds [{p.u_unit}] and must be non-negative, got {u0!r}")
    if abs(cos(xs[4])) < COS_THETA_MIN:
        raise _gimbal_error(xs[4])
    ws = (p._wrench_matrix @ np.array(us)).tolist()
    A = gen.state_jacobian_scalar(xs, ws, p._rigid)
    B = gen.wrench_jacobian_scalar(xs, ws, p._rigid) @ p._allocation
    return A, B
