# Minimum-snap trajectories: piecewise 7th-order polynomials through waypoints, by one KKT solve.
"""Piecewise polynomials through waypoints that minimise the integrated squared snap, as flat samples."""

from dataclasses import dataclass
from math import factorial

import numpy as np

from ._validate import finite_array
from .flatness import FlatSample

__all__ = ["minimum_snap", "MinimumSnapTrajectory", "DEGREE", "CONTINUITY"]

#: Polynomial degree of each segment: 2 * 4 - 1, the Euler-Lagrange order of the snap functional.
DEGREE = 7

#: Derivatives (1 to this) continuous at interior waypoints; the optimum is then smooth to order 6.
CONTINUITY = 4

_N = DEGREE + 1


def _derivative_row(k, s, T):
    """Row vector d^k/dt^k of sum_i c_i (t / T)^i at s = t / T, for the coefficients c_0..c_7."""
    row = np.zeros(_N)
    for i in range(k, _N):
        row[i] = factorial(i) / factorial(i - k) * s ** (i - k) / T**k
    return row


def _snap_cost(T):
    """Q with c^T Q c = integral over the segment of (d^4 p/dt^4)^2 dt, p = sum c_i (t / T)^i."""
    Q = np.zeros((_N, _N))
    for i in range(4, _N):
        for j in range(4, _N):
            ci = factorial(i) / factorial(i - 4)
            cj = factorial(j) / factorial(j - 4)
            Q[i, j] = ci * cj / (i + j - 7) / T**7
    return Q


def _constraints(durations, free, closed):
    """The rows A of the linear constraints on one column's coefficients, and for each row where its
    right-hand side comes from: ("value", k) waypoint k, ("velocity", k) the velocity at waypoint k,
    or None for zero.

    free : (K,) bool, True where the velocity is free. Open paths: second and third derivatives zero
    at both ends. Closed: derivatives 1 to CONTINUITY also continuous from the end of the last
    segment to the start of the first. (The rows come in the order of the rest-to-rest path's first
    implementation, so that its coefficients stay the same to the last bit.)"""
    S = len(durations)
    n = S * _N
    rows, sources = [], []

    def add(parts, source):
        row = np.zeros(n)
        for seg, k, s, sign in parts:
            row[seg * _N:(seg + 1) * _N] += sign * _derivative_row(k, s, durations[seg])
        rows.append(row)
        sources.append(source)

    for i in range(S):
        add([(i, 0, 0.0, 1.0)], ("value", i))
        add([(i, 0, 1.0, 1.0)], ("value", i + 1))
    if not closed:  # the ends: velocity fixed or free, acceleration and jerk zero
        for k in range(1, 4):
            for seg, s, w in ((0, 0.0, 0), (S - 1, 1.0, S)):
                if k > 1 or not free[w]:
                    add([(seg, k, s, 1.0)], ("velocity", w) if k == 1 else None)
    knots = [(i, i + 1) for i in range(S - 1)]  # (segment ending there, segment starting there)
    if closed:
        knots.append((S - 1, 0))
    for left, right in knots:
        for k in range(1, CONTINUITY + 1):
            add([(left, k, 1.0, 1.0), (right, k, 0.0, -1.0)], None)
    for left, right in knots:  # waypoint `right` is at this knot (the wrap: waypoint 0)
        if not free[right]:
            add([(left, 1, 1.0, 1.0)], ("velocity", right))
    return np.array(rows), sources


def _block_cost(durations):
    """The block-diagonal snap cost matrix over all segments."""
    n = len(durations) * _N
    Q = np.zeros((n, n))
    for i, T in enumerate(durations):
        Q[i * _N:(i + 1) * _N, i * _N:(i + 1) * _N] = _snap_cost(T)
    return Q


