# The mixer of a flight controller: the allocation inverse, with thrust and roll/pitch served
# before yaw when a rotor would leave its speed range.
"""Prioritised control allocation: thrust, roll/pitch torque, then yaw torque, within the rotor limits."""

import numpy as np

from ._validate import finite_array
from .allocation import hover_input, thrust_torque_matrix
from .params import as_multirotor

__all__ = ["Mixer", "speed_limits_of"]


def speed_limits_of(params, speed_limits=None):
    """The rotor speed range (omega_min, omega_max) [speed unit] to honour, or None for "only >= 0".

    ``speed_limits`` given explicitly wins; otherwise the vehicle's own ``speed_limits`` attribute
    is used where the parameters carry one. Both must straddle the hover speeds.
    """
    limits = speed_limits if speed_limits is not None else getattr(params, "speed_limits", None)
    if limits is None:
        return None
    lim = finite_array("speed_limits", limits)
    w0 = np.sqrt(hover_input(params))
    if lim.shape != (2,) or not 0 <= lim[0] < w0.min() <= w0.max() < lim[1]:
        raise ValueError(
            "speed_limits must be a pair (omega_min, omega_max) with 0 <= omega_min < hover speed < omega_max "
            f"[{as_multirotor(params).speed_unit}], got {limits!r}"
        )
    return float(lim[0]), float(lim[1])


def _largest_step(u, d, lo, hi):
    """The largest s in [0, 1] with lo <= u + s d <= hi (u itself inside the box)."""
    tiny = 1e-300
    up = np.where(d > 0, (hi - u) / np.maximum(d, tiny), np.inf)
    down = np.where(d < 0, (u - lo) / np.maximum(-d, tiny), np.inf)
    return np.minimum(np.maximum(np.minimum(up, down).min(axis=-1), 0.0), 1.0)


class Mixer:
    """Squared rotor speeds for a commanded thrust and torque, yaw given up first at the limits.

    The allocation matrix M (``thrust_torque_matrix``, shape (4, n)) maps squared speeds u to
    (T, tau_1, tau_2, tau_3). Its pseudo-inverse M^+ gives the least-norm u for a wrench. When
    that u leaves the box u_min <= u <= u_max (u = omega^2), the wrench is served in order of
    priority, each level as fully as the box allows once the levels before it are fixed:

    1. thrust: u_T = M^+ (T, 0, 0, 0), with T clipped to the range the rotors can give with no torque;
    2. roll and pitch: u_T + alpha M^+ (0, tau_1, tau_2, 0), alpha in [0, 1] the largest that fits;
    3. yaw: the above + beta M^+ (0, 0, 0, tau_3), beta in [0, 1] the largest that fits.

    Each level keeps the direction of its demand and shortens it, as the mixers of flight stacks
    do; yaw, whose rotor-drag torque is the weakest and the least needed to stay in the air, is
    given up first. When nothing saturates the result is the plain least-norm M^+ (T, tau).

    Parameters
    ----------
    params : MultirotorParams, QuadParams or mapping
    speed_limits : (float, float), optional
        (omega_min, omega_max) in the vehicle's speed unit; default the vehicle's ``speed_limits``
        if it has one, else only omega >= 0.

    Attributes
    ----------
    params : MultirotorParams or QuadParams
    M : ndarray, shape (4, n)
    M_pinv : ndarray, shape (n, 4)
    u_min, u_max : float
        The box on the squared speeds [unit^2]; u_max may be inf.
    """

    def __init__(self, params, speed_limits=None):
        self.params = params
        self.M = thrust_torque_matrix(params)
        self.M_pinv = np.linalg.pinv(self.M)
        limits = speed_limits_of(params, speed_limits)
        self.u_min, self.u_max = (0.0, np.inf) if limits is None else (limits[0] ** 2, limits[1] ** 2)
        d = self.M_pinv[:, 0]  # u per newton of thrust, all positive for a vehicle that hovers
        self.thrust_range = (float((self.u_min / d).max()), float((self.u_max / d).min()))

    def __call__(self, wrench):
        """u [unit^2], shape (n,) or (..., n), for wrench = (T [N], tau_1, tau_2, tau_3 [N m]), shape (4,) or (..., 4)."""
        w = np.asarray(wrench, dtype=float)
        P = self.M_pinv
        lo, hi = self.u_min, self.u_max
        T = np.minimum(np.maximum(w[..., :1], self.thrust_range[0]), self.thrust_range[1])
        u = np.minimum(np.maximum(T * P[:, 0], lo), hi)  # the clip removes round-off only
        for d in (w[..., 1:3] @ P[:, 1:3].T, w[..., 3:4] @ P[:, 3:4].T):
            trial = u + d
            if trial.min() >= lo and trial.max() <= hi:  # fits whole: the plain least-norm step
                u = trial
                continue
            s = _largest_step(u, d, lo, hi)
            u = np.minimum(np.maximum(u + s[..., None] * d, lo), hi)
        return u

    def wrench(self, u):
        """(T, tau_1, tau_2, tau_3) [N, N m] that squared speeds u give, shape (..., 4)."""
        return np.asarray(u, dtype=float) @ self.M.T
