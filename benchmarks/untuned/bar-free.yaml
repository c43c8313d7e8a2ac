# ikswitch task 'bar-free'
name: bar-free
description: 'untuned case: the bar turned by (yaw, roll, pitch) = (-180, 90, -180) deg and moved to (-0.167, 0.011, 0.193)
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
  - [0.0, -6.123233995736766e-17, -1.0]
  - [1.0, -7.498798913309288e-33, 0.0]
  - [-7.498798913309288e-33, -1.0, 6.123233995736766e-17]
  p: [-0.167, 0.011, 0.193]
sampling_box:
  lower: [-0.6, -0.5, 0.0]
  upper: [0.8, 0.5, 1.1]
max_regrasps: 3
params: {range: 0.35, rotation_weight: 0.3183098861837907, blacklist_radius: 0.017499999999999998}
