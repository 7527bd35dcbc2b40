"""quadlib.model and quadlib.params: generated code against sympy, physics invariants, bad input."""

from dataclasses import replace

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import quadlib
from derivations import codegen, paper
from derivations.symbols import PHI, THETA
from quadlib import PAPER_PARAMS, QuadParams

SPECS = {s.name: s for s in codegen.specs()}


def random_states(rng, n, tilt=1.2):
    x = np.empty((n, 12))
    x[:, :3] = rng.normal(scale=2.0, size=(n, 3))
    x[:, 3] = rng.uniform(-np.pi, np.pi, n)
    x[:, 4:6] = rng.uniform(-tilt, tilt, (n, 2))
    x[:, 6:9] = rng.normal(size=(n, 3))
    x[:, 9:] = rng.normal(size=(n, 3))
    return x


def random_inputs(rng, n):
    return quadlib.hover_input() * rng.uniform(0.5, 1.5, size=(n, 4))


def random_params(rng):
    return QuadParams(
        m=rng.uniform(0.5, 3), g=9.81, I11=rng.uniform(0.01, 0.05), I22=rng.uniform(0.01, 0.05),
        I33=rng.uniform(0.02, 0.08), L=rng.uniform(0.1, 0.5),
        kF=tuple(rng.uniform(1e-7, 3e-7, 4)), kM=tuple(rng.uniform(2e-9, 8e-9, 4)),
    )


def lambdified(name):
    """SymPy's own printer of the expression: the reference for the generated code's printers and
    argument packing. With ``cse=True`` it prints the 19-entry flatness map in 2 s instead of 18 s;
    both sides share only sympy.cse, whose result is an identity of expressions."""
    spec = SPECS[name]
    return sp.lambdify(spec.flat_args, spec.expr, modules="numpy", cse=True)


def generated_args(spec, rng, p):
    """Random arguments for a generated function: each sequence argument filled by its name."""
    out = []
    for a in spec.args:
        name, syms = a if isinstance(a, tuple) else (str(a), (a,))
        if name == "p":
            out.append(list(p._principal if len(syms) == 5 else p._rigid))
        elif name == "x" and len(syms) == 12:
            out.append(random_states(rng, 1)[0].tolist())
        elif name in ("theta", "phi"):
            out.append(float(rng.uniform(-1.3, 1.3)))
        elif name == "u":  # squared speeds: non-negative, so that the square roots are real
            out.append(rng.uniform(0.5, 2.0, size=len(syms)).tolist())
        elif name == "x" and len(syms) == 16:  # with the rotor speeds, non-negative
            out.append(random_states(rng, 1)[0].tolist() + rng.uniform(0.5, 2.0, size=4).tolist())
        elif not isinstance(a, tuple):  # another scalar argument, such as a coefficient
            out.append(float(rng.uniform(0.1, 1.0)))
        else:
            out.append(rng.normal(size=len(syms)).tolist())
    return out


def random_multirotor(rng):
    """A random asymmetric vehicle: 5 rotors, full inertia tensor, tilted axes, hubs off the mass-centre plane."""
    L = rng.normal(size=(3, 3)) * 0.01
    inertia = np.diag(rng.uniform(0.02, 0.05, 3)) + L @ L.T
    axes = np.column_stack([rng.normal(scale=0.2, size=(5, 2)), np.ones(5)])
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    return quadlib.MultirotorParams(
        rng.uniform(0.5, 3), 9.81, inertia, rng.normal(scale=0.3, size=(5, 3)), rng.choice([-1, 1], 5),
        rng.uniform(1e-7, 3e-7, 5), rng.uniform(2e-9, 8e-9, 5), rotor_axes=axes,
    )


@pytest.mark.parametrize("name", [s.name for s in codegen.specs() if s.name not in ("rotation_matrix", "body_rates", "rate_matrix")])
def test_generated_functions_equal_lambdify(rng, name):
    from quadlib import _generated as gen

    spec = SPECS[name]
    f = lambdified(name)
    for _ in range(10):
        principal = any(isinstance(a, tuple) and a[0] == "p" and len(a[1]) == 5 for a in spec.args)
        p = random_params(rng).multirotor if principal else random_multirotor(rng)
        args = generated_args(spec, rng, p)
        expected = np.array(f(*np.concatenate([np.ravel(a) for a in args])), dtype=float).reshape(spec.expr.shape)
        for flavour in spec.flavours:
            got = getattr(gen, f"{name}_{flavour}")(*args)
            np.testing.assert_allclose(np.reshape(got, expected.shape), expected, rtol=1e-11, atol=1e-11)


