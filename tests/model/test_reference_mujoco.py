"""Free-flight accelerations and a 2 s free-flight simulation against MuJoCo (same URDF)."""

import mujoco
import numpy as np

from aeromanip.sim.plant import StateLayout, simulate_plant
from mujoco_ref import mj_setup, set_state


def test_free_flight_accelerations_match_mujoco(test_urdf):
    path, model = test_urdf
    m, d, jq, jv = mj_setup(path, model)
    rng = np.random.default_rng(11)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        d.qpos[3:7] = q
        mujoco.mj_kinematics(m, d)
        R = d.xmat[1].reshape(3, 3).copy()
        p0, r, xi = rng.normal(size=3), rng.uniform(-2, 2, model.n), rng.normal(size=model.nv)
        u, tau = rng.uniform(5, 30), rng.normal(size=3 + model.n)
        set_state(m, d, jq, jv, p0, R, r, xi)
        d.qfrc_applied[:] = 0
        d.qfrc_applied[:3] = R @ np.array([0, 0, u])  # lift at the base origin, world frame
        d.qfrc_applied[3:6] = tau[:3]
        d.qfrc_applied[jv] = tau[3:]
        mujoco.mj_forward(m, d)
        a_world, alpha, rdd = d.qacc[:3], d.qacc[3:6], d.qacc[jv]
        v0 = xi[3:6]
        # d/dt (R^T v_world) = R^T a_world - omega x v0
        expected = np.r_[alpha, R.T @ a_world - np.cross(xi[:3], v0), rdd]
        got = model.forward_dynamics(R, r, xi, u, tau)
        assert np.abs(got - expected).max() < 1e-9 * max(1.0, np.abs(expected).max())


def test_two_second_free_flight_matches_mujoco(test_urdf):
    path, model = test_urdf
    dt, steps = 1e-3, 2000
    m, d, jq, jv = mj_setup(path, model, dt)
    rng = np.random.default_rng(5)
    L = StateLayout(model.n)
    R0 = np.eye(3)
    p0, r0 = np.array([0.1, -0.2, 1.0]), rng.uniform(-1, 1, model.n)
    xi0 = np.r_[0.5, -0.3, 0.8, 0.2, 0.1, -0.4, rng.uniform(-1, 1, model.n)]
    # Free flight: gravity only, no lift or torques; the arms swing from their initial rates.
    u = 0.0
    tau = np.zeros(3 + model.n)
    xs = simulate_plant(model, L.join(p0, R0, r0, xi0), np.tile(np.r_[u, tau], (steps, 1)), dt)

    set_state(m, d, jq, jv, p0, R0, r0, xi0)
    d.qfrc_applied[:] = 0
    d.qfrc_applied[3:6] = tau[:3]
    d.qfrc_applied[jv] = tau[3:]
    for _ in range(steps):
        mujoco.mj_step(m, d)
    p_end, R_end, r_end, _ = L.split(xs[-1])
    mujoco.mj_kinematics(m, d)
    assert np.abs(p_end - d.qpos[:3]).max() < 1e-6
    assert np.abs(R_end - d.xmat[1].reshape(3, 3)).max() < 1e-6
    assert np.abs(r_end - d.qpos[jq]).max() < 1e-6