def _solve(durations, values, velocities, closed):
    """Coefficients (segments, 8, columns) for values and velocities (K, columns; NaN where free) at the
    waypoints: one KKT solve of min c^T Q c subject to A c = b for each set of columns that share A."""
    Q = _block_cost(durations)
    n = Q.shape[0]
    free = np.isnan(velocities)
    out = np.zeros((len(durations), _N, values.shape[1]))
    groups = {}
    for c in range(values.shape[1]):
        groups.setdefault(free[:, c].tobytes(), []).append(c)
    for cols in groups.values():
        A, sources = _constraints(durations, free[:, cols[0]], closed)
        m = A.shape[0]
        K = np.block([[2 * Q, A.T], [A, np.zeros((m, m))]])
        rhs = np.zeros((n + m, len(cols)))
        for r, src in enumerate(sources):
            if src is not None:
                rhs[n + r] = (values if src[0] == "value" else velocities)[src[1], cols]
        # equilibrate rows and columns (durations spread the entries over many decades)
        d = 1.0 / np.sqrt(np.abs(K).max(axis=1))
        sol = d[:, None] * np.linalg.solve(K * d[:, None] * d[None, :], rhs * d[:, None])
        out[:, :, cols] = sol[:n].reshape(len(durations), _N, len(cols))
    return out


@dataclass(frozen=True)
class MinimumSnapTrajectory:
    """A piecewise 7th-order polynomial trajectory; call it at t to get the flat sample(s).

    Attributes
    ----------
    times : ndarray, shape (K,)
        Waypoint times [s], increasing.
    waypoints : ndarray, shape (K, 3)
        Positions [m].
    yaw : ndarray, shape (K,)
        Yaw at the waypoints [rad].
    coefficients : ndarray, shape (K - 1, 8, 4)
        Segment i is ``sum_k coefficients[i, k] * ((t - times[i]) / (times[i+1] - times[i]))**k``
        for (r1, r2, r3 [m], psi [rad]).
    velocities : ndarray, shape (K, 3)
        The velocities [m/s] the path was held to at the waypoints, NaN where free.
    closed : bool
        True for a periodic path: called at any t it repeats with period ``duration``.
    """

    times: np.ndarray
    waypoints: np.ndarray
    yaw: np.ndarray
    coefficients: np.ndarray
    velocities: np.ndarray = None
    closed: bool = False

    @property
    def duration(self):
        """times[-1] - times[0] [s]."""
        return float(self.times[-1] - self.times[0])

    def _table(self):
        """(segments, 8, 5 * 4): column block k holds the coefficients of the k-th time derivative, so
        that one product of (1, s, ..., s^7) with it gives every derivative up to the snap."""
        table = getattr(self, "_cached_table", None)
        if table is None:
            T = np.diff(self.times)
            table = np.zeros((len(T), _N, 5, self.coefficients.shape[2]))
            for k in range(5):
                for i in range(k, _N):
                    table[:, i - k, k, :] = (factorial(i) / factorial(i - k) * self.coefficients[:, i, :]
                                             / T[:, None] ** k)
            table = table.reshape(len(T), _N, -1)
            object.__setattr__(self, "_cached_table", table)
        return table

    def _all(self, t):
        """Derivatives 0-4 of (r1, r2, r3, psi) at t (checked), shape t.shape + (5, 4)."""
        times = self.times
        T = times[1:] - times[:-1]
        if self.closed:  # one period: t0 + ((t - t0) mod duration), in [t0, t1)
            t = times[0] + np.mod(t - times[0], times[-1] - times[0])
        if t.ndim == 0:
            tf = float(t)
            seg = min(max(int(np.searchsorted(times, tf, side="right")) - 1, 0), len(T) - 1)
            s = min(max((tf - times[seg]) / T[seg], 0.0), 1.0)
            powers = np.array([s**i for i in range(_N)])
            out = (powers @ self._table()[seg]).reshape(5, -1)
            if tf < times[0] or tf > times[-1]:
                out[1:] = 0.0
            return out
        seg = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(T) - 1)
        s = np.clip((t - times[seg]) / T[seg], 0.0, 1.0)
        powers = s[..., None] ** np.arange(_N)
        out = np.einsum("...i,...ij->...j", powers, self._table()[seg]).reshape(*t.shape, 5, -1)
        outside = (t < times[0]) | (t > times[-1])
        out[..., 1:, :] = np.where(outside[..., None, None], 0.0, out[..., 1:, :])
        return out

    def derivative(self, t, k):
        """The k-th time derivative (k = 0 to 4) of (r1, r2, r3 [m], psi [rad]) at t, shape t.shape + (4,).

        Before the first and after the last waypoint the vehicle rests at it: derivatives are zero
        (a closed path repeats instead).
        """
        if k not in range(5):
            raise ValueError(f"k must be 0, 1, 2, 3 or 4 (position to snap), got {k!r}")
        return self._all(finite_array("t", t))[..., k, :]

    def __call__(self, t):
        """The flat sample at t (float or array): fields of shape t.shape + (3,), yaw t.shape.

        Returns
        -------
        FlatSample
            ``r, v, a, j, s`` [m, m/s, m/s^2, m/s^3, m/s^4] and ``psi, dpsi, ddpsi`` [rad, rad/s, rad/s^2].
        """
        if type(t) is float and t - t == 0.0:
            d = self._all(np.float64(t))
        else:
            d = self._all(finite_array("t", t))
        return FlatSample._trusted(d[..., 0, :3], d[..., 1, :3], d[..., 2, :3], d[..., 3, :3], d[..., 4, :3],
                                   d[..., 0, 3], d[..., 1, 3], d[..., 2, 3])

    def snap_cost(self):
        """The integral of the squared snap (d^4 r_k/dt^4)^2 over the trajectory [m^2/s^7], per axis, shape (3,)."""
        T = np.diff(self.times)
        return np.array([sum(c[:, a] @ _snap_cost(Ti) @ c[:, a] for c, Ti in zip(self.coefficients, T))
                         for a in range(3)])


