<?xml version="1.0"?>
<!-- Test model: a fixed-tilt hexarotor with a two-joint arm. Six propeller frames (no mass) on
     fixed joints, 0.25 m from the base z axis at 60-degree steps, 0.02 m above the base origin,
     each tilted about its arm (the radial direction) by +20 and -20 degrees alternately
     (rpy = (tilt, 0, arm angle)), so the thrust axes are not parallel and the rotors can hold
     the lateral force at zero. A motor-and-propeller link (0.1 kg point mass) sits on prop1's
     mount, an arm of two revolute joints about y hangs below the base, and a `wrist_camera`
     frame rides on the second link (for the moving-joint error). -->
<robot name="tilted_hex_arm">
  <link name="base">
    <inertial>
      <origin xyz="0.005 -0.003 0.01" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.032" ixy="0.0005" ixz="0" iyy="0.034" iyz="0" izz="0.06"/>
    </inertial>
  </link>
  <link name="prop1"/>
  <link name="prop2"/>
  <link name="prop3"/>
  <link name="prop4"/>
  <link name="prop5"/>
  <link name="prop6"/>
  <link name="motor1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <link name="wrist_camera"/>
  <link name="tip"/>
  <joint name="prop1_mount" type="fixed">
    <parent link="base"/>
    <child link="prop1"/>
    <origin xyz="0.2500000000 0.0000000000 0.02" rpy="0.3490658504 0 0.0000000000"/>
  </joint>
  <joint name="prop2_mount" type="fixed">
    <parent link="base"/>
    <child link="prop2"/>
    <origin xyz="0.1250000000 0.2165063509 0.02" rpy="-0.3490658504 0 1.0471975512"/>
  </joint>
  <joint name="prop3_mount" type="fixed">
    <parent link="base"/>
    <child link="prop3"/>
    <origin xyz="-0.1250000000 0.2165063509 0.02" rpy="0.3490658504 0 2.0943951024"/>
  </joint>
  <joint name="prop4_mount" type="fixed">
    <parent link="base"/>
    <child link="prop4"/>
    <origin xyz="-0.2500000000 0.0000000000 0.02" rpy="-0.3490658504 0 3.1415926536"/>
  </joint>
  <joint name="prop5_mount" type="fixed">
    <parent link="base"/>
    <child link="prop5"/>
    <origin xyz="-0.1250000000 -0.2165063509 0.02" rpy="0.3490658504 0 4.1887902048"/>
  </joint>
  <joint name="prop6_mount" type="fixed">
    <parent link="base"/>
    <child link="prop6"/>
    <origin xyz="0.1250000000 -0.2165063509 0.02" rpy="-0.3490658504 0 5.2359877560"/>
  </joint>
  <joint name="motor1_mount" type="fixed">
    <parent link="prop1"/>
    <child link="motor1"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="20"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="20"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="link2"/>
    <child link="wrist_camera"/>
    <origin xyz="0.02 0 -0.1" rpy="0 0 0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
  </joint>
</robot>
