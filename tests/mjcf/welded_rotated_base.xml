<!-- dynval test file (hand-written): a welded, rotated base holding a UR5e-like 6-DOF arm (Menagerie's layout:
     a top-level body without a joint, quat="1 0 0 1", i.e. 90 degrees about z once normalised). The kinematics
     follow the UR5e's published DH lengths (d1 0.1625, a2 0.425, a3 0.3922, d4 0.1333, d5 0.0997, d6 0.0996 m);
     masses and inertias are round, UR5e-like figures written for this file, not UR's data. Pinocchio 4.1's MJCF
     parser drops the base quat (Pinocchio issue #2782, fixed by pull request #2934): the joint anchors rotate
     90 degrees about the vertical while M and g do not change; only the bodies' world poses show it.
     No geoms. nq = nv = 6. -->
<mujoco model="welded_rotated_base">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base" pos="0.5 0.2 0" quat="1 0 0 1">
      <inertial pos="0 0 0" mass="4" diaginertia="0.0044 0.0044 0.0072"/>
      <body name="shoulder_link" pos="0 0 0.1625">
        <joint name="shoulder_pan" type="hinge" axis="0 0 1" range="-6.2832 6.2832"/>
        <inertial pos="0 0 0" mass="3.7" diaginertia="0.0103 0.0103 0.0067"/>
        <body name="upper_arm_link" pos="0 0.138 0" quat="1 0 1 0">
          <joint name="shoulder_lift" type="hinge" axis="0 1 0" range="-6.2832 6.2832"/>
          <inertial pos="0 0 0.2125" mass="8.4" diaginertia="0.134 0.134 0.0151"/>
          <body name="forearm_link" pos="0 -0.131 0.425">
            <joint name="elbow" type="hinge" axis="0 1 0" range="-3.1416 3.1416"/>
            <inertial pos="0 0 0.196" mass="2.3" diaginertia="0.0312 0.0312 0.0041"/>
            <body name="wrist_1_link" pos="0 0 0.3922" quat="1 0 1 0">
              <joint name="wrist_1" type="hinge" axis="0 1 0" range="-6.2832 6.2832"/>
              <inertial pos="0 0.127 0" mass="1.2" diaginertia="0.0026 0.0026 0.0022"/>
              <body name="wrist_2_link" pos="0 0.127 0">
                <joint name="wrist_2" type="hinge" axis="0 0 1" range="-6.2832 6.2832"/>
                <inertial pos="0 0 0.1" mass="1.2" diaginertia="0.0026 0.0026 0.0022"/>
                <body name="wrist_3_link" pos="0 0 0.0997">
                  <joint name="wrist_3" type="hinge" axis="0 1 0" range="-6.2832 6.2832"/>
                  <inertial pos="0 0.0771 0" quat="1 0 0 1" mass="0.19" diaginertia="0.00013 0.0001 0.0001"/>
                  <body name="tool0" pos="0 0.0996 0" quat="-1 1 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
