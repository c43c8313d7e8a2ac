# Two Franka Emika Pandas carrying a mesh object, with IK switches (a reference cell with robots
# from PyPI).
#
# Robots: pybullet_data (inside the PyPI package `pybullet`, pybullet_data.getDataPath()),
# franka_panda/panda.urdf, unchanged: 7 joints with the Panda's own limits, collision meshes (OBJ,
# checked as given), the Franka hand with its fingers on prismatic joints, here held open
# (panda_finger_joint1 = 0.04, the second finger mimics it: 80 mm between the fingers).
# TCP: the URDF's panda_grasptarget link (105 mm beyond the hand's flange, between the finger
# pads; the fingers close along its y axis, the approach is its z axis: the convention of the
# grasps as it is).
# mesh_collision: convex: the meshes as convex hulls, as the validator checks them (PyBullet takes a
# moving body's mesh as its hull): link 5's collision mesh is not convex, and the meshes as given let
# one arm's link 5 pass 4.6 mm from the other's link 6 where their hulls overlap by 0.9 mm.
#
# Object: hex_rod.urdf, a hexagonal rod as a triangle mesh (hex_rod.obj, 0.50 m long, 40 mm across
# flats); no <inertial>: mass, centre of mass and inertia from the closed mesh at density 1400 kg/m^3
# (chosen: PVC, 0.97 kg). Environment: table.urdf (top z = 0).
# start_q is not given: the best-scoring collision-free IK combination at start_pose is used.
name: panda_rod
description: >-
  Two Pandas turn a 0.5 m hexagonal rod (a mesh) held near both ends a quarter turn about its long
  axis; the wrists' limits split the closed chain, so the task needs IK switches.

arms:
  - name: left
    urdf: package://pybullet_data/franka_panda/panda.urdf
    base_link: panda_link0
    tip_link: panda_grasptarget
    joint_positions: {panda_finger_joint1: 0.04}
    mesh_collision: convex
    base_pose: {rpy: [0, 0, 0], p: [0.0, -0.40, 0.0]}
  - name: right
    urdf: package://pybullet_data/franka_panda/panda.urdf
    base_link: panda_link0
    tip_link: panda_grasptarget
    joint_positions: {panda_finger_joint1: 0.04}
    mesh_collision: convex
    base_pose: {rpy: [0, 0, 0], p: [0.0, 0.40, 0.0]}

object:
  urdf: models/hex_rod.urdf
  density: 1400.0

environment:
  - urdf: models/table.urdf

supports:
  - name: table
    pose: {rpy: [0, 0, 0], p: [0.3, 0.0, 0.0]}
    half_extents: [0.8, 1.0]
    friction: 0.5

# Object -> TCP: from above (TCP z = -rod z), fingers closing across the flats (TCP y = rod y),
# 0.17 m from the centre.
grasps:
  - {rpy: [0, 3.141592653589793, 0], p: [-0.17, 0.0, 0.0]}
  - {rpy: [0, 3.141592653589793, 0], p: [0.17, 0.0, 0.0]}

start_pose: {rpy: [0, 0, 1.5707963267948966], p: [0.50, 0.0, 0.30]}
# The goal: the rod turned a quarter turn about its axis (the hands then approach it from the side).
# Turning it one way the left arm's wrist reaches a joint limit after 68 degrees, the other way after
# 12: the straight tracking stops, and neither planner finds a path without a switch.
goal_pose: {rpy: [-1.5707963267948966, 0, 1.5707963267948966], p: [0.50, 0.0, 0.30]}

sampling_box:
  lower: [0.1, -0.4, 0.1]
  upper: [0.8, 0.4, 0.8]

max_regrasps: 2

params:
  range: 0.3
  max_grip_force: 70.0     # the Franka hand's continuous grasping force
