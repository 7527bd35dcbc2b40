# LQR hover control designed on the linearised model (the paper's Eq. 38), with python-control: the
# input scaling that makes the Riccati solve well conditioned, the design itself, and a settling time.
"""Linear-quadratic regulation about hover, with optional integral action and motor limits."""

import numpy as np

from ._validate import finite_array
from ._warnings import check_angles
from .controllers import HoverController, MotorOffset
from .model import hover_input, hover_state, linearize
from .params import PAPER_PARAMS, as_multirotor
from .weights import (
    BRYSON_MAX_DEVIATION,
    BRYSON_MAX_INPUT_FRACTION,
    BRYSON_MAX_INTEGRAL,
    INTEGRATED_STATES,
    bryson_weights,
    check_weights,
)

__all__ = [
    "BRYSON_MAX_DEVIATION",
    "BRYSON_MAX_INPUT_FRACTION",
    "BRYSON_MAX_INTEGRAL",
    "INTEGRATED_STATES",
    "HoverController",
    "MotorOffset",
    "lqr_hover",
    "linearize_scaled",
    "bryson_weights",
    "check_weights",
    "settling_time",
]

_STATE_NAMES = ("dpsi", "dtheta", "dphi", "psi", "theta", "phi", "r1", "r2", "r3", "dr1", "dr2", "dr3",
                "z_r1", "z_r2", "z_r3", "z_psi")


def linearize_scaled(params=PAPER_PARAMS, x0=None, u0=None):
    """The linearisation with inputs in units of the hover input, v = u / u0: well scaled for ``control.lqr``.

    For the paper's quad ``linearize`` gives B per rpm^2, with entries near 1e-7, and Bryson's R has entries near
    1e-14 [1/rpm^4] beside Q's of order one: the matrix pencil that ``control.lqr`` (scipy's
    ``solve_continuous_are``) reorders then spans some fifteen orders of magnitude and its
    generalised Schur reordering fails. With u = D v, D = diag(u0), the same cost reads
    ``x^T Q x + v^T (D R D) v`` and every matrix is of order one.

    Parameters
    ----------
    params : MultirotorParams or mapping, optional
    x0 : array_like, shape (12,), optional
        Operating point; default ``hover_state()``.
    u0 : array_like, shape (n,), optional
        Operating input [unit^2]; default ``hover_input(params)``. Its entries must be positive.

    Returns
    -------
    A : ndarray, shape (12, 12)
        As from ``linearize``.
    Bv : ndarray, shape (12, n)
        ``B @ D``: the response to inputs in units of u0 (dimensionless).
    D : ndarray, shape (n, n)
        ``diag(u0)`` [unit^2]: u = D v, and a gain K_v for v is ``K = D @ K_v`` for u.

    Examples
    --------
    The plain call that fails on ``linearize()`` works on the scaled matrices, and gives the
    gain of ``lqr_hover``:

    >>> import control, numpy as np
    >>> from quadlib import bryson_weights, linearize_scaled, lqr_hover
    >>> A, Bv, D = linearize_scaled()
    >>> Q, R = bryson_weights()
    >>> K_v, P, poles = control.lqr(A, Bv, Q, D @ R @ D)
    >>> K = lqr_hover().K
    >>> bool(np.abs(D @ K_v - K).max() < 1e-9 * np.abs(K).max())
    True
    """
    p = as_multirotor(params)
    u0 = hover_input(p) if u0 is None else finite_array("u0", u0)
    if u0.ndim != 1 or not (u0 > 0).all():
        raise ValueError(f"u0 must be a 1-D array of positive squared motor speeds [{p.u_unit}], got {u0!r}")
    A, B = linearize(p, x0, u0)
    D = np.diag(u0)
    return A, B @ D, D


