"""Rigid-body algorithms on the lumped tree, as CasADi expressions: kinematics, CoM, CRBA, ABA, RNEA.

Spatial vectors are angular first, in body coordinates at the body frame origin: the order of
the base twist ``xi = (omega0, v0, r_dot)``. The base is body 0; the child of moving joint k is
body k + 1 (see :class:`aeromanip.model.description.Tree`). References: Featherstone, *Rigid
Body Dynamics Algorithms* (2008): the composite-rigid-body algorithm (CRBA, ch. 6) gives the
mass matrix M_s of (27), the articulated-body algorithm (ABA, ch. 7) the forward dynamics in
O(n) and the recursive Newton-Euler algorithm (RNEA, ch. 5) the inverse dynamics in O(n), all for a
floating base. :func:`com_inverse_dynamics` is the RNEA in the CoM coordinates of §4.1: the
torques of (53) and (24) without the reduced mass matrix (derivation in its docstring);
:func:`com_velocity` the CoM velocity ``S xi`` of (28) without the matrix S.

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


def _to_child(R, p, v):
    """``X v``: a motion vector from parent to child coordinates, for the child frame (R, p) in the
    parent; X = [[R^T, 0], [-R^T skew(p), R^T]] is Featherstone's motion transform."""
    w = v[:3]
    return ca.vertcat(R.T @ w, R.T @ (v[3:] - ca.cross(p, w)))


def _to_parent(R, p, f):
    """``X^T f``: a force vector from child to parent coordinates (X as in :func:`_to_child`)."""
    n, fl = R @ f[:3], R @ f[3:]
    return ca.vertcat(n + ca.cross(p, fl), fl)


def _cross_motion_times(v, m):
    """``v x m`` for motion vectors (Featherstone's crm(v) m)."""
    return ca.vertcat(ca.cross(v[:3], m[:3]), ca.cross(v[:3], m[3:]) + ca.cross(v[3:], m[:3]))


def _cross_force_times(v, f):
    """``v x* f`` for a motion vector v and a force vector f (crf(v) f)."""
    return ca.vertcat(ca.cross(v[:3], f[:3]) + ca.cross(v[3:], f[3:]), ca.cross(v[:3], f[3:]))


def _mirror(A):
    """The symmetric matrix with A's upper triangle: the lower one is never computed (CasADi drops
    the unused entries of a product)."""
    n = A.shape[0]
    return ca.vertcat(*[ca.horzcat(*[A[min(i, j), max(i, j)] for j in range(n)]) for i in range(n)])


def _congruence(R, p, A):
    """``X^T A X`` (X as in :func:`_to_child`) for a symmetric 6x6 A (inertia, child coordinates) to the
    parent: the blocks rotated, then shifted by ``P = skew(p)``; symmetric blocks by their upper triangles."""
    A11, A12, A22 = R @ A[:3, :3] @ R.T, R @ A[:3, 3:] @ R.T, R @ A[3:, 3:] @ R.T
    P = skew(p)
    K = P @ A12.T
    top = _mirror(A11 + K + K.T - P @ A22 @ P)
    return ca.vertcat(ca.horzcat(top, A12 + P @ A22), ca.horzcat(A12.T - A22 @ P, _mirror(A22)))


def _ldl_solve(A, b):
    """``A^{-1} b`` for a symmetric positive definite A by unrolled LDL^T (no pivoting or square
    roots are needed for SPD matrices)."""
    n = A.shape[0]
    # LD[i][k] = L[i][k] D[k] is formed once, and each pivot inverted once: products, not quotients
    L, LD, inv = [[None] * n for _ in range(n)], [[None] * n for _ in range(n)], [None] * n
    for j in range(n):
        inv[j] = 1 / (A[j, j] - sum((L[j][k] * LD[j][k] for k in range(j)), ca.SX(0)))
        for i in range(j + 1, n):
            LD[i][j] = A[i, j] - sum((L[i][k] * LD[j][k] for k in range(j)), ca.SX(0))
            L[i][j] = LD[i][j] * inv[j]
    y = [None] * n
    for i in range(n):
        y[i] = b[i] - sum((L[i][k] * y[k] for k in range(i)), ca.SX(0))
    x = [None] * n
    for i in reversed(range(n)):
        x[i] = y[i] * inv[i] - sum((L[k][i] * x[k] for k in range(i + 1, n)), ca.SX(0))
    return ca.vertcat(*x)


def spatial_inertia(mass: float, com, inertia) -> np.ndarray:
    """6x6 spatial inertia at the body origin from mass (kg), CoM (m) and inertia about the CoM."""
    c = np.asarray(com, float)
    C = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    return np.block([[np.asarray(inertia) + mass * C @ C.T, mass * C], [mass * C.T, mass * np.eye(3)]])


