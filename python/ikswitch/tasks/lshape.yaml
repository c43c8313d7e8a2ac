# Task 1 of Xian, Lertkultanon, Pham (RA-L 2017): L-shape transport, IK-switch limit 1.
# Numbers from the project reference data (sections 3-6); every choice is marked "chosen:".
#
# Frames. Object frame at the centre of bar A (0.36 x 0.04 x 0.034, long along object x);
# bar B (0.04 x 0.24 x 0.034, long along object y) is centred at (-0.16, 0.10, 0).
# At the start the object is upside down: object x -> world +y, object y -> world +x,
# object z -> world -z, so bar A runs along world y and bar B along world x.
#
# Poses: {R: rows of the rotation, p: translation}, metres and radians.
name: lshape
description: >-
  L-shape transport (reference Task 1): move the L-shape held by both arms 0.60 m in -x,
  through the space between the arms, with at most one IK switch.

arms:
  # Reference workcell: bases 1.072 m apart (authors' setup), identity orientation (facing +x).
  - name: left
    urdf: package://ikswitch/urdf/denso_vs060.urdf
    base_link: base_link
    tip_link: tcp
    base_pose: {R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], p: [0.0, -0.536, 0.0]}
  - name: right
    urdf: package://ikswitch/urdf/denso_vs060.urdf
    base_link: base_link
    tip_link: tcp
    base_pose: {R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], p: [0.0, 0.536, 0.0]}

object:
  urdf: package://ikswitch/urdf/lshape.urdf
  # mass, com (and inertia) default to the URDF <inertial>: 0.571 kg, COM (-0.064, 0.04, 0).

environment:
  - urdf: package://ikswitch/urdf/workcell.urdf
    pose: {R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], p: [0.0, 0.0, 0.0]}

supports:
  # The board top z = 0 (the board spans x -0.75..0.95, y -1..1); +z of the pose is the normal.
  - name: board
    pose: {R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], p: [0.10, 0.0, 0.0]}
    half_extents: [0.85, 1.0]
    friction: 0.4            # chosen: mu in the reference range 0.3-0.5

# Object -> TCP, one per arm (left, right). TCP z = approach axis, fingers close along TCP y.
# Both hands approach "from above": TCP z = object +z, which points down in the world at the
# start, so the grippers are above the object; the TCP (fingertip centre) sits at the bar's
# mid-height (object z = 0).
grasps:
  # left, on bar B: Rz(+90 deg), so TCP y = -object x: the fingers close across bar B.
  # chosen: at object y = 0.06 (bar B runs y -0.02..0.22). The suggested y = 0.15 (and any
  # y >= 0.10) is out of the left arm's reach at the start (world (0.52, -0.155, 0.159) is
  # 0.645 m from the left base horizontally); y = 0.06 is reachable with margin and keeps the
  # fingers (10 mm half width along bar B) 30 mm clear of bar A.
  - {R: [[0, -1, 0], [1, 0, 0], [0, 0, 1]], p: [-0.16, 0.06, 0.0]}
  # right, on bar A: identity rotation, so TCP y = object y: the fingers close across bar A.
  # chosen: at object x = 0.12 (the suggested offset; x <= 0.06 is out of reach at the start).
  - {R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], p: [0.12, 0.0, 0.0]}

# Start composite configuration: the reference start pose, unchanged (reachable and collision
# free with these grasps).
start_pose: {R: [[0, 1, 0], [1, 0, 0], [0, 0, -1]], p: [0.37, 0.005, 0.159]}
# start_q (left, right), chosen: among every IK solution of each arm at start_pose @ grasp
# (6 per arm, 36 combinations, all collision free with the object held by both arms), the
# combination with the largest sum of ik_score (q_upper - q)^T (q - q_lower): 95.46.
# Computed with ikswitch.tasks.workcell_task(..., start_q=None); written out so the file is
# explicit. (Tracking the straight line to the goal from here, the left arm's joint 6 reaches
# its limit near x = -0.09: the goal needs an IK switch.)
start_q:
  - [0.7250522870925852, 1.1406953586799158, 0.6020339504819446, 0.0, 1.398863344427933, 2.2958486138874816]
  - [-0.8378468164070489, 1.029836767844287, 0.8143218253717137, 0.0, 1.2974340603737926, -0.8378468164070488]

# Goal: the reference goal, 0.60 m in -x (36 IK combinations, all collision free).
goal_pose: {R: [[0, 1, 0], [1, 0, 0], [0, 0, -1]], p: [-0.23, 0.005, 0.159]}
# goal_q (left, right), chosen: the designated goal configuration (the paper selects one per task).
# The goal pose alone is connected to the start without a regrasp: the tuned OMPL peer (KPIECE1) and
# HPP reach some of its 36 combinations. Screened against the strongest peers (`python
# benchmarks/screen_cells.py lshape --peers`, every run in tasks/screening/lshape.json): at regrasp
# limit 0 HPP (StatesPathFinder and M-RRT) and the tuned OMPL peer (projected KPIECE1; tangent-bundle
# RRTConnect), 10 s each, then 60 s with 2 seeds per peer, and the IK-switch planner at the task's
# limit (5 seeds, every plan validated). This, the best-scoring goal combination (96.51: both arms
# reach back over their bases, J2 and J3 negative), no peer connected; the IK-switch planner solved
# it with one switch in every seed.
goal_q:
  - [-1.151111788957, -0.586168742289, -1.546866482683, 0.0, -1.008557428618, 0.419684537838]
  - [1.060604410946, -0.7386707793, -1.283299584962, 0.0, -1.119622289328, 1.060604410946]

sampling_box:
  lower: [-0.5, -0.5, 0.0]
  upper: [0.7, 0.5, 1.2]

max_regrasps: 1

# Planner parameters (reference section 6).
params:
  range: 0.3                         # SE(3) extension step (0.3 for the L-shape)
  rotation_weight: 0.3183098861837907  # c = 1/pi in sqrt(c theta^2 + |dp|^2)
  nearest_k: 2                       # nearest neighbours tried
  velocity_scale: 0.5                # check points every check_dt / velocity_scale
  check_period: 0.03                 # s, check points every check_period / velocity_scale
  diff_ik_iterations: 8              # differential IK per check point
  diff_ik_tolerance_sq: 1.0e-9       # squared pose error; the paper's 1e-7 allows 3e-4 m of grasp
                                     # residual, 1e-9 keeps it under 3.2e-5 m (checks use 1e-4 m)
  finger_friction: 0.5               # finger pad - object mu in the statics (rubber pads; the supports' mu is theirs)
  max_grip_force: 100.0              # N
  blacklist_radius: 0.015            # range / 20, around a failed IK-switch pose
  placement_tries: 5                 # placements tried per IK switch
