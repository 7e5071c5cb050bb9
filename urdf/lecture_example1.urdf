<?xml version="1.0"?>
<!-- dynval catalogue: lecture_example1 (Perez-Cisneros lecture notes, Example 1, Fig 2.1) -->
<robot name="lecture_example1">
  <link name="base_link"/>
  <link name="arm"/>
  <link name="mass1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="mass2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="q1" type="continuous">
    <parent link="base_link"/>
    <child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1000" velocity="10"/>
  </joint>
  <joint name="arm_to_mass1" type="fixed">
    <parent link="arm"/>
    <child link="mass1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
  </joint>
  <joint name="arm_to_mass2" type="fixed">
    <parent link="arm"/>
    <child link="mass2"/>
    <origin xyz="0.3464101615137755 0 0.7" rpy="0 0 0"/>
  </joint>
</robot>
