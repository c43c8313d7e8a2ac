"""The independent global-path validator: hand-built valid paths pass, and every
kind of corruption is reported with a message saying where and what."""

import copy
import re
import json
from types import SimpleNamespace

import numpy as np
import pytest

import ikswitch
from ikswitch import GlobalPath, IKSwitch, Transfer, tasks
from ikswitch.geometry import pose as pose_of
from ikswitch.geometry import rot_x, translation
from ikswitch.validate import ValidationReport

DT = 0.1  # s between waypoints


@pytest.fixture(scope="module")
def lshape():
    return tasks.load("lshape")


@pytest.fixture(scope="module")
def arms(lshape):
    return lshape.make_arms()


def shifted(T0, d, steps):
    """Object poses from T0 moving by d (world; a number: along z) in `steps` equal steps (steps + 1 poses)."""
    d = np.array([0.0, 0.0, d]) if np.ndim(d) == 0 else np.asarray(d, dtype=float)
    return [translation(*(d * k / steps)) @ T0 for k in range(steps + 1)]


def track(task, arms, q0, poses, dt=DT):
    """A transfer following the object poses by differential IK from the joint vectors q0."""
    configs = [list(q0)]
    for T in poses[1:]:
        new = []
        for arm, G, q in zip(arms, task.grasps, configs[-1]):
            r = arm.diff_ik(T @ G, q, max_iterations=20, tolerance_sq=1e-12)
            assert r["status"] == "converged", r
            new.append(r["q"])
        configs.append(new)
    joints = [np.array([c[i] for c in configs]) for i in range(len(arms))]
    return Transfer(np.array(poses), joints, np.arange(len(poses)) * dt)


@pytest.fixture(scope="module")
def straight(lshape, arms):
    """Lift the L-shape 5 cm in 10 steps; the task's goal is where it ends."""
    tr = track(lshape, arms, lshape.start_q, shifted(lshape.start_pose, 0.05, 10))
    return lshape.replace(goal_pose=tr.object_poses[-1]), GlobalPath([tr], [])


@pytest.fixture(scope="module")
def switched(lshape, arms):
    """Lift 5 cm, IK-switch the right arm to another solution of its grasp, move 5 cm in -x."""
    world = lshape.make_world(arms)
    tr0 = track(lshape, arms, lshape.start_q, shifted(lshape.start_pose, 0.05, 10))
    T = tr0.object_poses[-1]
    before = tr0.configuration(len(tr0) - 1)
    for q in arms[1].ik(T @ lshape.grasps[1]):
        after = [before[0], q]
        if np.abs(q - before[1]).max() < 0.5 or world.in_collision(after, object_pose=T, holding=[True, True]):
            continue
        try:
            tr1 = track(lshape, arms, after, shifted(T, [-0.05, 0, 0], 10))
        except AssertionError:
            continue
        switch = IKSwitch(arms=[1], object_pose=T, before=before, after=after)
        return lshape.replace(goal_pose=tr1.object_poses[-1]), GlobalPath([tr0, tr1], [switch])
    pytest.fail("no other collision-free IK solution of the right arm to switch to")


def check(task, path, *expected):
    """Validate; the path must fail, each expected regex found among the failures."""
    import re

    report = ikswitch.validate(task, path)
    assert isinstance(report, ValidationReport)
    assert not report and not report.ok and report.failures
    for pattern in expected:
        assert any(re.search(pattern, f) for f in report.failures), (pattern, report.failures)
    assert "INVALID" in str(report)
    return report


# ---------------------------------------------------------------------------
# Valid paths
# ---------------------------------------------------------------------------

def test_valid_straight_path(straight):
    task, path = straight
    report = ikswitch.validate(task, path)
    assert report and report.ok and report.failures == [], str(report)
    c = report.checks
    assert c["max_position_residual"] < 1e-6 and c["max_rotation_residual"] < 1e-6
    assert 0 < c["max_joint_speed_ratio"] < 1
    assert c["collision_samples"] >= 11 and c["distance_queries"] > 0 and c["waypoints"] == 11
    assert (c["transfers"], c["switches"]) == (1, 0)
    assert str(report).startswith("valid global path: 1 transfer(s), 0 IK switch(es), 11 waypoints")


