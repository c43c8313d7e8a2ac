"""Complete plans: the Plan/Segment structure, the JSON file format (version 2)
and playback (the quintic between knots), on a plan built by hand for the L-shape
task and timed by ikswitch.timing; the validator accepts it. The validator's own
tests of plans, valid and corrupted one way at a time, are in test_validate_plan.py."""

import copy
import json
import re
from types import SimpleNamespace

import numpy as np
import pytest

import ikswitch
from ikswitch import Plan, Segment, tasks
from ikswitch.timing import time_plan

from handmade import build_geometry


# ---------------------------------------------------------------------------
# Building a plan by hand
# ---------------------------------------------------------------------------

def build_plan(task, arms, **kw):
    """build_geometry, timed: (task, Plan)."""
    task, geo = build_geometry(task, arms, **kw)
    plan = time_plan(task, geo, stats={"built": "by hand"})
    return task, plan


@pytest.fixture(scope="module")
def lshape():
    return tasks.load("lshape")


@pytest.fixture(scope="module")
def arms(lshape):
    return lshape.make_arms()


@pytest.fixture(scope="module")
def built(lshape, arms):
    return build_plan(lshape, arms)


def check(task, plan, *expected):
    """Validate; the plan must fail, each expected regex found among the failures."""
    report = ikswitch.validate(task, plan)
    assert not report and report.failures
    for pattern in expected:
        assert any(re.search(pattern, f) for f in report.failures), (pattern, report.failures)
    return report


# ---------------------------------------------------------------------------
# The valid plan
# ---------------------------------------------------------------------------

def test_valid_plan(built):
    """The independent validator accepts the hand-built plan the timing stage timed."""
    task, plan = built
    report = ikswitch.validate(task, plan)
    assert report.ok, str(report)
    c = report.checks
    assert (c["segments"], c["transfers"], c["releases"], c["transits"], c["grasps"]) == (5, 2, 1, 1, 1)
    assert c["waypoints"] == plan.num_waypoints == sum(len(s) for s in plan.segments)
    assert c["max_position_residual"] < 1e-4
    # timed at the default scaling (0.5 of the velocity limits, 0.3 of the accelerations), near
    # the scaled acceleration limits somewhere (the validator's ratios are to the scaled limits)
    assert 0.1 < c["max_joint_speed_ratio"] <= 1 + 1e-6
    assert 0.8 < c["max_joint_acceleration_ratio"] <= 1 + 1e-6


def test_plan_queries(built):
    task, plan = built
    assert ikswitch.Plan is Plan and ikswitch.Segment is Segment
    assert len(plan) == 5 and [s.kind for s in plan] == ["transfer", "release", "transit", "grasp", "transfer"]
    assert plan.num_switches == 1 and plan.num_grasps == 1 and plan.num_arms == 2
    assert plan.arm_names == ["left", "right"]
    assert plan.arms[0]["joint_names"] == [f"joint{k}" for k in range(1, 7)]
    assert plan.duration == pytest.approx(sum(s.times[-1] for s in plan.segments))
    assert plan.stats["duration"] == plan.duration and plan.stats["built"] == "by hand"
    np.testing.assert_allclose(plan.start_times(), np.concatenate([[0], np.cumsum([s.duration for s in plan])[:-1]]))
    np.testing.assert_array_equal(plan.start.object_pose, task.start_pose)
    for q, q0 in zip(plan.start.joints, task.start_q):
        np.testing.assert_array_equal(q, q0)
    dp = np.abs(plan.final.object_pose - task.goal_pose).max()
    assert dp < 1e-7                                   # where the leader's hand holds it (its IK to 1e-12)
    g = plan.segments[1].gripper
    assert g == {"action": "open", "force": 100.0, "duration": 0.5, "settle": 0.2}
    assert plan.segments[3].gripper["action"] == "close" and plan.segments[1].duration == pytest.approx(0.7)
    events = plan.gripper_events()
    assert [(e["arm_name"], e["action"], e["segment"]) for e in events] == [("right", "open", 1), ("right", "close", 3)]
    assert events[0]["time"] == pytest.approx(plan.start_times()[1])


