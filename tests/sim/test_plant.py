"""Plant integrator: stays on SO(3), conserves energy and momentum, converges at 4th order."""

import numpy as np
import pytest

from aeromanip.model.presets import hexrotor_arm
from aeromanip.sim.plant import StateLayout, simulate_plant


def total_energy(model, L, x):
    p0, R, r, xi = L.split(x)
    return model.kinetic_energy(r, xi) + model.total_mass * model.gravity * (p0 + R @ model.com(r))[2]


def swinging_state(model):
    L = StateLayout(model.n)
    return L, L.join([0, 0, 1.0], np.eye(3), [0.6, -0.4], np.r_[0.3, -0.5, 0.8, 0.2, 0.0, 0.4, 2.0, -3.0])


def test_energy_drift_below_1e8_over_10s(hexrotor):
    """Free flight with the arm swinging, 10 s at dt = 1 ms, no inputs: energy is conserved.

    Drift is measured relative to the kinetic energy, the part the integrator moves around.
    """
    L, x0 = swinging_state(hexrotor)
    xs = simulate_plant(hexrotor, x0, np.zeros((10000, 4 + hexrotor.n)), 1e-3)
    E = np.array([total_energy(hexrotor, L, x) for x in xs[::100]])
    _, _, r, xi = L.split(x0)
    scale = hexrotor.kinetic_energy(r, xi)
    assert np.abs(E - E[0]).max() / scale < 1e-8
    for x in xs[::1000]:
        R = L.split(x)[1]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-13)


def test_momentum_conserved_without_gravity():
    model = hexrotor_arm(gravity=0.0)
    L, x0 = swinging_state(model)
    xs = simulate_plant(model, x0, np.zeros((3000, 4 + model.n)), 1e-3)

    def momenta(x):
        p0, R, r, xi = L.split(x)
        h = model.mass_matrix(r) @ xi  # body-fixed (angular about the base origin, linear)
        lin = R @ h[3:6]
        return np.r_[lin, R @ h[0:3] + np.cross(p0, lin)]

    h0 = momenta(xs[0])
    assert np.linalg.norm(h0[3:]) > 0.05
    for x in xs[::300]:
        np.testing.assert_allclose(momenta(x), h0, atol=1e-11)


def test_fourth_order_convergence(hexrotor):
    L, x0 = swinging_state(hexrotor)
    w = np.r_[20.0, 0.01, -0.02, 0.005, 0.05, -0.03]

    def final(dt):
        return simulate_plant(hexrotor, x0, np.tile(w, (int(round(1.0 / dt)), 1)), dt)[-1]

    ref = final(1e-3 / 8)
    e1, e2 = (np.abs(final(dt) - ref).max() for dt in (1e-2, 5e-3))
    assert e1 / e2 == pytest.approx(16, rel=0.25)


def test_input_shape_is_checked(hexrotor):
    L, x0 = swinging_state(hexrotor)
    with pytest.raises(ValueError, match="inputs must have 6 columns"):
        simulate_plant(hexrotor, x0, np.zeros((10, 4)), 1e-3)


def test_joint_friction_step_is_a_bounded_impulse_that_at_most_stops_each_joint():
    """One frictional joint: its rate drops by friction*dt/(M_s^-1)_kk towards zero or sticks at 0,
    and the twist changes only along M_s^-1 e_k (a generalized force on that joint alone)."""
    from dataclasses import replace
    from pathlib import Path

    from aeromanip.model import load_urdf
    from aeromanip.sim.plant import joint_friction

    model = load_urdf(Path(__file__).parents[1] / "data" / "shipped_patterns.urdf")
    k = model.joint_names.index("shoulder")
    friction = model.joints[k].friction
    assert friction > 0 and sum(j.friction > 0 for j in model.joints) == 2  # shoulder and elbow
    only = load_urdf(Path(__file__).parents[1] / "data" / "shipped_patterns.urdf")
    only.joints = tuple(j if i == k else replace(j, friction=0.0) for i, j in enumerate(only.joints))
    dt = 1e-3
    step = joint_friction(only, dt)
    rng = np.random.default_rng(2)
    L = StateLayout(model.n)
    for scale in (1e-3, 1.0):  # sticks, then slips
        r, xi = rng.uniform(-1, 1, model.n), rng.normal(size=model.nv) * scale
        x = L.join(rng.normal(size=3), np.eye(3), r, xi)
        xi_new = L.split(np.array(step(x)).ravel())[3]
        Minv = np.linalg.inv(model.mass_matrix(r))
        gain = Minv[6 + k, 6 + k]
        rate = xi[6 + k]
        expected_rate = 0.0 if abs(rate) <= friction * dt * gain else rate - np.sign(rate) * friction * dt * gain
        assert xi_new[6 + k] == pytest.approx(expected_rate, abs=1e-12)
        impulse = (xi_new[6 + k] - rate) / gain
        np.testing.assert_allclose(xi_new - xi, Minv[:, 6 + k] * impulse, rtol=0, atol=1e-12)
        assert abs(impulse) <= friction * dt * (1 + 1e-12)
    # both frictional joints at once: the projection takes kinetic energy out, never in
    both = joint_friction(model, dt)
    for _ in range(20):
        r, xi = rng.uniform(-1, 1, model.n), rng.normal(size=model.nv) * rng.choice([1e-3, 0.1, 1.0])
        xi_new = L.split(np.array(both(L.join(np.zeros(3), np.eye(3), r, xi))).ravel())[3]
        assert model.kinetic_energy(r, xi_new) <= model.kinetic_energy(r, xi) + 1e-15
