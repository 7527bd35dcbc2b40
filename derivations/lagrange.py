# Chapter "The Lagrangian": Lag of Eq. (26), Lagrange's equations, and their agreement with Euler's.
"""The Lagrangian of the quadcopter and Lagrange's equations (paper Eqs. 26-28, 30)."""

import sympy as sp

from .compare import difference
from .euler import euler_lhs
from .symbols import PHI, PSI, THETA, t, to_state_symbols

__all__ = [
    "lagrangian",
    "lagrange_lhs",
    "rotational_forces",
    "translational_forces",
    "kinetic_matrix",
    "euler_defect",
    "linear_form",
    "solve_accelerations",
    "trig_remainder",
    "momentum_from_lagrangian",
    "momentum_rate_on_body_axes",
    "rate_of_body_components",
    "generalised_momenta",
    "energy",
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


def kinetic_matrix(Lag, rates):
    """The matrix of the rotational kinetic energy in Eq. (26): the Hessian of Lag in the rates.

    Lag is quadratic in the angle rates, 1/2 (I Omega, Omega) = 1/2 dq^T M dq with
    Omega = J dq, so M = J^T I J is its matrix of second derivatives. Entries trigsimp'd.
    """
    return sp.hessian(Lag, rates).applyfunc(sp.trigsimp)


def euler_defect(Lag, q, J, I, Omega):
    """Angle rows of Lagrange's equations minus J^T times the left side of Eq. (29).

    It is zero for every motion, d/dt dLag/d(dq) - dLag/dq = J^T (I dOmega/dt + Omega x I
    Omega): each entry is expanded and trigsimp'd by ``compare.difference``.
    """
    return difference(lagrange_lhs(Lag, q), J.T * euler_lhs(I, Omega))


def linear_form(lhs, Q, accels):
    """Lagrange's equations lhs = Q as M ddq = b: they are linear in the accelerations."""
    return sp.linear_eq_to_matrix(list(lhs - Q), list(accels))


def solve_accelerations(M, b):
    """ddq = adj(M) b / det(M) (Cramer's rule), with det M factored and trigsimp'd."""
    return M.adjugate() * b / sp.trigsimp(sp.factor(M.det()))


# cos and sin of each plain angle symbol, and the relations c^2 + s^2 = 1 between them.
_COS, _SIN = sp.symbols("c1:4"), sp.symbols("s1:4")
_TRIG_SYMBOLS = {
    **{sp.cos(a): c for a, c in zip((PSI, THETA, PHI), _COS)},
    **{sp.sin(a): s for a, s in zip((PSI, THETA, PHI), _SIN)},
}
_PYTHAGORAS = [s**2 + c**2 - 1 for c, s in zip(_COS, _SIN)]


def trig_remainder(expr):
    """The numerator of expr reduced modulo cos^2 + sin^2 = 1 for psi, theta and phi.

    A fast and exact zero test. Each cos and sin of an angle becomes a plain symbol c, s;
    the expanded numerator is divided by the three polynomials s^2 + c^2 - 1. Their
    leading terms s^2 have no common factor, so they form a Groebner basis and the
    remainder is unique: it is 0 exactly when expr vanishes for all angles and rates
    (where its denominator does not).
    """
    numerator, _ = sp.fraction(sp.together(to_state_symbols(expr)))
    numerator = sp.expand(numerator).xreplace(_TRIG_SYMBOLS)
    return sp.reduced(numerator, _PYTHAGORAS, *_SIN, *_COS)[1]


def momentum_from_lagrangian(I, B, w):
    """dLag/d(omega) of the rotational part of Eq. (26), written with omega = w (Eq. 27).

    With Omega = B^T omega (Eq. 12), 1/2 (I Omega, Omega) = 1/2 omega^T (B I B^T) omega,
    so the gradient with respect to omega is B I B^T omega = B H = h, Eq. (15).
    """
    Omega = B.T * w
    Lag_rot = sp.Rational(1, 2) * Omega.dot(I * Omega)
    return sp.Matrix([Lag_rot.diff(wk) for wk in w])


def momentum_rate_on_body_axes(B, h):
    """(dh/dt, B E_k), k = 1, 2, 3, i.e. B^T dh/dt: the left of Eq. (27) read on B E_k."""
    return B.T * h.diff(t)


def rate_of_body_components(B, h):
    """d/dt (h, B E_k), k = 1, 2, 3, i.e. d/dt (B^T h) = dH/dt: the other reading."""
    return (B.T * h).diff(t)


def generalised_momenta(Lag, q):
    """p_k = dLag/d(dq_k) for each generalised coordinate q_k of Eq. (26)."""
    return sp.Matrix([Lag.diff(qk.diff(t)) for qk in q])


def energy(Lag, q):
    """Jacobi's energy sum_k dq_k p_k - Lag: kinetic plus potential energy of Eq. (26)."""
    return sum(qk.diff(t) * pk for qk, pk in zip(q, generalised_momenta(Lag, q))) - Lag
