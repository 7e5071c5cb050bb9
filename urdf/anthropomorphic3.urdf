<?xml version="1.0"?>
<!-- dynval catalogue: anthropomorphic3 (RRR elbow arm, standard DH) -->
<robot name="anthropomorphic3">
  <link name="link0"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.01 -0.020000000000000004 -0.08" rpy="1.7321747589352623 -0.29383970051136055 -0.20908594912640974"/>
      <mass value="8"/>
      <inertia ixx="0.06" ixy="0.004" ixz="-0.002" iyy="0.05" iyz="0.003" izz="0.04"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.25 0.01 0.03" rpy="0 0.15 -0.09999999999999999"/>
      <mass value="6"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0.002" iyy="0.13" iyz="-0.001" izz="0.125"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.2 -0.02 0.01" rpy="0.2 0 0.25"/>
      <mass value="3"/>
      <inertia ixx="0.004" ixy="-0.0005" ixz="0.0003" iyy="0.04" iyz="0.0004" izz="0.038"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="joint1" type="revolute">
    <parent link="link0"/>
    <child link="link1"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="10"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="10"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
</robot>
