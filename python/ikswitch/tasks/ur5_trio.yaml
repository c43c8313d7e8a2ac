# Three UR5 arms holding one bar, with IK switches (a reference cell of three arms).
#
# Robots: example-robot-data (PyPI package `example-robot-data`), robots/ur_description/urdf/
# ur5_gripper.urdf, joint limits +-pi (why not the default ur5_robot.urdf: see ur5_bar.yaml), with the
# same tcp_offset. The three stand in a row along y, 0.6 m apart, facing +x; the middle one holds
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
    base_pose: {rpy: [0, 0, 0], p: [0.0, -0.6, 0.0]}
  - name: right
    urdf: package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf
    base_link: base_link
    tip_link: tool0
    tcp_offset: {rpy: [0, 0, 1.5707963267948966], p: [0, 0, 0.04]}
    base_pose: {rpy: [0, 0, 0], p: [0.0, 0.6, 0.0]}
  - name: middle
    urdf: package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf
    base_link: base_link
    tip_link: tool0
    tcp_offset: {rpy: [0, 0, 1.5707963267948966], p: [0, 0, 0.04]}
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
# The designated goal configuration (as the paper selects one per task): of the goal pose's 18
# collision-free IK combinations, the best-scoring ones are reached from the start without a switch
# (the best, score 137.17, by the IK-switch planner in 14 s; `python benchmarks/screen_cells.py
# ur5_trio --goal-combos`); this is the best-scoring that neither planner connects without one, in
# 20 s and again in 60 s (score 133.94).
goal_q:
  - [0.31287581706, -1.11944694926, 1.966398620842, -2.41774799534, 1.570796328503, 1.257920509735]
  - [-0.711903103615, -0.777476447618, 1.341186527615, 1.00708625156, -1.570796328154, -0.85889322318]
  - [-2.912190034029, -1.899674058125, -2.168709623689, -0.644005294573, -1.570796325047, 1.341393707234]

sampling_box:
  lower: [0.2, -0.3, 0.1]
  upper: [0.8, 0.3, 0.8]

max_regrasps: 3

params:
  range: 0.3
  max_grip_force: 100.0