#: entries of a body's inertial parameters, in order (Pinocchio's dynamic parameters): mass (kg),
#: first moment of mass m c about the body origin (kg m), rotational inertia at the origin (kg m^2)
INERTIAL_PARAMETERS = ("m", "hx", "hy", "hz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")


def inertial_parameters(tree: Tree) -> np.ndarray:
    """The 10 inertial parameters (:data:`INERTIAL_PARAMETERS`) of each body of ``tree``, body after
    body: the spatial inertia of a body at its origin is linear in them (:func:`parametric_inertia`)."""
    out = []
    for b in tree.bodies:
        c = np.asarray(b.com, float)
        I = np.asarray(b.inertia, float) + b.mass * (c @ c * np.eye(3) - np.outer(c, c))  # at the origin
        out.append([b.mass, *(b.mass * c), I[0, 0], I[0, 1], I[1, 1], I[0, 2], I[1, 2], I[2, 2]])
    return np.array(out, float).ravel()


def parametric_inertia(pi):
    """6x6 spatial inertia at the body origin from its 10 inertial parameters ``pi`` (SX or numbers,
    :data:`INERTIAL_PARAMETERS`): ``[[I_o, skew(h)], [skew(h)^T, m 1]]``, linear in them."""
    m, h = pi[0], pi[1:4]
    I = ca.vertcat(ca.horzcat(pi[4], pi[5], pi[7]), ca.horzcat(pi[5], pi[6], pi[8]), ca.horzcat(pi[7], pi[8], pi[9]))
    H = skew(h)
    return ca.vertcat(ca.horzcat(I, H), ca.horzcat(H.T, m * ca.DM.eye(3)))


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


def joints_moving(tree: Tree, name: str, axis) -> list[int]:
    """Indices of the joints that move frame ``name``'s origin or the direction ``axis`` (frame
    coordinates) in the base frame: a joint whose column of their Jacobian exceeds 1e-12 (m or
    1 per rad or m) at any of a few random postures. A propeller's spin joint about the axis
    through the frame's origin moves neither."""
    if tree.n == 0:
        return []
    r = ca.SX.sym("r", tree.n)
    T = frame_pose(tree, name, r)
    g = ca.vertcat(T[:3, 3], T[:3, :3] @ ca.DM(np.asarray(axis, float)))
    J = ca.Function("moving", [r], [ca.jacobian(g, r)])
    postures = np.random.default_rng(0).uniform(-np.pi, np.pi, (4, tree.n))
    size = np.max([np.abs(np.array(J(q))).max(axis=0) for q in postures], axis=0)
    return [int(k) for k in np.flatnonzero(size > 1e-12)]


def center_of_mass(tree: Tree, r, params=None):
    """System centre of mass (5) in the base frame, m; of the bodies' inertial parameters
    ``params`` (10 per body, see :func:`inertial_parameters`) if given, else of the tree's."""
    poses = body_poses(tree, r)
    if params is not None:
        mass = [params[10 * k] for k in range(tree.n + 1)]
        acc = sum((mass[k] * p + R @ params[10 * k + 1 : 10 * k + 4] for k, (R, p) in enumerate(poses)), ca.SX.zeros(3))
        return acc / sum(mass, ca.SX(0))
    total = sum(b.mass for b in tree.bodies)
    acc = ca.DM.zeros(3)
    for b, (R, p) in zip(tree.bodies, poses):
        if b.mass > 0:
            acc = acc + b.mass * (p + R @ ca.DM(b.com))
    return acc / total


def _poses(tree: Tree, r) -> list:
    """(R, p) of each moving joint's child in its parent body."""
    return [joint_transform(j, r[k]) for k, j in enumerate(tree.joints)]


def _inertias(tree: Tree, params=None) -> list:
    """Spatial inertias of the bodies: numeric from the tree (CasADi folds their zeros), or from
    ``params``, the bodies' inertial parameters (10 per body, see :func:`inertial_parameters`)."""
    if params is None:
        return [ca.DM(spatial_inertia(b.mass, b.com, b.inertia)) for b in tree.bodies]
    return [parametric_inertia(params[10 * k : 10 * k + 10]) for k in range(tree.n + 1)]


