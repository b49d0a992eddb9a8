"""Strict at every entry: FlightController, State and Command take real numbers of the right
shape only (no string, bool or None coerced, no NaN or inf passed on), steps run forward in time,
rotor layouts are made of rotors with finite numbers, and each bad argument is a SignalError,
ArgumentError or LayoutError naming it, never numpy's or CasADi's own error. One flight
controller (the preset's, on CasADi's VM) serves every case."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from aeromanip.control import Gains, Reference
from aeromanip.control.flight import Command, FlightController, SignalError, State
from aeromanip.errors import ArgumentError, SimulationError
from aeromanip.experiment import ModelSpec, ReferenceSpec, Scenario, Waypoints, build
from aeromanip.reference import Hold
from aeromanip.rotors import Actuators, LayoutError, Rotor, RotorLayout

SCENARIO = Scenario(duration=0.2, dt=0.001, model=ModelSpec(preset="hexrotor-arm"), source="small.toml",
                    reference=ReferenceSpec(com=Waypoints((0.0, 0.2), ((0, 0, 0), (0.01, 0, 0)))))


@pytest.fixture(scope="module")
def experiment():
    return build(SCENARIO)


@pytest.fixture(scope="module")
def controller(experiment):
    return FlightController.from_scenario(SCENARIO)


@pytest.fixture
def fc(controller):
    controller.reset()
    return controller


def hover(experiment) -> State:
    return State.from_vector(experiment.initial_state())


GOOD_STATE = dict(position=[0, 0, 1], quaternion=[1, 0, 0, 0], velocity=[0, 0, 0], angular_velocity=[0, 0, 0],
                  joints=[0.1, -0.1], joint_rates=[0, 0])

STATE_CASES = {
    "position_strings": ("position", ["0", "0", "0"], r"position: expected 3 numbers, got '0'"),
    "position_bools": ("position", [True, False, True], r"position: expected 3 numbers, got True"),
    "position_bool_array": ("position", np.array([True, False, True]), r"position: expected 3 numbers, got True"),
    "position_string_array": ("position", np.array(["0", "1", "2"]), r"position: expected 3 numbers, got '0'"),
    "position_string": ("position", "000", r"position: expected 3 numbers, got '000'"),
    "position_bytes": ("position", b"000", r"position: expected 3 numbers, got b'000'"),
    "position_none": ("position", None, r"position: expected 3 numbers, got None"),
    "position_dict": ("position", {"x": 0}, r"position: expected 3 numbers, got \{'x': 0\}"),
    "position_set": ("position", {0, 1, 2}, r"position: expected 3 numbers"),
    "position_nan": ("position", [np.nan, 0, 0], r"position: must be finite"),
    "position_inf": ("position", [0, np.inf, 0], r"position: must be finite"),
    "position_two": ("position", [0, 0], r"position: expected 3 numbers, got shape \(2,\)"),
    "position_four": ("position", [0, 0, 0, 0], r"position: expected 3 numbers, got shape \(4,\)"),
    "position_column": ("position", [[0], [0], [0]], r"position: expected 3 numbers, got shape \(3, 1\)"),
    "position_scalar": ("position", 0.0, r"position: expected 3 numbers, got shape \(\)"),
    "position_ragged": ("position", [[0, 0], [0]], r"position: expected 3 numbers, got \[0, 0\]"),
    "position_complex": ("position", [1j, 0, 0], r"position: expected 3 numbers, got 1j"),
    "quaternion_three": ("quaternion", [1, 0, 0], r"quaternion: expected 4 numbers, got shape \(3,\)"),
    "quaternion_not_unit": ("quaternion", [2, 0, 0, 0], r"quaternion: must be a unit quaternion \(w, x, y, z\), got norm 2"),
    "quaternion_zero": ("quaternion", [0, 0, 0, 0], r"quaternion: must be a unit quaternion .*got norm 0"),
    "quaternion_nan": ("quaternion", [np.nan, 0, 0, 0], r"quaternion: must be finite"),
    "quaternion_string": ("quaternion", ["1", 0, 0, 0], r"quaternion: expected 4 numbers, got '1'"),
    "quaternion_bool": ("quaternion", [True, 0, 0, 0], r"quaternion: expected 4 numbers, got True"),
    "quaternion_none": ("quaternion", None, r"quaternion: expected 4 numbers, got None"),
    "velocity_string": ("velocity", [0, "0", 0], r"velocity: expected 3 numbers, got '0'"),
    "velocity_bool": ("velocity", [0, 0, False], r"velocity: expected 3 numbers, got False"),
    "velocity_inf": ("velocity", [0, 0, -np.inf], r"velocity: must be finite"),
    "velocity_nested": ("velocity", [[0, 0, 0]], r"velocity: expected 3 numbers, got shape \(1, 3\)"),
    "angular_velocity_none": ("angular_velocity", None, r"angular_velocity: expected 3 numbers, got None"),
    "angular_velocity_nan": ("angular_velocity", [0, np.nan, 0], r"angular_velocity: must be finite"),
    "angular_velocity_bool": ("angular_velocity", [np.True_, 0, 0], r"angular_velocity: expected 3 numbers, got .*True"),
    "joints_strings": ("joints", ["0.1", "0"], r"joints: expected a list of numbers, got '0.1'"),
    "joints_bools": ("joints", [True, False], r"joints: expected a list of numbers, got True"),
    "joints_nan": ("joints", [np.nan, 0.0], r"joints: must be finite"),
    "joints_nested": ("joints", [[0.1, 0.0]], r"joints: expected a list of numbers, got shape \(1, 2\)"),
    "joints_string": ("joints", "ab", r"joints: expected a list of numbers, got 'ab'"),
    "joints_none": ("joints", None, r"joints: expected a list of numbers, got None"),
    "joint_rates_short": ("joint_rates", [0.0], r"joint_rates: expected 2 numbers, got shape \(1,\)"),
    "joint_rates_inf": ("joint_rates", [np.inf, 0.0], r"joint_rates: must be finite"),
    "joint_rates_string": ("joint_rates", ["0", "0"], r"joint_rates: expected 2 numbers, got '0'"),
}


@pytest.mark.parametrize("case", sorted(STATE_CASES))
def test_a_bad_state_field_is_named(case):
    field, value, pattern = STATE_CASES[case]
    with pytest.raises(SignalError, match="^" + pattern):
        State(**dict(GOOD_STATE, **{field: value}))


@pytest.mark.parametrize("numbers", [np.float32, np.int64, np.float64, int])
def test_a_state_of_numpy_or_python_numbers_is_read_as_floats(numbers):
    s = State(**{k: [numbers(v) for v in vs] for k, vs in GOOD_STATE.items()})
    assert s.position.dtype == float and s.position.tolist() == [0.0, 0.0, 1.0]
    np.testing.assert_array_equal(s.joints, np.array([numbers(0.1), numbers(-0.1)], float))


@pytest.mark.parametrize("x, pattern", [
    (None, r"x: expected a list of numbers, got None"),
    ("state", r"x: expected a list of numbers, got 'state'"),
    (np.zeros(17), r"x: expected a plant state vector of 18 \+ 2n numbers, got shape \(17,\)"),
    (np.zeros((22, 1)), r"x: expected a list of numbers, got shape \(22, 1\)"),
    ([True] * 22, r"x: expected a list of numbers, got True"),
])
def test_a_bad_plant_state_vector_is_named(x, pattern):
    with pytest.raises(SignalError, match="^" + pattern):
        State.from_vector(x)


GOOD_COMMAND = dict(lift=18.6, torque=[0, 0, 0], joint_torques=[0, 0], rotor_speeds=None)

COMMAND_CASES = {
    "lift_true": ("lift", True, r"lift: expected a number, got True"),
    "lift_false": ("lift", False, r"lift: expected a number, got False"),
    "lift_numpy_bool": ("lift", np.True_, r"lift: expected a number, got .*True"),
    "lift_string": ("lift", "18.6", r"lift: expected a number, got '18.6'"),
    "lift_none": ("lift", None, r"lift: expected a number, got None"),
    "lift_list": ("lift", [18.6], r"lift: expected a number, got \[18.6\]"),
    "lift_array": ("lift", np.array([18.6]), r"lift: expected a number, got array"),
    "lift_nan": ("lift", np.nan, r"lift: must be finite"),
    "lift_inf": ("lift", np.inf, r"lift: must be finite"),
    "torque_short": ("torque", [0, 0], r"torque: expected 3 numbers, got shape \(2,\)"),
    "torque_string": ("torque", ["0", 0, 0], r"torque: expected 3 numbers, got '0'"),
    "torque_bool": ("torque", [True, 0, 0], r"torque: expected 3 numbers, got True"),
    "torque_nan": ("torque", [0, np.nan, 0], r"torque: must be finite"),
    "torque_none": ("torque", None, r"torque: expected 3 numbers, got None"),
    "joint_torques_string": ("joint_torques", ["a"], r"joint_torques: expected a list of numbers, got 'a'"),
    "joint_torques_nan": ("joint_torques", [np.nan, 0], r"joint_torques: must be finite"),
    "rotor_speeds_string": ("rotor_speeds", ["100"], r"rotor_speeds: expected a list of numbers, got '100'"),
    "rotor_speeds_inf": ("rotor_speeds", [np.inf], r"rotor_speeds: must be finite"),
    "rotor_speeds_nested": ("rotor_speeds", [[100.0]], r"rotor_speeds: expected a list of numbers, got shape \(1, 1\)"),
}


@pytest.mark.parametrize("case", sorted(COMMAND_CASES))
def test_a_bad_command_field_is_named(case):
    field, value, pattern = COMMAND_CASES[case]
    with pytest.raises(SignalError, match="^" + pattern):
        Command(**dict(GOOD_COMMAND, **{field: value}))


@pytest.mark.parametrize("lift", [18, np.float32(18.5), np.array(18.5), 18.5])
def test_a_command_lift_of_any_real_number_type(lift):
    assert Command(**dict(GOOD_COMMAND, lift=lift)).lift == float(lift)


STEP_TIMES = {
    "true": (True, r"t: must be a finite number of seconds, got True"),
    "false": (False, r"t: must be a finite number of seconds, got False"),
    "string": ("1.5", r"t: must be a finite number of seconds, got '1.5'"),
    "none": (None, r"t: must be a finite number of seconds, got None"),
    "nan": (float("nan"), r"t: must be a finite number of seconds, got nan"),
    "inf": (float("inf"), r"t: must be a finite number of seconds, got inf"),
    "minus_inf": (-np.inf, r"t: must be a finite number of seconds, got -inf"),
    "numpy_nan": (np.float64("nan"), r"t: must be a finite number of seconds, got .*nan"),
    "list": ([0.0], r"t: must be a finite number of seconds, got \[0.0\]"),
    "array": (np.array([0.0]), r"t: must be a finite number of seconds, got array"),
    "complex": (1j, r"t: must be a finite number of seconds, got 1j"),
}


@pytest.mark.parametrize("case", sorted(STEP_TIMES))
def test_a_bad_step_time_is_named(fc, experiment, case):
    t, pattern = STEP_TIMES[case]
    u = fc.u
    with pytest.raises(SignalError, match="^" + pattern):
        fc.step(t, hover(experiment))
    assert fc.u == u  # nothing advanced


@pytest.mark.parametrize("t", [0, np.float32(0.0), np.int64(0), 0.0])
def test_a_step_time_of_any_real_number_type(fc, experiment, t):
    assert np.isfinite(fc.step(t, hover(experiment)).lift)


STEP_STATES = {
    "none": (None, r"state: expected an aeromanip State, got NoneType"),
    "vector": (np.zeros(22), r"state: expected an aeromanip State, got ndarray \(State.from_vector\(x\) makes one"),
    "list": ([0.0] * 22, r"state: expected an aeromanip State, got list \(State.from_vector"),
    "dict": (GOOD_STATE, r"state: expected an aeromanip State, got dict"),
    "command": (Command(**GOOD_COMMAND), r"state: expected an aeromanip State, got Command"),
    "string": ("hover", r"state: expected an aeromanip State, got str"),
}


@pytest.mark.parametrize("case", sorted(STEP_STATES))
def test_a_step_state_that_is_no_state_is_named(fc, case):
    state, pattern = STEP_STATES[case]
    with pytest.raises(SignalError, match="^" + pattern):
        fc.step(0.0, state)


def test_a_state_with_other_joints_is_named(fc):
    with pytest.raises(SignalError, match=r"^joints: expected 2 values in model.joint_names order \(shoulder, elbow\), got 3"):
        fc.step(0.0, State(**dict(GOOD_STATE, joints=[0, 0, 0], joint_rates=[0, 0, 0])))


def test_time_going_backwards_is_refused_until_reset(fc, experiment):
    s = hover(experiment)
    fc.step(0.0, s)
    fc.step(0.001, s)
    fc.step(0.001, s)  # the same time again: allowed
    u = fc.u
    with pytest.raises(SignalError, match=r"^t: 0.0005 s is before the last step's 0.001 s: time must not go backwards "
                                          r"\(reset\(\) starts over\)"):
        fc.step(0.0005, s)
    assert fc.u == u
    fc.reset()
    assert np.isfinite(fc.step(0.0, s).lift)


def test_a_failed_step_does_not_move_the_clock(experiment):
    fc = FlightController.from_model(experiment.model, hold(), 0.001, kind="euler")
    level = State(**GOOD_STATE)
    fc.step(1.0, level)
    pitched = dataclasses.replace(level, quaternion=[np.cos(1.569 / 2), 0, np.sin(1.569 / 2), 0])
    with pytest.raises(SimulationError, match=r"t = 2.0000 s: pitch beta = 1.5690 rad is near pi/2"):
        fc.step(2.0, pitched)
    assert np.isfinite(fc.step(1.5, level).lift)  # the failed 2.0 s step set no time


@pytest.mark.parametrize("t0, pattern", [
    ("1.5", r"t0: must be a finite number of seconds, got '1.5'"),
    (True, r"t0: must be a finite number of seconds, got True"),
    (None, r"t0: must be a finite number of seconds, got None"),
    (np.nan, r"t0: must be a finite number of seconds, got nan"),
    (np.inf, r"t0: must be a finite number of seconds, got inf"),
    ([0.0], r"t0: must be a finite number of seconds, got \[0.0\]"),
])
def test_a_bad_reset_time_is_named(fc, t0, pattern):
    with pytest.raises(SignalError, match="^" + pattern):
        fc.reset(t0)


def test_reset_takes_the_callers_clock(fc, experiment):
    fc.reset(t0=np.float32(10.0))
    first = fc.step(10.0, hover(experiment)).lift
    fc.reset()
    assert fc.step(0.0, hover(experiment)).lift == first


@pytest.mark.parametrize("scenario, pattern", [
    ("file.toml", r"scenario: expected an aeromanip Scenario or Experiment, got str \(read a file with "
                  r"aeromanip.load_scenario\(path\)\)"),
    (Path("file.toml"), r"scenario: expected an aeromanip Scenario or Experiment, got PosixPath \(read a file with"),
    (None, r"scenario: expected an aeromanip Scenario or Experiment, got NoneType$"),
    ({"duration": 1.0}, r"scenario: expected an aeromanip Scenario or Experiment, got dict$"),
    (3, r"scenario: expected an aeromanip Scenario or Experiment, got int$"),
])
def test_from_scenario_of_no_scenario_is_named(scenario, pattern):
    with pytest.raises(ArgumentError, match="^" + pattern):
        FlightController.from_scenario(scenario)


def test_from_scenario_of_an_experiment_is_its_scenarios(experiment, controller):
    fc = FlightController.from_scenario(experiment)
    assert fc.controller is controller.controller and fc.control_dt == SCENARIO.dt


def hold(n=2):
    return Reference(Hold([0.0, 0.0, 0.0]), Hold([0.0]), Hold(np.zeros(n)))


FROM_MODEL = {
    "model_none": (dict(model=None), r"model: expected an aeromanip Model, got NoneType"),
    "model_name": (dict(model="hexrotor-arm"), r"model: expected an aeromanip Model, got str"),
    "reference_none": (dict(reference=None), r"reference: expected an aeromanip Reference, got NoneType"),
    "reference_waypoints": (dict(reference=Waypoints((0.0, 1.0), ((0, 0, 0), (1, 0, 0)))),
                            r"reference: expected an aeromanip Reference, got Waypoints"),
    "gains_dict": (dict(gains={"kp": 1.0}), r"gains: expected None or aeromanip.control.Gains \(Gains.build\(model, ...\)\), got dict"),
    "kind_number": (dict(kind=3), r"kind: expected a name, got 3"),
    "kind_unknown": (dict(kind="pid"), r"controller.kind: unknown kind 'pid' \(known: "),
    "retraction_none": (dict(retraction=None), r"retraction: expected a name, got None"),
    "retraction_unknown": (dict(retraction="quat"), r"controller.retraction: unknown retraction 'quat'"),
    "joint_losses_int": (dict(joint_losses=1), r"joint_losses: must be True or False, got 1"),
    "joint_losses_none_to_cancel": (dict(joint_losses=True), r"controller.joint_friction: .*no joint has damping or friction"),
    "estimate_unknown": (dict(estimate=("wind",)), r"unknown disturbance 'wind'|estimate"),
    "control_dt_zero": (dict(control_dt=0.0), r"control_dt: must be a positive number of seconds, got 0.0"),
    "control_dt_negative": (dict(control_dt=-0.001), r"control_dt: must be a positive number of seconds, got -0.001"),
    "control_dt_nan": (dict(control_dt=float("nan")), r"control_dt: must be a positive number of seconds, got nan"),
    "control_dt_bool": (dict(control_dt=True), r"control_dt: must be a positive number of seconds, got True"),
    "control_dt_string": (dict(control_dt="0.001"), r"control_dt: must be a positive number of seconds, got '0.001'"),
    "actuators_name": (dict(actuators="y6"), r"actuators: expected None or an aeromanip.rotors.Actuators, got str"),
}


@pytest.mark.parametrize("case", sorted(FROM_MODEL))
def test_from_model_arguments_are_named(experiment, case):
    changes, pattern = FROM_MODEL[case]
    args = dict(model=experiment.model, reference=hold(), control_dt=0.001) | changes
    with pytest.raises(ArgumentError, match=pattern):
        FlightController.from_model(**args)


@pytest.mark.parametrize("args, pattern", [
    (lambda e: (e.model, 0.001), r"FlightController: expected a Controller, got Model \(from a model and a reference: "
                                 r"FlightController.from_model\)"),
    (lambda e: (None, 0.001), r"FlightController: expected a Controller, got NoneType"),
    (lambda e: (e.controller, "0.001"), r"control_dt: must be a positive number of seconds, got '0.001'"),
    (lambda e: (e.controller, None), r"control_dt: must be a positive number of seconds, got None"),
    (lambda e: (e.controller, np.inf), r"control_dt: must be a positive number of seconds, got inf"),
    (lambda e: (e.controller, 0.001, "y6"), r"actuators: expected None or an aeromanip.rotors.Actuators, got str"),
])
def test_the_constructors_arguments_are_named(experiment, args, pattern):
    with pytest.raises(ArgumentError, match="^" + pattern):
        FlightController(*args(experiment))


def test_gains_of_the_model_are_accepted(experiment):
    fc = FlightController.from_model(experiment.model, hold(), 0.001, gains=Gains.build(experiment.model))
    assert np.isfinite(fc.step(0.0, State(**dict(GOOD_STATE, position=[0, 0, 0]))).lift)


# --- rotors and layouts ---------------------------------------------------------------------------

def rotor(**changes) -> Rotor:
    args = dict(position=(0.3, 0.0, 0.0), axis=(0.0, 0.0, 1.0), spin=1, kt=1e-5, km=1e-7, min_speed=0.0, max_speed=1000.0,
                radius=0.1) | changes
    return Rotor(**args)


def hexa(**changes) -> RotorLayout:
    """A flat hexarotor whose first rotor has ``changes``."""
    return RotorLayout(tuple(rotor(position=(0.3 * np.cos(a), 0.3 * np.sin(a), 0.0), spin=1 if k % 2 else -1,
                                   **(changes if k == 0 else {})) for k, a in enumerate(np.arange(6) * np.pi / 3)))


ROTOR_CASES = {
    "position_nan": (dict(position=(np.nan, 0, 0)), r"rotor position must be finite"),
    "position_inf": (dict(position=(0, np.inf, 0)), r"rotor position must be finite"),
    "position_two": (dict(position=(0.3, 0.0)), r"rotor position must have 3 entries, got 2"),
    "position_string": (dict(position=("0.3", 0, 0)), r"rotor position must be numbers, got '0.3'"),
    "position_bool": (dict(position=(True, 0, 0)), r"rotor position must be numbers, got True"),
    "position_none": (dict(position=None), r"rotor position must be numbers, got None"),
    "axis_nan": (dict(axis=(0, 0, np.nan)), r"rotor axis must be finite"),
    "axis_inf": (dict(axis=(np.inf, 0, 1)), r"rotor axis must be finite"),
    "axis_string": (dict(axis="z"), r"rotor axis must be numbers, got 'z'"),
    "axis_two": (dict(axis=(0, 1)), r"rotor axis must have 3 entries, got 2"),
    "spin_true": (dict(spin=True), r"rotor spin must be 1 or -1 \(integers\), got True"),
    "spin_float": (dict(spin=-1.0), r"rotor spin must be 1 or -1 \(integers\), got -1.0"),
    "spin_numpy_float": (dict(spin=np.float64(1.0)), r"rotor spin must be 1 or -1 \(integers\)"),
    "spin_zero": (dict(spin=0), r"rotor spin must be 1 or -1 \(integers\), got 0"),
    "spin_two": (dict(spin=2), r"rotor spin must be 1 or -1 \(integers\), got 2"),
    "spin_string": (dict(spin="cw"), r"rotor spin must be 1 or -1 \(integers\), got 'cw'"),
    "kt_nan": (dict(kt=np.nan), r"rotor kt must be finite"),
    "kt_inf": (dict(kt=np.inf), r"rotor kt must be finite"),
    "kt_string": (dict(kt="1e-5"), r"rotor kt must be numbers, got '1e-5'"),
    "kt_bool": (dict(kt=True), r"rotor kt must be numbers, got True"),
    "kt_none": (dict(kt=None), r"rotor kt must be numbers, got None"),
    "km_nan": (dict(km=np.nan), r"rotor km must be finite"),
    "km_list": (dict(km=[1e-7, 1e-7]), r"rotor km must have 1 entries, got 2"),
    "min_speed_nan": (dict(min_speed=np.nan), r"rotor min_speed must be finite"),
    "max_speed_inf": (dict(max_speed=np.inf), r"rotor max_speed must be finite"),
    "max_speed_string": (dict(max_speed="1000"), r"rotor max_speed must be numbers, got '1000'"),
    "radius_negative": (dict(radius=-0.1), r"rotor radius must be >= 0 m, got -0.1"),
    "radius_nan": (dict(radius=np.nan), r"rotor radius must be finite"),
    "radius_string": (dict(radius="0.1"), r"rotor radius must be numbers, got '0.1'"),
}


@pytest.mark.parametrize("case", sorted(ROTOR_CASES))
def test_a_bad_rotor_field_is_named(case):
    changes, pattern = ROTOR_CASES[case]
    with pytest.raises(LayoutError, match="^" + pattern):
        rotor(**changes)


@pytest.mark.parametrize("args, pattern", [
    ((np.zeros(3), (0, 0, 1), np.nan, 0.0, 10.0), r"rotor min_thrust, max_thrust, torque_per_thrust must be finite"),
    ((np.zeros(3), (0, 0, 1), 0.01, 0.0, np.inf), r"rotor min_thrust, max_thrust, torque_per_thrust must be finite"),
    ((np.zeros(3), (0, 0, 1), "0.01", 0.0, 10.0), r"rotor min_thrust, max_thrust, torque_per_thrust must be numbers, got '0.01'"),
    ((np.zeros(3), (0, 0, 1), 0.01, True, 10.0), r"rotor min_thrust, max_thrust, torque_per_thrust must be numbers, got True"),
    ((np.zeros(2), (0, 0, 1), 0.01, 0.0, 10.0), r"rotor position must have 3 entries, got 2"),
    ((np.zeros(3), (0, 0, 1), 0.01, 0.0, 10.0, -1.0), r"rotor radius must be >= 0 m, got -1"),
])
def test_a_bad_thrust_rotor_is_named(args, pattern):
    with pytest.raises(LayoutError, match="^" + pattern):
        Rotor.from_thrust(*args)


LAYOUT_CASES = {
    "numbers": (lambda: RotorLayout((1.0, 2.0, 3.0)), r"rotor 1: expected an aeromanip.rotors.Rotor .*, got float"),
    "dicts": (lambda: RotorLayout(({"position": (0.3, 0, 0)},)), r"rotor 1: expected an aeromanip.rotors.Rotor .*, got dict"),
    "a_rotor_and_a_number": (lambda: RotorLayout((rotor(), 3)), r"rotor 2: expected an aeromanip.rotors.Rotor .*, got int"),
    "one_rotor_bare": (lambda: RotorLayout(rotor()), r"rotors: expected a tuple of aeromanip.rotors.Rotor, got Rotor"),
    "a_name": (lambda: RotorLayout("hex"), r"rotors: expected a tuple of aeromanip.rotors.Rotor, got str"),
    "none": (lambda: RotorLayout(None), r"rotors: expected a tuple of aeromanip.rotors.Rotor, got NoneType"),
    "empty": (lambda: RotorLayout(()), r"a rotor layout needs at least one rotor"),
    "name_number": (lambda: RotorLayout(hexa().rotors, 3), r"name: expected a string, got 3"),
    "axis_not_unit": (lambda: hexa(axis=(0, 0, 2)), r"rotor 1: thrust axis \[0.0, 0.0, 2.0\] is not a unit vector"),
    "axis_zero": (lambda: hexa(axis=(0, 0, 0)), r"rotor 1: thrust axis \[0.0, 0.0, 0.0\] is not a unit vector"),
    "kt_zero": (lambda: hexa(kt=0.0), r"rotor 1: needs kt > 0, km >= 0 and min_speed >= 0"),
    "kt_negative": (lambda: hexa(kt=-1e-5), r"rotor 1: needs kt > 0"),
    "km_negative": (lambda: hexa(km=-1e-7), r"rotor 1: needs kt > 0, km >= 0"),
    "min_speed_negative": (lambda: hexa(min_speed=-1.0), r"rotor 1: needs .*min_speed >= 0"),
    "speeds_reversed": (lambda: hexa(min_speed=2000.0), r"rotor 1: min_speed 2000.0 > max_speed 1000.0"),
    "coincident": (lambda: RotorLayout(hexa().rotors[:5] + (hexa().rotors[0],)), r"rotors 1 and 6 are coincident"),
    "all_down": (lambda: RotorLayout(tuple(dataclasses.replace(r, axis=(0, 0, -1)) for r in hexa().rotors)),
                 r"no rotor's thrust axis has a component along the base's \+z \(rotor 1's is \[0.0, 0.0, -1.0\]\): the layout cannot lift"),
    "mixed": (lambda: RotorLayout((rotor(), Rotor.from_thrust((0, 0.3, 0), (0, 0, 1), 0.01, 0.0, 10.0))),
              r"a layout cannot mix rotors known by speed with rotors known only by thrust"),
    "preset_arm_nan": (lambda: RotorLayout.preset("hex", np.nan, 1e-5, 1e-7, 0, 1000), r"arm_length must be finite"),
    "preset_arm_inf": (lambda: RotorLayout.preset("hex", np.inf, 1e-5, 1e-7, 0, 1000), r"arm_length must be finite"),
    "preset_arm_zero": (lambda: RotorLayout.preset("hex", 0.0, 1e-5, 1e-7, 0, 1000), r"arm_length must be > 0 m"),
    "preset_arm_negative": (lambda: RotorLayout.preset("hex", -0.3, 1e-5, 1e-7, 0, 1000), r"arm_length must be > 0 m"),
    "preset_arm_string": (lambda: RotorLayout.preset("hex", "0.3", 1e-5, 1e-7, 0, 1000), r"arm_length must be numbers, got '0.3'"),
    "preset_kt_nan": (lambda: RotorLayout.preset("quad-x", 0.3, np.nan, 1e-7, 0, 1000), r"rotor kt must be finite"),
    "preset_kt_string": (lambda: RotorLayout.preset("quad-x", 0.3, "1e-5", 1e-7, 0, 1000), r"rotor kt must be numbers"),
    "preset_max_speed_inf": (lambda: RotorLayout.preset("y6", 0.3, 1e-5, 1e-7, 0, np.inf), r"rotor max_speed must be finite"),
    "preset_radius_negative": (lambda: RotorLayout.preset("y6", 0.3, 1e-5, 1e-7, 0, 1000, -0.1), r"rotor radius must be >= 0 m"),
    "preset_gap_nan": (lambda: RotorLayout.preset("y6", 0.3, 1e-5, 1e-7, 0, 1000, 0.1, np.nan), r"coaxial_gap must be finite"),
    "preset_unknown": (lambda: RotorLayout.preset("octo", 0.3, 1e-5, 1e-7, 0, 1000), r"unknown layout preset 'octo'"),
    "actuators_of_a_name": (lambda: Actuators("y6"), r"layout: expected an aeromanip.rotors.RotorLayout, got str"),
    "actuators_lag_nan": (lambda: Actuators(hexa(), np.nan), r"time_constant must be finite"),
    "actuators_lag_negative": (lambda: Actuators(hexa(), -0.02), r"time_constant: the motor time constant must be >= 0 s, got -0.02"),
    "actuators_lag_bool": (lambda: Actuators(hexa(), True), r"time_constant must be numbers, got True"),
    "actuators_lag_string": (lambda: Actuators(hexa(), "0.02"), r"time_constant must be numbers, got '0.02'"),
}


@pytest.mark.parametrize("case", sorted(LAYOUT_CASES))
def test_a_bad_layout_is_named(case):
    make, pattern = LAYOUT_CASES[case]
    with pytest.raises(LayoutError, match="^" + pattern):
        make()


def test_a_layout_of_a_list_of_rotors_is_a_tuple():
    layout = RotorLayout(list(hexa().rotors))
    assert isinstance(layout.rotors, tuple) and len(layout.rotors) == 6


def test_rotor_fields_are_read_as_floats():
    r = rotor(position=[np.float32(0.3), 0, 0], kt=np.float32(1e-5), spin=np.int64(-1), max_speed=1000)
    assert r.position.dtype == float and isinstance(r.kt, float) and r.spin == -1 and type(r.spin) is int
    assert r.max_thrust == pytest.approx(float(np.float32(1e-5)) * 1e6)


ALLOCATE = {
    "no_request": (lambda a: a.allocate([], np.zeros((0, 3))), r"allocate: u must hold at least one request, got none"),
    "no_request_array": (lambda a: a.allocate(np.zeros(0), np.zeros((0, 3))), r"allocate: u must hold at least one request"),
    "torque_nan": (lambda a: a.allocate(20.0, [0, np.nan, 0]), r"allocate: tau_R must be finite"),
    "lift_bool": (lambda a: a.allocate(True, [0, 0, 0]), r"allocate: u must be numbers, got True"),
    "lift_none": (lambda a: a.allocate(None, [0, 0, 0]), r"allocate: u must be numbers, got None"),
    "batch_mismatch": (lambda a: a.allocate([20.0, 21.0], [[0, 0, 0]] * 3), r"allocate: tau_R must be 3 values per request"),
}


@pytest.mark.parametrize("case", sorted(ALLOCATE))
def test_a_bad_allocation_request_is_named(case):
    call, pattern = ALLOCATE[case]
    with pytest.raises(ArgumentError, match="^" + pattern):
        call(hexa())


def test_a_good_allocation_meets_the_request():
    layout = hexa()
    a = layout.allocate(20.0, [0.1, -0.1, 0.01])
    assert not a.saturated and a.u == pytest.approx(20.0) and np.allclose(a.tau, [0.1, -0.1, 0.01])
