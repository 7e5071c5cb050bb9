<!-- dynval test file (hand-written): default classes. Joint attributes come from <default class=...>:
     class "arm" (hinge about y, range -2 2, damping 0.5, armature 0.02) for both joints, the nested class "wrist"
     overriding axis (x) and armature (0.005); "wrist" is applied by childclass on the hand body. Explicit
     inertials; no geoms. nq = nv = 3. -->
<mujoco model="default_classes">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <default>
    <default class="arm">
      <joint type="hinge" axis="0 1 0" range="-2 2" damping="0.5" armature="0.02"/>
      <default class="wrist">
        <joint axis="1 0 0" armature="0.005"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="base">
      <body name="upper" pos="0 0 0.4">
        <joint name="shoulder" class="arm"/>
        <inertial pos="0 0 0.15" mass="2" diaginertia="0.016 0.016 0.002"/>
        <body name="fore" pos="0 0 0.3">
          <joint name="elbow" class="arm"/>
          <inertial pos="0 0 0.12" mass="1" diaginertia="0.005 0.005 0.0008"/>
          <body name="hand" pos="0 0 0.25" childclass="wrist">
            <joint name="wrist"/>
            <inertial pos="0 0 0.05" mass="0.4" diaginertia="0.0004 0.0004 0.0002"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