def test_valid_path_with_an_ik_switch(switched):
    task, path = switched
    report = ikswitch.validate(task, path)
    assert report, str(report)
    assert report.checks["switches"] == 1 and report.checks["waypoints"] == 22


def test_valid_rotation_of_the_chair():
    """Turn the chair frame 0.2 rad about world x in 10 steps: samples every <= 0.01 rad."""
    chair = tasks.load("chair")
    poses = [pose_of(rot_x(0.02 * k)[:3, :3] @ chair.start_pose[:3, :3], chair.start_pose[:3, 3]) for k in range(11)]
    tr = track(chair, chair.make_arms(), chair.start_q, poses)
    report = ikswitch.validate(chair.replace(goal_pose=poses[-1]), GlobalPath([tr], []))
    assert report, str(report)
    assert report.checks["collision_samples"] >= 11 + 10   # 0.02 rad steps: at least one sample inside each


def test_input_forms(straight, tmp_path):
    task, path = straight
    d = json.loads(json.dumps(path.to_dict()))
    assert ikswitch.validate(task, d)
    assert ikswitch.validate(task, {"global_path": d, "status": "solved"})
    assert ikswitch.validate(task, SimpleNamespace(global_path=path))
    f = tmp_path / "path.json"
    path.save(f)
    assert ikswitch.validate(task, f) and ikswitch.validate(task, str(f))
    back = GlobalPath.load(f)
    for a, b in zip(back.transfers[0].joints + [back.transfers[0].object_poses],
                    path.transfers[0].joints + [path.transfers[0].object_poses]):
        np.testing.assert_array_equal(a, b)
    check(task, {"transfers": []}, "^malformed global path: GlobalPath: a path needs at least one transfer")
    check(task, SimpleNamespace(global_path=None), "malformed global path: the result has no global path")
    with pytest.raises(TypeError, match="expected a result with .global_path"):
        ikswitch.validate(task, 42)


def test_path_structure_errors():
    with pytest.raises(ValueError, match="2 transfers need 1 IK switches between them, got 0"):
        GlobalPath([Transfer(np.eye(4)[None], [np.zeros((1, 6))], [0.0])] * 2, [])
    with pytest.raises(ValueError, match="Transfer.joints\\[0\\] has 2 rows, but there are 1 object poses"):
        Transfer(np.eye(4)[None], [np.zeros((2, 6))], [0.0])
    with pytest.raises(ValueError, match="Transfer.times has 2 entries"):
        Transfer(np.eye(4)[None], [np.zeros((1, 6))], [0.0, 1.0])
    with pytest.raises(ValueError, match="shape \\(m, 4, 4\\)"):
        Transfer(np.eye(4), [np.zeros((1, 6))], [0.0])
    with pytest.raises(ValueError, match="IKSwitch.arms must be a list of arm indices"):
        IKSwitch(arms=[0.5], object_pose=np.eye(4), before=[np.zeros(6)], after=[np.zeros(6)])


def test_structure_reported(straight, switched):
    task, path = straight
    bad = copy.deepcopy(path)
    bad.transfers[0].joints = bad.transfers[0].joints[:1]
    check(task, bad, "^transfer 0: 1 joint arrays, the task has 2 arms$")
    bad = copy.deepcopy(path)
    bad.transfers[0].joints[1] = bad.transfers[0].joints[1][:, :5]
    check(task, bad, "transfer 0: arm 'right' joint arrays have 5 columns, the arm has 6 joints")
    task, path = switched
    bad = copy.deepcopy(path)
    bad.switches[0].arms = [2]
    check(task, bad, "IK switch 0: 'arms' must list distinct arm indices 0..1, got \\[2\\]")


# ---------------------------------------------------------------------------
# Corruptions, one at a time
# ---------------------------------------------------------------------------

def test_grasp_residual(straight):
    task, path = straight
    bad = copy.deepcopy(path)
    bad.transfers[0].joints[0][5, 0] += 0.01
    report = check(task, bad, "^transfer 0 waypoint 5: arm 'left' does not hold its grasp: fk\\(q\\) is "
                              "0.00[0-9]+ m and 0.01 rad from object_pose @ grasp")
    assert len(report.failures) == 1
    assert report.checks["max_rotation_residual"] == pytest.approx(0.01, rel=1e-6)