def test_sample(built):
    """Plan.sample is the quintic through the knots (values, velocities and
    accelerations exact at the knots; between them the quintic, whose derivatives
    are those of its positions), the segment of each time, and the object pose."""
    task, plan = built
    starts = plan.start_times()
    seg = plan.segments[0]
    # at the knots: the knots
    for j in (0, 3, len(seg) - 1):
        s = plan.sample(starts[0] + seg.times[j])
        for i in range(2):
            np.testing.assert_allclose(s.joints[i], seg.joints[i][j], atol=1e-12)
            np.testing.assert_allclose(s.velocities[i], seg.velocities[i][j], atol=1e-9)
            np.testing.assert_allclose(s.accelerations[i], seg.accelerations[i][j], atol=1e-7)
        np.testing.assert_allclose(s.object_pose, seg.object_poses[j], atol=1e-12)
    # between knots: velocities and accelerations are the derivatives of the positions
    t = np.linspace(0.1, plan.duration - 0.1, 301)
    h = 1e-6
    a, b = plan.sample(t - h), plan.sample(t + h)
    mid = plan.sample(t)
    for i in range(2):
        np.testing.assert_allclose((b.joints[i] - a.joints[i]) / (2 * h), mid.velocities[i], atol=1e-5)
        np.testing.assert_allclose((b.velocities[i] - a.velocities[i]) / (2 * h), mid.accelerations[i], atol=2e-3)
    # the segment of each time; an array gives arrays, a number numbers
    assert mid.segment.shape == (301,) and list(np.unique(mid.segment)) == [0, 1, 2, 3, 4]
    one = plan.sample(float(starts[2]) + 0.3)
    assert one.segment == 2 and one.joints[0].shape == (6,) and one.object_pose.shape == (4, 4)
    # during the transit only the right arm moves and the object rests
    k2 = mid.segment == 2
    np.testing.assert_allclose(mid.joints[0][k2], np.repeat(plan.segments[2].joints[0][:1], k2.sum(), axis=0))
    np.testing.assert_allclose(mid.object_pose[k2], np.repeat(plan.segments[2].object_poses[:1], k2.sum(), axis=0))
    # clamped to the plan
    np.testing.assert_allclose(plan.sample(-1.0).joints[0], plan.start.joints[0])
    np.testing.assert_allclose(plan.sample(plan.duration + 5).joints[1], plan.final.joints[1])
    for bad in (float("nan"), "0.1", [[0.0]]):
        with pytest.raises(ValueError, match="Plan.sample"):
            plan.sample(bad)
    u = plan.uniform_times(0.05)
    assert u[0] == 0 and u[-1] == plan.duration and np.all(np.diff(u) > 0) and np.diff(u).max() <= 0.05 + 1e-12
    with pytest.raises(ValueError, match="dt must be a positive number"):
        plan.uniform_times(0)


# ---------------------------------------------------------------------------
# The JSON format
# ---------------------------------------------------------------------------

def test_save_load_round_trip(built, tmp_path):
    task, plan = built
    f = tmp_path / "plan.json"
    plan.save(f)
    d = json.loads(f.read_text())
    assert (d["format"], d["version"], d["task"]) == ("ikswitch-plan", 2, "lshape")
    assert d["arms"] == [{"name": "left", "joint_names": [f"joint{k}" for k in range(1, 7)]},
                         {"name": "right", "joint_names": [f"joint{k}" for k in range(1, 7)]}]
    assert d["stats"]["duration"] == plan.duration
    assert [s["kind"] for s in d["segments"]] == ["transfer", "release", "transit", "grasp", "transfer"]
    assert d["segments"][0]["arm"] is None and d["segments"][2]["arm"] == 1
    assert set(d["segments"][0]) == {"kind", "arm", "times", "joints", "velocities", "accelerations", "object_poses"}
    assert set(d["segments"][1]) == {"kind", "arm", "times", "joints", "velocities", "accelerations", "object_poses",
                                     "gripper", "contacts", "equilibrium"}
    assert d["segments"][3]["gripper"] == {"action": "close", "force": 100.0, "duration": 0.5, "settle": 0.2}
    assert len(d["segments"][1]["contacts"]) == 7 and set(d["segments"][1]["contacts"][0]) == {"point", "normal",
                                                                                               "friction"}
    back = Plan.load(f)
    assert back.task == plan.task and back.stats == plan.stats and len(back) == len(plan) and back.arms == plan.arms
    for a, b in zip(back.segments, plan.segments):
        assert (a.kind, a.arm, a.gripper) == (b.kind, b.arm, b.gripper)
        np.testing.assert_array_equal(a.object_poses, b.object_poses)
        np.testing.assert_array_equal(a.times, b.times)
        for x, y in ((a.joints, b.joints), (a.velocities, b.velocities), (a.accelerations, b.accelerations)):
            for qa, qb in zip(x, y):
                np.testing.assert_array_equal(qa, qb)
        assert len(a.contacts) == len(b.contacts)
        for ca, cb in zip(a.contacts, b.contacts):
            np.testing.assert_array_equal(ca["point"], cb["point"])
            assert ca["friction"] == cb["friction"]
        assert set(a.equilibrium) == set(b.equilibrium)
    assert back.to_dict() == plan.to_dict()
    # validate reads every form
    assert ikswitch.validate(task, f) and ikswitch.validate(task, str(f))
    assert ikswitch.validate(task, d)
    assert ikswitch.validate(task, {"plan": d, "global_path": None, "success": True})
    assert ikswitch.validate(task, SimpleNamespace(plan=plan, global_path=None))
    assert Plan.load(_write(tmp_path / "result.json", {"success": True, "plan": d})).to_dict() == d


