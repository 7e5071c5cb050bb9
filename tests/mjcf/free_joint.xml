<!-- dynval test file (hand-written): a free joint (floating base). A trunk with <freejoint/> (qpos: position,
     then the unit quaternion w x y z; qvel: linear velocity in world axes, angular velocity in body axes)
     placed at pos/quat, with a two-hinge leg. Explicit inertials (a full tensor on the trunk); no geoms.
     nq = 9, nv = 8. -->
<mujoco model="free_joint">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="trunk" pos="0 0 0.6" quat="0.9950041652780258 0 0 0.09983341664682815">
      <freejoint name="root"/>
      <inertial pos="0.01 0 0.02" mass="6" fullinertia="0.05 0.08 0.09 0.002 -0.001 0.003"/>
      <body name="thigh" pos="0.1 0.05 -0.05">
        <joint name="hip" type="hinge" axis="0 1 0" range="-1.5 1.5"/>
        <inertial pos="0 0 -0.1" mass="1" diaginertia="0.004 0.004 0.0006"/>
        <body name="shank" pos="0 0 -0.2">
          <joint name="knee" type="hinge" axis="0 1 0" range="-2.5 0"/>
          <inertial pos="0 0 -0.1" mass="0.4" diaginertia="0.0015 0.0015 0.0002"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
