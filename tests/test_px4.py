"""PX4 conventions (aeromanip.px4): frames by hand (hover, 90 degree yaw, inverted) and against
scipy's rotations, exact round trips, normalized setpoints and motor commands, errors, the README
loop."""

import re
import types
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import aeromanip
from aeromanip import Command, SignalError, State
from aeromanip.errors import ArgumentError
from aeromanip.px4 import ACTUATOR_MOTORS, VELOCITY_FRAME_BODY_FRD, Odometry, Px4Vehicle, odometry_of, quaternion_to_px4
from aeromanip.rotors import HEXROTOR_Y6, RotorLayout

ROOT = Path(__file__).parents[1]
S = np.sqrt(0.5)
T_W = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])  # ENU <-> NED, written out
T_B = np.diag([1.0, -1, -1])  # FLU <-> FRD
ULP = 2.3e-16  # one unit in the last place near 1


def px4_rotation(q):
    """Rotation matrix of a (w, x, y, z) quaternion by scipy (scalar last)."""
    return Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()


def same_rotation(q, p):
    """Quaternions equal up to their sign, to a unit in the last place."""
    q, p = np.asarray(q), np.asarray(p)
    return min(np.abs(q - p).max(), np.abs(q + p).max()) <= ULP


@pytest.mark.parametrize("name, ours, px4", [
    ("hover facing east", [1.0, 0, 0, 0], [S, 0, 0, S]),  # PX4 yaw +90 deg: facing east in NED
    ("yaw 90 deg: facing north", [S, 0, 0, S], [1.0, 0, 0, 0]),  # PX4 yaw 0
    ("yaw -90 deg: facing south", [S, 0, 0, -S], [0.0, 0, 0, 1]),  # PX4 yaw 180 deg
    ("inverted", [0.0, 1, 0, 0], [0.0, S, S, 0]),  # half turn about (1, 1, 0) NED: T_W itself
])
def test_hand_made_attitudes(name, ours, px4):
    assert same_rotation(quaternion_to_px4(ours), px4)
    assert same_rotation(quaternion_to_px4(px4), ours)
    np.testing.assert_allclose(px4_rotation(px4), T_W @ px4_rotation(ours) @ T_B, atol=1e-15)


def test_hover_state_and_command_by_hand():
    """Level, facing east, 1 m up, moving north at 2 m/s, turning left at 0.5 rad/s."""
    msg = types.SimpleNamespace(position=[3.0, 2.0, -1.0], q=[S, 0.0, 0.0, S], velocity=[2.0, 0.0, 0.0],
                                angular_velocity=[0.0, 0.0, -0.5], pose_frame=1, velocity_frame=1)
    s = State.from_px4(msg, [0.1, -0.2], [0.3, 0.4])
    np.testing.assert_array_equal(s.position, [2.0, 3.0, 1.0])
    np.testing.assert_array_equal(s.velocity, [0.0, 2.0, 0.0])
    np.testing.assert_array_equal(s.angular_velocity, [0.0, 0.0, 0.5])
    np.testing.assert_allclose(s.quaternion, [1, 0, 0, 0], atol=ULP)
    np.testing.assert_array_equal(s.joints, [0.1, -0.2])
    np.testing.assert_array_equal(s.joint_rates, [0.3, 0.4])
    vehicle = Px4Vehicle(max_thrust=40.0, max_torque=[2.0, 4.0, 1.0])
    sp = Command(20.0, [0.5, 1.0, -0.25], [0.1, 0.2]).to_px4(vehicle)
    np.testing.assert_array_equal(sp.thrust, [0.0, 0.0, -0.5])  # up is -z in FRD
    np.testing.assert_array_equal(sp.torque, [0.25, -0.25, 0.25])  # roll right, pitch up, yaw right
    assert sp.motors is None and not sp.saturated


