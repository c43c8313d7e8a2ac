<?xml version="1.0"?>
<!-- A hexagonal aluminium rod as a mesh (hex_rod.obj): 0.50 m long along x, 0.040 m
     across flats, flats facing +-y (where the fingers close). No <inertial>: the task
     gives a density and ikswitch computes mass, centre of mass and inertia from the
     closed mesh. -->
<robot name="hex_rod">
  <link name="rod">
    <visual>
      <geometry><mesh filename="hex_rod.obj"/></geometry>
      <material name="aluminium"><color rgba="0.75 0.77 0.8 1"/></material>
    </visual>
    <collision>
      <geometry><mesh filename="hex_rod.obj"/></geometry>
    </collision>
  </link>
</robot>
