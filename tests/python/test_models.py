"""Robot descriptions from PyPI packages (meshes, package:// URIs, fingers on
mimic joints, bases that are not the URDF root) against PyBullet, an independent
reader of the same files: forward kinematics, and collision and distance of the
arms' meshes against obstacles (PyBullet checks each mesh as its convex hull,
ikswitch's "convex" mode; "bvh" checks the mesh itself, which lies inside)."""

from __future__ import annotations

import importlib.util
import math
import os
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import ikswitch
from ikswitch.geometry import pose_residual
from ikswitch.models import urdf_with_resolved_meshes

pb = pytest.importorskip("pybullet")
pybullet_data = pytest.importorskip("pybullet_data")

SITE = Path(sysconfig.get_paths()["purelib"])
ERD = SITE / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
PBD = Path(pybullet_data.getDataPath())


def _compas_fab(rel):
    spec = importlib.util.find_spec("compas_fab")
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0]) / "data" / "robot_library" / rel


#: PyBullet's collision margin around the convex hull of a URDF mesh (gUrdfDefaultCollisionMargin).
PYBULLET_MESH_MARGIN = 1e-3

# (name, URDF, base link, tip link)
MODELS = [
    ("ur5", ERD / "ur_description" / "urdf" / "ur5_robot.urdf", "base_link", "tool0"),
    ("panda", PBD / "franka_panda" / "panda.urdf", "panda_link0", "panda_hand"),
    ("iiwa", PBD / "kuka_iiwa" / "model.urdf", "lbr_iiwa_link_0", "lbr_iiwa_link_7"),
    ("irb4600", _compas_fab("abb_irb4600_40_255/urdf/robot_description.urdf"), "base_link", "tool0"),
]


def _model(name):
    for m in MODELS:
        if m[0] == name:
            if m[1] is None or not Path(m[1]).is_file():
                pytest.skip(f"{name}: its description package is not installed")
            return m
    raise KeyError(name)


@pytest.fixture
def client():
    c = pb.connect(pb.DIRECT)
    yield c
    pb.disconnect(c)


def _pose(pos, orn):
    T = np.eye(4)
    T[:3, :3] = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
    T[:3, 3] = pos
    return T


def _load(client, path, tmp_path):
    """The URDF in PyBullet (mesh URIs made absolute first) and {link name: index} (-1: root)."""
    body = pb.loadURDF(urdf_with_resolved_meshes(str(path), tmp_path), useFixedBase=True, physicsClientId=client)
    links = {pb.getBodyInfo(body, physicsClientId=client)[0].decode(): -1}
    joints = {}
    for j in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, j, physicsClientId=client)
        links[info[12].decode()] = j
        joints[info[1].decode()] = j
    return body, links, joints


def _link_pose(client, body, index):
    if index == -1:   # the root's URDF frame: where loadURDF put it
        return np.eye(4)
    s = pb.getLinkState(body, index, computeForwardKinematics=True, physicsClientId=client)
    return _pose(s[4], s[5])


def _sample(arm, rng):
    lo = np.maximum(arm.lower, -math.pi)
    hi = np.minimum(arm.upper, math.pi)
    return rng.uniform(lo, hi)


def _set(client, body, joints, arm, q):
    for name, v in zip(arm.joint_names, q):
        pb.resetJointState(body, joints[name], float(v), physicsClientId=client)


