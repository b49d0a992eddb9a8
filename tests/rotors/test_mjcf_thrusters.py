"""MJCF thrusters (site motors, MuJoCo's drone convention): the layout's wrench for given thrusts
equals the wrench MuJoCo's actuators apply to the base; limits and signs as written in the files."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from aeromanip import load_mjcf

MJCF = Path(__file__).parents[1] / "data" / "mjcf"
FILES = ["quad_x2.xml", "tilted_hex.xml", "quad_arm.xml"]


@pytest.mark.parametrize("name", FILES)
def test_allocation_reproduces_mujocos_actuator_wrench(name):
    model = load_mjcf(MJCF / name)
    layout = model.rotors
    m = mujoco.MjSpec.from_file(str(MJCF / name)).compile()
    d = mujoco.MjData(m)
    thrusters = [a for a in range(m.nu) if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_SITE]
    assert len(thrusters) == len(layout.rotors)
    gear_force = np.linalg.norm(m.actuator_gear[thrusters, :3], axis=1)  # thrust per unit ctrl (gain 1 in the files)
    lo, hi = layout.bounds
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = rng.normal(size=4)
        d.qpos[3:7] = q / np.linalg.norm(q)
        d.qpos[7:] = rng.uniform(-1, 1, m.nq - 7)
        thrust = rng.uniform(lo, hi)
        d.ctrl[:] = 0
        d.ctrl[thrusters] = thrust / gear_force
        mujoco.mj_forward(m, d)
        R = d.xmat[m.body(model.description.base).id].reshape(3, 3)
        force = R.T @ d.qfrc_actuator[:3]  # world force at the base origin, into the base frame
        torque = d.qfrc_actuator[3:6]  # about the base origin, base frame
        w = layout.allocation_matrix() @ thrust
        scale = np.abs(d.qfrc_actuator[:6]).max()
        assert np.abs(w - np.r_[force[2], torque]).max() < 1e-9 * scale
        total = sum(t * np.asarray(r.axis) for t, r in zip(thrust, layout.rotors))
        assert np.abs(total - force).max() < 1e-9 * scale  # the lateral force of tilted rotors too
        assert np.all(np.abs(d.qfrc_actuator[6:]) < 1e-12 * scale)  # thrusters on the base move no joint


def test_thrust_limits_and_drag_signs_are_those_written():
    x2 = load_mjcf(MJCF / "quad_x2.xml").rotors.rotors  # ctrlrange 0..13 from the default class
    assert [(r.min_thrust, r.max_thrust) for r in x2] == [(0.0, 13.0)] * 4
    assert [r.torque_per_thrust for r in x2] == [-0.0201, 0.0201, -0.0201, 0.0201]
    assert [r.spin for r in x2] == [1, -1, 1, -1]
    hexa = load_mjcf(MJCF / "tilted_hex.xml").rotors.rotors
    # gear force 2: thrust 2 x ctrlrange 0..5; m3 within forcerange 0..4; m6 gear force 1, ctrlrange 0.5..10
    assert [(r.min_thrust, r.max_thrust) for r in hexa] == [(0, 10), (0, 10), (0, 8), (0, 10), (0, 10), (0.5, 10)]
    assert [r.torque_per_thrust for r in hexa] == pytest.approx([0.015, -0.015, 0.015, -0.015, 0.015, 0.015], abs=1e-17)
    # site x axis (the gear's force) after euler 0 -70 0: Ry(-70 deg) e_x
    np.testing.assert_allclose(hexa[5].axis, [np.cos(np.radians(70)), 0, np.sin(np.radians(70))], atol=1e-15)
    assert all(r.kt is None and r.min_speed is None for r in hexa)
