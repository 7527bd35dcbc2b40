# The controllers quadlib flies: state feedback about hover (with integral action and anti-windup)
# and a wrapper that adds the paper's motor asymmetry as a disturbance.
"""Controller classes: ``HoverController`` (what ``lqr_hover`` returns) and ``MotorOffset``."""

from dataclasses import dataclass, field

import numpy as np

from ._validate import finite_array
from .params import MultirotorParams
from .weights import INTEGRATED_STATES

__all__ = ["HoverController", "MotorOffset"]


@dataclass(frozen=True, init=False)
class MotorOffset:
    """A controller whose motors run off their commanded speed by fixed amounts [speed_unit].

    The paper's asymmetry, motor 2 at +10 rpm, becomes ``MotorOffset(controller, (0, 10, 0, 0))``:
    a persistent, unmodelled disturbance for the controller to fight. ``controller`` is a
    function ``u(t, x)`` or a controller with states (``n_states``, ``output``, ``update``);
    a motor cannot turn below zero, so the offset speed is clipped there.

    Parameters
    ----------
    controller : callable or controller with states
        What commands the motors; its vehicle ``controller.params``, when it has one, sizes the
        offset and is carried on as ``.params`` (a plain function carries none: four rotors, as the
        paper's, and ``params`` None).
    speed_offset : array_like, shape (n,), optional
        Offset of each rotor's speed [the vehicle's ``speed_unit``: rpm for the paper's quad,
        rad/s for the Crazyflie], one per rotor. Default: +10 on rotor 2 (index 1), zero on the
        others, the paper's asymmetry, for any rotor count.
    rpm_offset : array_like, shape (n,), optional
        The former name of ``speed_offset``.

    Examples
    --------
    >>> from quadlib import HEXA_PARAMS, MotorOffset, lqr_hover
    >>> MotorOffset(lqr_hover(HEXA_PARAMS)).speed_offset
    (0.0, 10.0, 0.0, 0.0, 0.0, 0.0)
    """

    controller: object
    speed_offset: tuple
    params: object = field(repr=False)

    def __init__(self, controller, speed_offset=None, *, rpm_offset=None):
        if not callable(controller) and not hasattr(controller, "output"):
            raise ValueError("controller must be a function u(t, x) or a controller with output(t, x, z)")
        if rpm_offset is not None:
            if speed_offset is not None:
                raise ValueError("pass speed_offset or its former name rpm_offset, not both")
            speed_offset, name = rpm_offset, "rpm_offset"
        else:
            name = "speed_offset"
        params = getattr(controller, "params", None)
        params = params if isinstance(params, MultirotorParams) else None
        n = 4 if params is None else params.n  # a plain function carries no vehicle: the paper's four rotors
        if speed_offset is None:
            speed_offset = np.zeros(n)
            speed_offset[1] = 10.0
        offset = finite_array(name, speed_offset)
        unit = "rpm" if params is None else params.speed_unit
        if offset.shape != (n,):
            raise ValueError(f"{name} must hold one rotor speed offset [{unit}] per rotor, shape ({n},), "
                             f"got shape {offset.shape}")
        object.__setattr__(self, "controller", controller)
        object.__setattr__(self, "speed_offset", tuple(offset.tolist()))
        object.__setattr__(self, "params", params)

    @property
    def rpm_offset(self):
        """The former name of ``speed_offset`` [the vehicle's speed unit]."""
        return self.speed_offset

    @property
    def n_states(self):
        return getattr(self.controller, "n_states", 0)

    def _apply(self, u):
        return np.maximum(np.sqrt(np.maximum(u, 0.0)) + np.asarray(self.speed_offset), 0.0) ** 2

    def output(self, t, x, z):
        return self._apply(self.controller.output(t, x, z))

    def update(self, t, x, z):
        return self.controller.update(t, x, z)

    def __call__(self, t, x, z=None):
        if self.n_states:
            return self._apply(self.controller(t, x, z))
        return self._apply(self.controller(t, x))