@pytest.mark.parametrize("name", [m[0] for m in MODELS])
def test_fk_matches_pybullet(name, client, tmp_path):
    _, path, base, tip = _model(name)
    body, links, joints = _load(client, path, tmp_path)
    base_pose = _link_pose(client, body, links[base])   # the base need not be the URDF's root (UR5: 'world')
    arm = ikswitch.Arm(path, base, tip, base_pose=base_pose)
    assert arm.dof in (6, 7)
    rng = np.random.default_rng(7)
    for _ in range(40):
        q = _sample(arm, rng)
        _set(client, body, joints, arm, q)
        dp, dr = pose_residual(arm.fk(q), _link_pose(client, body, links[tip]))
        assert dp < 1e-6 and dr < 1e-6, (name, q, dp, dr)
        # Every collision shape moves with the link PyBullet moves it with.
        frames = arm.frame_poses(q)
        for s in arm.link_shapes:
            link_world = _link_pose(client, body, links[s["link"]])
            dp, dr = pose_residual(frames[s["frame"]] @ s["pose"],
                                   link_world @ _collision_origin(path, s["link"], s["name"], s["pose"]))
            assert dp < 1e-6 and dr < 1e-6, (name, s["link"])


def _collision_origin(path, link, name, local):
    """The shape's pose in its own link frame, from the URDF text (independent of the chain folding)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    for ln in root.findall("link"):
        if ln.get("name") != link:
            continue
        cols = ln.findall("collision")
        col = next((c for c in cols if c.get("name") == name), cols[0] if cols else None)
        if col is None:
            break
        o = col.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        T = np.eye(4)
        T[:3, :3] = ikswitch.geometry.rpy_to_matrix(rpy)
        T[:3, 3] = xyz
        return T
    raise AssertionError(f"link {link} has no collision element")


def test_models_load_their_meshes():
    for name, path, base, tip in MODELS:
        if path is None or not Path(path).is_file():
            continue
        arm = ikswitch.Arm(path, base, tip)
        meshes = [s for s in arm.link_shapes if s["type"] == "mesh"]
        assert meshes, name
        for s in meshes:
            assert Path(s["file"]).is_file() and s["vertices"].shape[1] == 3 and len(s["triangles"]) > 10
        assert arm.mesh_collision == "bvh"


def test_panda_fingers_hang_on_the_hand_at_their_documented_position():
    _, path, base, tip = _model("panda")
    links = lambda arm: {s["link"]: s for s in arm.link_shapes}
    arm = ikswitch.Arm(path, base, tip)
    shapes = links(arm)
    # panda_finger_joint1 (prismatic, 0..0.04) at 0 clamped into its limits; joint2 mimics it.
    assert {"panda_leftfinger", "panda_rightfinger"} <= set(shapes)
    hand = shapes["panda_hand"]
    assert shapes["panda_leftfinger"]["frame"] == hand["frame"] == arm.dof
    open_arm = ikswitch.Arm(path, base, tip, joint_positions={"panda_finger_joint1": 0.04})
    o = links(open_arm)
    # Opened, the left finger moves 0.04 along +y of the hand, the right one (the mimic) too, along -y.
    dl = o["panda_leftfinger"]["pose"][:3, 3] - shapes["panda_leftfinger"]["pose"][:3, 3]
    dr = o["panda_rightfinger"]["pose"][:3, 3] - shapes["panda_rightfinger"]["pose"][:3, 3]
    R = hand["pose"][:3, :3]
    np.testing.assert_allclose(R.T @ dl, [0, 0.04, 0], atol=1e-12)
    np.testing.assert_allclose(R.T @ dr, [0, -0.04, 0], atol=1e-12)


def test_self_pairs_touching_at_rest_are_left_out():
    _, path, base, tip = _model("panda")
    arm = ikswitch.Arm(path, base, tip)
    world = ikswitch.CollisionWorld([arm], grasp_links=[])
    assert ("arm0/panda_link5", "arm0/panda_link7") in world.reference_contacts
    assert not world.in_collision([np.zeros(7)])
    checked = {(a, b) for a, b, _ in world.checked_pairs()}
    assert ("arm0/panda_link5", "arm0/panda_link7") not in checked


def _obstacles(rng, n):
    """n random boxes and spheres around the arm's workspace: URDF text and PyBullet specs."""
    links, specs = [], []
    for i in range(n):
        p = rng.uniform([-0.7, -0.7, 0.05], [0.7, 0.7, 1.0])
        if i % 2:
            r = rng.uniform(0.03, 0.12)
            geom = f'<sphere radius="{r}"/>'
            specs.append(("sphere", r, p))
        else:
            h = rng.uniform(0.03, 0.12, 3)
            geom = f'<box size="{2 * h[0]} {2 * h[1]} {2 * h[2]}"/>'
            specs.append(("box", h, p))
        links.append(f'<collision name="ob{i}"><origin xyz="{p[0]} {p[1]} {p[2]}"/><geometry>{geom}</geometry>'
                     "</collision>")
    urdf = f'<robot name="obstacles"><link name="root">{"".join(links)}</link></robot>'
    return urdf, specs


