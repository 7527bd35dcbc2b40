"""Chapter 1, Arnold's operator B: the questions of its exercises."""

from tools.grading import Manual, Question

QUESTIONS = [
    Manual("frames-ex-1", points=2),
    Manual("frames-ex-2", points=3),
    Question(
        "frames-ex-3", points=3,
        stub='''
            import numpy as np
            import quadlib

            def axis_angle(psi, theta, phi):
                """The axis n (a unit vector, shape (3,)) and the angle chi [rad] in [0, pi] of the
                single turn that gives the attitude with yaw psi, pitch theta, roll phi [rad]."""
            ''',
        solution='''
            B = quadlib.rotation_matrix(psi, theta, phi)
            chi = np.arccos(np.clip((np.trace(B) - 1) / 2, -1.0, 1.0))
            n = np.array([B[2, 1] - B[1, 2], B[0, 2] - B[2, 0], B[1, 0] - B[0, 1]]) / (2 * np.sin(chi))
            return n, float(chi)
            ''',
        public=[
            '''
            _n, _chi = axis_angle(np.radians(30), np.radians(20), np.radians(15))
            assert np.shape(_n) == (3,) and np.isclose(np.linalg.norm(_n), 1.0) and 0 <= _chi <= np.pi
            ''',
            # the axis does not move under the turn: B n = n
            '''
            _n, _ = axis_angle(np.radians(30), np.radians(20), np.radians(15))
            assert np.allclose(quadlib.rotation_matrix(np.radians(30), np.radians(20), np.radians(15)) @ _n, _n)
            ''',
        ],
        hidden=[
            # SciPy's rotation vector of the intrinsic z-y'-x'' turns is chi n
            '''
            from scipy.spatial.transform import Rotation
            for angles in [(30.0, 20.0, 15.0), (-80.0, 35.0, 120.0), (10.0, -60.0, -5.0)]:
                rotvec = Rotation.from_euler("ZYX", angles, degrees=True).as_rotvec()
                n, chi = axis_angle(*np.radians(angles))
                assert np.isclose(chi, np.linalg.norm(rotvec), rtol=1e-9)
                assert np.allclose(n, rotvec / np.linalg.norm(rotvec), atol=1e-9)
            ''',
        ],
        wrong="B = quadlib.rotation_matrix(psi, theta, phi)\nreturn np.array([0.0, 0.0, 1.0]), float(psi + theta + phi)",
    ),
]
