<!-- A quadrotor with thrusters in the Skydio X2 pattern carrying a branching arm: a limited hinge
     whose anchor is off the body origin, an unlimited hinge about a skew axis, a slide with a tip
     site, a welded mount with a gimbal hinge on an unnamed body and an unnamed joint; damping,
     friction loss, actuatorfrcrange and joint motors. Inertias from explicit inertials and geoms. -->
<mujoco model="quad_arm">
  <compiler angle="degree" autolimits="true"/>
  <default>
    <motor ctrlrange="0 12"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="base" pos="0 0 1">
      <freejoint name="root"/>
      <inertial pos="0.005 0 0.01" mass="1.4" diaginertia="0.012 0.011 0.02"/>
      <site name="p1" pos="0.18 0.18 0.02"/>
      <site name="p2" pos="-0.18 0.18 0.02"/>
      <site name="p3" pos="-0.18 -0.18 0.02"/>
      <site name="p4" pos="0.18 -0.18 0.02"/>
      <body name="shoulder_link" pos="0.03 0 -0.05" euler="0 0 15">
        <joint name="shoulder" type="hinge" axis="0 1 0" pos="0 0 0.02" range="-90 90" damping="0.1" frictionloss="0.05" actuatorfrcrange="-3 3"/>
        <geom type="capsule" fromto="0 0 0 0.15 0 0" size="0.012" mass="0.12"/>
        <body name="upper" pos="0.15 0 0" euler="0 30 0">
          <joint name="elbow" type="hinge" axis="1 1 0" pos="0.01 0 0.03"/>
          <inertial pos="0.06 0.005 0" quat="0.9659258 0 0 0.2588190" mass="0.08" diaginertia="0.0002 0.0001 0.00025"/>
          <body name="slider" pos="0.12 0 0">
            <joint name="extend" type="slide" axis="1 0 -1" pos="0.02 0.01 0" range="0 0.1" damping="0.3"/>
            <geom type="box" size="0.02 0.01 0.01" pos="0.02 0 0" mass="0.05"/>
            <site name="tip" pos="0.05 0 0"/>
          </body>
        </body>
      </body>
      <body name="mount" pos="-0.04 0 -0.03" euler="0 0 90">
        <geom type="box" size="0.01 0.01 0.01" mass="0.02"/>
        <body pos="0 0 -0.02">
          <joint type="hinge" axis="0 0 1" pos="0.005 0 0"/>
          <geom type="sphere" size="0.02" pos="0.01 0 -0.01" mass="0.06"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="t1" site="p1" gear="0 0 1 0 0 -0.016"/>
    <motor name="t2" site="p2" gear="0 0 1 0 0 0.016"/>
    <motor name="t3" site="p3" gear="0 0 1 0 0 -0.016"/>
    <motor name="t4" site="p4" gear="0 0 1 0 0 0.016"/>
    <motor name="shoulder_motor" joint="shoulder" gear="2" ctrlrange="-1 1"/>
    <motor name="elbow_motor" joint="elbow" ctrlrange="-10 10" forcerange="-0.5 0.5"/>
  </actuator>
</mujoco>
