# simulate_rotation_matrix(): the same physics with the rotation matrix B as attitude state, which has
# no gimbal lock; Euler angles are derived from B afterwards.
"""The rotation-matrix integrator ``simulate_rotation_matrix`` and its result."""

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from . import _generated as gen
from ._sim_common import (
    CommandLog,
    check_method,
    check_span,
    check_tolerances,
    check_u_value,
    input_function,
    refuse_effects,
    resolve_vehicle,
)
from ._validate import finite_array
from ._warnings import check_angles
from .kinematics import body_rates, euler_angles, rate_matrix, rotation_matrix
from .model import COS_THETA_MIN, GimbalLockError

__all__ = ["RotationMatrixResult", "simulate_rotation_matrix"]


@dataclass(frozen=True)
class RotationMatrixResult:
    """Trajectory of the rotation-matrix model: R, Omega, r and v, with Euler angles derived.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s].
    R : ndarray, shape (N, 3, 3)
        Rotation matrices B (body to stationary components).
    Omega : ndarray, shape (N, 3)
        Body angular velocity [rad/s].
    r : ndarray, shape (N, 3)
        Position [m].
    v : ndarray, shape (N, 3)
        Velocity [m/s].
    crash_time, status, message, nfev, params, controller_params, saturation
        As in ``SimulationResult``.
    """

    t: np.ndarray
    R: np.ndarray
    Omega: np.ndarray
    r: np.ndarray
    v: np.ndarray
    crash_time: float | None
    status: int
    message: str
    nfev: int
    params: object = field(default=None, repr=False)
    controller_params: object = field(default=None, repr=False)
    saturation: object = None

    @property
    def vehicle_mismatch(self):
        """True when the controller was built for another vehicle than the one flown."""
        return self.controller_params is not None and not self.params.same_vehicle(self.controller_params)

    @property
    def angles(self):
        """Tait-Bryan angles (psi, theta, phi) [rad] of R, shape (N, 3).

        Defined at every sample, but wrapped to [-pi, pi] and discontinuous where the motion
        passes gimbal lock (use ``numpy.unwrap`` for plots).
        """
        return euler_angles(self.R)

    @property
    def orthogonality_error(self):
        """``max abs(R^T R - I)`` over the trajectory: how far the integrated R has drifted off SO(3)."""
        RtR = np.einsum("nki,nkj->nij", self.R, self.R)
        return float(np.abs(RtR - np.eye(3)).max())

    @property
    def x(self):
        """The equivalent 12-state trajectory, shape (N, 12).

        Raises GimbalLockError if a sample lies at gimbal lock. Between samples the angles may
        pass through it: there psi and phi jump by pi, as ``angles`` shows.
        """
        return _to_euler_state(self.R, self.Omega, self.r, self.v)


def _to_euler_state(R, Omega, r, v):
    angles = euler_angles(R)
    if (np.abs(np.cos(angles[..., 1])) < COS_THETA_MIN).any():
        raise GimbalLockError("the rotation-matrix trajectory passes gimbal lock: its Euler-angle rates are undefined")
    J = rate_matrix(angles[..., 1], angles[..., 2])
    rates = np.linalg.solve(J, Omega[..., None])[..., 0]
    return np.concatenate([rates, angles, r, v], axis=-1)