def _solve_lqr(A, B, Q, R, u0, names=_STATE_NAMES):
    """(K, P) of the LQR in the units of A, B, Q, R, from the first input scaling that solves and checks.

    The scalings u = D v tried, in order: the hover input, D = diag(u0), which makes B of order
    one; R's diagonal to one, D = diag(R_jj^-1/2), for weights far from Bryson's; none.
    """
    import control

    errors = []
    D = np.diag(u0)  # u = D v
    for D in (D, np.diag(1.0 / np.sqrt(np.diag(R))), np.eye(len(u0))):
        try:
            K_v, P, _ = control.lqr(A, B @ D, Q, D @ R @ D)
        except (ValueError, np.linalg.LinAlgError) as err:
            errors.append(str(err))
            continue
        K = D @ np.asarray(K_v)
        P = np.asarray(P)
        residual = A.T @ P + P @ A - P @ B @ np.linalg.solve(R, B.T @ P) + Q
        scale = max(np.abs(Q).max(), np.abs(A.T @ P).max(), 1e-300)
        if np.isfinite(K).all() and np.abs(residual).max() <= 1e-6 * scale and np.linalg.eigvals(A - B @ K).real.max() < -1e-9:
            return K, P
        errors.append("the solution failed the Riccati residual or stability check")
    raise ValueError(_diagnose(A, B, Q, names) or (
        "Q and R admit no stabilising LQR: the Riccati solver failed under every input scaling "
        f"(the hover input, R's diagonal to one, none): {errors[0]}"
    ))


def _diagnose(A, B, Q, names=_STATE_NAMES):
    """The structural reason no stabilising LQR exists (PBH tests at the closed right half-plane), or None."""
    n = A.shape[0]
    lams = np.linalg.eigvals(A)
    for lam in np.unique(np.round(lams[lams.real > -1e-9], 9)):
        M = A - lam * np.eye(n)
        for name, W, which in (("Q", np.vstack([M, Q]), "is not weighted in Q (not detectable through it)"),
                               ("B", np.hstack([M, B]).T, "cannot be moved by the inputs (not stabilisable)")):
            _, s, vh = np.linalg.svd(W)
            null = vh[np.r_[s, np.zeros(len(vh) - len(s))] <= 1e-9 * max(s[0], 1.0)]
            if len(null):
                share = np.linalg.norm(null, axis=0)  # how much of each state lies in the null space
                states = [names[i] for i in np.nonzero(share > 0.1 * share.max())[0]]
                kind = "mode" if len(null) == 1 else "modes"
                kind = kind if name == "Q" else f"left eigenvector{'s' if len(null) > 1 else ''}"
                return (f"Q and R admit no stabilising LQR: the {kind} of A at eigenvalue {complex(lam):.3g} 1/s, "
                        f"in the states {', '.join(states)}, {which}; weight every state that must return "
                        "to x_ref")
    return None


