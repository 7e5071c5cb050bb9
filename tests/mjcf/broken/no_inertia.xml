<!-- dynval test file (hand-written), broken on purpose: no inertia anywhere. The moving body "link" has a hinge but
     no <inertial> and no geom to derive one from (nor a joint-less child with mass): MuJoCo refuses it ("mass and
     inertia of moving bodies must be larger than mjMINVAL"); dynval must refuse it in one line naming the body. -->
<mujoco model="no_inertia">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="link" pos="0 0 0.5">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
    </body>
  </worldbody>
</mujoco>
