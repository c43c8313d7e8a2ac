"""The validator on models with meshes and package:// URIs: PyBullet's hull margin
taken out of its distances, a mesh object read through its package (support
contacts, grasp widths, clearance and sinking as for the same object of boxes),
and a mesh arm (a Panda) with its fingers, its off-chain joints and the pairs
that touch at rest."""

import os
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import numpy as np
import pytest

import ikswitch
from ikswitch import tasks
from ikswitch.tasks import ArmSpec, ObjectSpec
from ikswitch.validate import grasp_half_widths, support_contacts
from ikswitch.validate.scene import Scene
from ikswitch.validate.urdf import MESH_MARGIN
from plans_v2 import REST_Z, lshape_plan

CLEARANCE = 0.001   # m, as in test_validate_plan.py: the fingertips are 2 mm above the board at the placement


def write_box_obj(path, size):
    """A closed box mesh, outward faces, centred at the origin."""
    h = 0.5 * np.asarray(size, dtype=float)
    v = [(sx * h[0], sy * h[1], sz * h[2]) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    text = "".join(f"v {x} {y} {z}\n" for x, y, z in v)
    text += "".join(f"f {a} {b} {c}\nf {a} {c} {d}\n" for a, b, c, d in quads)
    path.write_text(text)


def test_pybullet_hull_margin(tmp_path):
    """A box as an OBJ mesh against a sphere: PyBullet's distance plus MESH_MARGIN is
    the exact one, at a distance, near contact and in penetration."""
    import pybullet as p

    write_box_obj(tmp_path / "box.obj", (0.6, 0.04, 0.04))
    (tmp_path / "box.urdf").write_text('<robot name="b"><link name="l"><collision><geometry>'
                                       f'<mesh filename="{tmp_path / "box.obj"}"/></geometry></collision></link></robot>')
    (tmp_path / "ball.urdf").write_text('<robot name="s"><link name="l"><collision><geometry><sphere radius="0.05"/>'
                                        '</geometry></collision></link></robot>')
    cid = p.connect(p.DIRECT)
    try:
        box = p.loadURDF(str(tmp_path / "box.urdf"), useFixedBase=True, physicsClientId=cid)
        ball = p.loadURDF(str(tmp_path / "ball.urdf"), useFixedBase=True, physicsClientId=cid)
        for gap in (0.1, 0.01, 0.0005, -0.002):
            p.resetBasePositionAndOrientation(ball, [0.1, 0.0, 0.02 + 0.05 + gap], [0, 0, 0, 1], physicsClientId=cid)
            d = min(c[8] for c in p.getClosestPoints(box, ball, 1.0, -1, -1, physicsClientId=cid))
            assert d + MESH_MARGIN == pytest.approx(gap, abs=1e-6)
    finally:
        p.disconnect(cid)


def lshape_of_meshes(folder):
    """The bundled L-shape with each collision box an OBJ mesh of a package
    ``lshape_meshes`` in ``folder``, named by package:// URIs: its ObjectSpec."""
    pkg = folder / "lshape_meshes"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    root = ET.parse(ikswitch.urdf_path("lshape")).getroot()
    for k, geometry in enumerate(root.iter("geometry")):
        box = geometry.find("box")
        if box is None:
            continue
        write_box_obj(pkg / "meshes" / f"box{k}.obj", [float(v) for v in box.get("size").split()])
        geometry.remove(box)
        ET.SubElement(geometry, "mesh", filename=f"package://lshape_meshes/meshes/box{k}.obj")
    ET.ElementTree(root).write(pkg / "urdf" / "lshape.urdf")
    return ObjectSpec("package://lshape_meshes/urdf/lshape.urdf", packages={"lshape_meshes": str(pkg)})


@pytest.fixture(scope="module")
def lshape():
    task = tasks.load("lshape")
    return task.replace(params={**task.params, "clearance": CLEARANCE})


@pytest.fixture(scope="module")
def meshes(lshape, tmp_path_factory):
    """The L-shape task with the L made of meshes in a package."""
    return lshape.replace(object=lshape_of_meshes(tmp_path_factory.mktemp("models")))


def test_mesh_object_reads_as_its_boxes(lshape, meshes):
    """Support contacts (the hulls' vertices on the board) and grasp widths (rays
    from outside) of the mesh L are those of the L of boxes."""
    assert support_contacts(lshape, lshape.start_pose) == support_contacts(meshes, lshape.start_pose) == []
    T = lshape.start_pose.copy()
    T[2, 3] = REST_Z
    a, b = support_contacts(lshape, T), support_contacts(meshes, T)
    assert len(a) == 7                  # 8 box corners, one shared by both bars
    # PyBullet's hulls are good to about 4e-5 m (its hull of bar A is 35 um short at each end): the
    # corner the bars share is two vertices of the mesh L, 35 um apart
    assert 7 <= len(b) <= 8
    for x, y in ((a, b), (b, a)):
        for c in x:
            assert min(np.abs(c["point"] - d["point"]).max() for d in y) < 4e-5
    assert all(c["normal"].tolist() == [0, 0, 1] and c["friction"] == 0.4 for c in a + b)   # the board
    assert grasp_half_widths(meshes) == [pytest.approx((0.02, 0.02), abs=4e-5)] * 2
    assert grasp_half_widths(lshape) == [pytest.approx((0.02, 0.02))] * 2


def test_mesh_object_plan_validates_as_with_boxes(lshape, meshes):
    """The hand-built plan (down onto the board, an IK switch, up) is valid for both,
    with the same support contacts, grip force and clearance figures."""
    task, plan = lshape_plan(lshape, lshape.make_arms())
    reports = [ikswitch.validate(t.replace(goal_pose=task.goal_pose), plan) for t in (lshape, meshes)]
    for r in reports:
        assert r.ok, str(r)
    a, b = (r.checks for r in reports)
    assert a["support_contacts"] == [7] and b["support_contacts"] in ([7], [8])
    assert b["required_grip_force"] == pytest.approx(a["required_grip_force"], abs=1e-6)
    assert b["min_clearance"] == pytest.approx(a["min_clearance"], abs=4e-5)


def test_mesh_object_sinking_is_measured_without_the_margin(lshape, meshes):
    """Placed 1.5 mm into the board, both objects sink by 1.5 mm (not 2.5 mm for the mesh)."""
    task, plan = lshape_plan(lshape, lshape.make_arms(), rest_z=REST_Z - 0.0015)
    for t in (lshape, meshes):
        report = ikswitch.validate(t.replace(goal_pose=task.goal_pose), plan)
        sinks = [f for f in report.failures if "sinks" in f]
        assert sinks, report.failures
        depths = [float(f.split("sinks ")[1].split(" m")[0]) for f in sinks]
        assert max(depths) == pytest.approx(0.0015, abs=4e-5), sinks


def panda(**kw):
    import pybullet_data

    return ArmSpec("panda", os.path.join(pybullet_data.getDataPath(), "franka_panda/panda.urdf"), "panda_link0",
                   "panda_hand", **kw)


def test_panda_fingers_rest_contacts_and_off_chain_joints():
    """A Panda from pybullet_data (OBJ meshes): its fingers (on their own prismatic
    joints) are its fingers where the TCP is between them, the pairs the planner leaves out as touching at rest
    are left out here too, and the fingers stand at the given joint positions."""
    lsh = tasks.load("lshape")
    scene = Scene(SimpleNamespace(arms=[panda()], environment=[], object=lsh.object))
    arm = scene.arms[0]
    names = lambda pairs: {tuple(sorted(arm.link_names[x].split("/")[1] for x in p)) for p in pairs}   # noqa: E731
    # the fingers are the links the closing line through the TCP runs through: none at the
    # hand's flange, the two fingers (opened) at the point between their pads
    assert not arm.fingers
    spec = panda()
    held = Scene(SimpleNamespace(arms=[ArmSpec("panda", spec.urdf, "panda_link0", "panda_grasptarget",
                                               joint_positions={"panda_finger_joint1": 0.04})],
                                 environment=[], object=lsh.object)).arms[0]
    assert {held.link_names[f] for f in held.fingers} == {"panda/panda_leftfinger", "panda/panda_rightfinger"}
    assert all(scene.margin[(arm.body, link)] == MESH_MARGIN for link in arm.links)
    planner = ikswitch.CollisionWorld([ikswitch.Arm(panda().urdf, "panda_link0", "panda_hand")], environment=[],
                                      grasp_links=[])
    theirs = {tuple(sorted(n.split("/")[1] for n in p)) for p in planner.reference_contacts}
    assert theirs and theirs <= names(arm.rest_contacts)
    # closed, the fingers touch each other; opened 4 cm each they stand 8 cm apart
    assert ("panda_leftfinger", "panda_rightfinger") in names(arm.rest_contacts)
    opened = Scene(SimpleNamespace(arms=[panda(joint_positions={"panda_finger_joint1": 0.04,
                                                                "panda_finger_joint2": 0.04})],
                                   environment=[], object=lsh.object)).arms[0]
    assert ("panda_leftfinger", "panda_rightfinger") not in {
        tuple(sorted(opened.link_names[x].split("/")[1] for x in p)) for p in opened.rest_contacts}


def test_distances_agree_with_fcl_at_corners_and_edges(lshape):
    """The validator's distances (PyBullet, boxes and cylinders as hulls, margins taken
    back) against the planner's FCL world at random configurations of the arms, pair
    by pair: the closest pair FCL finds measures in PyBullet never more than 4e-5 m
    farther (PyBullet's hull of a long box can be 35 um short of it at its ends), and
    mostly within 2e-5 m. Closer by up to 0.2 mm where FCL's GJK overestimates: two
    cylinders of a VS060 wrist 16.07 mm apart (a minimisation over both solids)
    are 16.22 mm apart for FCL, 16.08 mm for PyBullet's hulls. PyBullet's own
    primitives, with their corners rounded by the margin, read up to 0.73 mm too far."""
    from ikswitch import _core
    from ikswitch.validate import collision
    from ikswitch.validate.scene import scene_of

    world = _core.CollisionWorld(lshape.make_arms(), object_urdf=lshape.object.urdf,
                                 environment=[(e.urdf, np.array(e.pose)) for e in lshape.environment],
                                 arm_names=lshape.arm_names)
    rng = np.random.default_rng(5)
    gaps, kinds = [], set()
    with scene_of(lshape) as scene:
        pairs = {pr.names: pr for pr in collision.pairs_of(scene)[0]}
        arms = scene.arms
        for _ in range(150):
            qs = [rng.uniform(np.maximum(a.lower, -np.pi), np.minimum(a.upper, np.pi)) for a in arms]
            d, a, b, kind = world.distance(qs, object_pose=lshape.start_pose, holding=[False, False])[:4]
            pr = pairs.get((a, b)) or pairs.get((b, a))
            if pr is None or not 0 < d < 0.1:
                continue
            for i, q in enumerate(qs):
                scene.set_arm(i, q)
            scene.set_object(lshape.start_pose)
            pts = scene.p.getClosestPoints(pr.a[0], pr.b[0], 0.3, pr.a[1], pr.b[1], physicsClientId=scene.cid)
            mine = min(pt[8] for pt in pts) + pr.pad
            assert d - 2e-4 <= mine <= d + 4e-5, (a, b, d, mine)
            gaps.append(mine - d)
            kinds.add(kind)
    assert len(gaps) > 30 and len(kinds) >= 2, (len(gaps), kinds)
    assert np.mean(np.abs(gaps) < 2e-5) > 0.8, gaps


def _rod_vertices():
    """The hexagonal rod's vertices (object frame), read from its OBJ file."""
    path = os.path.join(os.path.dirname(tasks.builtin_path("panda_rod")), "models", "hex_rod.obj")
    return np.array([[float(v) for v in line.split()[1:4]] for line in open(path) if line.startswith("v ")])


def _rod_on(R, xy, height):
    """The rod turned by R, its lowest vertex at ``height`` above z = 0, at ``xy``."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = [xy[0], xy[1], height - float(np.min(_rod_vertices() @ R[:3, :3].T, axis=0)[2])]
    return T


def _object_environment_verdicts(scene, task, T, clearance=0.003):
    """Per environment link: (its name, the worst violation or None, the distance to a
    support or None) of the object at T, as the clearance check of a resting object measures them."""
    from ikswitch.validate import collision

    scene.set_object(T)
    support = collision._Support(task, scene.object_geometry, scene)
    out = {}
    for pr in collision.pairs_of(scene)[0]:
        if pr.kind == "object-environment":
            pts = scene.p.getClosestPoints(pr.a[0], pr.b[0], collision.QUERY_DISTANCE, pr.a[1], pr.b[1],
                                           physicsClientId=scene.cid)
            _, worst, near = collision._measure(pr, pts, support, collision._Segment(None, 1), clearance,
                                                {"min_clearance": None}, T)
            out[pr.names[1]] = (worst, near)
    return out


def test_mesh_object_on_its_support_is_recognised_on_face_edge_and_corner(tmp_path):
    """The mesh rod of panda_rod resting on the table on a face, an edge and one corner:
    the closest points are on the support (PyBullet reports its point on the table up to
    both collision margins above the top on a corner); 1 mm into the table it sinks
    1 mm; 1 mm above a block on the table (not a support, its top parallel to it) is a
    clearance violation, and so is resting on it."""
    from scipy.spatial.transform import Rotation

    (tmp_path / "block.urdf").write_text(
        '<robot name="block"><link name="block"><collision><origin xyz="0.5 0.5 0.025"/><geometry>'
        '<box size="0.6 0.2 0.05"/></geometry></collision></link></robot>')
    task = tasks.load("panda_rod")
    scene = Scene(SimpleNamespace(arms=[], object=task.object, environment=list(task.environment) + [
        tasks.EnvironmentSpec(str(tmp_path / "block.urdf"))]))
    poses = {"face": Rotation.from_euler("x", 90, degrees=True).as_matrix(), "edge": np.eye(3),
             "corner": Rotation.from_euler("xyz", [0.3, 1.1, 0.4]).as_matrix()}
    for what, R in poses.items():
        on = _object_environment_verdicts(scene, task, _rod_on(R, (0.5, -0.4), 0.0))
        worst, near = on["env/table_top"]
        assert worst is None and near == pytest.approx(0.0, abs=1e-6), (what, worst, near)
        worst, near = _object_environment_verdicts(scene, task, _rod_on(R, (0.5, -0.4), -0.001))["env/table_top"]
        assert worst is not None and worst[1] == "collision" and "sinks" in worst[2], (what, worst)
        assert worst[0] == pytest.approx(-0.001, abs=1e-5), (what, worst)
        worst, near = _object_environment_verdicts(scene, task, _rod_on(R, (0.5, 0.5), 0.051))["env/block"]
        assert worst is not None and worst[1] == "clearance" and near is None, (what, worst)
        assert worst[0] == pytest.approx(0.001, abs=1e-5), (what, worst)
        worst, _ = _object_environment_verdicts(scene, task, _rod_on(R, (0.5, 0.5), 0.05))["env/block"]
        assert worst is not None and worst[0] == pytest.approx(0.0, abs=1e-6), (what, worst)


def test_an_object_resting_across_a_body_flush_with_its_support(tmp_path):
    """The chair frame resting on an edge of its hull on the board, that edge across the
    top of the right pedestal, which is flush with the board (a placement of chair seed 6
    in a benchmark). The hulls touch within their margins, PyBullet's penetration solver
    turns the pair's normal off the board's, and the point counts as on the support
    because with the frame lifted 5 mm the pair is 5 mm apart with its closest points on
    the board's plane. A block standing on the board 1 mm beside the frame is still a
    clearance violation, and 1 mm into the board the frame still sinks."""
    from ikswitch.validate import collision

    task = tasks.load("chair")
    T = np.eye(4)
    T[:3] = [[-0.590701506615844, -0.04322284337703864, -0.8057316649432217, 0.32784577747060933],
             [-0.7968805310876664, -0.1255487363488959, 0.5909474883393904, 0.12032983479010202],
             [-0.12670102310246123, 0.991145448767031, 0.03971838532959454, 0.04764274121167486]]
    scene = Scene(SimpleNamespace(arms=[], object=task.object, environment=list(task.environment)))
    V = scene.object_geometry[0]
    W = V @ T[:3, :3].T + T[:3, 3]
    T[2, 3] -= W[:, 2].min()                          # its lowest hull points on the board's top, z = 0
    W = V @ T[:3, :3].T + T[:3, 3]
    low = W[W[:, 2] < 1e-6]
    assert len(low) == 2 and low[:, 0].min() < -0.25 < 0.25 < low[:, 0].max()   # across the pedestal's top
    pair = next(pr for pr in collision.pairs_of(scene)[0] if pr.names == ("object", "env/pedestal_right"))
    scene.set_object(T)
    pts = scene.p.getClosestPoints(pair.a[0], pair.b[0], 0.01, pair.a[1], pair.b[1], physicsClientId=scene.cid)
    assert min(pt[8] for pt in pts) < 0 and min(pt[7][2] for pt in pts) < collision._NORMAL_COS   # turned
    on = _object_environment_verdicts(scene, task, T)
    for link in ("env/pedestal_right", "env/support_surface"):
        worst, near = on[link]
        assert worst is None and near == pytest.approx(0.0, abs=1e-4), (link, worst, near)
    sunk = T.copy()
    sunk[2, 3] -= 0.001
    worst, _ = _object_environment_verdicts(scene, task, sunk)["env/support_surface"]
    assert worst is not None and "sinks" in worst[2] and worst[0] == pytest.approx(-0.001, abs=1e-4), worst

    x = W[np.argmin(W[:, 0])]                         # the frame's point farthest in -x
    assert 0 < x[2] < 0.1
    (tmp_path / "block.urdf").write_text(
        '<robot name="block"><link name="block"><collision><origin xyz="%.6f %.6f 0.05"/><geometry>'
        '<box size="0.1 0.1 0.1"/></geometry></collision></link></robot>' % (x[0] - 0.001 - 0.05, x[1]))
    scene = Scene(SimpleNamespace(arms=[], object=task.object, environment=list(task.environment) + [
        tasks.EnvironmentSpec(str(tmp_path / "block.urdf"))]))
    worst, near = _object_environment_verdicts(scene, task, T)["env/block"]
    assert worst is not None and worst[1] == "clearance" and near is None, worst
    assert worst[0] == pytest.approx(0.001, abs=1e-4), worst


@pytest.mark.parametrize("name", ["lshape", "chair", "ur5_bar", "panda_rod", "ur5_trio"])
def test_the_planners_grasp_model_is_the_validators(name):
    """Stage 2's statics hold the object as the validator checks it: per arm the same
    finger opening on the object (the planner from the URDF's collision box holding the
    TCP or the object's hull, the validator from PyBullet's shapes) and the same pad
    half length (the planner from the hand's URDF shapes on the last frame, the validator
    from PyBullet's hulls of the hand's links): 10 mm for the VS060's and the UR5's box
    fingers, 8.7 mm for the Panda's mesh fingers."""
    from ikswitch import _core
    from ikswitch.planner import system_of
    from ikswitch.validate import grasp_half_widths
    from ikswitch.validate.scene import scene_of

    task = tasks.load(name)
    planner = _core.grasp_contact_model(system_of(task))
    with scene_of(task) as scene:
        pads = [arm.pad_half_length for arm in scene.arms]
    widths = grasp_half_widths(task)
    assert len(planner) == len(pads) == task.num_arms
    for mine, pad, (w_pos, w_neg) in zip(planner, pads, widths):
        assert mine["pad_half_length"] == pytest.approx(pad, abs=1e-6)       # PyBullet's float vertices
        assert mine["half_width"] == pytest.approx(0.5 * (w_pos + w_neg), abs=1e-6)
        assert 0.008 < mine["pad_half_length"] <= 0.0100001


def test_panda_mesh_finger_pads_are_line_contacts():
    """The Panda's fingers are meshes: each pad is a line contact along TCP x of half
    the extent of the finger's inner face (its OBJ's vertices within PAD_DEPTH of the
    innermost along the closing axis, the finger frame's y, read here from the file),
    not a point; the rod of panda_rod on one corner, held by one Panda, needs within
    the Franka hand's 70 N with such pads, and more with point pads (an independent LP;
    the validator took the pads as points and refused the planner's placement)."""
    import pybullet_data
    from scipy.optimize import linprog
    from scipy.spatial.transform import Rotation

    from ikswitch.validate import scene as scene_module, statics

    path = os.path.join(pybullet_data.getDataPath(), "franka_panda/meshes/collision/finger.obj")
    V = np.array([[float(v) for v in line.split()[1:4]] for line in open(path) if line.startswith("v ")])
    face = V[V[:, 1] <= V[:, 1].min() + scene_module.PAD_DEPTH]
    expected = min(face[:, 0].max(), -face[:, 0].min())
    assert 0.008 < expected < 0.0095          # the pad is about 17.5 mm wide
    task = tasks.load("panda_rod")
    with scene_module.scene_of(task) as scene:
        for arm in scene.arms:
            assert arm.pad_half_length == pytest.approx(expected, abs=1e-6)     # PyBullet's float vertices
        # a placement of the planner's (a release of panda_rod, seed 0): the rod on one corner, tilted
        R = Rotation.from_matrix([[0.337749618, -0.154047382, -0.928544344], [0.351193407, 0.935898296, -0.027523988],
                                  [0.873263068, -0.316802435, 0.370199717]]).as_matrix()
        T = _rod_on(R, (0.56466334, 0.076956077), 0.0)
        contacts = statics.support_contacts(task, T, scene.object_shape)
        assert len(contacts) == 1             # one corner
        pads = [arm.pad_half_length for arm in scene.arms]
        r = statics.static_equilibrium(task, T, [0], contacts, scene.object_shape, pads)
        assert r["feasible"], r["reason"]
    # independent LP: the corner's and the four finger points' forces in 48-edge pyramids, a
    # squeeze s on each pad (split freely between its two points), least s
    mass, g = task.object.mass, np.array([0.0, 0.0, -9.81])
    com = T[:3, :3] @ np.asarray(task.object.com) + T[:3, 3]
    G = T @ np.asarray(task.grasps[0])
    x, y, z, o = G[:3, 0], G[:3, 1], G[:3, 2], G[:3, 3]
    a = 2 * np.pi * np.arange(48) / 48

    def least_squeeze(half):
        blocks = [(contacts[0]["point"], np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), 0.5,
                   None)]
        for side, n in ((0.02, -y), (-0.02, y)):
            for e in ((half, -half) if half > 0 else (0.0,)):
                blocks.append((o + side * y + e * x, n, x, z, 0.5, side))
        cols, owner = [], []
        for p, n, t1, t2, mu, side in blocks:
            for t in a:
                f = n + mu * (np.cos(t) * t1 + np.sin(t) * t2)
                cols.append(np.concatenate([f, np.cross(p - com, f)]))
                owner.append(side)
        A = np.zeros((8, len(cols) + 1))
        A[:6, :-1] = np.array(cols).T
        for r, side in enumerate((0.02, -0.02)):
            A[6 + r, :-1] = [o_ == side for o_ in owner]
            A[6 + r, -1] = -1.0
        c = np.zeros(len(cols) + 1)
        c[-1] = 1.0
        res = linprog(c, A_eq=A, b_eq=np.concatenate([-mass * g, np.zeros(5)]), method="highs")
        return res.x[-1]

    assert r["grip_forces"][0] == pytest.approx(least_squeeze(pads[0]), rel=1e-4)
    assert least_squeeze(pads[0]) < 70.0 < least_squeeze(0.0)


