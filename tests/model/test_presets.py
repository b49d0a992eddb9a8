"""The hexrotor preset's kinematics are exactly (54)-(56); both presets are valid models."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

angles = st.floats(-np.pi, np.pi)


def g01(r, l1):
    c1, s1 = np.cos(r[0]), np.sin(r[0])
    return np.array([[c1, 0, s1, -l1 / 2 * s1], [0, 1, 0, 0], [-s1, 0, c1, -l1 / 2 * c1], [0, 0, 0, 1]])


def g02(r, l1, l2):
    c1, s1 = np.cos(r[0]), np.sin(r[0])
    c, s = np.cos(r[0] + r[1]), np.sin(r[0] + r[1])
    return np.array([[c, 0, s, -l2 / 2 * s - l1 * s1], [0, 1, 0, 0], [-s, 0, c, -l2 / 2 * c - l1 * c1], [0, 0, 0, 1]])


def g0t(r, l1, l2):
    c1, s1 = np.cos(r[0]), np.sin(r[0])
    c, s = np.cos(r[0] + r[1]), np.sin(r[0] + r[1])
    return np.array([[c, 0, s, -l2 * s - l1 * s1], [0, 1, 0, 0], [-s, 0, c, -l2 * c - l1 * c1], [0, 0, 0, 1]])


@given(st.tuples(angles, angles))
@settings(max_examples=50, deadline=None)
def test_hexrotor_forward_kinematics_is_54_to_56(hexrotor, r):
    l1 = l2 = 0.3
    r = np.array(r)
    np.testing.assert_allclose(hexrotor.frame_pose("tip", r), g0t(r, l1, l2), atol=1e-14)
    # (54), (55) are the poses of the links' CoM frames: link frame at the joint, CoM l/2 down it
    for link, g in (("link1", g01(r, l1)), ("link2", g02(r, l1, l2))):
        T = hexrotor.frame_pose(link, r)
        com = T[:3, :3] @ hexrotor.description.bodies[link].com + T[:3, 3]
        np.testing.assert_allclose(T[:3, :3], g[:3, :3], atol=1e-14)
        np.testing.assert_allclose(com, g[:3, 3], atol=1e-14)


def test_preset_parameters(hexrotor, quadrotor):
    assert hexrotor.joint_names == ["shoulder", "elbow"]
    assert hexrotor.total_mass == 1.9
    assert "tip" in hexrotor.frame_names and "tip" in quadrotor.frame_names
    assert quadrotor.n == 3
