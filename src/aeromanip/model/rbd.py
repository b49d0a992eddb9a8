"""Rigid-body algorithms on the lumped tree, as CasADi expressions: kinematics, CoM, CRBA, ABA.

Spatial vectors are angular first, in body coordinates at the body frame origin: the order of
the base twist ``xi = (omega0, v0, r_dot)``. The base is body 0; the child of moving joint k is
body k + 1 (see :class:`aeromanip.model.description.Tree`). References: Featherstone, *Rigid
Body Dynamics Algorithms* (2008): the composite-rigid-body algorithm (CRBA, ch. 6) gives the
mass matrix M_s of (27) and the articulated-body algorithm (ABA, ch. 7) the forward dynamics in
O(n), both for a floating base.

Why ours rather than adam-robotics 0.5: its CasADi backend fails on models with no moving joint,
on prismatic joints and in its frame Jacobians (so its ABA cannot take the base wrench).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from aeromanip.model.description import Joint, Tree


def skew(w):
    """Matrix of the cross product ``w x .``."""
    return ca.vertcat(ca.horzcat(0, -w[2], w[1]), ca.horzcat(w[2], 0, -w[0]), ca.horzcat(-w[1], w[0], 0))


def _axis_rotation(axis, q):
    """Rotation by angle q about a unit axis (Rodrigues)."""
    K = ca.DM(np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]]))
    return ca.DM.eye(3) + ca.sin(q) * K + (1 - ca.cos(q)) * (K @ K)


def joint_transform(joint: Joint, q):
    """(R, p): pose of the child body frame in the parent body frame at joint coordinate q."""
    R0, p0 = ca.DM(joint.origin[:3, :3]), ca.DM(joint.origin[:3, 3])
    if joint.type == "prismatic":
        return R0, p0 + R0 @ ca.DM(joint.axis) * q
    return R0 @ _axis_rotation(joint.axis, q), p0


def motion_subspace(joint: Joint) -> ca.DM:
    """S: the joint's motion axis as a spatial vector in child coordinates."""
    a = np.asarray(joint.axis, float)
    return ca.DM(np.r_[np.zeros(3), a] if joint.type == "prismatic" else np.r_[a, np.zeros(3)])


def plucker(R, p):
    """Motion transform from parent to child coordinates for a child frame (R, p) in the parent."""
    Rt = R.T
    return ca.vertcat(ca.horzcat(Rt, ca.DM.zeros(3, 3)), ca.horzcat(-Rt @ skew(p), Rt))


def _cross_motion(v):
    w, u = skew(v[:3]), skew(v[3:])
    return ca.vertcat(ca.horzcat(w, ca.DM.zeros(3, 3)), ca.horzcat(u, w))


def _cross_force(v):
    return -_cross_motion(v).T


def spatial_inertia(mass: float, com, inertia) -> np.ndarray:
    """6x6 spatial inertia at the body origin from mass (kg), CoM (m) and inertia about the CoM."""
    c = np.asarray(com, float)
    C = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    return np.block([[np.asarray(inertia) + mass * C @ C.T, mass * C], [mass * C.T, mass * np.eye(3)]])


def body_poses(tree: Tree, r) -> list:
    """(R, p) of every body in the base frame."""
    poses = [None] * (tree.n + 1)
    poses[0] = (ca.DM.eye(3), ca.DM.zeros(3))
    for k in tree.order:
        Rp, pp = poses[tree.parents[k]]
        Rj, pj = joint_transform(tree.joints[k], r[k])
        poses[k + 1] = (Rp @ Rj, pp + Rp @ pj)
    return poses


def frame_pose(tree: Tree, name: str, r):
    """4x4 pose of frame ``name`` in the base frame."""
    f = tree.frames[name]
    R, p = body_poses(tree, r)[f.body]
    T = ca.vertcat(ca.horzcat(R, p), ca.DM([[0, 0, 0, 1]]))
    return T @ ca.DM(f.pose)


