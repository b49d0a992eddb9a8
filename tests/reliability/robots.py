"""Small description files shared by the reliability tests: a one-joint URDF (base 1.5 kg, arm
0.2 kg) and a one-joint MJCF (drone 1 kg, arm 0.1 kg)."""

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
