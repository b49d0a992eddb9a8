"""Property tests of the SO(3) toolkit: round trips, orthogonality, C-maps, differentials."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from aeromanip.lie import RETRACTIONS, hat, quat_from_rot, rot_from_quat, vee
from aeromanip.lie import so3

_v = ca.SX.sym("v", 3)
_R = ca.SX.sym("R", 3, 3)


def vec_fn(expr_of_v):
    f = ca.Function("f", [_v], [expr_of_v(_v)])
    return lambda x: np.array(f(np.asarray(x, float)))


def rot_fn(expr_of_R):
    f = ca.Function("f", [_R], [expr_of_R(_R)])
    return lambda R: np.array(f(np.asarray(R, float)))


EXP = vec_fn(so3.exp)
vectors = arrays(np.float64, 3, elements=st.floats(-3.0, 3.0))
small_vectors = arrays(np.float64, 3, elements=st.floats(-1e-4, 1e-4))


def rotation_of_angle(axis, angle):
    axis = np.asarray(axis, float)
    n = axis / np.linalg.norm(axis)
    return EXP(n * angle)


@given(vectors, vectors)
def test_hat_is_cross_product_and_vee_inverts_it(w, x):
    H = vec_fn(hat)(w)
    np.testing.assert_allclose(H @ x, np.cross(w, x), atol=1e-14)
    np.testing.assert_array_equal(vec_fn(lambda v: vee(hat(v)))(w).ravel(), w)


@pytest.mark.parametrize("name", sorted(RETRACTIONS))
@given(rho=vectors)
def test_retraction_is_a_rotation_and_inverts(name, rho):
    ret = RETRACTIONS[name]
    R = vec_fn(ret.fwd)(rho)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-13)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-13)
    back = rot_fn(ret.inv)(R).ravel()
    # The inverses return the principal parameter; compare the rotations they encode.
    np.testing.assert_allclose(vec_fn(ret.fwd)(back), R, atol=1e-10)
    if name != "rod2" or np.linalg.norm(rho) < 4.0:  # |s| <= 1 is rod2's principal set
        if name != "exp" or np.linalg.norm(rho) < np.pi - 1e-6:
            np.testing.assert_allclose(back, rho, atol=1e-9 * (1 + np.linalg.norm(rho) ** 2))


@pytest.mark.parametrize("name", sorted(RETRACTIONS))
@given(rho=vectors)
def test_cmap_identity(name, rho):
    """Definition 4.2: theta(rho) = I + hat(rho) C(rho)."""
    ret = RETRACTIONS[name]
    lhs = vec_fn(ret.fwd)(rho)
    rhs = np.eye(3) + vec_fn(hat)(rho) @ vec_fn(ret.cmap)(rho)
    np.testing.assert_allclose(lhs, rhs, atol=1e-13)


@pytest.mark.parametrize("name", sorted(RETRACTIONS))
@given(rho=vectors, d=arrays(np.float64, 3, elements=st.floats(-1.0, 1.0)))
@settings(max_examples=50)
def test_body_differential_matches_finite_differences(name, rho, d):
    """(theta^T d theta/dt)^vee = dtheta(rho) rho_dot, and G = dtheta^{-1}."""
    ret = RETRACTIONS[name]
    fwd = vec_fn(ret.fwd)
    h = 1e-6
    Rdot = (fwd(rho + h * d) - fwd(rho - h * d)) / (2 * h)
    omega = rot_fn(vee)(fwd(rho).T @ Rdot).ravel()
    np.testing.assert_allclose(vec_fn(ret.dtheta)(rho) @ d, omega, atol=1e-8)
    np.testing.assert_allclose(vec_fn(ret.G)(rho) @ vec_fn(ret.dtheta)(rho), np.eye(3), atol=1e-12)


@pytest.mark.parametrize("name", sorted(RETRACTIONS))
def test_retractions_agree_with_exp_to_first_order(name):
    rho = np.array([1e-4, -2e-4, 3e-4])
    R = vec_fn(RETRACTIONS[name].fwd)(rho)
    np.testing.assert_allclose(R, EXP(rho), atol=1e-7)
    np.testing.assert_allclose(vec_fn(RETRACTIONS[name].G)(np.zeros(3)), np.eye(3), atol=0)


@given(small_vectors)
def test_series_branches_match_closed_forms_near_zero(rho):
    """The Taylor branches below the switch agree with the closed forms above it."""
    for name, ret in RETRACTIONS.items():
        R = vec_fn(ret.fwd)(rho)
        np.testing.assert_allclose(rot_fn(ret.inv)(R).ravel(), rho, atol=1e-15, err_msg=name)
    np.testing.assert_allclose(vec_fn(so3.dexp)(rho) @ vec_fn(so3.dexp_inv)(rho), np.eye(3), atol=1e-15)


@pytest.mark.parametrize("angle", [np.pi, np.pi - 1e-9, np.pi - 1e-5, np.pi - 1e-2])
@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, -2, 0.5), (-0.3, 0.1, 2)])
def test_log_is_accurate_near_pi(angle, axis):
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    R = rotation_of_angle(axis, angle)
    rho = rot_fn(so3.log)(R).ravel()
    assert np.linalg.norm(rho) == pytest.approx(angle, abs=1e-12)
    # at exactly pi both signs are valid logs
    sign = np.sign(rho @ n)
    np.testing.assert_allclose(rho, sign * angle * n, atol=1e-12)
    if angle < np.pi:
        assert sign == 1


def test_rod2_covers_rotations_beyond_pi():
    """rod2 is defined (and smooth) for rotation angles up to 2 pi, where exp's inverse is not."""
    n = np.array([0.0, 0.6, 0.8])
    for angle in (1.5 * np.pi, 1.99 * np.pi):
        rho = 4 * np.tan(angle / 4) * n
        np.testing.assert_allclose(vec_fn(RETRACTIONS["rod2"].fwd)(rho), rotation_of_angle(n, angle), atol=1e-12)


