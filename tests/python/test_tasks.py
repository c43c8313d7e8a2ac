"""Tasks: the built-in reference tasks, task files, and the checks made on construction."""

import copy
import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import ikswitch
from ikswitch import tasks
from ikswitch.geometry import pose_residual, rot_z, translation
from ikswitch.tasks import ArmSpec, SupportSurface, Task

REF_CHAIR_START_R = [[0.0142, -0.1105, 0.9938], [-0.9969, 0.0751, 0.0226], [-0.0771, -0.9910, -0.1091]]
REF_CHAIR_GOAL_R = [[0.0038, 0.1403, -0.9901], [-0.9972, 0.0739, 0.0066], [0.0741, 0.9873, 0.1402]]
LSHAPE_R = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1.0]])


@pytest.fixture(scope="module")
def lshape():
    return tasks.load("lshape")


@pytest.fixture(scope="module")
def chair():
    return tasks.load("chair")


@pytest.fixture(params=["lshape", "chair"])
def task(request, lshape, chair):
    return {"lshape": lshape, "chair": chair}[request.param]


def pose(R, p):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


# ---------------------------------------------------------------------------
# The built-in tasks.
# ---------------------------------------------------------------------------

def test_builtin_names():
    assert tasks.names() == ["chair", "lshape", "panda_rod", "ur5_bar", "ur5_trio"]
    assert ikswitch.tasks.load("chair").name == "chair"


def test_start_holds_the_grasps(task):
    for arm, q, G in zip(task.make_arms(), task.start_q, task.grasps):
        dp, dr = pose_residual(arm.fk(q), task.start_pose @ G)
        assert dp < 1e-6 and dr < 1e-6
        assert arm.within_limits(q)


def test_start_is_collision_free(task):
    world = task.make_world()
    assert not world.in_collision(list(task.start_q), object_pose=task.start_pose, holding=[True, True])


def test_goal_is_reachable(task):
    for arm, G in zip(task.make_arms(), task.grasps):
        assert len(arm.ik(task.goal_pose @ G)) > 0
    combos = task.ik_combinations()          # at the goal, collision free, best first
    assert combos
    scores = [s for _, s in combos]
    assert scores == sorted(scores, reverse=True)
    world = task.make_world()
    assert not world.in_collision(combos[0][0], object_pose=task.goal_pose, holding=[True, True])


def test_start_q_is_the_best_collision_free_combination(task):
    """The start_q written in the files: the collision-free IK combination with the largest score."""
    best_qs, best_score = task.ik_combinations(task.start_pose)[0]
    arms = task.make_arms()
    assert sum(a.ik_score(q) for a, q in zip(arms, task.start_q)) == pytest.approx(best_score, abs=1e-9)
    for q, b in zip(task.start_q, best_qs):
        np.testing.assert_allclose(q, b, atol=1e-9)


SCREENING = Path(tasks.__file__).resolve().parent / "screening"


@pytest.mark.parametrize("name", ["lshape", "chair", "ur5_bar", "ur5_trio", "panda_rod"])
def test_designated_configurations_are_the_screened_ones(name):
    """A reference task's start and goal must be essentially disconnected and the task
    solvable within its regrasp limit (reference data, section 5). Its designated
    configurations are the ones its screening record chose (``benchmarks/screen_cells.py
    --peers``): there no peer connected them at regrasp limit 0, each confirming peer ran
    at least 2 seeds of at least 60 s, and the IK-switch planner solved the task within its
    limit in every seed with a valid plan. They are collision-free IK combinations of the
    grasps at the task's poses (computed here, not read from the record)."""
    path = SCREENING / f"{name}.json"
    if not path.exists():
        pytest.skip(f"{name}: no screening record against the peers ({path.name})")
    rec = json.loads(path.read_text())
    task = tasks.load(name)
    chosen = rec["chosen"]
    assert chosen is not None, f"{name}: no candidate passed the screening"
    assert rec["task"] == name and rec["max_regrasps"] == task.max_regrasps
    for field in ("start_q", "goal_q"):
        ours, theirs = getattr(task, field), chosen[field]
        assert (ours is None) == (theirs is None), field
        for a, b in zip(ours or (), theirs or ()):
            np.testing.assert_allclose(a, b, atol=1e-9, err_msg=field)
    for qs, T in ((task.start_q, task.start_pose), (task.goal_q, task.goal_pose)):
        if qs is None:
            continue
        combos = task.ik_combinations(T)
        assert any(all(np.allclose(a, b, atol=1e-9) for a, b in zip(qs, c)) for c, _ in combos)
    runs = [r for r in rec["runs"] if r["candidate"] == chosen["id"]]
    peers = [r for r in runs if r["max_regrasps"] == 0]
    assert peers and not any(r["success"] for r in peers), [r for r in peers if r["success"]]
    assert all(r["planner"] != "ikswitch" for r in peers)
    confirm = rec["settings"]["confirm_peers"]
    for peer in confirm:
        long = [r for r in peers if r["peer"] == peer and r["timeout"] >= 60 and not r["status"].startswith("error")]
        assert len({r["seed"] for r in long}) >= 2, peer
    limit = [r for r in runs if r["max_regrasps"] == task.max_regrasps and r["planner"] == "ikswitch"]
    assert len({r["seed"] for r in limit}) >= 3 and all(r["valid"] for r in limit)


