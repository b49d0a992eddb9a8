<!-- A free body drawn with a mesh (the unit-cube STL, scaled) and a capsule; a collision box in group 3. -->
<mujoco model="cube">
  <asset><mesh name="cube" file="../meshes/cube.stl" scale="0.4 0.4 0.08"/></asset>
  <worldbody>
    <body name="body" pos="0 0 1">
      <freejoint/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.018"/>
      <geom type="mesh" mesh="cube" rgba="0.2 0.4 0.8 1" contype="0" conaffinity="0"/>
      <geom type="capsule" size="0.01 0.1" pos="0 0 -0.15" contype="0" conaffinity="0"/>
      <geom type="box" size="0.2 0.2 0.04" group="3"/>
    </body>
  </worldbody>
</mujoco>
