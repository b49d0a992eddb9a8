"""Pointing the tool's axis as well as placing the tip (control/tipik.py with a tool axis): which
arms can, the scenario keys, and a flight of the 5-joint hextilt arm with the five-equation task."""

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from aeromanip.control.tipik import TipAxisError, TipIK
from aeromanip.experiment import build, load_scenario
from aeromanip.lie import rot_from_quat
from aeromanip.model import load_urdf
from conftest import lyapunov_rate_error

ZOO = Path(__file__).parents[1] / "data" / "zoo" / "example-robot-data"
HEXTILT = ZOO / "hextilt_flying_arm_5.urdf"
GRIPPER = "flying_arm_5__gripper"
# the gripper's x axis pointed along a turning direction while the tip and the CoM move (the
# targets of two well-conditioned postures), from initial offsets with default gains
SCENARIO = f"""
duration = 6.0
dt = 0.001
[model]
urdf = "{HEXTILT}"
base_link = "hextilt__base_link"
tip_frame = "{GRIPPER}"
tip_frame_axis = [1.0, 0.0, 0.0]
[reference]
com_times = [0.5, 2.5]
com_points = [[0.0, 0.0, 0.0], [0.5, 0.2, 0.3]]
tip_times = [0.5, 2.5]
tip_points = [[-0.041, 0.04, -0.246], [0.52, 0.234, 0.042]]
tip_axis = [[-0.813, -0.557, -0.168], [-0.83, -0.433, -0.35]]
[initial]
com_offset = [0.05, -0.04, 0.03]
rpy_offset = [0.1, -0.1, 0.1]
joint_offset = [0.05, 0.05, 0.05, 0.05, 0.05]
"""


@pytest.fixture(scope="module")
def hextilt():
    return load_urdf(HEXTILT, base_link="hextilt__base_link")


def test_the_axis_task_takes_the_joints_it_needs(hextilt):
    """The fifth joint spins the gripper about its z axis, which also carries the tip: the x axis is
    pointed by the joints alone (square), z needs the heading too; a 2-joint arm cannot point."""
    square = TipIK.from_model(hextilt, GRIPPER, tool_axis=[1.0, 0.0, 0.0])
    assert not square.free_heading and square.n_multipliers == 0
    along_z = TipIK.from_model(hextilt, GRIPPER, tool_axis=[0.0, 0.0, 1.0])
    assert along_z.free_heading and along_z.n_multipliers == 5  # six unknowns: the posture objective decides
    borinot = load_urdf(ZOO / "borinot_flying_arm_2.urdf", base_link="borinot__base_link")
    with pytest.raises(TipAxisError, match=r"cannot point its axis \[0.0, 0.0, 1.0\] .* give 3 of the 5 dimensions"):
        TipIK.from_model(borinot, "flying_arm_2__ee", tool_axis=[0.0, 0.0, 1.0])
    with pytest.raises(TipAxisError, match="the tool axis must be a unit vector"):
        TipIK.from_model(hextilt, GRIPPER, tool_axis=[1.0, 1.0, 0.0])


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    path = tmp_path_factory.mktemp("axis") / "point.toml"
    path.write_text(SCENARIO)
    exp = build(load_scenario(path))
    return exp, exp.run()


def test_flight_tracks_tip_axis_and_com(flight):
    """Final tip and CoM errors <= 1e-6 m and axis error <= 1e-6 rad from offsets of about 0.1 m
    and 0.2 rad; dV/dt = V_dot_design along the run."""
    exp, res = flight
    s = res.summary
    assert not exp.tip_ik.free_heading
    assert s["max_tip_error_m"] > 0.05 and s["max_tip_axis_error_rad"] > 0.1
    assert s["final_tip_error_m"] <= 1e-6 and s["final_com_error_m"] <= 1e-6 and s["final_tip_axis_error_rad"] <= 1e-6
    assert lyapunov_rate_error(res).max() < 1e-3


def test_recorded_tool_axis_is_the_frame_axis_of_the_recorded_state(flight):
    """tip_axis_* against the gripper frame's x axis from the recorded attitude and joints, the
    reference against the normalized waypoints at their times, the error against their angle."""
    exp, res = flight
    d, names = res.data, exp.model.joint_names
    for i in range(0, len(d["t"]), 600):
        R = np.array(rot_from_quat(ca.DM([d[f"q{a}"][i] for a in "wxyz"])))
        pose = exp.model.frame_pose(GRIPPER, np.array([d[f"r_{j}"][i] for j in names]))
        axis, ref = (np.array([d[f"{k}_{a}"][i] for a in "xyz"]) for k in ("tip_axis", "tip_axis_ref"))
        np.testing.assert_allclose(axis, R @ pose[:3, 0], atol=1e-12)
        assert d["tip_axis_error"][i] == pytest.approx(np.arccos(np.clip(axis @ ref, -1, 1)), abs=1e-7)
    for t, given in ((0.5, [-0.813, -0.557, -0.168]), (2.5, [-0.83, -0.433, -0.35])):
        i = round(t / 0.001)
        np.testing.assert_allclose([d[f"tip_axis_ref_{a}"][i] for a in "xyz"], given / np.linalg.norm(given), atol=1e-12)