def test_goal_q_is_checked_and_kept(chair, tmp_path):
    combos = chair.ik_combinations()
    other = chair.replace(goal_q=[q.tolist() for q in combos[1][0]])
    assert all(np.array_equal(a, b) for a, b in zip(other.goal_q, combos[1][0]))
    assert other != chair
    with pytest.raises(ValueError, match="field 'goal_q' does not match the grasps\\[0\\] of arm 'left' at the goal"):
        chair.replace(goal_q=[chair.start_q[0], chair.goal_q[1]])
    with pytest.raises(ValueError, match="field 'goal_q' must have one joint vector per arm"):
        chair.replace(goal_q=[chair.goal_q[0]])
    bad = np.array(chair.goal_q[0]); bad[0] = 4.0
    with pytest.raises(ValueError, match="field 'goal_q\\[0\\]' .*outside its limits"):
        chair.replace(goal_q=[bad, chair.goal_q[1]])
    # A new goal pose without a goal_q: any configuration there.
    assert chair.replace(goal_pose=chair.start_pose).goal_q is None
    # Files keep it.
    path = tmp_path / "chair.yaml"
    chair.save(path)
    again = tasks.load(path)
    assert again == chair and again.goal_q is not None


def test_workcell_and_parameters(lshape, chair):
    for t in (lshape, chair):
        assert t.arm_names == ["left", "right"]
        np.testing.assert_allclose(t.arms[0].base_pose, translation(0, -0.536, 0))
        np.testing.assert_allclose(t.arms[1].base_pose, translation(0, 0.536, 0))
        assert [a.base_pose[:3, 3].tolist() for a in t.make_arms()] == [[0, -0.536, 0], [0, 0.536, 0]]
        assert len(t.environment) == 1 and t.environment[0].urdf == ikswitch.urdf_path("workcell")
        (board,) = t.supports
        assert board.name == "board" and board.friction == 0.4
        np.testing.assert_allclose(board.pose, translation(0.10, 0, 0))
        np.testing.assert_allclose(board.half_extents, [0.85, 1.0])
        np.testing.assert_allclose(board.normal, [0, 0, 1])
        assert board.contains([0.95, -1.0, 0.0]) and not board.contains([0.96, 0, 0])
        p = t.params
        assert p["rotation_weight"] == pytest.approx(1 / np.pi)
        assert (p["nearest_k"], p["velocity_scale"], p["finger_friction"], p["max_grip_force"], p["placement_tries"]) == (
            2, 0.5, 0.5, 100.0, 5)
        assert p["blacklist_radius"] == pytest.approx(p["range"] / 20)
        assert "env/support_surface" in t.make_world().body_names
    assert lshape.params["range"] == 0.3 and chair.params["range"] == 0.4
    assert (lshape.max_regrasps, chair.max_regrasps) == (1, 3)
    np.testing.assert_array_equal(lshape.sampling_box.lower, [-0.5, -0.5, 0.0])
    np.testing.assert_array_equal(lshape.sampling_box.upper, [0.7, 0.5, 1.2])
    lo, hi = chair.sampling_box
    np.testing.assert_array_equal(lo, [-0.8, -0.4, -0.2])
    np.testing.assert_array_equal(hi, [0.8, 0.4, 1.0])
    assert lshape.object.mass == pytest.approx(0.571)
    np.testing.assert_allclose(lshape.object.com, [-0.064, 0.04, 0.0])
    assert chair.object.mass == pytest.approx(1.46237)


