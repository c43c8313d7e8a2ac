<?xml version="1.0"?>
<!-- A table for the reference cells with robots from PyPI: top at z = 0 (the support
     surface), 1.6 x 2.0 m, 5 cm thick, spanning x -0.5..1.1 and y -1..1. The arms stand
     on it; a robot's base link is not checked against the environment it stands on. -->
<robot name="table">
  <link name="table_top">
    <inertial><mass value="40.0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <visual>
      <origin xyz="0.3 0 -0.025"/>
      <geometry><box size="1.6 2.0 0.05"/></geometry>
      <material name="wood"><color rgba="0.72 0.58 0.42 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.3 0 -0.025"/>
      <geometry><box size="1.6 2.0 0.05"/></geometry>
    </collision>
  </link>
</robot>
