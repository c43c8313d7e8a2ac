#!/usr/bin/env python3
"""Generate the URDF models used by ikswitch.

Run with ``python3 generate_models.py``; the files are written next to this
script:

  denso_vs060.urdf         Denso VS060 arm + F/T sensor + two-finger gripper
  denso_vs060_limits.json  joint acceleration limits (not expressible in URDF)
  workcell.urdf            static environment (pedestals, support surface, floor)
  lshape.urdf              L-shape object of Task 1
  chair.urdf               chair side frame of Task 2
  post.urdf, shelf.urdf    obstacles added to the cell by the harder queries

All numbers come from the project reference data (robot DH table, joint
origins and limits, link masses; tool offsets; workcell layout; object boxes).
Where the reference data says *choose*, the value picked here is marked with a
"chosen:" comment. The main choices are:

  * arm collision geometry: one cylinder per link, bounding the real link;
  * base_link mass 4.0 kg, joint effort limit 100 (URDF requires one);
  * link inertias: solid cylinder/box of the collision shape, COM at its centre;
  * F/T sensor mass 0.255 kg (ATI Gamma class), sensor plate + coupler 0.1 kg,
    fingers 0.02 kg each, fixed at the fully open stroke (0.085 m between
    inner faces): collision checks of a released gripper are then conservative,
    and a held object may touch the fingers (allowed contact);
  * workcell: base distance 1.072 m (authors' setup, not the 1.042 m of the
    paper text), pedestals 0.5 x 0.5 x 0.70 m, support board 1.70 x 2.0 m;
  * chair box rotations composed in the fixed (object) frame.

Only the Python standard library is used.
"""

import json
import math
import os
import random
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))

DENSITY = 700.0  # kg/m^3, object density from the reference data


# ---------------------------------------------------------------------------
# Small 3x3 linear algebra helpers (lists of rows).
# ---------------------------------------------------------------------------

