<?xml version="1.0"?>
<!-- A vehicle drawn with meshes: a unit-cube STL (binary ../meshes/cube.stl, found as package "replay";
     ASCII cube_ascii.stl by a relative path)
     scaled into a flat body and into the arm; a box at the arm's end; the tool has no visual. -->
<robot name="cube_arm">
  <material name="body"><color rgba="0.2 0.4 0.8 1"/></material>
  <link name="body">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.018"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://replay/meshes/cube.stl" scale="0.4 0.4 0.08"/></geometry>
      <material name="body"/>
    </visual>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 -0.12"/>
      <mass value="0.1"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.00001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.12"/>
      <geometry><mesh filename="../meshes/cube_ascii.stl" scale="0.03 0.03 0.24"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 -0.24"/>
      <geometry><box size="0.06 0.06 0.03"/></geometry>
      <material name="end"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <link name="tool"/>
  <joint name="pitch" type="revolute">
    <parent link="body"/>
    <child link="arm"/>
    <origin xyz="0 0 -0.04"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="10"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="arm"/>
    <child link="tool"/>
    <origin xyz="0.05 0 -0.3"/>
  </joint>
</robot>
