"""[[actuators.rotors]] known only by thrust (min_thrust, max_thrust, torque_per_thrust): the same
flight as the speed rotors they stand for, and their keys checked by name."""

from dataclasses import replace

import numpy as np
import pytest

import aeromanip
from aeromanip import ActuatorSpec, RotorSpec
from aeromanip.experiment import ScenarioError, build, load_scenario, shipped_scenario


@pytest.fixture(scope="module")
def reach():
    sc = load_scenario(shipped_scenario("reach"))
    return replace(sc, duration=1.5)


def _as_thrust(rotor):
    return RotorSpec(position=tuple(rotor.position), axis=tuple(rotor.axis), radius=rotor.radius,
                     min_thrust=rotor.min_thrust, max_thrust=rotor.max_thrust, torque_per_thrust=rotor.torque_per_thrust)


def test_thrust_rotors_fly_as_the_speed_rotors_they_stand_for(reach):
    speed = replace(reach, actuators=ActuatorSpec(time_constant=0.0))
    y6 = build(speed).actuators.layout
    assert y6.speed_based and len(y6.rotors) == 6
    thrust = replace(reach, actuators=ActuatorSpec(time_constant=0.0, rotors=tuple(_as_thrust(r) for r in y6.rotors)))
    layout = build(thrust).actuators.layout
    assert not layout.speed_based
    np.testing.assert_allclose(layout.wrench_matrix(), y6.wrench_matrix(), rtol=1e-14, atol=1e-15)
    a, b = aeromanip.simulate(speed), aeromanip.simulate(thrust)
    cols = [c for c in a.data if not c.startswith("w_")]  # speeds there, thrusts f_ here
    np.testing.assert_allclose(np.c_[[b.data[c] for c in cols]], np.c_[[a.data[c] for c in cols]], rtol=0, atol=1e-9)
    speeds = np.c_[[a.data[f"w_{i}"] for i in range(1, 7)]]
    thrusts = np.c_[[b.data[f"f_{i}"] for i in range(1, 7)]]
    kt = np.array([r.kt for r in y6.rotors])[:, None]
    np.testing.assert_allclose(thrusts, kt * speeds**2, rtol=1e-9)


BASE = 'duration = 1.0\ndt = 0.001\n[model]\npreset = "hexrotor-arm"\n[reference]\ncom_times = [0.0, 1.0]\n' \
       'com_points = [[0, 0, 0], [0.1, 0, 0]]\n[actuators]\ntime_constant = 0.0\n'
THRUST = '[[actuators.rotors]]\nposition = [0.2, 0, 0]\nmin_thrust = 0.1\nmax_thrust = 12.0\ntorque_per_thrust = 0.0125\n'


@pytest.mark.parametrize("rotor, message", [
    (THRUST.replace("min_thrust = 0.1\n", ""), r"actuators.rotors\[1\].min_thrust: missing key$"),
    (THRUST.replace("max_thrust = 12.0", "max_thrust = 0.05"), r"actuators.rotors\[1\].max_thrust: must be more than min_thrust \(0.1 N\), got 0.05"),
    (THRUST.replace("min_thrust = 0.1", "min_thrust = -1.0"), r"actuators.rotors\[1\].min_thrust: must not be negative"),
    (THRUST.replace("torque_per_thrust = 0.0125", 'torque_per_thrust = "cw"'), r"actuators.rotors\[1\].torque_per_thrust: must be a finite number, got 'cw'"),
    (THRUST + "kt = 1e-5\n", r"actuators.rotors\[1\]: give the speed model .* or the thrust model .*not both \(got kt with a thrust key\)"),
    ('[[actuators.rotors]]\nposition = [0.2, 0, 0]\nspin = 1\nkm = 1e-7\nmin_speed = 0\nmax_speed = 1000\n',
     r"actuators.rotors\[1\].kt: missing key \(or a thrust-only rotor: min_thrust, max_thrust, torque_per_thrust\)"),
])
def test_bad_thrust_rotor_keys_are_named(tmp_path, rotor, message):
    path = tmp_path / "s.toml"
    path.write_text(BASE + rotor)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(path)
