"""Complete plans: the Plan/Segment structure, the JSON file format and playback
sampling, on a plan built by hand for the L-shape task. The validator's tests of
plans are in test_validate_plan.py."""

import copy
import json
import re
from types import SimpleNamespace

import numpy as np
import pytest

import ikswitch
from ikswitch import Plan, Segment, tasks
from ikswitch.geometry import translation
from ikswitch.validate import static_equilibrium, support_contacts

REST_Z = 0.017          # object frame height when the L-shape (0.034 thick) lies on the board z = 0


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
    eq = {k: eq[k] for k in ("feasible", "support_forces", "finger_forces", "grip_forces")}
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
    assert Plan.load(_write(tmp_path / "result.json", {"success": True, "plan": d})).to_dict() == d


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
    for a, b in zip(p.segments, plan.segments):
        assert (a.kind, a.arm) == (b.kind, b.arm)
        np.testing.assert_array_equal(a.times, b.times)
        for qa, qb in zip(a.joints, b.joints):
            np.testing.assert_array_equal(qa, qb)
    assert Plan.from_dict(raw).task == ""                                     # no name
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

    wrong = dict(good, format="ikswitch-path")
    with pytest.raises(ValueError, match="'format' is 'ikswitch-path', expected 'ikswitch-plan'"):
        Plan.load(_write(f, wrong))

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
