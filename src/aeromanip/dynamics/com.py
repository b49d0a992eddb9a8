"""Centre-of-mass change of coordinates and reduced dynamics (paper §4.1, eqs. 28-33).

With ``xi_s = (omega, v0, r_dot)`` and ``xi = (omega, r_dot)``, the CoM velocity in base
coordinates is ``v = v0 + S(r) xi`` (28); the reduced mass matrix ``M(r)`` (31) is the Schur
complement of the translational block of ``M_s`` (27), and the momenta ``(mu, nu) = M(r) xi``
evolve by (32). ``1/2 xi^T dM xi`` and ``dM/dt xi`` are taken by CasADi AD. The translational
block of ``M_s`` is ``m I`` (m the total mass), so ``M_vv^{-1}`` is a division by m.

The laws' torques use :func:`reduced_torque`, the same right-hand side by recursive Newton-Euler
passes in O(n); M(r), its derivatives and :func:`momentum_rates` are the dense forms it is
tested against (and the momentum observer's).
"""

from __future__ import annotations

from functools import cache

import casadi as ca

from aeromanip.model import Model, rbd


def _blocks(model: Model, r):
    """Split M_s(r) into the coupling of v0 with xi = (omega, r_dot) and the xi block."""
    Ms = model.f_mass_matrix(r)
    rot = list(range(3)) + list(range(6, model.nv))
    return Ms[3:6, rot], Ms[rot, rot]


@cache
def com_map(model: Model) -> ca.Function:
    """S(r) of (28), 3x(3+n): ``v = v0 + S(r) (omega, r_dot)``, all in base coordinates."""
    r = ca.SX.sym("r", model.n)
    Mvx, _ = _blocks(model, r)
    return ca.Function("S", [r], [Mvx / model.total_mass], ["r"], ["S"])


@cache
def reduced_mass_matrix(model: Model) -> ca.Function:
    """M(r) of (31): ``M_xx - M_xv M_vv^{-1} M_vx`` with ``M_vv = m I``, (3+n)x(3+n), in (omega, r_dot) order."""
    r = ca.SX.sym("r", model.n)
    Mvx, Mxx = _blocks(model, r)
    return ca.Function("M", [r], [Mxx - Mvx.T @ Mvx / model.total_mass], ["r"], ["M"])


@cache
def momentum_rates(model: Model) -> ca.Function:
    """Right-hand side of (32): ``d/dt (mu, nu)`` for (r, xi, u, tau), xi = (omega, r_dot).

    ``d mu/dt = mu x omega + tau_R - (S^T e3 u)_omega``;
    ``d nu/dt = 1/2 xi^T dM/dr xi + tau_r - (S^T e3 u)_r``.
    """
    n = model.n
    r, xi = ca.SX.sym("r", n), ca.SX.sym("xi", 3 + n)
    u, tau = ca.SX.sym("u"), ca.SX.sym("tau", 3 + n)
    M = reduced_mass_matrix(model)(r)
    S = com_map(model)(r)
    mu = (M @ xi)[:3]
    dL_dr = ca.gradient(0.5 * ca.bilin(M, xi, xi), r)
    rhs = ca.vertcat(ca.cross(mu, xi[:3]), dL_dr) + tau - S.T @ ca.DM([0, 0, 1]) * u
    return ca.Function("momentum_rates", [r, xi, u, tau], [rhs], ["r", "xi", "u", "tau"], ["dmomentum"])


@cache
def mass_matrix_rate(model: Model) -> ca.Function:
    """``dM/dt xi`` for (r, xi): the derivative of M(r) along r_dot, applied to xi (AD)."""
    n = model.n
    r, xi = ca.SX.sym("r", n), ca.SX.sym("xi", 3 + n)
    Mxi = reduced_mass_matrix(model)(r) @ xi
    return ca.Function("Mdot_xi", [r, xi], [ca.jtimes(Mxi, r, xi[3:])], ["r", "xi"], ["Mdot_xi"])


@cache
def reduced_torque(model: Model) -> ca.Function:
    """``tau = M(r) xi_dot + dM/dt xi - [mu x omega; 1/2 xi^T dM/dr xi] + S^T e3 u`` for
    (r, xi, xi_dot, u): the torques (N m) under which (32) gives ``d xi/dt = xi_dot`` with lift u (N).

    The torque of (53) (and of (24) in base coordinates) before estimates; O(n) by
    :func:`aeromanip.model.rbd.com_inverse_dynamics`.
    """
    n = model.n
    r, xi, xidot, u = ca.SX.sym("r", n), ca.SX.sym("xi", 3 + n), ca.SX.sym("xi_dot", 3 + n), ca.SX.sym("u")
    tau = rbd.com_inverse_dynamics(model.description.tree, r, xi, xidot, ca.vertcat(0, 0, u))
    return ca.Function("reduced_torque", [r, xi, xidot, u], [tau], ["r", "xi", "xi_dot", "u"], ["tau"])


@cache
def reduced_lagrangian(model: Model) -> ca.Function:
    """L of (33): ``1/2 m v^T v + 1/2 xi^T M(r) xi + m a_g^T p`` for (p, r, v, xi), J.

    The potential enters with the sign of T - V (docs/ERRATA.md §13; the print has -m a_g^T p).
    """
    n = model.n
    p, r, v, xi = ca.SX.sym("p", 3), ca.SX.sym("r", n), ca.SX.sym("v", 3), ca.SX.sym("xi", 3 + n)
    m = model.total_mass
    L = 0.5 * m * ca.dot(v, v) + 0.5 * ca.bilin(reduced_mass_matrix(model)(r), xi, xi) - m * model.gravity * p[2]
    return ca.Function("L", [p, r, v, xi], [L], ["p", "r", "v", "xi"], ["L"])
