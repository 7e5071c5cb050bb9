<!-- dynval test file (hand-written): a fragment for <include>: a worldbody with one hinge pendulum (1 kg at 0.5 m,
     a small inertia about its CoM). Included by ../include_inside.xml (inside the folder: allowed) and by
     ../broken/include_outside.xml (outside that file's folder: to be refused by dynval). -->
<mujoco>
  <worldbody>
    <body name="pivot">
      <body name="rod" pos="0 0 1">
        <joint name="hinge" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 -0.5" mass="1" diaginertia="0.001 0.001 0.0001"/>
      </body>
    </body>
  </worldbody>
</mujoco>
