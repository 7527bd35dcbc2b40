# simulate_batch(): fixed-step RK4 over N trajectories at once, for sweeps and Monte Carlo. A member
# that fails (gimbal lock, non-finite state or input) or lands is frozen and marked; the others go on.
"""Batch integration ``simulate_batch`` with per-member status, and its result ``BatchResult``."""

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from . import _generated as gen
from ._sim_common import SIMULATION_COS_THETA_MIN, STATE_NAMES, check_callback, check_span, refuse_effects, resolve_vehicle
from ._validate import finite_array
from ._warnings import check_angles, check_squared_speeds
from .params import MultirotorParams, as_multirotor

__all__ = ["BatchResult", "BatchSaturation", "simulate_batch", "RAN", "GROUND", "FAILED"]

#: How often a step whose RK4 stages reach gimbal lock is halved before the member is stopped there.
_REFINE_DEPTH = 6

#: Largest change of an Euler angle [rad] accepted in one step; a larger one is retried with halved steps.
_MAX_ANGLE_STEP = 0.5

#: ``BatchResult.status`` codes, as solve_ivp's: ran to the end, stopped at the ground, failed.
RAN, GROUND, FAILED = 0, 1, -1


@dataclass(frozen=True)
class BatchResult:
    """Trajectories of a batch of states from ``simulate_batch``.

    Attributes
    ----------
    t : ndarray, shape (K,)
        Saved times [s].
    x : ndarray, shape (K, N, 12)
        States of the N trajectories at the saved times. A member that stopped keeps its
        last state (the contact state for the ground, the last state before a failure).
    status : ndarray of int, shape (N,)
        0 ran to the end, 1 stopped at the ground (only with ``stop_at_ground``), -1 failed
        (gimbal lock, or a non-finite state or input), as solve_ivp's codes.
    crash_time : ndarray, shape (N,)
        Time of ground contact [s], located inside the step; NaN where there was none.
    stop_time : ndarray, shape (N,)
        Time [s] at which each member stopped: ``t[-1]`` for those that ran to the end, the
        contact time, or the estimated time of the failure.
    cause : tuple of N str
        ``""``, ``"ground"``, ``"gimbal lock"``, ``"non-finite state"`` or ``"non-finite input"``.
    message : tuple of N str
        For each stopped member, what happened and when (member index, time, state
        component); ``""`` for members that ran to the end.
    saturation : BatchSaturation
        Per member and rotor, the fraction of its simulated time that the command sat at a
        limit of the rotor speeds (``speed_limits``, or zero without them), ``fraction`` shape
        (N, n), and the first time it did, ``first_time`` (N, n) [s], NaN where never; measured
        on the command at the start of each step.
    params : MultirotorParams or tuple of N of them
        The vehicle(s) flown.
    controller_params : MultirotorParams or None
        The vehicle the feedback was built for (``u.params``), None if it carries none.
    """

    t: np.ndarray
    x: np.ndarray
    status: np.ndarray
    crash_time: np.ndarray
    stop_time: np.ndarray
    cause: tuple
    message: tuple
    saturation: object = None
    params: object = field(default=None, repr=False)
    controller_params: object = field(default=None, repr=False)

    @property
    def gimbal_lock(self):
        """Members that stopped at gimbal lock, bool, shape (N,)."""
        return np.array([c == "gimbal lock" for c in self.cause], dtype=bool)

    @property
    def failures(self):
        """The messages of the failed members (status -1), one per line."""
        return "\n".join(m for m, s in zip(self.message, self.status) if s == FAILED)


@dataclass(frozen=True)
class BatchSaturation:
    """``fraction`` (N, n) of each member's time at a rotor limit and ``first_time`` (N, n) [s] (NaN: never)."""

    fraction: np.ndarray
    first_time: np.ndarray


