<!-- dynval test file (hand-written): a joint equality coupling two fingers, MJCF's mimic joint. The right finger
     follows the left: <equality><joint joint1="right_finger" joint2="left_finger" polycoef="0.01 -1 0 0 0"/>,
     i.e. q_right = 0.01 - q_left (rad; joint1 = a0 + a1 joint2, reference positions 0). A reader reduces it as
     URDF's <mimic joint="left_finger" multiplier="-1" offset="0.01">: coordinates wrist, left_finger.
     Explicit inertials; no geoms. nq = nv = 3 in MuJoCo, 2 coordinates after the reduction. -->
<mujoco model="finger_equality">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <body name="palm" pos="0 0 0.3">
        <joint name="wrist" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0.03" mass="0.6" diaginertia="0.0008 0.0008 0.0005"/>
        <body name="left" pos="0 0.03 0.06">
          <joint name="left_finger" type="hinge" axis="1 0 0" range="-0.8 0.8"/>
          <inertial pos="0 0 0.03" mass="0.05" diaginertia="0.00002 0.00002 0.000004"/>
        </body>
        <body name="right" pos="0 -0.03 0.06">
          <joint name="right_finger" type="hinge" axis="1 0 0" range="-0.8 0.8"/>
          <inertial pos="0 0 0.03" mass="0.05" diaginertia="0.00002 0.00002 0.000004"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint name="fingers" joint1="right_finger" joint2="left_finger" polycoef="0.01 -1 0 0 0"/>
  </equality>
</mujoco>
