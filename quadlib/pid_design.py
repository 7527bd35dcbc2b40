# Loop shaping of the cascaded PID on the linearised model: the plant of each loop read off the
# Jacobians of the state equation, a controller shape, and the gain that puts the crossover where
# it was asked for; the loops as python-control transfer functions, with the hold of each rate.
"""Default gains of ``CascadedPID`` by loop shaping, and the python-control systems of its loops."""

from dataclasses import dataclass

import numpy as np

from .allocation import thrust_torque_matrix
from .model import hover_input, hover_state, linearize
from .params import as_multirotor

__all__ = ["PIDGains", "DEFAULT_CROSSOVERS", "LOOP_SHAPES", "plant_gains", "design_gains", "cascade_loops"]

#: Crossover frequencies [rad/s] of the default design, innermost first. Each outer loop crosses
#: over a factor of three to four below the loop inside it (time-scale separation).
DEFAULT_CROSSOVERS = {
    "rate": (60.0, 60.0, 20.0),       # roll, pitch, yaw body rates
    "attitude": (15.0, 15.0, 5.0),    # roll, pitch, yaw
    "velocity": (5.0, 5.0, 5.0),      # stationary x, y, z
    "position": (1.5, 1.5, 1.5),      # stationary x, y, z
}

#: The controller shape of each loop, as ratios to its crossover w_c: the integral corner
#: w_i = Ki/Kp = i * w_c, the derivative corner w_d = Kp/Kd = d * w_c (None: no derivative), and
#: the derivative filter time constant Tf = Kd / (N Kp), N = filter.
LOOP_SHAPES = {
    "rate": dict(i=0.25, d=2.0, filter=5.0),
    "attitude": dict(i=0.0, d=None, filter=None),
    "velocity": dict(i=0.25, d=None, filter=None),
    "position": dict(i=0.0, d=None, filter=None),
}


@dataclass(frozen=True)
class PIDGains:
    """Gains of one loop, one entry per axis, in SI units.

    Parameters
    ----------
    kp, ki, kd : array_like, shape (3,)
        Proportional, integral and derivative gains per axis. Units for the loops of
        ``CascadedPID``: rate loop (body axes 1, 2, 3) [N m/(rad/s)], [N m/rad], [N m s/rad];
        attitude (body axes) [1/s] on the attitude error [rad], giving a rate [rad/s];
        velocity (stationary x, y, z) [1/s], [1/s^2], [1] from m/s to an acceleration [m/s^2];
        position (stationary x, y, z) [1/s] from m to a velocity [m/s].
    tf : array_like, shape (3,)
        Time constant of the derivative's first-order filter [s] (ignored where kd = 0).
    """

    kp: tuple
    ki: tuple = (0.0, 0.0, 0.0)
    kd: tuple = (0.0, 0.0, 0.0)
    tf: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        for name in ("kp", "ki", "kd", "tf"):
            v = np.asarray(getattr(self, name), dtype=float)
            v = np.broadcast_to(v, (3,)) if v.ndim == 0 else v
            if v.shape != (3,) or not np.isfinite(v).all() or (v < 0).any():
                raise ValueError(f"{name} must hold three finite non-negative gains (one per axis), got {getattr(self, name)!r}")
            object.__setattr__(self, name, tuple(float(a) for a in v))
        if any(kd > 0 and tf <= 0 for kd, tf in zip(self.kd, self.tf)):
            raise ValueError(f"tf must be positive [s] on every axis with kd > 0, got kd={self.kd}, tf={self.tf}")

    def array(self, name):
        """The gains ``name`` as an ndarray, shape (3,)."""
        return np.array(getattr(self, name))

    def transfer_function(self, axis):
        """C(s) = kp + ki/s + kd s / (tf s + 1) of one axis, a ``control.TransferFunction``."""
        import control

        s = control.tf("s")
        C = self.kp[axis] + 0 * s
        if self.ki[axis]:
            C = C + self.ki[axis] / s
        if self.kd[axis]:
            C = C + self.kd[axis] * s / (self.tf[axis] * s + 1)
        return control.minreal(C, verbose=False) if self.ki[axis] or self.kd[axis] else C


def plant_gains(params):
    """The plant constants the loops see, read off the Jacobians of the state equation at hover.

    Returns
    -------
    dict
        ``"rate"``: d(dOmega_i/dt)/d tau_i [1/(kg m^2)], shape (3,), body axes 1, 2, 3 (at hover the
        Euler rates are the body rates, phi' = Omega_1, theta' = Omega_2, psi' = Omega_3);
        ``"attitude"``: d(angle')/d(rate) [1], shape (3,); ``"velocity"``: d(dv/dt)/d(tilt) for x
        (pitch) and y (roll) [m/s^2 per rad] and d(dv_3/dt)/dT for z [1/kg], shape (3,);
        ``"position"``: dr'/dv [1], shape (3,).
    """
    x0 = hover_state(params=params)
    A, B = linearize(params, x0, hover_input(params))
    G = B[:12] @ np.linalg.pinv(thrust_torque_matrix(params))  # per (T, tau_1, tau_2, tau_3)
    return {
        "rate": np.array([G[2, 1], G[1, 2], G[0, 3]]),
        "attitude": np.array([A[5, 2], A[4, 1], A[3, 0]]),
        "velocity": np.array([A[9, 4], -A[10, 5], G[11, 0]]),
        "position": np.array([A[6, 9], A[7, 10], A[8, 11]]),
    }


