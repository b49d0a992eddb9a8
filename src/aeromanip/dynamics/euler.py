"""Standard-coordinate dynamics with XYZ Euler angles (paper §3, eqs. 2-10, docs/ERRATA.md §4-5).

Coordinates ``q_s = (p0, eta, r)`` with ``eta = (alpha, beta, gamma)`` and
``R(eta) = Rx(alpha) Ry(beta) Rz(gamma)`` (10). The standard mass matrix of (2) is
``Gamma^T M_s Gamma`` with ``xi_s = Gamma(q_s) q_s_dot``; after the CoM change (4)-(5),
(6) ``m p'' = m a_g + R e3 u`` and (7) ``M(q) q'' + C q' + N = B(q) tau - S(q)^T R e3 u`` with
world-frame ``S`` (docs/ERRATA.md §5). ``C q' + N`` comes from the Lagrangian of ``M(q)`` by AD.
"""

from __future__ import annotations

from functools import cache

import casadi as ca

from aeromanip.lie import vee
from aeromanip.model import Model


def rot_x(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))


def rot_y(b):
    c, s = ca.cos(b), ca.sin(b)
    return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))


def rot_z(g):
    c, s = ca.cos(g), ca.sin(g)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def rot_xyz(eta):
    """R(eta) = Rx(alpha) Ry(beta) Rz(gamma) (10)."""
    return rot_x(eta[0]) @ rot_y(eta[1]) @ rot_z(eta[2])


def _euler_rate_fn() -> ca.Function:
    eta, eta_dot = ca.SX.sym("eta", 3), ca.SX.sym("eta_dot", 3)
    R = rot_xyz(eta)
    omega = vee(R.T @ ca.reshape(ca.jtimes(ca.vec(R), eta, eta_dot), 3, 3))
    return ca.Function("T", [eta], [ca.substitute(ca.jacobian(omega, eta_dot), eta_dot, ca.DM.zeros(3))])


_EULER_RATE = _euler_rate_fn()


def euler_rate_map(eta):
    """T(eta) with base angular velocity ``omega = T(eta) eta_dot`` in base coordinates (AD)."""
    return _EULER_RATE(eta)


def tilt_angles(z):
    """(alpha, beta) of the XYZ angles (10) of any R with ``R e3 = z`` (the base z axis in the world,
    a unit vector), beta in [-pi/2, pi/2]: they depend on R's third column alone."""
    return ca.atan2(-z[1], z[2]), ca.asin(ca.fmin(ca.fmax(z[0], -1), 1))


def euler_angles(R):
    """XYZ angles (alpha, beta, gamma) of R (10), with beta in [-pi/2, pi/2]."""
    return ca.vertcat(*tilt_angles(R[:, 2]), ca.atan2(-R[0, 1], R[0, 0]))


def _velocity_map(model: Model, eta):
    """Gamma with xi_s = Gamma q_s_dot, rows in xi_s order (omega, v0, r_dot), columns (p0, eta, r)."""
    n = model.n
    R, T = rot_xyz(eta), euler_rate_map(eta)
    G = ca.SX.zeros(model.nv, model.nv)
    G[0:3, 3:6] = T
    G[3:6, 0:3] = R.T
    G[6:, 6:] = ca.SX.eye(n)
    return G


@cache
def standard_mass_matrix(model: Model) -> ca.Function:
    """M_s(q_s) of (2) in q_s = (p0, eta, r) order; it depends on (eta, r) only."""
    eta, r = ca.SX.sym("eta", 3), ca.SX.sym("r", model.n)
    G = _velocity_map(model, eta)
    return ca.Function("Ms_std", [eta, r], [G.T @ model.f_mass_matrix(r) @ G], ["eta", "r"], ["Ms"])


@cache
def reduced_form(model: Model) -> ca.Function:
    """Terms of (6)-(9) at (q, q_dot), q = (eta, r): S(q) (world frame), M(q), C q'+N, B(q).

    ``S = M_pp^{-1} [M_p_eta, M_pr]`` (4); ``M = M_qq - S^T M_pp S`` (8)-(9);
    ``C q' + N = dM/dt q' - 1/2 d(q'^T M q')/dq`` (gravity acts on the CoM only, so N = 0);
    ``B = blockdiag(T^T, I)`` maps (tau_R, tau_r) to generalized forces on (eta, r).
    """
    n = model.n
    q, qd = ca.SX.sym("q", 3 + n), ca.SX.sym("qd", 3 + n)
    Ms = standard_mass_matrix(model)(q[:3], q[3:])
    Mpp, Mpq, Mqq = Ms[:3, :3], Ms[:3, 3:], Ms[3:, 3:]
    S = ca.solve(Mpp, Mpq)
    M = Mqq - Mpq.T @ S
    h = ca.jtimes(M @ qd, q, qd) - ca.gradient(0.5 * ca.bilin(M, qd, qd), q)
    B = ca.diagcat(euler_rate_map(q[:3]).T, ca.SX.eye(n))
    return ca.Function("reduced_form", [q, qd], [S, M, h, B], ["q", "qd"], ["S", "M", "h", "B"])
