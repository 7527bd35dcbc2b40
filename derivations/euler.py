# Chapter "Angular momentum and Euler's equation": H, h, Euler's equation and the rotor torques.
"""Angular momentum, Euler's equation and the torque of the four rotors (paper Eqs. 15-25, 29)."""

import sympy as sp

from .angular_velocity import body_rate_matrix, skew
from .symbols import I11, I22, I33, t

__all__ = [
    "general_inertia",
    "principal_inertia",
    "body_angular_momentum",
    "inertial_angular_momentum",
    "stationary_inertia",
    "momentum_rate_in_body",
    "euler_lhs",
    "rotor_positions",
    "ROTOR_SPIN",
    "rotor_forces",
    "body_torque",
    "total_thrust",
    "angular_acceleration_from_torque",
]


def general_inertia():
    """The symmetric inertia tensor of Eq. (23) with all six independent entries."""
    return sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"I{min(i, j) + 1}{max(i, j) + 1}"))


def principal_inertia():
    """Eq. (23) with I_kl = 0 for k != l: the body axes are principal axes."""
    return sp.diag(I11, I22, I33)


def body_angular_momentum(I, Omega):
    """H = I Omega, the angular momentum in body components (Eqs. 16 and 22)."""
    return I * Omega


def inertial_angular_momentum(B, H):
    """h = B H, the same angular momentum in stationary components (Eq. 15)."""
    return B * H


def stationary_inertia(B, I):
    """B I B^T, the inertia tensor in stationary components: h = (B I B^T) omega (Eq. 15)."""
    return B * I * B.T


def momentum_rate_in_body(B, H):
    """B^T dh/dt for h = B H by the product rule: (B^T dB/dt) H + dH/dt, with B^T dB/dt from B itself."""
    return body_rate_matrix(B) * H + H.diff(t)


def euler_lhs(I, Omega):
    """B^T dh/dt by the product rule with dB/dt = B [Omega]_x: I dOmega/dt + Omega x (I Omega).

    d(BH)/dt = (dB/dt) H + B dH/dt = B ([Omega]_x H + dH/dt); setting it equal to the
    torque tau = B T and cancelling B gives Euler's equation, the left side of Eq. (29).
    """
    H = body_angular_momentum(I, Omega)
    return H.diff(t) + skew(Omega) * H


def rotor_positions(L):
    """Body-frame positions of rotors 1-4 on a "+" frame of arm length L.

    Rotor 1 sits on -E_2, rotor 2 on -E_1, rotor 3 on +E_1 and rotor 4 on +E_2. This is the
    layout that makes the torque of Eq. (20) equal the paper's Eq. (29).
    """
    return [sp.Matrix([0, -L, 0]), sp.Matrix([-L, 0, 0]), sp.Matrix([L, 0, 0]), sp.Matrix([0, L, 0])]


#: Sign of each rotor's reaction moment about +E_3: rotors 1 and 4 turn clockwise seen from
#: above (their drag pushes the body anticlockwise, +E_3); rotors 2 and 3 turn anticlockwise.
ROTOR_SPIN = (1, -1, -1, 1)


def rotor_forces(kF, kM, u):
    """Thrusts F_i = kF_i u_i (Eq. 24) and reaction moments M_i = kM_i u_i (Eq. 25), u_i = omega_Mi^2."""
    return [k * ui for k, ui in zip(kF, u)], [k * ui for k, ui in zip(kM, u)]


def body_torque(L, F, M):
    """T = sum_i [r_i, F_i E_3] + s_i M_i E_3: Eq. (20) summed over the rotors, in body components."""
    E3 = sp.Matrix([0, 0, 1])
    T = sp.zeros(3, 1)
    for r_i, F_i, M_i, s_i in zip(rotor_positions(L), F, M, ROTOR_SPIN):
        T += r_i.cross(F_i * E3) + s_i * M_i * E3
    return T


def total_thrust(F):
    """The sum of the rotor thrusts; it acts along +E_3."""
    return sp.Add(*F)


def angular_acceleration_from_torque(I, Omega, T):
    """dOmega/dt = I^-1 (T - Omega x I Omega): Euler's equation solved for the body acceleration.

    I must be diagonal (principal axes, Eq. 23 with I_kl = 0); its inverse is taken entry by entry.

    With Omega as three plain symbols this is the attitude dynamics of the rotation-matrix
    formulation (dR/dt = R [Omega]_x), which has no gimbal lock.
    """
    I_inv = sp.diag(*[1 / I[k, k] for k in range(3)])
    return I_inv * (T - Omega.cross(I * Omega))
