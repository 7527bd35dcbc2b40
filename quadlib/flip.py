# A flip as a flat-output reference: the thrust direction turns once over the top in a vertical plane while
# the thrust stays positive, from hover to hover, so the flatness map on SO(3) is regular all the way.
"""A flip reference: pitch through 360 degrees from hover to hover, with the specific thrust never zero."""

from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from math import comb, cos, isfinite, pi, sin

import numpy as np
from numpy.polynomial import chebyshev, legendre

from ._validate import finite_array
from .flatness import FlatSample
from .params import PAPER_PARAMS, vehicle_of

__all__ = ["FlipTrajectory", "flip_trajectory", "sin_power_cosines"]

#: The rotation rate is proportional to sin^(2 ROTATION_POWER)(pi tau): it and its first 2 ROTATION_POWER - 1
#: derivatives vanish at both ends, so the flip starts and ends in hover with zero jerk and snap.
ROTATION_POWER = 3

#: Pieces and degree of the Chebyshev expansions that integrate the acceleration to velocity and position.
_PIECES, _DEGREE = 32, 16


def sin_power_cosines(k):
    """Coefficients b_0..b_k with sin^(2k)(x) = sum_j b_j cos(2 j x) (binomial expansion of ((e^ix - e^-ix)/2i)^2k).

    Parameters
    ----------
    k : int
        Half the power, k >= 0.

    Returns
    -------
    ndarray, shape (k + 1,)
        b_0 = C(2k, k) / 4^k, b_j = 2 (-1)^j C(2k, k - j) / 4^k for j >= 1.
    """
    if not (isinstance(k, (int, np.integer)) and k >= 0):
        raise ValueError(f"k must be a nonnegative integer, got {k!r}")
    b = np.array([(1 if j == 0 else 2) * (-1) ** j * comb(2 * k, k - j) for j in range(k + 1)], dtype=float)
    return b / 4.0**k


def _harmonics(cosines, step):
    """sum_j cosines[j] cos(2 j x) with x = step pi tau, as coefficients of cos(2 pi n tau), n = 0..step (len - 1)."""
    out = np.zeros(step * (len(cosines) - 1) + 1)
    out[::step] = cosines
    return out