@given(arrays(np.float64, 4, elements=st.floats(-1, 1)).filter(lambda q: np.linalg.norm(q) > 0.1))
def test_quaternion_round_trip(q):
    q = q / np.linalg.norm(q)
    q = q if q[0] >= 0 else -q
    qs = ca.SX.sym("q", 4)
    Rq = np.array(ca.Function("r", [qs], [rot_from_quat(qs)])(q))
    back = rot_fn(quat_from_rot)(Rq).ravel()
    if q[0] > 1e-9:
        np.testing.assert_allclose(back, q, atol=1e-12)
    else:
        np.testing.assert_allclose(np.abs(back), np.abs(q), atol=1e-12)


@pytest.mark.parametrize("name", sorted(RETRACTIONS))
@given(rho=vectors)
def test_retraction_of_minus_rho_is_the_transpose(name, rho):
    """theta(-rho) = theta(rho)^T: with Definition 4.2 this gives theta(rho)^T = I - hat(rho) C(-rho),
    the step from b_d = R (R_d^T R)^T e3 u_d to (45) (docs/ERRATA.md §7)."""
    fwd = vec_fn(RETRACTIONS[name].fwd)
    np.testing.assert_allclose(fwd(-rho), fwd(rho).T, atol=1e-13)
    C_minus = vec_fn(RETRACTIONS[name].cmap)(-rho)
    np.testing.assert_allclose(fwd(rho).T, np.eye(3) - vec_fn(hat)(rho) @ C_minus, atol=1e-13)


@pytest.mark.parametrize("name", sorted(RETRACTIONS))
@given(
    a=arrays(np.float64, 3, elements=st.floats(-1.2, 1.2)),
    b=arrays(np.float64, 3, elements=st.floats(-1.2, 1.2)),
    w=arrays(np.float64, 3, elements=st.floats(-2.0, 2.0)),
    wd=arrays(np.float64, 3, elements=st.floats(-2.0, 2.0)),
)
@settings(max_examples=50)
def test_rho_rate_is_G_times_the_body_velocity_error(name, a, b, w, wd):
    """(46) corrected (docs/ERRATA.md §8): along R(t) = R0 exp(t w), R_d(t) = Rd0 exp(t wd),
    rho(t) = theta^{-1}(R_d^T R) moves at d rho/dt = G(rho) (w - R^T R_d wd), by central differences."""
    ret = RETRACTIONS[name]
    R0, Rd0 = EXP(a), EXP(b)
    inv = rot_fn(ret.inv)

    def rho_at(t):
        return inv((Rd0 @ EXP(t * wd)).T @ (R0 @ EXP(t * w))).ravel()

    assume(np.trace(Rd0.T @ R0) > -0.8)  # away from pi, where cay's rho blows up and exp's log branches
    rho = rho_at(0.0)
    h = 1e-6
    rate = (rho_at(h) - rho_at(-h)) / (2 * h)
    omega_e = w - R0.T @ Rd0 @ wd
    np.testing.assert_allclose(rate, vec_fn(ret.G)(rho) @ omega_e, atol=2e-7 * (1 + np.abs(rate).max()))


@pytest.mark.parametrize("name", sorted(RETRACTIONS))
def test_printed_46_rho_rate_is_only_first_order(name):
    """The paper's d rho/dt = omega_e (G = I) is wrong at a finite error: off by about |rho| |omega_e|/2."""
    ret = RETRACTIONS[name]
    R0, w = EXP([0.6, -0.4, 0.3]), np.array([0.5, 1.0, -0.7])
    inv = rot_fn(ret.inv)
    h = 1e-6
    rate = (inv(R0 @ EXP(h * w)).ravel() - inv(R0 @ EXP(-h * w)).ravel()) / (2 * h)  # R_d = I
    assert np.abs(rate - w).max() > 0.1
    np.testing.assert_allclose(rate, vec_fn(ret.G)(inv(R0).ravel()) @ w, atol=1e-7)


def test_quaternion_of_rotations_at_and_near_pi_and_of_ties():
    """Shepperd's branch choice: accurate (R back to 1e-15) and w >= 0 at angles up to pi, and at
    the ties of the diagonal (half turns about the axes, a quarter turn): quaternions to the last bit."""
    rng = np.random.default_rng(11)
    qs = ca.SX.sym("q", 4)
    to_q, to_R = rot_fn(quat_from_rot), ca.Function("r", [qs], [rot_from_quat(qs)])
    for angle in (np.pi, np.pi - 1e-12, np.pi - 1e-6, 2.0, 1e-9, 0.0):
        for _ in range(20):
            n = rng.standard_normal(3)
            n /= np.linalg.norm(n)
            R = rotation_of_angle(n, angle)
            q = to_q(R).ravel()
            assert q[0] >= 0 and abs(np.linalg.norm(q) - 1) < 1e-15
            np.testing.assert_allclose(np.array(to_R(q)), R, atol=2e-15)
    for R, q in ((np.diag([1.0, -1, -1]), [0, 1, 0, 0]), (np.diag([-1.0, 1, -1]), [0, 0, 1, 0]),
                 (np.diag([-1.0, -1, 1]), [0, 0, 0, 1]), (np.eye(3), [1, 0, 0, 0]),
                 (np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]), [np.sqrt(0.5), 0, 0, np.sqrt(0.5)])):
        np.testing.assert_allclose(to_q(R).ravel(), q, rtol=2.3e-16, atol=0)  # to the last bit
