<!-- A quadrotor whose masses come partly from explicit inertials (the base 0.8 kg, the arm link
     0.2 kg) and partly from a geom (the battery welded below the base, 0.5 kg, by MuJoCo's
     inertiafromgeom="auto"): 1.5 kg in all. Issue 21: the MuJoCo engine flew it at 1.0 kg. -->
<mujoco model="geom_mass">
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="base" pos="0 0 1">
      <freejoint/>
      <inertial pos="0 0 0" mass="0.8" diaginertia="0.008 0.008 0.015"/>
      <body name="battery" pos="0 0 -0.04">
        <geom type="box" size="0.06 0.03 0.015" mass="0.5"/>
      </body>
      <body name="arm" pos="0.05 0 -0.05">
        <joint name="shoulder" type="hinge" axis="0 1 0"/>
        <inertial pos="0.1 0 -0.02" mass="0.2" diaginertia="0.0001 0.0008 0.0008"/>
        <site name="tip" pos="0.2 0 -0.05"/>
      </body>
    </body>
  </worldbody>
</mujoco>
