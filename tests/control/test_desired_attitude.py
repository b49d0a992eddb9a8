"""R_d of (43): thrust axis b_d/|b_d|; base x axis the heading direction projected off the thrust axis."""

import casadi as ca
import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from aeromanip.control.core import desired_attitude

_b, _y = ca.SX.sym("b", 3), ca.SX.sym("yaw")
_f = ca.Function("Rd", [_b, _y], list(desired_attitude(_b, _y)))


@given(arrays(np.float64, 3, elements=st.floats(-20, 20)), st.floats(-np.pi, np.pi))
@settings(max_examples=200)
def test_desired_attitude_43(b, yaw):
    n = np.linalg.norm(b)
    h = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    assume(n > 1e-3 and np.linalg.norm(np.cross(b / n, h)) > 1e-3)  # elsewhere the run-time checks stop
    R, u_d, s = (np.array(v) for v in _f(b, yaw))
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) > 0
    np.testing.assert_allclose(R[:, 2], b / n, atol=1e-12)
    assert abs(u_d.item() - n) <= 1e-12 * n
    c3 = b / n
    x = h - np.dot(h, c3) * c3  # closest direction to the heading in the plane normal to the thrust
    np.testing.assert_allclose(R[:, 0], x / np.linalg.norm(x), atol=1e-10)
    assert abs(s.item() - np.linalg.norm(np.cross(c3, h))) < 1e-12


def test_level_thrust_gives_the_heading_exactly():
    for yaw in (0.0, 0.7, -2.5):
        R = np.array(_f([0, 0, 18.6], yaw)[0])
        np.testing.assert_allclose(R, [[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]], atol=1e-15)
