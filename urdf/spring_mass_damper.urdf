<?xml version="1.0"?>
<!-- dynval catalogue: spring_mass_damper (lecture notes Fig 2.2, Algorithm 2.1) -->
<!-- Not representable in URDF, kept as dynval catalogue data: spring stiffness k = 0.1 N/m on joint x (rest at x = 0), input gain p = 1 (force = p u). -->
<robot name="spring_mass_damper">
  <link name="ground"/>
  <link name="mass">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.06666666666666668" ixy="0" ixz="0" iyy="0.06666666666666668" iyz="0" izz="0.06666666666666668"/>
    </inertial>
  </link>
  <joint name="x" type="prismatic">
    <parent link="ground"/>
    <child link="mass"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-100" upper="100" effort="1000" velocity="100"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
</robot>
