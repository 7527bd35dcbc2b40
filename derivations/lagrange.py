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
    return (sp.Rational(1, 2) * m * dr.dot(dr)
            + sp.Rational(1, 2) * Omega.dot(I * Omega)
            - m * g * r[2])


def lagrange_lhs(Lag, q):
    """d/dt dLag/d(dq_k) - dLag/dq_k for each generalised coordinate q_k."""
    return sp.Matrix([Lag.diff(qk.diff(t)).diff(t) - Lag.diff(qk) for qk in q])


def rotational_forces(J, T):
    """Generalised forces of the angles: J^T T.

    The virtual work is T . Omega = T . J dq = (J^T T) . dq.
    """
    return J.T * T


def translational_forces(B, thrust):
    """Generalised forces of the position: B (0, 0, thrust) (Eqs. 28, 30).

    That is the total thrust in stationary components.
    """
    return B * sp.Matrix([0, 0, thrust])


def kinetic_matrix(Lag, rates):
    """The matrix M of the rotational kinetic energy in Eq. (26).

    Lag is quadratic in the angle rates: with Omega = J dq,
    1/2 (I Omega, Omega) = 1/2 dq^T M dq and M = J^T I J. A quadratic
    form's matrix is its Hessian. Entries are trigsimp'd.
    """
    return sp.hessian(Lag, rates).applyfunc(sp.trigsimp)


def euler_defect(Lag, q, J, I, Omega):
    """Angle rows of Lagrange's equations minus J^T (left side of Eq. 29).

    Zero for every motion if d/dt dLag/d(dq) - dLag/dq equals
    J^T (I dOmega/dt + Omega x I Omega); entries simplified by
    ``compare.difference``.
    """
    return difference(lagrange_lhs(Lag, q), J.T * euler_lhs(I, Omega))


def linear_form(lhs, Q, accels):
    """Lagrange's equations lhs = Q as M ddq = b (they are linear in ddq)."""
    return sp.linear_eq_to_matrix(list(lhs - Q), list(accels))


def solve_accelerations(M, b):
    """ddq = adj(M) b / det(M), with det M factored and trigsimp'd."""
    return M.adjugate() * b / sp.trigsimp(sp.factor(M.det()))


# cos and sin of each plain angle symbol, and the relations c^2 + s^2 = 1.
_COS, _SIN = sp.symbols("c1:4"), sp.symbols("s1:4")
_TRIG_SYMBOLS = {
    **{sp.cos(a): c for a, c in zip((PSI, THETA, PHI), _COS)},
    **{sp.sin(a): s for a, s in zip((PSI, THETA, PHI), _SIN)},
}
_PYTHAGORAS = [s**2 + c**2 - 1 for c, s in zip(_COS, _SIN)]


def trig_remainder(expr):
    """The numerator of expr reduced modulo cos^2 + sin^2 = 1, per angle.

    A fast, exact zero test for the checks of Eqs. (27) and (29). cos and
    sin of psi, theta, phi become plain symbols c, s, and the expanded
    numerator is divided by the three polynomials s^2 + c^2 - 1. Their
    leading terms s^2 have no common factor, so they form a Groebner
    basis and the remainder is unique: it is 0 exactly when expr is zero
    for all angles and rates (where its denominator is not).
    """
    numerator, _ = sp.fraction(sp.together(to_state_symbols(expr)))
    numerator = sp.expand(numerator).xreplace(_TRIG_SYMBOLS)
    return sp.reduced(numerator, _PYTHAGORAS, *_SIN, *_COS)[1]


def momentum_from_lagrangian(I, B, w):
    """dLag/d(omega), omega = w, of the rotational part of Eq. (26): Eq. (27).

    With Omega = B^T omega (Eq. 12) the energy is 1/2 omega^T B I B^T omega,
    whose gradient B I B^T omega = B H is h of Eq. (15).
    """
    Omega = B.T * w
    Lag_rot = sp.Rational(1, 2) * Omega.dot(I * Omega)
    return sp.Matrix([Lag_rot.diff(wk) for wk in w])


def momentum_rate_on_body_axes(B, h):
    """(dh/dt, B E_k), k = 1, 2, 3, i.e. B^T dh/dt: Eq. (27), reading 1."""
    return B.T * h.diff(t)


def rate_of_body_components(B, h):
    """d/dt (h, B E_k), k = 1, 2, 3, i.e. d/dt (B^T h): Eq. (27), reading 2."""
    return (B.T * h).diff(t)


def generalised_momenta(Lag, q):
    """p_k = dLag/d(dq_k) for each generalised coordinate q_k, Eq. (26)."""
    return sp.Matrix([Lag.diff(qk.diff(t)) for qk in q])


def energy(Lag, q):
    """Jacobi's energy sum_k dq_k p_k - Lag: kinetic + potential, Eq. (26)."""
    p = generalised_momenta(Lag, q)
    return sum(qk.diff(t) * pk for qk, pk in zip(q, p)) - Lag
