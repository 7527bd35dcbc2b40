"""Every field of every vehicle preset against its source, typed here once (as tests/test_params.py does
for the paper's Fig. 3).

Sources, and what could be checked here:

* ``PAPER_PARAMS.multirotor`` and the simulation condition (``PAPER_X0``, ``PAPER_MOTOR_RPM``,
  ``PAPER_T_SPAN``): Isogai et al. (/work/shared/paper/), Fig. 3 and Eqs. (24)-(25) for the numbers,
  Eq. (29) for the layout and the spins, Sec. 4 for the initial state, motor speeds and interval.
  Checked against the paper.
* ``CRAZYFLIE_PARAMS``: Förster (2015), *System Identification of the Crazyflie 2.0 Nano
  Quadrocopter* (references.bib ``foerster2015``): mass, inertia tensor, thrust map F(c), speed map
  omega(c) and torque-to-thrust ratio. No copy of the thesis is available here: the numbers below are
  the ones ``CRAZYFLIE_PARAMS``'s docstring attributes to it, typed from the thesis's tables as they
  are widely reproduced (Crazyflie firmware and simulators quote the same digits); the arm of 46 mm
  and the "x" layout are the docstring's. The docstring does not state g; 9.81 m/s^2 is pinned as the
  value the preset is built with (not Förster's).
* ``HEXA_PARAMS``: not a vehicle from the literature (its docstring says so). Pinned to its docstring:
  the paper's k_F, k_M (rpm) and arm L, 2.3 kg, principal inertia (0.045, 0.045, 0.085) kg m^2,
  alternating spins, and ``hexa_frame``'s geometry (rotor 1 on +E_1, anticlockwise, 60 degrees apart).
  Its g is the paper's (Fig. 3), as for a vehicle "built from the paper's motors".
* ``HEXA_SPIN_PPNNPN``: Schneider et al. (2012), as its comment cites; no copy here, pinned to the
  pattern the comment states and checked for the property it claims (controllable with any rotor out
  is in tests/test_multirotor.py).

Values are compared exactly where they are typed, and to rounding (rtol 1e-14) where the test computes
them (positions from angles); a changed digit anywhere fails.
"""

from dataclasses import fields

import numpy as np
import quadlib
from quadlib import CRAZYFLIE_PARAMS, HEXA_PARAMS, PAPER_PARAMS, MultirotorParams

#: Every constructor field of MultirotorParams; each preset below is compared on all of them.
INIT_FIELDS = {"m", "g", "inertia", "rotor_positions", "rotor_spin", "kF", "kM", "rotor_axes", "speed_unit",
               "tau_m", "rotor_inertia", "drag", "rotor_drag", "speed_limits"}

#: The effects the paper neglects: every preset leaves them off.
NO_EFFECTS = {"tau_m": 0.0, "rotor_inertia": 0.0, "drag": (0.0, 0.0, 0.0), "rotor_drag": (0.0, 0.0)}

E3 = (0.0, 0.0, 1.0)


def test_the_field_list_is_complete():
    """A new field of MultirotorParams must be added to the tables of this file."""
    assert {f.name for f in fields(MultirotorParams) if f.init} == INIT_FIELDS


def assert_preset(p, table, rtol_positions=0.0):
    assert set(table) == INIT_FIELDS
    for name, value in table.items():
        if name == "rotor_positions":
            np.testing.assert_allclose(np.array(p.rotor_positions), np.array(value), rtol=rtol_positions,
                                       atol=1e-17, err_msg=name)
        elif name == "rotor_axes":
            np.testing.assert_allclose(np.array(p.rotor_axes), np.array(value), rtol=0, atol=1e-15, err_msg=name)
        elif name == "inertia":
            np.testing.assert_array_equal(p.inertia_matrix, np.array(value), err_msg=name)
        else:
            assert getattr(p, name) == value, name


# ------------------------------------------------------------------------ the paper's quad (Isogai et al.)

M, G, I11, I22, I33, L = 1.656, 9.80665, 0.01982, 0.01954, 0.03221, 0.365  # Fig. 3
K_F, K_M = 1.79e-7, 4.38e-9  # after Eqs. (24) and (25) [N/rpm^2], [N m/rpm^2]


def eq29_positions(L):
    """Rotor hubs read off Eq. (29): the torque L(F4 - F1) E_1 + L(F2 - F3) E_2 of vertical thrusts F_i at
    hubs rho_i is sum rho_i x F_i E_3 = sum F_i (rho_i2, -rho_i1, 0), so rho_i2 is the E_1 coefficient
    of F_i over L, and -rho_i1 its E_2 coefficient."""
    e1 = {1: -1, 2: 0, 3: 0, 4: 1}  # coefficients of F_1..F_4 in the E_1 row, over L
    e2 = {1: 0, 2: 1, 3: -1, 4: 0}  # ... in the E_2 row
    return [(-L * e2[i], L * e1[i], 0.0) for i in (1, 2, 3, 4)]


#: The E_3 row of Eq. (29): M_1 - M_2 - M_3 + M_4, the sign of each reaction moment along +E_3.
EQ29_SPINS = (1, -1, -1, 1)


def test_paper_quad_as_multirotor_is_the_layout_of_eq29():
    table = dict(m=M, g=G, inertia=np.diag([I11, I22, I33]), rotor_positions=eq29_positions(L),
                 rotor_spin=EQ29_SPINS, kF=(K_F,) * 4, kM=(K_M,) * 4, rotor_axes=(E3,) * 4, speed_unit="rpm",
                 speed_limits=None, **NO_EFFECTS)
    assert_preset(PAPER_PARAMS.multirotor, table)
    assert quadlib.rotor_layout().spins.tolist() == list(EQ29_SPINS)


