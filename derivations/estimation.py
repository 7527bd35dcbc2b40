# Chapter "Sensors and estimation": what an IMU, a magnetometer and a motion-capture system measure,
# and the model an extended Kalman filter (EKF) propagates with the IMU and corrects with position and yaw.
"""Sensor models and the EKF's process and measurement models, with their Jacobians, in sympy."""

from functools import lru_cache

import sympy as sp

from . import angular_velocity as av
from . import frames
from .state import inverse_rate_matrix, translational_accelerations
from .symbols import (
    DPHI,
    DPSI,
    DTHETA,
    PHI,
    PSI,
    THETA,
    angle_rates,
    g,
    m,
    phi,
    psi,
    theta,
    to_state_symbols,
    trig_collect,
)

__all__ = [
    "E3",
    "ACCEL",
    "GYRO",
    "FIELD",
    "EKF_STATE",
    "EKF_INPUT",
    "EKF_NOISE",
    "NOISE_DENSITIES",
    "specific_force",
    "gyroscope",
    "magnetometer",
    "specific_force_of_model",
    "body_rates_of_state",
    "imu_model",
    "ekf_process",
    "ekf_noise_map",
    "ekf_measurement",
    "EkfModel",
    "ekf_model",
    "complementary_transfer",
    "mahony_error_dynamics",
]

E3 = sp.Matrix([0, 0, 1])

#: Linear accelerations d2r/dt2 [m/s^2] in the stationary frame (the last three entries of dx/dt).
DDR = sp.symbols("ddr1:4", real=True)
#: Accelerometer reading (specific force in body axes) [m/s^2] and gyroscope reading [rad/s].
ACCEL = sp.symbols("a1:4", real=True)
GYRO = sp.symbols("w1:4", real=True)
#: The Earth's magnetic field in the stationary frame [uT].
FIELD = sp.symbols("mf1:4", real=True)

#: The EKF's state: attitude (psi, theta, phi) [rad], position [m], velocity [m/s], gyroscope bias
#: [rad/s], accelerometer bias [m/s^2].
_POS = sp.symbols("r1:4", real=True)
_VEL = sp.symbols("v1:4", real=True)
_BG = sp.symbols("bg1:4", real=True)
_BA = sp.symbols("ba1:4", real=True)
EKF_STATE = (PSI, THETA, PHI, *_POS, *_VEL, *_BG, *_BA)
#: The EKF's input: the IMU's readings, gyroscope then accelerometer.
EKF_INPUT = (*GYRO, *ACCEL)
#: The white noises that drive it: gyroscope, accelerometer, and the two bias random walks.
EKF_NOISE = sp.symbols("ng1:4 na1:4 nbg1:4 nba1:4", real=True)
#: Their power spectral densities (the squares of the noise densities), one per sensor axis group.
NOISE_DENSITIES = sp.symbols("q_g q_a q_bg q_ba", positive=True)


def specific_force(B, rdd, g=g):
    """The accelerometer's ideal reading a = B^T (d2r/dt2 + g e_3): the specific force in body axes.

    An accelerometer measures the force on its proof mass other than gravity, per unit mass;
    gravity pulls the case and the proof mass alike and so cannot be felt. Newton's law for the
    vehicle, m d2r/dt2 = -m g e_3 + F, gives F/m = d2r/dt2 + g e_3, and B^T takes it to body axes.
    """
    return B.T * (sp.Matrix(rdd) + g * E3)


def gyroscope(Omega, bias=sp.zeros(3, 1), noise=sp.zeros(3, 1)):
    """The rate gyroscope's reading: the body angular velocity Omega of Eq. (18), plus bias and noise."""
    return sp.Matrix(Omega) + bias + noise


def magnetometer(B, field=sp.Matrix(FIELD)):
    """The magnetometer's ideal reading: the stationary field vector in body components, B^T m."""
    return B.T * sp.Matrix(field)


def specific_force_of_model(B=None):
    """The accelerometer on the paper's vehicle in flight: Eq. (30) in ``specific_force``, simplified.

    The result is (0, 0, F_total/m) whatever the attitude: without drag the only non-gravitational
    force is the rotors' thrust along E_3, so the accelerometer cannot see the tilt in flight.
    """
    B = frames.operator_B(psi, theta, phi) if B is None else B
    thrust = sp.Symbol("F", positive=True)
    rdd = translational_accelerations(m, g, B, thrust)
    return specific_force(B, rdd).applyfunc(trig_collect)


def body_rates_of_state():
    """Omega = J(theta, phi) (dpsi, dtheta, dphi) in plain state symbols (Eq. 18), from Eqs. (12)-(13)."""
    B = frames.operator_B(psi, theta, phi)
    Omega = av.body_rates_from_omega(B, av.inertial_angular_velocity(psi, theta, phi))
    return to_state_symbols(Omega)