def test_an_arm_without_a_limits_file_is_checked_at_its_documented_accelerations(lshape):
    """A Panda has no acceleration limits file: the validator checks its accelerations
    against the documented default, each joint's URDF velocity limit (read here from
    the XML) over 0.25 s, and a plan that accelerates one joint past it is refused."""
    spec = panda()
    arm = Scene(SimpleNamespace(arms=[spec], environment=[], object=lshape.object)).arms[0]
    root = ET.parse(spec.urdf).getroot()
    velocity = {j.get("name"): float(j.find("limit").get("velocity")) for j in root.iter("joint")
                if j.find("limit") is not None}
    expected = np.array([velocity[n] / 0.25 for n in arm.joint_names])
    assert len(arm.joint_names) == 7 and np.all(np.isfinite(expected))
    np.testing.assert_allclose(arm.acceleration, expected, rtol=1e-12)
    panda_rod = tasks.load("panda_rod")
    r = ikswitch.plan(panda_rod, seed=0)
    assert r.success, r.status
    report = ikswitch.validate(panda_rod, r)
    assert report.ok and 0.5 < report.checks["max_joint_acceleration_ratio"] <= 1 + 1e-6, str(report)
    slower = panda_rod.replace(params=dict(panda_rod.params, acceleration_scaling=0.5 * panda_rod.params.get(
        "acceleration_scaling", 0.3)))
    refused = ikswitch.validate(slower, r)
    assert not refused.ok and "accelerates at" in str(refused), str(refused)


def test_a_gripper_of_one_link_has_its_finger_boxes_for_pads():
    """example-robot-data's UR5 gripper is three boxes of its tool0 link (two fingers
    and the bar between them) and a marker box on the leaf ee_link: its fingers are
    tool0's finger boxes the closing line runs through, and a pad's half length is
    half their extent along TCP x (their URDF size, read here from the XML)."""
    ur5_bar = tasks.load("ur5_bar")
    arm = Scene(ur5_bar).arms[0]
    assert {arm.link_names[f] for f in arm.fingers} == {"left/tool0"}
    root = ET.parse(ur5_bar.arms[0].file_urdf).getroot()
    tool0 = next(link for link in root.iter("link") if link.get("name") == "tool0")
    sizes = [[float(v) for v in c.find("geometry/box").get("size").split()] for c in tool0.findall("collision")]
    fingers = [sz for sz in sizes if sz[2] > sz[0]]          # the two upright boxes, 50 mm tall
    assert len(fingers) == 2
    # TCP = tool0 turned +90 deg about z: TCP x is tool0's y
    assert arm.pad_half_length == pytest.approx(0.5 * fingers[0][1], abs=1e-9)
