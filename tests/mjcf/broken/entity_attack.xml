<?xml version="1.0"?>
<!DOCTYPE mujoco [
  <!ENTITY a "aaaaaaaaaa">
  <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
  <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
]>
<!-- dynval test file (hand-written), broken on purpose: an XML entity attack (nested entity expansion, the
     "billion laughs" shape, kept to 1000 characters here). MuJoCo 4.1 compiles it without expanding anything
     (measured: the model is named "&c;", literally); dynval must refuse entity declarations in one line, as it
     does for URDF, before any parser sees them. -->
<mujoco model="&c;">
  <worldbody>
    <body name="link" pos="0 0 0.5">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
    </body>
  </worldbody>
</mujoco>