def test_many_failures_are_counted(straight):
    task, path = straight
    bad = copy.deepcopy(path)
    for q in bad.transfers[0].joints:
        q[1:, 0] += 0.01                              # both arms, every waypoint but the first
    report = check(task, bad, "^\\.\\.\\. and 10 more grasp failure\\(s\\) not listed$")
    assert len(report.failures) == 11


def test_joint_limit(straight, arms):
    task, path = straight
    bad = copy.deepcopy(path)
    bad.transfers[0].joints[1][3, 5] = arms[1].upper[5] + 0.05
    check(task, bad, "^transfer 0 waypoint 3: arm 'right' joint 'joint6' = 3.27886 rad is outside its limits "
                     "\\[-3.22886, 3.22886\\]$")


def test_joint_speed(straight):
    task, path = straight
    bad = copy.deepcopy(path)
    bad.transfers[0].times[6:] -= DT - 1e-4          # segment 5 -> 6 takes 0.1 ms
    report = check(task, bad, "^transfer 0 segment 5->6: arm '(left|right)' joint 'joint[1-6]' moves at "
                              "[0-9.e+]+ rad/s, above its limit [0-9.]+ rad/s \\(dt = 0.0001 s\\)$")
    assert report.checks["max_joint_speed_ratio"] > 1
    assert all("segment 5->6" in f for f in report.failures)


def test_times(straight):
    task, path = straight
    bad = copy.deepcopy(path)
    bad.transfers[0].times[3] = bad.transfers[0].times[2] - 0.01
    check(task, bad, "^transfer 0 segment 2->3: time goes backwards")
    bad = copy.deepcopy(path)
    bad.transfers[0].times += 1.0
    check(task, bad, "^transfer 0: times must start at 0, got times\\[0\\] = 1 s$")
    # a repeated waypoint (dt == 0) is no speed violation
    tr = path.transfers[0]
    idx = [0, 1, 2, 3, 4, 5, 5, 6, 7, 8, 9, 10]
    dup = GlobalPath([Transfer(tr.object_poses[idx], [q[idx] for q in tr.joints], tr.times[idx])], [])
    assert ikswitch.validate(task, dup)


def test_object_into_the_support(lshape, arms):
    """Down 15 cm into the board (bar bottoms 8 mm under its top) and back up, the arms following by IK."""
    down = shifted(lshape.start_pose, -0.15, 15)
    tr = track(lshape, arms, lshape.start_q, down + down[-2::-1])
    task = lshape.replace(goal_pose=lshape.start_pose)
    report = check(task, GlobalPath([tr], []),
                   "^transfer 0 (waypoint|segment) 1[0-9].*: the object sinks 0.00[0-9]+ m into support 'board' "
                   "\\(tolerance 0.0001 m\\)$")
    # the object sinks; the fingers, 2 mm above the bars' bottom, go into the board with it
    assert all(re.match(r"transfer 0 (waypoint|segment) 1[0-9]", f) and ("into support 'board'" in f or re.search(
        r"collision: (left|right)/(left|right)_finger - env/support_surface", f)) for f in report.failures)
    assert report.checks["max_position_residual"] < 1e-6


def test_collision_between_waypoints(lshape, arms):
    """Two waypoints, both collision free, the object still: the right arm flips its wrist
    (another IK solution of the same grasp) and the flip sweeps the hand through the object."""
    world = lshape.make_world(arms)
    T, q0 = lshape.start_pose, list(lshape.start_q)
    for q in arms[1].ik(T @ lshape.grasps[1]):
        end = [q0[0], q]
        if world.in_collision(end, object_pose=T):
            continue
        mids = [[q0[0], q0[1] + s * (q - q0[1])] for s in np.linspace(0.05, 0.95, 19)]
        if any(world.in_collision(m, object_pose=T) for m in mids):
            break
    else:
        pytest.fail("no wrist flip that collides half way")
    tr = Transfer(np.array([T, T]), [np.array([q0[0], q0[0]]), np.array([q0[1], q])], [0.0, 10.0])
    report = check(lshape.replace(goal_pose=T), GlobalPath([tr], []),
                   "^transfer 0 segment 0->1 \\(s = 0\\.[0-9]+\\): collision: ")
    # one failure per pair of links that collides (or, nearing it, comes within the clearance), each at its
    # deepest sample
    pairs = [re.search(r"(collision|clearance): (.*) \(", f).group(2) for f in report.failures]
    assert all(f.startswith("transfer 0 segment 0->1 (s = 0.") for f in report.failures)
    assert len(set(pairs)) == len(pairs) >= 1
    assert report.checks["collision_samples"] > 10        # interpolated at <= 0.01 rad per joint