def imu_model():
    """The ideal IMU as a function of the 12-state x and the acceleration d2r/dt2: (a, Omega), shape (6, 1)."""
    B = frames.operator_B(PSI, THETA, PHI)
    a = specific_force(B, DDR)
    return sp.Matrix([*a, *body_rates_of_state()])


def ekf_process():
    """The EKF's process model dX/dt = f(X, y): the IMU readings y = (w, a) drive the kinematics.

    Attitude: (dpsi, dtheta, dphi) = J^-1 (w - b_g) (inverse of Eq. 18); position: dr/dt = v;
    velocity: dv/dt = B (a - b_a) - g e_3 (the inverse of ``specific_force``); the biases are constant
    up to the random walks of ``ekf_noise_map``.
    """
    B = frames.operator_B(PSI, THETA, PHI)
    w, a = sp.Matrix(GYRO), sp.Matrix(ACCEL)
    bg, ba = sp.Matrix(_BG), sp.Matrix(_BA)
    rates = inverse_rate_matrix(THETA, PHI) * (w - bg)
    vdot = B * (a - ba) - g * E3
    return sp.Matrix([*rates, *_VEL, *vdot, *sp.zeros(6, 1)])


def ekf_noise_map():
    """G = df/dn: how the gyroscope noise, accelerometer noise and bias random walks enter, shape (15, 12).

    The readings are w = Omega + b_g + n_g and a = B^T(...) + b_a + n_a, so the true rates are
    w - b_g - n_g: the noises enter as f evaluated at w - n_g and a - n_a; the biases' derivatives
    are the random-walk noises n_bg, n_ba.
    """
    n = sp.Matrix(EKF_NOISE)
    f_noisy = ekf_process().xreplace(
        {**{w: w - nw for w, nw in zip(GYRO, n[0:3])}, **{a: a - na for a, na in zip(ACCEL, n[3:6])}}
    )
    f_noisy = f_noisy + sp.Matrix([*sp.zeros(9, 1), *n[6:12]])
    return f_noisy.jacobian(n)


def ekf_measurement():
    """h(X): what motion capture (or GNSS with a compass) measures, position r [m] and yaw psi [rad]."""
    return sp.Matrix([*_POS, PSI])


class EkfModel:
    """The symbolic EKF model: f, its Jacobian A = df/dX, the noise map G, the process-noise density
    G diag(q) G^T (q the power spectral densities per axis) and the measurement h with H = dh/dX."""

    def __init__(self):
        X = sp.Matrix(EKF_STATE)
        self.f = ekf_process()
        self.A = self.f.jacobian(X)
        self.G = ekf_noise_map()
        qg, qa, qbg, qba = NOISE_DENSITIES
        Qc = sp.diag(*([qg] * 3 + [qa] * 3 + [qbg] * 3 + [qba] * 3))
        self.Q = (self.G * Qc * self.G.T).applyfunc(trig_collect)
        self.h = ekf_measurement()
        self.H = self.h.jacobian(X)


@lru_cache(maxsize=None)
def ekf_model():
    """The EKF model, derived once (cached)."""
    return EkfModel()


# keep the rate symbols importable for displays: Omega is linear in them
RATES = (DPSI, DTHETA, DPHI)
_ = angle_rates


def complementary_transfer():
    """The complementary filter for small angles: the estimate is T_acc angle_acc + T_gyro angle_gyro, with
    tau s angle' = ... solved in the Laplace domain: (T_acc, T_gyro) = (1, tau s) / (tau s + 1)."""
    s, tau = sp.symbols("s tau", positive=True)
    est, ang_a, ang_g = sp.symbols("Theta_hat Theta_a Theta_g")
    # d(est)/dt = gyro rate + (angle_acc - est) / tau, and the gyro rate is s Theta_g
    sol = sp.solve(sp.Eq(s * est, s * ang_g + (ang_a - est) / tau), est)[0]
    return sp.factor(sol.diff(ang_a)), sp.factor(sol.diff(ang_g))


def mahony_error_dynamics():
    """Mahony's filter about one axis, linearised: the estimate's transfer functions from the tilt the
    accelerometer shows and from the integrated gyroscope, and the characteristic polynomial.

    With the small-angle correction w_mes = Theta_a - Theta_hat, the filter reads
    s Theta_hat = s Theta_g - b_hat + k_P w_mes and s b_hat = -k_I w_mes. Returns
    (T_acc, T_gyro, characteristic polynomial in s); T_acc + T_gyro = 1.
    """
    s = sp.Symbol("s")
    kP, kI = sp.symbols("k_P k_I", positive=True)
    est, bias, ang_a, ang_g = sp.symbols("Theta_hat b_hat Theta_a Theta_g")
    w_mes = ang_a - est
    sol = sp.solve([sp.Eq(s * est, s * ang_g - bias + kP * w_mes), sp.Eq(s * bias, -kI * w_mes)], [est, bias],
                   dict=True)[0][est]
    T_acc, T_gyro = sp.factor(sol.diff(ang_a)), sp.factor(sol.diff(ang_g))
    return T_acc, T_gyro, sp.denom(sp.together(T_acc))
