"""The exercises of "The cascaded PID": each answer of book/solutions_pid.py checked another way."""

import sys

import numpy as np
import pytest

import quadlib
from quadlib.pid_design import plant_gains

from .conftest import ROOT

sys.path.insert(0, str(ROOT / "book"))
import solutions_pid as sol  # noqa: E402


@pytest.mark.parametrize("pm, rate", [(45.0, 500.0), (60.0, 100.0)])
def test_ex1_a_delay_of_half_a_period_costs_w_T_over_2(pm, rate):
    """b/s with an exact delay T/2 has the phase -90 deg - w T/2: the margin pm is reached at
    w_c = (90 - pm) (pi/180) 2 / T, and kp = w_c / b."""
    ans = sol.pid_ex1_crossover_for_margin(quadlib.PAPER_PARAMS, pm, rate)
    w_c = np.radians(90.0 - pm) * 2.0 * rate
    assert ans["crossover"] == pytest.approx(w_c, rel=5e-3)  # the Pade model of the delay
    assert ans["kp"] == pytest.approx(w_c / plant_gains(quadlib.PAPER_PARAMS)["rate"][0], rel=5e-3)
    assert ans["margin"] == pytest.approx(pm, abs=1e-6)
    assert ans["kp"] == pytest.approx(quadlib.PAPER_PARAMS.I11 * w_c, rel=5e-3)  # b = 1/I11


def test_ex2_slowest_rate_from_the_margin_without_hold():
    """A delay does not change |L|: the crossover w_c stays, and the margin falls by w_c T / 2.
    So f = w_c / (2 (PM_0 - pm)), with w_c and PM_0 of the loop without a hold, from numpy."""
    p = quadlib.PAPER_PARAMS
    g = quadlib.design_gains(p)["rate"]
    b = plant_gains(p)["rate"][0]
    L = lambda w: (g.kp[0] + g.ki[0] / (1j * w) + g.kd[0] * 1j * w / (g.tf[0] * 1j * w + 1)) * b / (1j * w)  # noqa: E731
    from scipy.optimize import brentq

    w_c = brentq(lambda w: abs(L(w)) - 1.0, 1.0, 1e4)
    pm0 = np.pi + np.angle(L(w_c))
    f = w_c / (2 * (pm0 - np.radians(45.0)))
    assert sol.pid_ex2_slowest_rate(p, 45.0) == pytest.approx(f, rel=1e-2)


def test_ex3_yaw_torque_against_a_linear_programme():
    """max tau_3 = M_3 u over lo <= u <= hi with thrust T and zero roll and pitch torque (HiGHS).
    On the quad M is square, so the mixer reaches the optimum; on the hexa it keeps the direction
    M^+ e_3 and may give less, never more."""
    from scipy.optimize import linprog

    for p, equal in ((quadlib.PAPER_PARAMS, True), (quadlib.HEXA_PARAMS, False)):
        w0 = float(np.sqrt(quadlib.hover_input(p))[0])
        lim = (0.5 * w0, 1.2 * w0)
        M = quadlib.thrust_torque_matrix(p)
        mp = quadlib.as_multirotor(p)
        T = 1.1 * mp.m * mp.g
        res = linprog(-M[3], A_eq=M[:3], b_eq=[T, 0.0, 0.0], bounds=[(lim[0] ** 2, lim[1] ** 2)] * M.shape[1])
        best = -res.fun
        got = sol.pid_ex3_max_yaw_torque(p, T, lim)
        assert got > 0
        if equal:
            assert got == pytest.approx(best, rel=1e-9)
        else:
            assert got <= best * (1 + 1e-9)
