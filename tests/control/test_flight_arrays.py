"""FlightController.step_arrays (issue 25): MuJoCo's qpos and qvel read in place, the command
written in place, the same numbers as FlightController.step on the State of those arrays."""

import numpy as np
import pytest

import aeromanip
from aeromanip import FlightController, SignalError, State
from aeromanip.rotors import HEXROTOR_Y6, Actuators, RotorLayout

TRACK = """
duration = 1.0
dt = 0.001
[model]
preset = "hexrotor-arm"
[reference]
com_times = [0.0, 1.0]
com_points = [[0,0,0], [0.3,-0.2,0.2]]
joint_times = [0.0, 1.0]
joint_values = [[0.0, 0.0], [0.5, -0.4]]
"""


@pytest.mark.parametrize("rotors", [False, True])
def test_step_arrays_is_step_on_the_arrays(tmp_path, rotors):
    """States drawn at random in MuJoCo's layout, with the joints at permuted addresses past
    extra coordinates: the command and the controller's next state are step()'s, bit for bit."""
    path = tmp_path / "s.toml"
    path.write_text(TRACK)
    exp = aeromanip.build(aeromanip.load_scenario(path))
    act = Actuators(RotorLayout.preset(**HEXROTOR_Y6)) if rotors else None
    a, b = (FlightController(exp.controller, 0.002, act) for _ in range(2))
    n, k = exp.model.n, 6 if rotors else 0
    qpos, qvel, out = np.zeros(7 + n + 1), np.zeros(6 + n + 1), np.zeros(4 + n + k)
    joints = (np.array([9, 7]), np.array([8, 6]))  # r_1 at qpos[9], r_2 at qpos[7]; rates at qvel[8], qvel[6]
    rng = np.random.default_rng(3)
    for step in range(20):
        q = np.array([1.0, 0, 0, 0]) + rng.normal(scale=0.01, size=4)  # near hover: the law's checks hold
        qpos[:3], qpos[3:7], qpos[7:] = rng.normal(scale=0.01, size=3), q / np.linalg.norm(q), rng.normal(scale=0.05, size=n + 1)
        qvel[:] = rng.normal(scale=0.05, size=qvel.size)
        t = 0.002 * step
        cmd = a.step(t, State(qpos[:3], qpos[3:7], qvel[:3], qvel[3:6], qpos[joints[0]], qvel[joints[1]]))
        b.step_arrays(t, qpos, qvel, out, joints)
        want = np.r_[cmd.lift, cmd.torque, cmd.joint_torques, cmd.rotor_speeds if rotors else []]
        np.testing.assert_array_equal(out, want)
        assert (a.u, a.u_dot) == (b.u, b.u_dot)
        np.testing.assert_array_equal(a.law_vector, b.law_vector)
        np.testing.assert_array_equal(a.last_state, b.last_state)


def test_step_arrays_refuses_arrays_it_cannot_read_in_place(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(TRACK)
    fc = FlightController(aeromanip.build(aeromanip.load_scenario(path)).controller, 0.002)
    qpos, qvel = np.zeros(9), np.zeros(8)
    qpos[3] = 1.0
    with pytest.raises(SignalError, match=r"out: expected a contiguous float64 array of 6, got float64 \(5,\)"):
        fc.step_arrays(0.0, qpos, qvel, np.zeros(5))
    with pytest.raises(SignalError, match=r"qpos: expected a contiguous float64 array, got float32 \(9,\)"):
        fc.step_arrays(0.0, qpos.astype(np.float32), qvel, np.zeros(6))
    with pytest.raises(SignalError, match=r"joints: expected 2 qpos and 2 dof addresses past the free joint's"):
        fc.step_arrays(0.0, qpos, qvel, np.zeros(6), (np.array([7, 9]), np.array([6, 7])))
