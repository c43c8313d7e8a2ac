# Task 2 of Xian, Lertkultanon, Pham (RA-L 2017): chair-frame flip, IK-switch limit 3.
# Numbers from the project reference data (sections 3-6); every choice is marked "chosen:".
#
# Frames. Object frame at the centre of back1 (urdf/chair.urdf). The side frame lies in the
# object y-z plane (the boxes' x is their thickness). At the start: object x -> about world -y,
# object y -> about world -z, object z -> about world +x, so the frame stands in the world
# x-z plane at y = 0.015, the back towards +x.
#
# Poses: {R: rows of the rotation, p: translation}, metres and radians. The reference
# rotations are rounded to 4 decimals; the loader snaps every rotation within 1e-3 of
# orthonormal to the nearest rotation matrix (SVD), so they are written here as given.
name: chair
description: >-
  Chair-frame flip (reference Task 2): turn the chair side frame held by both arms over
  (178 deg) and move it 0.91 m, with at most three IK switches.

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
  urdf: package://ikswitch/urdf/chair.urdf
  # mass, com (and inertia) default to the URDF <inertial>: 1.462 kg, COM (0.0128, 0.1283, 0.1784).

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
# chosen: each hand at the middle of its bar (TCP at the box centre), approaching
# perpendicular to the frame's plane, the fingers closing across the bar in the plane
# (TCP y = box z, the bar's height; 0.03 and 0.05 m, the fingers open 85 mm).
# Box poses in the object frame from urdf/chair.urdf: link_lower at (0.019, 0.2, -0.057),
# R = Rz(-6 deg); link_upper at (0.019, 0.2, 0.216), R = Rx(+3 deg) Rz(-6 deg).
grasps:
  # left, on link_lower: TCP z = -x_box, TCP y = z_box, TCP x = -y_box (columns of R).
  # At the start -x_box points to world +y: the left hand comes from the world -y side,
  # where the left arm stands.
  - R: [[-0.1045284632676535, 0.0, -0.9945218953682733],
        [-0.9945218953682733, 0.0, 0.1045284632676535],
        [0.0, 1.0, 0.0]]
    p: [0.019, 0.2, -0.057]
  # right, on link_upper: TCP z = +x_box, TCP y = z_box, TCP x = y_box; from the world +y side.
  - R: [[0.10452846326765351, 0.0, 0.9945218953682733],
        [0.9931589376748557, -0.052335956242943835, -0.10438521064158739],
        [0.052049254398643524, 0.9986295347545738, -0.005470597079718075]]
    p: [0.019, 0.2, 0.216]

# Start composite configuration.
# MOVED: the reference start p = (-0.3449, 0.0149, 0.4211) puts the bottom of the `front`
# box 17.9 mm below the board top (z = -0.0179): in collision with the support surface.
# Raised by 21.9 mm to p z = 0.4430: the bottom of `front` 4.1 mm above the board, outside
# the planner's clearance (params.clearance, 3 mm by default) with 1 mm to spare; rotation
# and x, y as in the reference.
start_pose:
  R: [[0.0142, -0.1105, 0.9938], [-0.9969, 0.0751, 0.0226], [-0.0771, -0.9910, -0.1091]]
  p: [-0.3449, 0.0149, 0.4430]
# start_q (left, right), chosen: among every IK solution of each arm at start_pose @ grasp
# (6 per arm, 36 combinations, all collision free with the object held by both arms), the
# combination with the largest sum of ik_score (q_upper - q)^T (q - q_lower): 87.32.
# Computed with ikswitch.tasks.workcell_task(..., start_q=None); written out so the file is
# explicit.
start_q:
  - [-0.58228785676061, -1.171276564406605, -1.1261634034660792, -1.9834893109683092, -1.1100248248087778, 0.9256749539530382]
  - [1.0058733526692176, -0.9988068325213765, -1.9829349081052392, -0.58863712665058, 1.464962249173811, 1.6021878626029002]

# Goal: the reference goal pose raised by 4 mm (MOVED: at the reference's p z = 0.0649 back1 is
# 0.2 mm above the board, inside the planner's 3 mm clearance; at 0.0689 it is 4.2 mm above it;
# 12 x 6 = 72 IK combinations, all collision free).
goal_pose:
  R: [[0.0038, 0.1403, -0.9901], [-0.9972, 0.0739, 0.0066], [0.0741, 0.9873, 0.1402]]
  p: [0.4820, -0.1426, 0.0689]
# goal_q (left, right), chosen: the designated goal configuration (the paper selects one goal
# configuration per task and verifies that it and the start are essentially mutually disconnected).
# Screened against the strongest peers (`python benchmarks/screen_cells.py chair --peers`, every run
# in tasks/screening/chair.json): the 72 goal combinations best score first, each at IK-switch limit 0
# against HPP (StatesPathFinder and M-RRT) and the tuned OMPL peer (projected KPIECE1; tangent-bundle
# RRTConnect) for 10 s, the survivors for 60 s with 2 seeds per peer, and the IK-switch planner at
# the task's limit (5 seeds, every plan validated). HPP connects the best-scoring combination (score
# 97.51, the goal_q designated before) and the next (95.00) without an IK switch; this one, the third
# (88.99: the right arm as there, the left arm's wrist turned over, J4 and J6 180 deg on), no peer
# connected, and the IK-switch planner solved it with 1-3 switches in every seed.
goal_q:
  - [0.205173559861, 1.463250644291, 0.573947391048, 1.695828252402, 1.391724535656, 2.801476076664]
  - [-0.942421083096, 1.077747342293, 1.182474645493, 0.880283748317, -0.875469766542, 0.844890311482]

sampling_box:
  lower: [-0.8, -0.4, -0.2]
  upper: [0.8, 0.4, 1.0]

max_regrasps: 3

# Planner parameters (reference section 6).
params:
  range: 0.4                         # SE(3) extension step (0.4 for the chair)
  rotation_weight: 0.3183098861837907  # c = 1/pi in sqrt(c theta^2 + |dp|^2)
  nearest_k: 2                       # nearest neighbours tried
  velocity_scale: 0.5                # check points every check_dt / velocity_scale
  check_period: 0.03                 # s, check points every check_period / velocity_scale
  diff_ik_iterations: 8              # differential IK per check point
  diff_ik_tolerance_sq: 1.0e-9       # squared pose error; the paper's 1e-7 allows 3e-4 m of grasp
                                     # residual, 1e-9 keeps it under 3.2e-5 m (checks use 1e-4 m)
  finger_friction: 0.5               # finger pad - object mu in the statics (rubber pads; the supports' mu is theirs)
  max_grip_force: 100.0              # N
  blacklist_radius: 0.02             # range / 20, around a failed IK-switch pose
  placement_tries: 5                 # placements tried per IK switch
