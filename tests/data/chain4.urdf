<?xml version="1.0"?>
<!-- Test model: a 4-joint arm with a tilted-axis joint, a branch at link1, off-diagonal inertias,
     CoM offsets, rotated joint frames and a massive link on a fixed joint. -->
<robot name="chain4">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0.5"/>
      <mass value="2.0"/>
      <inertia ixx="0.04" ixy="0.001" ixz="0" iyy="0.05" iyz="-0.002" izz="0.08"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0.0002" iyy="0.0012" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.0001" ixy="0" ixz="0.00001" iyy="0.0002" iyz="0" izz="0.00015"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.04 0.01 -0.02" rpy="0 -0.3 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.00008" ixy="0.000005" ixz="0" iyy="0.0001" iyz="0.000003" izz="0.00006"/>
    </inertial>
  </link>
  <link name="side">
    <inertial>
      <origin xyz="0 0.03 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00002" iyz="0" izz="0.00003"/>
    </inertial>
  </link>
  <link name="sensor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="body"/><child link="link1"/>
    <origin xyz="0.05 0 -0.05" rpy="0 0 0.7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="forearm"/>
    <origin xyz="0 0 -0.2" rpy="0.3 0 0"/>
    <axis xyz="1 0 0.2"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="forearm"/><child link="link3"/>
    <origin xyz="0.05 0 0" rpy="0 0.4 -0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link1"/><child link="side"/>
    <origin xyz="0 0.05 -0.1" rpy="1.0 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="sensor_mount" type="fixed">
    <parent link="link3"/><child link="sensor"/>
    <origin xyz="0.08 0 0" rpy="0 0 1.0"/>
  </joint>
</robot>
