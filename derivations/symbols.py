# The symbols shared by every derivation step, and the map from time functions to state symbols.
"""Symbols of the model: Tait-Bryan angles as functions of time, state symbols and parameters."""

import sympy as sp
from sympy.physics.mechanics import dynamicsymbols

__all__ = [
    "t",
    "psi",
    "theta",
    "phi",
    "angles",
    "angle_rates",
    "angle_accels",
    "PSI",
    "THETA",
    "PHI",
    "DPSI",
    "DTHETA",
    "DPHI",
    "ATTITUDE_STATE",
    "STATE",
    "INPUTS",
    "r1",
    "r2",
    "r3",
    "position",
    "u",
    "to_state_symbols",
    "m",
    "g",
    "I11",
    "I22",
    "I33",
    "L",
    "kF",
    "kM",
    "PARAMS",
    "trig_collect",
]

#: Time, the one independent variable.
t = dynamicsymbols._t

#: Tait-Bryan angles psi (yaw, about e3), theta (pitch, about E2^-2), phi (roll, about E1^-1) [rad].
psi, theta, phi = dynamicsymbols("psi theta phi", real=True)

angles = sp.Matrix([psi, theta, phi])
angle_rates = angles.diff(t)
angle_accels = angle_rates.diff(t)

# Plain symbols for numeric code: the paper's attitude state x of Eq. (33) is
# (dpsi, dtheta, dphi, psi, theta, phi).
DPSI, DTHETA, DPHI = sp.symbols("dpsi dtheta dphi", real=True)
PSI, THETA, PHI = sp.symbols("psi theta phi", real=True)
DDPSI, DDTHETA, DDPHI = sp.symbols("ddpsi ddtheta ddphi", real=True)

#: Eq. (33), in this order.
ATTITUDE_STATE = (DPSI, DTHETA, DPHI, PSI, THETA, PHI)

#: Position of the centre of mass in the stationary frame [m], as functions of time.
r1, r2, r3 = dynamicsymbols("r1 r2 r3", real=True)
position = sp.Matrix([r1, r2, r3])
R1, R2, R3 = sp.symbols("r1 r2 r3", real=True)
DR1, DR2, DR3 = sp.symbols("dr1 dr2 dr3", real=True)
DDR1, DDR2, DDR3 = sp.symbols("ddr1 ddr2 ddr3", real=True)

#: The 12-state of the book: Eq. (33) followed by position [m] and velocity [m/s].
STATE = ATTITUDE_STATE + (R1, R2, R3, DR1, DR2, DR3)

#: Body angular velocity components (Omega_1, Omega_2, Omega_3) as plain symbols [rad/s], for
#: the rotation-matrix form of the equations, which has no Euler angles.
OMEGA = sp.symbols("Omega1:4", real=True)

#: Eq. (35): the squared motor speeds u_i = omega_Mi^2 [rpm^2].
u = sp.symbols("u1:5", nonnegative=True)
INPUTS = u

# Parameters of Fig. 3 and Eqs. (24)-(25): mass [kg], gravity [m/s^2], principal moments of
# inertia [kg m^2], arm length [m], and per-motor thrust [N/rpm^2] and moment [N m/rpm^2]
# coefficients.
m, g, I11, I22, I33, L = sp.symbols("m g I11 I22 I33 L", positive=True)
kF = sp.symbols("kF1:5", positive=True)
kM = sp.symbols("kM1:5", positive=True)

#: The parameter arguments of every generated function, in this order.
PARAMS = (m, g, I11, I22, I33, L, *kF, *kM)

_TO_STATE = {
    **dict(zip(angle_accels, (DDPSI, DDTHETA, DDPHI))),
    **dict(zip(angle_rates, (DPSI, DTHETA, DPHI))),
    **dict(zip(angles, (PSI, THETA, PHI))),
    **dict(zip(position.diff(t, 2), (DDR1, DDR2, DDR3))),
    **dict(zip(position.diff(t), (DR1, DR2, DR3))),
    **dict(zip(position, (R1, R2, R3))),
}


def to_state_symbols(expr):
    """Replace psi(t), its derivatives, etc. by the plain symbols used in generated code.

    Second derivatives are replaced before first derivatives, and those before the angles,
    so that ``Derivative(psi(t), t)`` never turns into ``Derivative(psi, t)``.
    """
    # xreplace walks the tree once and matches whole nodes, so the order above is safe.
    return sp.sympify(expr).xreplace(_TO_STATE)


def trig_collect(expr, terms=()):
    """Simplify a trigonometric polynomial cheaply: expand, collect on ``terms``, trigsimp.

    Collecting on the angle rates first leaves trigsimp small coefficient expressions, which
    is several times faster than calling it on the expanded sum.
    """
    expr = sp.expand(expr)
    if terms:
        expr = sp.collect(expr, list(terms), evaluate=False)
        return sp.Add(*(sp.trigsimp(coeff) * key for key, coeff in expr.items()))
    return sp.trigsimp(expr)