def test_inverted_vehicle_thrust_is_along_its_own_body_axis():
    """Upside down, lift still points along body -z FRD (now world up in NED: down in ENU)."""
    s = State.from_px4(Odometry([0.0, 0, 0], [0.0, S, S, 0], [0.0, 0, 0], [0.0, 0, 0]))
    np.testing.assert_allclose(s.rotation, np.diag([1.0, -1, -1]), atol=1e-15)  # ENU: base z down
    vehicle = Px4Vehicle(30.0, 1.0)
    np.testing.assert_array_equal(Command(15.0, [0, 0, 0]).to_px4(vehicle).thrust, [0, 0, -0.5])
    lift_ned = px4_rotation([0.0, S, S, 0]) @ np.array([0, 0, -15.0])
    np.testing.assert_allclose(T_W @ lift_ned, s.rotation @ [0, 0, 15.0], atol=1e-14)


def random_states(k, rng, n=2):
    for _ in range(k):
        q = rng.standard_normal(4)
        yield State(rng.standard_normal(3), q / np.linalg.norm(q), rng.standard_normal(3), rng.standard_normal(3),
                    rng.standard_normal(n), rng.standard_normal(n))


def test_round_trips_are_exact():
    """State -> VehicleOdometry -> State: vectors bit for bit, the quaternion to 2 ulp; and the
    odometry's rotation is T_W R T_B (scipy's rotation of PX4's quaternion)."""
    rng = np.random.default_rng(0)
    worst = 0.0
    for s in random_states(200, rng):
        msg = odometry_of(s)
        np.testing.assert_allclose(px4_rotation(msg.q), T_W @ s.rotation @ T_B, atol=1e-15)
        np.testing.assert_array_equal(msg.position, T_W @ s.position)
        np.testing.assert_array_equal(msg.velocity, T_W @ s.velocity)
        np.testing.assert_array_equal(msg.angular_velocity, T_B @ s.angular_velocity)
        back = State.from_px4(msg, s.joints, s.joint_rates)
        for field in ("position", "velocity", "angular_velocity", "joints", "joint_rates"):
            np.testing.assert_array_equal(getattr(back, field), getattr(s, field))
        worst = max(worst, np.abs(back.quaternion - s.quaternion).max())
    assert worst <= 2 * ULP


def test_body_frd_velocity_frame():
    rng = np.random.default_rng(1)
    for s in random_states(20, rng):
        msg = odometry_of(s)
        body = Odometry(msg.position, msg.q, T_B @ s.base_velocity, msg.angular_velocity,
                        velocity_frame=VELOCITY_FRAME_BODY_FRD)
        np.testing.assert_allclose(State.from_px4(body, s.joints, s.joint_rates).velocity, s.velocity, atol=1e-14)


def test_setpoints_saturate_and_invert():
    vehicle = Px4Vehicle(max_thrust=40.0, max_torque=[2.0, 2.0, 1.0])
    rng = np.random.default_rng(2)
    for _ in range(100):
        cmd = Command(rng.uniform(0, 40), rng.uniform(-1, 1, 3), rng.standard_normal(2))
        sp = cmd.to_px4(vehicle)
        assert not sp.saturated
        back = vehicle.command(sp.thrust, sp.torque, cmd.joint_torques)
        np.testing.assert_allclose(back.lift, cmd.lift, rtol=ULP, atol=0)
        np.testing.assert_allclose(back.torque, cmd.torque, rtol=ULP, atol=0)
        np.testing.assert_array_equal(back.joint_torques, cmd.joint_torques)
    sp = Command(50.0, [3.0, -0.5, -7.0]).to_px4(vehicle)
    assert sp.saturated
    np.testing.assert_array_equal(sp.thrust, [0, 0, -1.0])
    np.testing.assert_array_equal(sp.torque, [1.0, 0.25, 1.0])
    assert Command(-1.0, [0, 0, 0]).to_px4(vehicle).saturated  # no downward thrust: clipped to 0
    np.testing.assert_array_equal(Command(-1.0, [0, 0, 0]).to_px4(vehicle).thrust, [0, 0, 0])


