"""Complete plans: the Plan/Segment structure, the JSON file format, playback
sampling, and the independent plan validator (ikswitch.validate) on a plan
built by hand for the L-shape task, valid and corrupted one way at a time."""

import copy
import json
import re
from types import SimpleNamespace

import numpy as np
import pytest

import ikswitch
from ikswitch import Plan, Segment, _core, tasks
from ikswitch.geometry import translation
from ikswitch.validate import (ValidationReport, grasp_half_widths, static_equilibrium, statics_solver,
                               support_contacts, support_penetrations)

REST_Z = 0.017          # object frame height when the L-shape (0.034 thick) lies on the board z = 0
SOLVER = statics_solver()
NO_SOLVER = "neither scipy nor ikswitch._core.check_static_equilibrium is available"
needs_solver = pytest.mark.skipif(SOLVER is None, reason=f"statics not checkable: {NO_SOLVER}")


# ---------------------------------------------------------------------------
# Building a plan by hand
# ---------------------------------------------------------------------------

def trapezoid_times(joints, arms, speed=0.3, accel=0.3):
    """Times of waypoints equally spaced along a path: a trapezoidal profile of the
    path fraction s, its peak rate keeping joints at `speed` of their velocity
    limits and its acceleration at about `accel` of their acceleration limits."""
    N = len(joints[0]) - 1
    rate_v = max(float((np.abs(np.diff(Q, axis=0)) * N / a.velocity_limits).max()) for Q, a in zip(joints, arms))
    rate_a = max(float((np.abs(np.diff(Q, axis=0)) * N / a.acceleration_limits).max()) for Q, a in zip(joints, arms))
    vp, ap = speed / rate_v, accel / rate_a           # ds/dt and d2s/dt2
    ta = vp / ap
    if ta * vp > 1.0:                                 # no cruise: a triangle
        ta = np.sqrt(1.0 / ap)
        vp = ap * ta
    sa = 0.5 * vp * ta
    total = 2 * ta + (1.0 - 2 * sa) / vp

    def t_of(s):
        if s <= sa:
            return np.sqrt(2 * s / ap)
        if s <= 1 - sa:
            return ta + (s - sa) / vp
        return total - np.sqrt(max(0.0, 2 * (1 - s) / ap))

    return np.array([t_of(k / N) for k in range(N + 1)])


def track(task, arms, q0, poses):
    """Every arm's joints following the object poses by differential IK from q0."""
    configs = [list(q0)]
    for T in poses[1:]:
        new = []
        for arm, G, q in zip(arms, task.grasps, configs[-1]):
            r = arm.diff_ik(T @ G, q, max_iterations=20, tolerance_sq=1e-12)
            assert r["status"] == "converged", r
            new.append(r["q"])
        configs.append(new)
    return [np.array([c[i] for c in configs]) for i in range(len(arms))]


def build_plan(task, arms, rest_z=REST_Z, steps=20, lift=0.10, released=1):
    """Lower the object from the start straight down to height rest_z (on the board
    for REST_Z), release arm `released` (equilibrium computed when a solver is
    available), retreat it 5 cm along -TCP z and come back down the same way,
    regrasp, and lift the object `lift` m. Returns (task with the final pose as
    its goal, plan)."""
    T0 = np.asarray(task.start_pose)
    down = [translation(0, 0, (rest_z - T0[2, 3]) * k / steps) @ T0 for k in range(steps + 1)]
    J0 = track(task, arms, task.start_q, down)
    transfer0 = Segment("transfer", None, np.array(down), J0, trapezoid_times(J0, arms))

    T = down[-1]
    q = [J[-1] for J in J0]
    contacts = support_contacts(task, T)
    eq = static_equilibrium(task, T, [i for i in range(len(arms)) if i != released], contacts)
    eq = {} if eq is None else {k: eq[k] for k in ("feasible", "support_forces", "finger_forces", "grip_forces")}
    release = Segment("release", released, T[None], [x[None] for x in q], [0.0], contacts, eq)

    a = arms[released]
    tcp = a.fk(q[released])
    path = [q[released]]
    for k in range(1, 11):
        r = a.diff_ik(tcp @ translation(0, 0, -0.05 * k / 10), path[-1], max_iterations=20, tolerance_sq=1e-12)
        assert r["status"] == "converged", r
        path.append(r["q"])
    up = np.array(path)
    t_up = trapezoid_times([up], [a])
    moving = np.concatenate([up, up[-2::-1]])               # up and straight back down
    times = np.concatenate([t_up, t_up[-1] + (t_up[-1] - t_up[-2::-1])])
    m = len(moving)
    joints = [moving if i == released else np.repeat(q[i][None], m, axis=0) for i in range(len(arms))]
    transit = Segment("transit", released, np.repeat(T[None], m, axis=0), joints, times)
    regrasp = Segment("regrasp", released, T[None], [x[None] for x in q], [0.0])

    ups = [translation(0, 0, lift * k / steps) @ T for k in range(steps + 1)]
    J1 = track(task, arms, q, ups)
    transfer1 = Segment("transfer", None, np.array(ups), J1, trapezoid_times(J1, arms))
    plan = Plan([transfer0, release, transit, regrasp, transfer1], task=task.name, stats={"built": "by hand"})
    return task.replace(goal_pose=ups[-1]), plan


