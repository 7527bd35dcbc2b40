# Geometric tracking control on SE(3) (Lee, Leok and McClamroch 2010) with the flatness feed-forward.
"""The SE(3) tracking controller: thrust from the position error, torque from the attitude error on SO(3)."""

from dataclasses import dataclass
from math import cos, sin, sqrt

import numpy as np

from . import _generated as gen
from ._validate import finite_array
from .flatness import _check_singular, _check_thrust, _fields, _solver
from .params import PAPER_PARAMS, vehicle_for, vehicle_of

__all__ = ["GeometricGains", "GeometricController", "geometric_tracking", "attitude_error"]

_E3 = np.array([0.0, 0.0, 1.0])


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _matvec(A, x):
    return [A[0][0] * x[0] + A[0][1] * x[1] + A[0][2] * x[2], A[1][0] * x[0] + A[1][1] * x[1] + A[1][2] * x[2],
            A[2][0] * x[0] + A[2][1] * x[1] + A[2][2] * x[2]]


def _sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def attitude_error(R, R_d):
    """The attitude error e_R = (R_d^T R - R^T R_d)^vee / 2 and the error function Psi = tr(I - R_d^T R) / 2.

    Parameters
    ----------
    R, R_d : array_like, shape (3, 3)
        Actual and desired rotation matrices (body to stationary components).

    Returns
    -------
    e_R : ndarray, shape (3,)
        In body components [1]; its norm is sin(angle) of the rotation R_d^T R.
    Psi : float
        1 - cos(angle), in [0, 2]: 2 only at a rotation by pi, the one set the controller does not leave.
    """
    E = np.asarray(R_d).T @ np.asarray(R)
    return 0.5 * _vee(E - E.T), 0.5 * (3.0 - np.trace(E))