def test_cli_validates_a_plan_file(built, tmp_path, capsys):
    from ikswitch.cli import main

    task, plan = built
    task.save(tmp_path / "task.yaml")
    plan.save(tmp_path / "plan.json")
    assert main(["validate", str(tmp_path / "task.yaml"), str(tmp_path / "plan.json")]) == 0
    assert capsys.readouterr().out.startswith("valid plan: 5 segment(s)")
    assert main(["validate", "lshape", str(tmp_path / "plan.json")]) == 1     # the built-in goal is elsewhere
    assert "from the task's goal_pose" in capsys.readouterr().out


def test_version_1_files_are_refused_and_can_be_timed_again(lshape, arms, tmp_path):
    """A plan file of format version 1 (piecewise-linear waypoints, untimed gripper
    actions, "regrasp" segments) is refused with a message saying how to time it
    again; its geometry, timed by ikswitch.timing.time_plan, is a valid v2 plan."""
    task, geo = build_geometry(lshape, arms)
    v1 = {"format": "ikswitch-plan", "version": 1, "task": task.name, "stats": {},
          "segments": [{"kind": "regrasp" if s["kind"] == "grasp" else s["kind"], "arm": s["arm"],
                        "object_poses": s["object_poses"].tolist(), "joints": [q.tolist() for q in s["joints"]],
                        "times": np.linspace(0, 1, len(s["object_poses"])).tolist(),
                        "contacts": [{k: np.asarray(v).tolist() if k != "friction" else v for k, v in c.items()}
                                     for c in s["contacts"]],
                        "equilibrium": {k: np.asarray(v).tolist() if k != "feasible" else v
                                        for k, v in s["equilibrium"].items()}}
                       for s in geo["segments"]]}
    f = _write(tmp_path / "v1.json", v1)
    with pytest.raises(ValueError, match=r"v1.json: plan format version 1 .* is no longer read as a plan; .*"
                                         r"ikswitch.timing.time_plan\(task, json.load\(open\(path\)\)\)"):
        Plan.load(f)
    with pytest.raises(ValueError, match="'regrasp' is plan format v1's name of a 'grasp'"):
        Plan.from_dict({"segments": [dict(v1["segments"][3], velocities=[], accelerations=[])]})
    timed = time_plan(task, json.loads(f.read_text()))
    assert [s.kind for s in timed] == ["transfer", "release", "transit", "grasp", "transfer"]
    assert ikswitch.validate(task, timed), str(ikswitch.validate(task, timed))


def _write(path, obj):
    path.write_text(obj if isinstance(obj, str) else json.dumps(obj))
    return path