@dataclass(frozen=True)
class FlipTrajectory:
    """A flip from hover to hover in the vertical plane of the heading; call it at t for the flat sample.

    With tau = (t - t_start) / duration in [0, 1], h = (cos heading, sin heading, 0) and the thrust
    direction n = sin(theta) h + cos(theta) e_3, the specific thrust is

        a + g e_3 = c(tau) n(theta(tau)),
        theta = 2 pi sigma(tau),  sigma' = sin^6(pi tau) / (5/16),
        c = g (1 + climb sin^4(2 pi tau) - (1 - min_thrust) sin^8(pi tau)),

    so theta turns from 0 to 2 pi, fastest at the top, where c = min_thrust g. ``climb`` is chosen so
    that the vertical velocity returns to zero; by the symmetry of c and theta about tau = 1/2 the
    horizontal velocity and the height return too. The velocity and position are the acceleration
    integrated by piecewise Chebyshev expansions (to rounding).

    Attributes
    ----------
    start : ndarray, shape (3,)
        Hover position before the flip [m].
    end : ndarray, shape (3,)
        Hover position after it [m] (moved along h, same height).
    duration, t_start : float
        Duration of the flip and its start time [s].
    heading : float
        Yaw [rad], constant; the flip turns about the heading's side axis R_psi e_2.
    min_thrust : float
        c / g at the top [1].
    climb : float
        The coefficient of sin^4(2 pi tau) in c / g [1].
    g : float
        Gravitational acceleration [m/s^2].
    """

    start: np.ndarray
    end: np.ndarray
    duration: float
    t_start: float
    heading: float
    min_thrust: float
    climb: float
    g: float
    _sigma: np.ndarray = field(repr=False)  # coefficients of cos(2 pi n tau) in sigma'
    _thrust: np.ndarray = field(repr=False)  # coefficients of cos(2 pi n tau) in c / g
    _integrals: np.ndarray = field(repr=False)  # (pieces, degree + 3, 4): Chebyshev V1, V3, R1, R3 per piece

    @property
    def t_end(self):
        """t_start + duration [s]."""
        return self.t_start + self.duration

    def _tau(self, t):
        return np.clip((t - self.t_start) / self.duration, 0.0, 1.0)

    def pitch(self, t):
        """The turn theta of the thrust direction [rad], its rate [rad/s] and acceleration [rad/s^2] at t.

        Returns
        -------
        ndarray, shape t.shape + (3,)
            theta from 0 (before the flip) to 2 pi (after it); for ``heading`` 0 the flat attitude is
            R_y(theta), the body rates (0, dtheta/dt, 0).
        """
        tau = self._tau(finite_array("t", t))
        return _series(self._sigma, tau, 2 * pi, self.duration, integrate=True)

    def thrust(self, t):
        """The specific thrust c = norm(a + g e_3) [m/s^2] and its first two time derivatives, shape t.shape + (3,)."""
        tau = self._tau(finite_array("t", t))
        return _series(self._thrust, tau, self.g, self.duration)

    def __call__(self, t):
        """The flat sample at t (float or array): fields of shape t.shape + (3,), yaw t.shape.

        Before ``t_start`` the vehicle hovers at ``start``, after ``t_end`` at ``end``.
        """
        if isinstance(t, (float, int)) and t - t == 0:  # also numpy's float64
            return self._sample(float(t))
        t = finite_array("t", t)
        tau = self._tau(t)
        th, dth, ddth = np.moveaxis(_series(self._sigma, tau, 2 * pi, self.duration, integrate=True), -1, 0)
        c, dc, ddc = np.moveaxis(_series(self._thrust, tau, self.g, self.duration), -1, 0)
        h = np.array([cos(self.heading), sin(self.heading), 0.0])
        e3 = np.array([0.0, 0.0, 1.0])
        s_, c_ = np.sin(th)[..., None], np.cos(th)[..., None]
        n = s_ * h + c_ * e3
        dn = c_ * h - s_ * e3  # dn/dtheta
        c, dc, ddc, dth, ddth = (q[..., None] for q in (c, dc, ddc, dth, ddth))
        a = c * n - self.g * e3
        j = dc * n + c * dth * dn
        s = (ddc - c * dth**2) * n + (2 * dc * dth + c * ddth) * dn
        V1, V3, R1, R3 = np.moveaxis(_clenshaw(self._integrals, tau), -1, 0)
        T, g = self.duration, self.g
        v = g * T * (V1[..., None] * h + V3[..., None] * e3)
        r = self.start + g * T**2 * (R1[..., None] * h + R3[..., None] * e3)
        before, after = (t <= self.t_start)[..., None], (t >= self.t_end)[..., None]
        hover = before | after
        a, j, s, v = (np.where(hover, 0.0, q) for q in (a, j, s, v))
        r = np.where(before, self.start, np.where(after, self.end, r))
        zero = np.zeros(t.shape)
        return FlatSample._trusted(r, v, a, j, s, zero + self.heading, zero, zero)


    def _sample(self, t):
        """The flat sample at one float t, in Python floats (the path that ``simulate`` takes)."""
        if not self.t_start < t < self.t_end:  # hovering, exactly
            z = np.zeros(3)
            return FlatSample._trusted((self.start if t <= self.t_start else self.end).copy(), z, z.copy(),
                                       z.copy(), z.copy(), self.heading, 0.0, 0.0)
        T, g = self.duration, self.g
        tau = (t - self.t_start) / T
        sig, c_, pieces, (ch, sh) = self._fast
        th = sig[0] * tau
        dth = ddth = c = dc = ddc = 0.0
        for n, k in enumerate(sig):
            w = 2 * pi * n
            cw, sw = cos(w * tau), sin(w * tau)
            if n:
                th += k * sw / w
            dth += k * cw
            ddth -= k * w * sw
        for n, k in enumerate(c_):
            w = 2 * pi * n
            cw, sw = cos(w * tau), sin(w * tau)
            c += k * cw
            dc -= k * w * sw
            ddc -= k * w * w * cw
        th, dth, ddth = 2 * pi * th, 2 * pi * dth / T, 2 * pi * ddth / T**2
        c, dc, ddc = g * c, g * dc / T, g * ddc / T**2
        P = len(pieces)
        i = min(int(tau * P), P - 1)
        x = 2.0 * (tau * P - i) - 1.0
        b1 = [0.0] * 4
        b2 = [0.0] * 4
        coef = pieces[i]
        for k in range(len(coef) - 1, 0, -1):
            ck = coef[k]
            b1, b2 = [ck[m] + 2.0 * x * b1[m] - b2[m] for m in range(4)], b1
        V1, V3, R1, R3 = (coef[0][m] + x * b1[m] - b2[m] for m in range(4))
        sn, cn = sin(th), cos(th)
        A1 = c * sn  # along h
        A3 = c * cn - g
        J1 = dc * sn + c * dth * cn
        J3 = dc * cn - c * dth * sn
        p_, q_ = ddc - c * dth * dth, 2 * dc * dth + c * ddth
        S1 = p_ * sn + q_ * cn
        S3 = p_ * cn - q_ * sn
        r0 = self.start
        gT, gT2 = g * T, g * T * T
        return FlatSample._trusted(
            np.array([r0[0] + gT2 * R1 * ch, r0[1] + gT2 * R1 * sh, r0[2] + gT2 * R3]),
            np.array([gT * V1 * ch, gT * V1 * sh, gT * V3]),
            np.array([A1 * ch, A1 * sh, A3]), np.array([J1 * ch, J1 * sh, J3]), np.array([S1 * ch, S1 * sh, S3]),
            self.heading, 0.0, 0.0)

    @cached_property
    def _fast(self):
        """The series as Python lists for ``_sample``: sigma', c / g, the Chebyshev pieces and h."""
        pieces = [[tuple(row) for row in piece] for piece in self._integrals.tolist()]
        return self._sigma.tolist(), self._thrust.tolist(), pieces, (cos(self.heading), sin(self.heading))


