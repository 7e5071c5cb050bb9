<!-- dynval test file (hand-written): a tendon and actuators, outside rigid-body dynamics. A two-hinge arm with a
     fixed tendon "coupling" (length shoulder - elbow) and three actuators: a motor on the shoulder (gear 50), a
     position servo on the elbow and a motor on the tendon. M, g and the passive forces do not depend on them;
     a reader must name the tendon and the actuators as not checked, never drop them silently.
     Explicit inertials; no geoms. nq = nv = 2, nu = 3. -->
<mujoco model="tendon_actuator">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <body name="upper" pos="0 0 0.5">
        <joint name="shoulder" type="hinge" axis="0 1 0" range="-3 3"/>
        <inertial pos="0.15 0 0" mass="2" diaginertia="0.002 0.016 0.016"/>
        <body name="fore" pos="0.3 0 0">
          <joint name="elbow" type="hinge" axis="0 1 0" range="-2.5 2.5"/>
          <inertial pos="0.12 0 0" mass="1" diaginertia="0.0008 0.005 0.005"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="coupling">
      <joint joint="shoulder" coef="1"/>
      <joint joint="elbow" coef="-1"/>
    </fixed>
  </tendon>
  <actuator>
    <motor name="shoulder_motor" joint="shoulder" gear="50"/>
    <position name="elbow_servo" joint="elbow" kp="100"/>
    <motor name="coupling_motor" tendon="coupling" gear="10"/>
  </actuator>
</mujoco>