def lqr_hover(params=PAPER_PARAMS, Q=None, R=None, *, x_ref=None, integral=False, speed_limits=None,
              anti_windup=True, rpm_limits=None):
    """Design an LQR that holds the vehicle at a hover point.

    The plant is the linearisation of the 12-state model at ``x_ref`` (the paper's variational
    equation (38) extended to position). ``K`` minimises the integral of x^T Q x + u^T R u in
    the units of x and u: the gain ``control.lqr(A, B, Q, R)`` defines. That plain call often
    fails here, because B in rpm^2 has entries near 1e-7 and a sensible R entries near 1e-14,
    and scipy's Riccati solver cannot reorder so badly scaled a pencil (see
    ``linearize_scaled``). So the Riccati equation is solved with the inputs scaled, u = D v:
    first with D = diag(u0), which makes B of order one; if that solve fails or its
    solution fails the Riccati-residual and stability checks (as for Q = I, R = I, where
    D R D is then of order 1e14), with D = diag(R_jj^-1/2), which makes the input weight
    one; then unscaled. The gain is converted back, K = D K_v.

    Parameters
    ----------
    params : MultirotorParams or mapping, optional
        The vehicle (default ``PAPER_PARAMS``); the controller carries it as ``.params`` and
        ``simulate`` flies it.
    Q : array_like, shape (nx, nx) or (nx + 4, nx + 4), optional
        State weight, symmetric positive semi-definite; default by Bryson's rule
        (``bryson_weights``). With ``integral`` the last four rows weight the integrated errors.
    R : array_like, shape (n, n), optional
        Input weight [1/unit^4, unit the vehicle's ``speed_unit``], symmetric positive definite;
        default by Bryson's rule, which needs a positive hover input on every rotor (pass R
        for a vehicle that hovers with a rotor stopped).
    x_ref : array_like, shape (12,), optional
        Hover point to hold: any position and yaw, zero rates, pitch, roll and velocity.
        Default: r = (0, 0, 3) m, psi = 0. Yaw errors are taken the short way round.
    integral : bool, optional
        Add integral action on r1, r2, r3 and psi, which removes steady offsets under
        constant disturbances.
    speed_limits : (float, float), optional
        Lowest and highest rotor speed [the vehicle's ``speed_unit``: rpm for the paper's quad,
        rad/s for the Crazyflie]; commands are clipped to them. Default: the vehicle's own
        ``speed_limits``, and without them the command is clipped at zero only.
    anti_windup : bool or float, optional
        With integral action, keep the integrators from winding up while a command is
        clipped (back-calculation, see ``HoverController.tracking_time``). True (default)
        uses a tracking time of one over the fastest closed-loop decay rate, max(-Re p), so
        that the integrators follow the limits as fast as the fastest loop; a number sets it
        [s]; False integrates plainly.
    rpm_limits : (float, float), optional
        The former name of ``speed_limits`` (read in the vehicle's ``speed_unit``).

    Returns
    -------
    HoverController
        Callable as ``u(t, x)`` for ``quadlib.simulate`` (with integral action pass the
        controller itself; ``simulate`` integrates its state).

    Raises
    ------
    ValueError
        For weights of the wrong shape, not symmetric, Q not positive semi-definite or R not
        positive definite, weights for which no stabilising LQR exists (naming the mode that
        Q leaves unweighted), an ``x_ref`` that is not a hover point, bad ``speed_limits`` or a
        bad ``anti_windup``, or default weights for a vehicle that hovers only with a rotor stopped.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import lqr_hover
    >>> ctrl = lqr_hover()
    >>> bool(ctrl.poles.real.max() < 0), ctrl.K.shape
    (True, (4, 12))
    """
    if hasattr(params, "shape") or isinstance(params, (list, tuple)):
        raise ValueError(
            f"params must be a MultirotorParams or a mapping of its fields, got {type(params).__name__}: "
            "lqr_hover takes params first, so pass the weights by name: lqr_hover(Q=Q, R=R) or "
            "lqr_hover(params, Q=Q, R=R)"
        )
    params = mp = as_multirotor(params)
    if rpm_limits is not None:
        if speed_limits is not None:
            raise ValueError("pass speed_limits or its former name rpm_limits, not both")
        speed_limits, limits_name = rpm_limits, "rpm_limits"
    else:
        limits_name = "speed_limits"
    if speed_limits is None:
        speed_limits = mp.speed_limits
    x_ref = hover_state() if x_ref is None else finite_array("x_ref", x_ref).copy()
    if x_ref.shape != (12,):
        raise ValueError(f"x_ref must have shape (12,), got shape {x_ref.shape}")
    u0 = hover_input(params)
    if R is None and u0.min() <= 1e-6 * u0.max():
        stopped = [i for i in range(len(u0)) if u0[i] <= 1e-6 * u0.max()]
        raise ValueError(
            f"this vehicle hovers only with rotor(s) {stopped} (0-based) stopped: there is no hover with a "
            "positive input on every rotor, and Bryson's rule, which sizes R from the hover input, would divide "
            f"by zero; pass your own weights, lqr_hover(params, Q, R) with R of shape ({len(u0)}, {len(u0)})")
    if mp.tau_m:  # motor lag: the rotor speeds are states, at their hover values
        x_ref = np.concatenate([x_ref, np.sqrt(u0)])
    check_angles("x_ref", x_ref[3:6])
    moving = np.abs(x_ref[[0, 1, 2, 4, 5, 9, 10, 11]]).max()
    if moving > 0:
        raise ValueError("x_ref must be a hover point: zero rates, pitch, roll and velocity (any r and psi)")
    nu = len(u0)
    nx = mp.nx
    if speed_limits is None:
        u_min, u_max = 0.0, np.inf
    else:
        unit = mp.speed_unit
        limits = finite_array(limits_name, speed_limits)
        if limits.shape != (2,):
            raise ValueError(f"{limits_name} must be a pair (low, high) [{unit}], got {speed_limits!r}")
        lo, hi = (float(v) for v in limits)
        if not 0 <= lo < np.sqrt(u0).min() <= np.sqrt(u0).max() < hi:
            raise ValueError(f"{limits_name} must satisfy 0 <= low < hover speed < high [{unit}], got {speed_limits!r} "
                             f"(hover needs {np.sqrt(u0).min():.5g} to {np.sqrt(u0).max():.5g} {unit})")
        u_min, u_max = lo**2, hi**2
    if not (isinstance(anti_windup, bool) or (isinstance(anti_windup, (int, float)) and anti_windup > 0
                                              and np.isfinite(anti_windup))):
        raise ValueError(f"anti_windup must be True, False or a positive tracking time [s], got {anti_windup!r}")

    A, B = linearize(params, x_ref, u0)
    n = nx + 4 if integral else nx
    if integral:
        C = np.zeros((4, nx))
        C[np.arange(4), list(INTEGRATED_STATES)] = 1.0
        A = np.block([[A, np.zeros((nx, 4))], [C, np.zeros((4, 4))]])
        B = np.vstack([B, np.zeros((4, nu))])
    Q_default, R_default = bryson_weights(params, integral)
    Q, R = check_weights(Q_default if Q is None else Q, R_default if R is None else R, n, nu)
    names = _STATE_NAMES[:12] + tuple(f"omega{i + 1}" for i in range(nx - 12)) + _STATE_NAMES[12:]
    K, P = _solve_lqr(A, B, Q, R, u0, names)
    poles = np.linalg.eigvals(A - B @ K)
    tracking = None
    if integral and anti_windup is not False:
        tracking = 1.0 / float(-poles.real.min()) if anti_windup is True else float(anti_windup)
    return HoverController(
        K=K, Q=Q, R=R, A=A, B=B, P=P, x_ref=x_ref, u0=u0, poles=poles,
        u_min=u_min, u_max=u_max, integral=integral, params=params, tracking_time=tracking,
    )


