# Chapter "State equation and input matrix": F(x), B_G, the 12-state f(x, u), its Jacobians and hover.
"""The state equation x' = F(x) + B_G(x) u (paper Eqs. 32-41), extended to 12 states."""

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import angular_velocity as av
from . import euler, frames, lagrange
from .symbols import (
    DPHI,
    DPSI,
    DTHETA,
    INPUTS,
    STATE,
    L,
    angle_accels,
    angle_rates,
    g,
    kF,
    kM,
    m,
    phi,
    position,
    psi,
    t,
    theta,
    to_state_symbols,
    u,
)

__all__ = [
    "inverse_rate_matrix",
    "angular_accelerations",
    "drift_part",
    "input_part",
    "translational_accelerations",
    "state_function",
    "hover_input",
    "Model",
    "model",
    "collect_rates",
    "hover_point",
    "hover_linearization",
    "input_term_at",
]


def inverse_rate_matrix(theta, phi):
    """J^-1 in closed form: (dpsi, dtheta, dphi) = J^-1 Omega; four of its entries carry 1/cos(theta)."""
    c, s = sp.cos, sp.sin
    return sp.Matrix(
        [
            [0, s(phi) / c(theta), c(phi) / c(theta)],
            [0, c(phi), -s(phi)],
            [1, s(phi) * s(theta) / c(theta), c(phi) * s(theta) / c(theta)],
        ]
    )


def angular_accelerations(J_inv, I, Omega, T):
    """(ddpsi, ddtheta, ddphi) from Euler's equation: J^-1 (I^-1 (T - Omega x I Omega) - dJ/dt dq).

    dOmega/dt = J ddq + dJ/dt dq (Eq. 19), so the part of dOmega/dt without accelerations is
    dJ/dt dq; I is diagonal, so its inverse is taken entry by entry.
    """
    Omega_dot_rates_only = av.body_angular_acceleration(Omega).xreplace({a: 0 for a in angle_accels})
    I_inv = sp.diag(*[1 / I[k, k] for k in range(3)])
    return J_inv * (I_inv * (T - Omega.cross(I * Omega)) - Omega_dot_rates_only)


def drift_part(qdd, u):
    """The accelerations at zero input: the first three rows of F(x), Eq. (36)."""
    return qdd.xreplace({ui: 0 for ui in u})


def input_part(qdd, u):
    """B_G's first three rows, d(ddq)/du; the accelerations are linear in u (Eq. 37). Entries simplified."""
    return qdd.jacobian(u).applyfunc(sp.simplify)


def translational_accelerations(m, g, B, thrust):
    """d2r/dt2 = -g e_3 + B (0, 0, thrust) / m, Eq. (30)."""
    return sp.Matrix([0, 0, -g]) + lagrange.translational_forces(B, thrust) / m


def state_function(qdd, rdd):
    """f(x, u) for x = (dpsi, dtheta, dphi, psi, theta, phi, r1, r2, r3, dr1, dr2, dr3)."""
    return sp.Matrix([*qdd, *angle_rates, *position.diff(t), *rdd])


def hover_input(kF, kM, L, m, g):
    """u0 with zero body torque and total thrust m g: a linear system in the four u_i, solved exactly."""
    F, M = euler.rotor_forces(kF, kM, u)
    eqs = [*euler.body_torque(L, F, M), euler.total_thrust(F) - m * g]
    sol = sp.solve(eqs, u, dict=True)[0]
    return sp.Matrix([sp.factor(sol[ui]) for ui in u])


@dataclass(frozen=True)
class Model:
    """Every symbolic result of the dynamics chapters, in plain state symbols (see ``symbols.STATE``)."""

    Omega: sp.Matrix  # (3, 1) body rates, Eq. (18)
    T: sp.Matrix  # (3, 1) body torque, Eq. (29)
    qdd: sp.Matrix  # (3, 1) angular accelerations
    F: sp.Matrix  # (6, 1) drift of the attitude state, Eq. (36)
    B_G: sp.Matrix  # (6, 4) input matrix, Eq. (37)
    f: sp.Matrix  # (12, 1) right-hand side of the 12-state equation
    A: sp.Matrix  # (12, 12) df/dx
    B: sp.Matrix  # (12, 4) df/du
    u0: sp.Matrix  # (4, 1) hover input


@lru_cache(maxsize=None)
def model():
    """Run the whole chain of derivation steps once and return the results (cached)."""
    B = frames.operator_B(psi, theta, phi)
    Omega = av.body_rates_from_omega(B, av.inertial_angular_velocity(psi, theta, phi))
    I = euler.principal_inertia()
    F_rot, M_rot = euler.rotor_forces(kF, kM, u)
    T = euler.body_torque(L, F_rot, M_rot)
    qdd = angular_accelerations(inverse_rate_matrix(theta, phi), I, Omega, T)
    rdd = translational_accelerations(m, g, B, euler.total_thrust(F_rot))
    f = to_state_symbols(state_function(qdd, rdd))
    qdd_s = to_state_symbols(qdd)
    F = sp.Matrix([*drift_part(qdd_s, u), *to_state_symbols(angle_rates)])
    B_G = sp.Matrix.vstack(input_part(qdd_s, u), sp.zeros(3, 4))
    x = sp.Matrix(STATE)
    return Model(
        Omega=to_state_symbols(Omega),
        T=T,
        qdd=qdd_s,
        F=F,
        B_G=B_G,
        f=f,
        A=f.jacobian(x),
        B=f.jacobian(sp.Matrix(INPUTS)),
        u0=hover_input(kF, kM, L, m, g),
    )


def collect_rates(expr):
    """Write an expression quadratic in the angle rates as a sum over rate products, each
    coefficient factored: the readable form of f_psi, f_theta, f_phi. For display only."""
    rates = [DPSI, DTHETA, DPHI]
    products = [a * b for i, a in enumerate(rates) for b in rates[i:]]
    terms = sp.collect(sp.expand(expr), products, evaluate=False)
    return sp.Add(*(sp.factor(sp.trigsimp(c)) * k for k, c in terms.items()))


def hover_point(altitude=sp.Symbol("h", positive=True)):
    """The hover state x0 (level, at rest, at r = (0, 0, altitude)) as a substitution dict."""
    values = [0, 0, 0, 0, 0, 0, 0, 0, altitude, 0, 0, 0]
    return dict(zip(STATE, values))


def input_term_at(M, u_value):
    """G(x, u) = B_G(x) u for a given input, simplified; zero for every x at the hover input."""
    return (M.B_G * sp.Matrix(u_value)).applyfunc(sp.simplify)


def hover_linearization(M):
    """A = df/dx and B = df/du at hover, (x0, u0), simplified: the 12-state version of Eq. (38)."""
    at = {**hover_point(), **dict(zip(INPUTS, M.u0))}
    return M.A.xreplace(at).applyfunc(sp.simplify), M.B.xreplace(at).applyfunc(sp.simplify)
