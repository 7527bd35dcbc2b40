"""Chapter 2, angular velocity: the questions of its exercises."""

from tools.grading import Manual, Question

QUESTIONS = [
    Question(
        "angvel-ex-1", points=2,
        stub='''
            import numpy as np
            import quadlib

            def angle_rates(Omega, theta, phi):
                """The angle rates (dpsi, dtheta, dphi) [rad/s], shape (3,), that a rate gyro's
                reading Omega [rad/s], shape (3,), means at pitch theta and roll phi [rad]."""
            ''',
        solution="return np.linalg.solve(quadlib.rate_matrix(theta, phi), np.asarray(Omega, dtype=float))",
        public=[
            "assert np.shape(angle_rates([0.10, -0.20, 0.50], np.radians(30), np.radians(-20))) == (3,)",
            # level, the body axes are the angle axes: the rates are the reading, in reverse order
            "assert np.allclose(angle_rates([0.1, -0.2, 0.5], 0.0, 0.0), [0.5, -0.2, 0.1])",
        ],
        hidden=[
            # turn the vehicle at these rates and read the body rates off B^T dB/dt by differences
            '''
            for Om, th, ph in [((0.10, -0.20, 0.50), 30.0, -20.0), ((-0.4, 0.3, 1.1), -55.0, 70.0)]:
                start = np.array([0.4, np.radians(th), np.radians(ph)])
                rates = np.asarray(angle_rates(Om, np.radians(th), np.radians(ph)), dtype=float)
                h = 1e-6
                B = lambda s: quadlib.rotation_matrix(*(start + rates * s))
                S = B(0.0).T @ (B(h) - B(-h)) / (2 * h)
                assert np.allclose([S[2, 1], S[0, 2], S[1, 0]], Om, atol=1e-7)
            ''',
        ],
        wrong="return np.asarray(Omega, dtype=float)[::-1]  # the naive reading",
    ),
    Question(
        "angvel-ex-2", points=3,
        stub='''
            import numpy as np
            import quadlib

            def pitch_at_condition(kappa, phi=0.3):
                """The pitch theta [rad] in (0, pi/2) at which the condition number of
                quadlib.rate_matrix(theta, phi) reaches kappa (> 1)."""
            ''',
        solution='''
            from scipy.optimize import brentq
            def excess(log_margin):
                th = np.pi / 2 - np.exp(log_margin)
                return np.log(np.linalg.cond(quadlib.rate_matrix(th, phi))) - np.log(kappa)
            return float(np.pi / 2 - np.exp(brentq(excess, np.log(1e-12), np.log(np.pi / 2 - 1e-3), xtol=1e-14)))
            ''',
        public=[
            "assert 0 < pitch_at_condition(1e6) < np.pi / 2",
            "assert pitch_at_condition(1e3) < pitch_at_condition(1e6)",
        ],
        hidden=[
            # by hand: cond J = sqrt((1 + sin theta)/(1 - sin theta)), so cos theta = 2 kappa/(kappa^2 + 1)
            '''
            for kappa, ph in [(1e6, 0.3), (1e3, -1.2), (50.0, 0.0)]:
                th = pitch_at_condition(kappa, ph)
                assert np.isclose(np.cos(th), 2 * kappa / (kappa**2 + 1), rtol=1e-6)
            ''',
        ],
        wrong="return float(np.arccos(1 / kappa))",
    ),
    Manual("angvel-ex-3", points=3),
]
