# Control allocation: the matrix from squared rotor speeds to body force and torque, and hover.
"""The allocation matrix of a rotor layout, its thrust-torque view, and the least-norm hover input."""

from functools import lru_cache

import numpy as np

from .params import PAPER_PARAMS, vehicle_of

__all__ = ["allocation_matrix", "thrust_torque_matrix", "hover_input", "HOVER_TOLERANCE"]

#: Relative residual |A u - (0, 0, m g, 0, 0, 0)| / (m g) above which a layout is said not to hover.
HOVER_TOLERANCE = 1e-9


def allocation_matrix(params=PAPER_PARAMS):
    """The (6, n) matrix A with (F; T) = A u: body force and torque of the rotors per unit of u.

    Column i is ``(kF_i a_i, rho_i x kF_i a_i + s_i kM_i a_i)``, the wrench of rotor i per unit
    squared speed, derived in ``derivations.multirotor.allocation_matrix``.

    Parameters
    ----------
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        Default: the paper's "+" quad.

    Returns
    -------
    A : ndarray, shape (6, n)
        Rows: force along E_1, E_2, E_3 [N/unit^2], then torque about E_1, E_2, E_3 [N m/unit^2],
        unit the parameters' ``speed_unit``. For vertical rotor axes rows 0 and 1 are zero.

    Examples
    --------
    >>> from quadlib import allocation_matrix
    >>> allocation_matrix().shape
    (6, 4)
    >>> bool((allocation_matrix()[:2] == 0).all())
    True
    """
    return vehicle_of(params)._allocation.copy()


def thrust_torque_matrix(params=PAPER_PARAMS):
    """The usual (4, n) view: total thrust along E_3 and the three torques, rows 2-5 of ``allocation_matrix``.

    Returns
    -------
    ndarray, shape (4, n)
        [N/unit^2] in row 0, [N m/unit^2] in rows 1-3.
    """
    return vehicle_of(params)._allocation[2:].copy()


def hover_input(params=PAPER_PARAMS):
    """Squared rotor speeds that hold the vehicle level and still: force (0, 0, m g), zero torque.

    For n = 4 with vertical axes the solution is unique. With more rotors it is the least-norm
    solution, ``min |u|`` subject to ``A u = (0, 0, m g, 0, 0, 0)`` and ``u >= 0`` (the rotors
    share the load as evenly as they can); where the unconstrained least-norm solution has a negative entry the
    constrained problem is solved with SLSQP and then polished exactly on its active set.

    Parameters
    ----------
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        Default: the paper's "+" quad.

    Returns
    -------
    u0 : ndarray, shape (n,)
        Squared rotor speeds in the parameters' unit (rpm^2 for the paper's quad). With equal
        coefficients on the "+" quad every entry is ``m g / (4 kF)``.

    Raises
    ------
    ValueError
        Where the layout cannot hover level with non-negative inputs (for example all spins
        equal, or axes that cannot cancel their lateral force); the message gives the residual.

    References
    ----------
    Isogai et al., Eqs. (24), (25), (29), (30).

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import hover_input
    >>> np.sqrt(hover_input()).round(1).tolist()  # rpm
    [4762.5, 4762.5, 4762.5, 4762.5]
    """
    return _hover(vehicle_of(params)).copy()


@lru_cache(maxsize=256)
def _hover(p):
    A = p._allocation
    b = np.array([0.0, 0.0, p.m * p.g, 0.0, 0.0, 0.0])
    u = _least_norm(A, b, np.ones(p.n, dtype=bool))
    if u.min() < 0:
        u = _constrained(A, b, u)
    u = _snap_equal(u)
    residual = np.linalg.norm(A @ u - b) / (p.m * p.g)
    if residual > HOVER_TOLERANCE or u.min() < 0:
        spins = set(p.rotor_spin)
        hint = ("; every rotor spins the same way, so their reaction moments cannot cancel: check rotor_spin"
                if len(spins) == 1 and p.n > 1 else
                "; a vehicle that has lost a rotor may still fly, but not level and still (it must spin about "
                "its thrust axis, a flight hover_input does not look for)")
        raise ValueError(
            f"params: this layout of {p.n} rotors cannot hover level: no squared speeds u >= 0 make the force "
            f"(0, 0, m g) with zero torque; the best leaves a force and torque residual of {residual:.3g} times "
            f"the weight{hint}"
        )
    u.setflags(write=False)
    return u


