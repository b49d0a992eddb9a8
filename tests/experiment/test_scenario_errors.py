"""Bad scenarios fail before any simulation, with a message naming the file and the key."""

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from aeromanip.cli.main import app
from aeromanip.experiment import ScenarioError, build, load_scenario

PATTERNS = Path(__file__).parents[1] / "data" / "shipped_patterns.urdf"
GOOD = {
    "top": 'duration = 2.0\ndt = 0.001\n',
    "model": '[model]\npreset = "hexrotor-arm"\n',
    "controller": '[controller]\nkind = "geometric"\nretraction = "cay"\n',
    "reference": '[reference]\ncom_times = [0.0, 2.0]\ncom_points = [[0,0,0], [0.5,0.2,0.3]]\n',
}


TIP = GOOD["reference"] + "tip_times = [0.0, 2.0]\ntip_points = [[0.25, 0, -0.35], [0.75, 0.2, -0.05]]\n"
HEXTILT = '[model]\npreset = "hextilt-arm5"\ntip_frame = "flying_arm_5__gripper"\n'


def text(**replace):
    parts = dict(GOOD, **replace)
    return "".join(parts.values())


CASES = {
    "missing_duration": (text(top="dt = 0.001\n"), r"duration: missing key"),
    "unknown_top_key": (text(top=GOOD["top"] + "speed = 3\n"), r"speed: unknown key"),
    "unknown_section_key": (text(model='[model]\npreset = "hexrotor-arm"\ncolour = "red"\n'), r"model.colour: unknown key"),
    "unknown_preset": (text(model='[model]\npreset = "blimp"\n'), r"model.preset: unknown preset 'blimp'"),
    "both_model_kinds": (text(model='[model]\npreset = "hexrotor-arm"\nurdf = "x.urdf"\n'), r"model: give exactly one"),
    "missing_urdf_file": (text(model='[model]\nurdf = "absent.urdf"\n'), r"model.urdf: .*absent.urdf: file not found"),
    "unknown_kind": (text(controller='[controller]\nkind = "pid"\n'), r"controller.kind: unknown kind 'pid'"),
    "unknown_retraction": (
        text(controller='[controller]\nkind = "geometric"\nretraction = "quat"\n'),
        r"controller.retraction: unknown retraction 'quat'",
    ),
    "retraction_for_euler": (
        text(controller='[controller]\nkind = "euler"\nretraction = "cay"\n'),
        r"controller.retraction: applies to kind = 'geometric' only",
    ),
    "bad_gain": (text(controller='[controller]\n[controller.gains]\neps = 100.0\n'), r"controller.gains.eps = 100: P is not"),
    "missing_com_points": (text(reference="[reference]\ncom_times = [0.0, 2.0]\n"), r"reference.com_points: missing key"),
    "wrong_length_point": (
        text(reference="[reference]\ncom_times = [0.0, 2.0]\ncom_points = [[0,0,0], [0.5,0.2]]\n"),
        r"reference.com_points\[1\]: must have 3 entries, got 2",
    ),
    "count_mismatch": (
        text(reference="[reference]\ncom_times = [0.0, 1.0, 2.0]\ncom_points = [[0,0,0], [0.5,0.2,0.3]]\n"),
        r"reference.com_points: has 2 entries but reference.com_times has 3",
    ),
    "non_increasing_times": (
        text(reference="[reference]\ncom_times = [0.0, 2.0, 2.0]\ncom_points = [[0,0,0], [1,0,0], [2,0,0]]\n"),
        r"reference.com_times: times must increase \(entry 1 = 2.0 is followed by 2.0\)",
    ),
    "joint_values_wrong_width": (
        text(reference=GOOD["reference"] + "joint_times = [0.0, 2.0]\njoint_values = [[0.0], [0.5]]\n"),
        r"reference.joint_values: expected rows of 2 values \(joints shoulder, elbow\), got 1",
    ),
    "yaw_without_times": (text(reference=GOOD["reference"] + "yaw_values = [0.0, 1.0]\n"), r"reference.yaw_times: missing key"),
    "bad_joint_offset": (text(reference=GOOD["reference"] + "[initial]\njoint_offset = [0.1]\n"), r"initial.joint_offset: expected 2 numbers \(joints shoulder, elbow\), got 1"),
    "negative_dt": (text(top="duration = 2.0\ndt = -0.001\n"), r"dt: must be positive"),
    "control_dt_not_multiple": (text(top=GOOD["top"] + "control_dt = 0.0015\n"), r"control_dt: must be a whole multiple of dt"),
    "unknown_tip_frame": (text(model='[model]\npreset = "hexrotor-arm"\ntip_frame = "gripper"\n'), r"model.tip_frame: no frame 'gripper'"),
    "not_toml": ("duration = = 2", r"not valid TOML"),
    "joint_reference_beyond_limits": (
        text(model=f'[model]\nurdf = "{PATTERNS}"\n', reference=GOOD["reference"] + "joint_times = [0.5, 1.5]\n"
             "joint_values = [[0, 0, 0, 0.01], [1.7, -0.3, 0.5, 0.02]]\n"),
        r"reference.joint_values: t = 1.\d+ s: the reference of joint 'shoulder' is 1.60\d+, outside its limits \[-1.6, 1.6\]",
    ),
    "joint_friction_not_bool": (text(top=GOOD["top"] + "[plant]\njoint_friction = 1\n"), r"plant.joint_friction: must be true or false"),
    "tip_axis_not_unit": (text(reference=TIP + "tip_axis = [[0, 0, 1], [1, 1, 0]]\n"),
                          r"reference.tip_axis\[1\]: must be a unit vector, got norm 1.41421"),
    "tip_axis_count": (text(reference=TIP + "tip_axis = [[0, 0, 1], [0, 0, 1], [1, 0, 0]]\n"),
                       r"reference.tip_axis: has 3 axes but reference.tip_times has 2 \(or give one axis, held\)"),
    "tip_axis_without_tip": (text(reference=GOOD["reference"] + "tip_axis = [0, 0, 1]\n"),
                             r"reference.tip_axis: applies with tip_times and tip_points only"),
    "tip_frame_axis_without_tip_axis": (text(model='[model]\npreset = "hexrotor-arm"\ntip_frame_axis = [1, 0, 0]\n',
                                             reference=TIP), r"model.tip_frame_axis: applies with reference.tip_axis only"),
    "tip_frame_axis_not_unit": (text(model='[model]\npreset = "hexrotor-arm"\ntip_frame_axis = [0, 0, 0.5]\n',
                                     reference=TIP + "tip_axis = [0, 0, -1]\n"), r"model.tip_frame_axis: must be a unit vector"),
    "tip_axis_planar_arm": (text(reference=TIP + "tip_axis = [0, 0, -1]\n"),
                            r"reference.tip_axis: frame 'tip' cannot point its axis \[0.0, 0.0, 1.0\] .* give 3 of the 5"),
    "tip_axis_turns_too_far": (text(model=HEXTILT, reference=TIP + "tip_axis = [[1, 0, 0], [-0.998, 0.0628, 0]]\n"),
                               r"reference.tip_axis: t = 1.\d+ s: the axis interpolated between the given ones shrinks"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_scenario_names_the_key(tmp_path, case):
    body, pattern = CASES[case]
    path = tmp_path / "s.toml"
    path.write_text(body)
    with pytest.raises(ScenarioError) as err:
        build(load_scenario(path))  # reading checks the file, building the model and references
    msg = str(err.value)
    assert msg.startswith(str(path) + ":"), msg
    assert re.search(pattern, msg), msg


def test_missing_scenario_file(tmp_path):
    with pytest.raises(ScenarioError, match="file not found"):
        load_scenario(tmp_path / "none.toml")


def test_track_command_writes_outputs_and_rejects_bad_scenarios(tmp_path):
    good = tmp_path / "good.toml"
    good.write_text(text(top="duration = 0.5\ndt = 0.001\n"))
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["track", str(good), "--out", str(out)])
    assert res.exit_code == 0, res.output
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    expected = ("t com_x com_y com_z com_ref_x com_ref_y com_ref_z p0_x p0_y p0_z qw qx qy qz q_ref_w q_ref_x q_ref_y "
                "q_ref_z v_x v_y v_z omega_x omega_y omega_z u tau_x tau_y tau_z V Vdot_design").split()
    for j in ("shoulder", "elbow"):
        expected += [f"r_{j}", f"r_ref_{j}", f"rdot_{j}", f"tau_{j}"]
    assert header == expected + ["tip_x", "tip_y", "tip_z"]
    assert (out / "history.png").stat().st_size > 10000
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert {"final_com_error_m", "max_com_error_m", "final_joint_error_rad", "wall_time_s"} <= set(summary)

    bad = tmp_path / "bad.toml"
    bad.write_text(text(controller='[controller]\nkind = "pid"\n'))
    res = CliRunner().invoke(app, ["track", str(bad), "--out", str(out)])
    assert res.exit_code == 2
    assert "controller.kind: unknown kind 'pid'" in res.output


def test_readme_example_scenario_runs_and_tracks():
    """examples/track.toml is the README's example, verbatim; it must load and track."""
    from pathlib import Path

    from aeromanip.experiment import simulate

    root = Path(__file__).parents[2]
    example = (root / "examples" / "track.toml").read_text().split("\n", 1)[1]
    assert example in (root / "README.md").read_text()
    res = simulate(load_scenario(root / "examples" / "track.toml"))
    assert res.summary["final_com_error_m"] < 1e-4 and res.summary["final_joint_error_rad"] < 1e-4