def test_rotor_layout_matches_the_derivation():
    from derivations import euler

    from derivations.symbols import L

    positions, spin = quadlib.rotor_layout()
    expected = np.array([[float(c.subs(L, PAPER_PARAMS.L)) for c in r] for r in euler.rotor_positions(L)])
    np.testing.assert_allclose(positions, expected)
    np.testing.assert_array_equal(spin, euler.ROTOR_SPIN)


def test_params_mappings_are_accepted_across_the_api():
    heavy = {"m": 2.0}
    u0 = quadlib.hover_input(heavy)
    np.testing.assert_allclose(u0, quadlib.hover_input(replace(PAPER_PARAMS, m=2.0)))
    np.testing.assert_allclose(quadlib.state_derivative(0.0, quadlib.hover_state(), u0, heavy), 0.0, atol=1e-12)
    assert quadlib.simulate(quadlib.PAPER_X0, u0, (0.0, 1.0), heavy).r[-1, 2] == pytest.approx(3.0, abs=1e-9)
    assert quadlib.lqr_hover(heavy).u0[0] == pytest.approx(u0[0])


@pytest.mark.parametrize("name", ["f", "A", "B"])
def test_plus_quad_equals_the_papers_route_numerically(rng, name):
    """The general code with the "+" layout against lambdify of the paper's own derivation
    (derivations.state.model(), rotor torques of Eq. 29 built in): the special case to 1e-13."""
    from derivations.state import model
    from derivations.symbols import INPUTS, PARAMS, STATE

    f = sp.lambdify((STATE, INPUTS, PARAMS), getattr(model(), name), modules="numpy", cse=True)
    x, u = random_states(rng, 40), random_inputs(rng, 40)
    p = random_params(rng)
    public = {
        "f": lambda xi, ui: quadlib.state_derivative(0.0, xi, ui, p),
        "A": lambda xi, ui: quadlib.linearize(p, xi, ui)[0],
        "B": lambda xi, ui: quadlib.linearize(p, xi, ui)[1],
    }[name]
    for xi, ui in zip(x, u):
        expected = np.array(f(xi, ui, p._args), dtype=float)
        got = public(xi, ui).reshape(expected.shape)
        scale = np.abs(expected).max()
        np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-13 * scale)


def test_batch_path_equals_scalar_path(rng):
    x, u = random_states(rng, 200), random_inputs(rng, 200)
    batch = quadlib.state_derivative(0.0, x, u)
    loop = np.array([quadlib.state_derivative(0.0, xi, ui) for xi, ui in zip(x, u)])
    np.testing.assert_allclose(batch, loop, rtol=1e-13, atol=1e-13)
    # one input broadcast over many states
    u0 = quadlib.hover_input()
    np.testing.assert_allclose(quadlib.state_derivative(0.0, x, u0)[7], quadlib.state_derivative(0.0, x[7], u0))
    np.testing.assert_allclose(quadlib.drift(x)[3], quadlib.drift(x[3]))
    np.testing.assert_allclose(quadlib.input_matrix(x)[5], quadlib.input_matrix(x[5]))


def test_drift_and_input_matrix_rebuild_the_attitude_rows(rng):
    x, u = random_states(rng, 50), random_inputs(rng, 50)
    rebuilt = quadlib.drift(x) + np.einsum("nij,nj->ni", quadlib.input_matrix(x), u)
    np.testing.assert_allclose(rebuilt, quadlib.state_derivative(0.0, x, u)[:, :6], rtol=1e-12, atol=1e-12)


def test_input_matrix_equals_printed_eqs_37_to_41(rng):
    from derivations.symbols import PARAMS

    printed = sp.lambdify((THETA, PHI, *PARAMS), paper.eq37_B_G(THETA, PHI))
    for _ in range(30):
        th, ph = rng.uniform(-1.4, 1.4), rng.uniform(-np.pi, np.pi)
        p = random_params(rng)
        np.testing.assert_allclose(
            quadlib.input_matrix([0, 0, 0, 0, th, ph], p), printed(th, ph, *p._args), rtol=1e-12, atol=0
        )


