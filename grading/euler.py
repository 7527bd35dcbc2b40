"""Chapter 3, Euler's equation: the questions of its exercises."""

from tools.grading import Manual, Question

QUESTIONS = [
    Question(
        "euler-ex-1", points=2,
        stub='''
            import numpy as np
            import quadlib

            def hover_speed(m, kF):
                """Hover speed [rpm] of each motor of a quadcopter of mass m [kg] whose rotors have
                the thrust coefficient kF [N/(rad/s)^2]."""
            ''',
        solution='''
            from dataclasses import replace
            kF_rpm = kF * float(quadlib.rpm_to_rad_s(1.0)) ** 2  # [N/rpm^2]
            vehicle = replace(quadlib.PAPER_PARAMS, m=m, kF=(kF_rpm,) * 4)
            return float(np.sqrt(quadlib.hover_input(vehicle)[0]))
            ''',
        public=[
            # a positive number, faster for a heavier vehicle and slower for stronger rotors
            "assert np.ndim(hover_speed(0.80, 6.1e-6)) == 0 and hover_speed(0.80, 6.1e-6) > 0",
            "assert np.isclose(hover_speed(4 * 0.80, 6.1e-6), 2 * hover_speed(0.80, 6.1e-6))",
            "assert np.isclose(hover_speed(0.80, 4 * 6.1e-6), hover_speed(0.80, 6.1e-6) / 2)",
        ],
        hidden=[
            # each rotor carries a quarter of the weight, kF w^2 = m g / 4 with w in rad/s
            '''
            for m_, kF_ in [(0.80, 6.1e-6), (1.7, 9.3e-6), (0.35, 2.2e-6)]:
                w = np.sqrt(m_ * 9.80665 / (4 * kF_))
                assert np.isclose(hover_speed(m_, kF_), w * 60 / (2 * np.pi), rtol=1e-9)
            ''',
        ],
        wrong="return float(np.sqrt(m * 9.80665 / (4 * kF)))  # rad/s, not rpm",
    ),
    Question(
        "euler-ex-2", points=3,
        stub='''
            import numpy as np
            import quadlib

            def yaw_speeds(yaw_acceleration, params=quadlib.PAPER_PARAMS):
                """The four motor speeds [rpm], shape (4,), that hold a vehicle at hover in height,
                roll and pitch and give it the yaw acceleration yaw_acceleration [rad/s^2]."""
            ''',
        solution='''
            N = quadlib.thrust_torque_matrix(params)  # (thrust, T1, T2, T3) per unit of u [rpm^2]
            target = [params.m * params.g, 0.0, 0.0, params.I33 * yaw_acceleration]
            return np.sqrt(np.linalg.solve(N, target))
            ''',
        public=[
            "assert np.shape(yaw_speeds(0.5)) == (4,) and np.all(np.asarray(yaw_speeds(0.5)) > 0)",
            # with no yaw acceleration the answer is the hover
            "assert np.allclose(yaw_speeds(0.0), np.sqrt(quadlib.hover_input(quadlib.PAPER_PARAMS)))",
            # the thrusts still carry the weight
            '''
            P = quadlib.PAPER_PARAMS
            assert np.isclose(np.dot(P.kF, np.asarray(yaw_speeds(0.5)) ** 2), P.m * P.g)
            ''',
        ],
        hidden=[
            # the state equation at hover with these speeds: only the yaw rate changes
            '''
            from dataclasses import replace
            for a, P in [(0.5, quadlib.PAPER_PARAMS), (-1.3, quadlib.PAPER_PARAMS),
                         (0.8, replace(quadlib.PAPER_PARAMS, m=1.2, I33=0.05))]:
                w = np.asarray(yaw_speeds(a, P), dtype=float)
                dx = quadlib.state_derivative(0.0, quadlib.hover_state(), w ** 2, P)
                assert np.isclose(dx[0], a, rtol=1e-9)
                assert np.allclose(dx[[1, 2, 9, 10, 11]], 0.0, atol=1e-9)
            ''',
            # by hand: the spin pairs change u by +-I33 a / (4 kM)
            '''
            P = quadlib.PAPER_PARAMS
            d, u0 = P.I33 * 0.7 / (4 * P.kM[0]), P.m * P.g / (4 * P.kF[0])
            assert np.allclose(np.asarray(yaw_speeds(0.7, P)) ** 2, [u0 + d, u0 - d, u0 - d, u0 + d], rtol=1e-9)
            ''',
        ],
        wrong="return np.sqrt(np.linalg.solve(quadlib.thrust_torque_matrix(params), "
              "[params.m * params.g, 0.0, params.I33 * yaw_acceleration, 0.0]))  # the pitch row",
    ),
    Manual("euler-ex-3", points=3),
]
