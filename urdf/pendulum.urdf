<?xml version="1.0"?>
<!-- dynval catalogue: pendulum (point mass on a massless rod, q = 0 hanging down) -->
<robot name="pendulum">
  <link name="pivot"/>
  <link name="rod"/>
  <link name="bob">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="pivot"/>
    <child link="rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1000" velocity="10"/>
  </joint>
  <joint name="rod_to_bob" type="fixed">
    <parent link="rod"/>
    <child link="bob"/>
    <origin xyz="0 0 -1" rpy="0 0 0"/>
  </joint>
</robot>