def _independent_lagrange_equations():
    """Lagrange's equations for the attitude, typed here from scratch with sympy.

    Nothing is taken from ``derivations``: B is the product of the three elementary rotations
    typed below, Omega the vee of B^T dB/dt, the torque the sum of r_i x F_i over the "+" layout
    plus the reaction moments, and the generalised forces T . dOmega/d(dq_k). Returns lambdified
    mass matrix and remainder with arguments (angles, rates, u, params-tail of QuadParams).
    """
    t = sp.Symbol("t")
    q = [sp.Function(n)(t) for n in ("q_psi", "q_theta", "q_phi")]
    c, s_ = sp.cos, sp.sin
    Rz = sp.Matrix([[c(q[0]), -s_(q[0]), 0], [s_(q[0]), c(q[0]), 0], [0, 0, 1]])
    Ry = sp.Matrix([[c(q[1]), 0, s_(q[1])], [0, 1, 0], [-s_(q[1]), 0, c(q[1])]])
    Rx = sp.Matrix([[1, 0, 0], [0, c(q[2]), -s_(q[2])], [0, s_(q[2]), c(q[2])]])
    B = Rz * Ry * Rx
    W = (B.T * B.diff(t)).applyfunc(sp.simplify)
    Om = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
    m_, g_, I1, I2, I3, L_ = sp.symbols("m_ g_ I1 I2 I3 L_", positive=True)
    kf, km, us = sp.symbols("kf1:5"), sp.symbols("km1:5"), sp.symbols("uu1:5")
    pos = [sp.Matrix([0, -L_, 0]), sp.Matrix([-L_, 0, 0]), sp.Matrix([L_, 0, 0]), sp.Matrix([0, L_, 0])]
    spin = [1, -1, -1, 1]
    e3 = sp.Matrix([0, 0, 1])
    T = sp.zeros(3, 1)
    for i in range(4):
        T += pos[i].cross(kf[i] * us[i] * e3) + spin[i] * km[i] * us[i] * e3
    kinetic = (Om.T * sp.diag(I1, I2, I3) * Om)[0] / 2
    dq = [qi.diff(t) for qi in q]
    eqs = []
    for k in range(3):
        lhs = kinetic.diff(dq[k]).diff(t) - kinetic.diff(q[k])
        Qk = (T.T * Om.diff(dq[k]))[0]
        eqs.append(lhs - Qk)
    a, w, s = sp.symbols("a1:4"), sp.symbols("w1:4"), sp.symbols("s1:4")
    subs = {qi.diff(t, 2): ai for qi, ai in zip(q, a)}
    subs.update({qi.diff(t): wi for qi, wi in zip(q, w)})
    res = sp.Matrix(eqs).xreplace(subs)
    res = res.xreplace({qi: si for qi, si in zip(q, s)})
    args = (s, w, us, (m_, g_, I1, I2, I3, L_, *kf, *km))
    mass = sp.lambdify(args, res.jacobian(sp.Matrix(a)))
    rest = sp.lambdify(args, res.xreplace(dict.fromkeys(a, 0)))
    return mass, rest


def test_euler_route_equals_lagrange_route_at_random_states(rng):
    """Solve Lagrange's equations M(q) ddq = Q - c(q, dq) numerically; compare with Euler's route.

    The Lagrange side shares no code with quadlib or derivations (see _independent_lagrange_equations);
    the parameters are random and unequal per motor.
    """
    mass, rest = _independent_lagrange_equations()
    for x, uu in zip(random_states(rng, 25), random_inputs(rng, 25)):
        p = random_params(rng)
        args = (x[3:6], x[0:3], uu, p._args)
        ddq = np.linalg.solve(np.array(mass(*args), float), -np.array(rest(*args), float).ravel())
        got = quadlib.state_derivative(0.0, x, uu, p)[:3]
        # the two routes agree to ~1e-15 relative (random tilts up to 1.2 rad)
        np.testing.assert_allclose(got, ddq, rtol=1e-12, atol=1e-13 * np.abs(ddq).max())


def test_hover_is_an_equilibrium_also_for_unequal_motors(rng):
    for _ in range(10):
        p = random_params(rng)
        u0 = quadlib.hover_input(p)
        assert (u0 > 0).all()
        x0 = quadlib.hover_state(rng.uniform(0, 10))
        x0[3] = rng.uniform(-np.pi, np.pi)  # any heading
        np.testing.assert_allclose(quadlib.state_derivative(0.0, x0, u0, p), 0.0, atol=1e-12)


