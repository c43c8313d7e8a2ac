# ikswitch task 'lshape2-a'
name: lshape2-a
description: 'untuned case: the lshape2 turned by (yaw, roll, pitch) = (90, -59, -119) deg and moved to (0.394, -0.039, 0.367)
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
  urdf: lshape2.urdf
  mass: 0.798
  com: [-0.0809211, 0.0493421, 0.0]
  inertia:
  - [0.005502, 0.00488561, 0.0]
  - [0.00488561, 0.0166548, 0.0]
  - [0.0, 0.0, 0.0220371]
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
  - [6.123233995736766e-17, -1.0, 0.0]
  - [1.0, 6.123233995736766e-17, 0.0]
  - [0.0, 0.0, 1.0]
  p: [-0.205, 0.06, 0.0]
- R:
  - [1.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0]
  - [0.0, 0.0, 1.0]
  p: [0.13, 0.0, 0.0]
start_q:
- [0.6674396700972972, 0.9291024679844786, 0.9305074858789623, 0.0, 1.2819826997263524, 2.238235996892194]
- [-0.8453783503620975, 0.9619562977480783, 0.8697776324158324, 0.0, 1.3098587234258827, -0.8453783503620973]
start_pose:
  R:
  - [0.0, 1.0, 0.0]
  - [1.0, 0.0, 0.0]
  - [0.0, 0.0, -1.0]
  p: [0.36, 0.0, 0.18]
goal_pose:
  R:
  - [0.48480962024633706, 3.153698649388063e-17, 0.8746197071393959]
  - [0.7496954135095479, 0.5150380749100542, -0.4155629535409689]
  - [-0.4504624502434698, 0.8571673007021123, 0.24969541350954783]
  p: [0.394, -0.039, 0.367]
sampling_box:
  lower: [-0.6, -0.5, 0.0]
  upper: [0.8, 0.5, 1.1]
max_regrasps: 3
params: {range: 0.35, rotation_weight: 0.3183098861837907, blacklist_radius: 0.017499999999999998}
