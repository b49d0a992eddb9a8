"""Mass matrix, CoM and forward dynamics against Pinocchio (a free-flyer model of the same URDF)."""

import numpy as np
import pinocchio as pin
import pytest


N_SAMPLES = 100


def pin_setup(path, model):
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    # our r and xi follow model.joint_names; Pinocchio orders joints depth-first
    iq = np.array([pm.joints[pm.getJointId(n)].idx_q for n in model.joint_names])
    iv = np.array([pm.joints[pm.getJointId(n)].idx_v for n in model.joint_names])
    perm_v = np.r_[3, 4, 5, 0, 1, 2, iv]  # ours (omega, v0, r_dot) from Pinocchio's (v0, omega, dq)
    return pm, pm.createData(), iq, perm_v


def random_state(rng, model):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    p0 = rng.normal(size=3)
    r = rng.uniform(-2, 2, model.n)
    xi = rng.normal(size=model.nv) * 2
    return p0, R, r, xi


def pin_q(pm, iq, p0, R, r):
    q = np.zeros(pm.nq)
    q[:3] = p0
    q[3:7] = pin.Quaternion(R).coeffs()  # (x, y, z, w)
    q[iq] = r
    return q


def relerr(a, b):
    return np.abs(a - b).max() / max(1.0, np.abs(b).max())


def test_models_cover_the_required_features(test_urdf):
    path, model = test_urdf
    d = model.description
    assert model.n >= 3
    assert any(j.type == "fixed" and d.bodies[j.child].mass > 0 for j in d.joints)
    parents = [j.parent for j in d.joints]
    assert len(parents) != len(set(parents)), "no link has two children: not a branching tree"
    assert any(np.abs(b.inertia - np.diag(np.diag(b.inertia))).max() > 0 for b in d.bodies.values())
    assert any(np.linalg.norm(b.com) > 0 for b in d.bodies.values())
    assert any(not np.allclose(j.origin[:3, :3], np.eye(3)) for j in d.joints)


def test_mass_matrix_com_and_dynamics_match_pinocchio(test_urdf):
    path, model = test_urdf
    pm, pd, iq, perm = pin_setup(path, model)
    rng = np.random.default_rng(7)
    assert model.total_mass == pytest.approx(pin.computeTotalMass(pm), rel=1e-14)
    worst = {"M": 0.0, "com": 0.0, "ddq": 0.0}
    for _ in range(N_SAMPLES):
        p0, R, r, xi = random_state(rng, model)
        q = pin_q(pm, iq, p0, R, r)
        Mp = pin.crba(pm, pd, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        worst["M"] = max(worst["M"], relerr(model.mass_matrix(r), Mp[np.ix_(perm, perm)]))
        com_world = pin.centerOfMass(pm, pd, q)
        worst["com"] = max(worst["com"], relerr(p0 + R @ model.com(r), com_world))

        u = rng.uniform(5, 30)
        tau = rng.normal(size=3 + model.n)
        v = np.empty(pm.nv)
        v[perm] = xi
        tau_pin = np.empty(pm.nv)
        tau_pin[perm] = np.r_[tau[:3], 0.0, 0.0, u, tau[3:]]
        a_pin = pin.aba(pm, pd, q, v, tau_pin)
        worst["ddq"] = max(worst["ddq"], relerr(model.forward_dynamics(R, r, xi, u, tau), a_pin[perm]))
    assert worst["M"] < 1e-9 and worst["com"] < 1e-9 and worst["ddq"] < 1e-9, worst


def test_frame_pose_matches_pinocchio(test_urdf):
    path, model = test_urdf
    pm, pd, iq, _ = pin_setup(path, model)
    rng = np.random.default_rng(3)
    for _ in range(20):
        r = rng.uniform(-2, 2, model.n)
        q = pin_q(pm, iq, np.zeros(3), np.eye(3), r)
        pin.framesForwardKinematics(pm, pd, q)
        for name in model.frame_names:
            T = pd.oMf[pm.getFrameId(name, pin.BODY)].homogeneous
            np.testing.assert_allclose(model.frame_pose(name, r), T, atol=1e-12, err_msg=name)


def test_presets_match_pinocchio(hexrotor, quadrotor):
    from importlib.resources import files

    for model, fname in ((hexrotor, "hexrotor_arm.urdf"), (quadrotor, "quadrotor_arm.urdf")):
        path = files("aeromanip.model") / "data" / fname
        pm, pd, iq, perm = pin_setup(path, model)
        rng = np.random.default_rng(1)
        for _ in range(20):
            p0, R, r, xi = random_state(rng, model)
            q = pin_q(pm, iq, p0, R, r)
            v = np.empty(pm.nv)
            v[perm] = xi
            tau = rng.normal(size=3 + model.n)
            tau_pin = np.empty(pm.nv)
            tau_pin[perm] = np.r_[tau[:3], 0.0, 0.0, 12.0, tau[3:]]
            a_pin = pin.aba(pm, pd, q, v, tau_pin)
            assert relerr(model.forward_dynamics(R, r, xi, 12.0, tau), a_pin[perm]) < 1e-9