def test_paper_simulation_condition_is_sec4():
    """Sec. 4: all rates, angles, r_1, r_2 and velocities zero, r_3 = 3 m; motors 1, 3, 4 at 4760 rpm
    and motor 2 at 4770 rpm; t in [0, 3] s. State order: (dpsi, dtheta, dphi, psi, theta, phi, r, dr)."""
    x0 = np.zeros(12)
    x0[8] = 3.0
    np.testing.assert_array_equal(quadlib.PAPER_X0, x0)
    assert tuple(quadlib.PAPER_MOTOR_RPM) == (4760.0, 4770.0, 4760.0, 4760.0)
    assert tuple(quadlib.PAPER_T_SPAN) == (0.0, 3.0)


# --------------------------------------------------------------------------------- Crazyflie (Förster 2015)

CF_MASS = 0.027  # [kg]
CF_INERTIA = np.array([[16.571710, 0.830806, 0.718277],
                       [0.830806, 16.655602, 1.800197],
                       [0.718277, 1.800197, 29.261652]]) * 1e-6  # [kg m^2]
CF_THRUST_MAP = (2.130295e-11, 1.032633e-6, 5.484560e-4)  # F = a2 c^2 + a1 c + a0 [N], c the 16-bit command
CF_SPEED_MAP = (0.04076521, 380.8359)  # omega = b1 c + b0 [rad/s]
CF_TORQUE_RATIO = 0.005964552  # [m], torque over thrust
CF_ARM = 0.046  # [m], 92 mm motor to motor
CF_G = 9.81  # [m/s^2], the value the preset is built with (see the module docstring)
CF_COMMAND_MAX = 65535  # the 16-bit motor command at full scale
# [rad/s]: stopped, and the speed map at the full command (the preset's docstring: an extrapolation of
# Förster's fit to the end of the command range; no measured top speed could be checked here)
CF_SPEED_LIMITS = (0.0, CF_SPEED_MAP[0] * CF_COMMAND_MAX + CF_SPEED_MAP[1])


def cf_hover_kF():
    """F / omega^2 at hover (F = m g / 4 per motor), on Förster's maps: the docstring's definition of kF."""
    a2, a1, a0 = CF_THRUST_MAP
    b1, b0 = CF_SPEED_MAP
    f = CF_MASS * CF_G / 4
    c = max(np.roots([a2, a1, a0 - f]).real)
    return f / (b1 * c + b0) ** 2


def x_positions(L):
    """The "x" frame of ``x_frame``'s docstring: rotor 1 front right (+E_1, -E_2), 2 rear right, 3 front
    left, 4 rear left, on the diagonals at distance L."""
    d = L / np.sqrt(2)
    return [(d, -d, 0.0), (-d, -d, 0.0), (d, d, 0.0), (-d, d, 0.0)]


def test_crazyflie_every_field():
    kF = cf_hover_kF()
    p = CRAZYFLIE_PARAMS
    # kF computed here independently of quadlib's route: equal to rounding, not bit for bit
    np.testing.assert_allclose(p.kF, (kF,) * 4, rtol=1e-12)
    np.testing.assert_allclose(p.kM, (CF_TORQUE_RATIO * kF,) * 4, rtol=1e-12)
    table = dict(m=CF_MASS, g=CF_G, inertia=CF_INERTIA, rotor_positions=x_positions(CF_ARM),
                 rotor_spin=(1, -1, -1, 1), kF=p.kF, kM=p.kM, rotor_axes=(E3,) * 4, speed_unit="rad/s",
                 speed_limits=CF_SPEED_LIMITS, **NO_EFFECTS)
    assert_preset(p, table, rtol_positions=1e-14)


# ------------------------------------------------------------------------------ HEXA_PARAMS (its docstring)

HEXA = dict(m=2.3, inertia=(0.045, 0.045, 0.085), L=0.365)


def test_hexa_every_field():
    angles = np.radians([0, 60, 120, 180, 240, 300])  # rotor 1 on +E_1, anticlockwise seen from above
    positions = [(HEXA["L"] * np.cos(a), HEXA["L"] * np.sin(a), 0.0) for a in angles]
    table = dict(m=HEXA["m"], g=G, inertia=np.diag(HEXA["inertia"]), rotor_positions=positions,
                 rotor_spin=(1, -1, 1, -1, 1, -1), kF=(K_F,) * 6, kM=(K_M,) * 6, rotor_axes=(E3,) * 6,
                 speed_unit="rpm", speed_limits=None, **NO_EFFECTS)
    assert_preset(HEXA_PARAMS, table, rtol_positions=1e-14)


def test_hexa_spin_patterns():
    """Alternating: neighbours opposite (going round, rotor 6 and rotor 1 too). PPNNPN of Schneider et al.
    (2012): P P N N P N, P = +1."""
    alt = quadlib.HEXA_SPIN_ALTERNATING
    assert len(alt) == 6 and all(alt[i] == -alt[(i + 1) % 6] for i in range(6)) and alt[0] == 1
    assert tuple(quadlib.HEXA_SPIN_PPNNPN) == tuple({"P": 1, "N": -1}[c] for c in "PPNNPN")
