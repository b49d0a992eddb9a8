"""[plant] and [sensors] in scenario files: read into the frozen specs, and errors that name the
file and the key (links named as in the description, the unknown ones listed)."""

import textwrap
from pathlib import Path

import numpy as np
import pytest

from aeromanip.experiment import PayloadSpec, ScenarioError, build, load_scenario

URDF = Path(__file__).parents[1] / "data" / "zoo" / "example-robot-data" / "hextilt_flying_arm_5.urdf"
HEAD = f"""
duration = 1.0
dt = 0.002
[model]
urdf = "{URDF}"
base_link = "hextilt__base_link"
[reference]
com_times = [0.0, 1.0]
com_points = [[0, 0, 0], [0.1, 0, 0]]
"""
PLANT = """
[plant]
engine = "mujoco"
mass_scale = { hextilt__base_link = 1.1 }
inertia_scale = 1.2
com_shift = { hextilt__base_link = [0.01, 0.0, 0.0] }
joint_friction = true
[plant.wind]
force = [1.0, 0.0, 0.0]
turbulence = 0.5
seed = 4
[[plant.payload]]
frame = "flying_arm_5__gripper"
mass = 0.05
time = 0.5
[sensors]
position = 0.001
attitude = 0.0087
seed = 2
"""


def write(tmp_path, text):
    path = tmp_path / "s.toml"
    path.write_text(textwrap.dedent(HEAD + text))
    return path


def test_the_issue_example_reads_into_the_specs(tmp_path):
    sc = load_scenario(write(tmp_path, PLANT))
    p = sc.plant
    assert p.engine == "mujoco" and p.joint_friction and p.inertia_scale == 1.2
    assert p.mass_scale == (("hextilt__base_link", 1.1),) and p.com_shift == (("hextilt__base_link", (0.01, 0.0, 0.0)),)
    assert p.wind.force == (1.0, 0.0, 0.0) and p.wind.turbulence == 0.5 and p.wind.seed == 4
    assert p.payload == (PayloadSpec("flying_arm_5__gripper", 0.05, 0.5),)
    assert sc.sensors.position == 0.001 and sc.sensors.velocity == 0.0 and sc.sensors.seed == 2


def test_the_plant_model_is_the_description_varied(tmp_path):
    exp = build(load_scenario(write(tmp_path, PLANT.replace('engine = "mujoco"', 'engine = "aeromanip"'))))
    model, (t_pick, picked) = exp.plant.model, exp.plant.payloads[0]
    nominal = exp.model.description.bodies["hextilt__base_link"]
    base = model.description.bodies["hextilt__base_link"]
    assert base.mass == pytest.approx(1.1 * nominal.mass)
    np.testing.assert_allclose(base.inertia, 1.1 * 1.2 * nominal.inertia)
    np.testing.assert_allclose(base.com, nominal.com + [0.01, 0, 0])
    assert t_pick == 0.5 and picked.total_mass == pytest.approx(model.total_mass + 0.05)
    assert exp.controller.model is exp.model  # the law keeps its own model
    assert {"true_com_x", "true_com_y", "true_com_z"} <= set(exp.loop.names)
    assert exp.plant.noise.size == 22 and exp.plant.noise[3] == 0.0087 and exp.plant.noise[10] == 0.0


def test_a_plant_table_even_empty_makes_the_plant_parametric(tmp_path):
    """No [plant]: the law's model is the plant, numbers compiled in; [plant] on the aeromanip
    engine: the plant's parameters are loop inputs; on MuJoCo: the models as built."""
    assert load_scenario(write(tmp_path, "")).plant is None
    assert build(load_scenario(write(tmp_path, ""))).plant is None
    exp = build(load_scenario(write(tmp_path, "[plant]\n")))
    assert exp.plant.parameters is not None and exp.loop.nplant == exp.plant.nparameters > 0
    np.testing.assert_array_equal(exp.plant_parameters()[:-4], exp.model.inertial_parameters)
    mujoco = build(load_scenario(write(tmp_path, '[plant]\nengine = "mujoco"\n')))
    assert mujoco.plant.parameters is None and mujoco.loop.nplant == 0


@pytest.mark.parametrize("text,message", [
    ('[plant]\nengine = "bullet"', r"plant.engine: unknown engine 'bullet' \(known: aeromanip, mujoco\)"),
    ("[plant]\nmass_scale = { wing = 1.1 }", r"plant.mass_scale.wing: no link 'wing' in .*\(links: hextilt__base_link, "),
    ("[plant]\ncom_shift = { hextilt__base_link = [0.01, 0.0] }", r"plant.com_shift.hextilt__base_link: must have 3 entries"),
    ("[plant]\ninertia_scale = -1", r"plant.inertia_scale: must be positive"),
    ("[plant.wind]\ngust = 1.0", r"plant.wind.gust: unknown key"),
    ("[plant.wind]\nturbulence = -1.0", r"plant.wind.turbulence: must not be negative"),
    ('[[plant.payload]]\nframe = "tip"\nmass = 0.1', r"plant.payload\[1\].time: missing key"),
    ('[[plant.payload]]\nframe = "claw"\nmass = 0.1\ntime = 0.5', r"plant.payload\[1\].frame: no link 'claw'"),
    ("[sensors]\nposition = -0.001", r"sensors.position: must not be negative"),
    ("[sensors]\nlidar = 0.1", r"sensors.lidar: unknown key"),
])
def test_errors_name_the_file_and_the_key(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError, match=rf"{path}: {message}"):
        build(load_scenario(path))
