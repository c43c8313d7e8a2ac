<?xml version="1.0"?>
<!-- A wooden bar, 0.90 x 0.04 x 0.04 m, long along its x axis, frame at its centre.
     Mass 1.008 kg (density 700 kg/m^3), uniform. -->
<robot name="long_bar">
  <link name="bar">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.008"/>
      <inertia ixx="2.688e-4" ixy="0" ixz="0" iyy="6.8174e-2" iyz="0" izz="6.8174e-2"/>
    </inertial>
    <visual>
      <geometry><box size="0.90 0.04 0.04"/></geometry>
      <material name="wood"><color rgba="0.8 0.55 0.3 1"/></material>
    </visual>
    <collision>
      <geometry><box size="0.90 0.04 0.04"/></geometry>
    </collision>
  </link>
</robot>
