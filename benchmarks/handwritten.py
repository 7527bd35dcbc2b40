# A plain hand-written implementation of the 12-state equation with the math module: the baseline.
"""The same equations as quadlib.state_derivative, typed by hand; the speed baseline.

Eq. (18) for Omega, Euler's equation (29) for dOmega/dt, Eq. (19) without accelerations for
dJ/dt dq, the closed-form J^-1, and Eq. (30) for the translation. No input checks.
tests/test_benchmarks.py checks that it computes what quadlib computes.
"""

from math import cos, sin

import numpy as np


def state_derivative(t, x, u, p):
    dpsi, dth, dph, psi, th, ph, r1, r2, r3, v1, v2, v3 = x
    u1, u2, u3, u4 = u
    kF1, kF2, kF3, kF4 = p.kF
    kM1, kM2, kM3, kM4 = p.kM
    I11, I22, I33, L = p.I11, p.I22, p.I33, p.L
    sps, cps, sth, cth, sph, cph = sin(psi), cos(psi), sin(th), cos(th), sin(ph), cos(ph)
    # body rates, Eq. (18)
    W1 = dph - dpsi * sth
    W2 = dpsi * cth * sph + dth * cph
    W3 = dpsi * cth * cph - dth * sph
    # rotor forces and body torque, Eqs. (24), (25), (29)
    F1, F2, F3, F4 = kF1 * u1, kF2 * u2, kF3 * u3, kF4 * u4
    T1 = L * (F4 - F1)
    T2 = L * (F2 - F3)
    T3 = kM1 * u1 - kM2 * u2 - kM3 * u3 + kM4 * u4
    # Euler's equation: I dOmega/dt = T - Omega x I Omega
    Wd1 = (T1 - (I33 - I22) * W2 * W3) / I11
    Wd2 = (T2 - (I11 - I33) * W3 * W1) / I22
    Wd3 = (T3 - (I22 - I11) * W1 * W2) / I33
    # dOmega/dt = J ddq + (dJ/dt) dq, Eq. (19); subtract the second part
    b1 = Wd1 + dpsi * dth * cth
    b2 = Wd2 + dpsi * dth * sth * sph - dpsi * dph * cth * cph + dth * dph * sph
    b3 = Wd3 + dpsi * dth * sth * cph + dpsi * dph * cth * sph + dth * dph * cph
    # ddq = J^-1 b
    ddpsi = (sph * b2 + cph * b3) / cth
    ddth = cph * b2 - sph * b3
    ddph = b1 + sth * ddpsi
    # translation, Eq. (30)
    a = (F1 + F2 + F3 + F4) / p.m
    return np.array([
        ddpsi, ddth, ddph, dpsi, dth, dph, v1, v2, v3,
        a * (cps * sth * cph + sps * sph),
        a * (sps * sth * cph - cps * sph),
        a * cth * cph - p.g,
    ])
