"""Writing a task: what a task file needs (no start_q, no goal_q, any number of arms),
which field an error names, the TCP of a URDF without one, robots from PyPI packages."""

from __future__ import annotations

import copy
import itertools

import numpy as np
import pytest
import yaml

from ikswitch import tasks
from ikswitch.geometry import pose_residual, rot_z, translation
from ikswitch.tasks import Task


@pytest.fixture(scope="module")
def lshape():
    return tasks.load("lshape")


def _independent_best(task, pose):
    """The best collision-free IK combination, by brute force over every arm's IK
    solutions (the summed ik_score recomputed here from the joint limits)."""
    arms = task.make_arms()
    world = task.make_world(arms)
    sols = [arm.ik(pose @ G) for arm, G in zip(arms, task.grasps)]
    best, best_score = None, -np.inf
    for combo in itertools.product(*sols):
        score = sum(float(np.dot(a.upper - q, q - a.lower)) for a, q in zip(arms, combo))
        if score > best_score and not world.in_collision(list(combo), object_pose=pose,
                                                         holding=[True] * len(arms)):
            best, best_score = combo, score
    return best, best_score


def test_a_task_file_without_start_q_gets_the_best_collision_free_combination(lshape, tmp_path):
    d = lshape.to_dict()
    del d["start_q"]
    path = tmp_path / "lshape_noq.yaml"
    path.write_text(yaml.safe_dump(d))
    t = tasks.load(path)
    assert t.start_q_chosen and not lshape.start_q_chosen
    best, _ = _independent_best(t, np.asarray(t.start_pose))
    for q, b in zip(t.start_q, best):
        np.testing.assert_allclose(q, b, atol=1e-9)
    # the file's start_q was that combination too (it was written out from it)
    for q, b in zip(t.start_q, lshape.start_q):
        np.testing.assert_allclose(q, b, atol=1e-9)
    # a chosen start_q is not written back: the file stays as authored
    assert "start_q" not in t.to_dict()
    t.save(tmp_path / "again.yaml")
    assert "start_q" not in yaml.safe_load((tmp_path / "again.yaml").read_text())
    assert tasks.load(tmp_path / "again.yaml") == t


def test_a_new_start_pose_chooses_again_but_a_given_start_q_is_kept(lshape):
    d = lshape.to_dict()
    del d["start_q"]
    t = Task.from_dict(d)
    S = translation(-0.03, 0.0, 0.02) @ np.asarray(t.start_pose)
    moved = t.replace(start_pose=S)
    assert moved.start_q_chosen
    arms = moved.make_arms()
    for arm, q, G in zip(arms, moved.start_q, moved.grasps):
        dp, dr = pose_residual(arm.fk(q), S @ G)
        assert dp < 1e-6 and dr < 1e-6
    best, _ = _independent_best(moved, S)
    for q, b in zip(moved.start_q, best):
        np.testing.assert_allclose(q, b, atol=1e-9)
    # the built-in lshape gives start_q: a new start pose does not silently replace it
    with pytest.raises(ValueError, match="field 'start_q' does not match the grasps"):
        lshape.replace(start_pose=S)


def test_start_pose_errors_name_the_start_pose(lshape):
    d = lshape.to_dict()
    del d["start_q"]
    far = copy.deepcopy(d)
    far["start_pose"] = {"R": d["start_pose"]["R"], "p": [1.6, 0.0, 0.3]}
    with pytest.raises(ValueError, match=r"field 'start_pose' is out of reach: arm 'left' has no IK solution .*"
                                         r"start_pose @ grasps\[0\] \(TCP at .* m from its base"):
        Task.from_dict(far)
    # the object 5 mm into the board (the bars are 34 mm thick, the object upside down)
    low = copy.deepcopy(d)
    low["start_pose"]["p"] = [d["start_pose"]["p"][0], d["start_pose"]["p"][1], 0.017 - 0.005]
    with pytest.raises(ValueError, match=r"field 'start_pose' puts the object into the environment: "
                                         r"object/bar_[ab] - env/support_surface, penetration depth 5\.0 mm"):
        Task.from_dict(low)


def test_a_three_arm_task_without_start_q():
    """The three-UR5 reference cell gives no start_q: one is chosen for every arm, the
    brute-force best combination."""
    pytest.importorskip("pybullet_data")
    t = tasks.load("ur5_trio")
    assert t.num_arms == 3 and t.start_q_chosen and len(t.start_q) == 3
    best, _ = _independent_best(t, np.asarray(t.start_pose))
    for q, b in zip(t.start_q, best):
        np.testing.assert_allclose(q, b, atol=1e-9)


