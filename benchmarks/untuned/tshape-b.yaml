# ikswitch task 'tshape-b'
name: tshape-b
description: 'untuned case: the tshape turned by (yaw, roll, pitch) = (119, -90, -119) deg and moved to (0.334, -0.121, 0.187)
  m (benchmarks/untuned/generate.py)'
arms:
- name: left
  urdf: package://ikswitch/urdf/denso_vs060.urdf
  base_link: base_link
  tip_link: tcp
  base_pose:
    R:
    - [1.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0]
    - [0.0, 0.0, 1.0]
    p: [0.0, -0.536, 0.0]
- name: right
  urdf: package://ikswitch/urdf/denso_vs060.urdf
  base_link: base_link
  tip_link: tcp
  base_pose:
    R:
    - [1.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0]
    - [0.0, 0.0, 1.0]
    p: [0.0, 0.536, 0.0]
object:
  urdf: tshape.urdf
  mass: 0.588
  com: [0.0, 0.0557143, 0.0]
  inertia:
  - [0.0044125, 0.0, 0.0]
  - [0.0, 0.0060361, 0.0]
  - [0.0, 0.0, 0.0103604]
environment:
- urdf: package://ikswitch/urdf/workcell.urdf
  pose:
    R:
    - [1.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0]
    - [0.0, 0.0, 1.0]
    p: [0.0, 0.0, 0.0]
supports:
- name: board
  pose:
    R:
    - [1.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0]
    - [0.0, 0.0, 1.0]
    p: [0.1, 0.0, 0.0]
  half_extents: [0.85, 1.0]
  friction: 0.4
grasps:
- R:
  - [1.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0]
  - [0.0, 0.0, 1.0]
  p: [-0.17, 0.0, 0.0]
- R:
  - [1.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0]
  - [0.0, 0.0, 1.0]
  p: [0.17, 0.0, 0.0]
start_q:
- [0.884174755465111, 0.714189871064638, 1.3149290001410634, 0.0, 1.112473782384092, 0.8841747554651112]
- [-0.884174755465111, 0.714189871064638, 1.3149290001410634, 0.0, 1.112473782384092, -0.8841747554651108]
start_pose:
  R:
  - [0.0, 1.0, 0.0]
  - [1.0, 0.0, 0.0]
  - [0.0, 0.0, -1.0]
  p: [0.3, 0.0, 0.18]
goal_pose:
  R:
  - [-9.193183441977428e-18, -2.9686027481526026e-17, 1.0]
  - [1.0, 5.355501124097283e-17, -9.193183441977428e-18]
  - [-5.355501124097283e-17, 1.0, 2.9686027481526026e-17]
  p: [0.334, -0.121, 0.187]
sampling_box:
  lower: [-0.6, -0.5, 0.0]
  upper: [0.8, 0.5, 1.1]
max_regrasps: 3
params: {range: 0.35, rotation_weight: 0.3183098861837907, blacklist_radius: 0.017499999999999998}