def minimum_snap(waypoints, times, *, yaw=None, velocities=None, closed=False):
    """The minimum-snap trajectory through waypoints at given times: rest to rest, through given
    velocities, or closed (periodic).

    Each axis (and the yaw) is a piecewise polynomial of degree 7 that passes through the waypoints,
    has continuous derivatives up to the snap at the interior waypoints, and minimises the integral
    of the squared snap. That is a quadratic programme with equality constraints only; its KKT
    system is solved once per axis. Where no velocity is fixed, the optimum is in fact continuous to
    the sixth derivative. The ends:

    * default (``velocities=None``, ``closed=False``): at rest, velocity, acceleration and jerk zero
      at the first and last waypoint;
    * ``velocities`` given: the velocity is fixed wherever its row is finite (an interior waypoint
      too; the path stays continuous to the snap there) and free where it is NaN; at the first and
      last waypoint acceleration and jerk stay zero (steady flight at that velocity, level and not
      turning, in the rigid-body model), so zero end velocities give the default path;
    * ``closed=True``: the last waypoint must equal the first, and the path joins the end to the
      start with derivatives up to the snap continuous (the sixth too, where no velocity is fixed):
      a periodic path, which the trajectory repeats when called beyond its last time.

    Parameters
    ----------
    waypoints : array_like, shape (K, 3)
        Positions [m], K >= 2 (K >= 3 with ``closed``).
    times : array_like, shape (K,)
        Times [s] at which to pass them, strictly increasing.
    yaw : None, float or array_like, shape (K,), optional
        Yaw [rad]: None for zero, one number for a constant yaw, or one per waypoint (interpolated
        by the same minimum-snap rule, with zero yaw rate at the ends of an open path; for a closed
        path the yaw's derivatives are periodic, its value at the last waypoint is as given).
    velocities : None or array_like, shape (K, 3), optional
        Velocities [m/s] at the waypoints; NaN (per entry) leaves a component free. None: rest at
        both ends of an open path, free elsewhere.
    closed : bool, optional
        Join the last waypoint to the first smoothly (default False). With ``velocities``, the first
        and the last row describe the same point: give one, or two equal ones.

    Returns
    -------
    MinimumSnapTrajectory
        Callable at t (float or array) returning a ``FlatSample`` for ``flat_state``.

    Raises
    ------
    ValueError
        Naming the argument: waypoints or times not finite or of the wrong shape, fewer than two
        waypoints (three when closed), times not strictly increasing, yaw of the wrong shape,
        velocities infinite or of the wrong shape, a closed path whose last waypoint is not its
        first or whose first and last velocities differ, closed not a bool.

    See Also
    --------
    feasibility : whether a vehicle can fly the path (rotor speeds, thrust, tilt, body rates).

    References
    ----------
    Mellinger and Kumar (2011); Richter, Bry and Roy (2013), who solve the same problem in closed form
    and also fix or free derivatives at the waypoints.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import minimum_snap
    >>> traj = minimum_snap([[0, 0, 1], [1, 0, 1], [1, 1, 1]], [0, 1, 2])
    >>> bool(np.allclose(traj(1.0).r, [1, 0, 1]))
    True

    A square flown round and round, passing the first corner at 1 m/s along e_1:

    >>> square = [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1], [0, 0, 1]]
    >>> v = np.full((5, 3), np.nan)
    >>> v[0] = [1.0, 0.0, 0.0]
    >>> loop = minimum_snap(square, [0, 1, 2, 3, 4], velocities=v, closed=True)
    >>> bool(np.allclose(loop(4.0).v, [1, 0, 0]) and np.allclose(loop(5.0).r, [1, 0, 1]))
    True
    """
    W = finite_array("waypoints", waypoints).copy()
    if W.ndim != 2 or W.shape[1] != 3 or W.shape[0] < 2:
        raise ValueError(f"waypoints must have shape (K, 3) with K >= 2 [m], got shape {W.shape}")
    K = W.shape[0]
    t = finite_array("times", times).copy()
    if t.shape != (K,):
        raise ValueError(f"times must have shape ({K},), one per waypoint [s], got shape {t.shape}")
    if not (np.diff(t) > 0).all():
        raise ValueError(f"times must be strictly increasing [s], got {t.tolist()}")
    if yaw is None:
        y = np.zeros(K)
    else:
        y = finite_array("yaw", yaw).copy()
        if y.ndim == 0:
            y = np.full(K, float(y))
        elif y.shape != (K,):
            raise ValueError(f"yaw must be one number or shape ({K},) [rad], got shape {y.shape}")
    if not isinstance(closed, (bool, np.bool_)):
        raise ValueError(f"closed must be True or False, got {closed!r}")
    closed = bool(closed)
    if closed:
        if K < 3:
            raise ValueError(f"waypoints: a closed path needs K >= 3 waypoints (the last equal to the first), got {K}")
        gap = float(np.abs(W[-1] - W[0]).max())
        if gap > 1e-9 * max(1.0, float(np.abs(W).max())):
            raise ValueError(f"waypoints: with closed=True the last waypoint must equal the first (the path returns "
                             f"to it), got {W[0].tolist()} and {W[-1].tolist()} [m]")
    V = _velocities(velocities, K, closed)
    values = np.column_stack([W, y])
    yaw_rates = np.full(K, np.nan)
    if not closed:
        yaw_rates[[0, -1]] = 0.0
    rates = np.column_stack([V, yaw_rates])
    if closed:
        rates[-1] = np.nan  # the wrap's velocity is carried by row 0
    coeffs = _solve(np.diff(t), values, rates, closed)
    for arr in (t, W, y, V, coeffs):
        arr.setflags(write=False)
    return MinimumSnapTrajectory(times=t, waypoints=W, yaw=y, coefficients=coeffs, velocities=V, closed=closed)


def _velocities(velocities, K, closed):
    """The velocity constraints (K, 3) [m/s], NaN where free, checked; closed paths carry them at row 0."""
    if velocities is None:
        V = np.full((K, 3), np.nan)
        if not closed:
            V[[0, -1]] = 0.0
        return V
    try:
        V = np.array(velocities, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"velocities must be an array of shape ({K}, 3) [m/s] (NaN for free), "
                         f"got {velocities!r}") from None
    if V.shape != (K, 3):
        raise ValueError(f"velocities must have shape ({K}, 3), one row per waypoint [m/s], got shape {V.shape}")
    if np.isinf(V).any():
        raise ValueError("velocities must be finite or NaN (NaN leaves a component free), got an infinite entry")
    if closed:
        first, last = V[0], V[-1]
        both = np.isfinite(first) & np.isfinite(last)
        if (np.abs(first[both] - last[both]) > 1e-12 * np.maximum(1.0, np.abs(first[both]))).any():
            raise ValueError(f"velocities: with closed=True the first and last rows are the same point and must "
                             f"agree, got {first.tolist()} and {last.tolist()} [m/s]")
        V[0] = V[-1] = np.where(np.isfinite(first), first, last)
    return V