def _batch_params(params, n):
    """((rigid, W), per_member, n_rotors, plist): the generated functions' rigid-body parameters and
    the wrench matrix W, shape (6, n_rotors), stacked over the members if there is one set per
    member, and the vehicle(s). ``params`` is a vehicle (converted by the caller) or a sequence."""
    if isinstance(params, MultirotorParams):
        p = params
        refuse_effects(p, "simulate_batch")
        return (p._rigid, p._wrench_matrix), False, p.n, p
    try:
        items = list(params)
    except TypeError:
        raise ValueError(
            f"params must be a QuadParams, a MultirotorParams, a mapping of fields, or a sequence of {n} "
            f"of them, got {type(params).__name__}"
        ) from None
    plist = []
    for i, q in enumerate(items):
        try:
            plist.append(as_multirotor(q, name=f"params[{i}]"))
            refuse_effects(plist[-1], "simulate_batch")
        except ValueError as err:
            raise ValueError(f"params[{i}]: {err}") from None
    if len(plist) != n:
        raise ValueError(f"params must hold one parameter set per member: {n} for x0 of shape ({n}, 12), "
                         f"got {len(plist)}")
    rotors = {p.n for p in plist}
    if len(rotors) != 1:
        raise ValueError(f"params must all have the same number of rotors, got {sorted(rotors)}")
    rigid = tuple(np.array(col) for col in zip(*(p._rigid for p in plist)))
    return (rigid, np.stack([p._wrench_matrix for p in plist])), True, rotors.pop(), tuple(plist)