def test_reference_poses(lshape, chair):
    np.testing.assert_array_equal(lshape.start_pose, pose(LSHAPE_R, [0.37, 0.005, 0.159]))
    np.testing.assert_array_equal(lshape.goal_pose, pose(LSHAPE_R, [-0.23, 0.005, 0.159]))
    # chair: the rounded reference rotations, snapped to the nearest rotation
    for T, R_ref in ((chair.start_pose, REF_CHAIR_START_R), (chair.goal_pose, REF_CHAIR_GOAL_R)):
        R = T[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R, R_ref, atol=5e-4)
    # the chair start is raised from z = 0.4211 to 0.4430 (the `front` bar was 17.9 mm in the board), the goal
    # from 0.0649 to 0.0689 (back1 was 0.2 mm above it): both 4.1-4.2 mm above the board, outside the
    # planner's default clearance of 3 mm
    np.testing.assert_allclose(chair.start_pose[:3, 3], [-0.3449, 0.0149, 0.4430])
    np.testing.assert_allclose(chair.goal_pose[:3, 3], [0.4820, -0.1426, 0.0689])
    from ikswitch.planner import clearance_of

    world = chair.make_world()
    for qs, T in ((chair.start_q, chair.start_pose), (chair.goal_q, chair.goal_pose)):
        d, a, b, kind = world.distance(list(qs), object_pose=T, holding=[True, True])
        assert kind == "object-environment" and b == "env/support_surface"
        assert clearance_of(chair) + 0.001 <= d < clearance_of(chair) + 0.0013, (d, a, b)


def test_grasp_geometry(lshape, chair):
    # L-shape: both TCP z axes along object +z, pointing down in the world at the start
    for G in lshape.grasps:
        np.testing.assert_allclose(G[:3, 2], [0, 0, 1])
        assert (lshape.start_pose @ G)[2, 2] == pytest.approx(-1.0)
    np.testing.assert_allclose(lshape.grasps[1], translation(0.12, 0, 0))
    np.testing.assert_allclose(lshape.grasps[0], translation(-0.16, 0.06, 0) @ rot_z(np.pi / 2), atol=1e-15)
    # chair: TCP at the bar centres; approach -x_box (left) / +x_box (right); fingers along z_box
    boxes = {s["name"]: s["pose"] for s in ikswitch.RigidBody.from_urdf(chair.object.urdf).shapes}
    for G, box, sign in ((chair.grasps[0], boxes["link_lower"], -1), (chair.grasps[1], boxes["link_upper"], 1)):
        np.testing.assert_allclose(G[:3, 3], box[:3, 3], atol=1e-12)
        np.testing.assert_allclose(G[:3, 2], sign * box[:3, 0], atol=1e-12)
        np.testing.assert_allclose(G[:3, 1], box[:3, 2], atol=1e-12)
    # at the start each hand approaches from its own arm's side: left towards +y, right towards -y
    left_z, right_z = [(chair.start_pose @ G)[:3, 2] for G in chair.grasps]
    assert left_z[1] > 0.99 and right_z[1] < -0.99


def test_arrays_are_read_only_and_the_task_frozen(lshape):
    for a in (lshape.start_pose, lshape.goal_pose, lshape.grasps[0], lshape.start_q[1], lshape.sampling_box.lower,
              lshape.arms[0].base_pose, lshape.supports[0].pose, lshape.object.com):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        lshape.max_regrasps = 2
    with pytest.raises(TypeError):
        lshape.params["range"] = 1.0


def test_workcell_task_helper_reproduces_the_builtin_task(lshape):
    t = tasks.workcell_task("lshape", "lshape", lshape.grasps, lshape.start_pose, lshape.goal_pose,
                            ([-0.5, -0.5, 0.0], [0.7, 0.5, 1.2]), 1, params=dict(lshape.params),
                            description=lshape.description)
    for a, b in zip(t.start_q, lshape.start_q):
        np.testing.assert_allclose(a, b, atol=1e-12)
    assert t.goal_q is None and lshape.goal_q is not None   # the file designates its goal configuration
    assert t.replace(start_q=lshape.start_q, goal_q=lshape.goal_q) == lshape