def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def identity():
    return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def rot_y(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def rot_axis(axis, t):
    """Rotation by angle t about a unit coordinate axis (x, y or z)."""
    return {(1, 0, 0): rot_x, (0, 1, 0): rot_y, (0, 0, 1): rot_z}[tuple(axis)](t)


def rpy_to_matrix(rpy):
    """URDF convention: R = Rz(yaw) * Ry(pitch) * Rx(roll)."""
    r, p, y = rpy
    return mat_mul(rot_z(y), mat_mul(rot_y(p), rot_x(r)))


def matrix_to_rpy(m):
    """Inverse of rpy_to_matrix (pitch in [-pi/2, pi/2])."""
    pitch = math.atan2(-m[2][0], math.hypot(m[0][0], m[1][0]))
    if abs(math.cos(pitch)) < 1e-9:  # gimbal lock: put everything into yaw
        return (0.0, pitch, math.atan2(-m[0][1], m[1][1]))
    roll = math.atan2(m[2][1], m[2][2])
    yaw = math.atan2(m[1][0], m[0][0])
    return (roll, pitch, yaw)


def max_abs_diff(a, b):
    return max(abs(a[i][j] - b[i][j]) for i in range(3) for j in range(3))


def check_rpy_round_trip():
    """matrix -> rpy -> matrix must give back the same matrix."""
    d = math.radians
    samples = [identity(), rot_x(d(-6)), rot_z(d(-6)),
               mat_mul(rot_x(d(3)), rot_z(d(-6))),
               mat_mul(rot_z(d(150)), mat_mul(rot_y(d(-70)), rot_x(d(120)))),
               rot_y(d(90))]
    for m in samples:
        assert max_abs_diff(rpy_to_matrix(matrix_to_rpy(m)), m) < 1e-12, m
    for rpy in [(0.3, -0.2, 2.5), (-3.0, 1.2, -0.7), (0.0, 0.0, math.pi / 2)]:
        assert max_abs_diff(rpy_to_matrix(matrix_to_rpy(rpy_to_matrix(rpy))),
                            rpy_to_matrix(rpy)) < 1e-12


# ---------------------------------------------------------------------------
# Mass properties of primitive shapes.
# ---------------------------------------------------------------------------

def box_inertia(m, size):
    """Solid box, about its centre: Ixx = m (y^2 + z^2) / 12, etc."""
    x, y, z = size
    return [[m * (y * y + z * z) / 12.0, 0.0, 0.0],
            [0.0, m * (x * x + z * z) / 12.0, 0.0],
            [0.0, 0.0, m * (x * x + y * y) / 12.0]]


def cylinder_inertia(m, r, h):
    """Solid cylinder along z, about its centre:
    Ixx = Iyy = m (3 r^2 + h^2) / 12,  Izz = m r^2 / 2."""
    ixx = m * (3.0 * r * r + h * h) / 12.0
    return [[ixx, 0.0, 0.0], [0.0, ixx, 0.0], [0.0, 0.0, m * r * r / 2.0]]


def shape_volume(s):
    if s["type"] == "box":
        x, y, z = s["size"]
        return x * y * z
    if s["type"] == "cylinder":
        return math.pi * s["radius"] ** 2 * s["length"]
    raise ValueError(s["type"])


def shape_inertia(s, m):
    """Inertia of shape s with mass m about its centre, in its own axes."""
    if s["type"] == "box":
        return box_inertia(m, s["size"])
    if s["type"] == "cylinder":
        return cylinder_inertia(m, s["radius"], s["length"])
    raise ValueError(s["type"])


def composite_mass_properties(shapes, total_mass):
    """COM and inertia (about the COM, link axes) of a union of shapes.

    Each shape gets a share of total_mass proportional to its volume (overlaps
    are counted twice, as the reference masses do). Each shape's inertia is
    rotated into the link frame with R I R^T and moved to the common COM with
    the parallel-axis theorem I += m (|d|^2 E - d d^T).
    """
    volumes = [shape_volume(s) for s in shapes]
    vtot = sum(volumes)
    masses = [total_mass * v / vtot for v in volumes]
    com = [sum(m * s["xyz"][i] for m, s in zip(masses, shapes)) / total_mass for i in range(3)]
    inertia = [[0.0] * 3 for _ in range(3)]
    for m, s in zip(masses, shapes):
        r = s["R"]
        i_rot = mat_mul(r, mat_mul(shape_inertia(s, m), transpose(r)))
        d = [s["xyz"][i] - com[i] for i in range(3)]
        dd = sum(x * x for x in d)
        for i in range(3):
            for j in range(3):
                inertia[i][j] += i_rot[i][j] + m * ((dd if i == j else 0.0) - d[i] * d[j])
    return com, inertia


def shape_aabb(s, rot=None, pos=None):
    """Axis-aligned bounds of a shape, optionally after a rigid transform."""
    rot = rot or identity()
    pos = pos or [0.0, 0.0, 0.0]
    r = mat_mul(rot, s["R"])
    c = [a + b for a, b in zip(mat_vec(rot, s["xyz"]), pos)]
    if s["type"] == "box":
        half = [sum(abs(r[i][k]) * s["size"][k] / 2.0 for k in range(3)) for i in range(3)]
    else:  # cylinder with its axis along the shape's z
        half = [abs(r[i][2]) * s["length"] / 2.0
                + s["radius"] * math.sqrt(max(0.0, 1.0 - r[i][2] ** 2)) for i in range(3)]
    return [c[i] - half[i] for i in range(3)], [c[i] + half[i] for i in range(3)]


def merge_aabb(boxes):
    lo = [min(b[0][i] for b in boxes) for i in range(3)]
    hi = [max(b[1][i] for b in boxes) for i in range(3)]
    return lo, hi


# ---------------------------------------------------------------------------
# Shape and URDF XML helpers.
# ---------------------------------------------------------------------------

def box(size, xyz=(0.0, 0.0, 0.0), R=None, name=None):
    return {"type": "box", "size": tuple(size), "xyz": list(xyz), "R": R or identity(), "name": name}


def cylinder(radius, length, xyz=(0.0, 0.0, 0.0), name=None):
    return {"type": "cylinder", "radius": radius, "length": length, "xyz": list(xyz),
            "R": identity(), "name": name}


def num(x):
    """Lengths, masses, inertias: 10 significant digits is plenty."""
    x = 0.0 if abs(x) < 1e-15 else x
    return "%.10g" % x


def ang(x):
    """Angles: full double precision so rotations round-trip exactly."""
    x = 0.0 if abs(x) < 1e-15 else x
    return "0" if x == 0.0 else repr(float(x))


def origin_el(parent, xyz, rpy=(0.0, 0.0, 0.0)):
    return ET.SubElement(parent, "origin", xyz=" ".join(num(v) for v in xyz),
                         rpy=" ".join(ang(v) for v in rpy))


def geometry_el(parent, s):
    g = ET.SubElement(parent, "geometry")
    if s["type"] == "box":
        ET.SubElement(g, "box", size=" ".join(num(v) for v in s["size"]))
    else:
        ET.SubElement(g, "cylinder", radius=num(s["radius"]), length=num(s["length"]))


def inertial_el(link, mass, com, inertia):
    el = ET.SubElement(link, "inertial")
    origin_el(el, com)
    ET.SubElement(el, "mass", value=num(mass))
    i = inertia
    ET.SubElement(el, "inertia", ixx=num(i[0][0]), ixy=num(i[0][1]), ixz=num(i[0][2]),
                  iyy=num(i[1][1]), iyz=num(i[1][2]), izz=num(i[2][2]))


def add_link(robot, name, shapes=(), material=None, mass=None, com=None, inertia=None):
    """A link with one <visual> and one <collision> per shape.

    If mass is given without com/inertia, the link is assumed to be a single
    solid shape: COM at its centre, inertia of that solid.
    """
    link = ET.SubElement(robot, "link", name=name)
    if mass is not None:
        if com is None:
            assert len(shapes) == 1
            s = shapes[0]
            com = s["xyz"]
            r = s["R"]
            inertia = mat_mul(r, mat_mul(shape_inertia(s, mass), transpose(r)))
        inertial_el(link, mass, com, inertia)
    for s in shapes:
        rpy = matrix_to_rpy(s["R"])
        attrs = {"name": s["name"]} if s["name"] else {}
        vis = ET.SubElement(link, "visual", **attrs)
        origin_el(vis, s["xyz"], rpy)
        geometry_el(vis, s)
        if material:
            ET.SubElement(vis, "material", name=material)
        col = ET.SubElement(link, "collision", **attrs)
        origin_el(col, s["xyz"], rpy)
        geometry_el(col, s)
    return link


def add_joint(robot, name, jtype, parent, child, xyz, rpy=(0.0, 0.0, 0.0), axis=None, limit=None):
    j = ET.SubElement(robot, "joint", name=name, type=jtype)
    origin_el(j, xyz, rpy)
    ET.SubElement(j, "parent", link=parent)
    ET.SubElement(j, "child", link=child)
    if axis is not None:
        ET.SubElement(j, "axis", xyz=" ".join(num(v) for v in axis))
    if limit is not None:
        lo, hi, effort, vel = limit
        ET.SubElement(j, "limit", lower=ang(lo), upper=ang(hi), effort=num(effort), velocity=num(vel))
    return j


def new_robot(name, materials):
    robot = ET.Element("robot", name=name)
    for mname, rgba in materials.items():
        m = ET.SubElement(robot, "material", name=mname)
        ET.SubElement(m, "color", rgba=" ".join(num(v) for v in rgba))
    return robot


def write_urdf(robot, filename, header):
    robot.insert(0, ET.Comment(" " + header.strip().replace("\n", "\n     ") + " "))
    ET.indent(robot, space="  ")
    path = os.path.join(HERE, filename)
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n')
        f.write("<!-- Generated by generate_models.py; do not edit by hand. -->\n")
        f.write(ET.tostring(robot, encoding="unicode"))
        f.write("\n")
    return path


# ---------------------------------------------------------------------------
# Model 1: Denso VS060 with F/T sensor and gripper.
# ---------------------------------------------------------------------------

D = math.radians

# name, parent, child, origin xyz, axis, lower (deg), upper (deg), velocity (rad/s), accel (rad/s^2)
VS060_JOINTS = [
    ("joint1", "base_link", "link1", (0.0, 0.0, 0.182), (0, 0, 1), -170, 170, 3.926991, 19.7336),
    ("joint2", "link1", "link2", (0.0, 0.0, 0.163), (0, 1, 0), -120, 120, 2.617994, 16.8447),
    ("joint3", "link2", "link3", (0.0, 0.0, 0.305), (0, 1, 0), -125, 155, 2.858326, 20.7089),
    ("joint4", "link3", "link4", (-0.010, 0.0, 0.165), (0, 0, 1), -270, 270, 3.926991, 20.9665),
    ("joint5", "link4", "link5", (0.0, 0.0, 0.135), (0, 1, 0), -95, 95, 3.021689, 23.7229),
    ("joint6", "link5", "link6", (0.0, 0.0, 0.070), (0, 0, 1), -185, 185, 6.283185, 33.5103),
]

VS060_EFFORT = 100.0  # chosen: URDF requires an effort limit; nothing public fixes it

VS060_MASSES = {"base_link": 4.0,  # chosen: base casting mass (not in the reference data)
                "link1": 4.327, "link2": 9.475, "link3": 4.097,
                "link4": 1.779, "link5": 1.211, "link6": 4.154}

# Collision shapes in each link's own frame (origin at the joint that moves it).
# chosen: one cylinder per link, bounding the real link (the arm is 0.07-0.09 m thick).
VS060_SHAPES = {
    "base_link": cylinder(0.08, 0.182, (0.0, 0.0, 0.091)),    # chosen: base up to J1
    "link1": cylinder(0.075, 0.20, (0.0, 0.0, 0.07)),         # chosen: J1 housing up past J2
    "link2": cylinder(0.05, 0.40, (0.0, 0.0, 0.1525)),        # chosen: upper arm J2 -> J3
    "link3": cylinder(0.055, 0.20, (-0.005, 0.0, 0.07)),      # chosen: elbow J3 -> J4
    "link4": cylinder(0.045, 0.16, (0.0, 0.0, 0.06)),         # chosen: forearm J4 -> J5
    "link5": cylinder(0.04, 0.10, (0.0, 0.0, 0.02)),          # chosen: wrist J5 -> flange
    "link6": cylinder(0.035, 0.010, (0.0, 0.0, -0.005)),      # chosen: flange disc
}

# Reference joint positions at q = 0 (base frame), used to check the chain.
VS060_ORIGINS_AT_ZERO = {"joint1": (0, 0, 0.182), "joint2": (0, 0, 0.345), "joint3": (0, 0, 0.650),
                         "joint4": (-0.010, 0, 0.815), "joint5": (-0.010, 0, 0.950),
                         "joint6": (-0.010, 0, 1.020)}  # joint6's child origin is the flange

# Standard DH table: theta offset (deg), d, a, alpha (deg); frame 6 is the flange.
VS060_DH = [(0, 0.345, 0.0, -90), (-90, 0.0, 0.305, 0), (90, 0.0, -0.010, 90),
            (0, 0.300, 0.0, -90), (0, 0.0, 0.0, 90), (0, 0.070, 0.0, 0)]

# Tool geometry (reference section 2).
FT_THICKNESS = 0.0386          # F/T sensor stack height in the flange -> TCP sum
PLATE_COUPLER_BODY = 0.015 + 0.0081 + 0.09   # sensor plate + coupler + gripper body = 0.1131
FINGERTIP_CENTRE = 0.05        # gripper body top -> fingertip centre (TCP)
FT_MASS = 0.255                # chosen: ATI Gamma class sensor
GRIPPER_BODY_MASS = 0.85       # Robotiq 2F-85 class body
PLATE_COUPLER_MASS = 0.1       # chosen: sensor plate + coupler
FINGER_MASS = 0.02             # chosen: one finger
FINGER_Y = 0.0485              # chosen: fingers fully open (85 mm stroke): 0.085 m between inner faces
FINGER_SIZE = (0.02, 0.012, 0.065)   # chosen: finger box (x, y closing direction, z length)


def fk_urdf(joints, q):
    """Flange pose (R, p) and joint origins of the URDF chain at q."""
    r, p = identity(), [0.0, 0.0, 0.0]
    origins = {}
    for (name, _, _, xyz, axis, *_), qi in zip(joints, q):
        p = [a + b for a, b in zip(p, mat_vec(r, xyz))]
        origins[name] = tuple(p)
        r = mat_mul(r, rot_axis(axis, qi))
    return r, p, origins


def fk_dh(q):
    """Flange pose (R, p) from the standard DH table: Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    r, p = identity(), [0.0, 0.0, 0.0]
    for (off, d, a, alpha), qi in zip(VS060_DH, q):
        rz = rot_z(qi + D(off))
        p = [p[i] + r[i][2] * d for i in range(3)]   # Tz(d) in the current frame
        r = mat_mul(r, rz)
        p = [p[i] + r[i][0] * a for i in range(3)]   # Tx(a) after Rz(theta)
        r = mat_mul(r, rot_x(D(alpha)))
    return r, p


def check_vs060_kinematics():
    """The URDF chain must match the q = 0 joint origins and the DH table."""
    ru0, flange, origins = fk_urdf(VS060_JOINTS, [0.0] * 6)
    for name, ref in VS060_ORIGINS_AT_ZERO.items():
        got = origins[name]
        assert max(abs(a - b) for a, b in zip(got, ref)) < 1e-12, (name, got, ref)
    assert max(abs(a - b) for a, b in zip(flange, (-0.010, 0, 1.020))) < 1e-12
    # The DH flange frame may differ from link6 by a constant rotation; find it at q=0.
    rd0, _ = fk_dh([0.0] * 6)
    offset = mat_mul(transpose(ru0), rd0)
    rng = random.Random(1)
    for _ in range(200):
        q = [rng.uniform(D(j[5]), D(j[6])) for j in VS060_JOINTS]
        ru, pu, _ = fk_urdf(VS060_JOINTS, q)
        rd, pd = fk_dh(q)
        assert max(abs(a - b) for a, b in zip(pu, pd)) < 1e-12, (q, pu, pd)
        assert max_abs_diff(mat_mul(ru, offset), rd) < 1e-12, q
    return offset


def denso_vs060():
    """Denso VS060 arm, F/T sensor, gripper and a TCP frame."""
    dh_offset = check_vs060_kinematics()
    robot = new_robot("denso_vs060", {"grey": (0.6, 0.6, 0.6, 1.0),        # chosen colours
                                      "dark_grey": (0.25, 0.25, 0.25, 1.0),
                                      "black": (0.05, 0.05, 0.05, 1.0)})

    add_link(robot, "base_link", [VS060_SHAPES["base_link"]], "grey", VS060_MASSES["base_link"])
    for name, parent, child, xyz, axis, lo, hi, vel, _acc in VS060_JOINTS:
        add_joint(robot, name, "revolute", parent, child, xyz, axis=axis,
                  limit=(D(lo), D(hi), VS060_EFFORT, vel))
        add_link(robot, child, [VS060_SHAPES[child]], "grey", VS060_MASSES[child])

    # --- Tool: flange -> F/T sensor -> gripper -> TCP (reference section 2) ---
    # The sensor is mounted turned +90 deg about the flange z axis, so every tool
    # frame below has x = y_flange, y = -x_flange, z = z_flange.
    add_joint(robot, "ft_sensor_mount", "fixed", "link6", "ft_sensor", (0, 0, 0),
              rpy=(0.0, 0.0, math.pi / 2))
    ft_shape = cylinder(0.0375, FT_THICKNESS, (0, 0, FT_THICKNESS / 2))  # 0.075 m diameter
    add_link(robot, "ft_sensor", [ft_shape], "dark_grey", FT_MASS)

    # The measuring joint a simulator reads the wrench from.
    add_joint(robot, "ft_sensor_joint", "fixed", "ft_sensor", "gripper_base", (0, 0, FT_THICKNESS))
    # chosen: one box around sensor plate + coupler + gripper body, 0.07 x 0.14 footprint
    body = box((0.07, 0.14, PLATE_COUPLER_BODY), (0, 0, PLATE_COUPLER_BODY / 2))
    add_link(robot, "gripper_base", [body], "black", GRIPPER_BODY_MASS + PLATE_COUPLER_MASS)

    # chosen: fingers fixed (not actuated); they close along the gripper y axis.
    finger = box(FINGER_SIZE, (0, 0, FINGER_SIZE[2] / 2))
    for side, y in (("left", FINGER_Y), ("right", -FINGER_Y)):
        add_joint(robot, side + "_finger_joint", "fixed", "gripper_base", side + "_finger",
                  (0, y, PLATE_COUPLER_BODY))
        add_link(robot, side + "_finger", [finger], "dark_grey", FINGER_MASS)

    tcp_z = PLATE_COUPLER_BODY + FINGERTIP_CENTRE   # 0.1631
    add_joint(robot, "tcp_joint", "fixed", "gripper_base", "tcp", (0, 0, tcp_z))
    # chosen: a tiny inertial so tools that want one per link do not complain
    tcp = add_link(robot, "tcp")
    inertial_el(tcp, 1e-6, (0, 0, 0), [[1e-9, 0, 0], [0, 1e-9, 0], [0, 0, 1e-9]])
    assert abs(FT_THICKNESS + tcp_z - 0.2017) < 1e-12

    header = """Denso VS060 (6-DOF) with an ATI Gamma class F/T sensor and a
Robotiq 2F-85 class gripper (fingers fixed). Numbers from the project
reference data; collision cylinders, base mass, effort limit, tool masses
and finger offsets are chosen (see generate_models.py).
Flange = origin of link6. Flange -> TCP: Rz(+90 deg), then +0.2017 m along z.
Joint acceleration limits are in denso_vs060_limits.json."""
    path = write_urdf(robot, "denso_vs060.urdf", header)

    limits = {"acceleration": {name: acc for name, *_, acc in VS060_JOINTS}}
    with open(os.path.join(HERE, "denso_vs060_limits.json"), "w") as f:
        json.dump(limits, f, indent=2)
        f.write("\n")

    # Summary: masses, whole-robot COM and bounds at q = 0.
    _, _, origins = fk_urdf(VS060_JOINTS, [0.0] * 6)
    link_pos = {"base_link": (0, 0, 0)}
    for name, _, child, *_ in VS060_JOINTS:
        link_pos[child] = origins[name]
    flange = link_pos["link6"]
    rz = rot_z(math.pi / 2)
    tool = [("ft_sensor", ft_shape, FT_MASS, (0, 0, 0)),
            ("gripper_base", body, GRIPPER_BODY_MASS + PLATE_COUPLER_MASS, (0, 0, FT_THICKNESS)),
            ("left_finger", finger, FINGER_MASS, (0, FINGER_Y, FT_THICKNESS + PLATE_COUPLER_BODY)),
            ("right_finger", finger, FINGER_MASS, (0, -FINGER_Y, FT_THICKNESS + PLATE_COUPLER_BODY))]
    parts = [(VS060_MASSES[n], identity(), list(link_pos[n]), VS060_SHAPES[n]) for n in VS060_MASSES]
    for _, s, m, off in tool:
        parts.append((m, rz, [a + b for a, b in zip(flange, mat_vec(rz, off))], s))
    mtot = sum(p[0] for p in parts)
    com = [sum(m * (pos[i] + mat_vec(r, s["xyz"])[i]) for m, r, pos, s in parts) / mtot
           for i in range(3)]
    bounds = merge_aabb([shape_aabb(s, r, pos) for _, r, pos, s in parts])
    tcp_pos = [a + b for a, b in zip(flange, mat_vec(rz, (0, 0, FT_THICKNESS + tcp_z)))]
    print("denso_vs060.urdf: arm %.3f kg + tool %.3f kg = %.3f kg" %
          (sum(VS060_MASSES.values()), mtot - sum(VS060_MASSES.values()), mtot))
    print("  at q=0: flange %s, TCP %s, COM %s" % (fmt3(flange), fmt3(tcp_pos), fmt3(com)))
    print("  at q=0: bounds %s .. %s" % bounds_str(bounds))
    print("  URDF chain matches the DH table (200 random q); R_dh = R_link6 *",
          [[round(v, 6) + 0.0 for v in row] for row in dh_offset])
    print("  wrote", os.path.basename(path), "and denso_vs060_limits.json")


def fmt3(v):
    return "(%s)" % ", ".join("%.4f" % (x + 0.0) for x in v)


def bounds_str(b):
    return fmt3(b[0]), fmt3(b[1])


# ---------------------------------------------------------------------------
# Model 2: workcell (static environment).
# ---------------------------------------------------------------------------

BASE_Y = 0.536   # chosen: authors' setup, bases 1.072 m apart (paper text: 1.042 m)
PEDESTAL_SIZE = (0.5, 0.5, 0.70)   # 0.5 x 0.5 top plate; chosen: 0.70 m high (floor at z=-0.70)
BOARD_X = (-0.75, 0.95)      # chosen: support board extent in x
BOARD_Y = (-1.0, 1.0)        # chosen: support board extent in y
BOARD_THICKNESS = 0.02       # chosen
FLOOR_SIZE = (3.0, 3.0, 0.02)  # chosen: floor slab centred under the origin


def workcell():
    """Pedestals, support board (top at z = 0) and floor. No arms."""
    robot = new_robot("workcell", {"pedestal_grey": (0.45, 0.45, 0.5, 1.0),   # chosen colours
                                   "board_wood": (0.76, 0.6, 0.42, 1.0),
                                   "floor_grey": (0.3, 0.3, 0.3, 1.0)})
    add_link(robot, "world")
    h = PEDESTAL_SIZE[2]
    shapes = {
        "pedestal_left": box(PEDESTAL_SIZE, (0, -BASE_Y, -h / 2)),
        "pedestal_right": box(PEDESTAL_SIZE, (0, BASE_Y, -h / 2)),
        # It overlaps the pedestal tops; fine for a static environment.
        "support_surface": box((BOARD_X[1] - BOARD_X[0], BOARD_Y[1] - BOARD_Y[0], BOARD_THICKNESS),
                               ((BOARD_X[0] + BOARD_X[1]) / 2, (BOARD_Y[0] + BOARD_Y[1]) / 2,
                                -BOARD_THICKNESS / 2)),
        "floor": box(FLOOR_SIZE, (0, 0, -h - FLOOR_SIZE[2] / 2)),
    }
    colour = {"pedestal_left": "pedestal_grey", "pedestal_right": "pedestal_grey",
              "support_surface": "board_wood", "floor": "floor_grey"}
    for name, s in shapes.items():
        # Static links: no <inertial> (urdfdom accepts that; mass 0 upsets some parsers).
        add_joint(robot, name + "_joint", "fixed", "world", name, (0, 0, 0))
        add_link(robot, name, [s], colour[name])

    header = """Workcell environment only (static, no inertials). The two Denso VS060
arms are loaded separately with identity orientation (facing +x) at base
positions left (0, -0.536, 0) and right (0, +0.536, 0), i.e. 1.072 m apart
(the authors' setup). Pedestal tops and the support board top are at z = 0,
the floor top at z = -0.70. Gravity is -9.81 m/s^2 along z."""
    path = write_urdf(robot, "workcell.urdf", header)
    print("workcell.urdf: arm bases at (0, -%.3f, 0) and (0, +%.3f, 0)" % (BASE_Y, BASE_Y))
    for name, s in shapes.items():
        print("  %-16s bounds %s .. %s" % ((name,) + bounds_str(shape_aabb(s))))
    print("  wrote", os.path.basename(path))


# ---------------------------------------------------------------------------
# Models 3 and 4: rigid objects made of boxes.
# ---------------------------------------------------------------------------

def write_object(robot_name, filename, shapes, mass, header, colour):
    robot = new_robot(robot_name, {"object_colour": colour})
    com, inertia = composite_mass_properties(shapes, mass)
    add_link(robot, "object", shapes, "object_colour", mass, com, inertia)
    path = write_urdf(robot, filename, header)
    lo, hi = merge_aabb([shape_aabb(s) for s in shapes])
    print("%s: mass %.4f kg, COM %s" % (filename, mass, fmt3(com)))
    print("  bounds %s .. %s, size %s" % (fmt3(lo), fmt3(hi), fmt3([b - a for a, b in zip(lo, hi)])))
    print("  inertia at COM: ixx %.6g iyy %.6g izz %.6g ixy %.3g ixz %.3g iyz %.3g" %
          (inertia[0][0], inertia[1][1], inertia[2][2], inertia[0][1], inertia[0][2], inertia[1][2]))
    print("  wrote", os.path.basename(path))
    return com, inertia


def lshape():
    """L-shape of Task 1: two bars, frame at the centre of the long bar A."""
    shapes = [box((0.36, 0.04, 0.034), (0.0, 0.0, 0.0), name="bar_a"),
              box((0.04, 0.24, 0.034), (-0.16, 0.10, 0.0), name="bar_b")]
    mass = 0.571   # reference mass (= 700 kg/m^3 * sum of the two box volumes)
    header = """L-shape object (Task 1): bar_a 0.36 x 0.04 x 0.034 at the origin, bar_b
0.04 x 0.24 x 0.034 at (-0.16, 0.10, 0). Mass 0.571 kg split by box volume
(the 0.04 x 0.04 corner where the bars overlap is counted in both);
inertia at the COM, computed by generate_models.py."""
    write_object("lshape", "lshape.urdf", shapes, mass, header, (0.8, 0.5, 0.2, 1.0))  # chosen colour


def chair():
    """Side frame of a chair (Task 2), frame at the centre of back1.

    Convention (chosen): "rotated a about X then b about Y" means two rotations
    about the fixed object axes, applied in that order, so R = R_Y(b) * R_X(a).
    E.g. link_upper: R = Rx(+3 deg) * Rz(-6 deg).
    """
    rx, rz = (lambda deg: rot_x(D(deg))), (lambda deg: rot_z(D(deg)))
    shapes = [
        box((0.03, 0.04, 0.365), (0.0, 0.0, 0.0), rx(-6), "back1"),
        box((0.03, 0.04, 0.078), (0.0, 0.0183, 0.2181), rx(1), "back2"),
        box((0.03, 0.04, 0.465), (0.0, -0.0185, 0.4839), rx(9), "back3"),
        box((0.03, 0.03, 0.435), (0.039, 0.396, 0.0337), None, "front"),
        box((0.02, 0.38, 0.05), (0.019, 0.2, 0.216), mat_mul(rx(3), rz(-6)), "link_upper"),
        box((0.02, 0.38, 0.03), (0.019, 0.2, -0.057), rz(-6), "link_lower"),
    ]
    for s in shapes:   # the rpy written to the file must reproduce each rotation
        assert max_abs_diff(rpy_to_matrix(matrix_to_rpy(s["R"])), s["R"]) < 1e-12
    mass = DENSITY * sum(shape_volume(s) for s in shapes)   # overlaps counted twice
    header = """Chair side frame (Task 2): six boxes, frame at the centre of back1.
Box rotations are about the fixed object axes in the stated order
(link_upper: R = Rx(+3 deg) * Rz(-6 deg)). Density 700 kg/m^3, mass = density *
sum of box volumes; COM and inertia computed by generate_models.py."""
    write_object("chair", "chair.urdf", shapes, mass, header, (0.65, 0.45, 0.25, 1.0))  # chosen colour


# ---------------------------------------------------------------------------
# Models 5 and 6: obstacles that queries add to the workcell (static).
# ---------------------------------------------------------------------------

POST_SIZE = (0.06, 0.06, 0.40)       # chosen: a 6 cm square post, 40 cm high
SHELF_BOARD = (0.40, 0.30, 0.02)     # chosen: shelf board, x y z
SHELF_HEIGHT = 0.30                  # chosen: top of the board above the frame
SHELF_LEG = (0.03, 0.03)             # chosen: leg cross-section


def obstacle(name, shapes, header):
    robot = new_robot(name, {"obstacle_grey": (0.55, 0.55, 0.6, 1.0)})   # chosen colour
    add_link(robot, "world")
    for part, s in shapes.items():
        add_joint(robot, part + "_joint", "fixed", "world", part, (0, 0, 0))
        add_link(robot, part, [s], "obstacle_grey")
    path = write_urdf(robot, name + ".urdf", header)
    for part, s in shapes.items():
        print("  %-10s bounds %s .. %s" % ((part,) + bounds_str(shape_aabb(s))))
    print("  wrote", os.path.basename(path))


def post():
    """A square post standing on its frame (frame at the centre of its foot)."""
    obstacle("post", {"post": box(POST_SIZE, (0, 0, POST_SIZE[2] / 2))},
             """A post (static obstacle): %g x %g m, %g m high, standing on its frame
(the frame at the centre of its foot; place it on the board top, z = 0).""" % POST_SIZE)


def shelf():
    """A shelf board on four legs, standing on its frame (frame at the centre of its foot print)."""
    bx, by, bz = SHELF_BOARD
    lx, ly = SHELF_LEG
    h = SHELF_HEIGHT - bz
    shapes = {"board": box(SHELF_BOARD, (0, 0, SHELF_HEIGHT - bz / 2))}
    for i, (sx, sy) in enumerate([(-1, -1), (-1, 1), (1, -1), (1, 1)]):
        shapes["leg%d" % i] = box((lx, ly, h), (sx * (bx - lx) / 2, sy * (by - ly) / 2, h / 2))
    obstacle("shelf", shapes, """A shelf (static obstacle): a %g x %g x %g m board, its top %g m above the
frame, on four %g x %g m legs at its corners (the frame at the centre of the foot
print; place it on the board top, z = 0).""" % (bx, by, bz, SHELF_HEIGHT, lx, ly))


def main():
    check_rpy_round_trip()
    denso_vs060()
    workcell()
    lshape()
    chair()
    post()
    shelf()


if __name__ == "__main__":
    main()
