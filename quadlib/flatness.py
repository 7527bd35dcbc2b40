# Differential flatness: the state and inputs that fly a given position and yaw history, from generated code.
"""The flatness map (position r and yaw psi are flat outputs): ``flat_state(flat, params) -> (x, u)``."""

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from math import cos, isfinite, sin, sqrt
import warnings

import numpy as np

from . import _generated as gen
from ._validate import finite_array
from .model import COS_THETA_MIN, _vector
from .params import PAPER_PARAMS, as_multirotor

__all__ = ["FlatSample", "flat_state", "flat_accelerations", "flat_attitude", "InfeasibleInputWarning",
           "FREE_FALL_TOLERANCE", "HEADING_TOLERANCE"]

#: norm(a + g e_3) below this times g is treated as free fall: the thrust direction is undefined there.
FREE_FALL_TOLERANCE = 1e-9

#: norm(R_psi e_2 x z_B) below this: the thrust lies along the heading's side axis and the attitude is undefined.
HEADING_TOLERANCE = 1e-9

_VECTORS = ("r", "v", "a", "j", "s")


class InfeasibleInputWarning(UserWarning):
    """A flat sample needs a negative squared rotor speed: no rotor speeds make its thrust and torque.

    ``flat_state`` and ``flat_attitude`` still return the inputs (with the negative entries). The
    message is the same for every sample, so Python's default warning filter shows it once per
    line that calls them, not once per sample; ``quadlib.feasibility`` reports where along a
    trajectory it happens and by how much.
    """


_NEGATIVE_INPUT = ("the flat sample needs a negative squared rotor speed (u.min() < 0): no rotor speeds make its "
                   "thrust and torque, so the vehicle cannot fly this path. quadlib.feasibility(traj, params) "
                   "reports where along a trajectory, and by how much (shown once per calling line)")


def _warn_negative(u, name):
    """Issue ``InfeasibleInputWarning`` from the caller of ``name`` if some squared speed is negative."""
    if u.min() < 0.0:
        # stacklevel 3: _warn_negative <- flat_state / flat_attitude <- the caller
        warnings.warn(f"{name}: {_NEGATIVE_INPUT}", InfeasibleInputWarning, stacklevel=3)
_YAW = ("psi", "dpsi", "ddpsi")


@dataclass(frozen=True)
class FlatSample:
    """One sample of the flat outputs: position and its derivatives up to snap, and yaw with two derivatives.

    Attributes
    ----------
    r, v, a, j, s : ndarray, shape (3,)
        Position [m], velocity [m/s], acceleration [m/s^2], jerk [m/s^3] and snap [m/s^4] of the
        centre of mass in the stationary frame (e_3 up).
    psi, dpsi, ddpsi : float
        Yaw [rad] (the book's first Tait-Bryan angle), its rate [rad/s] and acceleration [rad/s^2].
    """

    r: np.ndarray
    v: np.ndarray
    a: np.ndarray
    j: np.ndarray
    s: np.ndarray
    psi: float = 0.0
    dpsi: float = 0.0
    ddpsi: float = 0.0

    @classmethod
    def _trusted(cls, r, v, a, j, s, psi, dpsi, ddpsi):
        """A sample from values already checked (float arrays): no validation, for quadlib's own producers."""
        obj = object.__new__(cls)
        for name, value in zip((*_VECTORS, *_YAW), (r, v, a, j, s, psi, dpsi, ddpsi)):
            object.__setattr__(obj, name, value)
        return obj

    def __post_init__(self):
        for name in _VECTORS:
            arr = finite_array(f"flat.{name}", getattr(self, name))
            if arr.shape[-1:] != (3,):
                raise ValueError(f"flat.{name} must have shape (3,) or (..., 3), got shape {arr.shape}")
            object.__setattr__(self, name, arr)
        for name in _YAW:
            object.__setattr__(self, name, finite_array(f"flat.{name}", getattr(self, name)))


