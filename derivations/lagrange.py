# Chapter "The Lagrangian": Lag of Eq. (26), Lagrange's equations, and their agreement with Euler's.
"""The Lagrangian of the quadcopter and Lagrange's equations (paper Eqs. 26-28, 30)."""

import sympy as sp

from .symbols import t

__all__ = [
    "lagrangian",
    "lagrange_lhs",
    "rotational_forces",
    "translational_forces",
]


def lagrangian(m, g, r, I, Omega):
    """Lag = 1/2 m (dr, dr) + 1/2 (I Omega, Omega) - m g r_3, Eq. (26)."""
    dr = r.diff(t)
    return sp.Rational(1, 2) * m * dr.dot(dr) + sp.Rational(1, 2) * Omega.dot(I * Omega) - m * g * r[2]


def lagrange_lhs(Lag, q):
    """d/dt dLag/d(dq_k) - dLag/dq_k for each generalised coordinate q_k."""
    return sp.Matrix([Lag.diff(qk.diff(t)).diff(t) - Lag.diff(qk) for qk in q])


def rotational_forces(J, T):
    """Generalised forces of the angles: J^T T, since the virtual work is T . Omega = T . J dq."""
    return J.T * T


def translational_forces(B, thrust):
    """Generalised forces of the position: B (0, 0, thrust), the thrust in stationary components (Eq. 30)."""
    return B * sp.Matrix([0, 0, thrust])
