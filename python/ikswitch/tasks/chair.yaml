# Task 2 of Xian, Lertkultanon, Pham (RA-L 2017): chair-frame flip, regrasp limit 3.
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
  (178 deg) and move it 0.91 m, with at most three IK-switch regrasps.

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
# Raised by 18.9 mm to p z = 0.4400 (the least move, along +z, that clears the board, with
# 1.1 mm to spare); rotation and x, y as in the reference.
start_pose:
  R: [[0.0142, -0.1105, 0.9938], [-0.9969, 0.0751, 0.0226], [-0.0771, -0.9910, -0.1091]]
  p: [-0.3449, 0.0149, 0.4400]
# start_q (left, right), chosen: the start and the goal must be essentially disconnected
# (reference section 5: no closed-chain planner without a regrasp connects them in 60 s).
# The start pose has 6 IK solutions per arm, 36 combinations, all collision free with the
# object held by both arms. The one with the largest summed ik_score (q_upper - q)^T (q - q_lower),
# 87.28 (both arms turned away from the object, reaching back over the shoulder), is connected
# to the goal without a regrasp: the OMPL constrained baseline (ProjectedStateSpace + RRTConnect,
# towards every goal IK combination) finds a valid path in 1-24 s, sweeping the frame over the
# arms. So did four of the next five by score within 60 s. This is the combination with the
# largest score (85.47) that the baseline did not connect in 15 s + 2 x 60 s: the left arm as
# in the best one, the right arm turned towards the object (J1 -122 deg, leaning forward).
# Found with `python benchmarks/task_connectivity.py chair` (combination 9 of its listing).
# Not fully disconnected either: in the benchmark suite the baseline connects it in 2 of 5
# runs of 60 s (25-28 s, through a contorted motion: the left arm turns to face backwards
# and reaches over its head, J1 -168 deg); see benchmarks/RESULTS.md.
start_q:
  - [-0.58228785676061, -1.1786907103963205, -1.1229562821092773, -1.9853975308224996, -1.1117158475124531, 0.9299738841132987]
  - [-2.135719300920575, 1.0096110076166227, 2.0447105593375716, -0.5855896954494316, -1.5253963001354263, -1.5797202242345147]

# Goal: the reference goal, unchanged (back1 rests 0.2 mm above the board; 12 x 6 = 72 IK
# combinations, all collision free).
goal_pose:
  R: [[0.0038, 0.1403, -0.9901], [-0.9972, 0.0739, 0.0066], [0.0741, 0.9873, 0.1402]]
  p: [0.4820, -0.1426, 0.0649]

sampling_box:
  lower: [-0.8, -0.4, -0.2]
  upper: [0.8, 0.4, 1.0]

max_regrasps: 3

# Planner parameters (reference section 6).
params:
  step_size: 0.4                     # SE(3) extension step (0.4 for the chair)
  rotation_weight: 0.3183098861837907  # c = 1/pi in sqrt(c theta^2 + |dp|^2)
  nearest_k: 2                       # nearest neighbours tried
  velocity_scale: 0.5                # check points every check_dt / velocity_scale
  check_period: 0.03                 # s, check points every check_period / velocity_scale
  diff_ik_iterations: 8              # differential IK per check point
  diff_ik_tolerance_sq: 1.0e-9       # squared pose error; the paper's 1e-7 allows 3e-4 m of grasp
                                     # residual, 1e-9 keeps it under 3.2e-5 m (checks use 1e-4 m)
  friction: 0.4                      # mu for static equilibrium
  max_grip_force: 100.0              # N
  blacklist_radius: 0.02             # step_size / 20, around a failed IK-switch pose
  placement_tries: 5                 # placements tried per IK switch