def _fields(flat):
    """(r, v, a, j, s) as lists of 3 floats and (psi, dpsi, ddpsi) as floats, checked; naming the field."""
    if isinstance(flat, FlatSample):
        get = flat.__getattribute__
    elif isinstance(flat, Mapping):
        missing = [k for k in _VECTORS if k not in flat]
        if missing:
            raise ValueError(f"flat is missing the fields {missing}; it needs r, v, a, j, s (and psi, dpsi, ddpsi)")
        get = flat.__getitem__
    else:
        raise ValueError(f"flat must be a FlatSample or a mapping with fields r, v, a, j, s, got {type(flat).__name__}")
    vectors = [_vector(f"flat.{k}", get(k), 3) for k in _VECTORS]
    yaw = []
    for k in _YAW:
        value = get(k) if isinstance(flat, FlatSample) or k in flat else 0.0
        try:
            y = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"flat.{k} must be a single finite number, got {_describe(value)}") from None
        if not isfinite(y):
            raise ValueError(f"flat.{k} must be finite (no NaN or inf), got {y}")
        yaw.append(y)
    return vectors, yaw


def _describe(value):
    """A wrong value in an error message: an array by its shape, not its 401 entries."""
    shape = np.shape(value) if isinstance(value, (np.ndarray, list, tuple)) else ()
    return f"an array of shape {shape}" if shape else repr(value)[:80]


@lru_cache(maxsize=64)
def _solver(p):
    """The (n, 4) matrix that maps (F_b3, T_b1, T_b2, T_b3) to u: least norm with zero lateral body force."""
    A = p._allocation
    rows = [i for i in range(6) if np.abs(A[i]).max() > 0]
    Ar = A[rows]
    P = np.linalg.pinv(Ar)  # Ar is square and invertible for four vertical rotors: then this is its inverse
    cols = [rows.index(k) for k in (2, 3, 4, 5)]
    if np.linalg.matrix_rank(Ar) < len(rows):
        raise ValueError("params: the allocation matrix is rank deficient; the rotors cannot make every wrench")
    S = np.ascontiguousarray(P[:, cols])
    S.setflags(write=False)
    return S


def _check_thrust(a, psi, g):
    """Free fall and a thrust along the heading's side axis: where the attitude itself is undefined.
    Returns (c3, norm) for the Euler-angle check."""
    c1, c2, c3 = a[0], a[1], a[2] + g
    norm = sqrt(c1 * c1 + c2 * c2 + c3 * c3)
    if norm < FREE_FALL_TOLERANCE * g:
        raise ValueError(
            f"flat.a = {list(a)!r} m/s^2 is free fall (a = -g e_3): the thrust vanishes and its direction, "
            "hence the attitude, is undefined"
        )
    # in the yaw-turned frame the thrust is c (sin theta cos phi, -sin phi, cos theta cos phi)
    h1 = cos(psi) * c1 + sin(psi) * c2
    if sqrt(h1 * h1 + c3 * c3) < HEADING_TOLERANCE * norm:
        raise ValueError(
            f"flat: the thrust direction of flat.a is parallel to the heading's side axis R_psi e_2 "
            f"(psi = {psi!r} rad): the attitude is undefined there"
        )
    return c3, norm


def _check_singular(a, psi, g):
    """As ``_check_thrust``, and gimbal lock of the Euler angles (theta = +-pi/2)."""
    c3, norm = _check_thrust(a, psi, g)
    if abs(c3) < COS_THETA_MIN * norm:
        raise ValueError("flat: the thrust is horizontal along the heading (theta = +-pi/2, gimbal lock): "
                         "the Euler-angle state is undefined there")