@pytest.fixture(scope="module")
def lshape():
    return tasks.load("lshape")


@pytest.fixture(scope="module")
def arms(lshape):
    return lshape.make_arms()


@pytest.fixture(scope="module")
def built(lshape, arms):
    return build_plan(lshape, arms)


def check(task, plan, *expected, **kw):
    """Validate; the plan must fail, each expected regex found among the failures."""
    report = ikswitch.validate(task, plan, **kw)
    assert isinstance(report, ValidationReport)
    assert not report and report.failures
    for pattern in expected:
        assert any(re.search(pattern, f) for f in report.failures), (pattern, report.failures)
    assert str(report).startswith("INVALID plan")
    return report


# ---------------------------------------------------------------------------
# The valid plan
# ---------------------------------------------------------------------------

def test_valid_plan(built):
    task, plan = built
    report = ikswitch.validate(task, plan)
    assert report.ok, str(report)
    c = report.checks
    assert (c["segments"], c["transfers"], c["releases"], c["transits"], c["regrasps"]) == (5, 2, 1, 1, 1)
    assert c["waypoints"] == plan.num_waypoints == 21 + 1 + 21 + 1 + 21
    assert c["max_position_residual"] < 1e-6 and c["max_rotation_residual"] < 1e-6
    assert 0.1 < c["max_joint_speed_ratio"] < 1 and 0.1 < c["max_joint_acceleration_ratio"] < 1
    assert c["collisions_checked"] >= c["waypoints"]
    assert c["resting_contacts_allowed"] > 0          # the object touches the board from the end of transfer 0
    assert c["support_contacts"] == [7]                # the L's bottom: 8 box corners, one shared by both bars
    assert c["final_position_error"] == 0.0
    assert str(report).startswith("valid plan: 5 segment(s): 2 transfer(s), 1 regrasp(s), 65 waypoints")
    if SOLVER is None:
        print(f"statics not checked: {NO_SOLVER}")
        assert c["statics"].startswith("not checked") and c["statics_checked"] == 0
    else:
        assert c["statics_checked"] == 1 and c["statics_solver"] == SOLVER
        assert c["required_grip_force"] == pytest.approx(0.0, abs=1e-6)   # it lies flat on the board
        assert plan.segments[1].equilibrium["feasible"]


def test_plan_queries(built):
    task, plan = built
    assert ikswitch.Plan is Plan and ikswitch.Segment is Segment
    assert len(plan) == 5 and [s.kind for s in plan] == ["transfer", "release", "transit", "regrasp", "transfer"]
    assert plan.num_regrasps == 1 and plan.num_arms == 2
    assert plan.duration == pytest.approx(sum(s.times[-1] for s in plan.segments))
    np.testing.assert_allclose(plan.start_times(), np.concatenate([[0], np.cumsum([s.duration for s in plan])[:-1]]))
    np.testing.assert_array_equal(plan.start.object_pose, task.start_pose)
    for q, q0 in zip(plan.start.joints, task.start_q):
        np.testing.assert_array_equal(q, q0)
    np.testing.assert_array_equal(plan.final.object_pose, task.goal_pose)
    assert plan.segments[1].duration == 0.0 and len(plan.segments[1]) == 1


