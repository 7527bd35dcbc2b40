# Attitude from an IMU alone: the complementary filter on roll and pitch, and Mahony's nonlinear
# complementary filter on SO(3) with gyroscope-bias estimation; both run one vehicle or a batch.
"""``ComplementaryFilter`` and ``MahonyFilter``: attitude from gyroscope and accelerometer."""

import math

import numpy as np

from ._validate import finite_array

__all__ = ["tilt_from_accel", "ComplementaryFilter", "MahonyFilter", "so3_exp"]


def tilt_from_accel(accel):
    """Pitch and roll (theta, phi) [rad] of a vehicle at rest from its accelerometer reading [m/s^2].

    At rest a = B^T g e_3 = g (-sin theta, sin phi cos theta, cos phi cos theta), so
    theta = atan2(-a1, sqrt(a2^2 + a3^2)) and phi = atan2(a2, a3). Shape (..., 3) -> (..., 2).
    """
    a = np.asarray(accel, dtype=float)
    return np.stack([np.arctan2(-a[..., 0], np.hypot(a[..., 1], a[..., 2])), np.arctan2(a[..., 1], a[..., 2])],
                    axis=-1)


def _check_gain(name, value):
    v = float(finite_array(name, value))
    if not v >= 0:
        raise ValueError(f"{name} must be a non-negative gain [1/s], got {value!r}")
    return v


class ComplementaryFilter:
    """Euler angles from the gyroscope (high frequencies) and the accelerometer's tilt (low frequencies).

    Each step integrates the angle rates J^-1(theta, phi) w and blends the result with the tilt the
    accelerometer gives at rest: angles <- alpha (angles + dt J^-1 w) + (1 - alpha) angles_acc for pitch
    and roll, alpha = tau / (tau + dt). For small angles this is the filter
    (tau s angle_gyro + angle_acc) / (tau s + 1): a crossover at 1 / tau [rad/s]. Yaw is integrated
    from the gyroscope alone.

    Parameters
    ----------
    tau : float
        Time constant [s] of the crossover.
    angles0 : array_like, shape (3,) or (N, 3), optional
        Initial (psi, theta, phi) [rad]; a batch runs N filters.
    """

    def __init__(self, tau, angles0=(0.0, 0.0, 0.0)):
        self.tau = float(finite_array("tau", tau))
        if not self.tau > 0:
            raise ValueError(f"tau must be a positive time constant [s], got {tau!r}")
        self.angles = finite_array("angles0", angles0).copy()

    def update(self, gyro, accel, dt):
        """One step with gyro [rad/s] and accel [m/s^2] readings, shape (3,) or (N, 3); returns the angles."""
        w = np.asarray(gyro, dtype=float)
        th, ph = self.angles[..., 1], self.angles[..., 2]
        ct = np.cos(th)
        w2, w3 = w[..., 1], w[..., 2]
        rates = np.stack([(np.sin(ph) * w2 + np.cos(ph) * w3) / ct, np.cos(ph) * w2 - np.sin(ph) * w3,
                          w[..., 0] + np.tan(th) * (np.sin(ph) * w2 + np.cos(ph) * w3)], axis=-1)
        gyro_angles = self.angles + dt * rates
        alpha = self.tau / (self.tau + dt)
        out = gyro_angles.copy()
        out[..., 1:] = alpha * gyro_angles[..., 1:] + (1 - alpha) * tilt_from_accel(accel)
        self.angles = out
        return out


def _skew(v):
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1), np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def so3_exp(v):
    """The rotation exp([v]_x) by Rodrigues' formula, v [rad] of shape (..., 3) -> (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    if v.shape == (3,):  # one rotation: plain floats, several times faster than the batch path below
        x, y, z = v.tolist()
        th2 = x * x + y * y + z * z
        th = math.sqrt(th2)
        a, b = (1.0 - th2 / 6, 0.5 - th2 / 24) if th < 1e-8 else (math.sin(th) / th, (1 - math.cos(th)) / th2)
        K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        return np.eye(3) + a * K + b * (K @ K)
    th = np.linalg.norm(v, axis=-1)[..., None, None]
    K = _skew(v)
    small = th < 1e-8
    a = np.where(small, 1.0 - th**2 / 6, np.sin(th) / np.where(small, 1.0, th))
    b = np.where(small, 0.5 - th**2 / 24, (1 - np.cos(th)) / np.where(small, 1.0, th**2))
    return np.eye(3) + a * K + b * (K @ K)


class MahonyFilter:
    """Mahony's nonlinear complementary filter on SO(3) with gyroscope-bias estimation.

    With R the estimate of Arnold's operator B (body to stationary), v = R^T e_3 the direction gravity
    should show in body axes and a_n = a / norm(a) the measured one, the correction is
    w_mes = a_n x v. Each step (Mahony et al. 2008, Eq. 48, explicit form)::

        b   <- b - k_I w_mes dt
        R   <- R exp([w - b + k_P w_mes]_x dt)

    For small errors the tilt error obeys e'' + k_P e' + k_I e = 0 (see
    ``derivations.estimation.mahony_error_dynamics``): the estimate follows the accelerometer below
    about k_P [rad/s] and the gyroscope above, and the bias converges with the rate k_I / k_P.

    Parameters
    ----------
    k_P, k_I : float
        Proportional [1/s] and integral [1/s^2] gains.
    R0 : array_like, shape (3, 3) or (N, 3, 3), optional
        Initial attitude; default level. A batch runs N filters.
    b0 : array_like, shape (3,) or (N, 3), optional
        Initial bias estimate [rad/s].

    References
    ----------
    R. Mahony, T. Hamel, J.-M. Pflimlin, "Nonlinear complementary filters on the special orthogonal
    group", IEEE Trans. Automatic Control 53(5), 2008.
    """

    def __init__(self, k_P=1.0, k_I=0.3, R0=None, b0=None):
        self.k_P = _check_gain("k_P", k_P)
        self.k_I = _check_gain("k_I", k_I)
        self.R = np.eye(3) if R0 is None else finite_array("R0", R0).copy()
        self.b = np.zeros(self.R.shape[:-2] + (3,)) if b0 is None else finite_array("b0", b0).copy()

    def update(self, gyro, accel, dt):
        """One step with gyro [rad/s] and accel [m/s^2] readings, shape (3,) or (N, 3); returns R."""
        a = np.asarray(accel, dtype=float)
        a_n = a / np.linalg.norm(a, axis=-1, keepdims=True)
        v = self.R[..., 2, :]  # R^T e_3
        w_mes = np.cross(a_n, v)
        self.b = self.b - self.k_I * w_mes * dt
        omega = np.asarray(gyro, dtype=float) - self.b + self.k_P * w_mes
        self.R = self.R @ so3_exp(omega * dt)
        return self.R
