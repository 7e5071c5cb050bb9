<!-- dynval test file (hand-written): armature. Two hinges with armature (reflected rotor inertia, kg m^2,
     added to M's diagonal by MuJoCo, as Pinocchio's model.armature is): 0.25 on shoulder, 0.04 on elbow.
     Explicit inertials; no geoms. nq = nv = 2. -->
<mujoco model="armature">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <body name="upper" pos="0 0 0.5">
        <joint name="shoulder" type="hinge" axis="0 1 0" range="-3 3" armature="0.25"/>
        <inertial pos="0.15 0 0" mass="2" diaginertia="0.002 0.016 0.016"/>
        <body name="fore" pos="0.3 0 0">
          <joint name="elbow" type="hinge" axis="0 1 0" range="-2.5 2.5" armature="0.04"/>
          <inertial pos="0.12 0 0" mass="1" diaginertia="0.0008 0.005 0.005"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
