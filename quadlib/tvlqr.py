# Time-varying LQR along a trajectory: the generated Jacobians at the flat state, a Riccati equation backwards.
"""LQR tracking along a flat trajectory: u = u_d(t) - K(t) (x - x_d(t)), K from the Riccati differential equation."""

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_are

from ._validate import finite_array
from .allocation import hover_input
from .control import bryson_weights, check_weights
from .flatness import flat_state
from .model import linearize
from .params import vehicle_for

__all__ = ["TrackingLQR", "tvlqr_tracking"]


def _wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class TrackingLQR:
    """u(t, x) = u_d(t) - K(t) (x - x_d(t)), clipped at zero; see ``tvlqr_tracking``.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Grid [s] on which K and P are stored (linear interpolation between, held outside).
    K : ndarray, shape (N, n, 12)
        Gains [unit^2 per unit of x].
    P : ndarray, shape (N, 12, 12)
        Solution of the Riccati differential equation (cost-to-go matrix).
    Q, R : ndarray
        Weights, shapes (12, 12) and (n, n).
    traj, params
        The reference and the vehicle.
    """

    t: np.ndarray
    K: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    traj: object
    params: object

    def gain(self, t):
        """K(t) [unit^2 per unit of x], shape (n, 12), interpolated linearly on the grid."""
        g = self.t
        if t <= g[0]:
            return self.K[0]
        if t >= g[-1]:
            return self.K[-1]
        k = int(np.searchsorted(g, t)) - 1
        w = (t - g[k]) / (g[k + 1] - g[k])
        return (1 - w) * self.K[k] + w * self.K[k + 1]

    def __call__(self, t, x):
        """Squared rotor speeds, shape (n,), for the state x at time t [s] (entries past 12, such as
        rotor speeds with motor lag, are not fed back)."""
        x_d, u_d = flat_state(self.traj(t), self.params)
        e = np.asarray(x, dtype=float)[:12] - x_d
        e[3] = _wrap(e[3])
        return np.maximum(u_d - self.gain(t) @ e, 0.0)


def tvlqr_tracking(traj, params=None, Q=None, R=None, *, t_span=None, dt=0.01, P_final=None):
    """A time-varying LQR that tracks a flat trajectory, from the generated Jacobians at its flat state.

    Along the reference (x_d(t), u_d(t)) = ``flat_state(traj(t))`` the error e = x - x_d obeys
    de/dt = A(t) e + B(t) (u - u_d) to first order, with A, B from ``linearize`` at (x_d, u_d). The
    gain that minimises the integral of e^T Q e + (u - u_d)^T R (u - u_d) up to the final time, plus
    e^T P_final e there, is K = R^-1 B^T P with -dP/dt = A^T P + P A - P B R^-1 B^T P + Q, integrated
    backwards from P(t_f) = P_final. Inputs are scaled by the hover input inside (as in
    ``lqr_hover``), which leaves P unchanged.

    Parameters
    ----------
    traj : callable
        ``traj(t)`` returns a flat sample; a ``minimum_snap`` trajectory gives its own time span.
    params : MultirotorParams or mapping, optional
        The vehicle; default ``traj.params`` when the trajectory carries one, else
        ``PAPER_PARAMS``. The controller carries it as ``.params``.
    Q : array_like, shape (12, 12), optional
        State weight, default Bryson's rule (``bryson_weights``).
    R : array_like, shape (n, n), optional
        Input weight [1/unit^4], default Bryson's rule.
    t_span : (float, float), optional
        Interval [s]; default ``(traj.times[0], traj.times[-1])``.
    dt : float, optional
        Spacing [s] of the grid on which K is stored; default 0.01.
    P_final : array_like, shape (12, 12), optional
        Final cost; default the infinite-horizon (algebraic Riccati) solution at the final state, so
        that the gain ends as the hover LQR's when the trajectory ends at rest.

    Returns
    -------
    TrackingLQR
        Callable ``u(t, x)`` for ``simulate``.

    Raises
    ------
    ValueError
        For bad weights or ``dt``, a missing ``t_span``, a reference whose input is negative
        somewhere on the grid (beyond what the rotors can do), or parameters with effects.

    References
    ----------
    Anderson and Moore, *Optimal Control: Linear Quadratic Methods* (1990), Ch. 3 (finite-horizon LQR).
    """
    params = p = vehicle_for(traj, params)
    if p.has_effects:
        raise ValueError(
            "tvlqr_tracking designs along the flatness map of the paper's model: pass parameters without "
            "tau_m, rotor_inertia, drag or rotor_drag (the gain it returns can still fly a model with them)"
        )
    if t_span is None:
        if not hasattr(traj, "times"):
            raise ValueError("t_span is needed for a trajectory without a times attribute")
        t_span = (float(traj.times[0]), float(traj.times[-1]))
    t0, tf = (float(v) for v in finite_array("t_span", t_span))
    if not tf > t0:
        raise ValueError(f"t_span must satisfy tf > t0, got {t_span!r}")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number [s], got {dt!r}")
    Q0, R0 = bryson_weights(params)
    Q, R = check_weights(Q0 if Q is None else Q, R0 if R is None else R, 12, p.n)
    D = np.diag(hover_input(p))
    R_v_inv = np.linalg.inv(D @ R @ D)

    def AB(t):
        x_d, u_d = flat_state(traj(t), p)
        if u_d.min() < 0:
            raise ValueError(f"traj asks for a negative squared rotor speed at t = {t:.6g} s: "
                             "beyond what the rotors can do")
        return linearize(p, x_d, u_d)

    n_grid = max(int(np.ceil((tf - t0) / dt)), 1) + 1
    grid = np.linspace(t0, tf, n_grid)
    for t in grid:  # forward in time, so that an infeasible input is reported where it first occurs
        u_d = flat_state(traj(t), p)[1]
        if u_d.min() < 0:
            raise ValueError(f"traj asks for a negative squared rotor speed at t = {t:.6g} s (rotor "
                             f"{int(np.argmin(u_d))}, first on the {dt:g} s grid from t0 = {t0:.6g} s): "
                             "beyond what the rotors can do")
    A_f, B_f = AB(tf)
    if P_final is None:
        P_f = solve_continuous_are(A_f, B_f @ D, Q, D @ R @ D)
    else:
        P_f = finite_array("P_final", P_final)
        if P_f.shape != (12, 12):
            raise ValueError(f"P_final must have shape (12, 12), got shape {P_f.shape}")

    def riccati(tau, y):  # tau = tf - t
        P = y.reshape(12, 12)
        A, B = AB(tf - tau)
        Bv = B @ D
        dP = A.T @ P + P @ A - P @ Bv @ R_v_inv @ Bv.T @ P + Q
        return ((dP + dP.T) / 2).ravel()

    sol = solve_ivp(riccati, (0.0, tf - t0), P_f.ravel(), t_eval=(tf - grid)[::-1], rtol=1e-8, atol=1e-8)
    if sol.status < 0:
        raise ValueError(f"the Riccati equation could not be integrated: {sol.message}")
    P = sol.y.T[::-1].reshape(n_grid, 12, 12)
    K = np.empty((n_grid, p.n, 12))
    R_inv = np.linalg.inv(R)
    for k, t in enumerate(grid):
        _, B = AB(t)
        K[k] = R_inv @ B.T @ P[k]
    return TrackingLQR(t=grid, K=K, P=P, Q=Q, R=R, traj=traj, params=p)