def simulate_rotation_matrix(x0, u, t_span, params=None, *, t_eval=None, method="RK45", rtol=1e-9,
                             atol=1e-9, stop_at_ground=False):
    """Integrate the same physics with a rotation matrix instead of Euler angles: no gimbal lock.

    The state is (R, Omega, r, v) with dR/dt = R [Omega]_x (the angular-velocity chapter),
    Euler's equation (29) for dOmega/dt (generated from ``derivations.euler``) and Eq. (30) for
    the translation. Arguments are as for ``simulate``; ``x0`` is the usual 12-state, converted
    to R and Omega. A callable ``u(t, x)`` receives the equivalent Euler-angle 12-state, which is
    undefined at gimbal lock: a feedback that needs the state there raises GimbalLockError. A
    controller with a method ``control_se3(t, R, Omega, r, v)`` (``geometric_tracking``) is called
    through it instead, with the integrated rotation matrix, and works through gimbal lock.
    Controllers with internal states are not accepted (use ``simulate``).

    Returns
    -------
    RotationMatrixResult
        With ``t`` (N,), ``R`` (N, 3, 3), ``Omega`` (N, 3), ``r`` and ``v`` (N, 3), the derived
        ``angles`` (N, 3) and ``x`` (N, 12).

    Raises
    ------
    ValueError
        As for ``simulate``.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import PAPER_X0, hover_input, simulate_rotation_matrix
    >>> res = simulate_rotation_matrix(PAPER_X0, hover_input(), (0.0, 1.0))
    >>> bool(np.allclose(res.r[-1], [0, 0, 3], atol=1e-9))
    True
    """
    params, own = resolve_vehicle(u, params)  # the one conversion of the vehicle along this call
    refuse_effects(params, "simulate_rotation_matrix")  # before the shape check, whose message would mislead
    x0 = finite_array("x0", x0)
    if x0.shape != (12,):
        raise ValueError(f"x0 must have shape (12,), got shape {x0.shape}")
    check_angles("x0", x0[3:6])
    if getattr(u, "n_states", 0):
        raise ValueError("simulate_rotation_matrix takes static inputs only; use simulate for a controller with states")
    u_of, u_const = input_function(u, params)
    limits = params._u_limits
    log = CommandLog()
    se3 = getattr(u, "control_se3", None) if callable(getattr(u, "control_se3", None)) else None
    t_span, t_eval = check_span(t_span, t_eval)
    check_tolerances(rtol, atol)
    method = check_method(method)
    p = params._rigid
    m, g = params.m, params.g
    alloc = params._wrench_matrix
    y0 = np.concatenate([rotation_matrix(*x0[3:6]).ravel(), body_rates(x0), x0[6:9], x0[9:12]])

    def rhs(t, y):
        R = y[:9].reshape(3, 3)
        w = y[9:12]
        if u_const is not None:
            uu = u_const
        else:
            uu = u_of(t, _to_euler_state(R, w, y[12:15], y[15:18])) if se3 is None else check_u_value(
                f"u.control_se3 at t = {t:.6g} s", se3(t, R, w, y[12:15], y[15:18]), params.n, params.speed_unit,
                limits is not None)
            log.add(t, uu)
        if limits is not None:  # the plant applies the command clipped to the rotor limits
            uu = np.clip(uu, limits[0], limits[1])
        W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        dR = R @ W
        wrench = alloc @ uu
        dw = gen.rigid_body_acceleration_scalar(w.tolist(), wrench[3:].tolist(), p)
        acc = R @ wrench[:3] / m
        acc[2] -= g
        return np.concatenate([dR.ravel(), dw, y[15:18], acc])

    def ground(t, y):
        return y[14]

    ground.terminal = True
    ground.direction = -1
    sol = solve_ivp(rhs, t_span, y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    events=[ground] if stop_at_ground else None)
    if sol.status < 0:
        raise ValueError(f"integration failed at t = {sol.t[-1]:.6g} s: {sol.message}")
    crash = float(sol.t_events[0][0]) if stop_at_ground and sol.t_events[0].size else None
    t_out, Y = np.asarray(sol.t, dtype=float), np.asarray(sol.y, dtype=float).reshape(18, -1).T
    if crash is not None and (t_out.size == 0 or t_out[-1] < crash):
        t_out, Y = np.append(t_out, crash), np.vstack([Y, sol.y_events[0][0]])
    return RotationMatrixResult(
        t=t_out, R=Y[:, :9].reshape(-1, 3, 3), Omega=Y[:, 9:12], r=Y[:, 12:15], v=Y[:, 15:18],
        crash_time=crash, status=sol.status, message=sol.message, nfev=sol.nfev, params=params,
        controller_params=own, saturation=log.saturation(params, t_span[0], float(t_out[-1]), u_const),
    )