def flat_state(flat, params=PAPER_PARAMS):
    """The state and inputs that fly a flat-output sample: position r and yaw psi are flat outputs.

    Parameters
    ----------
    flat : FlatSample or mapping
        Fields ``r, v, a, j, s`` (each shape (3,): [m], [m/s], [m/s^2], [m/s^3], [m/s^4]) and
        ``psi, dpsi, ddpsi`` ([rad], [rad/s], [rad/s^2]; default 0), for example a sample of a
        ``minimum_snap`` trajectory.
    params : MultirotorParams, QuadParams or mapping, optional
        Vehicle parameters (default ``PAPER_PARAMS``). The rotors must be able to make a body force
        along E_3 with zero lateral force (every layout with vertical axes, or a tilted layout with a
        full-rank allocation matrix). The map is that of the paper's rigid-body model: effects the
        parameters may switch on (motor lag, rotor inertia, drag) are not in it, and the state it
        returns has 12 entries.

    Returns
    -------
    x : ndarray, shape (12,)
        ``(dpsi, dtheta, dphi [rad/s], psi, theta, phi [rad], r [m], v [m/s])``, with the roll phi in
        [-pi/2, pi/2].
    u : ndarray, shape (n,)
        Squared rotor speeds [unit^2] that make the thrust m norm(a + g e_3) along E_3 and the torque of
        Euler's equation (29); the least-norm solution for n > 4. Entries may be negative where the
        trajectory asks for more than the rotors can do; then it warns (below).

    Raises
    ------
    ValueError
        Naming the argument: a sample that is not finite or has wrong shapes; free fall
        (``a = -g e_3``: no thrust direction); a thrust direction parallel to the heading's side axis
        R_psi e_2; a horizontal thrust along the heading (gimbal lock of the Euler angles).

    Warns
    -----
    InfeasibleInputWarning
        Where some squared speed is negative (once per calling line under Python's default filter).

    References
    ----------
    Mellinger and Kumar (2011), Sec. III, for the flat outputs; here derived for the book's Euler angles
    in ``derivations.flatness``. Isogai et al., Eqs. (18), (19), (29), (30).

    Examples
    --------
    Hovering is the flat sample with a = 0:

    >>> import numpy as np
    >>> from quadlib import flat_state, hover_input
    >>> z = np.zeros(3)
    >>> x, u = flat_state({"r": [0, 0, 3.0], "v": z, "a": z, "j": z, "s": z})
    >>> bool(np.allclose(u, hover_input()))
    True
    """
    (r, v, a, j, s), yaw = _fields(flat)
    p = as_multirotor(params)
    _check_singular(a, yaw[0], p.g)
    out = gen.flat_state_scalar(a, j, s, yaw, p._rigid)
    x = np.array(out[:6].tolist() + r + v)
    u = _solver(p) @ out[9:]
    _warn_negative(u, "flat_state")
    return x, u


def flat_accelerations(flat, params=PAPER_PARAMS):
    """The angular accelerations (ddpsi, ddtheta, ddphi) [rad/s^2] of a flat sample, shape (3,)."""
    (r, v, a, j, s), yaw = _fields(flat)
    p = as_multirotor(params)
    _check_singular(a, yaw[0], p.g)
    return gen.flat_state_scalar(a, j, s, yaw, p._rigid)[6:9]


def flat_attitude(flat, params=PAPER_PARAMS):
    """The attitude as a rotation matrix, the body rates and their derivative, and the inputs of a flat sample.

    The same flatness map as ``flat_state``, derived without Euler angles
    (``derivations.flatness.flat_map_rotation``): it is regular through theta = +-pi/2 and over the
    top, for example in a flip, wherever the thrust is nonzero and not along the heading's side
    axis R_psi e_2.

    Parameters
    ----------
    flat : FlatSample or mapping
        As for ``flat_state``.
    params : MultirotorParams, QuadParams or mapping, optional
        As for ``flat_state`` (default ``PAPER_PARAMS``).

    Returns
    -------
    R : ndarray, shape (3, 3)
        The attitude B (body to stationary components): third column z_B along a + g e_3, first
        column along (R_psi e_2) x z_B, second column z_B x x_B (``attitude_from_thrust``).
    Omega : ndarray, shape (3,)
        Body angular velocity [rad/s].
    Omega_dot : ndarray, shape (3,)
        Its time derivative [rad/s^2].
    u : ndarray, shape (n,)
        Squared rotor speeds [unit^2], as for ``flat_state``.

    Raises
    ------
    ValueError
        Naming the argument: a sample that is not finite or has wrong shapes; free fall; a thrust
        direction parallel to R_psi e_2.

    Warns
    -----
    InfeasibleInputWarning
        As for ``flat_state``.

    Examples
    --------
    Where both are defined, it agrees with ``flat_state``:

    >>> import numpy as np
    >>> from quadlib import flat_attitude, flat_state, minimum_snap, rotation_matrix
    >>> f = minimum_snap([[0, 0, 3], [2, 1, 3]], [0, 2])(0.6)
    >>> R, Omega, Omega_dot, u = flat_attitude(f)
    >>> x, u_euler = flat_state(f)
    >>> bool(np.allclose(R, rotation_matrix(*x[3:6])) and np.allclose(u, u_euler))
    True
    """
    (r, v, a, j, s), yaw = _fields(flat)
    p = as_multirotor(params)
    _check_thrust(a, yaw[0], p.g)
    out = gen.flat_attitude_scalar(a, j, s, yaw, p._rigid)
    u = _solver(p) @ out[15:]
    _warn_negative(u, "flat_attitude")
    return out[:9].reshape(3, 3), out[9:12], out[12:15], u