def _snap_equal(u, rel=1e-14):
    """Entries that agree to round-off (a symmetric layout's equal shares) made exactly equal.

    The change is a few units in the last place; it makes the hover torques of a symmetric layout
    cancel exactly, so that hover stays an equilibrium to the last bit, as with the closed form.
    """
    u = u.copy()
    order = np.argsort(u)
    start = 0
    for k in range(1, len(u) + 1):
        if k == len(u) or u[order[k]] - u[order[k - 1]] > rel * abs(u[order[k]]):
            group = order[start:k]
            u[group] = np.mean(u[group])
            start = k
    return u


def _least_norm(A, b, free):
    """The least-norm solution of A u = b using only the columns in ``free`` (others zero)."""
    u = np.zeros(A.shape[1])
    rows = np.abs(A[:, free]).max(axis=1) > 0  # drop rows no rotor acts on (lateral force, vertical axes)
    Af, bf = A[rows][:, free], b[rows]
    if Af.shape[0] == Af.shape[1] and np.linalg.cond(Af) < 1e12:
        u[free] = np.linalg.solve(Af, bf)
    else:
        u[free] = np.linalg.lstsq(Af, bf, rcond=None)[0]
    return u


def _constrained(A, b, u_start):
    """min |u|^2 s.t. A u = b, u >= 0, by SLSQP in units of the unconstrained solution; then polished."""
    from scipy.optimize import minimize

    scale = max(np.abs(u_start).max(), 1e-300)
    As = A * scale
    res = minimize(
        lambda v: 0.5 * v @ v, np.clip(u_start / scale, 0, None), jac=lambda v: v,
        constraints=[{"type": "eq", "fun": lambda v: As @ v - b, "jac": lambda v: As}],
        bounds=[(0, None)] * A.shape[1], method="SLSQP", options={"ftol": 1e-15, "maxiter": 500},
    )
    v = np.clip(res.x, 0, None)
    free = v > 1e-9 * max(v.max(), 1e-300)
    if free.any():
        polished = _least_norm(A, b, free)
        if polished.min() >= 0 and np.linalg.norm(A @ polished - b) <= np.linalg.norm(A @ (v * scale) - b):
            return polished
    return v * scale


def control_authority(params, u_max, wrench=None):
    """The available control authority index: how far a wrench lies inside the attainable set.

    The attainable (thrust, T_1, T_2, T_3) with 0 <= u_i <= u_max form a zonotope in R^4, the sum
    of the segments [0, u_max c_i] of the columns c_i of ``thrust_torque_matrix``. Each facet is
    normal to a direction orthogonal to three columns; the index is the least distance from the
    wrench to a facet, positive when the wrench is inside, zero on the boundary (no control in some
    direction) and negative outside. This is the measure of Du et al. (2015).

    Parameters
    ----------
    params : MultirotorParams (a QuadParams is one) or mapping
    u_max : float
        Largest squared rotor speed [unit^2].
    wrench : array_like, shape (4,), optional
        (thrust [N], T_1, T_2, T_3 [N m]); default the hover wrench (m g, 0, 0, 0).

    Returns
    -------
    float
        In the mixed units of the thrust-torque space (N and N m), as in Du et al.

    Raises
    ------
    ValueError
        If ``u_max`` is not positive or the columns do not span the thrust-torque space (then
        the vehicle has no authority in some direction at all: the index is 0 by definition).
    """
    from itertools import combinations

    p = vehicle_of(params)
    if not (np.isfinite(u_max) and u_max > 0):
        raise ValueError(f"u_max must be a positive finite number [{p.u_unit}], got {u_max!r}")
    C = p._allocation[2:]
    target = np.array([p.m * p.g, 0.0, 0.0, 0.0]) if wrench is None else np.asarray(wrench, dtype=float)
    if np.linalg.matrix_rank(C) < 4:
        return 0.0
    best = np.inf
    for trio in combinations(range(p.n), 3):
        sub = C[:, trio]
        if np.linalg.matrix_rank(sub) < 3:
            continue
        normal = np.linalg.svd(sub.T)[2][-1]  # orthogonal to the three columns
        for c in (normal, -normal):
            support = u_max * np.clip(c @ C, 0, None).sum()
            best = min(best, support - c @ target)
    return float(best)
