<?xml version="1.0"?>
<!-- dynval catalogue: cartesian3 (PPP Cartesian robot) -->
<robot name="cartesian3">
  <link name="base_link"/>
  <link name="carriage_z">
    <inertial>
      <origin xyz="0.05 0 0.1" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.05416666666666667" ixy="0" ixz="0" iyy="0.05416666666666667" iyz="0" izz="0.075"/>
    </inertial>
  </link>
  <link name="carriage_x">
    <inertial>
      <origin xyz="0.2 0.02 0" rpy="0 0 0.2"/>
      <mass value="3"/>
      <inertia ixx="0.005000000000000001" ixy="0" ixz="0" iyy="0.0925" iyz="0" izz="0.0925"/>
    </inertial>
  </link>
  <link name="carriage_y">
    <inertial>
      <origin xyz="0 0.1 -0.05" rpy="0.3 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.008333333333333333" ixy="0" ixz="0" iyy="0.001666666666666667" iyz="0" izz="0.008333333333333333"/>
    </inertial>
  </link>
  <joint name="z" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage_z"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1" effort="1000" velocity="10"/>
  </joint>
  <joint name="x" type="prismatic">
    <parent link="carriage_z"/>
    <child link="carriage_x"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="1000" velocity="10"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="carriage_x"/>
    <child link="carriage_y"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4" upper="0.4" effort="1000" velocity="10"/>
  </joint>
</robot>
