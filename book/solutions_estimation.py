# Solutions of the exercises of the chapter "Sensors and estimation";
# tests/test_exercises_estimation.py checks them by other routes.
"""Exercise solutions for book/estimation.md: functions the chapter calls and shows."""

import numpy as np

import quadlib
from quadlib.attitude import so3_exp

__all__ = ["est_ex1_angle_random_walk", "est_ex2_mahony_gains", "est_ex3_unobservable_direction"]


def est_ex1_angle_random_walk(density, rate, duration, runs=400, seed=0):
    """The spread of the angle a gyroscope at rest integrates, by simulation.

    Parameters
    ----------
    density : float
        Gyroscope noise density [rad/s/sqrt(Hz)].
    rate : float
        Sample rate [Hz].
    duration : float
        Integration time [s].
    runs : int
        Seeded runs of the simulation.

    Returns
    -------
    float
        Standard deviation over the runs of the integrated angle at the end [rad].
    """
    rng = np.random.default_rng(seed)
    n = int(round(duration * rate))
    samples = density * np.sqrt(rate) * rng.standard_normal((runs, n))  # sample std N sqrt(f_s)
    angle = samples.sum(axis=1) / rate  # rectangle rule, dt = 1 / rate
    return float(angle.std())


def est_ex2_mahony_gains(natural_frequency, damping):
    """Mahony gains (k_P [1/s], k_I [1/s^2]) whose linearised error dynamics s^2 + k_P s + k_I have the
    given natural frequency [rad/s] and damping ratio, checked on the filter itself: the returned
    ``decay`` [1/s] is the measured exponential decay rate of a small tilt error on the bench."""
    k_P, k_I = 2 * damping * natural_frequency, natural_frequency**2
    f = quadlib.MahonyFilter(k_P, k_I, R0=so3_exp([0.02, 0.0, 0.0]))
    dt, g = 0.001, 9.80665
    errs = []
    for _ in range(int(4.0 / (damping * natural_frequency) / dt)):
        f.update([1e-9, 0.0, 0.0], [0.0, 0.0, g], dt)  # level bench, gyro at rest (ahrs skips exact zeros)
        errs.append(np.arccos(np.clip(f.R[2, 2], -1, 1)))
    errs = np.array(errs)
    t = dt * np.arange(1, errs.size + 1)
    peaks = np.r_[False, (errs[1:-1] >= errs[:-2]) & (errs[1:-1] >= errs[2:]), False] if damping < 1 else None
    sel = peaks if peaks is not None and peaks.sum() >= 2 else errs > 1e-6
    decay = -np.polyfit(t[sel], np.log(errs[sel]), 1)[0]
    return dict(k_P=k_P, k_I=k_I, decay=float(decay))


def est_ex3_unobservable_direction(params=quadlib.PAPER_PARAMS, dt=0.01):
    """The directions of the EKF's full 15-state in which position and yaw measurements at hover see nothing.

    Returns
    -------
    dict
        ``dimension``: the number of unobservable directions of (F, H) at hover, F = I + dt A from the
        generated Jacobian; ``ratio``: in the one without roll, the accelerometer bias b_a1 per unit of
        pitch theta [m/s^2 per rad]; ``basis``: the null space of the observability matrix, shape (d, 15).
    """
    from quadlib import _generated_estimation as gen

    X = np.zeros(15)
    X[5] = 3.0
    y = [0.0, 0.0, 0.0, 0.0, 0.0, params.g]
    F = np.eye(15) + dt * gen.ekf_jacobian_scalar(X.tolist(), y, params.g)
    H = np.zeros((4, 15))
    H[[0, 1, 2, 3], [3, 4, 5, 0]] = 1.0
    O = np.vstack([H @ np.linalg.matrix_power(F, k) for k in range(15)])
    _, s, vh = np.linalg.svd(O)
    basis = vh[np.r_[s, np.zeros(15 - s.size)] < 1e-9 * s[0]]
    # the combination of the basis vectors with no roll (entry 2)
    c = np.linalg.svd(basis[:, [2]].T)[2][-1]
    v = c @ basis
    return dict(dimension=int(len(basis)), ratio=float(v[12] / v[1]), basis=basis)
