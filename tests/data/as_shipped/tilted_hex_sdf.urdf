<?xml version="1.0"?>
<!-- Test file (ours), in the shape an SDF-to-URDF export gives a fully actuated tilted hexarotor
     with a two-joint arm: six propellers on revolute spin joints about their own z (limits
     +-1e16, effort and velocity -1: SDF's "no limit"), thin-rod rotor inertias, alternate tilts
     of +-0.35 rad about each arm; an IMU link fixed to the base (axis and an all-zero limit on
     its fixed joint) whose principal moments
     (1e-4, 1e-4, 1e-3) break the triangle inequality, though the base it is lumped into is
     physical. Made for tests/model/test_as_shipped.py. -->
<robot name="tilted_hex_sdf">
  <link name="base_link">
    <inertial>
      <origin xyz="0.002 -0.001 0.01" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.031" iyz="0" izz="0.055"/>
    </inertial>
  </link>
  <link name="imu_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="imu_joint" type="fixed">
    <child link="imu_link"/>
    <parent link="base_link"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0" effort="0" velocity="0"/>
  </joint>
  <link name="rotor_0">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="9.75e-06" ixy="0" ixz="0" iyy="0.000166704" iyz="0" izz="0.000167604"/>
    </inertial>
  </link>
  <joint name="rotor_0_joint" type="revolute">
    <child link="rotor_0"/>
    <parent link="base_link"/>
    <origin xyz="0.259808 0.150000 0.03" rpy="0.35 0 0.523599"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e+16" upper="1e+16" effort="-1" velocity="-1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="rotor_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="9.75e-06" ixy="0" ixz="0" iyy="0.000166704" iyz="0" izz="0.000167604"/>
    </inertial>
  </link>
  <joint name="rotor_1_joint" type="revolute">
    <child link="rotor_1"/>
    <parent link="base_link"/>
    <origin xyz="0.000000 0.300000 0.03" rpy="-0.35 0 1.570796"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e+16" upper="1e+16" effort="-1" velocity="-1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="rotor_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="9.75e-06" ixy="0" ixz="0" iyy="0.000166704" iyz="0" izz="0.000167604"/>
    </inertial>
  </link>
  <joint name="rotor_2_joint" type="revolute">
    <child link="rotor_2"/>
    <parent link="base_link"/>
    <origin xyz="-0.259808 0.150000 0.03" rpy="0.35 0 2.617994"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e+16" upper="1e+16" effort="-1" velocity="-1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="rotor_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="9.75e-06" ixy="0" ixz="0" iyy="0.000166704" iyz="0" izz="0.000167604"/>
    </inertial>
  </link>
  <joint name="rotor_3_joint" type="revolute">
    <child link="rotor_3"/>
    <parent link="base_link"/>
    <origin xyz="-0.259808 -0.150000 0.03" rpy="-0.35 0 3.665191"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e+16" upper="1e+16" effort="-1" velocity="-1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="rotor_4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="9.75e-06" ixy="0" ixz="0" iyy="0.000166704" iyz="0" izz="0.000167604"/>
    </inertial>
  </link>
  <joint name="rotor_4_joint" type="revolute">
    <child link="rotor_4"/>
    <parent link="base_link"/>
    <origin xyz="-0.000000 -0.300000 0.03" rpy="0.35 0 4.712389"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e+16" upper="1e+16" effort="-1" velocity="-1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="rotor_5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="9.75e-06" ixy="0" ixz="0" iyy="0.000166704" iyz="0" izz="0.000167604"/>
    </inertial>
  </link>
  <joint name="rotor_5_joint" type="revolute">
    <child link="rotor_5"/>
    <parent link="base_link"/>
    <origin xyz="0.259808 -0.150000 0.03" rpy="-0.35 0 5.759587"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e+16" upper="1e+16" effort="-1" velocity="-1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="arm_link_1">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00026" ixy="0" ixz="0" iyy="0.00026" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="arm_joint_1" type="revolute">
    <child link="arm_link_1"/>
    <parent link="base_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="-1" velocity="-1"/>
  </joint>
  <link name="arm_link_2">
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="0.00013" ixy="0" ixz="0" iyy="0.00013" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="arm_joint_2" type="revolute">
    <child link="arm_link_2"/>
    <parent link="arm_link_1"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="2" velocity="-1"/>
  </joint>
  <link name="end_effector"/>
  <joint name="end_effector_joint" type="fixed">
    <child link="end_effector"/>
    <parent link="arm_link_2"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
  </joint>
</robot>