def simulate_batch(x0, u, t_span, params=None, *, dt=1e-3, save_every=None, stop_at_ground=False):
    """Integrate N initial states at once with fixed-step classical Runge-Kutta (RK4).

    Each step evaluates the vectorised state equation four times for the whole batch, which is
    far cheaper per trajectory than N calls of ``simulate``. A member that reaches gimbal lock
    (``abs(cos(theta)) < SIMULATION_COS_THETA_MIN``, or theta passing +-90 degrees inside a
    step) or whose state or input becomes non-finite is frozen at its last good state and
    marked failed; with ``stop_at_ground`` a member that reaches r3 = 0 is frozen at the
    contact, located within the step. The other members go on.

    Parameters
    ----------
    x0 : array_like, shape (N, 12)
        Initial states.
    u : array_like, shape (n,) or (N, n), or callable
        Constant squared motor speeds [unit^2] of the n rotors, shared or one row per member, or
        a static feedback ``u(t, X) -> (N, n)`` evaluated on the whole batch X, shape (N, 12)
        (members that have stopped are passed at their frozen state; their rows are ignored).
    t_span : (float, float)
        Start and end time [s]; the step is shortened so that it divides the span.
    params : MultirotorParams or mapping, or sequence of N of them, optional
        One vehicle for all members, or one per member (Monte Carlo over mass or inertia).
        Default: the vehicle the feedback was built for, ``u.params``, else ``PAPER_PARAMS``; a
        vehicle with ``speed_limits`` has every command clipped to them by the plant.
    dt : float, optional
        Largest step [s]; default 1e-3.
    save_every : int, optional
        Store every ``save_every``-th step; default: only the first and last state.
    stop_at_ground : bool, optional
        Freeze each member at its first ground contact, r3 = 0 [m].

    Returns
    -------
    BatchResult
        ``t`` (K,), ``x`` (K, N, 12), and per member ``status``, ``crash_time``,
        ``stop_time``, ``cause`` and ``message``.

    Raises
    ------
    ValueError
        For bad input (never for a member that fails: that member is marked instead), or a
        feedback that returns negative squared speeds.

    Warns
    -----
    UnitWarning
        If ``u`` looks like speeds in rpm instead of their squares, or an angle of ``x0`` exceeds 2 pi.

    Examples
    --------
    >>> import numpy as np
    >>> from quadlib import PAPER_X0, hover_input, simulate_batch
    >>> res = simulate_batch(np.tile(PAPER_X0, (3, 1)), hover_input(), (0.0, 0.5))
    >>> res.x.shape, bool(np.allclose(res.x[-1], PAPER_X0, atol=1e-12))
    ((2, 3, 12), True)

    A region-of-attraction sweep of an LQR with limited motors over initial pitch and pitch
    rate. Every member's outcome is in ``status`` (0 back at the end, 1 ground, -1 failed),
    with the time and cause of each stop:

    >>> from quadlib import lqr_hover
    >>> ctrl = lqr_hover(speed_limits=(3000.0, 5500.0))
    >>> theta0, rate0 = np.meshgrid(np.radians([-80.0, 0.0, 50.0]), [-8.0, 0.0, 10.0])
    >>> X0 = np.tile(ctrl.x_ref, (theta0.size, 1))
    >>> X0[:, 4], X0[:, 1] = theta0.ravel(), rate0.ravel()
    >>> res = simulate_batch(X0, ctrl, (0.0, 5.0), dt=2e-3, stop_at_ground=True)
    >>> res.status.tolist()
    [-1, 0, 0, 0, 0, 0, 0, 0, 1]
    >>> res.cause[0], res.cause[8], bool(np.isnan(res.crash_time[:8]).all() and res.crash_time[8] < 5.0)
    ('gimbal lock', 'ground', True)
    >>> print(res.message[0][:32])
    member 0: gimbal lock at t = 0.0
    >>> recovered = (res.status == 0) & (np.abs(res.x[-1, :, 6:9] - ctrl.x_ref[6:9]).max(axis=1) < 0.01)
    """
    own = None
    if params is None or isinstance(params, (MultirotorParams, Mapping)):
        params, own = resolve_vehicle(u, params)  # the one conversion of the vehicle
        refuse_effects(params, "simulate_batch")  # before the shape check, whose message would mislead
    x = finite_array("x0", x0)
    if x.ndim != 2 or x.shape[1] != 12:
        raise ValueError(f"x0 must have shape (N, 12), got shape {x.shape}")
    N = x.shape[0]
    check_angles("x0", x[:, 3:6])
    args, per_member, nu, vehicles = _batch_params(params, N)
    plist = vehicles if per_member else (vehicles,)
    limited = any(p.speed_limits is not None for p in plist)
    lims = np.array([p.u_limits for p in plist])  # (1 or N, 2) [unit^2]
    if getattr(u, "n_states", 0):
        raise ValueError("simulate_batch takes static inputs only; use simulate for a controller with states")
    if callable(u):
        check_callback("u", u, 2, "u(t, X)")
        feedback, u_const = u, None
    else:
        u_const = finite_array("u", u)
        if u_const.shape not in ((nu,), (N, nu)):
            raise ValueError(f"u must have shape ({nu},) or ({N}, {nu}), got shape {u_const.shape}")
        if not limited and (u_const < 0).any():
            raise ValueError(f"u holds squared motor speeds [{plist[0].u_unit}] and must be non-negative")
        check_squared_speeds("u", np.maximum(u_const, 0.0), None if per_member else vehicles)
        feedback = None
    (t0, tf), _ = check_span(t_span, None)
    if not isinstance(dt, (int, float, np.floating, np.integer)) or not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive finite number [s], got {dt!r}")
    n = max(1, int(np.ceil((tf - t0) / dt - 1e-12)))
    h = (tf - t0) / n
    if save_every is not None and (int(save_every) != save_every or save_every < 1):
        raise ValueError(f"save_every must be a positive integer, got {save_every!r}")
    batch = _Batch(x, feedback, u_const, args, per_member, nu, stop_at_ground, lims, limited)
    batch.vehicle = None if per_member else vehicles  # for the unit check of the feedback's first output
    res = batch.run(t0, h, n, save_every)
    return replace(res, params=vehicles, controller_params=own)