def test_motor_commands_of_direct_actuator_mode():
    """Y6 rotors: each motor's command is its thrust over its largest, in PX4's order; the thrusts
    the commands stand for give back the lift and torque of the allocation."""
    layout = RotorLayout.preset(**HEXROTOR_Y6)
    order = (3, 0, 4, 1, 5, 2)
    vehicle = Px4Vehicle.from_layout(layout, motor_order=order)
    kt, w_max = HEXROTOR_Y6["kt"], HEXROTOR_Y6["max_speed"]
    assert vehicle.max_thrust == pytest.approx(6 * kt * w_max**2, rel=1e-15)
    a = layout.allocate(19.0, [0.1, -0.2, 0.05])
    assert not a.saturated
    sp = Command(19.0, [0.1, -0.2, 0.05], rotor_speeds=a.speeds).to_px4(vehicle)
    assert sp.motors.shape == (ACTUATOR_MOTORS,) and np.isnan(sp.motors[6:]).all()
    thrusts = np.empty(6)
    thrusts[list(order)] = sp.motors[:6] * kt * w_max**2
    np.testing.assert_allclose(layout.allocation_matrix() @ (thrusts / kt), [19.0, 0.1, -0.2, 0.05], atol=1e-12)
    np.testing.assert_allclose(sp.motors[:6], (a.speeds[list(order)] / w_max) ** 2, rtol=1e-15)
    # from_layout's torque: rotors at their limits give it about x, and no more
    W, (lo, hi) = layout.wrench_matrix(), layout.thrust_bounds
    f = np.where(W[0] > 0, hi, lo)
    assert W[0] @ f >= vehicle.max_torque[0] > 0
    with pytest.raises(ArgumentError, match="rotor_speeds"):
        Command(19.0, [0, 0, 0]).to_px4(vehicle)


@pytest.mark.parametrize("change, match", [
    (dict(position=[0.0, np.nan, 0.0]), r"odometry\.position: must be finite"),
    (dict(q=[1.0, 0, 0]), r"odometry\.q: expected 4 numbers"),
    (dict(q=[2.0, 0, 0, 0]), r"quaternion: must be a unit quaternion"),
    (dict(pose_frame=2), r"odometry\.pose_frame: only NED"),
    (dict(velocity_frame=7), r"odometry\.velocity_frame"),
])
def test_bad_odometry_is_named(change, match):
    fields = dict(position=[0.0, 0, 0], q=[1.0, 0, 0, 0], velocity=[0.0, 0, 0], angular_velocity=[0.0, 0, 0]) | change
    with pytest.raises(SignalError, match=match):
        State.from_px4(fields)
    with pytest.raises(SignalError, match=r"odometry: expected a VehicleOdometry .*missing"):
        State.from_px4(types.SimpleNamespace(position=[0, 0, 0]))


@pytest.mark.parametrize("kwargs, match", [
    (dict(max_thrust=0.0, max_torque=1.0), "must be > 0"),
    (dict(max_thrust=10.0, max_torque=[1.0, 2.0]), "max_torque: expected a number or 3"),
    (dict(max_thrust="10", max_torque=1.0), "max_thrust must be numbers"),
    (dict(max_thrust=10.0, max_torque=1.0, motor_order=(0, 1)), "motor_order"),
])
def test_bad_vehicle_is_named(kwargs, match):
    with pytest.raises(ArgumentError, match=match):
        Px4Vehicle(**kwargs)
    with pytest.raises(ArgumentError, match="vehicle: expected an aeromanip.px4.Px4Vehicle"):
        Command(1.0, [0, 0, 0]).to_px4(None)


def test_readme_px4_loop_runs_and_equals_the_compiled_loop(monkeypatch):
    """The README's node loop, PX4's frames and scaling in and out, flies the scenario as
    simulate() does (to round-off) and without saturating."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## PX4 and ROS 2\n", 1)[1].split("\n## ", 1)[0]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) <= 20
    monkeypatch.chdir(ROOT)
    setpoints = []
    ns = {"_keep": lambda sp: setpoints.append(sp) or sp}
    exec(compile(code.replace("cmd.to_px4(vehicle)", "_keep(cmd.to_px4(vehicle))"), "README.md", "exec"), ns)
    assert len(setpoints) == 1000 and not any(sp.saturated for sp in setpoints)
    sc = aeromanip.load_scenario(ROOT / "examples" / "track.toml")
    data = aeromanip.simulate(replace(sc, duration=1.0, control_dt=sc.dt)).data  # the held lift
    x = ns["x"]
    s = State.from_vector(x)
    com = s.position + s.rotation @ np.ravel(aeromanip.build(sc).model.com(s.joints))
    np.testing.assert_allclose(com, [data[f"com_{a}"][-1] for a in "xyz"], atol=1e-9)
