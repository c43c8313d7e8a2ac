"""The independent validator on the planner's own plans: the timed plans of the
reference tasks validate, seed after seed, and each kind of defect injected into
one of them (a grasp drift between knots, a velocity jump, a speed-up past the
joint limits, a clearance violation, a statics violation, one IK switch too
many) is caught, naming the segment and the time.

These need the planner's timed plans (file format version 2, knots with
velocities and accelerations); while it writes version 1 (untimed waypoints,
before its timing stage) they are skipped. The validator's checks of version 1
plans are in test_validate_plan.py and test_planning.py."""

import copy
import json
import re

import numpy as np
import pytest

import ikswitch
from ikswitch import tasks
from ikswitch.geometry import pose_residual, translation
from ikswitch.plan_format import VERSION as PLAN_VERSION
from ikswitch.planner import plan as run_planner

pytestmark = pytest.mark.skipif(PLAN_VERSION < 2, reason="the planner writes plan format version 1 (untimed "
                                                         "waypoints); these tests inject defects into its timed v2 plans")

SEEDS = range(4)


def planned(name, seed):
    """(task, plan dict as its JSON file holds it) of the planner on a reference task."""
    task = tasks.load(name)
    r = run_planner(task, seed=seed, timeout=30)
    assert r.success, r.status
    return task, json.loads(json.dumps(r.plan.to_dict()))


@pytest.fixture(scope="module")
def lshape_plan():
    return planned("lshape", 1)


@pytest.fixture(scope="module")
def chair_plan():
    return planned("chair", 0)


def failures(task, plan, kind=None):
    report = ikswitch.validate(task, plan)
    return report, [f for f in report.failures if kind is None or re.search(kind, f)]


def kinds(plan):
    return [s["kind"] for s in plan["segments"]]


def switch_groups(plan):
    """(first, last) segment of each IK switch: the runs of segments between transfers."""
    out, ks = [], kinds(plan)
    for k, kind in enumerate(ks):
        if kind != "transfer" and (k == 0 or ks[k - 1] == "transfer"):
            out.append([k, k])
        elif kind != "transfer":
            out[-1][1] = k
    return [tuple(g) for g in out]


def start_time(plan, k):
    return sum(s["times"][-1] for s in plan["segments"][:k])


# ---------------------------------------------------------------------------
# The planner's plans are valid
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["lshape", "chair"])
@pytest.mark.parametrize("seed", SEEDS)
def test_planner_plans_validate(name, seed):
    task, plan = planned(name, seed)
    report = ikswitch.validate(task, plan)
    assert report.ok, str(report)
    c = report.checks
    assert c["grid_step"] == 0.002 and c["grid_samples"] >= c["duration"] / 0.002
    assert 1 <= c["ik_switches"] <= task.max_regrasps
    assert c["max_position_residual"] <= 1e-4 and c["max_rotation_residual"] <= 1e-3
    assert c["max_joint_speed_ratio"] <= 1 + 1e-6 and c["max_joint_acceleration_ratio"] <= 1 + 1e-6
    assert c["min_clearance"] >= c["clearance"] == 0.003
    print(f"{name} seed {seed}: {report}")


# ---------------------------------------------------------------------------
# Defects injected into the planner's plans
# ---------------------------------------------------------------------------

def test_grasp_drift_between_knots(lshape_plan):
    """A follower's velocity changed at one knot of a transfer: at the knots the
    closed chain still holds (checked here with the planner's kinematics), between
    them the quintic bulges and the follower's hand leaves its grasp."""
    task, good = lshape_plan
    plan = copy.deepcopy(good)
    k = kinds(plan).index("transfer")
    seg = plan["segments"][k]
    j = len(seg["times"]) // 2
    seg["velocities"][1][j] = (np.array(seg["velocities"][1][j]) + 0.6).tolist()
    arms = task.make_arms()
    for q0, q1 in zip(seg["joints"][0], seg["joints"][1]):       # knots untouched
        T = arms[0].fk(np.array(q0)) @ np.linalg.inv(task.grasps[0])
        assert pose_residual(arms[1].fk(np.array(q1)), T @ task.grasps[1])[0] < 1e-6
    _, found = failures(task, plan, "does not hold its grasp")
    assert found, "no grasp failure"
    t0, knots = start_time(plan, k), np.array(seg["times"])
    for f in found:
        assert f.startswith(f"segment {k} (transfer) at ")
        t = float(re.search(r"segment time ([0-9.]+) s", f).group(1))
        assert knots[j - 1] < t < knots[j + 1] and np.abs(knots - t).min() > 1e-4, (f, knots[j - 1:j + 2])
        assert float(re.search(r"at ([0-9.]+) s", f).group(1)) == pytest.approx(t0 + t, abs=1e-4)


