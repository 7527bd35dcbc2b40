# Chapter "Angular velocity": Omega from B^T dB/dt, from the intermediate axes, the matrix J and Eq. (19).
"""Body angular velocity Omega (Eq. 18), its derivative (Eq. 19) and the rate matrix J."""

import sympy as sp

from .frames import rot_y, rot_z
from .symbols import angle_rates, t, trig_collect

__all__ = [
    "skew",
    "vee",
    "body_rate_matrix",
    "body_rates_from_B",
    "intermediate_axes",
    "inertial_angular_velocity",
    "body_rates_from_omega",
    "rate_matrix",
    "body_angular_acceleration",
]

_E = sp.eye(3)


def skew(v):
    """The cross-product matrix [v]_x, with [v]_x w = v x w."""
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def vee(S):
    """The vector v of a skew-symmetric matrix S = [v]_x (the inverse of ``skew``)."""
    return sp.Matrix([S[2, 1], S[0, 2], S[1, 0]])


def body_rate_matrix(B):
    """B^T dB/dt, simplified entry by entry: the skew matrix [Omega]_x of Eq. (11)."""
    return (B.T * B.diff(t)).applyfunc(lambda e: trig_collect(e, angle_rates))


def body_rates_from_B(B):
    """Omega read off the skew-symmetric matrix B^T dB/dt (first route to Eq. 18)."""
    return vee(body_rate_matrix(B))


def intermediate_axes(psi, theta):
    """The intermediate axes E_2^(-2) = R_psi e_2 and E_1^(-1) = R_psi R_theta e_1, in the stationary frame."""
    E2_m2 = rot_z(psi) * _E[:, 1]
    E1_m1 = rot_z(psi) * rot_y(theta) * _E[:, 0]
    return E2_m2, E1_m1


def inertial_angular_velocity(psi, theta, phi):
    """omega of Eq. (13): each angle rate about the axis its rotation turns about, in the stationary frame."""
    E2_m2, E1_m1 = intermediate_axes(psi, theta)
    return psi.diff(t) * _E[:, 2] + theta.diff(t) * E2_m2 + phi.diff(t) * E1_m1


def body_rates_from_omega(B, omega):
    """Omega = B^T omega of Eq. (12), simplified entry by entry (second route to Eq. 18)."""
    return (B.T * omega).applyfunc(lambda e: trig_collect(e, angle_rates))


def rate_matrix(Omega, rates):
    """J = dOmega/d(rates): Omega = J (dpsi, dtheta, dphi)^T, since Omega is linear in the rates."""
    return Omega.jacobian(rates)


def body_angular_acceleration(Omega):
    """dOmega/dt of Eq. (19), by differentiating Eq. (18) in time."""
    return Omega.diff(t)