def _hold(T):
    """The zero-order hold of period T as a delay of T/2, second-order Pade approximant."""
    import control

    if T == 0:
        return 1
    return control.tf(*control.pade(T / 2.0, 2))


def _shape(loop, axis, wc, kp, shapes):
    sh = shapes[loop]
    ki = kp * sh["i"] * wc
    kd = kp / (sh["d"] * wc) if sh["d"] else 0.0
    tf = kd / (sh["filter"] * kp) if kd else 0.0
    return ki, kd, tf


def _loop_plants(params, mp, rates, gains, loop):
    """Open-loop plant P(s) of ``loop`` per axis (inner loops closed with their gains), with holds."""
    import control

    s = control.tf("s")
    pg = plant_gains(params)
    T_rate, T_att, T_pos = (1.0 / r for r in rates)
    motor = 1 / (mp.tau_m * s + 1) if mp.tau_m else 1
    plants = []
    for a in range(3):
        P = pg["rate"][a] / s * motor * _hold(T_rate)
        if loop == "rate":
            plants.append(P)
            continue
        L = gains["rate"].transfer_function(a) * P
        P = control.feedback(L, 1) * pg["attitude"][a] / s * _hold(T_att)
        if loop == "attitude":
            plants.append(P)
            continue
        if a < 2:  # x is moved by pitch, y by roll; the controller asks for tilt = a / g
            axis = 1 - a
            L = gains["attitude"].transfer_function(axis) * _loop_plants(params, mp, rates, gains, "attitude")[axis]
            P = control.feedback(L, 1) * (pg["velocity"][a] / mp.g) / s * _hold(T_pos)
        else:  # z: the thrust m a_3 acts directly, through the motors
            P = pg["velocity"][2] * mp.m * motor / s * _hold(T_pos)
        if loop == "velocity":
            plants.append(P)
            continue
        L = gains["velocity"].transfer_function(a) * P
        plants.append(control.feedback(L, 1) * pg["position"][a] / s)
    return plants


def design_gains(params, crossovers=None, rates=(500.0, 250.0, 50.0), shapes=None):
    """Gains of the four loops by loop shaping: each loop's abs(L(j w_c)) = 1 at its chosen crossover.

    Innermost first: the plant of a loop is the loop inside it, closed, followed by the
    integrator the loop acts on and the zero-order hold of its rate (``cascade_loops``). The
    controller has the shape of ``LOOP_SHAPES`` (corners at fixed ratios to w_c) and its gain kp
    is the one that makes abs(C(j w_c) P(j w_c)) = 1.

    Parameters
    ----------
    params : MultirotorParams, QuadParams or mapping
    crossovers : dict, optional
        Crossover [rad/s] per loop and axis, as ``DEFAULT_CROSSOVERS`` (the default); missing loops
        take the defaults.
    rates : (float, float, float), optional
        Rates of the rate, attitude and translation loops [Hz].
    shapes : dict, optional
        As ``LOOP_SHAPES`` (the default).

    Returns
    -------
    dict
        ``{"rate", "attitude", "velocity", "position"}`` -> ``PIDGains``.
    """
    mp = as_multirotor(params)
    wcs = dict(DEFAULT_CROSSOVERS, **(crossovers or {}))
    shapes = dict(LOOP_SHAPES, **(shapes or {}))
    gains = {}
    for loop in ("rate", "attitude", "velocity", "position"):
        unit = [_shape(loop, a, wcs[loop][a], 1.0, shapes) for a in range(3)]
        gains[loop] = PIDGains(kp=(1.0, 1.0, 1.0), ki=[u[0] for u in unit], kd=[u[1] for u in unit],
                               tf=[u[2] for u in unit])
        plants = _loop_plants(params, mp, rates, gains, loop)
        kp = []
        for a in range(3):
            L1 = gains[loop].transfer_function(a) * plants[a]
            kp.append(1.0 / abs(complex(L1(1j * wcs[loop][a]))))
        shaped = [_shape(loop, a, wcs[loop][a], kp[a], shapes) for a in range(3)]
        gains[loop] = PIDGains(kp=kp, ki=[u[0] for u in shaped], kd=[u[1] for u in shaped],
                               tf=[u[2] for u in shaped])
    return gains


def cascade_loops(params, gains, rates=(500.0, 250.0, 50.0), hold=True):
    """The open loops L(s) = C(s) P(s) of the cascade, per loop and axis, as python-control systems.

    Parameters
    ----------
    params : MultirotorParams, QuadParams or mapping
    gains : dict
        ``{"rate", "attitude", "velocity", "position"}`` -> ``PIDGains``.
    rates : (float, float, float)
        [Hz]; with ``hold`` each loop's plant carries the zero-order hold of its rate as a delay of
        half a period (second-order Pade), whose phase lag is w T / 2.
    hold : bool, optional
        False: the loops in continuous time, without holds.

    Returns
    -------
    dict
        Keys ``(loop, axis)``, loop one of "rate", "attitude", "velocity", "position" and axis 0,
        1, 2 (body axes 1, 2, 3 for rate and attitude; stationary x, y, z for velocity and
        position); values ``control.TransferFunction`` of L(s).
    """
    mp = as_multirotor(params)
    rates_used = rates if hold else (np.inf, np.inf, np.inf)
    out = {}
    for loop in ("rate", "attitude", "velocity", "position"):
        plants = _loop_plants(params, mp, rates_used, gains, loop)
        for a in range(3):
            out[(loop, a)] = gains[loop].transfer_function(a) * plants[a]
    return out

