<?xml version="1.0"?>
<!-- Test model: the patterns of aerial-manipulator URDFs as published (ROS/Gazebo exports): a
     massless base_link with its inertia on a fixed child, zero-mass <inertial> blocks on
     propeller, camera and end-effector frames, point-mass motors (mass, no inertia), '__' in
     link names, a tilted continuous wrist, a prismatic gripper finger, and joint limits, effort,
     damping and friction. -->
<robot name="shipped_patterns">
  <link name="base__link"/>
  <link name="base_inertia">
    <inertial>
      <origin xyz="0.003 -0.002 0.012" rpy="0 0 0.2"/>
      <mass value="1.6"/>
      <inertia ixx="0.021" ixy="0.0004" ixz="0" iyy="0.024" iyz="-0.0003" izz="0.039"/>
    </inertial>
  </link>
  <joint name="base_link__base_inertia" type="fixed">
    <parent link="base__link"/><child link="base_inertia"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="motor_0"><inertial><mass value="0.06"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="motor_1"><inertial><mass value="0.06"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="motor_2"><inertial><mass value="0.06"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="motor_3"><inertial><mass value="0.06"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="motor_0_joint" type="fixed"><parent link="base__link"/><child link="motor_0"/><origin xyz="0.16 -0.16 0.02" rpy="0 0 -0.785398"/></joint>
  <joint name="motor_1_joint" type="fixed"><parent link="base__link"/><child link="motor_1"/><origin xyz="-0.16 0.16 0.02" rpy="0 0 2.356194"/></joint>
  <joint name="motor_2_joint" type="fixed"><parent link="base__link"/><child link="motor_2"/><origin xyz="0.16 0.16 0.02" rpy="0 0 0.785398"/></joint>
  <joint name="motor_3_joint" type="fixed"><parent link="base__link"/><child link="motor_3"/><origin xyz="-0.16 -0.16 0.02" rpy="0 0 -2.356194"/></joint>
  <link name="prop__0"><inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="prop__0_joint" type="fixed"><parent link="motor_0"/><child link="prop__0"/><origin xyz="0 0 0.03"/></joint>
  <link name="camera_link"><inertial><mass value="0.0"/><origin xyz="0 0 0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="camera_joint" type="fixed"><parent link="base__link"/><child link="camera_link"/><origin xyz="0.1 0 -0.03" rpy="0 0.5 0"/></joint>

  <link name="arm_link_1">
    <inertial>
      <origin xyz="0 0 -0.07"/>
      <mass value="0.12"/>
      <inertia ixx="2.1e-4" ixy="0" ixz="1e-6" iyy="2.0e-4" iyz="0" izz="1.2e-5"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base__link"/><child link="arm_link_1"/>
    <origin xyz="0.02 0 -0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="6.0" velocity="4.0"/>
    <dynamics damping="0.02" friction="0.01"/>
  </joint>
  <link name="arm_link_2">
    <inertial>
      <origin xyz="0.06 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="8e-6" ixy="0" ixz="0" iyy="1.1e-4" iyz="0" izz="1.1e-4"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="arm_link_1"/><child link="arm_link_2"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="3.0" velocity="5.0"/>
    <dynamics damping="0.01" friction="0.005"/>
  </joint>
  <link name="wrist_mount"><inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="wrist_mount_joint" type="fixed"><parent link="arm_link_2"/><child link="wrist_mount"/><origin xyz="0.12 0 0" rpy="0.3 0 0"/></joint>
  <link name="gripper_base">
    <inertial>
      <origin xyz="0.02 0 0.005"/>
      <mass value="0.05"/>
      <inertia ixx="1.2e-5" ixy="1e-7" ixz="0" iyy="1.0e-5" iyz="0" izz="9e-6"/>
    </inertial>
  </link>
  <joint name="wrist" type="continuous">
    <parent link="wrist_mount"/><child link="gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0.2 0"/>
    <limit effort="1.0" velocity="6.0"/>
  </joint>
  <link name="finger"><inertial><origin xyz="0.01 0 0"/><mass value="0.01"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="2e-7"/></inertial></link>
  <joint name="finger_slide" type="prismatic">
    <parent link="gripper_base"/><child link="finger"/>
    <origin xyz="0.04 0 0" rpy="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.03" effort="5.0" velocity="0.1"/>
  </joint>
  <link name="ee__tip"><inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="ee__tip_joint" type="fixed"><parent link="gripper_base"/><child link="ee__tip"/><origin xyz="0.06 0 0"/></joint>
</robot>