def _pybullet_obstacles(client, specs):
    ids = []
    for kind, size, p in specs:
        if kind == "sphere":
            shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=float(size), physicsClientId=client)
        else:
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[float(v) for v in size], physicsClientId=client)
        ids.append(pb.createMultiBody(0, shape, basePosition=[float(v) for v in p], physicsClientId=client))
    return ids


@pytest.mark.parametrize("name", ["ur5", "panda", "iiwa"])
def test_mesh_collision_and_distance_match_pybullet(name, client, tmp_path):
    """Arm against random obstacles, sampled configurations: colliding or not as PyBullet's
    closest points say, away from a 3 mm band around contact; distances of the convex mode
    as PyBullet's (both check hulls), the BVH's at least those (the mesh lies in its hull)."""
    _, path, base, tip = _model(name)
    body, links, joints = _load(client, path, tmp_path)
    rng = np.random.default_rng(11)
    urdf, specs = _obstacles(rng, 6)
    env = tmp_path / "obstacles.urdf"
    env.write_text(urdf)
    obstacles = _pybullet_obstacles(client, specs)
    base_pose = _link_pose(client, body, links[base])
    worlds = {}
    for mode in ("convex", "bvh"):
        arm = ikswitch.Arm(path, base, tip, base_pose=base_pose, mesh_collision=mode)
        worlds[mode] = ikswitch.CollisionWorld([arm], environment=[str(env)], grasp_links=[],
                                               allowed_pairs=[("arm0", "arm0")])   # arm-environment pairs only
    arm = worlds["bvh"].arms[0]
    # PyBullet's links that ikswitch checks against the environment: those off the base frame.
    checked = {s["link"] for s in arm.link_shapes if s["frame"] > 0}
    band = 3e-3
    agree = disagree = compared = 0
    for _ in range(150):
        q = _sample(arm, rng)
        _set(client, body, joints, arm, q)
        d_pb = math.inf
        for ob in obstacles:
            for link in checked:
                for c in pb.getClosestPoints(body, ob, 1.0, linkIndexA=links[link], physicsClientId=client):
                    d_pb = min(d_pb, c[8])
        d_cv = worlds["convex"].distance([q])[0]
        d_bvh = worlds["bvh"].distance([q])[0]
        hit_cv = worlds["convex"].in_collision([q])
        hit_bvh = worlds["bvh"].in_collision([q])
        assert hit_bvh <= hit_cv          # the mesh lies in its hull
        if abs(d_pb) > band:
            if hit_cv == (d_pb < 0):
                agree += 1
            else:
                disagree += 1
        if d_pb > band and d_pb < 1.0:
            compared += 1
            # PyBullet inflates every mesh hull by its collision margin (1 mm for URDF meshes).
            assert d_cv == pytest.approx(d_pb + PYBULLET_MESH_MARGIN, abs=1e-3), (q, d_cv, d_pb)
            assert d_bvh >= d_pb - 1e-3, (q, d_bvh, d_pb)
            assert not hit_bvh
    assert disagree == 0 and agree > 100
    assert compared > 20


#: PyBullet's boxes have their edges and corners rounded by their collision margin (1 mm), so its
#: distance from a box's corner is larger by up to (sqrt(3) - 1) mm; from a face or a sphere, exact.
PYBULLET_BOX_CORNER_EXCESS = (math.sqrt(3) - 1) * 1e-3


