# The cascaded PID of flight stacks (PX4, Betaflight): position -> velocity -> attitude -> body rate
# -> mixer, each loop sampled at its own rate, with a filtered derivative, integral anti-windup by
# back-calculation, an attitude error taken on the rotation, and a mixer that gives up yaw first.
"""``CascadedPID``: a multi-rate cascaded PID controller for any ``MultirotorParams``."""

import numpy as np

from ._validate import finite_array
from ._warnings import check_angles
from .kinematics import body_rates, rotation_matrix
from .mixer import Mixer, speed_limits_of
from .model import hover_state
from .params import as_multirotor
from .pid_design import PIDGains, cascade_loops, design_gains

__all__ = ["CascadedPID", "quaternion_attitude_error"]

_LOOPS = ("rate", "attitude", "velocity", "position")


def quaternion_attitude_error(R, R_d):
    """The attitude error e = 2 sgn(q_w) q_v of the rotation R^T R_d from R to R_d, body axes [rad].

    q = (q_w, q_v) is the unit quaternion of R_e = R^T R_d; e = 2 sin(a/2) n for a rotation by the
    angle a about the unit axis n, taken the short way round (a <= pi). For small errors e is the
    rotation vector a n; it never changes sign before a = pi, unlike differences of Euler angles.

    Parameters
    ----------
    R, R_d : ndarray, shape (3, 3) or (..., 3, 3)
        The attitude and the desired attitude (body to stationary frame).

    Returns
    -------
    ndarray, shape (3,) or (..., 3)
    """
    Re = np.swapaxes(R, -1, -2) @ R_d
    tr = np.trace(Re, axis1=-2, axis2=-1)
    w = 0.5 * np.sqrt(np.clip(1.0 + tr, 0.0, None))
    v = 0.5 * np.stack([Re[..., 2, 1] - Re[..., 1, 2], Re[..., 0, 2] - Re[..., 2, 0],
                        Re[..., 1, 0] - Re[..., 0, 1]], axis=-1)  # = 2 w q_v
    small = w > 1e-3
    with np.errstate(divide="ignore", invalid="ignore"):
        qv = np.where(small[..., None], v / np.where(small, 2 * w, 1.0)[..., None], 0.0)
    if not np.all(small):  # near a half turn: q_v from the diagonal, its sign from the skew part
        diag = np.stack([Re[..., i, i] for i in range(3)], axis=-1)
        mag = 0.5 * np.sqrt(np.clip(1.0 + 2 * diag - tr[..., None], 0.0, None))
        sign = np.where(v >= 0, 1.0, -1.0)
        qv = np.where(small[..., None], qv, mag * sign)
    return 2.0 * qv


def _cross(a, b):
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _desired_rotation(a_des, psi_d):
    """R_d whose third axis is along a_des and whose first axis points to yaw psi_d, shape (..., 3, 3)."""
    b3 = a_des / np.linalg.norm(a_des, axis=-1, keepdims=True)
    b1c = np.stack([np.cos(psi_d) + 0 * b3[..., 0], np.sin(psi_d) + 0 * b3[..., 0], 0 * b3[..., 0]], axis=-1)
    b2 = _cross(b3, b1c)
    b2 /= np.linalg.norm(b2, axis=-1, keepdims=True)
    return np.stack([_cross(b2, b3), b2, b3], axis=-1)


