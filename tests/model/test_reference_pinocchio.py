"""Mass matrix, CoM and forward dynamics against Pinocchio (a free-flyer model of the same URDF)."""

import numpy as np
import pinocchio as pin
import pytest
from pin_ref import PinRef


N_SAMPLES = 100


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
    ref = PinRef.from_file(path, model)
    rng = np.random.default_rng(7)
    assert model.total_mass == pytest.approx(pin.computeTotalMass(ref.pm), rel=1e-14)
    worst = {"M": 0.0, "com": 0.0, "ddq": 0.0}
    for _ in range(N_SAMPLES):
        p0, R, r, xi = random_state(rng, model)
        q = ref.q(p0, R, r)
        worst["M"] = max(worst["M"], relerr(model.mass_matrix(r), ref.mass_matrix(q)))
        com_world = pin.centerOfMass(ref.pm, ref.pd, q)
        worst["com"] = max(worst["com"], relerr(p0 + R @ model.com(r), com_world))

        u = rng.uniform(5, 30)
        tau = rng.normal(size=3 + model.n)
        worst["ddq"] = max(worst["ddq"], relerr(model.forward_dynamics(R, r, xi, u, tau), ref.forward_dynamics(q, xi, u, tau)))
    assert worst["M"] < 1e-9 and worst["com"] < 1e-9 and worst["ddq"] < 1e-9, worst


def test_frame_pose_matches_pinocchio(test_urdf):
    path, model = test_urdf
    ref = PinRef.from_file(path, model)
    rng = np.random.default_rng(3)
    for _ in range(20):
        r = rng.uniform(-2, 2, model.n)
        pin.framesForwardKinematics(ref.pm, ref.pd, ref.q(np.zeros(3), np.eye(3), r))
        for name in model.frame_names:
            T = ref.pd.oMf[ref.pm.getFrameId(name, pin.BODY)].homogeneous
            np.testing.assert_allclose(model.frame_pose(name, r), T, atol=1e-12, err_msg=name)


def test_presets_match_pinocchio(hexrotor, quadrotor):
    from importlib.resources import files

    for model, fname in ((hexrotor, "hexrotor_arm.urdf"), (quadrotor, "quadrotor_arm.urdf")):
        path = files("aeromanip.model") / "data" / fname
        ref = PinRef.from_file(path, model)
        rng = np.random.default_rng(1)
        for _ in range(20):
            p0, R, r, xi = random_state(rng, model)
            tau = rng.normal(size=3 + model.n)
            expected = ref.forward_dynamics(ref.q(p0, R, r), xi, 12.0, tau)
            assert relerr(model.forward_dynamics(R, r, xi, 12.0, tau), expected) < 1e-9