def _series(coeffs, tau, scale, T, integrate=False):
    """scale * f(tau), its first and second time derivatives, for f = sum_n coeffs[n] cos(2 pi n tau); with
    ``integrate`` the series is f' and f = coeffs[0] tau + sum_n coeffs[n] sin(2 pi n tau) / (2 pi n)."""
    w = 2 * pi * np.arange(len(coeffs))
    wt = w * np.asarray(tau)[..., None]
    cw, sw = np.cos(wt), np.sin(wt)
    if integrate:
        k = coeffs[1:] / w[1:]
        f = coeffs[0] * tau + sw[..., 1:] @ k
        df = cw @ coeffs
        ddf = -(sw * w) @ coeffs
    else:
        f = cw @ coeffs
        df = -(sw * w) @ coeffs
        ddf = -(cw * w**2) @ coeffs
    return scale * np.stack([f, df / T, ddf / T**2], axis=-1)


def _clenshaw(pieces, tau):
    """The piecewise Chebyshev series at tau in [0, 1], shape tau.shape + (columns,)."""
    tau = np.asarray(tau)
    P = pieces.shape[0]
    i = np.minimum((tau * P).astype(int), P - 1)
    x = 2.0 * (tau * P - i) - 1.0
    c = pieces[i]  # tau.shape + (degree, columns)
    x = x[..., None]
    b1 = b2 = 0.0
    for k in range(c.shape[-2] - 1, 0, -1):
        b1, b2 = c[..., k, :] + 2.0 * x * b1 - b2, b1
    return c[..., 0, :] + x * b1 - b2


