<!-- A quadrotor in the pattern of Skydio X2 (mujoco_menagerie, skydio_x2/x2.xml): a free body,
     thrusters as site motors with gear = (force axis, yaw-torque coefficient) and ctrlrange on
     thrust, set by a default class (yaw signs as corrected by mujoco_menagerie PR #220); inertia
     from the geoms; a floor and a static post that are not part of the vehicle; the actuators come
     from an included file. Written for the tests. -->
<mujoco model="quad_x2">
  <compiler angle="degree" inertiafromgeom="true"/>
  <default>
    <default class="x2">
      <geom density="0"/>
      <motor ctrlrange="0 13"/>
      <site group="5"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="post" pos="2 0 0.5">
      <geom type="box" size="0.05 0.05 0.5" mass="3"/>
    </body>
    <body name="x2" pos="0 0 0.3" euler="0 0 30" childclass="x2">
      <freejoint name="root"/>
      <geom name="hull" type="box" size="0.06 0.027 0.02" pos="0.04 0 0.02" mass="0.6"/>
      <geom name="battery" type="box" size="0.05 0.03 0.015" pos="-0.02 0 -0.01" euler="0 10 0" mass="0.35"/>
      <geom name="arm1" type="capsule" fromto="0 0 0.03 -0.14 -0.18 0.05" size="0.01" mass="0.05"/>
      <geom name="arm2" type="capsule" fromto="0 0 0.03 -0.14 0.18 0.05" size="0.01" mass="0.05"/>
      <geom name="arm3" type="capsule" fromto="0 0 0.03 0.14 0.18 0.08" size="0.01" mass="0.05"/>
      <geom name="arm4" type="capsule" fromto="0 0 0.03 0.14 -0.18 0.08" size="0.01" mass="0.05"/>
      <geom type="cylinder" size="0.02 0.01" pos="-0.14 -0.18 0.05" mass="0.04"/>
      <geom type="cylinder" size="0.02 0.01" pos="-0.14 0.18 0.05" mass="0.04"/>
      <geom type="cylinder" size="0.02 0.01" pos="0.14 0.18 0.08" mass="0.04"/>
      <geom type="cylinder" size="0.02 0.01" pos="0.14 -0.18 0.08" mass="0.04"/>
      <site name="imu" pos="0 0 0.02"/>
      <site name="thrust1" pos="-0.14 -0.18 0.05"/>
      <site name="thrust2" pos="-0.14 0.18 0.05"/>
      <site name="thrust3" pos="0.14 0.18 0.08"/>
      <site name="thrust4" pos="0.14 -0.18 0.08"/>
    </body>
  </worldbody>
  <include file="quad_x2_actuators.xml"/>
</mujoco>
