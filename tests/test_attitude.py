"""Attitude from an IMU: Mahony's filter against the ahrs package on the same samples; the complementary
filter's steady error against its transfer function; the bias estimate."""

import math

import numpy as np
import pytest

from quadlib import ComplementaryFilter, MahonyFilter, rotation_matrix, tilt_from_accel
from quadlib.attitude import so3_exp

G = 9.80665


def bench_samples(n=1500, dt=0.002, bias=(0.02, -0.01, 0.015), noise=0.003, seed=0):
    """A slowly rocking bench: attitude, gyro (rates + bias + noise) and accelerometer (B^T g e3 + noise)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    w_true = np.stack([0.6 * np.sin(2.0 * t), 0.4 * np.cos(1.3 * t), 0.3 * np.sin(0.7 * t)], -1)
    R = np.eye(3)
    Rs, acc = [], []
    for k in range(n):
        Rs.append(R)
        acc.append(R.T @ [0, 0, G] + 0.05 * rng.standard_normal(3))
        R = R @ so3_exp(w_true[k] * dt)
    gyro = w_true + np.asarray(bias) + noise * rng.standard_normal((n, 3))
    return t, np.array(Rs), gyro, np.array(acc)


def angle_between(R1, R2):
    c = (np.trace(R1.T @ R2, axis1=-2, axis2=-1) - 1) / 2
    return np.arccos(np.clip(c, -1, 1))


def test_mahony_matches_the_ahrs_package_on_the_same_samples():
    ahrs = pytest.importorskip("ahrs")
    from ahrs import Quaternion
    from ahrs.filters import Mahony

    t, R_true, gyro, acc = bench_samples()
    dt = t[1] - t[0]
    ref = Mahony(frequency=1 / dt, k_P=1.5, k_I=0.4)
    q = np.array([1.0, 0, 0, 0])
    ours = MahonyFilter(k_P=1.5, k_I=0.4)
    worst = 0.0
    for k in range(1, t.size):
        q = ref.updateIMU(q, gyr=gyro[k], acc=acc[k], dt=dt)
        R = ours.update(gyro[k], acc[k], dt)
        worst = max(worst, angle_between(R, Quaternion(q).to_DCM()))
    # the two integrate the same equations, ahrs by a quaternion Euler step and renormalisation, we by
    # the exponential map: they differ at second order in |w| dt
    assert worst < 1e-5
    np.testing.assert_allclose(ours.b, ref.b, atol=1e-7)


def test_mahony_estimates_the_gyro_bias_and_tracks_the_attitude():
    t, R_true, gyro, acc = bench_samples(n=3000, bias=(0.02, -0.01, 0.0), noise=0.0)
    f = MahonyFilter(k_P=3.0, k_I=1.5)
    for k in range(1, t.size):
        f.update(gyro[k], acc[k], t[1])
    np.testing.assert_allclose(f.b[:2], (0.02, -0.01), atol=2e-3)  # the tilt axes; yaw is not observed
    tilt_err = np.arccos(np.clip(f.R[2] @ R_true[-1][2], -1, 1))
    assert tilt_err < 0.01


def test_complementary_filter_steady_error_is_tau_times_the_gyro_bias():
    """A constant pitch with a biased gyroscope: the gyro path sees the ramp b t, and T_gyro = tau s / (tau s + 1)
    leaves the steady error tau b (final-value theorem)."""
    tau, b, dt, pitch = 0.5, 0.01, 0.002, 0.2
    acc = rotation_matrix(0.0, pitch, 0.0).T @ [0, 0, G]
    f = ComplementaryFilter(tau, angles0=(0.0, pitch, 0.0))
    for _ in range(int(10 * tau / dt)):
        angles = f.update([0.0, b, 0.0], acc, dt)
    assert abs(angles[1] - pitch - tau * b) < 2e-5


def test_tilt_from_accel_inverts_the_bench_reading():
    rng = np.random.default_rng(1)
    for _ in range(10):
        th, ph = rng.uniform(-1.2, 1.2, 2)
        a = rotation_matrix(rng.uniform(-3, 3), th, ph).T @ [0, 0, G]
        np.testing.assert_allclose(tilt_from_accel(a), (th, ph), atol=1e-12)


def test_so3_exp_is_a_rotation_about_the_vector():
    v = np.array([0.3, -0.2, 0.5])
    R = so3_exp(v)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(R @ v, v, atol=1e-14)
    np.testing.assert_allclose(angle_between(np.eye(3), R), np.linalg.norm(v), atol=1e-12)


def test_bad_gains_fail():
    with pytest.raises(ValueError, match="k_P"):
        MahonyFilter(k_P=-1.0)
    with pytest.raises(ValueError, match="tau"):
        ComplementaryFilter(0.0)