def test_keyword_constructor(lshape):
    t = Task(name="mine", arms=[ArmSpec("left", "denso_vs060", base_pose=translation(0, -0.536, 0)),
                                ArmSpec("right", "denso_vs060", base_pose=translation(0, 0.536, 0))],
             object="lshape", environment=["workcell"],
             supports=[SupportSurface("board", translation(0.1, 0, 0), [0.85, 1.0], 0.4)],
             grasps={"right": lshape.grasps[1], "left": lshape.grasps[0]},      # by arm name
             start_q=np.array(lshape.start_q), start_pose=lshape.start_pose, goal_pose=lshape.goal_pose,
             sampling_box=([-0.5, -0.5, 0.0], [0.7, 0.5, 1.2]), max_regrasps=1)
    assert t.params == {} and t.arm_names == ["left", "right"]
    for a, b in zip(t.grasps, lshape.grasps):
        np.testing.assert_array_equal(a, b)


# ---------------------------------------------------------------------------
# replace
# ---------------------------------------------------------------------------

def test_replace_goal_keeps_grasps_and_start(lshape):
    goal = translation(0, 0, 0.05) @ lshape.start_pose
    t = lshape.replace(goal_pose=goal, max_regrasps=2)
    np.testing.assert_array_equal(t.goal_pose, goal)
    assert t.max_regrasps == 2 and lshape.max_regrasps == 1
    np.testing.assert_array_equal(lshape.goal_pose, pose(LSHAPE_R, [-0.23, 0.005, 0.159]))
    for a, b in zip(t.grasps, lshape.grasps):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(t.start_q, lshape.start_q):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(t.start_pose, lshape.start_pose)
    assert t.goal_q is None   # a new goal pose clears the designated goal configuration
    assert t != lshape and t.replace(goal_pose=lshape.goal_pose, goal_q=lshape.goal_q, max_regrasps=1) == lshape
    assert not t.goal_pose.flags.writeable


def test_replace_checks_again(lshape):
    with pytest.raises(ValueError, match="field 'goal_pose' is out of reach: arm 'left'"):
        lshape.replace(goal_pose=translation(2.0, 0, 0.5))
    with pytest.raises(ValueError, match="field 'max_regrasps' must be a non-negative integer, got -1"):
        lshape.replace(max_regrasps=-1)
    q = [np.array(lshape.start_q[0]), np.array(lshape.start_q[1])]
    q[1][0] += 0.01
    with pytest.raises(ValueError, match="does not match the grasps\\[1\\] of arm 'right'"):
        lshape.replace(start_q=q)
    with pytest.raises(ValueError, match="does not match the grasps\\[0\\] of arm 'left'"):
        lshape.replace(grasps=[translation(0, 0.01, 0) @ lshape.grasps[0], lshape.grasps[1]])
    with pytest.raises(ValueError, match="does not match"):
        lshape.replace(start_pose=translation(0.01, 0, 0) @ lshape.start_pose)
    with pytest.raises(ValueError, match="unknown field 'goal'"):
        lshape.replace(goal=lshape.goal_pose)


# ---------------------------------------------------------------------------
# Files
# ---------------------------------------------------------------------------

def assert_same_task(a, b):
    assert a == b
    for x, y in zip(a.start_q + a.grasps + (a.start_pose, a.goal_pose),
                    b.start_q + b.grasps + (b.start_pose, b.goal_pose)):
        np.testing.assert_array_equal(x, y)
    assert [s.urdf for s in a.arms] == [s.urdf for s in b.arms] and a.object.urdf == b.object.urdf


def test_yaml_round_trip(task, tmp_path):
    f = tmp_path / "copy.yaml"
    task.save(f)
    text = f.read_text()
    assert "package://ikswitch/urdf/denso_vs060.urdf" in text
    back = tasks.load(str(f))
    assert_same_task(task, back)
    assert_same_task(task, Task.from_dict(task.to_dict()))


def test_urdf_references(lshape, tmp_path):
    (tmp_path / "models").mkdir()
    shutil.copy(ikswitch.urdf_path("lshape"), tmp_path / "models" / "my_lshape.urdf")
    d = lshape.to_dict()
    d["object"] = {"urdf": "models/my_lshape.urdf", "mass": 0.6}       # relative to the YAML file
    d["arms"][0]["urdf"] = "denso_vs060"                                # a bundled model name
    d["environment"] = ["workcell.urdf"]
    f = tmp_path / "task.yaml"
    import yaml

    f.write_text(yaml.safe_dump(d))
    t = tasks.load(f)
    assert t.object.urdf == str((tmp_path / "models" / "my_lshape.urdf").resolve())
    assert t.object.mass == 0.6 and t.object.com.tolist() == pytest.approx([-0.064, 0.04, 0.0])
    assert t.arms[0].urdf == ikswitch.urdf_path("denso_vs060") == t.arms[1].urdf
    t.save(tmp_path / "again.yaml")
    assert "urdf: models/my_lshape.urdf" in (tmp_path / "again.yaml").read_text()
    assert tasks.load(tmp_path / "again.yaml") == t


