"""Published rotor layouts: the hextilt-arm5 preset's rotors are eagle-mpc's hextilt platform."""

import tomllib
from dataclasses import replace
from importlib.resources import files

import numpy as np
from scipy.spatial.transform import Rotation

from aeromanip.experiment import ActuatorSpec, build, load_scenario, shipped_scenario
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