def test_load_errors(built, tmp_path):
    task, plan = built
    good = plan.to_dict()
    f = tmp_path / "plan.json"

    text = json.dumps(good)
    _write(f, text[: len(text) // 2])                                        # truncated
    with pytest.raises(ValueError, match=r"plan.json: not a JSON plan file \(invalid JSON: "):
        Plan.load(f)
    check(task, f, r"^malformed plan")      # the validator reads files itself (its messages: its tests)

    wrong = dict(good, format="ikswitch-path")
    with pytest.raises(ValueError, match="'format' is 'ikswitch-path', expected 'ikswitch-plan'"):
        Plan.load(_write(f, wrong))
    check(task, f, r"^malformed plan")

    with pytest.raises(ValueError, match=r"not an ikswitch plan file \(no \"format\": \"ikswitch-plan\" entry\)"):
        Plan.load(_write(f, {k: v for k, v in good.items() if k != "format"}))
    for key in ("task", "segments", "arms", "version"):
        with pytest.raises(ValueError, match=f"key '{key}' is missing"):
            Plan.load(_write(f, {k: v for k, v in good.items() if k != key}))
    with pytest.raises(ValueError, match=r"version 3 is not supported \(written by a newer ikswitch\)"):
        Plan.load(_write(f, dict(good, version=3)))
    with pytest.raises(ValueError, match="plan file: unknown key 'segmnets'"):
        Plan.load(_write(f, dict(good, segmnets=[])))
    with pytest.raises(ValueError, match="a plan file holds a JSON object, got list"):
        Plan.load(_write(f, [1, 2]))
    with pytest.raises(ValueError, match="Plan: a plan needs at least one segment"):
        Plan.load(_write(f, dict(good, segments=[])))
    with pytest.raises(ValueError, match=r"arms\[1\] \('right'\) names 5 joints, its trajectory has 6"):
        Plan.load(_write(f, dict(good, arms=[good["arms"][0], {"name": "right", "joint_names": ["a"] * 5}])))
    with pytest.raises(ValueError, match="Plan.arms lists 1 arm"):
        Plan.load(_write(f, dict(good, arms=good["arms"][:1])))
    with pytest.raises(FileNotFoundError, match="cannot read plan file"):
        Plan.load(tmp_path / "missing.json")

    def seg_error(k, change, pattern):
        d = copy.deepcopy(good)
        change(d["segments"][k])
        with pytest.raises(ValueError, match=pattern):
            Plan.load(_write(f, d))

    m0 = len(good["segments"][0]["times"])
    seg_error(0, lambda s: s.pop("times"), r"segment 0: segment: key 'times' is missing")
    seg_error(0, lambda s: s.pop("velocities"), r"segment 0: segment: key 'velocities' is missing")
    seg_error(0, lambda s: s.update(object_poses=[T[:3] for T in s["object_poses"]]),
              rf"segment 0: Segment \(transfer\)\.object_poses must have shape \(m, 4, 4\), got \({m0}, 3, 4\)")
    seg_error(0, lambda s: s["joints"][1].pop(),
              rf"Segment \(transfer\)\.joints\[1\] has {m0 - 1} rows, but there are {m0} times")
    seg_error(0, lambda s: s["accelerations"][0].pop(),
              rf"Segment \(transfer\)\.accelerations\[0\] has {m0 - 1} rows, but there are {m0} times")
    seg_error(0, lambda s: s["accelerations"][0].__setitem__(0, [0.0] * 5),
              r"Segment \(transfer\)\.accelerations\[0\] must be an array of numbers")
    seg_error(0, lambda s: s["velocities"][1][3].__setitem__(2, float("nan")),
              r"Segment \(transfer\)\.velocities\[1\] holds NaN")
    seg_error(0, lambda s: s.update(times=s["times"][:-1]), rf"joints\[0\] has {m0} rows, but there are {m0 - 1}")
    seg_error(0, lambda s: s["times"].__setitem__(3, s["times"][2]), r"times must increase strictly: times\[2\]")
    seg_error(0, lambda s: s["times"].__setitem__(0, 0.5), r"times must start at 0")
    seg_error(0, lambda s: s.update(arm=1), r"a transfer moves every arm; 'arm' must be null, got 1")
    seg_error(0, lambda s: s.update(gripper={"action": "open", "force": 1, "duration": 1, "settle": 0}),
              r"a transfer has no gripper action")
    seg_error(2, lambda s: s.update(arm=None), r"'arm' must be the index of the transit arm")
    seg_error(2, lambda s: s.update(arm=2), r"'arm' = 2, but there are joints of 2 arms")
    seg_error(2, lambda s: s.update(kind="walk"), r"Segment.kind must be one of transfer, release, transit, grasp")
    seg_error(1, lambda s: s.pop("gripper"), r"a release needs its gripper action")
    seg_error(1, lambda s: s["gripper"].update(action="close"), r"gripper.action must be 'open' for a release")
    seg_error(3, lambda s: s["gripper"].update(duration=2.0), r"the segment lasts 0.7 s, but its gripper action takes "
                                                              r"duration \+ settle = 2.2 s")
    seg_error(3, lambda s: s["gripper"].update(force=-1), r"gripper.force \(N\) must be >= 0")
    seg_error(3, lambda s: s["gripper"].pop("settle"), r"gripper: key 'settle' is missing")
    seg_error(3, lambda s: s.update(contacts=good["segments"][1]["contacts"]),
              r"only a release records support contacts")
    seg_error(1, lambda s: s.update(times=[0.0]), r"a segment has at least 2 knots, got 1")
    seg_error(1, lambda s: s["contacts"][0].pop("normal"), r"contacts\[0\]: key 'normal' is missing")
    seg_error(1, lambda s: s["contacts"][0].update(point=[0, 0]), r"contacts\[0\]\.point must have shape \(3\)")
    seg_error(1, lambda s: s.update(equilibrium={"support_forces": []}), r"equilibrium: key 'feasible' is missing")
    seg_error(4, lambda s: s["joints"].pop(), r"segment 4: Segment \(transfer\)\.velocities has 2 arm")
    seg_error(2, lambda s: s.update(colour="red"), r"segment: unknown key 'colour'")