def _gain(name, value, unit):
    arr = finite_array(name, value)
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or not (arr > 0).all():
        raise ValueError(f"{name} must be one positive number or three (one per axis) [{unit}], got {value!r}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class GeometricGains:
    """Gains of the SE(3) controller, each one positive number or three (per axis).

    Attributes
    ----------
    k_x : ndarray, shape (3,)
        Position gain [N/m].
    k_v : ndarray, shape (3,)
        Velocity gain [N s/m].
    k_R : ndarray, shape (3,)
        Attitude gain [N m] (per unit of e_R), in body axes.
    k_Omega : ndarray, shape (3,)
        Angular-velocity gain [N m s/rad], in body axes.
    """

    k_x: np.ndarray
    k_v: np.ndarray
    k_R: np.ndarray
    k_Omega: np.ndarray

    def __post_init__(self):
        for name, unit in (("k_x", "N/m"), ("k_v", "N s/m"), ("k_R", "N m"), ("k_Omega", "N m s/rad")):
            object.__setattr__(self, name, _gain(f"gains.{name}", getattr(self, name), unit))

    @classmethod
    def from_frequencies(cls, params=PAPER_PARAMS, position=2.0, attitude=12.0, damping=0.9):
        """Gains that give the linearised loops natural frequencies ``position`` and ``attitude`` [rad/s]
        and the damping ratio ``damping``: k_x = m w^2, k_v = 2 zeta m w, k_R = I_kk w^2, k_Omega = 2 zeta I_kk w."""
        p = vehicle_of(params)
        for name, value in (("position", position), ("attitude", attitude), ("damping", damping)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        I = np.diag(p.inertia_matrix)
        return cls(k_x=p.m * position**2, k_v=2 * damping * p.m * position, k_R=I * attitude**2,
                   k_Omega=2 * damping * I * attitude)


class GeometricController:
    """u(t, x) of the SE(3) tracking controller; see ``geometric_tracking``.

    Call it with the book's Euler-angle 12-state (``simulate``), or call ``control_se3(t, R, Omega, r, v)``
    with a rotation matrix, as ``simulate_rotation_matrix`` does for controllers that have that method.
    """

    def __init__(self, traj, params, gains):
        self.traj = traj
        self.params = vehicle_of(params)
        self.gains = gains
        p = self.params
        self._S = _solver(p)
        self._Il = p.inertia_matrix.tolist()
        self._Kl = np.linalg.inv(p.inertia_matrix).tolist()
        self._unit_thrust = self._S[:, 0]
        self._gains = tuple(getattr(gains, k).tolist() for k in ("k_x", "k_v", "k_R", "k_Omega"))

    def reference(self, t):
        """The flat reference at t: (r_d, v_d, a_d, angles_d, Omega_d, dOmega_d/dt, psi_d), vectors as lists;
        angles_d = (psi, theta, phi) of the flat attitude."""
        (r, v, a, j, s), yaw = _fields(self.traj(t))
        p = self.params
        _check_singular(a, yaw[0], p.g)
        out = gen.flat_state_scalar(a, j, s, yaw, p._rigid).tolist()
        R_d = out[3:6]  # the reference angles; rotation_matrix(*R_d) is the flat attitude
        Omega_d = gen.body_rates_scalar(out[:6]).tolist()
        IW = _matvec(self._Il, Omega_d)
        Omega_d_dot = _matvec(self._Kl, _sub(out[10:13], _cross(Omega_d, IW)))  # Euler's equation (29)
        return r, v, a, R_d, Omega_d, Omega_d_dot, yaw[0]

    def reference_se3(self, t):
        """The flat reference at t on SO(3): (r_d, v_d, a_d, R_d, Omega_d, dOmega_d/dt, psi_d), from the
        rotation-matrix flatness map (``flat_attitude``), so also through theta = +-pi/2 and over the top.
        R_d is a nested list (3 x 3), the vectors are lists."""
        (r, v, a, j, s), yaw = _fields(self.traj(t))
        _check_thrust(a, yaw[0], self.params.g)
        out = gen.flat_attitude_scalar(a, j, s, yaw, self.params._rigid).tolist()
        return r, v, a, [out[0:3], out[3:6], out[6:9]], out[9:12], out[12:15], yaw[0]

    def control_se3(self, t, R, Omega, r, v):
        """Squared rotor speeds, shape (n,), for the state (R, Omega [rad/s], r [m], v [m/s])."""
        g_ = self._gains
        m, grav = self.params.m, self.params.g
        r_d, v_d, a_d, R_d, Omega_d, Omega_d_dot, psi_d = self.reference_se3(t)
        R = R.tolist() if hasattr(R, "tolist") else R
        Omega = Omega.tolist() if hasattr(Omega, "tolist") else list(Omega)
        r = r.tolist() if hasattr(r, "tolist") else list(r)
        v = v.tolist() if hasattr(v, "tolist") else list(v)
        kx, kv, kR, kW = g_
        F = [-kx[i] * (r[i] - r_d[i]) - kv[i] * (v[i] - v_d[i]) + m * a_d[i] for i in range(3)]
        F[2] += m * grav
        thrust = F[0] * R[0][2] + F[1] * R[1][2] + F[2] * R[2][2]
        # commanded attitude: third axis along F, first axis orthogonal to the heading's side axis
        nF = sqrt(F[0] ** 2 + F[1] ** 2 + F[2] ** 2)
        R_c = None
        if nF > 0:
            b3 = [F[0] / nF, F[1] / nF, F[2] / nF]
            w = _cross([-sin(psi_d), cos(psi_d), 0.0], b3)
            nw = sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
            if nw > 1e-9:
                b1 = [w[0] / nw, w[1] / nw, w[2] / nw]
                b2 = _cross(b3, b1)
                R_c = [[b1[0], b2[0], b3[0]], [b1[1], b2[1], b3[1]], [b1[2], b2[2], b3[2]]]
        if R_c is None:  # no thrust demanded, or thrust along the side axis: hold the flat attitude
            R_c = R_d
        (c00, c01, c02), (c10, c11, c12), (c20, c21, c22) = R_c
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
        # E = R_c^T R, written out; e_R is the vee of its skew part, and R^T R_c = E^T
        E00 = c00 * r00 + c10 * r10 + c20 * r20
        E01 = c00 * r01 + c10 * r11 + c20 * r21
        E02 = c00 * r02 + c10 * r12 + c20 * r22
        E10 = c01 * r00 + c11 * r10 + c21 * r20
        E11 = c01 * r01 + c11 * r11 + c21 * r21
        E12 = c01 * r02 + c11 * r12 + c21 * r22
        E20 = c02 * r00 + c12 * r10 + c22 * r20
        E21 = c02 * r01 + c12 * r11 + c22 * r21
        E22 = c02 * r02 + c12 * r12 + c22 * r22
        e_R = [0.5 * (E21 - E12), 0.5 * (E02 - E20), 0.5 * (E10 - E01)]
        Et = [[E00, E10, E20], [E01, E11, E21], [E02, E12, E22]]
        Om_c = _matvec(Et, Omega_d)
        dOm_c = _matvec(Et, Omega_d_dot)
        I = self._Il
        gyro = _cross(Omega, _matvec(I, Omega))
        ff = _matvec(I, _sub(_cross(Omega, Om_c), dOm_c))
        M = [-kR[i] * e_R[i] - kW[i] * (Omega[i] - Om_c[i]) + gyro[i] - ff[i] for i in range(3)]
        u = self._S @ np.array([thrust, M[0], M[1], M[2]])
        return self._mix(u)

    def _mix(self, u):
        """Torque first: where a rotor would need u < 0, add collective thrust until the least is zero."""
        if u.min() < 0:
            uT = self._unit_thrust
            pos = uT > 0
            if pos.all():
                u = u + (-u / uT).max() * uT
            u = np.maximum(u, 0.0)
        return u

    def __call__(self, t, x):
        """Squared rotor speeds, shape (n,), for the Euler-angle 12-state x."""
        xs = x.tolist() if type(x) is np.ndarray else [float(v) for v in x]
        R = gen.rotation_matrix_scalar(xs[3], xs[4], xs[5])
        Omega = gen.body_rates_scalar(xs[:6])
        return self.control_se3(t, R, Omega, xs[6:9], xs[9:12])


def geometric_tracking(traj, params=None, *, gains=None):
    """The SE(3) tracking controller of Lee, Leok and McClamroch with the flatness feed-forward.

    The thrust is f = F . R e_3 with F = -k_x e_x - k_v e_v + m (a_d + g e_3); the commanded attitude
    R_c has its third axis along F and the reference yaw; the torque is
    M = -k_R e_R - k_Omega e_Omega + Omega x I Omega - I (Omega x R^T R_c Omega_d - R^T R_c dOmega_d/dt),
    with e_R = (R_c^T R - R^T R_c)^vee / 2 and e_Omega = Omega - R^T R_c Omega_d. Omega_d and its
    derivative come from the flatness map of the reference on SO(3) (``flat_attitude``, no Euler
    angles, so the reference may pitch through +-pi/2 and over the top, as in a flip), and on the
    reference (zero errors) the command equals its u, which is ``flat_state``'s u where that is
    defined. Rotors that would need u < 0 are handled by adding collective thrust (the torque has
    priority), then clipping at zero.

    Parameters
    ----------
    traj : callable
        ``traj(t)`` returns a flat sample (``FlatSample`` or mapping with r, v, a, j, s and psi, dpsi,
        ddpsi), for example a ``minimum_snap`` trajectory.
    params : MultirotorParams or mapping, optional
        The vehicle; default ``traj.params`` when the trajectory carries one, else
        ``PAPER_PARAMS``. The controller carries it as ``.params``.
    gains : GeometricGains, optional
        Default ``GeometricGains.from_frequencies(params)`` (2 rad/s position, 12 rad/s attitude,
        damping 0.9).

    Returns
    -------
    GeometricController
        Callable ``u(t, x)`` for ``simulate``; its ``control_se3(t, R, Omega, r, v)`` is used by
        ``simulate_rotation_matrix``, so it also flies through gimbal lock.

    Raises
    ------
    ValueError
        If ``traj`` is not callable or ``gains`` is not a ``GeometricGains``; at run time where the
        reference is singular: free fall, or a thrust along the heading's side axis (see ``flat_attitude``).

    References
    ----------
    Lee, Leok and McClamroch (2010), Eqs. (15)-(19); Mellinger and Kumar (2011) for the flat outputs.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import flat_state, geometric_tracking, minimum_snap
    >>> traj = minimum_snap([[0, 0, 3], [1, 0, 3]], [0, 2])
    >>> ctrl = geometric_tracking(traj)
    >>> x, u = flat_state(traj(0.7))
    >>> bool(np.allclose(ctrl(0.7, x), u))
    True
    """
    if not callable(traj):
        raise ValueError(f"traj must be callable as traj(t) -> flat sample, got {type(traj).__name__}")
    params = vehicle_for(traj, params)
    if gains is None:
        gains = GeometricGains.from_frequencies(params)
    elif not isinstance(gains, GeometricGains):
        raise ValueError(f"gains must be a GeometricGains, got {type(gains).__name__}")
    return GeometricController(traj, params, gains)
