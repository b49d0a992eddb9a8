<?xml version="1.0"?>
<!-- Test file (ours), in the shape a simulator export gives: a massless 'world' root, then a
     virtual positioning chain of massless links on prismatic x, y, z and revolute yaw joints
     (effort and velocity 0) up to 'base_link', which carries the quadrotor and a one-joint
     gimbal. Made for tests/model/test_as_shipped.py. -->
<robot name="virtual_chain">
  <link name="world"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>
  <link name="base_z_link"/>
  <joint name="base_x_joint" type="prismatic">
    <parent link="world"/><child link="base_x_link"/>
    <axis xyz="1 0 0"/><limit lower="-100" upper="100" effort="0" velocity="0"/>
  </joint>
  <joint name="base_y_joint" type="prismatic">
    <parent link="base_x_link"/><child link="base_y_link"/>
    <axis xyz="0 1 0"/><limit lower="-100" upper="100" effort="0" velocity="0"/>
  </joint>
  <joint name="base_z_joint" type="prismatic">
    <parent link="base_y_link"/><child link="base_z_link"/>
    <axis xyz="0 0 1"/><limit lower="-100" upper="100" effort="0" velocity="0"/>
  </joint>
  <joint name="base_yaw_joint" type="continuous">
    <parent link="base_z_link"/><child link="base_link"/>
    <axis xyz="0 0 1"/><limit effort="0" velocity="0"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.021" ixy="0.0002" ixz="0" iyy="0.022" iyz="0" izz="0.04"/>
    </inertial>
  </link>
  <link name="gimbal_link">
    <inertial>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.00008"/>
    </inertial>
  </link>
  <joint name="gimbal_joint" type="revolute">
    <parent link="base_link"/><child link="gimbal_link"/>
    <origin xyz="0.1 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="1" velocity="5"/>
  </joint>
</robot>
