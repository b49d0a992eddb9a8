<?xml version="1.0"?>
<!--
  Hexrotor (Y6) with the two-link arm of paper section 5, equations (54)-(56).
  Base: 1.5 kg, J0 = diag(0.0347, 0.0459, 0.0760) kg m^2, CoM at the base frame origin
  (roll and pitch inertia typical of a real hexacopter of about 0.55 m motor-to-motor diameter).
  The often-quoted Izz = 0.0977 breaks the triangle inequality Izz <= Ixx + Iyy = 0.0806, which
  every rigid body obeys; a flat vehicle has Izz a little below Ixx + Iyy (the difference is
  2 * integral of z^2 dm), so 0.0760 is used, i.e. a vertical spread of about 0.12 m r.m.s.
  Arm: joint 1 at the base origin, both joints about the base y axis; links l1 = l2 = 0.3 m,
  0.2 kg each, modelled as thin cylinders of radius 0.01 m along -z (a slender rod has
  I = m l^2/12 across its axis; the radius keeps the inertia positive definite).
  Link i frame sits at its joint; its CoM is l_i/2 down the link; the tip frame is l2 down link 2.
  The <visual> elements (a hub, the arm's cylinders, a ball at the tip) are for drawing only.
-->
<robot name="hexrotor_arm">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0347" ixy="0" ixz="0" iyy="0.0459" iyz="0" izz="0.0760"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.07" length="0.05"/></geometry>
      <material name="hub"><color rgba="0.3 0.3 0.35 1"/></material>
    </visual>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.001505" ixy="0" ixz="0" iyy="0.001505" iyz="0" izz="0.00001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.3"/></geometry>
      <material name="arm"><color rgba="0.85 0.55 0.1 1"/></material>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.001505" ixy="0" ixz="0" iyy="0.001505" iyz="0" izz="0.00001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.3"/></geometry>
      <material name="arm"><color rgba="0.85 0.55 0.1 1"/></material>
    </visual>
  </link>
  <link name="tip">
    <visual>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="tool"><color rgba="0.8 0.15 0.15 1"/></material>
    </visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="10" velocity="20"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="10" velocity="20"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
</robot>
