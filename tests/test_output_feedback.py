"""Flying on the estimate: the separation principle of the LQG at hover, and a short flight of the
LQR on the EKF's estimate with biased, noisy sensors."""

import numpy as np
import pytest

import quadlib
from quadlib import EstimatedStateController, ExtendedKalmanFilter, Sensors, lqg_hover


def test_lqg_closed_loop_poles_are_the_lqr_and_kalman_poles_together():
    pytest.importorskip("control")
    lqr = quadlib.lqr_hover()
    out = lqg_hover(lqr, Sensors())
    A, B, K, L, C = lqr.A, lqr.B, lqr.K, out["L"], out["C"]
    # the loop of plant and estimator in (x, x_hat), built here directly
    A_xxhat = np.block([[A, -B @ K], [L @ C, A - B @ K - L @ C]])
    cl = np.sort_complex(np.linalg.eigvals(A_xxhat))
    union = np.sort_complex(np.r_[out["poles_lqr"], out["poles_kf"]])
    np.testing.assert_allclose(cl, union, atol=1e-6 * np.abs(union).max())
    assert out["poles_kf"].real.max() < 0


def test_lqr_flown_on_the_ekf_estimate_holds_hover_with_biased_sensors():
    p = quadlib.PAPER_PARAMS
    s = Sensors(gyro_bias=(0.02, -0.01, 0.005), accel_bias=(0.0, 0.0, 0.1), gyro_bias_walk=1e-4)
    X0 = np.zeros(15)
    X0[5] = 3.0
    ctrl = EstimatedStateController(quadlib.lqr_hover(), s, ExtendedKalmanFilter(s, p, x0=X0), seed=3)
    x0 = quadlib.hover_state()
    x0[6] = 0.2
    res = quadlib.simulate(x0, ctrl, (0.0, 1.5), p, sample_time=ctrl.sample_time, rtol=1e-6, atol=1e-8)
    t, x_hat, sd = ctrl.history()
    assert t.size == round(1.5 / ctrl.sample_time)
    assert abs(res.x[-1, 6]) < 0.1 and np.abs(res.x[:, 8] - 3.0).max() < 0.05
    np.testing.assert_allclose(ctrl.estimator.x[9:11], (0.02, -0.01), atol=5e-3)  # the tilt-axis gyro biases


def test_wrapper_checks_its_arguments():
    s = Sensors()
    ekf = ExtendedKalmanFilter(s, quadlib.PAPER_PARAMS)
    with pytest.raises(ValueError, match="delay"):
        EstimatedStateController(quadlib.lqr_hover(), s, ekf, delay=0.003)
    with pytest.raises(ValueError, match="params"):
        EstimatedStateController(lambda t, x: quadlib.hover_input(), s, ekf)