class CascadedPID:
    r"""A cascaded PID flight controller, each loop sampled at its own rate; designed for a vehicle.

    The loops, outermost first (stationary axes x, y, z for the first two, body axes after):

    * position (P): v_sp = K_p,pos (r_ref - r);
    * velocity (PI, optional D): a_sp = K_p e_v + I + D, e_v = v_sp - v, limited to the thrust the
      rotors can give and to ``max_tilt``; the thrust vector m (a_sp + g e_3) sets the desired
      attitude R_d (its third axis along the thrust, its first towards the yaw psi_ref) and the
      thrust T = m (a_sp + g e_3) . b_3 along the present body axis b_3;
    * attitude (P): Omega_sp = K_p,att e_R with e_R = 2 sgn(q_w) q_v, q the quaternion of
      R^T R_d (``quaternion_attitude_error``): the error on the rotation itself, not on Euler angles;
    * body rate (PID): tau = K_p e + I + D, e = Omega_sp - Omega, the derivative on the measured
      rate through a first-order filter;
    * mixer (``Mixer``): the allocation inverse, thrust, then roll/pitch, then yaw, within the
      rotor limits.

    Each PID of period T updates, at sample k (backward-Euler discretisation of
    D(s) = -K_d s / (T_f s + 1) Y(s) and of the integral, with back-calculation anti-windup):

    .. math::

        D_k = \frac{T_f}{T_f + T} D_{k-1} - \frac{K_d}{T_f + T} (y_k - y_{k-1}),

    .. math::

        v_k = K_p e_k + I_k + D_k, \qquad
        I_{k+1} = I_k + T \left(K_i e_k + \frac{\bar v_k - v_k}{T_t}\right),

    where bar v is the output after its limit (the torque the mixer delivered; the acceleration
    within the thrust and tilt limits) and T_t the tracking time, sqrt(T_i T_d) with a derivative,
    T_i = K_p / K_i without (Åström and Hägglund, *Advanced PID Control*, Sec. 3.5).

    How to run it. The controller is a function ``u(t, x)`` that carries its own state and its
    own clock: its samples fall at t_0 + k / rates[0], t_0 the time of its first call; the
    attitude loop runs at every (rates[0] / rates[1])-th sample, position and velocity at every
    (rates[0] / rates[2])-th, and between samples the last output is held. Exact sampled-data
    runs: ``simulate(x0, ctrl, span, params, sample_time=1 / rates[0])`` (one call per sample);
    ``simulate_batch(X0, ctrl, span, params, dt=1 / rates[0])`` runs one controller per member,
    the state carried per row. With an adaptive solver (``simulate`` without ``sample_time``,
    ``simulate_rotation_matrix``) a call earlier than the last sample (a rejected step) rolls the
    state back to that sample, so the result does not depend on the solver's trial steps; a call
    earlier than anything remembered, or with a different batch shape, starts afresh (``reset``).

    Parameters
    ----------
    params : MultirotorParams, QuadParams or mapping
        The vehicle; kept as ``.params``.
    rate_gains, attitude_gains, velocity_gains, position_gains : PIDGains, optional
        Default: ``design_gains(params, crossovers, rates)``, loop shaping on the linearisation.
    rates : (float, float, float), optional
        Sample rates of the rate, attitude and translation loops [Hz]; the first must be an
        integer multiple of the others. Default (500, 250, 50).
    x_ref : array_like, shape (12,), optional
        The hover point to hold (position r_ref and yaw psi_ref; rates, tilt and velocity zero).
        Default ``hover_state(params=params)``.
    speed_limits : (float, float), optional
        Rotor speed range (omega_min, omega_max) [speed unit]; default the vehicle's
        ``speed_limits`` if it has them, else omega >= 0 only.
    crossovers : dict, optional
        Crossovers of the default design [rad/s], as ``quadlib.pid_design.DEFAULT_CROSSOVERS``.
    max_tilt : float, optional
        Largest tilt the velocity loop asks for [rad], in (0, pi/2); None (the default) means 35 degrees.
    anti_windup : bool, optional
        Back-calculation on the integrators (default True); False integrates plainly.

    Attributes
    ----------
    params, gains (dict of PIDGains), rates, x_ref, mixer, setpoints (the held loop outputs)

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import CascadedPID, PAPER_PARAMS, simulate
    >>> ctrl = CascadedPID(PAPER_PARAMS)
    >>> x0 = ctrl.x_ref.copy(); x0[5] = np.radians(20.0); x0[6] = 1.0
    >>> res = simulate(x0, ctrl, (0.0, 5.0), sample_time=1 / ctrl.rates[0], rtol=1e-6, atol=1e-8)
    >>> bool(np.abs(res.r[-1] - ctrl.x_ref[6:9]).max() < 0.01)
    True
    """

    n_states = 0

    def __init__(self, params, *, rate_gains=None, attitude_gains=None, velocity_gains=None, position_gains=None,
                 rates=(500.0, 250.0, 50.0), x_ref=None, speed_limits=None, crossovers=None,
                 max_tilt=None, anti_windup=True):
        self.params = params
        mp = as_multirotor(params)
        self._mp = mp
        r = finite_array("rates", rates)
        if r.shape != (3,) or (r <= 0).any():
            raise ValueError(f"rates must be three positive rates [Hz] (rate, attitude, translation loops), got {rates!r}")
        ratios = r[0] / r[1:]
        if (np.abs(ratios - np.round(ratios)) > 1e-9 * ratios).any() or (np.round(ratios) < 1).any():
            raise ValueError(f"rates: the rate loop's rate must be an integer multiple of the others, got {rates!r}")
        self.rates = tuple(float(v) for v in r)
        self._every = tuple(int(round(v)) for v in ratios)
        self.x_ref = hover_state(params=params)[:12] if x_ref is None else finite_array("x_ref", x_ref).copy()
        if self.x_ref.shape != (12,):
            raise ValueError(f"x_ref must have shape (12,), got shape {self.x_ref.shape}")
        check_angles("x_ref", self.x_ref[3:6])
        if np.abs(self.x_ref[[0, 1, 2, 4, 5, 9, 10, 11]]).max() > 0:
            raise ValueError("x_ref must be a hover point: zero rates, pitch, roll and velocity (any r and psi)")
        max_tilt = np.radians(35.0) if max_tilt is None else max_tilt
        if not 0 < max_tilt < np.pi / 2:
            raise ValueError(f"max_tilt must lie in (0, pi/2) [rad], got {max_tilt!r}")
        self.max_tilt = float(max_tilt)
        self.anti_windup = bool(anti_windup)
        self.speed_limits = speed_limits_of(params, speed_limits)
        self.mixer = Mixer(params, self.speed_limits)
        lo, hi = self.mixer.thrust_range
        self._az_range = (lo / mp.m - mp.g, hi / mp.m - mp.g)
        self._tan_tilt = np.tan(self.max_tilt)
        self._g_vec = np.array([0.0, 0.0, mp.g])
        given = dict(rate=rate_gains, attitude=attitude_gains, velocity=velocity_gains, position=position_gains)
        design = design_gains(params, crossovers, self.rates) if any(g is None for g in given.values()) else {}
        self.gains = {}
        for loop in _LOOPS:
            g = given[loop] if given[loop] is not None else design[loop]
            if not isinstance(g, PIDGains):
                raise ValueError(f"{loop}_gains must be a PIDGains, got {type(g).__name__}")
            self.gains[loop] = g
        self._c = self._coefficients()
        self.reset()

    # -- analysis ---------------------------------------------------------------------------
    def loops(self, hold=True):
        """The open loops L(s) of the cascade as python-control transfer functions.

        Keys ``(loop, axis)`` with loop in "rate", "attitude", "velocity", "position"; each
        loop's plant is the loop inside it, closed, with the zero-order hold of its rate as a delay
        T/2 (``hold=False``: without holds). See ``quadlib.pid_design.cascade_loops``.
        """
        return cascade_loops(self.params, self.gains, self.rates, hold)

    # -- the clock and the state ------------------------------------------------------------
    def reset(self):
        """Forget the state and the clock: the next call starts a new run."""
        self._state = None
        self._t0 = None
        self._k = -1
        self._history = {}

    @property
    def setpoints(self):
        """The held outputs of the loops at the last sample: dict of ``v_sp`` [m/s], ``a_sp`` [m/s^2],
        ``Omega_sp`` [rad/s], ``thrust`` [N], ``torque`` [N m], ``u`` [unit^2]; None before the first call."""
        if self._state is None:
            return None
        return {k: self._state[k].copy() for k in ("v_sp", "a_sp", "Omega_sp", "thrust", "torque", "u")}

    def _fresh(self, shape):
        z3 = np.zeros(shape + (3,))
        return dict(I_rate=z3.copy(), D_rate=z3.copy(), y_rate=None, I_vel=z3.copy(), D_vel=z3.copy(), y_vel=None,
                    v_sp=z3.copy(), a_sp=z3.copy(), Omega_sp=z3.copy(), thrust=np.zeros(shape), torque=z3.copy(),
                    u=np.zeros(shape + (self._mp.n,)))

    def __call__(self, t, x):
        """Squared rotor speeds u [unit^2], shape (n,) or (N, n), for the state(s) x, shape (12,) or (N, 12)."""
        x = np.asarray(x, dtype=float)[..., :12]
        T = 1.0 / self.rates[0]
        t = float(t)
        if self._state is None or self._state["u"].shape[:-1] != x.shape[:-1] or t < self._t0 - 1e-9 * T:
            self.reset()
            self._t0 = t
            self._state = self._fresh(x.shape[:-1])
        k = int(np.floor((t - self._t0) / T + 1e-6))
        at_sample = abs(t - self._t0 - k * T) <= 1e-6 * T
        if k < self._k or (k == self._k and at_sample):  # a step retried, or the same instant again
            if k not in self._history:
                self.reset()
                return self(t, x)
            self._state = self._copy(self._history[k])
            self._k = k - 1
        while self._k < k:
            self._k += 1
            self._history[self._k] = self._copy(self._state)
            self._sample(self._k, x)
        for old in [j for j in self._history if j < k - 64]:
            del self._history[old]
        return self._state["u"].copy()

    @staticmethod
    def _copy(state):
        return {k: (None if v is None else v.copy()) for k, v in state.items()}

    # -- one sample of the cascade ----------------------------------------------------------
    def _coefficients(self):
        """Per loop: kp, ki, the derivative's filter coefficients and 1/T_t, arrays of shape (3,)."""
        out = {}
        for loop, T in (("rate", 1.0 / self.rates[0]), ("velocity", 1.0 / self.rates[2])):
            g = self.gains[loop]
            kp, ki, kd, tf = (g.array(n) for n in ("kp", "ki", "kd", "tf"))
            has_i, has_d = ki > 0, kd > 0
            Ti = np.where(has_i, kp / np.where(has_i, ki, 1.0), np.inf)
            Td = kd / np.where(kp > 0, kp, 1.0)
            Tt = np.where(has_d, np.sqrt(Ti * Td), Ti)
            inv_tt = np.where(has_i & self.anti_windup, 1.0 / np.where(has_i, Tt, 1.0), 0.0)
            out[loop] = dict(kp=kp, ki=ki, a=np.where(has_d, tf / (tf + T), 0.0), b=np.where(has_d, kd / (tf + T), 0.0),
                             inv_tt=inv_tt, T=T, any_d=bool(has_d.any()))
        out["attitude"] = self.gains["attitude"].array("kp")
        out["position"] = self.gains["position"].array("kp")
        return out

    def _sample(self, k, x):
        s, mp, c = self._state, self._mp, self._c
        if k % self._every[1] == 0:
            self._translation(s, x, c["velocity"])
        if k % self._every[0] == 0:
            R = rotation_matrix(x[..., 3], x[..., 4], x[..., 5])
            a_des = s["a_sp"] + self._g_vec
            R_d = _desired_rotation(a_des, self.x_ref[3])
            s["Omega_sp"] = c["attitude"] * quaternion_attitude_error(R, R_d)
            s["thrust"] = np.maximum(mp.m * (a_des * R[..., :, 2]).sum(axis=-1), 0.0)
        Omega = body_rates(x)
        cr = c["rate"]
        e = s["Omega_sp"] - Omega
        tau, s["D_rate"] = self._pid_output(cr, e, Omega, s["I_rate"], s["D_rate"], s["y_rate"])
        u = self.mixer(np.concatenate([np.asarray(s["thrust"])[..., None], tau], axis=-1))
        s["I_rate"] = self._pid_integrate(cr, e, s["I_rate"], tau, self.mixer.wrench(u)[..., 1:])
        s["y_rate"], s["torque"], s["u"] = Omega, tau, u

    def _translation(self, s, x, cv):
        s["v_sp"] = self._c["position"] * (self.x_ref[6:9] - x[..., 6:9])
        v = x[..., 9:12]
        e = s["v_sp"] - v
        a, s["D_vel"] = self._pid_output(cv, e, v, s["I_vel"], s["D_vel"], s["y_vel"])
        a_sat = self._limit_acc(a)
        s["I_vel"] = self._pid_integrate(cv, e, s["I_vel"], a, a_sat)
        s["y_vel"], s["a_sp"] = v, a_sat

    def _limit_acc(self, a):
        """a_sp within the thrust range of the rotors (vertical) and the tilt limit (horizontal)."""
        az = np.minimum(np.maximum(a[..., 2], self._az_range[0]), self._az_range[1])
        h = a[..., :2]
        h_max = (az + self._mp.g) * self._tan_tilt
        norm = np.sqrt((h * h).sum(axis=-1))
        scale = np.minimum(1.0, h_max / np.maximum(norm, 1e-300))
        return np.concatenate([h * scale[..., None], az[..., None]], axis=-1)

    @staticmethod
    def _pid_output(c, e, y, I, D, y_prev):
        """v_k = K_p e_k + I_k + D_k, with D_k = a D_{k-1} - b (y_k - y_{k-1}); returns (v_k, D_k)."""
        if c["any_d"]:
            D = c["a"] * D - c["b"] * (y - (y if y_prev is None else y_prev))
        return c["kp"] * e + I + D, D

    @staticmethod
    def _pid_integrate(c, e, I, v, v_sat):
        """I_{k+1} = I_k + T (K_i e_k + (v_sat - v) / T_t)."""
        return I + c["T"] * (c["ki"] * e + (v_sat - v) * c["inv_tt"])