def test_velocity_jump_at_a_join(lshape_plan):
    """The first knot of the second transfer moves: the segment does not start at rest
    and the velocity jumps at the join."""
    task, good = lshape_plan
    plan = copy.deepcopy(good)
    k = [i for i, kind in enumerate(kinds(plan)) if kind == "transfer"][1]
    plan["segments"][k]["velocities"][0][0][2] = 0.05
    report, _ = failures(task, plan)
    join = f"segment {k - 1} -> {k} at {start_time(plan, k):.4f} s"
    assert any(f.startswith(join) and "arm 'left' velocities jump by 0.05 rad/s" in f for f in report.failures), \
        report.failures
    assert any(f.startswith(f"segment {k} (transfer) at {start_time(plan, k):.4f} s") and "starts and ends at rest"
               in f for f in report.failures), report.failures


def test_a_transfer_played_faster_than_the_limits(chair_plan):
    """A transfer of the chair played 1.5 times faster: joint speeds and accelerations
    past the task's scaled limits, and the object past its speed limits."""
    task, good = chair_plan
    plan = copy.deepcopy(good)
    k = kinds(plan).index("transfer")
    seg = plan["segments"][k]
    c = 1.5
    seg["times"] = (np.array(seg["times"]) / c).tolist()
    seg["velocities"] = [(np.array(v) * c).tolist() for v in seg["velocities"]]
    seg["accelerations"] = [(np.array(a) * c * c).tolist() for a in seg["accelerations"]]
    plan["stats"].pop("duration", None)
    report, _ = failures(task, plan)
    where = f"segment {k} (transfer) at "
    for what in ("above its limit", "accelerates at", "the object moves at"):
        assert any(f.startswith(where) and what in f for f in report.failures), (what, report.failures)
    assert not [f for f in report.failures if not f.startswith(where) and "more" not in f], report.failures


def dip(task, plan, k, depth, duration=1.0, knots=50):
    """A transit of the arm of transit k, inserted before it: the hand pushed ``depth``
    along its approach (TCP +z) toward the object and back, rest to rest (positions
    by the planner's differential IK, velocities and accelerations by differences)."""
    seg = plan["segments"][k]
    arm, arms = seg["arm"], task.make_arms()
    q0 = np.array(seg["joints"][arm][0])
    F = arms[arm].fk(q0)
    h = 1e-4

    def q_at(t):
        u = np.clip(t / duration, 0.0, 1.0)
        z = depth * np.sin(np.pi * u) ** 4          # rest to rest: w, w' and w'' vanish at both ends
        r = arms[arm].diff_ik(F @ translation(0, 0, z), q0, max_iterations=50, tolerance_sq=1e-24)
        assert r["status"] == "converged", r
        return np.asarray(r["q"])

    times = np.linspace(0.0, duration, knots + 1)
    Q = np.array([q_at(t) for t in times])
    V = np.array([(q_at(t + h) - q_at(t - h)) / (2 * h) for t in times])
    A = np.array([(q_at(t + h) - 2 * q_at(t) + q_at(t - h)) / h ** 2 for t in times])
    V[[0, -1]] = A[[0, -1]] = 0.0
    new = copy.deepcopy(seg)
    m = len(times)
    new["times"] = times.tolist()
    new["object_poses"] = [seg["object_poses"][0]] * m
    for key, X in (("joints", Q), ("velocities", V), ("accelerations", A)):
        new[key] = [X.tolist() if i == arm else ([seg[key][i][0]] * m if key == "joints" else
                                                  np.zeros((m, len(seg[key][i][0]))).tolist())
                    for i in range(len(task.arms))]
    out = copy.deepcopy(plan)
    out["segments"].insert(k, new)
    out["stats"] = {}
    return out


def test_clearance_violation_in_a_transit(lshape_plan):
    """A transit inserted before the planner's: the released hand pushed along its
    approach toward the object and back, just deep enough (bisection) that one of its
    links comes within the clearance of the object without touching it: clearance
    failures at that transit only, confirmed by the planner's own distance query."""
    task, good = lshape_plan
    first, last = switch_groups(good)[0]
    k = first + kinds(good)[first:last + 1].index("transit")
    arm = good["segments"][k]["arm"]
    lo, hi, found = 0.0, 0.04, None
    for _ in range(14):                     # bisection on the depth: within the clearance, not touching
        depth = 0.5 * (lo + hi)
        plan = dip(task, good, k, depth)
        report, clear = failures(task, plan, r"clearance: .* apart, less than the clearance 3 mm")
        if any("collision" in f for f in report.failures):
            hi = depth
        elif clear:
            found = (depth, report, clear)
            break
        else:
            lo = depth
    assert found, "no depth gives a clearance failure without a collision"
    depth, report, clear = found
    assert report.failures == clear, report.failures
    assert all(f.startswith(f"segment {k} (transit, arm {task.arm_names[arm]!r}) at ") for f in clear), clear
    # the planner's own collision world (FCL) agrees: within the clearance, not touching
    from ikswitch import Plan, _core
    from ikswitch.planner import system_of

    mm = [float(re.search(r"([0-9.]+) mm apart", f).group(1)) for f in clear]
    closest = clear[int(np.argmin(mm))]
    t = float(re.search(r"segment time ([0-9.]+) s", closest).group(1))
    s = Plan.from_dict(plan).segments[k].sample(np.array([t]))
    world = _core.CollisionWorld(task.make_arms(), object_urdf=task.object.urdf,
                                 environment=[(e.urdf, np.array(e.pose)) for e in task.environment],
                                 arm_names=task.arm_names, allowed_pairs=[(a, a) for a in task.arm_names])
    d = world.distance([q[0] for q in s.joints], object_pose=s.object_pose[0],
                       holding=[i != arm for i in range(len(task.arms))],
                       resting_on=system_of(task).support_bodies[0])[0]
    assert 0 < d < 0.003 and d == pytest.approx(1e-3 * min(mm), abs=1e-4), (d, closest)


