# Appendix "An independent derivation with sympy.physics.mechanics".
"""The same vehicle built from frames, points, a rigid body and loads, with
KanesMethod and LagrangesMethod, independently of the Arnold-operator route."""

import sympy as sp
import sympy.physics.mechanics as me

from .lagrange import trig_remainder
from .symbols import INPUTS, PARAMS, STATE, t, to_state_symbols

__all__ = [
    "ROTOR_OFFSETS",
    "ROTOR_SPIN",
    "body_frames",
    "mass_centre",
    "rotor_points",
    "quadcopter_body",
    "gravity",
    "rotor_loads",
    "angle_rate_speeds",
    "kane_equations",
    "with_rates",
    "kane_residual",
    "lagranges_equations",
    "body_rate_speeds",
    "mass_forcing_functions",
]

#: Rotor hubs as (sign, body axis), distance L from the mass centre: rotor 1
#: on -E_2, 2 on -E_1, 3 on +E_1, 4 on +E_2 (the conventions page).
ROTOR_OFFSETS = ((-1, "y"), (-1, "x"), (1, "x"), (1, "y"))

#: Sign of each rotor's reaction moment about +E_3: rotors 1 and 4 turn
#: clockwise seen from above, 2 and 3 anticlockwise (the conventions page).
ROTOR_SPIN = (1, -1, -1, 1)


def body_frames(psi, theta, phi):
    """Stationary frame N (e_1, e_2, e_3; e_3 up) and body frame A (E_k).

    A is N turned by psi about N.z, then theta about the new y axis, then
    phi about the new x axis: body-fixed z-y'-x'' angles, sympy's 'ZYX'.
    """
    e = tuple(rf"\mathbf{{e}}_{k}" for k in (1, 2, 3))
    E = tuple(rf"\mathbf{{E}}_{k}" for k in (1, 2, 3))
    N = me.ReferenceFrame("N", latexs=e)
    A = me.ReferenceFrame("A", latexs=E)
    A.orient_body_fixed(N, (psi, theta, phi), "ZYX")
    return N, A


def mass_centre(N, r):
    """The fixed origin O and the mass centre G at r = r_k e_k.

    G's velocity is the time derivative of its position in N.
    """
    O = me.Point("O")
    O.set_vel(N, 0)
    G = O.locatenew("G", r[0] * N.x + r[1] * N.y + r[2] * N.z)
    G.set_vel(N, G.pos_from(O).dt(N))
    return O, G


def rotor_points(G, N, A, L):
    """The rotor hubs P_i = G + L (+-E_1 or +-E_2), fixed in A.

    Their velocities come from the two-point theorem
    v_P = v_G + omega x GP, with the omega sympy knows from the orientation.
    """
    points = []
    for i, (sign, axis) in enumerate(ROTOR_OFFSETS, start=1):
        P = G.locatenew(f"P{i}", sign * L * getattr(A, axis))
        P.v2pt_theory(G, N, A)
        points.append(P)
    return points


def quadcopter_body(G, A, m, I11, I22, I33):
    """Mass m at G; principal inertia (I11, I22, I33) about A's axes."""
    inertia = me.inertia(A, I11, I22, I33)
    return me.RigidBody("quadcopter", G, A, m, (inertia, G))


def gravity(G, N, m, g):
    """The weight -m g e_3, applied at the mass centre."""
    return me.Force(G, -m * g * N.z)


def rotor_loads(points, A, kF, kM, u):
    """Per rotor: thrust kF_i u_i E_3 at the hub, torque s_i kM_i u_i E_3.

    Eqs. (24), (25): F_i = kF_i u_i, M_i = kM_i u_i, u_i = omega_Mi^2.
    """
    loads = []
    for P, kF_i, kM_i, s_i, u_i in zip(points, kF, kM, ROTOR_SPIN, u):
        loads.append(me.Force(P, kF_i * u_i * A.z))
        loads.append(me.Torque(A, s_i * kM_i * u_i * A.z))
    return loads


def angle_rate_speeds(q):
    """Speeds w_k = dq_k/dt and kinematic equations dq_k/dt - w_k = 0."""
    w = me.dynamicsymbols(f"w1:{len(q) + 1}")
    return w, [qk.diff(t) - wk for qk, wk in zip(q, w)]


def kane_equations(N, q, w, kd, body, loads):
    """Kane's equations fr + fr* = 0, as M(q) dw/dt = F(q, w, u).

    Returns the KanesMethod object: .mass_matrix, .forcing, .fr, .frstar.
    """
    kane = me.KanesMethod(N, q_ind=q, u_ind=w, kd_eqs=kd)
    kane.fr, kane.frstar = kane.kanes_equations([body], loads)
    return kane


def with_rates(expr, w, q):
    """Replace each w_k by dq_k/dt, then every function of time by the
    plain state symbols of ``symbols.STATE``."""
    rates = dict(zip(w, [qk.diff(t) for qk in q]))
    return to_state_symbols(sp.sympify(expr).xreplace(rates))


def kane_residual(M, F, accels):
    """M a - F for given accelerations a, reduced by ``trig_remainder``.

    Zero exactly when a solves Kane's equations for every state and input.
    """
    return (M * accels - F).applyfunc(trig_remainder)


def lagranges_equations(N, body, q, loads, potential):
    """Lagrange's equations by LagrangesMethod, Lag = kinetic - potential.

    SymPy builds the kinetic energy from the body. The weight is in the
    potential, so ``loads`` must not contain it again.
    """
    body.potential_energy = potential
    lag = me.Lagrangian(N, body)
    lagrange = me.LagrangesMethod(lag, q, forcelist=loads, frame=N)
    lagrange.form_lagranges_equations()
    return lagrange


def body_rate_speeds(N, A, G, q):
    """Speeds w = (Omega_1, Omega_2, Omega_3, dr_1, dr_2, dr_3).

    The kinematic equations say that w_1..w_3 are the A-components of the
    angular velocity that sympy found from the angles. Then A's angular
    velocity and G's velocity are set with w, so Kane's method never sees
    the angle rates. Call this before ``rotor_points``.
    """
    w = me.dynamicsymbols(f"w1:{len(q) + 1}")
    omega = A.ang_vel_in(N)
    kd = [omega.dot(axis) - wk for axis, wk in zip((A.x, A.y, A.z), w)]
    kd += [qk.diff(t) - wk for qk, wk in zip(q[3:], w[3:])]
    A.set_ang_vel(N, w[0] * A.x + w[1] * A.y + w[2] * A.z)
    G.set_vel(N, w[3] * N.x + w[4] * N.y + w[5] * N.z)
    return w, kd


def mass_forcing_functions(M, F):
    """NumPy functions M(x, u, params) and F(x, u, params), as quadlib."""
    args = (STATE, INPUTS, PARAMS)
    return sp.lambdify(args, M, "numpy"), sp.lambdify(args, F, "numpy")
