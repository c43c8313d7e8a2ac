"""Bad input raises a ValueError that says what is wrong; nothing crashes."""

import numpy as np
import pytest

import ikswitch
import ikswitch.planner

VS060 = ikswitch.urdf_path("denso_vs060")


def test_missing_and_malformed_urdf(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        ikswitch.Arm(str(tmp_path / "nope.urdf"), "base_link", "tcp")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot")
    with pytest.raises(ValueError, match="malformed"):
        ikswitch.Arm(str(bad), "a", "b")
    truncated = tmp_path / "truncated.urdf"
    truncated.write_text(open(VS060).read()[:3000])
    with pytest.raises(ValueError, match="malformed"):
        ikswitch.Arm(str(truncated), "base_link", "tcp")
    with pytest.raises(ValueError, match="malformed|cannot read"):
        ikswitch.RigidBody.from_urdf(str(bad))


def test_unknown_links():
    with pytest.raises(ValueError, match="no tip link named 'gripper_tip'"):
        ikswitch.Arm(VS060, "base_link", "gripper_tip")
    with pytest.raises(ValueError, match="no base link named 'world'"):
        ikswitch.Arm(VS060, "world", "tcp")
    with pytest.raises(ValueError, match="not an ancestor"):
        ikswitch.Arm(VS060, "tcp", "base_link")


def test_non_rigid_poses(vs060):
    T = np.eye(4)
    T[0, 0] = 1.5
    with pytest.raises(ValueError, match="not a rotation matrix"):
        vs060.ik(T)
    with pytest.raises(ValueError, match="4x4"):
        vs060.ik(np.eye(3))
    T = np.eye(4)
    T[3, 2] = 0.3
    with pytest.raises(ValueError, match="last row"):
        vs060.ik(T)
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        vs060.ik(T)
    with pytest.raises(ValueError, match="expected an array of numbers"):
        vs060.ik("identity")
    with pytest.raises(ValueError, match="base_pose"):
        ikswitch.Arm(VS060, "base_link", "tcp", base_pose=np.ones((4, 4)))


def test_bad_joint_vectors(vs060, cell):
    with pytest.raises(ValueError, match="expected 6 joint values, got 5"):
        vs060.fk(np.zeros(5))
    with pytest.raises(ValueError, match="NaN"):
        vs060.fk([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="1-D"):
        vs060.jacobian(np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"\(m, 6\)"):
        vs060.fk_batch(np.zeros((3, 5)))
    with pytest.raises(ValueError, match="NaN"):
        vs060.fk_batch(np.full((2, 6), np.inf))
    with pytest.raises(ValueError, match="expected 2"):
        cell.world.in_collision([np.zeros(6)], object_pose=np.eye(4))
    with pytest.raises(ValueError, match="arm 1: expected 6"):
        cell.world.in_collision([np.zeros(6), np.zeros(7)], object_pose=np.eye(4))
    with pytest.raises(ValueError, match="give object_pose"):
        cell.world.in_collision([np.zeros(6), np.zeros(6)])
    with pytest.raises(ValueError, match="holding"):
        cell.world.in_collision([np.zeros(6), np.zeros(6)], object_pose=np.eye(4), holding=[True])
    with pytest.raises(ikswitch.InvalidInputError, match="holding: expected True or False per arm, got 'yes'"):
        cell.world.in_collision([np.zeros(6), np.zeros(6)], object_pose=np.eye(4), holding=["yes", True])


def test_errors_are_ikswitch_errors(vs060):
    with pytest.raises(ikswitch.InvalidInputError):
        vs060.fk(np.zeros(2))


@pytest.fixture(scope="module")
def lshape():
    return ikswitch.tasks.load("lshape")


@pytest.mark.parametrize("name", ["keep_partial", "plan_regrasps"])
@pytest.mark.parametrize("value", ["yes", 1, 0, None, 1.0])
def test_boolean_planner_parameters_take_only_bools(lshape, name, value):
    with pytest.raises(ikswitch.InvalidInputError, match=f"planner parameter '{name}' must be True or False"):
        ikswitch.planner.plan(lshape, timeout=0.3, **{name: value})


def test_boolean_planner_parameters_accept_bools(lshape):
    r = ikswitch.planner.plan(lshape, timeout=5, keep_partial=np.bool_(False), plan_regrasps=False)
    assert r.success and r.plan is None      # stage 1 only
    with pytest.raises(ikswitch.InvalidInputError, match="'partial_extension' must be True or False"):
        ikswitch.planner.plan(lshape, timeout=0.3, planner="ompl-projected", partial_extension="no")


@pytest.mark.parametrize("name", ["regrasp_backoff", "regrasp_penalty", "blacklist_radius", "rotation_weight",
                                  "stage1_share", "switch_family_tolerance"])
@pytest.mark.parametrize("value", [-1, -1e-9, float("nan"), float("inf"), "0.1", True])
def test_nonnegative_planner_parameters(lshape, name, value):
    with pytest.raises(ikswitch.InvalidInputError, match=f"planner parameter '{name}' must be"):
        ikswitch.planner.plan(lshape, timeout=0.3, **{name: value})


@pytest.mark.parametrize("value", [-1, 1.5, 1001, True])
def test_switch_family_failures_is_a_count(lshape, value):
    with pytest.raises(ikswitch.InvalidInputError, match="planner parameter 'switch_family_failures' must"):
        ikswitch.planner.plan(lshape, timeout=0.3, switch_family_failures=value)


def test_projected_delta_and_lambda(lshape):
    # delta is OMPL's validity-checking resolution too, a fraction in (0, 1).
    with pytest.raises(ikswitch.InvalidInputError, match="'delta' must be below 1"):
        ikswitch.planner.plan(lshape, timeout=0.3, planner="ompl-projected", delta=1.0)
    with pytest.raises(ikswitch.InvalidInputError, match="'lambda' must be > 1"):
        ikswitch.planner.plan(lshape, timeout=0.3, planner="ompl-projected", **{"lambda": 1.0})


def test_task_file_boolean_and_nonnegative_parameters(lshape):
    for name, value, problem in [("keep_partial", "yes", "must be true or false"),
                                 ("plan_regrasps", 1, "must be true or false"),
                                 ("regrasp_backoff", -1, r"must be in \[0, inf\), got -1"),
                                 ("regrasp_penalty", -0.5, r"must be in \[0, inf\), got -0.5"),
                                 ("stage1_share", -1, r"must be in \[0, inf\), got -1"),
                                 ("switch_family_failures", 2.5, r"must be an integer")]:
        with pytest.raises(ValueError, match=rf"field 'params\.{name}' {problem}"):
            lshape.replace(params={**lshape.params, name: value})
    assert lshape.replace(params={**lshape.params, "keep_partial": False}).params["keep_partial"] is False


def seven_joint_urdf(tmp_path):
    """The VS060 with its left finger on a revolute joint: base_link -> left_finger has 7 joints."""
    text = open(VS060).read()
    start = text.index('<joint name="left_finger_joint" type="fixed">')
    end = text.index("</joint>", start)
    joint = text[start:end].replace('type="fixed"', 'type="revolute"')
    joint += '  <axis xyz="0 0 1"/>\n    <limit lower="-1" upper="1" effort="1" velocity="1"/>\n  '
    path = tmp_path / "vs060_finger.urdf"
    path.write_text(text[:start] + joint + text[end:])
    return path


def test_expected_dof_of_an_arm(tmp_path):
    with pytest.raises(ikswitch.InvalidInputError,
                       match=r"'base_link' -> 'link5' has 5 joints \(joint1, .*joint5\), expected_dof is 6"):
        ikswitch.Arm(VS060, "base_link", "link5", expected_dof=6)
    assert ikswitch.Arm(VS060, "base_link", "link5").dof == 5      # no expectation: a 5-joint arm
    assert ikswitch.Arm(VS060, "base_link", "tcp", expected_dof=6).dof == 6
    urdf = seven_joint_urdf(tmp_path)
    assert ikswitch.Arm(urdf, "base_link", "left_finger").dof == 7
    with pytest.raises(ikswitch.InvalidInputError, match="has 7 joints .*left_finger_joint.*expected_dof is 6"):
        ikswitch.Arm(urdf, "base_link", "left_finger", expected_dof=6)
    for bad in (0, -6, 6.0, True, "6"):
        with pytest.raises(ikswitch.InvalidInputError, match="expected_dof must be a positive integer"):
            ikswitch.Arm(VS060, "base_link", "tcp", expected_dof=bad)


def test_task_arm_with_the_wrong_number_of_joints(lshape, tmp_path):
    from ikswitch.tasks import ArmSpec

    left = lshape.arms[0]
    short = ArmSpec("left", "denso_vs060", tip_link="link5", base_pose=left.base_pose)
    with pytest.raises(ValueError, match=r"field 'arms\[0\]' \(arm 'left'\): cannot build the arm: .*'link5' has 5 "
                                         r"joints .*expected_dof is 6 \(the joints listed in denso_vs060_limits.json"):
        lshape.replace(arms=[short, lshape.arms[1]])
    # A stated dof wins over the limits file: the chain is accepted and the start is checked against it.
    with pytest.raises(ValueError, match=r"field 'start_q\[0\]' \(arm 'left'\) must have 5 joint values, got 6"):
        lshape.replace(arms=[ArmSpec("left", "denso_vs060", tip_link="link5", base_pose=left.base_pose, dof=5),
                             lshape.arms[1]])
    # A longer chain (7 joints, the limits file beside it lists 6).
    urdf = seven_joint_urdf(tmp_path)
    (tmp_path / "vs060_finger_limits.json").write_text(
        open(VS060.replace(".urdf", "_limits.json")).read())
    long = ArmSpec("right", str(urdf), tip_link="left_finger", base_pose=lshape.arms[1].base_pose)
    assert long.expected_dof == 6
    with pytest.raises(ValueError, match=r"field 'arms\[1\]' \(arm 'right'\): .*has 7 joints.*expected_dof is 6"):
        lshape.replace(arms=[lshape.arms[0], long])
    # A task file may state dof; it is read, checked and written back.
    d = lshape.to_dict()
    d["arms"][0]["dof"] = 5
    with pytest.raises(ValueError, match=r"field 'arms\[0\]' \(arm 'left'\): cannot build the arm: .*'tcp' has 6 "
                                         r"joints.*expected_dof is 5"):
        ikswitch.Task.from_dict(d)
    d["arms"][0]["dof"] = 6
    t = ikswitch.Task.from_dict(d)
    assert t.arms[0].dof == 6 and t.to_dict()["arms"][0]["dof"] == 6 and "dof" not in t.to_dict()["arms"][1]
    d["arms"][0]["dof"] = "six"
    with pytest.raises(ValueError, match=r"field 'arms\[0\]\.dof' must be a positive integer"):
        ikswitch.Task.from_dict(d)


# Robot descriptions with meshes: each error names the link and the file (meshes written here).

def _mesh_urdf(tmp_path, mesh_file, scale="1 1 1", fixed=False, name="m.urdf"):
    joint = ("<joint name='j' type='fixed'><parent link='base'/><child link='arm_link'/></joint>" if fixed else
             "<joint name='j' type='revolute'><parent link='base'/><child link='arm_link'/><axis xyz='0 0 1'/>"
             "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>")
    p = tmp_path / name
    p.write_text(f"<robot name='m'><link name='base'/><link name='arm_link'><collision><geometry>"
                 f"<mesh filename='{mesh_file}' scale='{scale}'/></geometry></collision></link>{joint}</robot>")
    return str(p)


def test_mesh_that_does_not_resolve(tmp_path):
    urdf = _mesh_urdf(tmp_path, "package://no_such_pkg/meshes/a.stl")
    with pytest.raises(ikswitch.InvalidInputError,
                       match=r"link 'arm_link': mesh: cannot resolve 'package://no_such_pkg/meshes/a.stl' "
                             r"\(looked in: .*no_such_pkg/meshes/a.stl.*no_such_pkg_description/meshes/a.stl"):
        ikswitch.Arm(urdf, "base", "arm_link")
    with pytest.raises(ikswitch.InvalidInputError, match=r"cannot resolve 'gone.obj' \(looked in: .*gone.obj\)"):
        ikswitch.RigidBody.from_urdf(_mesh_urdf(tmp_path, "gone.obj", fixed=True))


@pytest.mark.parametrize("content,problem", [
    (b"solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 zz\n", "cannot read mesh file"),   # corrupt STL
    (b"\x00\x01\x02 garbage, not a mesh", "cannot read mesh file"),
    (b"# nothing\n", "cannot read mesh file|empty mesh"),                                  # an empty OBJ
    (b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "empty mesh"),                               # one zero-area triangle
])
def test_corrupt_and_empty_meshes(tmp_path, content, problem):
    suffix = ".stl" if content.startswith(b"solid") else ".obj"
    mesh = tmp_path / f"bad{suffix}"
    mesh.write_bytes(content)
    with pytest.raises(ikswitch.InvalidInputError, match=rf"link 'arm_link'.*({problem})") as e:
        ikswitch.Arm(_mesh_urdf(tmp_path, mesh.name), "base", "arm_link")
    assert f"'{mesh}'" in str(e.value)


def test_open_mesh_with_a_density(tmp_path):
    (tmp_path / "open.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "f 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n")
    urdf = _mesh_urdf(tmp_path, "open.obj", fixed=True)
    body = ikswitch.RigidBody.from_urdf(urdf)            # collision checking needs no closed surface
    assert body.shapes[0]["closed"] is False
    with pytest.raises(ikswitch.InvalidInputError,
                       match=r"link 'arm_link': mesh '.*open.obj' is not a closed surface \(4 open edges"):
        ikswitch.RigidBody.from_urdf(urdf, density=700.0)
    # In a task: the object's density field.
    from ikswitch import tasks
    d = tasks.load("lshape").to_dict()
    d["object"] = {"urdf": urdf, "density": 700.0}
    with pytest.raises(ValueError, match=r"field 'object.urdf' cannot read the object: .*not a closed surface"):
        tasks.Task.from_dict(d)


def test_non_manifold_mesh_with_a_density(tmp_path):
    # Two outward tetrahedra sharing one edge (vertices 1-2): that edge has four triangles.
    (tmp_path / "bowtie.obj").write_text(
        "v 0 0 0\nv 0 0 1\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\n"
        "f 2 3 4\nf 1 4 3\nf 1 2 4\nf 1 3 2\nf 2 5 6\nf 1 6 5\nf 1 2 6\nf 1 5 2\n")
    urdf = _mesh_urdf(tmp_path, "bowtie.obj", fixed=True)
    assert ikswitch.RigidBody.from_urdf(urdf).shapes[0]["closed"] is False   # fine for collision checking
    with pytest.raises(ikswitch.InvalidInputError,
                       match=r"link 'arm_link': mesh '.*bowtie.obj' is not a closed surface "
                             r"\(0 open edges, 1 non-manifold edge\), so it has no volume"):
        ikswitch.RigidBody.from_urdf(urdf, density=700.0)


def test_zero_mesh_scale(tmp_path):
    (tmp_path / "t.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n")
    with pytest.raises(ikswitch.InvalidInputError,
                       match=r"link 'arm_link': mesh '.*t.obj' has a zero or non-finite scale"):
        ikswitch.Arm(_mesh_urdf(tmp_path, "t.obj", scale="0 0 0"), "base", "arm_link")


def test_mesh_options(tmp_path, vs060):
    urdf = ikswitch.urdf_path("denso_vs060")
    with pytest.raises(ikswitch.InvalidInputError, match="'hull' is not a mesh collision mode"):
        ikswitch.Arm(urdf, "base_link", "tcp", mesh_collision="hull")
    with pytest.raises(ikswitch.InvalidInputError, match="joint_positions names no joint of the URDF: 'nope'"):
        ikswitch.Arm(urdf, "base_link", "tcp", joint_positions={"nope": 0.0})
    with pytest.raises(ikswitch.InvalidInputError, match="packages: expected a dict"):
        ikswitch.Arm(urdf, "base_link", "tcp", packages=["a"])
    with pytest.raises(ikswitch.InvalidInputError, match="density: must be a positive number"):
        ikswitch.RigidBody.from_urdf(ikswitch.urdf_path("lshape"), density=-1.0)
    from ikswitch import tasks
    d = tasks.load("lshape").to_dict()
    d["arms"][0]["mesh_collision"] = "hulls"
    with pytest.raises(ValueError, match=r"field 'arms\[0\].mesh_collision' must be 'bvh' .* or 'convex'"):
        tasks.Task.from_dict(d)
    d = tasks.load("lshape").to_dict()
    d["packages"] = {"x": str(tmp_path / "missing")}
    with pytest.raises(ValueError, match=r"field 'packages.x' is not a folder"):
        tasks.Task.from_dict(d)
    d = tasks.load("lshape").to_dict()
    d["object"] = {"urdf": _mesh_urdf(tmp_path, "t.obj", fixed=True, name="o.urdf")}
    (tmp_path / "t.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n")
    with pytest.raises(ValueError, match=r"field 'object.mass' is missing: the URDF gives the object no mass.*density"):
        tasks.Task.from_dict(d)


@pytest.mark.parametrize("params, message", [
    ({"rho": 0.3}, "'rho' applies to the atlas and tangent-bundle spaces only"),
    ({"algorithm": "PRM", "range": 0.3}, "'range' does not apply to PRM"),
    ({"algorithm": "KPIECE1", "partial_extension": True}, "'partial_extension' applies to RRTConnect and BiTRRT"),
    ({"simplify_time": 1.0}, "'simplify_time' applies only with simplify"),
    ({"space": "tangent-bundle", "separate": False}, "'separate' applies to the atlas space only"),
    ({"space": "manifold"}, "unknown constrained state space 'manifold'"),
    ({"algorithm": "RRT*"}, "unknown constrained planner 'RRT\\*'"),
    ({"space": 3}, "'space' must be a name"),
    ({"no_such": 1}, "unknown parameter of the OMPL constrained planner 'no_such'"),
])
def test_ompl_parameters_that_do_not_apply_are_errors(lshape, params, message):
    with pytest.raises(ikswitch.InvalidInputError, match=message):
        ikswitch.planner.plan(lshape, timeout=0.3, planner="ompl", **params)


def test_the_baseline_is_projected_rrtconnect(lshape):
    with pytest.raises(ValueError, match="ompl-projected is projected RRTConnect; use planner='ompl'"):
        ikswitch.planner.plan(lshape, timeout=0.3, planner="ompl-projected", space="atlas")