def _fit_integrals(f):
    """Chebyshev pieces of int_0^tau f and int_0^tau int_0^s f on [0, 1], f vectorised returning (..., 2).

    On each of the pieces f is interpolated at the Chebyshev points of the first kind (the discrete
    cosine transform), integrated term by term (``chebint``) and the constants chained from piece to
    piece, so that both integrals are continuous. Coefficients are in each piece's own x in [-1, 1]."""
    P, D = _PIECES, _DEGREE
    x = chebyshev.chebpts1(D + 1)  # (D + 1,)
    tau = (np.arange(P)[:, None] + (x[None, :] + 1) / 2) / P  # (P, D + 1)
    values = f(tau)  # (P, D + 1, 2)
    T = chebyshev.chebvander(x, D)  # (D + 1, D + 1)
    coef = 2.0 / (D + 1) * np.einsum("nk,pnc->pkc", T, values)
    coef[:, 0] /= 2
    tail = np.abs(coef[:, -3:]).max() / max(np.abs(coef).max(), 1.0)
    if tail > 1e-13:  # not resolved to rounding: the design in flip_trajectory never gets here
        raise RuntimeError(f"the flip's acceleration is not resolved by degree {D} (tail {tail:.1e})")
    h = 1.0 / (2 * P)  # dtau / dx
    V = np.moveaxis(chebyshev.chebint(np.moveaxis(coef, 1, 0), 1, lbnd=-1, scl=h), 0, 1)  # zero at each left end
    R = np.moveaxis(chebyshev.chebint(np.moveaxis(V, 1, 0), 1, lbnd=-1, scl=h), 0, 1)
    # chain the constants: V_i += V0_i; R_i += R0_i + V0_i (x + 1) h, with x + 1 = T_0 + T_1
    V_end, R_end = V.sum(axis=1), R.sum(axis=1)  # at x = 1, where every T_k is 1: (P, 2)
    V0 = np.concatenate([np.zeros((1, 2)), np.cumsum(V_end, axis=0)[:-1]])
    R0 = np.concatenate([np.zeros((1, 2)), np.cumsum(R_end + 2 * h * V0, axis=0)[:-1]])
    V[:, 0] += V0
    R[:, 0] += R0 + h * V0
    R[:, 1] += h * V0
    out = np.zeros((P, D + 3, 4))
    out[:, : D + 2, :2], out[:, :, 2:] = V, R
    return out


@lru_cache(maxsize=1)
def _gauss_legendre(n=200):
    """Nodes and weights on [0, 1]; exact for polynomials of degree 2 n - 1, to rounding here."""
    x, w = legendre.leggauss(n)
    return (x + 1) / 2, w / 2


