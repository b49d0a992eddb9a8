<!-- A fixed-tilt hexarotor: thruster sites tilted +-20 degrees about their arms (given by euler,
     zaxis or axisangle), gears with a non-unit force and one along the site's x axis, thrust limited
     by ctrlrange and forcerange; a full inertia tensor and a welded battery body. For the tests. -->
<mujoco model="tilted_hex">
  <compiler angle="degree"/>
  <worldbody>
    <body name="hex" pos="0 0 1">
      <freejoint/>
      <inertial pos="0.01 -0.005 0.02" mass="2.1" fullinertia="0.031 0.029 0.052 0.0012 -0.0008 0.0005"/>
      <site name="imu" pos="0.02 0 0.03" euler="0 0 45"/>
      <site name="r1" pos="0.3 0 0" euler="0 0 0"/>
      <site name="r2" pos="0.15 0.2598076211 0" zaxis="0.2962417 0.1710353 0.9396926"/>
      <site name="r3" pos="-0.15 0.2598076211 0" axisangle="-0.5 0.8660254 0 20"/>
      <site name="r4" pos="-0.3 0 0" euler="0 -20 0"/>
      <site name="r5" pos="-0.15 -0.2598076211 0" zaxis="0.1710353 -0.2962417 0.9396926"/>
      <site name="r6" pos="0.15 -0.2598076211 0" euler="0 -70 0"/>
      <body name="battery" pos="0 0 -0.05" euler="10 0 25">
        <inertial pos="0 0.01 0" quat="0.9238795 0 0.3826834 0" mass="0.6" diaginertia="0.002 0.001 0.0025"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" site="r1" gear="0 0 2 0 0 0.03" ctrlrange="0 5"/>
    <motor name="m2" site="r2" gear="0 0 2 0 0 -0.03" ctrlrange="0 5"/>
    <motor name="m3" site="r3" gear="0 0 2 0 0 0.03" ctrlrange="0 5" forcerange="0 4"/>
    <motor name="m4" site="r4" gear="0 0 2 0 0 -0.03" ctrlrange="0 5"/>
    <motor name="m5" site="r5" gear="0 0 2 0 0 0.03" ctrlrange="0 5"/>
    <motor name="m6" site="r6" gear="1 0 0 0.015 0 0" ctrlrange="0.5 10"/>
  </actuator>
</mujoco>