def test_paper_hover_speed():
    p = PAPER_PARAMS
    np.testing.assert_allclose(quadlib.hover_input(), p.m * p.g / (4 * p.kF[0]), rtol=1e-15)


def test_free_fall_at_zero_thrust():
    x0 = quadlib.hover_state(100.0)
    x0[9:] = [1.0, -2.0, 0.5]
    sol = solve_ivp(lambda t, x: quadlib.state_derivative(t, x, np.zeros(4)), (0, 3), x0, rtol=1e-12, atol=1e-12)
    tf, xf = sol.t[-1], sol.y[:, -1]
    g = PAPER_PARAMS.g
    np.testing.assert_allclose(xf[6:9], [tf, -2 * tf, 100 + 0.5 * tf - g * tf**2 / 2], atol=1e-9)
    np.testing.assert_allclose(xf[9:], [1.0, -2.0, 0.5 - g * tf], atol=1e-9)
    np.testing.assert_allclose(xf[:6], 0.0, atol=1e-12)


def test_torque_free_spin_conserves_momentum_and_energy():
    p = PAPER_PARAMS
    Ib = np.diag([p.I11, p.I22, p.I33])
    x0 = np.zeros(12)
    x0[:6] = [2.0, 0.3, -0.4, 0.1, 0.2, -0.3]  # spin mostly in yaw: stays far from gimbal lock
    sol = solve_ivp(lambda t, x: quadlib.state_derivative(t, x, np.zeros(4)), (0, 20), x0,
                    method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    assert sol.success
    ts = np.linspace(0, 20, 400)
    xs = sol.sol(ts).T
    assert np.abs(np.cos(xs[:, 4])).min() > 0.3
    Om = quadlib.body_rates(xs)
    Bs = quadlib.rotation_matrix(xs[:, 3], xs[:, 4], xs[:, 5])
    h = np.einsum("nij,jk,nk->ni", Bs, Ib, Om)
    energy = 0.5 * np.einsum("ni,ij,nj->n", Om, Ib, Om)
    np.testing.assert_allclose(h, np.broadcast_to(h[0], h.shape), rtol=0, atol=1e-10 * np.linalg.norm(h[0]))
    np.testing.assert_allclose(energy, energy[0], rtol=1e-10)


def test_linearize_equals_central_differences(rng):
    for x0, u0 in zip(random_states(rng, 5, tilt=0.8), random_inputs(rng, 5)):
        A, B = quadlib.linearize(PAPER_PARAMS, x0, u0)
        f = lambda x, u: quadlib.state_derivative(0.0, x, u)
        hx, hu = 1e-6, 1e-2 * u0
        A_fd = np.column_stack([(f(x0 + hx * e, u0) - f(x0 - hx * e, u0)) / (2 * hx) for e in np.eye(12)])
        B_fd = np.column_stack([(f(x0, u0 + h * e) - f(x0, u0 - h * e)) / (2 * h) for h, e in zip(hu, np.eye(4))])
        np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-14)


def test_linearize_defaults_to_hover_and_needs_no_dG_dx():
    A, B = quadlib.linearize()
    A_drift = quadlib.linearize(PAPER_PARAMS, quadlib.hover_state(), np.zeros(4))[0]
    # attitude rows: at the hover input the input term contributes nothing to A (Eq. 38)
    np.testing.assert_allclose(A[:6], A_drift[:6], atol=1e-13)  # the hover torques cancel to round-off
    np.testing.assert_allclose(B[:6], quadlib.input_matrix(quadlib.hover_state()), rtol=1e-15)


def test_controllable_with_scaled_inputs():
    A, B = quadlib.linearize()
    u0 = quadlib.hover_input()
    Bs = B * u0  # inputs in units of the hover input
    ctrb = np.hstack([np.linalg.matrix_power(A, k) @ Bs for k in range(12)])
    assert np.linalg.matrix_rank(ctrb) == 12


