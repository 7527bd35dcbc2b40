# Solutions of the exercises of the chapter "The cascaded PID";
# tests/test_exercises_pid.py checks them another way.
"""Exercise solutions for book/cascaded_pid.md: functions the chapter calls and shows."""

import control
import numpy as np
from scipy.optimize import brentq

import quadlib
from quadlib.pid_design import plant_gains

__all__ = ["pid_ex1_crossover_for_margin", "pid_ex2_slowest_rate", "pid_ex3_max_yaw_torque"]


def _hold(rate_hz):
    return control.tf(*control.pade(0.5 / rate_hz, 2))


def pid_ex1_crossover_for_margin(params, pm_deg, rate_hz):
    """The crossover [rad/s] and gain [N m s/rad] of a P roll-rate loop with phase margin ``pm_deg``.

    The plant is the roll axis b / s (b from the Jacobian) with the hold of ``rate_hz`` as a delay of
    half a period, T_s / 2, through its second-order Pade approximant; a P controller kp only sets
    where |ell| = 1, so the crossover is where the phase of the plant is -180 deg + pm, and
    kp = 1 / |P(i w_c)|.

    Returns
    -------
    dict
        ``crossover`` [rad/s], ``kp`` [N m s/rad], ``margin`` [deg] from ``control.margin``.
    """
    b = plant_gains(params)["rate"][0]
    s = control.tf("s")
    P = b / s * _hold(rate_hz)
    phase = lambda w: np.degrees(np.angle(complex(P(1j * w))))  # noqa: E731, in (-180, -90] here
    w_c = brentq(lambda w: 180.0 + phase(w) - pm_deg, 1e-3, np.pi * rate_hz)
    kp = 1.0 / abs(complex(P(1j * w_c)))
    gm, pm, w_180, w_c_check = control.margin(kp * P)  # gain and phase margin, their frequencies
    return {"crossover": w_c, "kp": kp, "margin": pm}


def pid_ex2_slowest_rate(params, pm_deg=45.0):
    """The slowest rate [Hz] of the rate loop at which the default roll-rate PID keeps ``pm_deg``.

    The gains are those of ``CascadedPID(params)`` (designed for 500 Hz); only the rate of the
    rate loop changes, and with it the hold's lag w T_s / 2 (the delay model, a Pade approximant).
    Bisection on ``control.margin`` between 20 Hz and 5000 Hz, to 0.001 Hz.
    """
    gains = quadlib.design_gains(params)
    b = plant_gains(params)["rate"][0]
    s = control.tf("s")
    C = gains["rate"].transfer_function(0)

    def margin(rate_hz):
        return control.margin(C * b / s * _hold(rate_hz))[1]  # (gm, pm, w_180, w_c)[1]: the phase margin

    return brentq(lambda f: margin(f) - pm_deg, 20.0, 5000.0, xtol=1e-3)


def pid_ex3_max_yaw_torque(params, thrust, speed_limits):
    """The largest yaw torque [N m] the mixer gives at ``thrust`` [N] with no roll or pitch torque.

    ``speed_limits`` is (omega_min, omega_max) in the vehicle's speed unit (rpm for the paper's
    quad), as for ``quadlib.Mixer``. Asks the mixer for far more yaw than any rotor can give and
    reads what it delivers.
    """
    mixer = quadlib.Mixer(params, speed_limits=speed_limits)
    huge = 1e3 * np.abs(mixer.M[3]).max() * mixer.u_max
    u = mixer(np.array([thrust, 0.0, 0.0, huge]))
    return float(mixer.wrench(u)[3])
