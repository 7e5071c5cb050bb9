<!-- dynval test file (hand-written): inertia derived from geometry. The body "box" has no <inertial>: MuJoCo
     (inertiafromgeom="auto", the default) computes it from its box geom, mass 2 kg, half-sizes 0.1 0.05 0.02 m,
     centred 0.2 m along x: I = m/3 (b^2 + c^2, a^2 + c^2, a^2 + b^2) = (0.0019333..., 0.0069333..., 0.0083333...)
     kg m^2 about (0.2, 0, 0). The body "tip" has an explicit <inertial> beside a geom: the inertial wins.
     A reader must name "box" as geometry-derived. nq = nv = 2. -->
<mujoco model="geom_inertia">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <body name="box" pos="0 0 0.4">
        <joint name="pitch" type="hinge" axis="0 1 0"/>
        <geom name="box_geom" type="box" pos="0.2 0 0" size="0.1 0.05 0.02" mass="2"/>
        <body name="tip" pos="0.4 0 0">
          <joint name="roll" type="hinge" axis="1 0 0"/>
          <inertial pos="0.05 0 0" mass="0.3" diaginertia="0.0001 0.0003 0.0003"/>
          <geom name="tip_geom" type="sphere" pos="0.05 0 0" size="0.03" contype="0" conaffinity="0" group="2"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