def test_sample(built):
    task, plan = built
    dt = 0.02
    samples = list(plan.sample(dt))
    times = np.array([t for t, _, _ in samples])
    assert times[0] == 0.0 and times[-1] == pytest.approx(plan.duration)
    np.testing.assert_allclose(np.diff(times[:-1]), dt)
    assert 0 < times[-1] - times[-2] <= dt + 1e-12
    ks = [k for _, _, k in samples]
    assert ks == sorted(ks) and ks[0] == 0 and ks[-1] == 4 and 2 in ks
    t0, c0, _ = samples[0]
    np.testing.assert_array_equal(c0.object_pose, task.start_pose)
    _, cf, _ = samples[-1]
    np.testing.assert_array_equal(cf.object_pose, task.goal_pose)
    # between two waypoints: joints linear, the object geodesic (here a straight line)
    seg = plan.segments[0]
    tm = 0.5 * (seg.times[3] + seg.times[4])
    config, k = plan.at(tm)
    assert k == 0
    for q, Q in zip(config.joints, seg.joints):
        np.testing.assert_allclose(q, 0.5 * (Q[3] + Q[4]), atol=1e-12)
    P = seg.object_poses
    np.testing.assert_allclose(config.object_pose[:3, 3], 0.5 * (P[3][:3, 3] + P[4][:3, 3]))
    # during the transit only the right arm moves and the object rests
    start2 = plan.start_times()[2]
    for t, c, k in samples:
        if k == 2:
            np.testing.assert_allclose(c.joints[0], plan.segments[2].joints[0][0])
            np.testing.assert_allclose(c.object_pose, plan.segments[2].object_poses[0])
            assert start2 <= t < start2 + plan.segments[2].duration
    for bad in (0, -1.0, float("nan"), "0.1"):
        with pytest.raises(ValueError, match="dt must be a positive number"):
            next(plan.sample(bad))


# ---------------------------------------------------------------------------
# The JSON format
# ---------------------------------------------------------------------------

def test_save_load_round_trip(built, tmp_path):
    task, plan = built
    f = tmp_path / "plan.json"
    plan.save(f)
    d = json.loads(f.read_text())
    assert (d["format"], d["version"], d["task"]) == ("ikswitch-plan", 1, "lshape")
    assert [s["kind"] for s in d["segments"]] == ["transfer", "release", "transit", "regrasp", "transfer"]
    assert d["segments"][0]["arm"] is None and d["segments"][2]["arm"] == 1
    assert len(d["segments"][1]["contacts"]) == 7 and set(d["segments"][1]["contacts"][0]) == {"point", "normal",
                                                                                               "friction"}
    back = Plan.load(f)
    assert back.task == plan.task and back.stats == plan.stats and len(back) == len(plan)
    for a, b in zip(back.segments, plan.segments):
        assert (a.kind, a.arm) == (b.kind, b.arm)
        np.testing.assert_array_equal(a.object_poses, b.object_poses)
        np.testing.assert_array_equal(a.times, b.times)
        for qa, qb in zip(a.joints, b.joints):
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


