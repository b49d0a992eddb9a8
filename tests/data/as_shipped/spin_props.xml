<!-- Test file (ours): a quadrotor whose propellers are bodies on hinge spin joints about their
     own thrust axis, each carrying its thruster site on the axis (as detailed exports write
     them), and a one-joint arm. Made for tests/model/test_as_shipped.py. -->
<mujoco model="spin_props">
  <compiler autolimits="true"/>
  <worldbody>
    <body name="frame" pos="0 0 1">
      <freejoint/>
      <inertial pos="0 0 0.005" mass="1.4" diaginertia="0.014 0.015 0.026"/>
      <body name="prop1" pos="0.16 -0.16 0.03">
        <joint name="spin1" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-5 1e-5 1.9e-5"/>
        <site name="rotor1" pos="0 0 0.01"/>
      </body>
      <body name="prop2" pos="-0.16 -0.16 0.03">
        <joint name="spin2" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-5 1e-5 1.9e-5"/>
        <site name="rotor2" pos="0 0 0.01"/>
      </body>
      <body name="prop3" pos="-0.16 0.16 0.03">
        <joint name="spin3" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-5 1e-5 1.9e-5"/>
        <site name="rotor3" pos="0 0 0.01"/>
      </body>
      <body name="prop4" pos="0.16 0.16 0.03">
        <joint name="spin4" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-5 1e-5 1.9e-5"/>
        <site name="rotor4" pos="0 0 0.01"/>
      </body>
      <body name="arm" pos="0.05 0 -0.04">
        <joint name="shoulder" type="hinge" axis="0 1 0" range="-1.5 1.5"/>
        <inertial pos="0 0 -0.1" mass="0.15" diaginertia="5e-4 5e-4 1e-5"/>
        <site name="tool" pos="0 0 -0.2"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="thrust1" site="rotor1" gear="0 0 1 0 0 -0.016" ctrlrange="0 10"/>
    <motor name="thrust2" site="rotor2" gear="0 0 1 0 0 0.016" ctrlrange="0 10"/>
    <motor name="thrust3" site="rotor3" gear="0 0 1 0 0 -0.016" ctrlrange="0 10"/>
    <motor name="thrust4" site="rotor4" gear="0 0 1 0 0 0.016" ctrlrange="0 10"/>
    <motor name="shoulder_motor" joint="shoulder" ctrlrange="-2 2"/>
  </actuator>
</mujoco>
