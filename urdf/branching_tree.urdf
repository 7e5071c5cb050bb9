<?xml version="1.0"?>
<!-- dynval catalogue: branching_tree (torso with two arms; fixed joints and rotated inertial frames) -->
<robot name="branching_tree">
  <link name="base_link"/>
  <link name="torso">
    <inertial>
      <origin xyz="0.02 0 0.15" rpy="0 0.1 0.2"/>
      <mass value="12"/>
      <inertia ixx="0.3" ixy="0.01" ixz="-0.02" iyy="0.25" iyz="0.005" izz="0.12"/>
    </inertial>
  </link>
  <link name="left_bracket">
    <inertial>
      <origin xyz="0 0.03 0" rpy="0.2 0 0.1"/>
      <mass value="0.4"/>
      <inertia ixx="0.00020333333333333333" ixy="0" ixz="0" iyy="0.0002966666666666667" iyz="0" izz="0.0003333333333333333"/>
    </inertial>
  </link>
  <link name="left_upper_arm">
    <inertial>
      <origin xyz="0 0.01 -0.15" rpy="0.1 -0.05 0.3"/>
      <mass value="2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.021" iyz="0.0015" izz="0.004"/>
    </inertial>
  </link>
  <link name="left_forearm">
    <inertial>
      <origin xyz="0.02 0 -0.125" rpy="-0.2 0.1 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" ixy="-0.0005" ixz="0.001" iyy="0.011" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="left_hand">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0.3 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00045416666666666674" ixy="0" ixz="0" iyy="0.0006833333333333333" iyz="0" izz="0.00030416666666666667"/>
    </inertial>
  </link>
  <link name="right_bracket">
    <inertial>
      <origin xyz="0 -0.03 0" rpy="0.2 0 0.1"/>
      <mass value="0.4"/>
      <inertia ixx="0.00020333333333333333" ixy="0" ixz="0" iyy="0.0002966666666666667" iyz="0" izz="0.0003333333333333333"/>
    </inertial>
  </link>
  <link name="right_upper_arm">
    <inertial>
      <origin xyz="0 -0.01 -0.15" rpy="0.1 -0.05 -0.3"/>
      <mass value="2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.021" iyz="-0.0015" izz="0.004"/>
    </inertial>
  </link>
  <link name="right_forearm">
    <inertial>
      <origin xyz="0.02 0 -0.125" rpy="-0.2 0.1 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" ixy="-0.0005" ixz="0.001" iyy="0.011" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="right_hand">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0.3 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00045416666666666674" ixy="0" ixz="0" iyy="0.0006833333333333333" iyz="0" izz="0.00030416666666666667"/>
    </inertial>
  </link>
  <joint name="torso_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0.8" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="10"/>
    <dynamics damping="0.2" friction="0"/>
  </joint>
  <joint name="left_mount" type="fixed">
    <parent link="torso"/>
    <child link="left_bracket"/>
    <origin xyz="0 0.2 0.3" rpy="0.3 0 0.1"/>
  </joint>
  <joint name="left_shoulder" type="revolute">
    <parent link="left_bracket"/>
    <child link="left_upper_arm"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1000" velocity="10"/>
  </joint>
  <joint name="left_elbow" type="revolute">
    <parent link="left_upper_arm"/>
    <child link="left_forearm"/>
    <origin xyz="0 0 -0.3" rpy="0 0.2 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.5" upper="0.5" effort="1000" velocity="10"/>
  </joint>
  <joint name="left_wrist" type="fixed">
    <parent link="left_forearm"/>
    <child link="left_hand"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0.5"/>
  </joint>
  <joint name="right_mount" type="fixed">
    <parent link="torso"/>
    <child link="right_bracket"/>
    <origin xyz="0 -0.2 0.3" rpy="-0.3 0 0.1"/>
  </joint>
  <joint name="right_shoulder" type="revolute">
    <parent link="right_bracket"/>
    <child link="right_upper_arm"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1000" velocity="10"/>
  </joint>
  <joint name="right_elbow" type="revolute">
    <parent link="right_upper_arm"/>
    <child link="right_forearm"/>
    <origin xyz="0 0 -0.3" rpy="0 0.2 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="0.5" effort="1000" velocity="10"/>
  </joint>
  <joint name="right_wrist" type="fixed">
    <parent link="right_forearm"/>
    <child link="right_hand"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0.5"/>
  </joint>
</robot>
