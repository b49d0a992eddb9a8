"""The CoM change of coordinates (28) and the reduced dynamics (29)-(33) against the full model."""

import casadi as ca
import numpy as np
import pytest
from dense_ref import dense_torque

from aeromanip.dynamics import com


@pytest.fixture
def model(any_model):
    return any_model


def state(rng, model):
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    R *= np.sign(np.linalg.det(R))
    return R, rng.uniform(-2, 2, model.n), rng.normal(size=model.nv)


def split(model, xi_s):
    """xi_s = (omega, v0, r_dot) -> (v0, xi = (omega, r_dot))."""
    return xi_s[3:6], np.r_[xi_s[:3], xi_s[6:]]


def test_S_gives_the_com_velocity(model):
    """v = v0 + S xi (28) is R^T times the world CoM velocity, found by finite differences."""
    rng = np.random.default_rng(0)
    S = com.com_map(model)
    for _ in range(10):
        R, r, xi_s = state(rng, model)
        v0, xi = split(model, xi_s)
        h = 1e-6
        # base-frame CoM velocity: v0 + omega x c(r) + dc/dr r_dot
        c_dot = (model.com(r + h * xi[3:]) - model.com(r - h * xi[3:])) / (2 * h)
        expected = v0 + np.cross(xi[:3], model.com(r)) + c_dot
        np.testing.assert_allclose(v0 + np.array(S(r)) @ xi, expected, atol=1e-8)


def test_lagrangians_agree(model):
    """L_s(q_s, xi_s) = L(p, q, v, xi) of (33)."""
    rng = np.random.default_rng(1)
    S, L = com.com_map(model), com.reduced_lagrangian(model)
    m, g = model.total_mass, model.gravity
    for _ in range(20):
        R, r, xi_s = state(rng, model)
        p0 = rng.normal(size=3)
        v0, xi = split(model, xi_s)
        p = p0 + R @ model.com(r)
        Ls = model.kinetic_energy(r, xi_s) - m * g * p[2]  # T - V with V = m g p_z (docs/ERRATA.md §13)
        v = v0 + np.array(S(r)) @ xi
        assert float(L(p, r, v, xi)) == pytest.approx(Ls, rel=1e-13, abs=1e-13)


def test_momentum_dynamics_32_hold_along_the_full_dynamics(model):
    """d/dt (M(r) xi) from the full forward dynamics equals the right-hand side of (32)."""
    rng = np.random.default_rng(2)
    M, Mdot = com.reduced_mass_matrix(model), com.mass_matrix_rate(model)
    rates = com.momentum_rates(model)
    for _ in range(20):
        R, r, xi_s = state(rng, model)
        u, tau = rng.uniform(5, 30), rng.normal(size=3 + model.n)
        xidot_s = model.forward_dynamics(R, r, xi_s, u, tau)
        _, xi = split(model, xi_s)
        _, xidot = split(model, xidot_s)
        lhs = np.array(M(r)) @ xidot + np.array(Mdot(r, xi)).ravel()
        rhs = np.array(rates(r, xi, u, tau)).ravel()
        np.testing.assert_allclose(lhs, rhs, atol=1e-10 * max(1, np.abs(rhs).max()))


def test_position_dynamics_29(model):
    """m p'' = m a_g + R e3 u: the CoM acceleration from the full dynamics (29)."""
    rng = np.random.default_rng(3)
    S = com.com_map(model)
    r_, xi_ = ca.SX.sym("r", model.n), ca.SX.sym("xi", 3 + model.n)
    Sdot = ca.Function("Sdot", [r_, xi_], [ca.jtimes(S(r_) @ xi_, r_, xi_[3:])])
    for _ in range(10):
        R, r, xi_s = state(rng, model)
        u, tau = rng.uniform(5, 30), rng.normal(size=3 + model.n)
        xidot_s = model.forward_dynamics(R, r, xi_s, u, tau)
        v0, xi = split(model, xi_s)
        v0dot, xidot = split(model, xidot_s)
        v = v0 + np.array(S(r)) @ xi
        vdot = v0dot + np.array(S(r)) @ xidot + np.array(Sdot(r, xi)).ravel()
        # p_dot = R v, so p'' = R (v_dot + omega x v)
        pdd = R @ (vdot + np.cross(xi[:3], v))
        expected = np.array([0, 0, -model.gravity]) + R @ np.array([0, 0, u]) / model.total_mass
        np.testing.assert_allclose(pdd, expected, atol=1e-10)


def test_reduced_lagrangian_gives_the_position_dynamics_29(hexrotor):
    """With v = R^T p_dot, d/dt dL/dp_dot - dL/dp = R e3 u is m p'' = dL/dp + R e3 u, which is (29)
    (checked against the full dynamics above) only if dL/dp = m a_g = (0, 0, -m g)."""
    n = hexrotor.n
    p, r, v, xi = ca.SX.sym("p", 3), ca.SX.sym("r", n), ca.SX.sym("v", 3), ca.SX.sym("xi", 3 + n)
    dL_dp = ca.Function("dLdp", [p, r, v, xi], [ca.gradient(com.reduced_lagrangian(hexrotor)(p, r, v, xi), p)])
    rng = np.random.default_rng(4)
    got = np.array(dL_dp(rng.normal(size=3), rng.normal(size=n), rng.normal(size=3), rng.normal(size=3 + n))).ravel()
    np.testing.assert_allclose(got, [0.0, 0.0, -hexrotor.total_mass * hexrotor.gravity], atol=1e-12)


def test_translational_block_of_Ms_is_mass_times_identity(every_model):
    """M_vv = m I at any r, which com_map and reduced_mass_matrix use instead of a solve."""
    model = every_model
    rng = np.random.default_rng(6)
    for _ in range(5):
        Mvv = model.mass_matrix(rng.uniform(-2, 2, model.n))[3:6, 3:6]
        np.testing.assert_allclose(Mvv, model.total_mass * np.eye(3), rtol=0, atol=1e-14 * model.total_mass)


def test_reduced_torque_equals_the_dense_form_of_53(every_model):
    """The Newton-Euler torque M Z + dM/dt xi - [mu x omega; 1/2 xi^T dM xi] + S^T e3 u against the
    dense reduced mass matrix (31) and its AD derivatives, at random states."""
    model = every_model
    rng = np.random.default_rng(7)
    f = com.reduced_torque(model)
    for _ in range(20):
        r, xi, Z = rng.uniform(-2, 2, model.n), rng.normal(size=3 + model.n), 3 * rng.normal(size=3 + model.n)
        u = rng.uniform(1, 30)
        dense = dense_torque(model, r, xi, Z, u)
        assert np.abs(np.array(f(r, xi, Z, u)).ravel() - dense).max() <= 1e-10 * np.abs(dense).max()


def test_the_com_velocity_pass_equals_S_xi(every_model):
    """rbd.com_velocity, the O(n) pass the laws use, equals the dense S(r) xi of (28)."""
    from aeromanip.model import rbd

    model = every_model
    r, xi = ca.SX.sym("r", model.n), ca.SX.sym("xi", 3 + model.n)
    fast = ca.Function("fast", [r, xi], [rbd.com_velocity(model.description.tree, r, xi)])
    S = com.com_map(model)
    rng = np.random.default_rng(7)
    for _ in range(10):
        rv, xv = rng.uniform(-2, 2, model.n), rng.normal(size=3 + model.n)
        dense = np.array(S(rv)) @ xv
        np.testing.assert_allclose(np.array(fast(rv, xv)).ravel(), dense, rtol=1e-12, atol=1e-13 * (1 + np.abs(dense).max()))
