"""What the description says beyond inertia: effort limits in the summary, joint damping and
friction applied by the plant only when asked (and a note when they are left out)."""

from pathlib import Path

import numpy as np

from aeromanip.experiment import build, load_scenario, simulate

PATTERNS = Path(__file__).parents[1] / "data" / "shipped_patterns.urdf"
SCENARIO = f"""
duration = 1.0
dt = 0.001
[model]
urdf = "{PATTERNS}"
[reference]
com_times = [0.0, 0.6]
com_points = [[0, 0, 0], [0.2, 0.0, 0.1]]
joint_times = [0.0, 0.6]
joint_values = [[0, 0, 0, 0.0], [0.4, -0.3, 0.2, 0.01]]
"""


def test_effort_limits_and_joint_losses(tmp_path):
    off, on = tmp_path / "off.toml", tmp_path / "on.toml"
    off.write_text(SCENARIO)
    on.write_text(SCENARIO + "[plant]\njoint_friction = true\n")
    sc_off, sc_on = load_scenario(off), load_scenario(on)
    exp_off = build(sc_off)
    notes = exp_off.notes
    assert len(notes) == 1 and "shoulder, elbow" in notes[0] and "joint_friction = true" in notes[0]
    assert build(sc_on).notes == []

    res = simulate(sc_off)
    assert res.summary["final_joint_error_rad"] < 1e-6  # nothing the law does not know
    efforts = {j.name: j.effort for j in exp_off.model.joints}
    assert efforts == {"shoulder": 6.0, "elbow": 3.0, "wrist": 1.0, "finger_slide": 5.0}
    frac = {n: np.abs(res.data[f"tau_{n}"]).max() / e for n, e in efforts.items()}
    worst = max(frac, key=frac.get)
    assert res.summary["max_joint_torque_fraction_joint"] == worst
    assert res.summary["max_joint_torque_fraction"] == frac[worst]

    # the plant's damping and Coulomb friction, unknown to the law, leave the joints short
    lossy = simulate(sc_on)
    err = {n: abs(lossy.data[f"r_{n}"][-1] - lossy.data[f"r_ref_{n}"][-1]) for n in efforts}
    assert err["shoulder"] > 1e-4 and err["elbow"] > 1e-4, err