def test_statics_violation_at_a_release():
    """A chair plan whose IK switch releases both arms in turn: the second release
    needs a grip force of the arm that has just grasped again. Its grasp segment
    made to close with half of that force, the second release is not in static
    equilibrium (and nothing else is wrong)."""
    for seed in range(8):
        task, good = planned("chair", seed)
        report = ikswitch.validate(task, good)
        assert report.ok, str(report)
        releases = [k for k, kind in enumerate(kinds(good)) if kind == "release"]
        needed = dict(zip(releases, report.checks["release_grip_forces"]))
        pairs = [(k0, k1) for k0, k1 in zip(releases, releases[1:])
                 if "transfer" not in kinds(good)[k0:k1] and needed[k1] > 5.0]
        if pairs:
            break
    else:
        pytest.fail("no chair plan in 8 seeds releases two arms at one placement with a grip needed")
    k0, k1 = pairs[0]
    grasp = k0 + kinds(good)[k0:k1].index("grasp")
    plan = copy.deepcopy(good)
    plan["segments"][grasp]["gripper"]["force"] = 0.5 * needed[k1]
    report = ikswitch.validate(task, plan)
    holder = task.arm_names[plan["segments"][grasp]["arm"]]
    assert len(report.failures) == 1, report.failures
    assert re.match(rf"segment {k1} \(release, arm '[a-z]+'\): the object is not in static equilibrium with arm "
                    rf"'[a-z]+' released .*: the grip forces it needs exceed the grip bounds: [0-9.]+ N \(arm "
                    rf"'{holder}', bound {0.5 * needed[k1]:.3g} N\)", report.failures[0]), report.failures


def reversed_segment(seg):
    """The segment played backwards: a release becomes a grasp (closing with
    ``force``) and a grasp a release."""
    out = copy.deepcopy(seg)
    t = np.array(seg["times"])
    out["times"] = (t[-1] - t[::-1]).tolist()
    out["joints"] = [q[::-1] for q in seg["joints"]]
    out["velocities"] = [(-np.array(v)[::-1]).tolist() for v in seg["velocities"]]
    out["accelerations"] = [a[::-1] for a in seg["accelerations"]]
    out["object_poses"] = seg["object_poses"][::-1]
    if seg["kind"] in ("release", "grasp"):
        out["kind"] = "grasp" if seg["kind"] == "release" else "release"
        out["gripper"]["action"] = "close" if seg["kind"] == "release" else "open"
        for key in ("contacts", "equilibrium"):
            out.pop(key, None)
    return out


def still_transfer(seg):
    """A transfer of two knots 0.5 s apart at the first configuration of ``seg``: nothing moves."""
    return {"kind": "transfer", "arm": None, "times": [0.0, 0.5], "object_poses": [seg["object_poses"][0]] * 2,
            "joints": [[q[0]] * 2 for q in seg["joints"]],
            "velocities": [[[0.0] * len(q[0])] * 2 for q in seg["joints"]],
            "accelerations": [[[0.0] * len(q[0])] * 2 for q in seg["joints"]]}


def test_one_ik_switch_too_many():
    """A chair plan with one IK switch fewer than the task allows, one of its
    switches done, undone (played backwards) and done again at its placement, with
    transfers that do not move between them: one IK switch too many, and nothing
    else wrong. The limit counts placements, not the arms switched."""
    for seed in range(8):
        task, good = planned("chair", seed)
        groups = switch_groups(good)
        if len(groups) == task.max_regrasps - 1:
            break
    else:
        pytest.fail(f"no chair plan in 8 seeds with {task.max_regrasps - 1} IK switches")
    first, last = groups[0]
    segs = good["segments"]
    group = segs[first:last + 1]
    back = [reversed_segment(s) for s in group[::-1]]
    grasp_force = next(s["gripper"]["force"] for s in group if s["kind"] == "grasp")
    for s in back:
        if s["kind"] == "grasp":
            s["gripper"]["force"] = grasp_force
    extra = [still_transfer(segs[last + 1])] + back + [still_transfer(segs[first])] + copy.deepcopy(group)
    plan = dict(good, segments=segs[:last + 1] + extra + segs[last + 1:], stats={})
    report = ikswitch.validate(task, plan)
    n = task.max_regrasps + 1
    assert len(report.failures) == 1, report.failures
    assert report.failures[0].startswith(f"the plan has {n} IK switch(es) (segments {first}-{last}, ")
    assert report.failures[0].endswith(f"more than the task's max_regrasps = {task.max_regrasps}")
    assert report.checks["ik_switches"] == n