def center_of_mass(tree: Tree, r):
    """System centre of mass (5) in the base frame, m."""
    total = sum(b.mass for b in tree.bodies)
    acc = ca.DM.zeros(3)
    for b, (R, p) in zip(tree.bodies, body_poses(tree, r)):
        if b.mass > 0:
            acc = acc + b.mass * (p + R @ ca.DM(b.com))
    return acc / total


def _transforms(tree: Tree, r):
    X = []
    for k, j in enumerate(tree.joints):
        X.append(plucker(*joint_transform(j, r[k])))
    return X


def _inertias(tree: Tree) -> list:
    return [ca.DM(spatial_inertia(b.mass, b.com, b.inertia)) for b in tree.bodies]


def mass_matrix(tree: Tree, r):
    """M_s(r) of (27) by the CRBA: (6+n)x(6+n) in the order (omega0, v0, r_dot)."""
    n = tree.n
    X, S = _transforms(tree, r), [motion_subspace(j) for j in tree.joints]
    Ic = _inertias(tree)
    for k in reversed(tree.order):
        p = tree.parents[k]
        Ic[p] = Ic[p] + X[k].T @ Ic[k + 1] @ X[k]
    H = ca.SX.zeros(6 + n, 6 + n)
    H[:6, :6] = Ic[0]
    for k in range(n):
        F = Ic[k + 1] @ S[k]
        H[6 + k, 6 + k] = ca.dot(S[k], F)
        j = k
        while True:
            F = X[j].T @ F
            b = tree.parents[j]
            if b == 0:
                H[:6, 6 + k] = F
                H[6 + k, :6] = F.T
                break
            j = b - 1
            H[6 + j, 6 + k] = H[6 + k, 6 + j] = ca.dot(S[j], F)
    return H


def forward_dynamics(tree: Tree, R, r, xi, wrench, tau_r, gravity: float):
    """d xi/dt by the floating-base ABA, O(n).

    ``R`` base attitude, ``r`` joints, ``xi`` twist, ``wrench`` = (torque, force) on the base at its
    origin in base coordinates, ``tau_r`` joint torques (N m, or N for prismatic joints), gravity
    ``-gravity e_z`` in the world.
    """
    n = tree.n
    X, S, I = _transforms(tree, r), [motion_subspace(j) for j in tree.joints], _inertias(tree)
    v, c = [None] * (n + 1), [None] * n
    v[0] = xi[:6]
    IA = list(I)
    pA = [None] * (n + 1)
    pA[0] = _cross_force(v[0]) @ I[0] @ v[0] - wrench
    for k in tree.order:
        qd = xi[6 + k]
        vj = X[k] @ v[tree.parents[k]] + S[k] * qd
        c[k] = _cross_motion(vj) @ (S[k] * qd)
        v[k + 1] = vj
        pA[k + 1] = _cross_force(vj) @ I[k + 1] @ vj
    U, D, u = [None] * n, [None] * n, [None] * n
    for k in reversed(tree.order):
        Ia, pa = IA[k + 1], pA[k + 1]
        U[k] = Ia @ S[k]
        D[k] = ca.dot(S[k], U[k])
        u[k] = tau_r[k] - ca.dot(S[k], pa)
        Ia = Ia - U[k] @ U[k].T / D[k]
        pa = pa + Ia @ c[k] + U[k] * u[k] / D[k]
        p = tree.parents[k]
        IA[p] = IA[p] + X[k].T @ Ia @ X[k]
        pA[p] = pA[p] + X[k].T @ pa
    # gravity as a fictitious upward acceleration of the base (Featherstone 7.3)
    a_g = ca.vertcat(0, 0, 0, R.T @ ca.DM([0, 0, -gravity]))
    a = [None] * (n + 1)
    a[0] = -ca.solve(IA[0], pA[0])
    rdd = [None] * n
    for k in tree.order:
        ap = X[k] @ a[tree.parents[k]] + c[k]
        rdd[k] = (u[k] - ca.dot(U[k], ap)) / D[k]
        a[k + 1] = ap + S[k] * rdd[k]
    return ca.vertcat(a[0] + a_g, *rdd)