def test_pose_formats(lshape):
    d = lshape.to_dict()
    d["goal_pose"] = lshape.goal_pose.tolist()                                  # 4x4 rows
    d["grasps"][0] = {"rpy": [0, 0, np.pi / 2], "p": [-0.16, 0.06, 0.0]}        # URDF roll-pitch-yaw
    d["arms"][1]["base_pose"] = {"p": [0, 0.536, 0]}                            # identity rotation
    t = Task.from_dict(d)
    np.testing.assert_allclose(t.grasps[0], lshape.grasps[0], atol=1e-15)
    np.testing.assert_array_equal(t.goal_pose, lshape.goal_pose)
    np.testing.assert_array_equal(t.arms[1].base_pose, lshape.arms[1].base_pose)


# ---------------------------------------------------------------------------
# Bad input: a ValueError naming the field.
# ---------------------------------------------------------------------------

def corrupt(task, **paths):
    """task.to_dict() with entries replaced; a key "a.0.b" walks dicts and lists; None deletes."""
    d = copy.deepcopy(task.to_dict())
    for key, value in paths.items():
        *head, last = key.split("__")
        node = d
        for h in head:
            node = node[int(h)] if isinstance(node, list) else node[h]
        last = int(last) if isinstance(node, list) else last
        if value is None:
            del node[last]
        else:
            node[last] = value
    return d


def raises(d, match):
    with pytest.raises(ValueError, match=match):
        Task.from_dict(d)


def test_missing_and_mistyped_fields(chair, lshape):
    raises(corrupt(chair, goal_pose=None), r"^task 'chair': field 'goal_pose' is missing$")
    raises(corrupt(chair, max_regrasps="three"),
           r"^task 'chair': field 'max_regrasps' must be a non-negative integer, got 'three'$")
    raises(corrupt(chair, max_regrasps=1.5), "field 'max_regrasps' must be a non-negative integer, got 1.5")
    raises(corrupt(chair, max_regrasps=True), "field 'max_regrasps' must be a non-negative integer")
    raises(corrupt(chair, goal=[0, 0, 0]), "field 'goal' is not a task field")
    raises(corrupt(lshape, name=3), "field 'name' must be a non-empty string, got 3")
    raises(corrupt(lshape, arms="left"), "field 'arms' must be a list")
    raises(corrupt(lshape, arms=[]), "field 'arms' must list at least one entry")
    raises(corrupt(lshape, arms__0__urdf=None), "field 'arms\\[0\\].urdf' is missing")
    raises(corrupt(lshape, arms__0__colour="red"), "field 'arms\\[0\\].colour' is not a known field")
    raises(corrupt(lshape, arms__1__name="left"), "field 'arms' has two arms named 'left'")
    raises(corrupt(lshape, arms__0__urdf="/no/such/arm.urdf"), "field 'arms\\[0\\].urdf' no such URDF file")
    raises(corrupt(lshape, arms__0__urdf="package://other/x.urdf"),
           "field 'arms\\[0\\].urdf' cannot resolve 'package://other/x.urdf' \\(looked in: .*other/x.urdf")
    raises(corrupt(lshape, arms__0__urdf="no_such_model"), "field 'arms\\[0\\].urdf' no bundled model")
    raises(corrupt(lshape, arms__1__tip_link="gripper_tip"),
           "field 'arms\\[1\\]' \\(arm 'right'\\): cannot build the arm: .*no tip link named 'gripper_tip'")
    raises(corrupt(lshape, object__mass=-1.0), "field 'object.mass' must be > 0, got -1")
    raises(corrupt(lshape, object__com=[0, 0]), "field 'object.com' must have 3 numbers, got 2")
    raises(corrupt(lshape, environment__0__pose=None, environment__0__urdf=None), "field 'environment\\[0\\].urdf' is missing")
    raises(corrupt(lshape, supports__0__friction=-0.1), "field 'supports\\[0\\].friction' must be >= 0, got -0.1")
    raises(corrupt(lshape, supports__0__friction="high"), "field 'supports\\[0\\].friction' must be a finite number")
    raises(corrupt(lshape, supports__0__half_extents=[1.0, 0.0]), "field 'supports\\[0\\].half_extents' must be two positive")
    raises(corrupt(lshape, supports__0__half_extents=[1.0]), "field 'supports\\[0\\].half_extents' must have 2 numbers")
    raises(corrupt(lshape, params=[1, 2]), "field 'params' must be a mapping")
    raises(corrupt(lshape, params__range=-0.3), r"field 'params.range' must be in \(0, inf\), got -0.3")
    raises(corrupt(lshape, params__nearest_k=0), r"field 'params.nearest_k' must be in \[1, 64\], got 0")
    raises(corrupt(lshape, params__nearest_k=2.5), "field 'params.nearest_k' must be an integer, got 2.5")
    raises(corrupt(lshape, params__keep_partial=1), "field 'params.keep_partial' must be true or false, got 1")
    # Names that were accepted and did nothing, or that were renamed, are errors naming them.
    raises(corrupt(lshape, params__step_size=0.3), "field 'params.step_size' is not a parameter; write range")
    raises(corrupt(lshape, params__friction=0.4), "field 'params.friction' is not a parameter; write finger_friction")
    for name in ("min_grip_force", "time_limit", "check_dt", "max_iterations"):
        raises(corrupt(lshape, **{f"params__{name}": 1.0}), rf"field 'params.{name}' is not a parameter \(known: ")
    raises(corrupt(lshape, params__max_regrasps=2), "field 'params.max_regrasps' is the task's own field max_regrasps")


