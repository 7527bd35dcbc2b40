# Weights of the LQR design: Bryson's rule and the checks every weight pair must pass.
"""LQR weights: Bryson's-rule defaults and the shape, symmetry and definiteness checks."""

import numpy as np

from ._validate import finite_array
from .model import hover_input
from .params import PAPER_PARAMS, vehicle_of

__all__ = [
    "BRYSON_MAX_DEVIATION",
    "BRYSON_MAX_INPUT_FRACTION",
    "BRYSON_MAX_INTEGRAL",
    "INTEGRATED_STATES",
    "bryson_weights",
    "check_weights",
]

#: Largest acceptable deviation of each state from hover for Bryson's rule, Q_ii = 1/max_i^2:
#: rates 1 rad/s; yaw 0.5 rad, pitch and roll 0.2 rad; position 0.5 m; velocity 1 m/s.
BRYSON_MAX_DEVIATION = np.array([1.0, 1.0, 1.0, 0.5, 0.2, 0.2, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0])
BRYSON_MAX_DEVIATION.setflags(write=False)

#: Largest acceptable input deviation as a fraction of the hover input, R_jj = 1/(0.2 u0_j)^2.
BRYSON_MAX_INPUT_FRACTION = 0.2

#: Largest acceptable integrated error of (r1, r2, r3 [m s], psi [rad s]) with integral action.
BRYSON_MAX_INTEGRAL = np.array([0.5, 0.5, 0.5, 0.5])
BRYSON_MAX_INTEGRAL.setflags(write=False)

#: The states whose errors the integral action accumulates: r1, r2, r3 and psi.
INTEGRATED_STATES = (6, 7, 8, 3)


def bryson_weights(params=PAPER_PARAMS, integral=False):
    """Default Q [1/unit(x)^2] and R [1/unit^4] by Bryson's rule (see the module constants).

    unit is the vehicle's ``speed_unit`` (R in 1/rpm^4 for the paper's quad, 1/(rad/s)^4 for the
    Crazyflie), and R has shape (n, n), one entry per rotor.

    With motor lag (``tau_m > 0``) the n rotor speeds, states 12 to 12 + n - 1, get weight zero:
    the same demands on the vehicle's motion as without the lag, so that the two designs compare.
    Their modes (-1/tau_m at hover) are stable, so the LQR still exists.

    Returns
    -------
    Q : ndarray, shape (nx, nx), or (nx + 4, nx + 4) with ``integral``; nx = 12 or 12 + n
    R : ndarray, shape (n, n)
    """
    p = vehicle_of(params)
    lag = np.zeros(vehicle_of(p).nx - 12)
    weights = np.r_[1.0 / BRYSON_MAX_DEVIATION**2, lag]
    if integral:
        weights = np.r_[weights, 1.0 / BRYSON_MAX_INTEGRAL**2]
    Q = np.diag(weights)
    R = np.diag(1.0 / (BRYSON_MAX_INPUT_FRACTION * hover_input(p)) ** 2)
    return Q, R


def check_weights(Q, R, n, m=4):
    """Q symmetric positive semi-definite (n, n), R symmetric positive definite (m, m); ValueError otherwise."""
    Q = finite_array("Q", Q)
    R = finite_array("R", R)
    for name, M, k in (("Q", Q, n), ("R", R, m)):
        if M.shape != (k, k):
            raise ValueError(f"{name} must have shape ({k}, {k}), got shape {M.shape}")
        if not np.allclose(M, M.T, rtol=1e-10, atol=0.0):
            raise ValueError(f"{name} must be symmetric")
    # Relative tolerances: R's entries are of order 1e-14 when u is in rpm^2.
    q_eig = np.linalg.eigvalsh(Q)
    if q_eig.min() < -1e-10 * max(1.0, abs(q_eig).max()):
        raise ValueError(f"Q must be positive semi-definite; its smallest eigenvalue is {q_eig.min():.3g}")
    r_eig = np.linalg.eigvalsh(R)
    if r_eig.min() <= 1e-12 * abs(r_eig).max() or r_eig.max() <= 0:
        raise ValueError(f"R must be positive definite; its smallest eigenvalue is {r_eig.min():.3g}")
    return Q, R