def test_from_the_planners_raw_dict(built):
    """The planner builds Plan.from_dict({"segments": [...]}) with numpy arrays, no header."""
    task, plan = built
    default = {"feasible": False, "support_forces": [], "finger_forces": [], "grip_forces": [], "residual": 0.0,
               "reason": ""}                                # C++'s EquilibriumResult{} on the other segments
    raw = {"segments": [{"kind": s.kind, "arm": -1 if s.arm is None else s.arm, "object_poses": s.object_poses,
                         "joints": [q.copy() for q in s.joints], "times": s.times, "contacts": s.contacts,
                         "equilibrium": default if s.kind != "release" else
                         dict(s.equilibrium, reason="", residual=1e-12) if s.equilibrium else {}} for s in plan]}
    p = Plan.from_dict(raw, task=task.name, stats={"total_time": 1.5})
    assert p.task == "lshape" and p.stats == {"total_time": 1.5} and p.segments[0].arm is None
    assert ikswitch.validate(task, p)
    assert Plan.from_dict(raw).task == ""                                     # no name: not checked
    assert ikswitch.validate(task, Plan.from_dict(raw)).checks["task_name"] == "not recorded"
    json.dumps(p.to_dict())                                                    # plain JSON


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
    check(task, f, r"^malformed plan: .*plan.json' is not valid JSON: ")

    wrong = dict(good, format="ikswitch-path")
    with pytest.raises(ValueError, match="'format' is 'ikswitch-path', expected 'ikswitch-plan'"):
        Plan.load(_write(f, wrong))
    check(task, f, r"^malformed plan: 'format' is 'ikswitch-path', expected 'ikswitch-plan'")

    with pytest.raises(ValueError, match=r"not an ikswitch plan file \(no \"format\": \"ikswitch-plan\" entry\)"):
        Plan.load(_write(f, {k: v for k, v in good.items() if k != "format"}))
    with pytest.raises(ValueError, match="key 'task' is missing"):
        Plan.load(_write(f, {k: v for k, v in good.items() if k != "task"}))
    with pytest.raises(ValueError, match="plan: key 'segments' is missing"):
        Plan.load(_write(f, {k: v for k, v in good.items() if k != "segments"}))
    with pytest.raises(ValueError, match=r"version 2 is not supported \(written by a newer ikswitch\)"):
        Plan.load(_write(f, dict(good, version=2)))
    with pytest.raises(ValueError, match="plan: unknown key 'segmnets'"):
        Plan.load(_write(f, dict(good, segmnets=[])))
    with pytest.raises(ValueError, match="a plan file holds a JSON object, got list"):
        Plan.load(_write(f, [1, 2]))
    with pytest.raises(ValueError, match="Plan: a plan needs at least one segment"):
        Plan.load(_write(f, dict(good, segments=[])))
    with pytest.raises(FileNotFoundError, match="cannot read plan file"):
        Plan.load(tmp_path / "missing.json")

    def seg_error(k, change, pattern):
        d = copy.deepcopy(good)
        change(d["segments"][k])
        with pytest.raises(ValueError, match=pattern):
            Plan.load(_write(f, d))
        check(task, d, "^malformed plan: .*" + pattern)

    seg_error(0, lambda s: s.pop("times"), r"segment 0: segment: key 'times' is missing")
    seg_error(0, lambda s: s.update(object_poses=[T[:3] for T in s["object_poses"]]),
              r"segment 0: Segment \(transfer\)\.object_poses must have shape \(m, 4, 4\), got \(21, 3, 4\)")
    seg_error(0, lambda s: s["joints"][1].pop(), r"Segment \(transfer\)\.joints\[1\] has 20 rows, but there are 21")
    seg_error(0, lambda s: s.update(times=s["times"][:-1]), r"times has 20 entries, but there are 21 object poses")
    seg_error(0, lambda s: s.update(arm=1), r"a transfer moves every arm; 'arm' must be null, got 1")
    seg_error(2, lambda s: s.update(arm=None), r"'arm' must be the index of the transit arm")
    seg_error(2, lambda s: s.update(arm=2), r"'arm' = 2, but there are joints of 2 arms")
    seg_error(2, lambda s: s.update(kind="walk"), r"Segment.kind must be one of transfer, release, transit, regrasp")
    seg_error(1, lambda s: s.update(times=[0.0, 1.0], object_poses=s["object_poses"] * 2,
                                    joints=[q * 2 for q in s["joints"]]),
              r"a release has exactly one waypoint, got 2")
    seg_error(1, lambda s: s["contacts"][0].pop("normal"), r"contacts\[0\]: key 'normal' is missing")
    seg_error(1, lambda s: s["contacts"][0].update(point=[0, 0]), r"contacts\[0\]\.point must have shape \(3\)")
    seg_error(1, lambda s: s.update(equilibrium={"support_forces": []}), r"equilibrium: key 'feasible' is missing")
    seg_error(4, lambda s: s["joints"].pop(), r"segment 4: joints of 1 arm\(s\) with \[6\] joints, but segment 0 has 2")
    seg_error(2, lambda s: s.update(colour="red"), r"segment: unknown key 'colour'")


