"""Chapter 7, LQR hover control: the questions of its exercises."""

from tools.grading import Question

QUESTIONS = [
    Question(
        "lqr-ex-1", points=3,
        stub='''
            import numpy as np
            import quadlib

            def step_response(scale, params=quadlib.PAPER_PARAMS):
                """For Bryson's Q and the input weight R multiplied by scale, fly the 1 m step in r_1
                on the nonlinear model and return (settling, peak): the 2 % settling time of r_1 [s]
                and the largest departure of any motor from its hover speed [rpm]."""
            ''',
        solution='''
            Q, R = quadlib.bryson_weights(params)
            ctrl = quadlib.lqr_hover(params, Q, scale * R)
            x0 = quadlib.hover_state()
            x0[6] += 1.0
            run = quadlib.simulate(x0, ctrl, (0.0, 10.0), params, t_eval=np.linspace(0.0, 10.0, 1001))
            rpm = np.sqrt(ctrl(0.0, run.x))
            settling = quadlib.settling_time(run.t, run.x[:, 6] - quadlib.hover_state()[6])
            return float(settling), float(np.abs(rpm - np.sqrt(ctrl.u0)).max())
            ''',
        public=[
            '''
            _s, _p = step_response(1.0)
            assert 0 < _s < 10 and _p > 0, "a settling time in (0, 10) s and a positive speed change"
            ''',
        ],
        hidden=[
            # the linear closed loop, e(t) = expm((A - B K) t) e(0), settles at the same time
            '''
            from scipy.linalg import expm
            P = quadlib.PAPER_PARAMS
            Q, R = quadlib.bryson_weights(P)
            t_ = np.linspace(0.0, 10.0, 1001)
            for s in (0.3, 4.0):
                ctrl = quadlib.lqr_hover(P, Q, s * R)
                step = expm((ctrl.A - ctrl.B @ ctrl.K) * (t_[1] - t_[0]))
                e = np.zeros((len(t_), 12))
                e[0, 6] = 1.0
                for k in range(1, len(t_)):
                    e[k] = step @ e[k - 1]
                outside = np.nonzero(np.abs(e[:, 6]) > 0.02)[0]
                settling, peak = step_response(s, P)
                assert abs(settling - t_[outside[-1] + 1]) <= 0.021
                rpm = np.sqrt(ctrl.u0 - e @ ctrl.K.T)
                assert np.isclose(peak, np.abs(rpm - np.sqrt(ctrl.u0)).max(), rtol=1e-2)
            ''',
        ],
        wrong="return 1.0, 100.0",
    ),
    Question(
        "lqr-ex-2", points=3,
        stub='''
            import numpy as np
            import quadlib

            def steady_offset(rpm_offset, params=quadlib.PAPER_PARAMS):
                """The linear prediction of the steady error e = x - x_ref, shape (12,), in the units
                of the state, of quadlib.lqr_hover(params) when motor 2 runs rpm_offset [rpm] fast."""
            ''',
        solution='''
            ctrl = quadlib.lqr_hover(params)
            d = np.zeros(4)
            d[1] = (np.sqrt(ctrl.u0[1]) + rpm_offset) ** 2 - ctrl.u0[1]
            return -np.linalg.solve(ctrl.A - ctrl.B @ ctrl.K, ctrl.B @ d)
            ''',
        public=[
            "assert np.shape(steady_offset(10.0)) == (12,)",
            # at rest in the end: no rate and no velocity is left
            "assert np.allclose(np.asarray(steady_offset(10.0))[[0, 1, 2, 9, 10, 11]], 0.0, atol=1e-9)",
            # the paper's offset lifts the vehicle
            "assert steady_offset(10.0)[8] > 0",
        ],
        hidden=[
            # the nonlinear equilibrium of the disturbed closed loop, found by SciPy's root finder
            '''
            from scipy.optimize import root
            P = quadlib.PAPER_PARAMS
            ctrl = quadlib.lqr_hover(P)
            for offset in (10.0, -25.0):
                plant = quadlib.MotorOffset(ctrl, (0.0, offset, 0.0, 0.0))
                f = lambda e: quadlib.state_derivative(0.0, ctrl.x_ref + e, plant(0.0, ctrl.x_ref + e), P)
                sol = root(f, np.zeros(12), tol=1e-13)
                assert np.abs(f(sol.x)).max() < 1e-8  # an equilibrium
                e = np.asarray(steady_offset(offset, P), dtype=float)
                assert np.allclose(e, sol.x, atol=2e-2 * np.abs(sol.x).max())
            ''',
        ],
        wrong="return np.zeros(12)",
    ),
    Question(
        "lqr-ex-3", points=3,
        stub='''
            import numpy as np
            import quadlib

            def height_gains(params=quadlib.PAPER_PARAMS):
                """The gains (k_r3, k_dr3) of each motor on the height error [rpm^2/m] and on the
                vertical speed [rpm^2 s/m], from the 2 x 2 Riccati equation of the height channel
                with Bryson's weights (q1 = 1/(0.5 m)^2, q2 = 1/(1 m/s)^2, r = 1/(0.2 u0)^2)."""
            ''',
        solution='''
            import control
            u0 = params.m * params.g / (4 * params.kF[0])
            b = 4 * params.kF[0] / params.m
            A = np.array([[0.0, 1.0], [0.0, 0.0]])
            B = np.array([[0.0], [b]])
            K = control.lqr(A, B, np.diag([1 / 0.5**2, 1 / 1.0**2]), [[4 / (0.2 * u0) ** 2]])[0]
            return float(K[0, 0]), float(K[0, 1])
            ''',
        public=[
            '''
            _k = height_gains()
            assert len(_k) == 2 and _k[0] > 0 and _k[1] > 0
            ''',
            # the closed height loop s^2 + b k_dr3 s + b k_r3 is stable and not oscillating wildly
            '''
            _P = quadlib.PAPER_PARAMS
            _b = 4 * _P.kF[0] / _P.m
            _k = height_gains()
            assert np.all(np.roots([1.0, _b * _k[1], _b * _k[0]]).real < 0)
            ''',
        ],
        hidden=[
            # the closed form of the double integrator's CARE, and the full 12-state design
            '''
            from dataclasses import replace
            for P in (quadlib.PAPER_PARAMS, replace(quadlib.PAPER_PARAMS, m=2.4, kF=(2.5e-7,) * 4)):
                u0 = P.m * P.g / (4 * P.kF[0])
                b, r = 4 * P.kF[0] / P.m, 1 / (0.2 * u0) ** 2
                rho = 4 * r / b**2
                k1 = np.sqrt(4.0 / rho)
                k2 = np.sqrt(1.0 / rho + 2 * k1)
                k = height_gains(P)
                assert np.allclose(k, (k1 / b, k2 / b), rtol=1e-6)
                assert np.allclose(quadlib.lqr_hover(P).K[:, 8], k1 / b, rtol=1e-6)
            ''',
        ],
        wrong="return 1.0, 1.0",
    ),
]
