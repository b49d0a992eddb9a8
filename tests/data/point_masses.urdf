<?xml version="1.0"?>
<!-- A base with a two-axis arm as URDFs often write it: the first link on its joint is massless
     (the mass sits behind the second joint), the second a point mass (inertia all zero). MuJoCo
     compiles neither as written ("mass and inertia of moving bodies must be larger than
     mjMINVAL", "inertia must have positive eigenvalues"). -->
<robot name="point_masses">
  <link name="base">
    <inertial><origin xyz="0 0 0"/><mass value="1.2"/><inertia ixx="0.012" iyy="0.012" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="yaw_link"/>
  <link name="ball">
    <inertial><origin xyz="0.15 0 0"/><mass value="0.3"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="yaw" type="continuous">
    <parent link="base"/><child link="yaw_link"/><origin xyz="0 0 -0.05"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="pitch" type="continuous">
    <parent link="yaw_link"/><child link="ball"/><origin xyz="0 0 -0.02"/><axis xyz="0 1 0"/>
  </joint>
</robot>
