# Chapter "Moving and stationary frames": the elementary rotations, Arnold's operator B, its base vectors.
"""Arnold's operator B = R_psi R_theta R_phi and the moving base vectors (paper Eqs. 4-10)."""

import sympy as sp

from .symbols import trig_collect

__all__ = [
    "rot_z",
    "rot_y",
    "rot_x",
    "operator_B",
    "base_vectors",
    "orthogonality_defect",
]


def rot_z(psi):
    """Rotation by psi about the third axis, R_psi of Eq. (5)."""
    c, s = sp.cos(psi), sp.sin(psi)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_y(theta):
    """Rotation by theta about the second axis, R_theta of Eq. (6)."""
    c, s = sp.cos(theta), sp.sin(theta)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_x(phi):
    """Rotation by phi about the first axis, R_phi of Eq. (7)."""
    c, s = sp.cos(phi), sp.sin(phi)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def operator_B(psi, theta, phi):
    """Arnold's operator B = R_psi R_theta R_phi of Eq. (4), mapping body components to inertial ones."""
    return rot_z(psi) * rot_y(theta) * rot_x(phi)


def base_vectors(B):
    """The moving base vectors B E_1, B E_2, B E_3 in the stationary frame (Eqs. 8-10): B's columns."""
    return [B[:, k] for k in range(3)]


def orthogonality_defect(B):
    """B^T B - I, simplified entry by entry; the zero matrix exactly when B is orthogonal."""
    return (B.T * B - sp.eye(3)).applyfunc(trig_collect)
