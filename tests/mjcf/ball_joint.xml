<!-- dynval test file (hand-written): a ball joint. A 3-DOF spherical joint (qpos a unit quaternion w x y z,
     qvel the angular velocity in the child frame) holding a rod with an offset bob, below a hinge.
     Explicit inertials everywhere; no geoms. nq = 5, nv = 4. -->
<mujoco model="ball_joint">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <body name="upper" pos="0 0 1">
        <joint name="swing" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 -0.2" mass="1.5" diaginertia="0.02 0.02 0.003"/>
        <body name="lower" pos="0 0 -0.4">
          <joint name="shoulder" type="ball"/>
          <inertial pos="0.02 0 -0.25" quat="0.9659258262890683 0 0.25881904510252074 0" mass="0.8"
                    diaginertia="0.012 0.011 0.002"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
