# Chapter "Other frames": any rotor layout as data, the body wrench it makes, and the state equation
# that wrench drives (full inertia tensor). The paper's "+" quad is one instance of it.
"""The general multirotor: rotors as data, the body wrench, the allocation matrix and the state equation."""

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import angular_velocity as av
from . import euler, frames
from .symbols import (
    I11,
    I22,
    I33,
    OMEGA,
    STATE,
    angle_accels,
    angle_rates,
    g,
    m,
    phi,
    position,
    psi,
    t,
    theta,
    to_state_symbols,
)
from .state import inverse_rate_matrix

__all__ = [
    "Rotor",
    "E3",
    "rotor_force",
    "rotor_torque",
    "body_wrench",
    "allocation_matrix",
    "thrust_torque_rows",
    "plus_rotors",
    "x_rotors",
    "ring_rotors",
    "FORCE",
    "TORQUE",
    "WRENCH",
    "INERTIA",
    "INERTIA_INVERSE",
    "RIGID_PARAMS",
    "symmetric_matrix",
    "angular_accelerations",
    "translational_accelerations",
    "WrenchModel",
    "wrench_model",
    "principal_substitution",
    "with_rotors",
    "attitude_input_matrix",
    "plus_torque",
    "plus_input_matrix",
    "plus_state_function",
]

E3 = sp.Matrix([0, 0, 1])


@dataclass(frozen=True)
class Rotor:
    """One rotor: hub position rho [m] and unit thrust axis a in body components, spin s = +-1
    (+1: the reaction moment acts along +a), thrust and moment coefficients kF, kM."""

    position: sp.Matrix
    axis: sp.Matrix
    spin: int
    kF: sp.Expr
    kM: sp.Expr


def rotor_force(rotor, u_i):
    """The thrust of one rotor, kF u a (Eq. 24 along the rotor's own axis)."""
    return rotor.kF * u_i * rotor.axis


def rotor_torque(rotor, u_i):
    """Its torque about the centre of mass: rho x (kF u a) + s kM u a (Eq. 20 for one rotor, with Eq. 25)."""
    return rotor.position.cross(rotor_force(rotor, u_i)) + rotor.spin * rotor.kM * u_i * rotor.axis


def body_wrench(rotors, u):
    """The body force and torque, summed over the rotors: (sum kF u a, sum rho x kF u a + s kM u a)."""
    F, T = sp.zeros(3, 1), sp.zeros(3, 1)
    for rotor, u_i in zip(rotors, u):
        F += rotor_force(rotor, u_i)
        T += rotor_torque(rotor, u_i)
    return F, T


def allocation_matrix(rotors, u):
    """The (6, n) matrix that maps u to (force; torque): the wrench is linear in u, so it is its Jacobian."""
    F, T = body_wrench(rotors, u)
    return sp.Matrix.vstack(F, T).jacobian(sp.Matrix(u))


def thrust_torque_rows(A):
    """The (4, n) thrust-torque view of an allocation matrix: rows force E_3, torque E_1, E_2, E_3."""
    return A[2:, :]


def plus_rotors(L, kF, kM):
    """The paper's "+" quad: the positions and spins of the Euler chapter, vertical axes."""
    return [Rotor(r, E3, s, f, k) for r, s, f, k in zip(euler.rotor_positions(L), euler.ROTOR_SPIN, kF, kM)]


def ring_rotors(n, L, kF, kM, spins, first_angle=0, axes=None):
    """n rotors at radius L, rotor i at angle first_angle + 2 pi i / n from E_1 (anticlockwise seen from
    above), with the given spins and thrust axes (default E_3)."""
    rotors = []
    for i in range(n):
        a = first_angle + 2 * sp.pi * i / n
        axis = E3 if axes is None else axes[i]
        rotors.append(Rotor(sp.Matrix([L * sp.cos(a), L * sp.sin(a), 0]), axis, spins[i], kF[i], kM[i]))
    return rotors


def x_rotors(L, kF, kM):
    """The "x" quad of ``quadlib.x_frame``: the "+" quad turned by 45 degrees about E_3, numbering and
    spins kept (rotor 1 front right on +E_1, -E_2; 2 rear right; 3 front left; 4 rear left)."""
    c = s = 1 / sp.sqrt(2)
    turn = sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return [Rotor(turn * r.position, r.axis, r.spin, r.kF, r.kM) for r in plus_rotors(L, kF, kM)]


# --------------------------------------------------------------------- the rigid body under a wrench

#: Body force (F_b1, F_b2, F_b3) [N] and torque (T_b1, T_b2, T_b3) [N m], in body components.
FORCE = sp.symbols("Fb1:4", real=True)
TORQUE = sp.symbols("Tb1:4", real=True)
WRENCH = FORCE + TORQUE


def symmetric_matrix(prefix):
    """A symmetric 3x3 matrix of six symbols prefix11, prefix12, ..., prefix33."""
    names = {}
    for i in range(3):
        for j in range(i, 3):
            names[i, j] = names[j, i] = sp.Symbol(f"{prefix}{i + 1}{j + 1}", real=True)
    return sp.Matrix(3, 3, lambda i, j: names[i, j])


#: The inertia tensor (Eq. 23 with the products of inertia kept) and its inverse, as independent symbols:
#: generated code receives both as data, so it needs no matrix inverse of its own.
_I12, _I13, _I23 = sp.symbols("I12 I13 I23", real=True)
INERTIA = sp.Matrix([[I11, _I12, _I13], [_I12, I22, _I23], [_I13, _I23, I33]])
INERTIA_INVERSE = symmetric_matrix("K")