def mass_matrix(tree: Tree, r, params=None):
    """M_s(r) of (27) by the CRBA: (6+n)x(6+n) in the order (omega0, v0, r_dot); ``params`` as in
    :func:`_inertias`."""
    n = tree.n
    X, S = _poses(tree, r), [motion_subspace(j) for j in tree.joints]
    Ic = _inertias(tree, params)
    for k in reversed(tree.order):
        p = tree.parents[k]
        Ic[p] = Ic[p] + _congruence(*X[k], Ic[k + 1])
    H = ca.SX.zeros(6 + n, 6 + n)
    H[:6, :6] = Ic[0]
    for k in range(n):
        F = Ic[k + 1] @ S[k]
        H[6 + k, 6 + k] = ca.dot(S[k], F)
        j = k
        while True:
            F = _to_parent(*X[j], F)
            b = tree.parents[j]
            if b == 0:
                H[:6, 6 + k] = F
                H[6 + k, :6] = F.T
                break
            j = b - 1
            H[6 + j, 6 + k] = H[6 + k, 6 + j] = ca.dot(S[j], F)
    return H


def forward_dynamics(tree: Tree, R, r, xi, wrench, tau_r, gravity: float, params=None):
    """d xi/dt by the floating-base ABA, O(n).

    ``R`` base attitude, ``r`` joints, ``xi`` twist, ``wrench`` = (torque, force) on the base at its
    origin in base coordinates, ``tau_r`` joint torques (N m, or N for prismatic joints), gravity
    ``-gravity e_z`` in the world; the bodies' inertias from ``params`` if given (see :func:`_inertias`).
    """
    n = tree.n
    X, S, I = _poses(tree, r), [motion_subspace(j) for j in tree.joints], _inertias(tree, params)
    v, c = [None] * (n + 1), [None] * n
    v[0] = xi[:6]
    IA = list(I)
    pA = [None] * (n + 1)
    pA[0] = _cross_force_times(v[0], I[0] @ v[0]) - wrench
    for k in tree.order:
        vj = S[k] * xi[6 + k]
        v[k + 1] = _to_child(*X[k], v[tree.parents[k]]) + vj
        c[k] = _cross_motion_times(v[k + 1], vj)
        pA[k + 1] = _cross_force_times(v[k + 1], I[k + 1] @ v[k + 1])
    U, D, u = [None] * n, [None] * n, [None] * n
    for k in reversed(tree.order):
        Ia, pa = IA[k + 1], pA[k + 1]
        U[k] = Ia @ S[k]
        D[k] = ca.dot(S[k], U[k])
        u[k] = tau_r[k] - ca.dot(S[k], pa)
        Ia = _mirror(Ia - U[k] @ U[k].T / D[k])  # not (U / D) U^T: its shared factors cost gcc +50 % at 20 joints
        pa = pa + Ia @ c[k] + U[k] * u[k] / D[k]
        p = tree.parents[k]
        IA[p] = IA[p] + _congruence(*X[k], Ia)
        pA[p] = pA[p] + _to_parent(*X[k], pa)
    # gravity as a fictitious upward acceleration of the base (Featherstone 7.3)
    a_g = ca.vertcat(0, 0, 0, R.T @ ca.DM([0, 0, -gravity]))
    a = [None] * (n + 1)
    a[0] = -_ldl_solve(IA[0], pA[0])
    rdd = [None] * n
    for k in tree.order:
        ap = _to_child(*X[k], a[tree.parents[k]]) + c[k]
        rdd[k] = (u[k] - ca.dot(U[k], ap)) / D[k]
        a[k + 1] = ap + S[k] * rdd[k]
    return ca.vertcat(a[0] + a_g, *rdd)


def _subtree_forces(tree: Tree, poses, v0, a0, rdot, rddot) -> list:
    """RNEA passes: ``F[i]``, the force (body i coordinates, at its origin) that body i and its
    subtree need for base twist v0, base spatial acceleration a0 and joint rates and accelerations."""
    n = tree.n
    S, I = [motion_subspace(j) for j in tree.joints], _inertias(tree)
    v, a, F = [v0] + [None] * n, [a0] + [None] * n, [None] * (n + 1)
    F[0] = I[0] @ a0 + _cross_force_times(v0, I[0] @ v0)
    for k in tree.order:
        p = tree.parents[k]
        vj = S[k] * rdot[k]
        v[k + 1] = _to_child(*poses[k], v[p]) + vj
        a[k + 1] = _to_child(*poses[k], a[p]) + S[k] * rddot[k] + _cross_motion_times(v[k + 1], vj)
        F[k + 1] = I[k + 1] @ a[k + 1] + _cross_force_times(v[k + 1], I[k + 1] @ v[k + 1])
    for k in reversed(tree.order):
        p = tree.parents[k]
        F[p] = F[p] + _to_parent(*poses[k], F[k + 1])
    return F