def test_non_rigid_poses(lshape):
    T = lshape.start_pose.copy()
    T[:3, :3] *= 1.5
    raises(corrupt(lshape, start_pose=T.tolist()), "field 'start_pose' is not a rigid 4x4 transform "
                                                     "\\(the rotation block is not a rotation matrix")
    raises(corrupt(lshape, goal_pose__p=[0.1, float("nan"), 0.2]), "field 'goal_pose' is not a rigid 4x4 transform "
                                                                    "\\(holds NaN")
    raises(corrupt(lshape, goal_pose__R=[[1, 0, 0], [0, 1, 0], [0, 0, -1]]), "field 'goal_pose'.*det\\(R\\) = -1")
    raises(corrupt(lshape, goal_pose=[[1, 0, 0], [0, 1, 0], [0, 0, 1]]), "field 'goal_pose'.*shape \\(3, 3\\)")
    bad_row = np.eye(4)
    bad_row[3, 2] = 0.5
    raises(corrupt(lshape, grasps__1=bad_row.tolist()), "field 'grasps\\[1\\]'.*last row")
    raises(corrupt(lshape, arms__0__base_pose={"R": np.eye(3).tolist(), "xyz": [0, 0, 0]}),
           "field 'arms\\[0\\].base_pose' has an unknown key 'xyz'")
    raises(corrupt(lshape, supports__0__pose={"rpy": [0, 0], "p": [0, 0, 0]}), "field 'supports\\[0\\].pose' 'rpy' must be 3")
    raises(corrupt(lshape, start_pose="identity"), "field 'start_pose' must be a pose")


def test_joint_vectors_and_grasps_per_arm(lshape):
    q0, q1 = (list(q) for q in lshape.to_dict()["start_q"])
    raises(corrupt(lshape, start_q=[q0]), "field 'start_q' must have one joint vector per arm \\(2: left, right\\), got 1")
    raises(corrupt(lshape, grasps=lshape.to_dict()["grasps"] * 2), "field 'grasps' must have one grasp per arm.*got 4")
    raises(corrupt(lshape, grasps={"left": np.eye(4).tolist()}), "field 'grasps' has no grasp for arm 'right'")
    raises(corrupt(lshape, grasps={"left": np.eye(4).tolist(), "middle": np.eye(4).tolist()}),
           "field 'grasps' names an unknown arm 'middle'")
    raises(corrupt(lshape, start_q=[q0[:5], q1]), "field 'start_q\\[0\\]' \\(arm 'left'\\) must have 6 joint values, got 5")
    raises(corrupt(lshape, start_q__1__2=float("nan")), "field 'start_q\\[1\\]' holds NaN")
    raises(corrupt(lshape, start_q__0="zero"), "field 'start_q\\[0\\]' must be a list of numbers")
    raises(corrupt(lshape, start_q__1__1=2.5),
           "field 'start_q\\[1\\]' \\(arm 'right'\\): joint 'joint2' = 2.5 rad is outside its limits \\[-2.0944, 2.0944\\]")