def test_tcp_offset_adds_the_tcp_link(tmp_path):
    """A URDF without a TCP link: the arm's tip is tip_link @ tcp_offset."""
    from ikswitch.tasks import ArmSpec

    plain = ArmSpec("a", "denso_vs060", tip_link="tcp")
    off = translation(0.01, -0.02, 0.05) @ rot_z(0.3)
    spec = ArmSpec("a", "denso_vs060", tip_link="tcp", tcp_offset=off)
    assert spec.tip_link == "ikswitch_tcp" and spec.source_tip_link == "tcp" and spec.urdf != spec.source_urdf
    assert spec.source_urdf == plain.urdf
    import dataclasses

    assert dataclasses.replace(spec, name="b").urdf == spec.urdf        # a copy does not add a second TCP
    a, b = plain.make_arm(), spec.make_arm()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rng.uniform(a.lower, a.upper)
        np.testing.assert_allclose(b.fk(q), a.fk(q) @ off, atol=1e-12)
    # the file keeps the original URDF and tip link with the offset
    d = spec.to_dict()
    assert d["tip_link"] == "tcp" and d["urdf"].endswith("denso_vs060.urdf") and "tcp_offset" in d
    assert ArmSpec.from_dict(d) == spec
    with pytest.raises(ValueError, match="field 'tcp_offset' is not a rigid 4x4 transform"):
        ArmSpec("a", "denso_vs060", tcp_offset=np.ones((4, 4)))
    with pytest.raises(ValueError, match="'nope' is not a link of denso_vs060.urdf"):
        ArmSpec("a", "denso_vs060", tip_link="nope", tcp_offset=off)


def test_robots_from_pypi_packages_resolve_by_package_name():
    """package://example-robot-data/... and package://pybullet_data/... need no packages: entry."""
    pytest.importorskip("pybullet_data")
    from ikswitch.models import installed_packages
    from ikswitch.tasks import resolve_urdf

    pk = installed_packages()
    if "example-robot-data" not in pk:
        pytest.skip("example-robot-data is not installed")
    ur5 = resolve_urdf("package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf")
    assert ur5 == str((__import__("pathlib").Path(pk["example-robot-data"]) / "robots/ur_description/urdf/"
                       "ur5_gripper.urdf").resolve())
    panda = resolve_urdf("package://pybullet_data/franka_panda/panda.urdf")
    assert panda.endswith("franka_panda/panda.urdf")
    with pytest.raises(ValueError, match="pybullet_data/nope.urdf"):
        resolve_urdf("package://pybullet_data/nope.urdf")


def test_goal_q_best_designates_the_best_goal_combination(lshape):
    d = lshape.to_dict()
    d["goal_q"] = "best"
    t = Task.from_dict(d)
    assert t.goal_q_chosen and t.goal_q is not None
    best, _ = _independent_best(t, np.asarray(t.goal_pose))
    for q, b in zip(t.goal_q, best):
        np.testing.assert_allclose(q, b, atol=1e-9)
    assert t.to_dict()["goal_q"] == "best"
    assert t.replace(max_regrasps=3).goal_q_chosen            # unchanged goal: still the chosen one
    G = translation(0.0, 0.0, 0.03) @ np.asarray(t.goal_pose)
    moved = t.replace(goal_pose=G)                               # chosen again at the new goal pose
    assert moved.goal_q_chosen
    best, _ = _independent_best(moved, G)
    for q, b in zip(moved.goal_q, best):
        np.testing.assert_allclose(q, b, atol=1e-9)
    d["goal_q"] = "first"
    with pytest.raises(ValueError, match="field 'goal_q' must be one joint vector per arm, 'best' or absent"):
        Task.from_dict(d)


def test_check_cli_reports_a_file_that_does_not_load(lshape, tmp_path, capsys):
    from ikswitch.cli import main

    d = lshape.to_dict()
    del d["start_q"]
    d["start_pose"]["p"][2] = 0.017 - 0.005           # the object 5 mm into the board
    path = tmp_path / "sunk.yaml"
    path.write_text(yaml.safe_dump(d))
    assert main(["check", str(path), "--out", str(tmp_path / "chk"), "--budget", "0", "--no-render"]) == 1
    out = capsys.readouterr().out
    assert "check FAILED" in out and "field 'start_pose' puts the object into the environment" in out
    assert "penetration depth 5.0 mm" in (tmp_path / "chk" / "sunk_check.txt").read_text()


def test_check_names_the_field_of_each_problem(lshape):
    """No supports but an IK-switch limit: the check says to add a support; the counts are
    those of an independent enumeration."""
    rep = lshape.replace(supports=[]).check(budget=0, render=False)
    assert not rep.ok
    assert [p.field for p in rep.problems if p.severity == "error"] == ["supports"]
    arms = lshape.make_arms()
    world = lshape.make_world(arms)
    for where, T in (("start", lshape.start_pose), ("goal", lshape.goal_pose)):
        sols = [arm.ik(T @ G) for arm, G in zip(arms, lshape.grasps)]
        total = int(np.prod([len(s) for s in sols]))
        free = sum(not world.in_collision(list(c), object_pose=T, holding=[True, True])
                   for c in itertools.product(*sols))
        assert rep.combinations[where] == {"total": total, "collision_free": free}
    assert rep.object["mass"] == pytest.approx(0.571, abs=1e-3)
    assert rep.connectivity == {} and rep.images == {}
