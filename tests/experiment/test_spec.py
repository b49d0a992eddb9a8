"""Scenarios built in code: frozen, compared by content, checked where values enter, and the
README's example runs."""

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

import aeromanip
from aeromanip.experiment import (
    ActuatorSpec, ControllerSpec, InitialSpec, ModelSpec, ReferenceSpec, Samples, Scenario, ScenarioError, Waypoints,
)

ROOT = Path(__file__).parents[2]
REF = ReferenceSpec(com=Waypoints([0.0, 1.0], [[0, 0, 0], [0.2, 0.0, 0.1]]))


def test_scenarios_are_frozen_and_compare_by_content():
    a = Scenario(duration=1.0, dt=0.001, model=ModelSpec(preset="hexrotor-arm"), reference=REF)
    b = Scenario(duration=1, dt=np.float64(0.001), model=ModelSpec(preset="hexrotor-arm"),
                 reference=ReferenceSpec(com=Waypoints(np.array([0.0, 1.0]), np.array([[0, 0, 0], [0.2, 0.0, 0.1]]))))
    assert a == b and hash(a) == hash(b)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.dt = 0.002
    assert dataclasses.replace(a, initial=InitialSpec(com_offset=[0.1, 0, 0])) != a
    assert a.controller.retraction == "cay" and ControllerSpec(kind="euler").retraction is None


@pytest.mark.parametrize("make, message", [
    (lambda: Scenario(duration=0.0, dt=0.001, model=ModelSpec(preset="x"), reference=REF), "duration: must be positive"),
    (lambda: Scenario(duration=1.0, dt=-1e-3, model=ModelSpec(preset="x"), reference=REF), "dt: must be positive"),
    (lambda: Scenario(duration=1.0005, dt=0.001, model=ModelSpec(preset="x"), reference=REF),
     "duration: 1.0005 s is not a whole multiple of the control period 0.001 s"),
    (lambda: Scenario(duration=1.0, dt=0.001, control_dt=0.0015, model=ModelSpec(preset="x"), reference=REF),
     "control_dt: must be a whole multiple of dt"),
    (lambda: Scenario(duration="1", dt=0.001, model=ModelSpec(preset="x"), reference=REF), "duration: must be a finite number, got '1'"),
    (lambda: Scenario(duration=True, dt=0.001, model=ModelSpec(preset="x"), reference=REF), "duration: must be a finite number, got True"),
    (lambda: ModelSpec(preset="a", urdf="b.urdf"), "model: give exactly one of"),
    (lambda: ControllerSpec(kind="pid"), "controller.kind: unknown kind 'pid'"),
    (lambda: ControllerSpec(retraction="quat"), "controller.retraction: unknown retraction 'quat'"),
    (lambda: ControllerSpec(gains={"kq": 1.0}), "controller.gains.kq: unknown gain"),
    (lambda: ControllerSpec(estimate=["wind"]), "controller.estimate: unknown disturbance 'wind'"),
    (lambda: InitialSpec(com_offset=(0, 0)), r"initial.com_offset: must have 3 entries, got 2"),
    (lambda: InitialSpec(rpy_offset=(0, float("nan"), 0)), r"initial.rpy_offset\[1\]: must be a finite number"),
    (lambda: ReferenceSpec(com=Waypoints([0.0, 1.0, 1.0], [[0, 0, 0]] * 3)), r"reference.com_times: times must increase"),
    (lambda: ReferenceSpec(com=Waypoints([0.0, 1.0], [[0, 0, 0]])), r"reference.com_points: has 1 entries but reference.com_times has 2"),
    (lambda: ReferenceSpec(com=Samples(np.arange(5.0), np.zeros((5, 3)))), r"reference.samples \(com times\): a sampled trajectory needs at least 8"),
    (lambda: ReferenceSpec(com=REF.com, tip=REF.com, joints=Waypoints([0, 1], [[0], [0]])), r"cannot be given with tip tracking"),
    (lambda: ReferenceSpec(com=REF.com, tip=Samples(np.arange(8.0), np.zeros((8, 3))), tip_axis=[[0, 0, 1]] * 8),
     r"reference.tip_axis: one axis per tip time needs tip_times and tip_points; with samples give one axis, held"),
    (lambda: ReferenceSpec(com=REF.com, tip=REF.com, tip_axis=[0, 0, 1, 0]), r"reference.tip_axis: must have 3 entries, got 4"),
    (lambda: ActuatorSpec(time_constant=-0.1), r"actuators.time_constant: must not be negative"),
    (lambda: ActuatorSpec(layout="hex", kt=1e-5), r"actuators.arm_length: missing key"),
])
def test_bad_values_are_named_where_they_enter(make, message):
    with pytest.raises(ScenarioError, match=message):
        make()


