"""The standard-coordinate form of §3 with XYZ Euler angles (2), (6)-(10) against the full model."""

import casadi as ca
import numpy as np
import pytest

from aeromanip.dynamics import com, euler

_e = ca.SX.sym("eta", 3)
R_of = ca.Function("R", [_e], [euler.rot_xyz(_e)])
T_of = ca.Function("T", [_e], [euler.euler_rate_map(_e)])
_ed = ca.SX.sym("eta_dot", 3)
Tdot_of = ca.Function("Tdot", [_e, _ed], [ca.reshape(ca.jtimes(ca.vec(euler.euler_rate_map(_e)), _e, _ed), 3, 3)])
_R = ca.SX.sym("R", 3, 3)
eta_of = ca.Function("eta", [_R], [euler.euler_angles(_R)])


def test_rotation_10_is_x_then_y_then_z_and_angles_invert_it():
    rng = np.random.default_rng(0)
    for _ in range(20):
        a, b, g = rng.uniform(-1.5, 1.5, 3)
        Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
        Ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
        Rz = np.array([[np.cos(g), -np.sin(g), 0], [np.sin(g), np.cos(g), 0], [0, 0, 1]])
        R = np.array(R_of([a, b, g]))
        np.testing.assert_allclose(R, Rx @ Ry @ Rz, atol=1e-15)
        # b(alpha, beta, u)/u = R e3 of §3.2
        np.testing.assert_allclose(R[:, 2], [np.sin(b), -np.cos(b) * np.sin(a), np.cos(a) * np.cos(b)], atol=1e-15)
        np.testing.assert_allclose(np.array(eta_of(R)).ravel(), [a, b, g], atol=1e-12)


def test_euler_rate_map_by_finite_differences():
    rng = np.random.default_rng(1)
    for _ in range(10):
        eta, eta_dot = rng.uniform(-1.4, 1.4, 3), rng.normal(size=3)
        h = 1e-6
        Rdot = (np.array(R_of(eta + h * eta_dot)) - np.array(R_of(eta - h * eta_dot))) / (2 * h)
        W = np.array(R_of(eta)).T @ Rdot
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(np.array(T_of(eta)) @ eta_dot, omega, atol=1e-8)


@pytest.fixture(params=["hexrotor", "quadrotor"])
def model(request):
    return request.getfixturevalue(request.param)


def test_reduced_equations_6_7_hold_along_the_full_dynamics(model):
    """With q'' from the full forward dynamics: M q'' + C q' + N = B tau - S^T R e3 u (7), and (6)."""
    rng = np.random.default_rng(2)
    n = model.n
    form = euler.reduced_form(model)
    Ms_std = euler.standard_mass_matrix(model)
    for _ in range(20):
        eta = rng.uniform(-1.3, 1.3, 3)
        r = rng.uniform(-2, 2, n)
        q = np.r_[eta, r]
        p0_dot, qd = rng.normal(size=3), rng.normal(size=3 + n)
        R, T = np.array(R_of(eta)), np.array(T_of(eta))
        xi_s = np.r_[T @ qd[:3], R.T @ p0_dot, qd[3:]]
        u, tau = rng.uniform(5, 30), rng.normal(size=3 + n)
        xidot_s = model.forward_dynamics(R, r, xi_s, u, tau)
        # eta'' from omega' = T eta'' + T' eta'
        Tdot = np.array(Tdot_of(eta, qd[:3]))
        eta_dd = np.linalg.solve(T, xidot_s[:3] - Tdot @ qd[:3])
        qdd = np.r_[eta_dd, xidot_s[6:]]
        S, M, hq, B = (np.array(v) for v in form(q, qd))
        b = R @ np.array([0, 0, u])
        residual = M @ qdd + hq.ravel() - (B @ tau + -S.T @ b)
        assert np.abs(residual).max() < 1e-10 * max(1, np.abs(B @ tau).max())
        # kinetic energy is the same in both coordinate sets
        qs_dot = np.r_[p0_dot, qd]
        assert 0.5 * qs_dot @ np.array(Ms_std(eta, r)) @ qs_dot == pytest.approx(model.kinetic_energy(r, xi_s), rel=1e-12)
        # M_pp = m I (§3)
        np.testing.assert_allclose(np.array(Ms_std(eta, r))[:3, :3], model.total_mass * np.eye(3), atol=1e-13)


def test_torque_24_by_newton_euler_equals_the_dense_form(every_model):
    """B^{-1}(M q'' + C q' + N + S^T b) of (24) from the dense form equals the Newton-Euler torque
    at omega = T eta', omega' = T eta'' + T' eta' (what the Euler law computes)."""
    model = every_model
    n = model.n
    rng = np.random.default_rng(3)
    form, torque = euler.reduced_form(model), com.reduced_torque(model)
    for _ in range(20):
        q, qd, qdd = np.r_[rng.uniform(-1.3, 1.3, 3), rng.uniform(-2, 2, n)], rng.normal(size=3 + n), rng.normal(size=3 + n)
        u = rng.uniform(1, 30)
        S, M, h, B = (np.array(v) for v in form(q, qd))
        b = np.array(R_of(q[:3])) @ np.array([0, 0, u])
        dense = np.linalg.solve(B, M @ qdd + h.ravel() + S.T @ b)
        T, Tdot = np.array(T_of(q[:3])), np.array(Tdot_of(q[:3], qd[:3]))
        xi, xidot = np.r_[T @ qd[:3], qd[3:]], np.r_[T @ qdd[:3] + Tdot @ qd[:3], qdd[3:]]
        fast = np.array(torque(q[3:], xi, xidot, u)).ravel()
        assert np.abs(fast - dense).max() <= 1e-10 * np.abs(dense).max()