#: The parameter arguments of the generated wrench-driven functions, in this order.
RIGID_PARAMS = (m, g, *[INERTIA[i, j] for i in range(3) for j in range(i, 3)],
                *[INERTIA_INVERSE[i, j] for i in range(3) for j in range(i, 3)])


def angular_accelerations(J_inv, I, I_inv, Omega, T):
    """(ddpsi, ddtheta, ddphi) = J^-1 (I^-1 (T - Omega x I Omega) - dJ/dt dq) for any symmetric I."""
    rates_only = av.body_angular_acceleration(Omega).xreplace({a: 0 for a in angle_accels})
    return J_inv * (I_inv * (T - Omega.cross(I * Omega)) - rates_only)


def translational_accelerations(m, g, B, F):
    """d2r/dt2 = -g e_3 + B F / m: Eq. (30) with a body force of any direction."""
    return sp.Matrix([0, 0, -g]) + B * F / m


@dataclass(frozen=True)
class WrenchModel:
    """The 12-state equation driven by a body wrench w = (F; T), in plain state symbols."""

    Omega: sp.Matrix  # (3, 1) body rates, Eq. (18)
    qdd: sp.Matrix  # (3, 1) angular accelerations
    f: sp.Matrix  # (12, 1) f(x, w)
    A: sp.Matrix  # (12, 12) df/dx at fixed w
    W: sp.Matrix  # (12, 6) df/dw
    G: sp.Matrix  # (3, 3) d(qdd)/dT = J^-1 I^-1, the attitude rows' input map
    drift: sp.Matrix  # (6, 1) attitude derivative at zero wrench, Eq. (36) for any inertia
    Omega_dot: sp.Matrix  # (3, 1) I^-1 (T - Omega x I Omega) with Omega as plain symbols
    Omega_t: sp.Matrix  # (3, 1) Eq. (18) in the angles as functions of time


@lru_cache(maxsize=None)
def wrench_model():
    """Derive f(x, w) for a full inertia tensor (symbols INERTIA and INERTIA_INVERSE); cached."""
    B = frames.operator_B(psi, theta, phi)
    Omega = av.body_rates_from_omega(B, av.inertial_angular_velocity(psi, theta, phi))
    F, T = sp.Matrix(FORCE), sp.Matrix(TORQUE)
    J_inv = inverse_rate_matrix(theta, phi)
    qdd = angular_accelerations(J_inv, INERTIA, INERTIA_INVERSE, Omega, T)
    rdd = translational_accelerations(m, g, B, F)
    f = to_state_symbols(sp.Matrix([*qdd, *angle_rates, *position.diff(t), *rdd]))
    qdd_s = to_state_symbols(qdd)
    zero_w = dict.fromkeys(WRENCH, 0)
    W_sym = sp.Matrix(OMEGA)
    return WrenchModel(
        Omega=to_state_symbols(Omega),
        qdd=qdd_s,
        f=f,
        A=f.jacobian(sp.Matrix(STATE)),
        W=f.jacobian(sp.Matrix(WRENCH)),
        G=to_state_symbols(J_inv * INERTIA_INVERSE),
        drift=sp.Matrix([*qdd_s.xreplace(zero_w), *to_state_symbols(angle_rates)]),
        Omega_dot=INERTIA_INVERSE * (T - W_sym.cross(INERTIA * W_sym)),
        Omega_t=Omega,
    )


def principal_substitution(I=(I11, I22, I33)):
    """Products of inertia zero and I^-1 = diag(1 / I_kk): the principal-axes special case, as a dict."""
    sub = {INERTIA[i, j]: 0 for i in range(3) for j in range(3) if i != j}
    sub.update({INERTIA_INVERSE[i, j]: 0 for i in range(3) for j in range(3) if i != j})
    sub.update({INERTIA[k, k]: I[k] for k in range(3)})
    sub.update({INERTIA_INVERSE[k, k]: 1 / I[k] for k in range(3)})
    return sub


def with_rotors(expr, rotors, u):
    """Substitute the wrench of ``rotors`` at inputs ``u`` into an expression in WRENCH."""
    F, T = body_wrench(rotors, u)
    return sp.sympify(expr).xreplace(dict(zip(WRENCH, [*F, *T])))


def attitude_input_matrix(rotors, u, principal=True):
    """B_G of Eq. (37) for any layout: d(ddq)/du = J^-1 I^-1 (torque rows of the allocation), then zeros."""
    M = wrench_model()
    G = M.G.xreplace(principal_substitution()) if principal else M.G
    top = G * allocation_matrix(rotors, u)[3:, :]
    return sp.Matrix.vstack(top, sp.zeros(3, len(u)))


# ------------------------------------------------------------ the paper's quad as a special case


def plus_torque():
    """The body torque of the "+" layout from the general wrench: compare with Eq. (29)."""
    from .symbols import L, kF, kM, u

    return body_wrench(plus_rotors(L, kF, kM), u)[1]


def plus_input_matrix():
    """B_G of the "+" layout from the general derivation, entries simplified: compare with Eqs. (37), (39)-(41)."""
    from .symbols import L, kF, kM, u

    return attitude_input_matrix(plus_rotors(L, kF, kM), u).applyfunc(sp.simplify)


def plus_state_function():
    """f(x, u) of the "+" quad from the general model (principal axes, the "+" wrench)."""
    from .symbols import L, kF, kM, u

    f = wrench_model().f.xreplace(principal_substitution())
    return with_rotors(f, plus_rotors(L, kF, kM), u)