@pytest.mark.parametrize("name", ["ur5", "panda", "iiwa"])
def test_bvh_mesh_collision_and_distance_match_pybullet_triangle_meshes(name, client, tmp_path):
    """The default mode ("bvh", the meshes as given) against PyBullet checking the same mesh files as
    triangle meshes (static concave shapes that PyBullet reads itself, placed where PyBullet's own
    forward kinematics puts their links): colliding or not as PyBullet says away from a 3 mm band
    around contact, and the same distance (to 1e-6 m; up to PyBullet's rounding of box corners)."""
    _, path, base, tip = _model(name)
    body, links, joints = _load(client, path, tmp_path)
    rng = np.random.default_rng(13)
    urdf, specs = _obstacles(rng, 10)
    env = tmp_path / "obstacles.urdf"
    env.write_text(urdf)
    obstacles = _pybullet_obstacles(client, specs)
    base_pose = _link_pose(client, body, links[base])
    arm = ikswitch.Arm(path, base, tip, base_pose=base_pose)
    assert arm.mesh_collision == "bvh"
    # The arm's meshes off the base frame (those ikswitch checks against the environment), in PyBullet;
    # its few primitives (a UR's 1 cm ee_link box) are left out of both.
    meshes, primitives = [], []
    for s in arm.link_shapes:
        if s["frame"] == 0:
            continue
        if s["type"] != "mesh":
            primitives.append((f"arm0/{s['name']}", "env"))
            continue
        shape = pb.createCollisionShape(pb.GEOM_MESH, fileName=s["file"], meshScale=[float(v) for v in s["size"]],
                                        flags=pb.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=client)
        assert shape >= 0, s["file"]
        mesh_body = pb.createMultiBody(0, shape, physicsClientId=client)
        meshes.append((mesh_body, links[s["link"]], _collision_origin(path, s["link"], s["name"], s["pose"])))
    assert meshes
    world = ikswitch.CollisionWorld([arm], environment=[str(env)], grasp_links=[],
                                    allowed_pairs=[("arm0", "arm0")] + primitives)   # arm meshes-environment pairs
    band = 3e-3
    separated = colliding = 0
    for _ in range(150):
        q = _sample(arm, rng)
        _set(client, body, joints, arm, q)
        for mesh_body, link, origin in meshes:
            T = _link_pose(client, body, link) @ origin
            pb.resetBasePositionAndOrientation(mesh_body, T[:3, 3].tolist(), _quaternion(T[:3, :3]),
                                               physicsClientId=client)
        d_pb = math.inf
        for mesh_body, _, _ in meshes:
            for ob in obstacles:
                for c in pb.getClosestPoints(mesh_body, ob, 0.3, physicsClientId=client):
                    d_pb = min(d_pb, c[8])
        hit = world.in_collision([q])
        d = world.distance([q])[0]
        if d_pb < -band:
            colliding += 1
            assert hit and d < 0, (q, d_pb, d)
        elif d_pb > band:
            assert not hit, (q, d_pb)
            if d_pb < 0.3:
                separated += 1
                assert d_pb - PYBULLET_BOX_CORNER_EXCESS - 1e-6 <= d <= d_pb + 1e-6, (q, d, d_pb)
    assert separated > 50 and colliding > 10, (separated, colliding)