def inverse_dynamics(tree: Tree, R, r, xi, xidot, gravity: float):
    """Generalized forces ``(wrench, tau_r)`` for which :func:`forward_dynamics` gives ``xidot``, O(n).

    ``wrench`` = (torque N m, force N) on the base at its origin in base coordinates, ``tau_r`` joint
    torques (N m, or N for prismatic joints): ``M_s(r) xidot + h(r, xi) - g(R, r)`` with gravity
    ``-gravity e_z`` in the world, as the fictitious upward acceleration of the base.
    """
    a_g = ca.vertcat(0, 0, 0, R.T @ ca.DM([0, 0, -gravity]))
    poses = _poses(tree, r)
    F = _subtree_forces(tree, poses, xi[:6], xidot[:6] - a_g, xi[6:], xidot[6:])
    return ca.vertcat(F[0], *[ca.dot(motion_subspace(j), F[k + 1]) for k, j in enumerate(tree.joints)])


def com_inverse_dynamics(tree: Tree, r, xi, xidot, force):
    """Torques ``(tau_R, tau_r)`` (N m; N for prismatic joints) for which the vehicle under the
    base force ``force`` (N, base coordinates, at the base origin; the lift is ``e3 u``) and gravity
    has ``d/dt (omega, r_dot) = xidot`` at ``xi = (omega, r_dot)``; O(n).

    This is the right-hand side of (53) and of (24) (without estimates):
    ``M(r) xidot + dM/dt xi - [mu x omega; 1/2 xi^T dM/dr xi] + S^T force``. Derivation: (32) is the
    full dynamics in the coordinates ``(p, R, r)`` with ``v = v0 + S xi`` (28); with ``force`` and
    torques tau it gives ``M xidot = [mu x omega; 1/2 xi^T dM xi] - dM/dt xi + tau - S^T force``,
    and M(r) is positive definite, so the tau above is the only one giving ``xidot``. The full
    inverse dynamics gives the same tau when the base's linear acceleration is the one that goes
    with ``xidot`` and ``force``: the force row of ``M_s a + h - g`` must equal ``force``. That row is
    ``m a_v + f_0`` (the translational block of M_s is m I), so with ``f_0`` the base force of an
    RNEA pass at zero linear base acceleration (fictitious, gravity included), the acceleration is
    ``w = (force - f_0)/m`` and adds ``M_xv w = m S^T w``: for each subtree, the force
    ``(h x w, m_sub w)`` of a pure translation (h its first moment of mass about the body origin,
    m_sub its mass) projected on the joint axis. Gravity and R drop out (a uniform field only moves
    the CoM), and so does v0 (the CoM velocity does not enter (32)): the pass runs at ``v0 = 0``
    with zero gravity.
    """
    n, zero = tree.n, ca.DM.zeros(3)
    poses = _poses(tree, r)
    F = _subtree_forces(tree, poses, ca.vertcat(xi[:3], zero), ca.vertcat(xidot[:3], zero), xi[3:], xidot[3:])
    mass = [b.mass for b in tree.bodies]
    h = [ca.DM(b.mass * np.asarray(b.com, float)) for b in tree.bodies]
    for k in reversed(tree.order):
        p, (R, pos) = tree.parents[k], poses[k]
        mass[p] += mass[k + 1]
        h[p] = h[p] + R @ h[k + 1] + mass[k + 1] * pos
    w = [(force - F[0][3:]) / mass[0]] + [None] * n
    tau_r = [None] * n
    for k in tree.order:
        w[k + 1] = poses[k][0].T @ w[tree.parents[k]]
        shift = ca.vertcat(ca.cross(h[k + 1], w[k + 1]), mass[k + 1] * w[k + 1])
        tau_r[k] = ca.dot(motion_subspace(tree.joints[k]), F[k + 1] + shift)
    return ca.vertcat(F[0][:3] + ca.cross(h[0], w[0]), *tau_r)


def com_velocity(tree: Tree, r, xi):
    """``S(r) xi`` of (28) in O(n): the velocity of the system CoM relative to the base origin's
    (m/s, base coordinates) at ``xi = (omega, r_dot)``, the system's linear momentum at v0 = 0 over
    its mass. Forward pass for the bodies' twists, backward pass summing their momenta to the base."""
    n, zero = tree.n, ca.DM.zeros(3)
    poses, S = _poses(tree, r), [motion_subspace(j) for j in tree.joints]
    v = [ca.vertcat(xi[:3], zero)] + [None] * n
    for k in tree.order:
        v[k + 1] = _to_child(*poses[k], v[tree.parents[k]]) + S[k] * xi[3 + k]
    # linear momentum of body b at its origin: m_b (v_b + omega_b x c_b), in body coordinates
    momentum = [b.mass * (v[i][3:] + ca.cross(v[i][:3], ca.DM(b.com))) for i, b in enumerate(tree.bodies)]
    for k in reversed(tree.order):
        momentum[tree.parents[k]] = momentum[tree.parents[k]] + poses[k][0] @ momentum[k + 1]
    return momentum[0] / sum(b.mass for b in tree.bodies)