def settling_time(t, error, band=0.02):
    """The time after which ``|error|`` stays within ``band`` times its initial size.

    Parameters
    ----------
    t : array_like, shape (N,)
        Increasing times [s].
    error : array_like, shape (N,)
        Deviation of one quantity from its reference, in any unit; ``error[0]`` must be non-zero.
    band : float, optional
        Relative band; 0.02 gives the usual 2 % settling time.

    Returns
    -------
    float
        Settling time [s], the first sample after the last one outside the band; ``inf`` if
        the error is still outside the band at ``t[-1]``.

    Raises
    ------
    ValueError
        For mismatched or non-finite arrays, a zero initial error or a band outside (0, 1).

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import settling_time
    >>> t = np.linspace(0.0, 10.0, 10001)
    >>> round(settling_time(t, np.exp(-t)), 2)  # exp(-t) = 0.02 at t = ln 50
    3.91
    """
    t = finite_array("t", t)
    e = np.abs(finite_array("error", error))
    if t.ndim != 1 or e.shape != t.shape or t.size < 2:
        raise ValueError(f"t and error must be 1-D arrays of the same length >= 2, got {t.shape} and {e.shape}")
    if not 0 < band < 1:
        raise ValueError(f"band must lie in (0, 1), got {band!r}")
    if e[0] == 0:
        raise ValueError("error[0] must be non-zero: the band is relative to the initial error")
    outside = np.nonzero(e > band * e[0])[0]  # never empty: e[0] itself is outside
    if outside[-1] == t.size - 1:
        return float("inf")
    return float(t[outside[-1] + 1])