def flip_trajectory(start=(0.0, 0.0, 3.0), *, duration=1.0, min_thrust=0.5, heading=0.0, t_start=0.0,
                    params=PAPER_PARAMS):
    """A flip from hover to hover: the thrust direction turns once over the top, the thrust never vanishes.

    The vehicle climbs with its thrust up, turns about the heading's side axis with the thrust reduced
    to ``min_thrust`` g while upside down (there it accelerates downwards at (1 + min_thrust) g), and
    brakes with its thrust up again, ending at rest at the same height, moved forward along the
    heading. The specific thrust a + g e_3 is never zero, so the flatness map on SO(3)
    (``flat_attitude``) is regular throughout; the Euler-angle model is not: its kinematics divides by
    cos(theta), singular at theta = +-pi/2. See ``FlipTrajectory`` for the profile.

    Parameters
    ----------
    start : array_like, shape (3,)
        Hover position [m] before the flip.
    duration : float
        Duration of the flip [s], > 0.
    min_thrust : float
        The specific thrust at the top as a fraction of g, in (0, 1].
    heading : float
        Constant yaw [rad]; the flip turns in the vertical plane of the heading (forward flip).
    t_start : float
        Time [s] at which the flip starts (hover before).
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        For the gravitational acceleration g (default ``PAPER_PARAMS``).

    Returns
    -------
    FlipTrajectory
        Callable at t (float or array) returning a ``FlatSample``.

    Raises
    ------
    ValueError
        Naming the argument: start not finite or not shape (3,); duration not positive; min_thrust not
        in (0, 1]; heading or t_start not finite.

    References
    ----------
    Lupashin et al. (2010) fly flips in phases (accelerate, start the rotation, coast with low thrust,
    stop the rotation, recover); this profile runs them together smoothly so that the flatness map applies.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import flip_trajectory
    >>> flip = flip_trajectory()
    >>> bool(flip.thrust(np.linspace(0, 1, 101))[:, 0].min() > 0)  # the thrust never vanishes
    True
    >>> bool(np.allclose(flip(flip.t_end - 1e-9).v, 0.0, atol=1e-8))  # at rest again
    True
    """
    r0 = finite_array("start", start).copy()
    if r0.shape != (3,):
        raise ValueError(f"start must have shape (3,) [m], got shape {r0.shape}")
    values = {}
    for name, value in (("duration", duration), ("min_thrust", min_thrust), ("heading", heading),
                        ("t_start", t_start)):
        try:
            values[name] = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a finite number, got {value!r}") from None
        if not isfinite(values[name]):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    T, mu = values["duration"], values["min_thrust"]
    if not T > 0:
        raise ValueError(f"duration must be positive [s], got {duration!r}")
    if not 0 < mu <= 1:
        raise ValueError(f"min_thrust must be in (0, 1] (a fraction of g at the top), got {min_thrust!r}")
    g = vehicle_of(params).g
    k = ROTATION_POWER
    b = sin_power_cosines(k)
    sigma = _harmonics(b / b[0], 1)  # sigma' = sin^2k(pi tau) / its mean, which is b[0]
    hi = _harmonics(sin_power_cosines(2), 2)  # sin^4(2 pi tau)
    lo = _harmonics(sin_power_cosines(4), 1)  # sin^8(pi tau)
    n = max(len(hi), len(lo))
    hi, lo = np.pad(hi, (0, n - len(hi))), np.pad(lo, (0, n - len(lo)))
    base = -(1 - mu) * lo
    base[0] += 1.0

    def theta(tau):
        return _series(sigma, tau, 2 * pi, 1.0, integrate=True)[..., 0]

    def cosine_series(cf, tau):
        return np.cos(2 * pi * np.arange(len(cf)) * np.asarray(tau)[..., None]) @ cf

    # climb from the vertical velocity: int_0^1 (c / g) cos(theta) - 1 dtau = 0, by Gauss-Legendre (exact here)
    tq, wq = _gauss_legendre()
    cq = np.cos(theta(tq))
    climb = (1.0 - wq @ (cosine_series(base, tq) * cq)) / (wq @ (cosine_series(hi, tq) * cq))
    thrust = base + climb * hi
    grid = np.linspace(0.0, 1.0, 4001)
    if cosine_series(thrust, grid).min() <= 0:  # the design keeps c > 0; a guard, not an expected branch
        raise ValueError(f"min_thrust = {min_thrust!r} gives a thrust profile that vanishes")

    def accel(tau):  # (a . h, a_3) / g
        th = theta(tau)
        c = cosine_series(thrust, tau)
        return np.stack([c * np.sin(th), c * np.cos(th) - 1.0], axis=-1)

    integrals = _fit_integrals(accel)
    R1, R3 = _clenshaw(integrals, np.array(1.0))[2:]
    end = r0 + g * T**2 * (R1 * np.array([cos(values["heading"]), sin(values["heading"]), 0.0]) + [0.0, 0.0, R3])
    for arr in (r0, end, sigma, thrust, integrals):
        arr.setflags(write=False)
    return FlipTrajectory(start=r0, end=end, duration=T, t_start=values["t_start"], heading=values["heading"],
                          min_thrust=mu, climb=float(climb), g=g, _sigma=sigma, _thrust=thrust, _integrals=integrals)
