# Warnings for values that are legal but match a common unit slip (rpm for rpm^2, degrees for radians,
# millimetres for metres). They never refuse a value: the computation goes on with it as given.
"""Unit-slip warnings: ``UnitWarning`` and the checks that issue it."""

import math
import warnings

import numpy as np

__all__ = ["UnitWarning", "check_squared_speeds", "check_angles", "check_arm", "check_vehicle"]

#: Arm lengths above this [m] are taken as a likely slip (millimetres for metres).
MAX_PLAUSIBLE_ARM = 10.0

#: Bounds of the inertia ratio I_max / (m a^2), a the largest rotor distance [m]: a real vehicle
#: lies between (the mass spread over the frame, props and guards), far outside lies a unit slip
#: (a mass in grams: ratio ~1e-3 times the true one; inertia in g cm^2: ~1e7 times).
INERTIA_RATIO_RANGE = (2e-3, 50.0)

#: Factor around a hover figure inside which a value is taken to be that figure in the wrong unit.
_NEAR = 3.0

_RPM = 2.0 * math.pi / 60.0  # one rpm in rad/s


class UnitWarning(UserWarning):
    """A value looks like a common unit slip; it is used as given.

    Silence it with ``warnings.simplefilter("ignore", quadlib.UnitWarning)`` when the value is meant.
    """


def _warn(message):
    # stacklevel 4: _warn <- check_* <- the quadlib function that checks <- the user's call
    warnings.warn(message, UnitWarning, stacklevel=4)


def check_squared_speeds(name, u, params=None):
    """Warn if ``u`` looks like rotor speeds instead of their squares, or squares in the other unit.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    u : ndarray, shape (..., n)
        Squared rotor speeds [unit^2, unit = the vehicle's ``speed_unit``], already checked finite
        and non-negative.
    params : MultirotorParams, optional
        The vehicle, for its hover input and speed unit; default the paper's (rpm).
    """
    from .allocation import hover_input
    from .params import PAPER_PARAMS

    u = np.asarray(u, dtype=float)
    top = float(u.max()) if u.size else 0.0
    if top <= 0.0:  # motors off is a legal, common input
        return
    params = PAPER_PARAMS if params is None else params  # a vehicle, converted by the caller
    unit = params.speed_unit
    other, per = ("rad/s", _RPM) if unit == "rpm" else ("rpm", 1.0 / _RPM)  # per: one `unit` in `other`
    try:
        u0 = float(np.mean(hover_input(params)))
    except ValueError:  # a layout that cannot hover has no hover figure to compare with
        return
    slips = (
        (math.sqrt(u0), f"rotor speeds in {unit} rather than their squares (pass speed**2)"),
        (math.sqrt(u0) * per, f"rotor speeds in {other} rather than squared speeds in {unit}^2"),
        (u0 * per**2, f"squared speeds in ({other})^2 with coefficients per {unit}^2 "
                      f"(convert the speeds to {unit} before squaring)"),
    )
    for level, cause in slips:
        if level / _NEAR <= top <= level * _NEAR:
            _warn(
                f"{name} holds squared rotor speeds [{unit}^2], but its largest entry {top:.4g} is close to "
                f"{level:.4g}, which hover would need if {name} held {cause}; hover needs {u0:.4g} {unit}^2"
            )
            return


def check_angles(name, angles):
    """Warn if an angle [rad] exceeds 2 pi in size: likely degrees.

    Parameters
    ----------
    name : str
    angles : ndarray, shape (..., 3)
        (psi, theta, phi) [rad].
    """
    a = np.abs(np.asarray(angles, dtype=float))
    if a.size and float(a.max()) > 2.0 * math.pi:
        _warn(
            f"{name} holds angles in radians, but one is {float(a.max()):.4g} rad, more than a full turn: "
            "were degrees meant? (use numpy.radians)"
        )


def check_arm(L):
    """Warn if an arm length L [m] exceeds ``MAX_PLAUSIBLE_ARM``: likely millimetres."""
    if L > MAX_PLAUSIBLE_ARM:
        _warn(
            f"L is the arm length in metres, but L = {L:g} m is over {MAX_PLAUSIBLE_ARM:g} m: were millimetres "
            f"meant? (L = {L / 1000:g} m)"
        )


def check_vehicle(p):
    """Warn if a vehicle's sizes look like a unit slip: positions in mm, a mass in g, inertia in g cm^2.

    Parameters
    ----------
    p : MultirotorParams
        Its rotor positions [m], mass [kg] and inertia [kg m^2]. A ``QuadParams`` is named by its
        arm length L.
    """
    arm = float(np.linalg.norm(np.asarray(p.rotor_positions, dtype=float), axis=1).max())
    if arm > MAX_PLAUSIBLE_ARM:
        if hasattr(p, "L"):
            check_arm(p.L)
        else:
            _warn(f"rotor_positions are in metres, but a rotor sits {arm:g} m from the centre of mass, over "
                  f"{MAX_PLAUSIBLE_ARM:g} m: were millimetres meant? ({arm / 1000:g} m)")
        return
    if arm == 0.0:
        return
    I = np.asarray(p.inertia, dtype=float)
    top = float(np.abs(I).max())
    ratio = top / (p.m * arm * arm)
    lo, hi = INERTIA_RATIO_RANGE
    if ratio < lo:
        _warn(f"m is in kg, but m = {p.m:g} kg is too heavy for its inertia ({top:.3g} kg m^2) at {arm:g} m arms "
              f"(I / (m a^2) = {ratio:.2g}, below {lo:g}): was the mass given in grams? ({p.m / 1000:g} kg)")
    elif ratio > hi:
        _warn(f"inertia is in kg m^2, but its largest entry {top:.3g} kg m^2 is {ratio:.3g} times m a^2 "
              f"(m = {p.m:g} kg, a = {arm:g} m), above {hi:g}: was it given in g cm^2? ({top * 1e-7:.3g} kg m^2)")