def test_readme_example_in_code_runs():
    text = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(from dataclasses import replace\nimport numpy as np\nfrom aeromanip import InitialSpec.*?)```",
                     text, re.S).group(1)
    names = {}
    exec(code, names)
    for key in ("scenario", "offset", "planned"):
        res = aeromanip.simulate(dataclasses.replace(names[key], duration=0.5))
        assert res.summary["max_com_error_m"] < 0.2, key
    # the planner's samples are tracked: the reference is the spline through them
    res = aeromanip.simulate(names["planned"])
    np.testing.assert_allclose(res.data["com_ref_x"], res.data["t"] / 6, atol=1e-9)


def test_a_sampled_plan_from_csv_is_tracked(tmp_path):
    """[reference] samples = plan.csv: the reference passes through the planner's samples."""
    t = np.linspace(0.0, 2.0, 41)
    s = np.clip(t / 1.5, 0, 1) ** 3 * (10 - 15 * np.clip(t / 1.5, 0, 1) + 6 * np.clip(t / 1.5, 0, 1) ** 2)
    rows = np.c_[t, 0.4 * s, -0.2 * s, 0.1 * s, 0.3 * s]
    (tmp_path / "plan.csv").write_text("t,com_x,com_y,com_z,yaw\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows))
    (tmp_path / "s.toml").write_text('duration = 2.0\ndt = 0.001\n[model]\npreset = "hexrotor-arm"\n'
                                     '[reference]\nsamples = "plan.csv"\n')
    res = aeromanip.simulate(aeromanip.load_scenario(tmp_path / "s.toml"))
    k = np.round(t / 1e-3).astype(int)
    np.testing.assert_allclose(res.data["com_ref_x"][k], rows[:, 1], atol=1e-12)
    np.testing.assert_allclose(res.data["com_ref_z"][k], rows[:, 3], atol=1e-12)
    assert res.summary["final_com_error_m"] < 1e-3
    (tmp_path / "s.toml").write_text('duration = 2.0\ndt = 0.001\n[model]\npreset = "hexrotor-arm"\n'
                                     '[reference]\nsamples = "plan.csv"\ncom_times = [0, 1]\ncom_points = [[0,0,0],[1,0,0]]\n')
    with pytest.raises(ScenarioError, match=r"s.toml: reference.samples: give samples or waypoints, not both"):
        aeromanip.load_scenario(tmp_path / "s.toml")
    (tmp_path / "plan.csv").write_text("t,com_y\n0,1\n")
    (tmp_path / "s.toml").write_text('duration = 2.0\ndt = 0.001\n[model]\npreset = "hexrotor-arm"\n[reference]\nsamples = "plan.csv"\n')
    with pytest.raises(ScenarioError, match=r"reference.samples: .*plan.csv: no column 'com_x'"):
        aeromanip.load_scenario(tmp_path / "s.toml")


def test_a_short_row_of_a_sampled_plan_is_named(tmp_path):
    (tmp_path / "plan.csv").write_text("t,com_x,com_y,com_z\n0,0,0,0\n1,0.1,0\n")
    (tmp_path / "s.toml").write_text('duration = 2.0\ndt = 0.001\n[model]\npreset = "hexrotor-arm"\n[reference]\nsamples = "plan.csv"\n')
    with pytest.raises(ScenarioError, match=r"s.toml: reference.samples: .*plan.csv: line 3 has 3 values for the header's 4 columns"):
        aeromanip.load_scenario(tmp_path / "s.toml")


def test_a_short_sampled_plan_names_the_samples_key(tmp_path):
    (tmp_path / "plan.csv").write_text("t,com_x,com_y,com_z\n0,0,0,0\n1,0.1,0,0\n")
    (tmp_path / "s.toml").write_text('duration = 2.0\ndt = 0.001\n[model]\npreset = "hexrotor-arm"\n[reference]\nsamples = "plan.csv"\n')
    with pytest.raises(ScenarioError, match=r"s.toml: reference.samples \(com times\): a sampled trajectory needs at least 8"):
        aeromanip.load_scenario(tmp_path / "s.toml")