@dataclass(frozen=True)
class HoverController:
    """State feedback u = u0 - K (x - x_ref) (and - K_z z with integral action), clipped.

    Attributes
    ----------
    K : ndarray, shape (n, nx) or (n, nx + 4)
        Gain [unit^2 per unit of state, unit the vehicle's ``speed_unit``], nx = 12 or, designed with motor lag, 12 + n; with
        integral action the last four columns act on the integrated errors z of (r1, r2, r3, psi).
    Q, R : ndarray
        The weights K minimises, in the units of x and u (u in the vehicle's unit^2).
    A, B : ndarray
        The (possibly augmented) linearisation at ``x_ref``.
    P : ndarray
        Solution of the continuous algebraic Riccati equation in those units.
    x_ref : ndarray, shape (nx,)
        The hover point held (with motor lag, the rotor speeds at hover last).
    u0 : ndarray, shape (n,)
        Hover input [unit^2].
    poles : ndarray, shape (nx,) or (nx + 4,)
        Eigenvalues of A - B K [1/s].
    u_min, u_max : float
        Clipping limits of the squared motor speeds [unit^2].
    integral : bool
    params : MultirotorParams
        The vehicle the gain was designed for; ``simulate`` flies it when given no ``params``.
    tracking_time : float or None
        Anti-windup of the integral action by back-calculation [s]: while the command is
        clipped, the integrators are driven so that the unclipped command returns to the
        limits with this time constant, dz/dt = e - K_z^+ (u_clipped - u_command) / T_t
        (K_z^+ the pseudo-inverse of the integrator gain). None: plain integration (it winds
        up while a motor is saturated).

    References
    ----------
    K. J. Åström and T. Hägglund, *Advanced PID Control*, ISA 2006, Sec. 3.5 (back-calculation).
    """

    K: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    A: np.ndarray
    B: np.ndarray
    P: np.ndarray
    x_ref: np.ndarray
    u0: np.ndarray
    poles: np.ndarray
    u_min: float
    u_max: float
    integral: bool
    params: MultirotorParams = field(repr=False)
    tracking_time: float | None = None

    @property
    def n_states(self):
        """Number of controller states (the integrators): 4 with integral action, else 0."""
        return 4 if self.integral else 0

    @property
    def nx(self):
        """The number of plant states the gain acts on: len(x_ref), 12 or 12 + n with motor lag.
        Longer states are cut to it, so a gain designed on the paper's model flies a model with
        motor lag too (it then ignores the rotor speeds)."""
        return self.x_ref.shape[0]

    def _error(self, x):
        e = np.asarray(x, dtype=float)[..., :self.x_ref.shape[0]] - self.x_ref
        e[..., 3] = (e[..., 3] + np.pi) % (2 * np.pi) - np.pi  # the short way round in yaw
        return e

    def command(self, t, x, z=None):
        """The unclipped command u0 - K (x - x_ref) (- K_z z) [unit^2], shape (n,) or (N, n)."""
        e = self._error(x)
        if self.integral:
            e = np.concatenate([e, np.asarray(z, dtype=float)], axis=-1)
        return self.u0 - e @ self.K.T

    def output(self, t, x, z):
        """Motor command u [unit^2], shape (n,) or (N, n), for state(s) x and integrator state z."""
        return np.clip(self.command(t, x, z), self.u_min, self.u_max)

    def update(self, t, x, z):
        """dz/dt: the errors of r1, r2, r3 and psi, shape (4,) or (N, 4), with the anti-windup
        correction while the command is clipped (see ``tracking_time``)."""
        dz = self._error(x)[..., list(INTEGRATED_STATES)]
        if not (self.integral and self.tracking_time):
            return dz
        u = self.command(t, x, z)
        excess = np.clip(u, self.u_min, self.u_max) - u
        if not np.any(excess):
            return dz
        Kz_pinv = np.linalg.pinv(self.K[:, self.nx:])
        return dz - excess @ Kz_pinv.T / self.tracking_time

    def __call__(self, t, x, z=None):
        if self.integral and z is None:
            raise ValueError(
                "this controller has integral action and needs its integrator state z; pass the "
                "controller itself to quadlib.simulate, which integrates z alongside x"
            )
        return self.output(t, x, z)
