# ikswitch task 'bar-a'
name: bar-a
description: 'untuned case: the bar turned by (yaw, roll, pitch) = (90, -150, -90) deg and moved to (0.214, 0.068, 0.404)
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
  urdf: bar.urdf
  mass: 0.784
  com: [0.0, 0.0, 0.0]
  inertia:
  - [0.000209067, 0.0, 0.0]
  - [0.0, 0.0321179, 0.0]
  - [0.0, 0.0, 0.0321179]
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
  p: [-0.25, 0.0, 0.0]
- R:
  - [1.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0]
  - [0.0, 0.0, 1.0]
  p: [0.25, 0.0, 0.0]
start_q:
- [0.6713442161567014, 0.672929521684045, 1.3858088397770107, 0.0, 1.0828542921287374, 0.6713442161567016]
- [-0.6713442161567014, 0.672929521684045, 1.3858088397770107, 0.0, 1.0828542921287374, -0.6713442161567011]
start_pose:
  R:
  - [0.0, 1.0, 0.0]
  - [1.0, 0.0, 0.0]
  - [0.0, 0.0, -1.0]
  p: [0.36, 0.0, 0.18]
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