# ---------------------------------------------------------------------------
# Corruptions, one at a time
# ---------------------------------------------------------------------------

def test_object_moves_during_the_transit(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad.segments[2].object_poses[5] = translation(0.001, 0, 0) @ bad.segments[2].object_poses[5]
    check(task, bad, r"^segment 2 \(transit, arm 'right'\) waypoint 5: the object moves while it rests \(it is "
                     r"0.001 m and 0 rad from the segment's first pose; tolerance 1e-06\)$",
          r"^segment 2 \(transit, arm 'right'\) waypoint 5: arm 'left' does not hold its grasp")


def test_another_arm_moves_during_the_transit(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad.segments[2].joints[0][5:8, 0] += 1e-3
    report = check(task, bad, r"^segment 2 \(transit, arm 'right'\) waypoint 5: arm 'left' moves during the transit "
                              r"of arm 'right' \(0.001 rad from the segment's first configuration; tolerance 1e-09\)$")
    assert sum("moves during the transit" in f for f in report.failures) == 3


def test_joint_speed(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad.segments[0].times /= 10.0
    report = check(task, bad, r"^segment 0 \(transfer\) waypoints [0-9]+->[0-9]+: arm '(left|right)' joint "
                              r"'joint[1-6]' moves at [0-9.]+ rad/s, above its limit [0-9.]+ rad/s \(dt = ")
    assert report.checks["max_joint_speed_ratio"] > 1
    bad = copy.deepcopy(plan)
    bad.segments[2].times[7] = bad.segments[2].times[6]                   # a jump in zero time
    check(task, bad, r"^segment 2 \(transit, arm 'right'\) waypoints 6->7: arm 'right' joints jump by [0-9.e-]+ rad "
                     r"in zero time$")


def test_joint_acceleration(built, arms):
    """Waypoints 9->10 of transfer 0 three times faster (the speeds stay within the
    limits): the speed jumps at waypoints 9 and 10."""
    task, plan = built
    seg = plan.segments[0]
    j = 9
    ratio = max(float((np.abs(Q[j + 1] - Q[j]) / (seg.times[j + 1] - seg.times[j]) / a.velocity_limits).max())
                for Q, a in zip(seg.joints, arms))
    factor = 0.9 / ratio                                                  # that interval at 90% of the limit
    assert factor > 2
    bad = copy.deepcopy(plan)
    t = bad.segments[0].times
    shrink = (t[j + 1] - t[j]) * (1 - 1 / factor)
    t[j + 1:] -= shrink
    report = check(task, bad, r"^segment 0 \(transfer\) waypoint (9|10): arm '(left|right)' joint 'joint[1-6]' "
                              r"accelerates at [0-9.]+ rad/s\^2, above 1.1 x its limit [0-9.]+ rad/s\^2$")
    assert all(f.startswith("segment 0 (transfer) waypoint ") and "accelerates at" in f or
               re.match(r"\.\.\. and [0-9]+ more acceleration failure", f) for f in report.failures), report.failures
    assert 1.1 < report.checks["max_joint_acceleration_ratio"] and report.checks["max_joint_speed_ratio"] < 1


def test_penetration_into_the_board(lshape, arms):
    """The same plan 1 mm deeper: the object rests 1 mm into the board."""
    task, plan = build_plan(lshape, arms, rest_z=REST_Z - 0.001)
    report = check(task, plan,
                   r"^segment 1 \(release, arm 'right'\) waypoint 0: the object sinks into support 'board': a corner "
                   r"of 'bar_[ab]' at \[.*\] is 0.001 m below its plane \(tolerance 0.0001 m\)$",
                   r"^segment 0 \(transfer\) waypoint 20: collision: object/bar_a - env/support_surface "
                   r"\(object-environment\)")
    assert all("sinks into support 'board'" in f or "env/support_surface" in f for f in report.failures)
    assert report.checks["support_contacts"] == [0]                       # no corner within 1e-4 of the plane


def test_resting_contact_and_penetration_in_a_transfer(built):
    """In a transfer, object-board contact is allowed wherever the object rests on
    the board (here it slides 1 cm along it; the arms, left behind, fail their
    grasps, which is not what is looked at); 2 mm into the board it collides and
    sinks."""
    task, plan = built
    T = plan.segments[0].object_poses[-1]
    slide = np.array([translation(0.001 * k, 0, 0) @ T for k in range(11)])
    assert _resting(task, slide[5])
    # resting on the board at every sample: allowed (lifted 1 mm, it touches nothing)
    seg = Segment("transfer", None, slide, [np.repeat(q[-1:], 11, axis=0) for q in plan.segments[0].joints],
                  np.linspace(0, 1, 11))
    bad = Plan([seg], task=task.name)
    report = ikswitch.validate(task, bad)
    assert not any("support_surface" in f for f in report.failures)
    # but 2 mm into the board it is a collision and a penetration
    deep = slide.copy()
    deep[:, 2, 3] -= 0.002
    seg = Segment("transfer", None, deep, seg.joints, seg.times)
    check(task, Plan([seg], task=task.name), r"^segment 0 \(transfer\) waypoint 0: collision: object/bar_a - "
                                             r"env/support_surface", r"sinks into support 'board'")


def _resting(task, T):
    return len(support_contacts(task, T)) > 0


@needs_solver
def test_release_in_mid_air(lshape, arms):
    """Release the right arm 8 cm above the board: the left arm holds the L alone
    with about 38 N of grip; with at most 20 N it cannot."""
    task, plan = build_plan(lshape, arms, rest_z=0.10)
    report = ikswitch.validate(task, plan)
    assert report, str(report)
    assert report.checks["support_contacts"] == [0]
    assert report.checks["required_grip_force"] == pytest.approx(38.09, abs=0.05)
    weak = task.replace(params=dict(task.params, max_grip_force=20.0))
    check(weak, plan, r"^segment 1 \(release, arm 'right'\): the object is not in static equilibrium "
                      r"with arm 'right' released \(0 support contact\(s\), 1 holding arm\(s\)\): ")
    # the recorded equilibrium is checked too
    bad = copy.deepcopy(plan)
    bad.segments[1].equilibrium = {"feasible": False, "reason": "made up"}
    check(task, bad, r"^segment 1 \(release, arm 'right'\): the plan records an infeasible static equilibrium "
                     r"\(made up\)$")


def test_release_held_by_no_arm_and_on_no_support(lshape, arms):
    """A one-arm task: its arm lets go of the object in mid-air (no solver needed)."""
    one = lshape.replace(name="lshape-left", arms=[lshape.arms[0]], grasps=[lshape.grasps[0]],
                         start_q=[lshape.start_q[0]], goal_pose=lshape.start_pose, max_regrasps=1)
    left = one.make_arms()
    T, q = np.asarray(one.start_pose), np.asarray(one.start_q[0])
    release = Segment("release", 0, T[None], [q[None]], [0.0])
    path = [q]
    for k in range(1, 6):
        r = left[0].diff_ik(left[0].fk(q) @ translation(0, 0, -0.01 * k), path[-1], max_iterations=20,
                            tolerance_sq=1e-12)
        path.append(r["q"])
    moving = np.array(path + path[-2::-1])
    transit = Segment("transit", 0, np.repeat(T[None], len(moving), axis=0), [moving], np.linspace(0, 2, len(moving)))
    regrasp = Segment("regrasp", 0, T[None], [q[None]], [0.0])
    plan = Plan([release, transit, regrasp], task=one.name)
    report = check(one, plan, r"^segment 0 \(release, arm 'left'\): the object is not in static equilibrium "
                              r"with arm 'left' released \(0 support contact\(s\), 0 holding arm\(s\)\): no support "
                              r"contact and no holding arm: nothing balances gravity$")
    assert len(report.failures) == 1, report.failures
    r = static_equilibrium(one, T, holding=[])
    assert r["feasible"] is False and r["solver"] == "none"


def test_broken_continuity(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad.segments[3].joints[1][0, 2] += 1e-3                              # the regrasp configuration
    check(task, bad, r"^segment 2 -> 3: arm 'right' joints jump by 0.001 rad from the end of segment 2 to the start "
                     r"of segment 3 \(tolerance 1e-06\)$",
          r"^segment 3 -> 4: arm 'right' joints jump by 0.001 rad",
          r"^segment 3 \(regrasp, arm 'right'\) waypoint 0: arm 'right' does not regrasp at its grasp: ")
    bad = copy.deepcopy(plan)
    bad.segments[4].object_poses[:] = translation(0, 0, 1e-3) @ bad.segments[4].object_poses
    check(task, bad, r"^segment 3 -> 4: the object pose jumps by 0.001 m and 0 rad from the end of segment 3 to the "
                     r"start of segment 4")


def test_start_and_goal(built, lshape):
    task, plan = built
    check(lshape, plan, r"^segment 4 \(transfer\) waypoint 20 \(final\): the object pose is 0.6[0-9]+ m and 0 rad "
                        r"from the task's goal_pose \(tolerance 0.0001\)$")
    late = Plan(plan.segments[1:], task=task.name)
    check(task, late, r"^segment 0 \(release, arm 'right'\) waypoint 0: the object pose is 0.142 m and 0 rad from "
                      r"the task's start_pose \(tolerance 0.0001\)$",
          r"^segment 0 \(release, arm 'right'\) waypoint 0: arm 'left' joints are [0-9.]+ rad from the task's start_q")


def test_sequence(built):
    task, plan = built
    s = plan.segments
    report = check(task, Plan([s[0], s[1], s[3], s[4]], task=task.name),
                   r"^segment 2 \(regrasp, arm 'right'\): no transit of arm 'right' since its release in segment 1 "
                   r"\(a regrasp follows a release and a transit of the same arm\)$")
    assert len(report.failures) == 1
    check(task, Plan([s[0], s[1], s[2], s[4]], task=task.name),
          r"^segment 3 \(transfer\): arm 'right' is released \(segment 1\) and has not regrasped; a transfer needs "
          r"every arm holding$")
    check(task, Plan([s[0], s[2], s[3], s[4]], task=task.name),
          r"^segment 1 \(transit, arm 'right'\): arm 'right' moves alone without having been released",
          r"^segment 2 \(regrasp, arm 'right'\): arm 'right' regrasps without having been released")
    check(task, Plan([s[0], s[1], s[2]], task=task.name),
          r"^the plan ends with arm 'right' released \(segment 1\) and not regrasped$")
    report = check(task.replace(max_regrasps=0), plan,
                   r"^the plan has 1 regrasp\(s\), more than the task's max_regrasps x arms = 0 x 2 = 0$")
    assert len(report.failures) == 1


def test_task_name(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad.task = "chair"
    report = check(task, bad, r"^plan is for task 'chair', not 'lshape'$")
    assert len(report.failures) == 1
    # names with the ':' suffix of the same-component queries match exactly
    named = task.replace(name="lshape:lshape-a")
    bad.task = "lshape:lshape-a"
    assert ikswitch.validate(named, bad)
    bad.task = "lshape"
    check(named, bad, r"^plan is for task 'lshape', not 'lshape:lshape-a'$")


def test_structure_reported(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    for s in bad.segments:
        s.joints = [q[:, :5] for q in s.joints]
    check(task, bad, r"^segment 0 \(transfer\): arm 'left' joint arrays have 5 columns, the arm has 6 joints$")
    bad = copy.deepcopy(plan)
    bad.segments[0].times[3] = bad.segments[0].times[2] - 0.01
    check(task, bad, r"^segment 0 \(transfer\) waypoints 2->3: time goes backwards")
    bad = copy.deepcopy(plan)
    bad.segments[0].times += 1.0
    check(task, bad, r"^segment 0 \(transfer\): times must start at 0, got times\[0\] = 1 s$")
    bad = copy.deepcopy(plan)
    bad.segments[2].joints[1][4, 1] = arms_upper(task)[1] + 0.05
    check(task, bad, r"^segment 2 \(transit, arm 'right'\) waypoint 4: arm 'right' joint 'joint2' = [0-9.]+ rad is "
                     r"outside its limits")


def arms_upper(task):
    return task.make_arms()[1].upper


# ---------------------------------------------------------------------------
# Helpers and the statics solvers
# ---------------------------------------------------------------------------

def test_support_helpers(lshape):
    T = translation(0, 0, REST_Z - lshape.start_pose[2, 3]) @ lshape.start_pose
    c = support_contacts(lshape, T)
    assert len(c) == 7
    for x in c:
        assert abs(x["point"][2]) < 1e-12 and x["normal"].tolist() == [0, 0, 1] and x["friction"] == 0.4
    assert support_contacts(lshape, lshape.start_pose) == []
    assert support_penetrations(lshape, T) == []
    deep = support_penetrations(lshape, translation(0, 0, -0.003) @ T)
    assert len(deep) == 7 and deep[0]["support"] == "board" and deep[0]["depth"] == pytest.approx(0.003)
    assert support_penetrations(lshape, translation(0, 0, -0.5) @ T) == []   # wholly below: under the board
    assert grasp_half_widths(lshape) == [pytest.approx((0.02, 0.02))] * 2    # across bar B, across bar A


def test_statics_through_the_binding(built, monkeypatch):
    """statics="binding" calls _core.check_static_equilibrium(mass, com_world,
    contacts=[(point, normal, friction)], grasps=[(tcp, half_width, friction, max_grip_force)])."""
    task, plan = built
    calls = []

    def fake(mass, com_world, contacts=(), grasps=()):
        calls.append((mass, np.asarray(com_world), contacts, grasps))
        return {"feasible": len(calls) > 1, "support_forces": [], "finger_forces": [], "grip_forces": [0.0],
                "reason": "fake says no"}

    monkeypatch.setattr(_core, "check_static_equilibrium", fake, raising=False)
    check(task, plan, r"^segment 1 \(release, arm 'right'\): the object is not in static equilibrium "
                      r"with arm 'right' released \(7 support contact\(s\), 1 holding arm\(s\)\): fake says no$",
          statics="binding")
    mass, com, contacts, grasps = calls[0]
    assert mass == pytest.approx(task.object.mass)
    T = plan.segments[1].object_poses[0]
    np.testing.assert_allclose(com, T[:3, :3] @ task.object.com + T[:3, 3])
    assert len(contacts) == 7 and all(len(c) == 3 and np.shape(c[0]) == (3,) for c in contacts)
    (tcp, w, mu, fmax), = grasps
    np.testing.assert_allclose(tcp, T @ task.grasps[0])
    assert (w, mu, fmax) == (pytest.approx(0.02), 0.5, 100.0)
    report = ikswitch.validate(task, plan, statics="binding")
    assert report, str(report)
    assert report.checks["statics"] == "1 release(s) checked (binding)"
    report = ikswitch.validate(task, plan, statics="none")
    assert report and report.checks["statics"] == "not checked (statics='none')"
    with pytest.raises(ValueError, match="statics must be one of"):
        ikswitch.validate(task, plan, statics="maybe")


@pytest.mark.skipif(statics_solver("scipy") is None or not hasattr(_core, "check_static_equilibrium"),
                    reason="needs both scipy and the C++ binding")
def test_scipy_and_the_binding_agree(lshape):
    from ikswitch.geometry import rot_y

    T0 = np.asarray(lshape.start_pose)
    rest = translation(0, 0, REST_Z - T0[2, 3]) @ T0
    tilt = rot_y(0.3) @ T0
    tilt[:3, 3] = T0[:3, 3]
    low = min(p[2] for p in (tilt[:3, :3] @ _corners(lshape).T).T + tilt[:3, 3])
    tilt = translation(0, 0, -low) @ tilt
    for T in (T0, rest, tilt):
        for holding in ([], [0], [1], [0, 1]):
            a = static_equilibrium(lshape, T, holding, solver="scipy")
            b = static_equilibrium(lshape, T, holding, solver="binding")
            assert a["feasible"] == b["feasible"], (holding, a, b)
            if a["feasible"]:
                assert sum(a["grip_forces"]) == pytest.approx(sum(b["grip_forces"]), abs=1e-4)


def _corners(task):
    from ikswitch.validate import _object_corners

    return _object_corners(task.object.urdf)[1]
