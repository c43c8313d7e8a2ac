# Three UR5 arms holding one bar, with IK switches (a reference cell of three arms).
#
# Robots: example-robot-data (PyPI package `example-robot-data`), robots/ur_description/urdf/
# ur5_gripper.urdf, joint limits +-pi (why not the default ur5_robot.urdf: see ur5_bar.yaml), with the
# same tcp_offset and mesh_collision (convex, see there). The three stand in a row along y, 0.6 m apart, facing +x; the middle one holds
# the bar at its centre, the others near its ends.
#
# Object: long_bar.urdf (0.90 x 0.04 x 0.04 m, 1.008 kg). Environment: table.urdf (top z = 0).
# start_q is not given: the best-scoring collision-free IK combination at start_pose is used.
name: ur5_trio
description: >-
  Three UR5 arms (joint limits +-pi) turn a 0.9 m bar over by 180 degrees about its long axis;
  IK switches are needed, each with one arm releasing while the two others hold the bar on the table.

arms:
  - name: left
    urdf: package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf
    base_link: base_link
    tip_link: tool0
    tcp_offset: {rpy: [0, 0, 1.5707963267948966], p: [0, 0, 0.04]}
    mesh_collision: convex
    base_pose: {rpy: [0, 0, 0], p: [0.0, -0.6, 0.0]}
  - name: right
    urdf: package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf
    base_link: base_link
    tip_link: tool0
    tcp_offset: {rpy: [0, 0, 1.5707963267948966], p: [0, 0, 0.04]}
    mesh_collision: convex
    base_pose: {rpy: [0, 0, 0], p: [0.0, 0.6, 0.0]}
  - name: middle
    urdf: package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf
    base_link: base_link
    tip_link: tool0
    tcp_offset: {rpy: [0, 0, 1.5707963267948966], p: [0, 0, 0.04]}
    mesh_collision: convex
    base_pose: {rpy: [0, 0, 0], p: [0.0, 0.0, 0.0]}

object:
  urdf: models/long_bar.urdf

environment:
  - urdf: models/table.urdf

supports:
  - name: table
    pose: {rpy: [0, 0, 0], p: [0.3, 0.0, 0.0]}
    half_extents: [0.8, 1.0]
    friction: 0.5

# Object -> TCP: every hand from above (TCP z = -bar z), fingers across the bar.
grasps:
  - {rpy: [0, 3.141592653589793, 0], p: [-0.33, 0.0, 0.0]}
  - {rpy: [0, 3.141592653589793, 0], p: [0.33, 0.0, 0.0]}
  - {rpy: [0, 3.141592653589793, 0], p: [0.0, 0.0, 0.0]}

start_pose: {rpy: [0, 0, 1.5707963267948966], p: [0.48, 0.0, 0.30]}
goal_pose: {rpy: [3.141592653589793, 0, 1.5707963267948966], p: [0.48, 0.0, 0.30]}
# The designated goal configuration (as the paper selects one per task). With the arms' meshes as
# convex hulls (mesh_collision: convex) the goal pose has 8 collision-free IK combinations; the
# best-scoring one is reached from the start without a switch; this one, the next (score
# 122.67), is not, by either planner in 12 s (`python benchmarks/screen_cells.py ur5_trio
# --goal-combos`), and with the meshes as given not in 60 s either. Screened again against the
# strongest peers (`python benchmarks/screen_cells.py ur5_trio --peers`, every run in
# tasks/screening/ur5_trio.json): at regrasp limit 0 neither HPP (StatesPathFinder, M-RRT) nor the
# tuned OMPL peer (tangent-bundle RRTConnect, projected KPIECE1) connected it in 10 s, nor HPP's
# StatesPathFinder and the two OMPL configurations in 60 s (2 seeds each); the IK-switch planner
# solved it in 5 of 5 seeds.
goal_q:
  - [-2.429689549561, -2.022145700852, -1.966398620876, -0.723844653894, -1.570796325436, 0.858893222766]
  - [-0.711903103615, -1.119446949821, 1.966398621176, -2.417747993387, 1.570796328154, 2.28269943041]
  - [-0.229402618946, -1.241918592051, 2.16870962364, -2.497587354386, 1.570796328543, 1.800198945741]

sampling_box:
  lower: [0.2, -0.3, 0.1]
  upper: [0.8, 0.3, 0.8]

max_regrasps: 3

params:
  range: 0.3
  max_grip_force: 100.0
