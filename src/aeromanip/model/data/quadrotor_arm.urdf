<?xml version="1.0"?>
<!--
  Quadrotor with a 3-joint arm. Base: 1.2 kg, J = diag(0.0123, 0.0123, 0.0224) kg m^2
  (typical of a 450 mm quadrotor with battery). The arm hangs 0.05 m below the base CoM:
  a yaw joint (z), then shoulder and elbow pitch joints (y); links of 0.12 kg and 0.10 kg,
  0.2 m long, modelled as thin cylinders of radius 0.01 m; a 0.05 kg gripper at the tip.
-->
<robot name="quadrotor_arm">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0123" ixy="0" ixz="0" iyy="0.0123" iyz="0" izz="0.0224"/>
    </inertial>
  </link>
  <link name="turret">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.000403" ixy="0" ixz="0" iyy="0.000403" iyz="0" izz="0.000006"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="0.10"/>
      <inertia ixx="0.000336" ixy="0" ixz="0" iyy="0.000336" iyz="0" izz="0.000005"/>
    </inertial>
  </link>
  <link name="gripper">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/>
    <child link="turret"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="5" velocity="10"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="link1"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="5" velocity="10"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="5" velocity="10"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="link2"/>
    <child link="gripper"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="gripper"/>
    <child link="tip"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>
</robot>