def test_start_continuity(straight):
    task, path = straight
    tr = path.transfers[0]
    late = GlobalPath([Transfer(tr.object_poses[1:], [q[1:] for q in tr.joints], tr.times[1:] - DT)], [])
    check(task, late, "^transfer 0 waypoint 0: arm 'left' joints are [0-9.e-]+ rad from the task's start_q "
                      "\\(tolerance 1e-06\\)$",
          "^transfer 0 waypoint 0: the object pose is 0.005 m and 0 rad from the task's start_pose")


def test_ik_switch_continuity(switched):
    task, path = switched
    bad = copy.deepcopy(path)
    bad.switches[0].before[1] = bad.switches[0].before[1] + 1e-3
    report = check(task, bad, "^IK switch 0 'before': arm 'right' joints are 0.001 rad from the end of transfer 0 "
                              "\\(tolerance 1e-06\\)$")
    assert len(report.failures) == 1
    bad = copy.deepcopy(path)
    bad.switches[0].after[0] = bad.switches[0].after[0] + 1e-3      # unlisted arm, and not where transfer 1 starts
    check(task, bad, "^IK switch 0 'after': arm 'left' joints are 0.001 rad from the start of transfer 1",
          "^IK switch 0: arm 'left' is not in the IK switch's arms \\[1\\] but its joints change by 0.001 rad")
    bad = copy.deepcopy(path)
    bad.transfers[1].object_poses[0] = translation(0.001, 0, 0) @ bad.transfers[1].object_poses[0]
    check(task, bad, "^IK switch 0: the object pose is 0.001 m and 0 rad from the start of transfer 1")


def test_ik_switch_of_an_unlisted_arm(switched):
    task, path = switched
    bad = copy.deepcopy(path)
    bad.switches[0].arms = [0]                        # it is the right arm (1) that switches
    report = check(task, bad, "^IK switch 0: arm 'right' is not in the IK switch's arms \\[0\\] but its joints "
                              "change by [0-9.]+ rad between 'before' and 'after'$")
    assert len(report.failures) == 1


def test_ik_switch_after_must_hold_the_grasp(switched):
    task, path = switched
    bad = copy.deepcopy(path)
    bad.switches[0].after[1] = bad.switches[0].after[1] + 0.01
    bad.transfers[1].joints[1][0] += 0.01
    check(task, bad, "^IK switch 0 'after': arm 'right' does not hold its grasp")


def test_wrong_final_pose(lshape, straight):
    _, path = straight
    check(lshape, path, "^transfer 0 waypoint 10 \\(final\\): the object pose is 0.602 m and 0 rad from the "
                        "task's goal_pose \\(tolerance 0.0001\\)$")


def test_too_many_ik_switches(switched):
    task, path = switched
    report = check(task.replace(max_regrasps=0), path,
                   "^the path has 1 IK switch\\(es\\), more than the task's max_regrasps = 0$")
    assert len(report.failures) == 1


def test_geodesic_interpolation(rng):
    """The validator's sampling: slerp rotation (angles proportional to s), linear position."""
    from ikswitch.geometry import interpolate_pose, pose_residual, so3_exp, so3_log

    for angle in [1e-10, 1e-3, 0.5, 2.0, np.pi - 1e-7, np.pi]:
        for _ in range(20):
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
            R = so3_exp(angle * axis)
            np.testing.assert_allclose(so3_exp(so3_log(R)), R, atol=1e-9)
            assert np.linalg.norm(so3_log(R)) == pytest.approx(angle, abs=1e-9)
            A = pose_of(so3_exp(rng.normal(size=3)), rng.normal(size=3))
            B = A @ pose_of(R, rng.normal(size=3))
            for s in (0.0, 0.25, 0.5, 1.0):
                T = interpolate_pose(A, B, s)
                np.testing.assert_allclose(T[:3, 3], (1 - s) * A[:3, 3] + s * B[:3, 3], atol=1e-12)
                assert pose_residual(A, T)[1] == pytest.approx(s * angle, abs=1e-6)
            np.testing.assert_allclose(interpolate_pose(A, B, 1.0), B, atol=1e-9)