def test_grasp_not_matched_at_start(lshape):
    g = lshape.to_dict()["grasps"][0]
    g["p"][1] += 0.01
    raises(corrupt(lshape, grasps__0=g), "field 'start_q' does not match the grasps\\[0\\] of arm 'left' at the start "
                                         "pose: fk\\(start_q\\[0\\]\\) is 0.01 m and 0 rad away")
    R = (lshape.grasps[1] @ rot_z(0.01))[:3, :3].tolist()
    raises(corrupt(lshape, grasps__1__R=R), "grasps\\[1\\] of arm 'right'.* is 0 m and 0.01 rad away")


def test_start_in_collision(lshape):
    """The start lowered into the board, with joint vectors that do hold the grasps there."""
    low = translation(0, 0, -0.15) @ lshape.start_pose         # bar bottoms at z = -0.008
    arms = lshape.make_arms()
    qs = [arm.ik(low @ G)[0].tolist() for arm, G in zip(arms, lshape.grasps)]
    # the start pose's fault (not start_q's), with the depth: the bar's bottom 8 mm below the board top
    raises(corrupt(lshape, start_pose=low.tolist(), start_q=qs),
           "field 'start_pose' puts the object into the environment: object/bar_[ab] - env/support_surface, "
           "penetration depth 8.0 mm at the start pose")
    # without start_q: the same fault, found before any IK combination is tried
    raises(corrupt(lshape, start_pose=low.tolist(), start_q=None),
           "field 'start_pose' puts the object into the environment: object/bar_[ab] - env/support_surface, "
           "penetration depth 8.0 mm")


def test_sampling_box(lshape):
    raises(corrupt(lshape, sampling_box__upper=[0.7, -0.6, 1.2]),
           "field 'sampling_box.lower' is empty or inverted along y: lower -0.5 >= upper -0.6")
    raises(corrupt(lshape, sampling_box__upper=[-0.5, 0.5, 1.2]), "field 'sampling_box.lower' is empty or inverted along x")
    raises(corrupt(lshape, sampling_box__lower=[0, 0]), "field 'sampling_box.lower' must have 3 numbers")
    raises(corrupt(lshape, sampling_box__upper=None), "field 'sampling_box.upper' is missing")


def test_bad_goals(lshape):
    far = translation(2.0, 0.0, 0.5).tolist()
    raises(corrupt(lshape, goal_pose=far), "field 'goal_pose' is out of reach: arm 'left' has no IK solution")
    # in the board: every arm reaches it, but the object collides with the support in every combination
    low = translation(0, 0, -0.154) @ lshape.start_pose
    raises(corrupt(lshape, goal_pose=low.tolist()),
           "field 'goal_pose' puts the object into the environment: object/bar_[ab] - env/support_surface, "
           "penetration depth 12.0 mm at the goal pose")


def test_task_files(tmp_path):
    with pytest.raises(ValueError, match="no built-in task or task file 'nope'; built-in tasks: chair, lshape, panda_rod, ur5_bar, ur5_trio"):
        tasks.load("nope")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(ValueError, match="not valid YAML"):
        tasks.load(bad)
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match="must hold a mapping"):
        tasks.load(bad)
    d = tasks.load("lshape").to_dict()
    del d["name"], d["start_pose"]
    import yaml

    (tmp_path / "unnamed.yaml").write_text(yaml.safe_dump(d))
    with pytest.raises(ValueError, match="^task 'unnamed': field 'name' is missing$"):
        tasks.load(tmp_path / "unnamed.yaml")


def test_python_constructor_errors(lshape):
    with pytest.raises(ValueError, match="^task 'x': field 'arms' is missing$"):
        Task(name="x")
    kw = {f.name: getattr(lshape, f.name) for f in dataclasses.fields(Task)}
    with pytest.raises(ValueError, match="field 'arms\\[0\\]' must be a ArmSpec or a mapping"):
        Task(**{**kw, "arms": ["left", "right"]})
    with pytest.raises(ValueError, match="ArmSpec: field 'base_pose' is not a rigid"):
        ArmSpec("left", "denso_vs060", base_pose=np.ones((4, 4)))
