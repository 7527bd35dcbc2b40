# Frame builders: the common rotor layouts as MultirotorParams, and two presets (Crazyflie, a hexacopter).
"""Rotor layouts ("+", "x", H, hexa, octo, coaxial Y6, tilted rotors) and vehicle presets."""

import math
from dataclasses import replace

import numpy as np

from .params import PLUS_SPIN, MultirotorParams, as_multirotor

__all__ = [
    "plus_frame",
    "x_frame",
    "h_frame",
    "ring_frame",
    "hexa_frame",
    "octo_frame",
    "y6_frame",
    "without_rotor",
    "HEXA_SPIN_ALTERNATING",
    "HEXA_SPIN_PPNNPN",
    "CRAZYFLIE_PARAMS",
    "HEXA_PARAMS",
]

#: The standard hexacopter: neighbours spin in opposite directions (P = +1, N = -1 going round).
HEXA_SPIN_ALTERNATING = (1, -1, 1, -1, 1, -1)

#: The spin pattern of Schneider et al. (2012). Any one rotor out leaves the thrust-torque matrix rank 4;
#: a positive control authority (Du et al. 2015) remains for four of the six single failures, rotors 1-4.
HEXA_SPIN_PPNNPN = (1, 1, -1, -1, 1, -1)


def _rz(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def plus_frame(L, kF, kM, m, inertia, *, g=9.80665, speed_unit="rpm"):
    """The paper's "+" quad: rotor 1 on -E_2, 2 on -E_1, 3 on +E_1, 4 on +E_2, spins (+1, -1, -1, +1).

    Parameters
    ----------
    L : float
        Arm length, centre of mass to each rotor axis [m].
    kF, kM : float or array_like, shape (4,)
        Thrust and moment coefficients [N/unit^2], [N m/unit^2].
    m : float
        Mass [kg].
    inertia : array_like, shape (3,) or (3, 3)
        Inertia about the centre of mass [kg m^2].
    g : float, optional
        Gravity [m/s^2].
    speed_unit : {"rpm", "rad/s"}, optional

    Returns
    -------
    MultirotorParams

    Examples
    --------
    >>> from quadlib import PAPER_PARAMS, plus_frame
    >>> p = PAPER_PARAMS
    >>> plus_frame(p.L, p.kF, p.kM, p.m, (p.I11, p.I22, p.I33), g=p.g) == p.multirotor
    True
    """
    positions = [(0.0, -L, 0.0), (-L, 0.0, 0.0), (L, 0.0, 0.0), (0.0, L, 0.0)]
    return MultirotorParams(m, g, inertia, positions, PLUS_SPIN, kF, kM, speed_unit=speed_unit)


def x_frame(L, kF, kM, m, inertia, *, g=9.80665, speed_unit="rpm"):
    """The "x" quad: the "+" frame turned by 45 degrees about E_3, numbering and spins kept.

    Rotor 1 sits front right (+E_1, -E_2 quadrant), 2 rear right, 3 front left, 4 rear left, each
    at distance L from the centre; the diagonal pairs (1, 4) and (2, 3) spin alike. Arguments as
    for ``plus_frame``.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import x_frame
    >>> x_frame(0.2, 1e-7, 2e-9, 1.0, (0.01, 0.01, 0.02)).positions[0].round(4).tolist()
    [0.1414, -0.1414, 0.0]
    """
    plus = np.array([(0.0, -L, 0.0), (-L, 0.0, 0.0), (L, 0.0, 0.0), (0.0, L, 0.0)])
    positions = plus @ _rz(math.pi / 4).T
    return MultirotorParams(m, g, inertia, positions, PLUS_SPIN, kF, kM, speed_unit=speed_unit)


def h_frame(a, b, kF, kM, m, inertia, *, g=9.80665, speed_unit="rpm"):
    """An H (or wide-x) quad: rotors at (+-a, -+b) in the order of ``x_frame``, a along E_1 [m], b along E_2 [m]."""
    positions = [(a, -b, 0.0), (-a, -b, 0.0), (a, b, 0.0), (-a, b, 0.0)]
    return MultirotorParams(m, g, inertia, positions, PLUS_SPIN, kF, kM, speed_unit=speed_unit)


def ring_frame(n, L, kF, kM, m, inertia, *, spin, g=9.80665, first_angle=0.0, tilt=0.0, height=0.0,
               speed_unit="rpm"):
    """n rotors on a circle of radius L; rotor i at angle first_angle + 2 pi i / n from E_1.

    Parameters
    ----------
    n : int
        Number of rotors.
    L : float
        Radius [m].
    kF, kM, m, inertia, g, speed_unit
        As for ``plus_frame``.
    spin : array_like, shape (n,)
        +1 or -1 per rotor.
    first_angle : float, optional
        Angle of rotor 1 from E_1, anticlockwise seen from above [rad].
    tilt : float, optional
        Tilt of each rotor axis about its own arm [rad], alternating in sign from rotor to rotor
        (rotor 1 tilted by +tilt: its thrust leans towards the direction of increasing angle).
    height : float, optional
        Height of the rotor plane above the centre of mass, along E_3 [m].

    Returns
    -------
    MultirotorParams
    """
    angles = first_angle + 2 * np.pi * np.arange(n) / n
    positions = np.stack([L * np.cos(angles), L * np.sin(angles), np.full(n, float(height))], axis=1)
    signs = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    tangent = np.stack([-np.sin(angles), np.cos(angles), np.zeros(n)], axis=1)
    axes = np.cos(tilt) * np.array([0.0, 0.0, 1.0]) + (signs * np.sin(tilt))[:, None] * tangent
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    return MultirotorParams(m, g, inertia, positions, spin, kF, kM, rotor_axes=axes, speed_unit=speed_unit)


def hexa_frame(L, kF, kM, m, inertia, *, spin=HEXA_SPIN_ALTERNATING, tilt=0.0, g=9.80665, speed_unit="rpm"):
    """A hexacopter: six rotors 60 degrees apart, rotor 1 on +E_1 (front), numbered anticlockwise.

    ``spin`` defaults to the alternating pattern; ``HEXA_SPIN_PPNNPN`` is the fault-tolerant one.
    ``tilt`` [rad] tilts the axes alternately about their arms (see ``ring_frame``), which gives the
    vehicle lateral force without tilting its body. Other arguments as for ``plus_frame``.
    """
    return ring_frame(6, L, kF, kM, m, inertia, spin=spin, g=g, tilt=tilt, speed_unit=speed_unit)


def octo_frame(L, kF, kM, m, inertia, *, spin=(1, -1) * 4, g=9.80665, speed_unit="rpm"):
    """An octocopter: eight rotors 45 degrees apart, rotor 1 on +E_1, alternating spins by default."""
    return ring_frame(8, L, kF, kM, m, inertia, spin=spin, g=g, speed_unit=speed_unit)


def y6_frame(L, h, kF, kM, m, inertia, *, g=9.80665, speed_unit="rpm"):
    """A coaxial Y6: three arms 120 degrees apart (arm 1 on +E_1, numbered anticlockwise seen from above),
    an upper rotor at +h and a lower one at -h on each [m]; rotors 1-3 are the upper ones, 4-6 the lower
    (rotor k + 3 under rotor k), each pair spinning oppositely."""
    angles = 2 * np.pi * np.arange(3) / 3
    ring = np.stack([L * np.cos(angles), L * np.sin(angles)], axis=1)
    positions = np.vstack([np.column_stack([ring, np.full(3, h)]), np.column_stack([ring, np.full(3, -h)])])
    spin = (1, -1, 1, -1, 1, -1)[:3] + (-1, 1, -1)
    return MultirotorParams(m, g, inertia, positions, spin, kF, kM, speed_unit=speed_unit)


def without_rotor(params, i):
    """The same vehicle with rotor ``i`` (0-based) removed: a failed motor that makes no thrust.

    The other rotors keep their positions, axes, spins and coefficients, in their order; mass,
    inertia, gravity, speed unit and the effects (motor lag, rotor inertia, drag) are kept.

    Parameters
    ----------
    params : MultirotorParams, QuadParams or mapping
    i : int
        Index of the failed rotor, 0..n-1.

    Raises
    ------
    ValueError
        If ``i`` is not a rotor index or the vehicle has only one rotor.

    Examples
    --------
    >>> from quadlib import PAPER_PARAMS, without_rotor
    >>> q = without_rotor(PAPER_PARAMS, 1)
    >>> q.n, q.rotor_spin
    (3, (1, -1, 1))
    """
    params = as_multirotor(params)
    params = getattr(params, "multirotor", params)  # a QuadParams: its plain copy, which replace() takes
    n = params.n
    if not (isinstance(i, (int, np.integer)) and 0 <= i < n):
        raise ValueError(f"i must be a rotor index in 0..{n - 1}, got {i!r}")
    if n == 1:
        raise ValueError("params has a single rotor; removing it leaves no vehicle")
    keep = [k for k in range(n) if k != i]
    return replace(
        params, rotor_positions=[params.rotor_positions[k] for k in keep], rotor_spin=[params.rotor_spin[k] for k in keep],
        kF=[params.kF[k] for k in keep], kM=[params.kM[k] for k in keep], rotor_axes=[params.rotor_axes[k] for k in keep],
    )


# ------------------------------------------------------------------------------------------ presets

#: Förster (2015): thrust per motor F = a2 c^2 + a1 c + a0 [N] and rotor speed omega = b1 c + b0
#: [rad/s] against the 16-bit motor command c; torque per motor 0.005964552 m times its thrust.
_FOERSTER_THRUST = (2.130295e-11, 1.032633e-6, 5.484560e-4)
_FOERSTER_SPEED = (0.04076521, 380.8359)
_FOERSTER_TORQUE_RATIO = 0.005964552
_CF_MASS = 0.027
#: The largest motor command of the Crazyflie, a 16-bit PWM ratio.
_CF_COMMAND_MAX = 65535
_CF_INERTIA = np.array([[16.571710, 0.830806, 0.718277],
                        [0.830806, 16.655602, 1.800197],
                        [0.718277, 1.800197, 29.261652]]) * 1e-6


def _crazyflie_kF(m, g):
    """The thrust coefficient F / omega^2 at the hover point of Förster's thrust and speed maps [N/(rad/s)^2]."""
    a2, a1, a0 = _FOERSTER_THRUST
    b1, b0 = _FOERSTER_SPEED
    f = m * g / 4
    c = (-a1 + math.sqrt(a1 * a1 - 4 * a2 * (a0 - f))) / (2 * a2)
    return f / (b1 * c + b0) ** 2


#: The Crazyflie 2.0 nano quadcopter as an "x" frame with speeds in rad/s: the full inertia tensor
#: identified by Förster (2015); mass 27 g, the nominal figure of open Crazyflie controller code that
#: cites Förster (transcriptions of Förster's own overview give 28 g; his thesis could not be checked
#: here, and book/other_frames.md states the hover for both); arm length 46 mm (92 mm motor to
#: motor); kF the secant ratio of thrust to squared speed at hover on Förster's thrust and speed maps
#: (about 12 % above the maps' slope there), and kM = 0.005964552 m kF, his torque-to-thrust ratio.
#: speed_limits (0, 3052.4) rad/s: the top is Förster's speed map at the full 16-bit command
#: (omega = 0.04076521 * 65535 + 380.8359); it extrapolates his fit to the end of the command range,
#: and we could not confirm a measured top speed. The bottom is 0: a stopped motor (the map's
#: 380.8 rad/s at c = 0 is its intercept, not an idle speed). rotorpy's Crazyflie uses (0, 2500)
#: rad/s, for which we found no source.
CRAZYFLIE_PARAMS = replace(x_frame(
    0.046, _crazyflie_kF(_CF_MASS, 9.81), _FOERSTER_TORQUE_RATIO * _crazyflie_kF(_CF_MASS, 9.81), _CF_MASS,
    _CF_INERTIA, g=9.81, speed_unit="rad/s",
), speed_limits=(0.0, _FOERSTER_SPEED[0] * _CF_COMMAND_MAX + _FOERSTER_SPEED[1]))

#: An illustrative hexacopter built from the paper's motors (kF, kM of Eqs. 24-25, rpm) on 0.365 m
#: arms: 2.3 kg, principal inertia (0.045, 0.045, 0.085) kg m^2, alternating spins. Not a vehicle from
#: the literature; it makes the book's hexacopter examples comparable with the paper's quad.
HEXA_PARAMS = hexa_frame(0.365, 1.79e-7, 4.38e-9, 2.3, (0.045, 0.045, 0.085))
