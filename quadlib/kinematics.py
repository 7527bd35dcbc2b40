# Orientation and angular velocity: thin, validated wrappers around the generated code.
"""Arnold's operator B, the body angular velocity Omega and the rate matrix J (paper Eqs. 4, 18)."""

import numpy as np

from . import _generated as gen
from ._validate import finite_array, state_array

__all__ = ["rotation_matrix", "body_rates", "rate_matrix", "euler_angles"]


def rotation_matrix(psi, theta, phi):
    """Arnold's operator B = R_psi R_theta R_phi, which maps body components to stationary ones.

    Parameters
    ----------
    psi, theta, phi : float or array_like
        Tait-Bryan angles [rad]: yaw about e_3, then pitch about the new second axis, then
        roll about the new first axis. Arrays broadcast against each other.

    Returns
    -------
    B : ndarray, shape (3, 3) or (..., 3, 3)
        Columns are the body axes E_1, E_2, E_3 in stationary components (Eqs. 8-10).

    Raises
    ------
    ValueError
        If an angle is not finite or not numeric; the message names the angle.

    References
    ----------
    Isogai et al., "Modeling and Simulation of Motion of a Quadcopter", Eqs. (4)-(7).

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import rotation_matrix
    >>> B = rotation_matrix(0.3, -0.2, 1.1)
    >>> np.allclose(B.T @ B, np.eye(3))
    True
    >>> rotation_matrix(np.zeros(5), 0.0, 0.0).shape
    (5, 3, 3)
    """
    a = finite_array("psi", psi), finite_array("theta", theta), finite_array("phi", phi)
    if all(v.ndim == 0 for v in a):
        return gen.rotation_matrix_scalar(float(a[0]), float(a[1]), float(a[2]))
    return gen.rotation_matrix_batch(*a)


def body_rates(x):
    """Body angular velocity Omega = (Omega_1, Omega_2, Omega_3) of Eq. (18).

    Parameters
    ----------
    x : array_like, shape (6,), (12,), (..., 6) or (..., 12)
        State(s) beginning with the paper's attitude state of Eq. (33):
        ``(dpsi, dtheta, dphi [rad/s], psi, theta, phi [rad], ...)``. The 12-state of the
        later chapters appends ``(r1, r2, r3 [m], dr1, dr2, dr3 [m/s])``; those entries are
        ignored here.

    Returns
    -------
    Omega : ndarray, shape (3,) or (..., 3)
        Components of the angular velocity on the body axes E_1, E_2, E_3 [rad/s].

    Raises
    ------
    ValueError
        If ``x`` has the wrong last dimension or contains NaN or inf.

    References
    ----------
    Isogai et al., Eqs. (12), (13) and (18).

    Examples
    --------
    A pure yaw rate seen from a body pitched by 90 degrees is a roll rate about -E_1:

    >>> import numpy as np
    >>> from quadlib import body_rates
    >>> np.round(body_rates([1.0, 0, 0, 0, np.pi / 2, 0]), 12) + 0.0
    array([-1.,  0.,  0.])
    """
    x = state_array("x", x)
    if x.ndim == 1:
        return gen.body_rates_scalar(x[:6].tolist())
    return gen.body_rates_batch(np.moveaxis(x[..., :6], -1, 0))


def rate_matrix(theta, phi):
    """The matrix J(theta, phi) with Omega = J (dpsi, dtheta, dphi)^T; det J = -cos(theta).

    Parameters
    ----------
    theta, phi : float or array_like
        Pitch and roll [rad]; arrays broadcast. Yaw does not enter J.

    Returns
    -------
    J : ndarray, shape (3, 3) or (..., 3, 3)
        Dimensionless; maps Tait-Bryan angle rates [rad/s] to body rates [rad/s]. It is
        singular at theta = +-pi/2 (gimbal lock).

    Raises
    ------
    ValueError
        If an angle is not finite or not numeric.

    References
    ----------
    Isogai et al., Eq. (18), written as a matrix.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import rate_matrix
    >>> bool(np.isclose(np.linalg.det(rate_matrix(0.4, 1.0)), -np.cos(0.4)))
    True
    """
    a = finite_array("theta", theta), finite_array("phi", phi)
    if all(v.ndim == 0 for v in a):
        return gen.rate_matrix_scalar(float(a[0]), float(a[1]))
    return gen.rate_matrix_batch(*a)


def euler_angles(B):
    """The Tait-Bryan angles (psi, theta, phi) of a rotation matrix: the inverse of ``rotation_matrix``.

    Parameters
    ----------
    B : array_like, shape (3, 3) or (..., 3, 3)
        Rotation matrix (body to stationary components).

    Returns
    -------
    angles : ndarray, shape (3,) or (..., 3)
        ``(psi, theta, phi)`` [rad] with psi, phi in [-pi, pi] and theta in [-pi/2, pi/2]. At
        theta = +-pi/2 only psi - phi (or psi + phi) is defined; the split returned there is
        arbitrary.

    Raises
    ------
    ValueError
        If ``B`` has the wrong shape or is not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import euler_angles, rotation_matrix
    >>> np.allclose(euler_angles(rotation_matrix(0.3, -0.2, 1.1)), [0.3, -0.2, 1.1])
    True
    """
    B = finite_array("B", B)
    if B.ndim < 2 or B.shape[-2:] != (3, 3):
        raise ValueError(f"B must have shape (..., 3, 3), got shape {B.shape}")
    psi = np.arctan2(B[..., 1, 0], B[..., 0, 0])
    theta = np.arctan2(-B[..., 2, 0], np.hypot(B[..., 2, 1], B[..., 2, 2]))
    phi = np.arctan2(B[..., 2, 1], B[..., 2, 2])
    return np.stack([psi, theta, phi], axis=-1)
