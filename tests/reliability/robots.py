"""Small description files shared by the reliability tests: a one-joint URDF (base 1.5 kg, arm
0.2 kg) and a one-joint MJCF (drone 1 kg, arm 0.1 kg), and a small scenario file naming a model."""

from pathlib import Path

URDF = """<robot name="r">
  <link name="base"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.5"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.04"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="0.2"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="3"/><dynamics damping="0.01" friction="0.0"/></joint>
</robot>
"""

MJCF = """<mujoco><worldbody><body name="drone"><freejoint/>
  <inertial pos="0 0 0" mass="1.0" diaginertia="0.01 0.01 0.02"/>
  <body name="arm" pos="0 0 -0.05"><joint name="j" type="hinge" axis="0 1 0"/>
    <inertial pos="0.1 0 0" mass="0.1" diaginertia="0.001 0.001 0.001"/></body>
</body></worldbody></mujoco>"""

TOML = """duration = 0.2
dt = 0.001
[model]
{model}
[reference]
com_times = [0.0, 0.2]
com_points = [[0, 0, 0], [0.01, 0, 0]]
{extra}"""


def scenario_file(folder: Path, model: str = 'preset = "hexrotor-arm"', extra: str = "", name: str = "s.toml") -> Path:
    """``folder/name``: a 0.2 s scenario of ``model`` (the [model] table's lines) with ``extra``
    appended (after the [reference] keys: more of them, or further tables)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(TOML.format(model=model, extra=extra))
    return path
