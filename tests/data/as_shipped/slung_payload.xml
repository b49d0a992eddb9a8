<!-- Test file (ours): a quadrotor with four site thrusters and a payload slung from it on its own
     free joint (a spatial tendon of limited length between them), as slung-load and reference-copy
     scenes are written; the vehicle's free joint has damping (MuJoCo's drag on the whole body).
     Made for tests/model/test_as_shipped.py. -->
<mujoco model="slung_payload">
  <compiler autolimits="true"/>
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="quad" pos="0 0 1">
      <joint name="quad_free" type="free" damping="0.02"/>
      <inertial pos="0.005 0 0.01" mass="1.2" diaginertia="0.012 0.013 0.022"/>
      <geom type="box" size="0.1 0.1 0.02" contype="0" conaffinity="0"/>
      <site name="hook" pos="0 0 -0.03"/>
      <site name="rotor1" pos="0.15 -0.15 0.02"/>
      <site name="rotor2" pos="-0.15 -0.15 0.02"/>
      <site name="rotor3" pos="-0.15 0.15 0.02"/>
      <site name="rotor4" pos="0.15 0.15 0.02"/>
    </body>
    <body name="payload" pos="0 0 0.5">
      <freejoint name="payload_free"/>
      <inertial pos="0 0 0" mass="0.2" diaginertia="0.0002 0.0002 0.0002"/>
      <geom type="sphere" size="0.04" contype="0" conaffinity="0"/>
      <site name="eye" pos="0 0 0.04"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="rope" limited="true" range="0 0.5">
      <site site="hook"/>
      <site site="eye"/>
    </spatial>
  </tendon>
  <actuator>
    <motor name="thrust1" site="rotor1" gear="0 0 1 0 0 -0.016" ctrlrange="0 9"/>
    <motor name="thrust2" site="rotor2" gear="0 0 1 0 0 0.016" ctrlrange="0 9"/>
    <motor name="thrust3" site="rotor3" gear="0 0 1 0 0 -0.016" ctrlrange="0 9"/>
    <motor name="thrust4" site="rotor4" gear="0 0 1 0 0 0.016" ctrlrange="0 9"/>
  </actuator>
</mujoco>
