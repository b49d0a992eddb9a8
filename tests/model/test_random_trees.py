"""Random kinematic trees (branching, fixed joints anywhere, tilted axes, rotated inertias):
forward dynamics and mass matrix against Pinocchio, which builds its own model from the same text."""

import numpy as np
import pinocchio as pin
import pytest

from aeromanip.model.description import describe_urdf
from aeromanip.model.model import Model


def random_urdf(rng, n_links: int) -> str:
    def inertial():
        m = rng.uniform(0.05, 1.0)
        d = rng.uniform(0.5, 1.5, 3) * 1e-3
        d[2] = min(d[2], d[0] + d[1] - 1e-5)  # triangle inequality
        com = " ".join(f"{v:.4f}" for v in rng.uniform(-0.1, 0.1, 3))
        rpy = " ".join(f"{v:.4f}" for v in rng.uniform(-1, 1, 3))
        return (f'<inertial><origin xyz="{com}" rpy="{rpy}"/><mass value="{m:.4f}"/>'
                f'<inertia ixx="{d[0]:.6g}" ixy="0" ixz="0" iyy="{d[1]:.6g}" iyz="0" izz="{d[2]:.6g}"/></inertial>')

    links = [f'<link name="l0">{inertial()}</link>']
    joints = []
    for i in range(1, n_links):
        parent = int(rng.integers(0, i))
        fixed = rng.uniform() < 0.25
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        xyz = " ".join(f"{v:.4f}" for v in rng.uniform(-0.2, 0.2, 3))
        rpy = " ".join(f"{v:.4f}" for v in rng.uniform(-1.5, 1.5, 3))
        links.append(f'<link name="l{i}">{inertial()}</link>')
        kind = "fixed" if fixed else "revolute"
        body = f'<parent link="l{parent}"/><child link="l{i}"/><origin xyz="{xyz}" rpy="{rpy}"/>'
        if not fixed:
            body += f'<axis xyz="{axis[0]:.5f} {axis[1]:.5f} {axis[2]:.5f}"/><limit lower="-3" upper="3" effort="1" velocity="1"/>'
        joints.append(f'<joint name="j{i}" type="{kind}">{body}</joint>')
    return '<?xml version="1.0"?><robot name="random">' + "".join(links + joints) + "</robot>"


@pytest.mark.parametrize("seed", range(6))
def test_random_tree_matches_pinocchio(seed):
    rng = np.random.default_rng(100 + seed)
    text = random_urdf(rng, int(rng.integers(3, 9)))
    model = Model(describe_urdf(text, f"random{seed}"))
    if model.n == 0:
        pytest.skip("all joints fixed")  # nothing to compare beyond a rigid body
    pm = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    pd = pm.createData()
    iq = np.array([pm.joints[pm.getJointId(n)].idx_q for n in model.joint_names])
    iv = np.array([pm.joints[pm.getJointId(n)].idx_v for n in model.joint_names])
    perm = np.r_[3, 4, 5, 0, 1, 2, iv]
    for _ in range(10):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        q = np.zeros(pm.nq)
        q[:3] = rng.normal(size=3)
        q[3:7] = quat
        r = rng.uniform(-2, 2, model.n)
        q[iq] = r
        R = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()
        xi = rng.normal(size=model.nv)
        u, tau = rng.uniform(1, 30), rng.normal(size=3 + model.n)
        v = np.empty(pm.nv)
        v[perm] = xi
        tp = np.empty(pm.nv)
        tp[perm] = np.r_[tau[:3], 0, 0, u, tau[3:]]
        a = pin.aba(pm, pd, q, v, tp)[perm]
        got = model.forward_dynamics(R, r, xi, u, tau)
        assert np.abs(got - a).max() <= 1e-9 * max(1.0, np.abs(a).max())
        M = pin.crba(pm, pd, q)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(model.mass_matrix(r), M[np.ix_(perm, perm)], atol=1e-12)
