# Two UR5 arms carrying a bar, with IK switches (a reference cell with robots from PyPI).
#
# Robots: example-robot-data (PyPI package `example-robot-data`, data under
# <site-packages>/cmeel.prefix/share/example-robot-data), robots/ur_description/urdf/ur5_gripper.urdf:
# the UR5 with a parallel gripper (two finger boxes on tool0, 55 mm apart, fixed open) and joint
# limits of +-pi on every joint. The package's default ur5_robot.urdf gives +-2 pi on five joints: with
# two full turns per joint every closed-chain motion can unwind a wrist, joint limits never split the
# configurations into components, and no task needs an IK switch. +-pi (the joint-limited variant of
# ur_description, as here and in ur5_joint_limited_robot.urdf) is what a UR5 is usually run with
# when its cables are dressed along the arm.
# The URDF has no link at the fingertip centre: tcp_offset adds one (tool0 -> TCP: the fingers close
# along tool0 x, which is TCP y, the convention of the grasps; 40 mm out along the approach, where the
# bar's axis sits between the fingers, 7.5 mm from the palm).
# mesh_collision: convex: the meshes as convex hulls, as the validator checks them (the UR5's meshes as
# given pass closer, between its forearm and wrist, than the hulls allow).
#
# Object: bar.urdf (0.60 x 0.04 x 0.04 m, 0.672 kg). Environment: table.urdf (top z = 0).
# start_q is not given: the best-scoring collision-free IK combination at start_pose is used.
name: ur5_bar
description: >-
  Two UR5 arms (joint limits +-pi) turn a 0.6 m bar held at both ends over by 180 degrees about its
  long axis; the wrists run into their limits, so the task needs IK switches.

arms:
  - name: left
    urdf: package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf
    base_link: base_link
    tip_link: tool0
    tcp_offset: {rpy: [0, 0, 1.5707963267948966], p: [0, 0, 0.04]}
    mesh_collision: convex
    base_pose: {rpy: [0, 0, 0], p: [0.0, -0.42, 0.0]}
  - name: right
    urdf: package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf
    base_link: base_link
    tip_link: tool0
    tcp_offset: {rpy: [0, 0, 1.5707963267948966], p: [0, 0, 0.04]}
    mesh_collision: convex
    base_pose: {rpy: [0, 0, 0], p: [0.0, 0.42, 0.0]}

object:
  urdf: models/bar.urdf

environment:
  - urdf: models/table.urdf

supports:
  - name: table
    pose: {rpy: [0, 0, 0], p: [0.3, 0.0, 0.0]}
    half_extents: [0.8, 1.0]
    friction: 0.5

# Object -> TCP. The bar's frame: x along the bar, z up at the start. Both hands from above
# (TCP z = -bar z), fingers closing across the bar (TCP y = bar y), 0.2 m from the centre.
grasps:
  - {rpy: [0, 3.141592653589793, 0], p: [-0.2, 0.0, 0.0]}
  - {rpy: [0, 3.141592653589793, 0], p: [0.2, 0.0, 0.0]}

# The bar across the cell (bar x along world y), 0.30 m above the table, turned over about its axis
# at the goal.
start_pose: {rpy: [0, 0, 1.5707963267948966], p: [0.45, 0.0, 0.30]}
goal_pose: {rpy: [3.141592653589793, 0, 1.5707963267948966], p: [0.45, 0.0, 0.30]}
# The designated goal configuration (as the paper selects one per task). With the arms' meshes as
# convex hulls (mesh_collision: convex, as the validator sees them) the goal pose has 4 collision-free
# IK combinations; the best-scoring one is reached from the start without a switch, the next three
# are not, by either planner (`python benchmarks/screen_cells.py ur5_bar --goal-combos`): this is
# the best-scoring of those (score 80.43). Screened again against the strongest peers (`python
# benchmarks/screen_cells.py ur5_bar --peers`, every run in tasks/screening/ur5_bar.json): at regrasp
# limit 0 neither HPP (StatesPathFinder, M-RRT) nor the tuned OMPL peer (projected KPIECE1,
# tangent-bundle RRTConnect) connected it in 10 s, nor HPP's StatesPathFinder and the two OMPL
# configurations in 60 s (2 seeds each); the IK-switch planner solved it in 5 of 5 seeds.
goal_q:
  - [-2.467202812204, -1.93614235462, -2.110177172607, -0.666069448447, -1.570796325393, 0.896406485409]
  - [-0.674389840914, -1.205450296063, 2.110177172843, -2.475523198864, 1.570796328197, 2.245186167708]

sampling_box:
  lower: [0.1, -0.4, 0.1]
  upper: [0.8, 0.4, 0.8]

max_regrasps: 2

params:
  range: 0.3
  max_grip_force: 100.0
