"""Published rotor layouts: the hextilt-arm5 preset's rotors are eagle-mpc's hextilt platform; PyBullet's
propeller positions; coincident frames explained."""

import tomllib
from dataclasses import replace
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aeromanip.experiment import ActuatorSpec, ScenarioError, build, load_scenario, shipped_scenario
from aeromanip.model.presets import hextilt_arm5


def test_hextilt_rotors_are_eagle_mpcs_thrust_matrix():
    """Our wrench matrix of the preset's rotors equals the one eagle-mpc builds from its platform
    file (MultiCopterBaseParams::autoSetup: axis R e3, torque p x axis + spin_direction cm/cf axis,
    rows force then torque), computed here from the file's numbers with SciPy's quaternions."""
    data = tomllib.loads((files("aeromanip.model") / "data" / "hextilt_rotors.toml").read_text())
    cols = []
    for r in data["rotors"]:
        axis = Rotation.from_quat(r["orientation"]).as_matrix()[:, 2]  # SciPy's order is x, y, z, w too
        torque = np.cross(r["translation"], axis) + r["spin_direction"] * data["cm"] / data["cf"] * axis
        cols.append(np.r_[axis, torque])
    tau_f = np.array(cols).T
    model = hextilt_arm5()
    lay = model.rotors
    assert lay.name == "hextilt" and len(lay.rotors) == 6 and lay.tilted
    W = lay.wrench_matrix()
    np.testing.assert_allclose(W[3:], tau_f[:3], atol=1e-15)
    np.testing.assert_allclose(W[:3], tau_f[3:], atol=1e-15)
    lo, hi = lay.thrust_bounds
    np.testing.assert_allclose(lo, data["min_thrust"], rtol=1e-7)  # the file's 100 and 1100 rad/s
    np.testing.assert_allclose(hi, data["max_thrust"], rtol=1e-7)
    hover = lay.allocate(model.total_mass * model.gravity, [0.0, 0.0, 0.0])
    assert not hover.saturated


def test_touch_flies_through_the_published_rotors():
    """The shipped touch through the hextilt's published rotors (ideal motors): nothing
    saturates and the tip and CoM converge as with the ideal wrench."""
    sc = load_scenario(shipped_scenario("touch"))
    res = build(replace(sc, actuators=ActuatorSpec())).run()
    s = res.summary
    assert s["saturated_fraction"] == 0.0
    assert s["final_tip_error_m"] < 1e-6 and s["final_com_error_m"] < 1e-6, s
    assert 500 < s["min_rotor_speed_rad_s"] and s["max_rotor_speed_rad_s"] < 800


ZOO = Path(__file__).parents[1] / "data" / "zoo"


def _pybullet_scenario(tmp_path, urdf: Path) -> Path:
    rotors = "".join(f'[[actuators.rotors]]\nframe = "prop{i}_link"\nspin = {1 if i % 2 else -1}\nkt = 3.16e-10\n'
                     'km = 7.94e-12\nmin_speed = 1000.0\nmax_speed = 22000.0\n' for i in range(4))
    path = tmp_path / "cf2x.toml"
    path.write_text(f'duration = 1.0\ndt = 0.001\n[model]\nurdf = "{urdf}"\n[reference]\ncom_times = [0.0, 1.0]\n'
                    f'com_points = [[0, 0, 0], [0, 0, 0.1]]\n[actuators]\n{rotors}')
    return path


def test_pybullet_propeller_positions_are_the_zero_mass_inertial_origins(tmp_path):
    """gym-pybullet-drones' Crazyflie (as shipped in swarm-drone-gym): the propeller frames all sit
    at the base origin; the positions are the zero-mass <inertial><origin>s, as written."""
    exp = build(load_scenario(_pybullet_scenario(tmp_path, ZOO / "swarm-drone-gym" / "cf2x.urdf")))
    positions = np.array([r.position for r in exp.actuators.layout.rotors])
    np.testing.assert_array_equal(positions, [[0.028, -0.028, 0], [-0.028, -0.028, 0], [-0.028, 0.028, 0], [0.028, 0.028, 0]])
    assert not exp.actuators.layout.allocate(exp.model.total_mass * exp.model.gravity, [0, 0, 0]).saturated


def test_coincident_rotor_frames_say_why(tmp_path):
    """Frames at one point with no inertial origins to place them: the message names the frames,
    the file and what to give, not only that two rotors coincide."""
    text = (ZOO / "swarm-drone-gym" / "cf2x.urdf").read_text()
    for xyz in ("0.028 -0.028 0", "-0.028 -0.028 0", "-0.028 0.028 0", "0.028 0.028 0"):
        text = text.replace(f'xyz="{xyz}"', 'xyz="0 0 0"')
    urdf = tmp_path / "no_props.urdf"
    urdf.write_text(text)
    with pytest.raises(ScenarioError, match=r"actuators.rotors\[1\].frame: frames 'prop0_link' and 'prop1_link' \(rotors 1 "
                                            r"and 2\) are both at \[0.0, 0.0, 0.0\] m in the base frame: .*no_props.urdf does "
                                            r"not place its propellers at these frames' origins .* give each rotor its position"):
        build(load_scenario(_pybullet_scenario(tmp_path, urdf)))
