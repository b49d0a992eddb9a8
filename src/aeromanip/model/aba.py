"""Floating-base articulated-body algorithm (Featherstone), O(n), as CasADi expressions.

Why ours: adam-robotics 0.5 has an ABA, but with CasADi its frame Jacobians (and so its external
wrenches, which the base lift and torque need) fail; solving with the CRBA mass matrix instead
costs O(n^3). Spatial vectors are angular first, in body coordinates at the body frame origin,
the same order as the base twist xi = (omega0, v0, r_dot).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from aeromanip.model.description import ModelDescription


def _skew(w):
    return ca.vertcat(ca.horzcat(0, -w[2], w[1]), ca.horzcat(w[2], 0, -w[0]), ca.horzcat(-w[1], w[0], 0))


def _rotation(axis, q):
    """Rotation by angle q about a unit axis (Rodrigues)."""
    K = ca.DM(np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]]))
    return ca.DM.eye(3) + ca.sin(q) * K + (1 - ca.cos(q)) * (K @ K)


def _plucker(R, p):
    """Motion transform from parent to child coordinates for a child frame (R, p) in the parent."""
    Rt = R.T
    return ca.vertcat(ca.horzcat(Rt, ca.DM.zeros(3, 3)), ca.horzcat(-Rt @ _skew(p), Rt))


def _cross_motion(v):
    w, u = _skew(v[:3]), _skew(v[3:])
    return ca.vertcat(ca.horzcat(w, ca.DM.zeros(3, 3)), ca.horzcat(u, w))


def _cross_force(v):
    return -_cross_motion(v).T


def spatial_inertia(mass: float, com, inertia) -> np.ndarray:
    """6x6 spatial inertia at the body origin from mass (kg), CoM (m) and inertia about the CoM."""
    c = np.asarray(com, float)
    C = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    return np.block([[np.asarray(inertia) + mass * C @ C.T, mass * C], [mass * C.T, mass * np.eye(3)]])


def forward_dynamics(desc: ModelDescription, joint_order: list[str], R, r, xi, wrench, tau_r, gravity: float):
    """d xi/dt for base attitude R, joints r, twist xi, base wrench (torque, force; base frame) and
    joint torques tau_r, under gravity -gravity e_z (world)."""
    index = {name: i for i, name in enumerate(joint_order)}
    children: dict[str, list] = {}
    for j in desc.joints:
        children.setdefault(j.parent, []).append(j)
    order = []  # joints, parents before children
    stack = list(reversed(children.get(desc.base, [])))
    while stack:
        j = stack.pop()
        order.append(j)
        stack.extend(reversed(children.get(j.child, [])))

    I = {name: ca.DM(spatial_inertia(b.mass, b.com, b.inertia)) for name, b in desc.bodies.items()}
    base = desc.base
    v = {base: xi[:6]}
    a_g = {base: ca.vertcat(0, 0, 0, R.T @ ca.DM([0, 0, -gravity]))}
    X, S, c = {}, {}, {}
    IA = {base: I[base]}
    pA = {base: _cross_force(v[base]) @ I[base] @ v[base] - I[base] @ a_g[base] - wrench}
    for j in order:
        Rj = ca.DM(j.origin[:3, :3])
        if j.type != "fixed":
            q, qd = r[index[j.name]], xi[6 + index[j.name]]
            Rj = Rj @ _rotation(j.axis, q)
            S[j.name] = ca.DM(np.r_[j.axis, np.zeros(3)])
        X[j.name] = _plucker(Rj, ca.DM(j.origin[:3, 3]))
        vj = X[j.name] @ v[j.parent]
        if j.type != "fixed":
            vj = vj + S[j.name] * qd
            c[j.name] = _cross_motion(vj) @ (S[j.name] * qd)
        v[j.child] = vj
        a_g[j.child] = X[j.name] @ a_g[j.parent]
        Ij = I[j.child]
        IA[j.child] = Ij
        pA[j.child] = _cross_force(vj) @ Ij @ vj - Ij @ a_g[j.child]

    U, D, u = {}, {}, {}
    for j in reversed(order):
        Ia, pa = IA[j.child], pA[j.child]
        if j.type != "fixed":
            U[j.name] = Ia @ S[j.name]
            D[j.name] = ca.dot(S[j.name], U[j.name])
            u[j.name] = tau_r[index[j.name]] - ca.dot(S[j.name], pa)
            Ia = Ia - U[j.name] @ U[j.name].T / D[j.name]
            pa = pa + Ia @ c[j.name] + U[j.name] * u[j.name] / D[j.name]
        IA[j.parent] = IA[j.parent] + X[j.name].T @ Ia @ X[j.name]
        pA[j.parent] = pA[j.parent] + X[j.name].T @ pa

    a = {base: -ca.solve(IA[base], pA[base])}
    rdd = [None] * len(joint_order)
    for j in order:
        ap = X[j.name] @ a[j.parent]
        if j.type != "fixed":
            ap = ap + c[j.name]
            qdd = (u[j.name] - ca.dot(U[j.name], ap)) / D[j.name]
            rdd[index[j.name]] = qdd
            ap = ap + S[j.name] * qdd
        a[j.child] = ap
    return ca.vertcat(a[base], *rdd)