def test_works_as_a_python_control_update_function():
    import control
    sys = control.nlsys(quadlib.state_derivative, None, inputs=4, states=12, outputs=12)
    x, u = quadlib.hover_state(), quadlib.hover_input() * np.array([1, 1.01, 1, 1])
    np.testing.assert_allclose(sys.dynamics(0.0, x, u), quadlib.state_derivative(0.0, x, u))
    # python-control differentiates numerically with an absolute step; with u in rpm^2 (~2e7)
    # that step drowns in round-off, so linearise in inputs scaled by the hover input.
    u0 = quadlib.hover_input()
    scaled = control.nlsys(lambda t, x, v, p: quadlib.state_derivative(t, x, u0 * v), None,
                           inputs=4, states=12, outputs=12)
    lin = scaled.linearize(quadlib.hover_state(), np.ones(4))
    A, B = quadlib.linearize()
    np.testing.assert_allclose(lin.A, A, rtol=1e-6, atol=1e-5)  # forward differences: O(g eps)
    np.testing.assert_allclose(lin.B, B * u0, rtol=1e-6, atol=1e-6)
    heavy = control.nlsys(quadlib.state_derivative, None, inputs=4, states=12, params={"m": 2.0})
    assert heavy.dynamics(0.0, x, quadlib.hover_input())[11] < 0


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "field, value",
    [("m", -1.0), ("m", 0.0), ("g", np.nan), ("I11", np.inf), ("L", "long"), ("I33", None),
     ("kF", (1e-7,) * 3), ("kM", (1e-9,) * 5), ("kF", 1e-7), ("kF", (1e-7, 1e-7, -1e-7, 1e-7)),
     ("kM", (1e-9, np.nan, 1e-9, 1e-9))],
)
def test_quadparams_rejects_bad_values_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        replace(PAPER_PARAMS, **{field: value})


def test_quadparams_is_frozen_and_records_units():
    with pytest.raises(AttributeError):
        PAPER_PARAMS.m = 2.0
    assert QuadParams.unit("kF") == "N/rpm^2"
    assert PAPER_PARAMS.kM == (4.38e-9,) * 4


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: quadlib.state_derivative(0, np.zeros(11), np.zeros(4)), "^x must have shape"),
        (lambda: quadlib.state_derivative(0, np.zeros(12), np.zeros(3)), "^u must have shape"),
        (lambda: quadlib.state_derivative(0, np.full(12, np.nan), np.zeros(4)), "^x must be finite"),
        (lambda: quadlib.state_derivative(0, np.zeros(12), [0, 0, np.inf, 0]), "^u must be finite"),
        (lambda: quadlib.state_derivative(0, np.zeros(12), [0, -1.0, 0, 0]), "non-negative"),
        (lambda: quadlib.state_derivative(0, np.zeros((5, 12)), -np.ones(4)), "non-negative"),
        (lambda: quadlib.state_derivative(0, np.zeros((5, 11)), np.ones(4)), "^x must have shape"),
        (lambda: quadlib.state_derivative(0, np.zeros(12), np.zeros(4), params="paper"), "^params must be"),
        (lambda: quadlib.state_derivative(0, np.zeros(12), np.zeros(4), {"mass": 2.0}), "unknown fields"),
        (lambda: quadlib.drift(np.zeros(7)), "^x must have shape"),
        (lambda: quadlib.input_matrix([0, 0, 0, 0, 0, np.nan]), "^x must be finite"),
        (lambda: quadlib.linearize(x0=np.zeros(3)), "^x0 must have shape"),
        (lambda: quadlib.linearize(u0=[1, 1, 1, -1]), "^u0 holds"),
        (lambda: quadlib.linearize(np.zeros(12)), "linearize takes params first"),
        (lambda: quadlib.hover_state(np.nan), "^altitude must be finite"),
        (lambda: quadlib.hover_state([1.0, 2.0]), "^altitude must be a single number"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("theta", [np.pi / 2, -np.pi / 2, np.pi / 2 + 1e-9])
def test_gimbal_lock_is_refused(theta):
    x = quadlib.hover_state()
    x[4] = theta
    u0 = quadlib.hover_input()
    for call in (lambda: quadlib.state_derivative(0, x, u0), lambda: quadlib.state_derivative(0, x[None], u0),
                 lambda: quadlib.drift(x), lambda: quadlib.input_matrix(x), lambda: quadlib.linearize(x0=x)):
        with pytest.raises(quadlib.GimbalLockError, match="gimbal lock"):
            call()
    x[4] = np.pi / 2 - 1e-3  # close, but allowed
    assert np.isfinite(quadlib.state_derivative(0, x, u0)).all()