class _Batch:
    """The RK4 loop of ``simulate_batch`` with its per-member bookkeeping."""

    def __init__(self, x, feedback, u_const, args, per_member, nu, stop_at_ground, lims, limited):
        self.x, self.feedback, self.u_const, self.args = x.copy(), feedback, u_const, args
        self.per_member, self.nu, self.stop_at_ground = per_member, nu, stop_at_ground
        self.lo, self.hi, self.limited = lims[:, 0:1], lims[:, 1:2], limited  # (1 or N, 1) [unit^2]
        N = x.shape[0]
        self.sat_time = np.zeros((N, nu))  # time [s] each member's rotors spent at a limit
        self.sat_first = np.full((N, nu), np.nan)
        self.record = False  # set for the first stage of each step, whose command is recorded
        self.vehicle = None
        self.status = np.zeros(N, dtype=int)
        self.crash_time = np.full(N, np.nan)
        self.stop_time = np.full(N, np.nan)
        self.cause, self.message = [""] * N, [""] * N
        self.first_output = True
        self.bad_input_time = {}  # member -> first stage time with a non-finite input

    # -- the right-hand side on the active members ------------------------------------------
    def _inputs(self, t, xs, idx):
        """Inputs of the members idx at stage states xs, and a mask of members whose input is not finite."""
        if self.feedback is None:
            U = self.u_const if self.u_const.ndim == 1 else self.u_const[idx]
            return U, None
        if idx.size == self.x.shape[0]:
            X = xs
        else:
            X = self.x.copy()
            X[idx] = xs
        with np.errstate(all="ignore"):
            out = np.asarray(self.feedback(t, X), dtype=float)
        N = self.x.shape[0]
        if out.shape not in ((self.nu,), (N, self.nu)):
            raise ValueError(f"u(t, X) must return shape ({self.nu},) or ({N}, {self.nu}), got shape {out.shape}")
        if out.shape == (N, self.nu):
            U = out if idx.size == N else out[idx]
        else:
            U = np.broadcast_to(out, (idx.size, self.nu))
        if np.isfinite(U).all():
            bad = None
            if U.min() < 0 and not self.limited:
                self._negative(t, U, idx)
        else:
            bad = ~np.isfinite(U).all(axis=1)
            for i in idx[bad]:
                self.bad_input_time.setdefault(int(i), t)
            if (U[~bad] < 0).any() and not self.limited:
                self._negative(t, np.where(bad[:, None], 0.0, U), idx)
            U = np.where(bad[:, None], 0.0, U)
        if self.first_output:
            self.first_output = False
            check_squared_speeds("u(t, X)", np.maximum(U if bad is None else U[~bad], 0.0), self.vehicle)
        return U, bad

    def _limits(self, U, idx):
        """U clipped to the members' rotor limits, and the record of which rotors sat at one."""
        if self.lo.shape[0] == 1:  # one vehicle: scalar limits keep a shared input 1-D (see _f)
            lo, hi = float(self.lo[0, 0]), float(self.hi[0, 0])
        else:
            lo, hi = self.lo[idx], self.hi[idx]
        if self.record:
            tol = 1e-12 * np.maximum(np.where(np.isfinite(hi), hi, 0.0), np.abs(U).max(axis=-1, keepdims=True))
            self.sat_mask = np.broadcast_to((U <= lo + tol) | (U >= hi - tol), (idx.size, self.nu))
        return np.clip(U, lo, hi) if self.limited else U

    def _negative(self, t, U, idx):
        j = int(np.nonzero((U < 0).any(axis=1))[0][0])
        raise ValueError(f"u(t, X) holds squared motor speeds [unit^2] and must be non-negative; at t = "
                         f"{t:.6g} s member {idx[j]} got {U[j].tolist()}")

    def _f(self, t, xs, idx):
        U, bad = self._inputs(t, xs, idx)
        # a shared input stays 1-D: U @ W.T then takes numpy's own loop, without the fused multiply-adds of
        # BLAS, so that hover torques cancel exactly (see MultirotorParams)
        U = self._limits(U, idx)
        rigid, W = self.args
        with np.errstate(all="ignore"):
            if self.per_member:
                rigid = tuple(a[idx] for a in rigid)
                w = np.einsum("kij,kj->ki", W[idx], np.broadcast_to(U, (idx.size, self.nu)))
            else:
                w = U @ W.T
            d = gen.state_derivative_batch(xs.T, np.moveaxis(w, -1, 0), rigid)
        return d, bad

    def _rk4(self, t, xs, idx, h):
        """One RK4 step of length h (scalar or per member) from xs.

        Returns the new states, the members whose input was not finite at some stage, and the
        members for which a stage state or the new state reached gimbal lock or passed +-pi/2.
        """
        hh = h if np.ndim(h) == 0 else np.asarray(h)[:, None]
        th = (lambda f: t + f * h) if np.ndim(h) == 0 else (lambda f: t)
        bad = np.zeros(idx.size, dtype=bool)
        with np.errstate(all="ignore"):
            c0 = np.cos(xs[:, 4])
            self.record = True
            k1, b1 = self._f(t, xs, idx)
            self.record = False
            x2 = xs + 0.5 * hh * k1
            k2, b2 = self._f(th(0.5), x2, idx)
            x3 = xs + 0.5 * hh * k2
            k3, b3 = self._f(th(0.5), x3, idx)
            x4 = xs + hh * k3
            k4, b4 = self._f(th(1.0), x4, idx)
            new = xs + (hh / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            lock = np.zeros(idx.size, dtype=bool)
            for stage in (x2, x3, x4, new):
                c = np.cos(stage[:, 4])
                lock |= (np.abs(c) < SIMULATION_COS_THETA_MIN) | (c * c0 <= 0)
            # near gimbal lock the angle rates grow as 1/cos(theta) and a fixed step turns unstable
            # before theta crosses: an angle that moves by more than _MAX_ANGLE_STEP in one step
            lock |= np.abs(new[:, 3:6] - xs[:, 3:6]).max(axis=1) > _MAX_ANGLE_STEP
        for b in (b1, b2, b3, b4):
            if b is not None:
                bad |= b
        return new, bad, lock

    # -- stopping members -------------------------------------------------------------------
    def _stop(self, i, status, t, cause, message):
        self.status[i], self.stop_time[i], self.cause[i] = status, t, cause
        self.message[i] = f"member {i}: {message}"

    def _fail(self, t, h, idx, old, new, bad_u, lock):
        finite = np.isfinite(new).all(axis=1)
        with np.errstate(all="ignore"):
            c_old, c_new = np.cos(old[:, 4]), np.cos(new[:, 4])
        lock = finite & lock
        for j in np.nonzero(bad_u)[0]:
            self.x[idx[j]] = old[j]
            tb = self.bad_input_time.get(int(idx[j]), t)
            self._stop(idx[j], FAILED, tb, "non-finite input",
                       f"u(t, X) is not finite at t = {tb:.6g} s, in the step from t = {t:.6g} s to {t + h:.6g} s "
                       f"(state at its start: theta = {old[j, 4]:.4g} rad, phi = {old[j, 5]:.4g} rad)")
        stopped = bad_u.copy()
        for j in np.nonzero((lock | ~finite) & ~bad_u)[0]:
            # RK4's stage states are extrapolations and can cross +-pi/2 where the trajectory does not:
            # retry this member with halved steps, and stop it only where a small step still fails.
            outcome = self._refine(t, old[j], int(idx[j]), h, _REFINE_DEPTH)
            if outcome[0] == "ok":
                new[j] = outcome[1]
                continue
            stopped[j] = True
            kind, ta, hs, xa, xb = outcome
            self.x[idx[j]] = xa  # frozen at the last good state
            if kind == "non-finite state":
                comp = ", ".join(STATE_NAMES[c] for c in np.nonzero(~np.isfinite(xb))[0])
                self._stop(idx[j], FAILED, ta, kind,
                           f"the state became non-finite ({comp}) in the step from t = {ta:.6g} s to {ta + hs:.6g} s")
                continue
            ca, cb = np.cos(xa[4]), np.cos(xb[4])
            crossed = abs(cb) < SIMULATION_COS_THETA_MIN or ca * cb <= 0
            if crossed and abs(xb[4] - xa[4]) < 0.5 and ca != cb:  # a sane step: interpolate
                frac = float(np.clip((ca - np.copysign(SIMULATION_COS_THETA_MIN, ca)) / (ca - cb), 0.0, 1.0))
                when = f"at t = {ta + frac * hs:.6g} s (theta = {xa[4] + frac * (xb[4] - xa[4]):.6g} rad)"
            else:  # an intermediate stage of even the smallest step reached +-pi/2, or it diverged there
                frac = 0.0
                when = (f"in the step from t = {ta:.6g} s to {ta + hs:.6g} s (theta = {xa[4]:.6g} rad at its start; "
                        "the Euler-angle rates diverge there)")
            self._stop(idx[j], FAILED, ta + frac * hs, "gimbal lock",
                       f"gimbal lock {when}: |cos(theta)| fell below {SIMULATION_COS_THETA_MIN:g} "
                       "(quadlib.simulate_rotation_matrix integrates this member without Euler angles)")
        return stopped

    def _refine(self, t, x, i, h, depth):
        """RK4 over [t, t + h] for member i alone, halving the step where it fails.

        Returns ("ok", x_end), or (cause, t_a, h_a, x_a, x_b) for the smallest failing step
        [t_a, t_a + h_a] from x_a to x_b.
        """
        new, bad, lock = self._rk4(t, x[None], np.array([i]), h)
        finite = bool(np.isfinite(new).all())
        if finite and not lock[0] and not bad[0]:
            return "ok", new[0]
        if depth == 0:
            return ("gimbal lock" if (lock[0] or bad[0]) else "non-finite state"), t, h, x, new[0]
        first = self._refine(t, x, i, 0.5 * h, depth - 1)
        if first[0] != "ok":
            return first
        return self._refine(t + 0.5 * h, first[1], i, 0.5 * h, depth - 1)

    def _land(self, t, h, idx, old, new):
        """Locate r3 = 0 inside the step for members idx (Newton on RK4 sub-steps) and freeze them there."""
        tau = h * old[:, 8] / (old[:, 8] - new[:, 8])
        y = new
        for _ in range(8):
            y, _, _ = self._rk4(t, old, idx, tau)
            dz = y[:, 11]
            step = np.where(dz != 0, y[:, 8] / np.where(dz != 0, dz, 1.0), 0.0)
            tau = np.clip(tau - step, 0.0, h)
            if np.abs(step).max() < 1e-14 * max(h, 1.0):
                break
        y, _, _ = self._rk4(t, old, idx, tau)
        for j, i in enumerate(idx):
            self.x[i] = y[j]
            self.crash_time[i] = t + tau[j]
            self._stop(i, GROUND, t + tau[j], "ground", f"reached the ground (r3 = 0) at t = {t + tau[j]:.6g} s")

    def run(self, t0, h, n, save_every):
        x, N = self.x, self.x.shape[0]
        with np.errstate(invalid="ignore"):
            locked0 = np.abs(np.cos(x[:, 4])) < SIMULATION_COS_THETA_MIN
        for i in np.nonzero(locked0)[0]:
            self._stop(i, FAILED, t0, "gimbal lock",
                       f"x0 starts at gimbal lock: theta = {x[i, 4]:.6g} rad, where |cos(theta)| < "
                       f"{SIMULATION_COS_THETA_MIN:g}")
        act = np.nonzero(~locked0)[0]
        ts, xs = [t0], [x.copy()]
        for k in range(1, n + 1):
            tk = t0 + (k - 1) * h
            if act.size:
                old = x[act] if act.size < N else x
                new, bad_u, lock = self._rk4(tk, old, act, h)
                mask = self.sat_mask  # the rotors at a limit at the step's start (before any refinement)
                self.sat_time[act] += h * mask
                first = mask & np.isnan(self.sat_first[act])
                if first.any():
                    self.sat_first[act] = np.where(first, tk, self.sat_first[act])
                if bad_u.any() or lock.any() or not np.isfinite(new).all():
                    stopped = self._fail(tk, h, act, old, new, bad_u, lock)
                else:
                    stopped = np.zeros(act.size, dtype=bool)
                if self.stop_at_ground:
                    hit = ~stopped & (old[:, 8] > 0) & (new[:, 8] <= 0)
                    if hit.any():
                        self._land(tk, h, act[hit], old[hit], new[hit])
                        stopped |= hit
                go = ~stopped
                if act.size == N and go.all():
                    x[:] = new
                else:
                    x[act[go]] = new[go]
                    act = act[go]
            if (save_every and k % save_every == 0) or k == n:
                ts.append(t0 + k * h)
                xs.append(x.copy())
        tf = t0 + n * h
        self.stop_time[self.status == RAN] = tf
        span = np.maximum(self.stop_time - t0, 1e-300)[:, None]
        sat = BatchSaturation(np.clip(self.sat_time / span, 0.0, 1.0), self.sat_first)
        return BatchResult(t=np.array(ts), x=np.stack(xs), status=self.status, crash_time=self.crash_time,
                           stop_time=self.stop_time, cause=tuple(self.cause), message=tuple(self.message),
                           saturation=sat)
