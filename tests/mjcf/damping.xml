<!-- dynval test file (hand-written): joint damping, friction loss and a spring. A hinge with damping 0.8 N m s/rad
     and frictionloss 0.1 N m, a slide with damping 3 N s/m and a spring (stiffness 50 N/m, springref 0.05 m).
     Passive forces only: M and g do not change. Explicit inertials; no geoms. nq = nv = 2. -->
<mujoco model="damping">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <body name="link" pos="0 0 0.3">
        <joint name="hinge" type="hinge" axis="0 0 1" damping="0.8" frictionloss="0.1"/>
        <inertial pos="0.1 0 0" mass="1.2" diaginertia="0.001 0.006 0.006"/>
        <body name="slider" pos="0.2 0 0">
          <joint name="slide" type="slide" axis="1 0 0" range="-0.1 0.1" damping="3" stiffness="50" springref="0.05"/>
          <inertial pos="0 0 0" mass="0.5" diaginertia="0.0002 0.0002 0.0002"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