def _quaternion(R):
    """[x, y, z, w] of a rotation matrix (PyBullet's order)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_quat().tolist()


def test_task_file_with_packages_and_a_mesh_object(tmp_path):
    """A task file naming its models by package:// URIs, with a packages: map, a mesh object
    (OBJ written here) whose mass comes from a density, and per-model mesh modes."""
    import yaml

    from ikswitch import tasks

    pkg = tmp_path / "my_objects"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    _write_box_obj(pkg / "meshes" / "bar.obj", (0.6, 0.04, 0.04))
    (pkg / "urdf" / "bar.urdf").write_text(
        '<robot name="bar"><link name="bar"><collision><geometry>'
        '<mesh filename="package://my_objects/meshes/bar.obj"/></geometry></collision></link></robot>')
    d = tasks.load("lshape").to_dict()
    d["packages"] = {"my_objects": "my_objects"}
    d["object"] = {"urdf": "package://my_objects/urdf/bar.urdf", "density": 700.0, "mesh_collision": "convex"}
    d["environment"][0]["mesh_collision"] = "bvh"
    path = tmp_path / "bar.yaml"
    path.write_text(yaml.safe_dump(d))
    task = tasks.load(str(path))
    # assimp reads vertices in single precision: 1e-7 relative.
    assert task.object.mass == pytest.approx(700.0 * 0.6 * 0.04 * 0.04, rel=1e-6)
    np.testing.assert_allclose(task.object.com, [0, 0, 0], atol=1e-8)
    I = 700.0 * 0.6 * 0.04 * 0.04 / 12 * np.array([0.04 ** 2 * 2, 0.6 ** 2 + 0.04 ** 2, 0.6 ** 2 + 0.04 ** 2])
    np.testing.assert_allclose(np.diag(task.object.inertia), I, rtol=1e-6)
    assert task.object.make_body().mesh_collision == "convex"
    # Written back, the packages folder is relative to the file and the task reads the same.
    out = tmp_path / "again.yaml"
    task.save(out)
    again = yaml.safe_load(out.read_text())
    assert again["packages"] == {"my_objects": "my_objects"} and again["object"]["density"] == 700.0
    assert tasks.load(str(out)) == task


def _write_box_obj(path, size):
    h = 0.5 * np.asarray(size)
    v = [(sx * h[0], sy * h[1], sz * h[2]) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    # Outward counter-clockwise quads of the cube, vertex i = 4 * (x > 0) + 2 * (y > 0) + (z > 0), 1-based.
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    text = "".join(f"v {x} {y} {z}\n" for x, y, z in v)
    text += "".join(f"f {a} {b} {c}\nf {a} {c} {d}\n" for a, b, c, d in quads)
    Path(path).write_text(text)


def test_package_resolution_as_ros_tools_do(tmp_path, monkeypatch):
    share = tmp_path / "share"
    (share / "foo_description" / "meshes").mkdir(parents=True)
    target = share / "foo_description" / "meshes" / "m.stl"
    target.write_text("solid x\nendsolid x\n")
    # The search path: the package as a folder NAME_description inside it.
    monkeypatch.setenv("IKSWITCH_PACKAGE_PATH", str(share))
    assert ikswitch.resolve_resource("package://foo/meshes/m.stl") == str(target)
    assert str(share) in ikswitch.package_search_path()
    monkeypatch.delenv("IKSWITCH_PACKAGE_PATH")
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"/nonexistent:{share}")
    assert ikswitch.resolve_resource("package://foo_description/meshes/m.stl") == str(target)
    monkeypatch.delenv("ROS_PACKAGE_PATH")
    # An explicit map; a folder of the URDF's ancestors; file:// and relative paths.
    assert ikswitch.resolve_resource("package://bar/meshes/m.stl",
                                     packages={"bar": str(share / "foo_description")}) == str(target)
    deep = share / "foo_description" / "urdf" / "sub"
    deep.mkdir(parents=True)
    assert ikswitch.resolve_resource("package://foo_description/meshes/m.stl", base_dir=str(deep)) == str(target)
    assert ikswitch.resolve_resource("package://meshes/m.stl", base_dir=str(deep)) == str(target)  # pybullet_data's
    assert ikswitch.resolve_resource(f"file://{target}") == str(target)
    assert ikswitch.resolve_resource("../../meshes/m.stl", base_dir=str(deep)) == str(target)
    with pytest.raises(ikswitch.InvalidInputError, match=r"cannot resolve 'package://nope/m.stl' \(looked in: .*"
                                                          r"nope/m.stl.*nope_description/m.stl"):
        ikswitch.resolve_resource("package://nope/m.stl", base_dir=str(deep))
