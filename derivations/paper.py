# The paper's printed equations, transcribed once; every comparison in the book and tests uses these.
"""Printed forms of Isogai et al.'s equations, typed as they appear in the paper.

Nothing here is derived: these are the paper's claims, against which ``derivations`` is
checked. Each function names its equation number. Where the print is garbled (Eqs. 17 and
27) there is nothing to transcribe; the chapters give the clean form instead.
"""

import sympy as sp

from .symbols import phi, psi, t, theta

__all__ = ["eq4_B", "eq8_10_base_vectors", "eq18_Omega", "eq19_Omega_dot"]

_c, _s = sp.cos, sp.sin


def eq4_B():
    """The matrix of Eq. (4) as printed."""
    cps, sps = _c(psi), _s(psi)
    cth, sth = _c(theta), _s(theta)
    cph, sph = _c(phi), _s(phi)
    return sp.Matrix(
        [
            [cps * cth, cps * sth * sph - sps * cph, cps * sth * cph + sps * sph],
            [sps * cth, sps * sth * sph + cps * cph, sps * sth * cph - cps * sph],
            [-sth, cth * sph, cth * cph],
        ]
    )


def eq8_10_base_vectors():
    """B E_1, B E_2, B E_3 of Eqs. (8)-(10) as printed, as stationary-frame columns."""
    cps, sps = _c(psi), _s(psi)
    cth, sth = _c(theta), _s(theta)
    cph, sph = _c(phi), _s(phi)
    BE1 = sp.Matrix([cps * cth, sps * cth, -sth])
    BE2 = sp.Matrix([cps * sth * sph - sps * cph, sps * sth * sph + cps * cph, cth * sph])
    BE3 = sp.Matrix([cps * sth * cph + sps * sph, sps * sth * cph - cps * sph, cth * cph])
    return [BE1, BE2, BE3]


def eq18_Omega():
    """Body components (Omega_1, Omega_2, Omega_3) of Eq. (18) as printed."""
    dpsi, dth, dph = psi.diff(t), theta.diff(t), phi.diff(t)
    return sp.Matrix(
        [
            -dpsi * _s(theta) + dph,
            dpsi * _c(theta) * _s(phi) + dth * _c(phi),
            dpsi * _c(theta) * _c(phi) - dth * _s(phi),
        ]
    )


def eq19_Omega_dot():
    """Body components of dOmega/dt of Eq. (19) as printed."""
    dpsi, dth, dph = psi.diff(t), theta.diff(t), phi.diff(t)
    ddpsi, ddth, ddph = psi.diff(t, 2), theta.diff(t, 2), phi.diff(t, 2)
    cth, sth = _c(theta), _s(theta)
    cph, sph = _c(phi), _s(phi)
    return sp.Matrix(
        [
            -ddpsi * sth - dpsi * dth * cth + ddph,
            ddpsi * cth * sph
            - dpsi * dth * sth * sph
            + dpsi * dph * cth * cph
            + ddth * cph
            - dth * dph * sph,
            ddpsi * cth * cph
            - dpsi * dth * sth * cph
            - dpsi * dph * cth * sph
            - ddth * sph
            - dth * dph * cph,
        ]
    )
