<!-- dynval test file (hand-written): slide joints. A carriage on a limited slide along x carrying a hinge,
     and a vertical slide (gravity loads it with the mass it lifts). Explicit inertials; no geoms. nq = nv = 3. -->
<mujoco model="slide_joint">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="rail">
      <body name="carriage" pos="0 0 0.1">
        <joint name="travel" type="slide" axis="1 0 0" range="-0.5 0.5"/>
        <inertial pos="0 0 0" mass="4" diaginertia="0.02 0.03 0.04"/>
        <body name="arm" pos="0 0 0.05">
          <joint name="turn" type="hinge" axis="0 0 1"/>
          <inertial pos="0.15 0 0" mass="1" diaginertia="0.001 0.008 0.008"/>
          <body name="lift" pos="0.3 0 0">
            <joint name="lift" type="slide" axis="0 0 1" range="0 0.2"/>
            <inertial pos="0 0 0.02" mass="0.5" diaginertia="0.0004 0.0004 0.0002"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
