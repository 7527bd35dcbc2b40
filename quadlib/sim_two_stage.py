# simulate_two_stage(): the paper's method, attitude first (Eq. 32), then position (Eq. 30) on splines
# through the attitude.
"""The paper's two-stage integration, ``simulate_two_stage``."""

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from ._sim_common import (
    HINT,
    CommandLog,
    check_span,
    check_tolerances,
    check_x0,
    gimbal_cross,
    gimbal_near,
    input_function,
    refuse_effects,
)
from .kinematics import rotation_matrix
from .model import GimbalLockError, drift, input_matrix
from .params import PAPER_PARAMS, as_multirotor
from .sim_ivp import SimulationResult

__all__ = ["simulate_two_stage"]


def simulate_two_stage(x0, u, t_span, params=PAPER_PARAMS, *, t_eval=None, rtol=1e-9, atol=1e-9):
    """The paper's two-stage method: attitude first (Eq. 32), then position (Eq. 30) on interpolated angles.

    Stage 1 integrates the six attitude states with ``drift(x) + input_matrix(x) @ u``. Stage 2
    integrates r and dr/dt, taking psi(t), theta(t), phi(t) from cubic splines through the
    stage-1 steps. Because the attitude does not depend on the position, the two stages
    reproduce the coupled 12-state integration up to interpolation and tolerance errors.

    Parameters
    ----------
    x0 : array_like, shape (12,)
    u : array_like, shape (n,)
        Constant squared motor speeds [unit^2 of the vehicle's speed_unit].
    t_span : (float, float)
    params : MultirotorParams or mapping, optional
    t_eval : array_like, shape (M,), optional
        Output times [s]; default 301 points over t_span.
    rtol, atol : float, optional
        Tolerances of both stages (RK45).

    Returns
    -------
    SimulationResult
        At ``t_eval``; ``nfev`` is the sum over both stages.

    Raises
    ------
    ValueError, GimbalLockError
        As for ``simulate``.
    """
    params = as_multirotor(params)  # the one conversion of the vehicle along this call
    refuse_effects(params, "simulate_two_stage")  # before the shape check, whose message would mislead
    x0 = check_x0(x0)
    _, u = input_function(u, params)
    if u is None:
        raise ValueError("u must be a constant array of shape (n,) for the two-stage method")
    command = u
    if params._u_limits is not None:  # the plant applies the command clipped to the rotor limits
        u = np.clip(u, *params._u_limits)
    (t0, tf), t_eval = check_span(t_span, t_eval)
    t_eval = np.linspace(t0, tf, 301) if t_eval is None else t_eval
    check_tolerances(rtol, atol)

    def attitude(t, q):
        return drift(q, params) + input_matrix(q, params) @ u

    s1 = solve_ivp(attitude, (t0, tf), x0[:6], rtol=rtol, atol=atol, events=[gimbal_near, gimbal_cross])
    if s1.status != 0:
        raise GimbalLockError(f"stage 1 stopped at t = {s1.t[-1]:.6g} s: gimbal lock or failure; {HINT}",
                             t=s1.t[-1])
    angles = CubicSpline(s1.t, s1.y[3:6], axis=1)
    force = params._allocation[:3] @ u  # body force [N]

    def translation(t, y):
        B = rotation_matrix(*angles(t))
        acc = B @ force / params.m
        acc[2] -= params.g
        return np.concatenate([y[3:], acc])

    s2 = solve_ivp(translation, (t0, tf), x0[6:], t_eval=t_eval, rtol=rtol, atol=atol)
    attitude_at = CubicSpline(s1.t, s1.y, axis=1)(t_eval)
    x = np.concatenate([attitude_at, s2.y], axis=0).T
    return SimulationResult(t=s2.t, x=x, crash_time=None, status=0, message="two-stage integration finished",
                            nfev=s1.nfev + s2.nfev, params=params,
                            saturation=CommandLog().saturation(params, t0, float(s2.t[-1]), command))
