<?xml version="1.0"?>
<!-- Test model: a base with two arms (branching tree), CoM offsets, rotated joint frames,
     tilted axes, off-diagonal and rotated inertias, and a massive link on a fixed joint. -->
<robot name="branching">
  <link name="base">
    <inertial>
      <origin xyz="0.02 -0.01 0.03" rpy="0.1 -0.2 0.3"/>
      <mass value="1.3"/>
      <inertia ixx="0.031" ixy="0.002" ixz="-0.001" iyy="0.027" iyz="0.0015" izz="0.05"/>
    </inertial>
  </link>
  <link name="a1">
    <inertial>
      <origin xyz="0.01 0.02 -0.08" rpy="0.3 0.1 -0.4"/>
      <mass value="0.21"/>
      <inertia ixx="0.0009" ixy="0.0001" ixz="0.00005" iyy="0.0008" iyz="-0.00002" izz="0.0003"/>
    </inertial>
  </link>
  <link name="a2">
    <inertial>
      <origin xyz="0.05 -0.01 0.02" rpy="0 0 0"/>
      <mass value="0.17"/>
      <inertia ixx="0.0004" ixy="-0.00003" ixz="0.00002" iyy="0.0006" iyz="0.00001" izz="0.0005"/>
    </inertial>
  </link>
  <link name="b1">
    <inertial>
      <origin xyz="-0.03 0 -0.05" rpy="0 0.2 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.0005" ixy="0" ixz="0.00004" iyy="0.0005" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <link name="b_camera">
    <inertial>
      <origin xyz="0.01 0.01 0.0" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="0.00005" ixy="0.000001" ixz="0" iyy="0.00004" iyz="0" izz="0.00003"/>
    </inertial>
  </link>
  <link name="b2">
    <inertial>
      <origin xyz="0 0.04 -0.02" rpy="-0.5 0 0.2"/>
      <mass value="0.11"/>
      <inertia ixx="0.0002" ixy="0.00001" ixz="0" iyy="0.00025" iyz="0.00002" izz="0.00015"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="a_shoulder" type="revolute">
    <parent link="base"/><child link="a1"/>
    <origin xyz="0.1 0.05 -0.04" rpy="0.2 0.1 -0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="a_elbow" type="revolute">
    <parent link="a1"/><child link="a2"/>
    <origin xyz="0.0 0.01 -0.16" rpy="-0.4 0.3 0.5"/>
    <axis xyz="0.3 0.8 -0.2"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="b_shoulder" type="revolute">
    <parent link="base"/><child link="b1"/>
    <origin xyz="-0.1 -0.05 -0.03" rpy="0 -0.3 2.0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="b_camera_mount" type="fixed">
    <parent link="b1"/><child link="b_camera"/>
    <origin xyz="0.02 0 -0.06" rpy="0.4 0 0.1"/>
  </joint>
  <joint name="b_wrist" type="revolute">
    <parent link="b_camera"/><child link="b2"/>
    <origin xyz="0 0 -0.04" rpy="0 0.6 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="a2"/><child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.3"/>
  </joint>
</robot>
