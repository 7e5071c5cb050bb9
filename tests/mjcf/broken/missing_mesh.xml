<!-- dynval test file (hand-written), broken on purpose: a missing mesh. The geom of body "link" uses the mesh asset
     "hull", whose file no_such_hull.stl does not exist: MuJoCo cannot compile it; dynval must refuse it in one line
     naming the file and the mesh. -->
<mujoco model="missing_mesh">
  <compiler angle="radian" autolimits="true"/>
  <asset>
    <mesh name="hull" file="no_such_hull.stl"/>
  </asset>
  <worldbody>
    <body name="link" pos="0 0 0.5">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
      <geom name="hull_geom" type="mesh" mesh="hull"/>
    </body>
  </worldbody>
</mujoco>
