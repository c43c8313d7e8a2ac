# ikswitch task 'tshape-a'
name: tshape-a
description: 'untuned case: the tshape turned by (yaw, roll, pitch) = (90, -150, -90) deg and moved to (0.214, 0.068, 0.404)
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
  - [-3.0616169978683836e-17, -5.3028761936245346e-17, 1.0]
  - [0.49999999999999994, -0.8660254037844387, -3.0616169978683836e-17]
  - [0.8660254037844387, 0.49999999999999994, 5.3028761936245346e-17]
  p: [0.214, 0.068, 0.404]
sampling_box:
  lower: [-0.6, -0.5, 0.0]
  upper: [0.8, 0.5, 1.1]
max_regrasps: 3
params: {range: 0.35, rotation_weight: 0.3183098861837907, blacklist_radius: 0.017499999999999998}
