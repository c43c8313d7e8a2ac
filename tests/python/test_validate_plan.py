"""The independent plan validator on plans of format version 2 built by hand
(plans_v2.py): a valid plan passes, and each kind of defect injected into it is
caught, with a message naming the segment and the time."""

import copy
import json
import math
import re
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.interpolate import BPoly

import ikswitch
from ikswitch import tasks
from ikswitch.geometry import inverse, pose_residual, translation
from ikswitch.tasks import ObjectSpec
from ikswitch.validate import GRID_STEP, ValidationReport, grasp_half_widths, static_equilibrium, support_contacts
from ikswitch.validate.trajectory import Quintic, grid
from plans_v2 import REST_Z, hold, ik_switch, joint_moves, lshape_plan, plan_dict, transfer

CLEARANCE = 0.001   # m: the L-shape's fingertips are 2 mm above the board while it rests there
TIME = r"at [0-9]+\.[0-9]{4} s \(segment time [0-9]+\.[0-9]{4} s\)"


@pytest.fixture(scope="module")
def lshape():
    task = tasks.load("lshape")
    return task.replace(params={**task.params, "clearance": CLEARANCE})


@pytest.fixture(scope="module")
def arms(lshape):
    return lshape.make_arms()


@pytest.fixture(scope="module")
def built(lshape, arms):
    """Down onto the board, IK switch of the right arm, up 10 cm."""
    return lshape_plan(lshape, arms)


def check(task, plan, *expected, **kw):
    """Validate; the plan must fail, each expected regex found among the failures."""
    report = ikswitch.validate(task, plan, **kw)
    assert isinstance(report, ValidationReport)
    assert not report and report.failures
    for pattern in expected:
        assert any(re.search(pattern, f) for f in report.failures), (pattern, report.failures)
    assert str(report).startswith("INVALID plan")
    return report


def seconds(message):
    """(plan time, segment time) of a failure message."""
    m = re.search(r"at ([0-9.]+) s \(segment time ([0-9.]+) s\)", message)
    return float(m.group(1)), float(m.group(2))


def cut(plan, segments):
    """The plan with other segments (and no recorded duration)."""
    return dict(plan, segments=segments, stats={})


def retime(seg, c):
    """The segment played c times faster: times / c, velocities * c, accelerations * c^2."""
    seg["times"] = (np.array(seg["times"]) / c).tolist()
    seg["velocities"] = [(np.array(v) * c).tolist() for v in seg["velocities"]]
    seg["accelerations"] = [(np.array(a) * c * c).tolist() for a in seg["accelerations"]]


# ---------------------------------------------------------------------------
# The valid plan
# ---------------------------------------------------------------------------

def test_valid_plan(built):
    task, plan = built
    report = ikswitch.validate(task, plan)
    assert report.ok, str(report)
    c = report.checks
    assert (c["segments"], c["transfers"], c["releases"], c["transits"], c["grasps"], c["ik_switches"]) == \
        (5, 2, 1, 1, 1, 1)
    assert c["grid_step"] == GRID_STEP == 0.002
    assert c["grid_samples"] >= c["duration"] / GRID_STEP
    assert c["duration"] == pytest.approx(sum(s["times"][-1] for s in plan["segments"]))
    assert c["max_position_residual"] < 1e-6 and c["max_rotation_residual"] < 1e-6
    assert 0.01 < c["max_joint_speed_ratio"] < 1 and 0.01 < c["max_joint_acceleration_ratio"] < 1
    assert c["clearance"] == CLEARANCE and CLEARANCE < c["min_clearance"] < 0.003    # the fingertips, 2 mm
    assert c["distance_queries"] > 0 and c["collision_samples"] == c["grid_samples"]
    assert c["support_contacts"] == [7]               # the L's bottom: 8 box corners, one shared by both bars
    assert c["required_grip_force"] == pytest.approx(0.0, abs=1e-6)   # it lies flat on the board
    assert c["final_position_error"] == 0.0 and "converted_from_version" not in c
    assert str(report).startswith("valid plan: 5 segment(s): 2 transfer(s), 1 IK switch(es), ")
    assert "checked every 2 ms" in str(report)


def test_input_forms(built, tmp_path):
    task, plan = built
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(plan))
    for form in (plan, f, str(f), {"plan": plan, "global_path": None, "success": True},
                 SimpleNamespace(plan=plan, global_path=None),
                 SimpleNamespace(segments=plan["segments"], to_dict=lambda: plan)):      # a Plan object
        assert ikswitch.validate(task, form), form
    assert ikswitch.validate(task, dict(plan, task="")).checks["task_name"] == "not recorded"
    with pytest.raises(TypeError, match="expected a result with .global_path or .plan"):
        ikswitch.validate(task, 42)
    with pytest.raises(ValueError, match="grid_step must be a positive number"):
        ikswitch.validate(task, plan, grid_step=0)
    import ikswitch.validate as v                       # the package, callable
    assert v(task, plan) and v.validate(task, plan)


def test_cli_validates_a_plan_file(built, tmp_path, capsys):
    from ikswitch.cli import main

    task, plan = built
    task.save(tmp_path / "task.yaml")
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    assert main(["validate", str(tmp_path / "task.yaml"), str(tmp_path / "plan.json")]) == 0
    assert capsys.readouterr().out.startswith("valid plan: 5 segment(s)")
    assert main(["validate", "lshape", str(tmp_path / "plan.json")]) == 1     # the built-in goal is elsewhere
    assert "from the task's goal_pose" in capsys.readouterr().out


def test_quintic_is_scipys_hermite_interpolant(rng):
    """The trajectory between points: the quintic matching position, velocity and
    acceleration at both ends, as scipy builds it (BPoly.from_derivatives)."""
    m, n = 25, 6
    t = np.cumsum(np.concatenate([[0.0], rng.uniform(0.005, 0.3, m - 1)]))
    P, V, A = rng.normal(size=(3, m, n))
    ts = grid(t, 0.002)
    assert ts[0] == 0.0 and ts[-1] == t[-1] and np.all(np.diff(ts) > 0) and np.all(np.diff(ts) <= 0.002 + 1e-12)
    assert all(np.min(np.abs(ts - x)) < 1e-9 for x in t)               # every point is a sample
    q, v, a = Quintic(t, P, V, A)(ts)
    ref = BPoly.from_derivatives(t, np.stack([P, V, A], axis=1))
    np.testing.assert_allclose(q, ref(ts), atol=1e-10)
    np.testing.assert_allclose(v, ref(ts, 1), atol=1e-8)
    np.testing.assert_allclose(a, ref(ts, 2), rtol=1e-8, atol=1e-6)


def test_version_1_plans_are_read_through_a_conversion(built):
    """A v1 plan (waypoints with times; joints linear between them; releases and
    regrasps of one waypoint) of the same motion: each waypoint interval is timed
    rest to rest within the limits."""
    task, plan = built
    segs = []
    for s in plan["segments"]:
        one = s["kind"] in ("release", "grasp")
        keep = slice(0, 1) if one else slice(None)
        segs.append({"kind": "regrasp" if s["kind"] == "grasp" else s["kind"], "arm": s["arm"],
                     "times": [0.0] if one else s["times"], "object_poses": s["object_poses"][keep],
                     "joints": [q[keep] for q in s["joints"]]})
    v1 = {"format": "ikswitch-plan", "version": 1, "task": task.name, "segments": segs}
    report = ikswitch.validate(task, v1)
    assert report, str(report)
    assert report.checks["converted_from_version"] == 1 and report.checks["ik_switches"] == 1
    # as fast as allowed (the peak, between samples of the grid, sampled to within 1e-4)
    assert report.checks["max_joint_acceleration_ratio"] == pytest.approx(1.0, abs=1e-4)


# ---------------------------------------------------------------------------
# Defects, one at a time
# ---------------------------------------------------------------------------

def test_grasp_drift_between_points(built, arms):
    """The right arm's velocities at one point of the descent changed: the points
    still hold the grasp, the quintic between them drifts off it."""
    task, plan = built
    bad = copy.deepcopy(plan)
    seg = bad["segments"][0]
    j = 50
    seg["velocities"][1][j][1] += 0.05                    # joint2 of the right arm, rad/s
    report = check(task, bad, r"^segment 0 \(transfer\) " + TIME + r": arm 'right' does not hold its grasp: fk\(q\) is "
                              r"0\.000[0-9]+ m and [0-9.e-]+ rad from the object pose arm 'left' implies")
    t, local = seconds(report.failures[0])
    times = seg["times"]
    assert times[j - 1] < local < times[j + 1] and min(abs(local - x) for x in times) > 0.002
    # the points themselves hold (the planner's own kinematics, an independent check)
    for k in range(len(times)):
        T = arms[0].fk(np.array(seg["joints"][0][k])) @ inverse(task.grasps[0])
        assert pose_residual(arms[1].fk(np.array(seg["joints"][1][k])), T @ task.grasps[1])[0] < 1e-6
    assert all(f.startswith("segment 0 (transfer)") for f in report.failures)


def test_velocity_jump_at_a_join(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad["segments"][0]["velocities"][1][-1][1] = 0.2      # the descent ends moving
    check(task, bad, r"^segment 0 \(transfer\) " + TIME + r": arm 'right' joint 'joint2' velocity 0.2 rad/s; every "
                     r"segment starts and ends at rest \(tolerance 1e-06\)$",
          r"^segment 0 -> 1 at 2\.0000 s: arm 'right' velocities jump by 0.2 rad/s from the end of segment 0 to the "
          r"start of segment 1 \(tolerance 1e-06\)$")


def test_acceleration_over_the_limit(built):
    """The descent played faster: its accelerations grow with the square of the
    factor, its speeds linearly; chosen so that only the accelerations exceed."""
    task, plan = built
    c0 = ikswitch.validate(task, cut(plan, plan["segments"][:1])).checks
    va, aa = c0["max_joint_speed_ratio"], c0["max_joint_acceleration_ratio"]
    c = 1.2 / math.sqrt(aa)                               # accelerations at 1.44 x their limit
    assert c * va < 1
    bad = copy.deepcopy(plan)
    retime(bad["segments"][0], c)
    report = check(task, bad, r"^segment 0 \(transfer\) " + TIME + r": arm '(left|right)' joint 'joint[1-6]' "
                              r"accelerates at [0-9.]+ rad/s\^2 is above its limit [0-9.]+ rad/s\^2")
    assert not any("rad/s is above its limit" in f for f in report.failures)
    assert report.checks["max_joint_acceleration_ratio"] == pytest.approx(c * c * aa, rel=1e-5)   # peaks on the grid
    assert report.checks["max_joint_speed_ratio"] == pytest.approx(max(c * va, c0["max_joint_speed_ratio"]), rel=0.1)


def test_object_speed_over_the_limit(built):
    """The descent (the object 0.142 m straight down, rest to rest in 2 s, peak speed
    15/8 d / T) played 2.5 times faster: 0.33 m/s, above the default limit 0.25 m/s."""
    task, plan = built
    seg = plan["segments"][0]
    d = seg["object_poses"][0][2][3] - seg["object_poses"][-1][2][3]
    report = ikswitch.validate(task, plan)
    assert report.checks["max_object_speed"] == pytest.approx(1.875 * d / 2.0, rel=1e-4)
    bad = copy.deepcopy(plan)
    retime(bad["segments"][0], 2.5)
    report = check(task, bad, r"^segment 0 \(transfer\) " + TIME + r": the object moves at 0.33[0-9]* m/s, above the "
                              r"task's object_speed_limit 0.25 m/s \(from [0-9.]+ s to [0-9.]+ s\)$")
    assert report.checks["max_object_speed"] == pytest.approx(1.875 * d * 2.5 / 2.0, rel=1e-4)
    assert report.checks["max_object_angular_speed"] < 1e-3
    slow = task.replace(params={**task.params, "object_speed_limit": 0.5})
    assert not any("object moves" in f for f in ikswitch.validate(slow, bad).failures)
    # a point 3 microseconds, or 1.5 nanoseconds (not merged with the grid sample, within
    # 1e-6 steps of it: a ur5_trio plan's knot), after a grid sample (the same trajectory,
    # one more knot): the speed is not taken across that tiny interval, where
    # single-precision kinematics would make it up
    left = task.make_arms()[0]
    for after in (3e-6, 1.5e-9):
        more = copy.deepcopy(plan)
        seg = more["segments"][0]
        t = np.array(seg["times"])
        j = int(np.searchsorted(t, 0.5 + after))
        for key, n in (("joints", 0), ("velocities", 1), ("accelerations", 2)):
            for i in range(2):
                q = Quintic(t, *(np.array(plan["segments"][0][k][i]) for k in ("joints", "velocities",
                                                                                "accelerations")))
                seg[key][i].insert(j, q([0.5 + after])[n][0].tolist())
        T = left.fk(np.array(seg["joints"][0][j])) @ inverse(task.grasps[0])
        seg["object_poses"].insert(j, T.tolist())
        seg["times"].insert(j, 0.5 + after)
        more["stats"] = {}
        report = ikswitch.validate(task, more)
        assert report, (after, str(report))
        assert report.checks["max_object_speed"] == pytest.approx(1.875 * d / 2.0, rel=1e-4), after


def test_velocity_over_the_limit(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    c0 = ikswitch.validate(task, cut(plan, plan["segments"][2:3]), max_listed=0).checks
    retime(bad["segments"][2], 1.5 / c0["max_joint_speed_ratio"])          # the transit at 150 % of a speed limit
    report = check(task, bad, r"^segment 2 \(transit, arm 'right'\) " + TIME + r": arm 'right' joint 'joint[1-6]' "
                              r"moves at [0-9.]+ rad/s is above its limit [0-9.]+ rad/s")
    assert report.checks["max_joint_speed_ratio"] == pytest.approx(1.5, rel=1e-3)


def _slide(task, arms, plan, shift):
    """The transit of the right arm replaced by a slide of its hand `shift` m along
    TCP +y (towards the bar, its -y finger first) and back."""
    seg = plan["segments"][2]
    qs = [np.array(q[0]) for q in seg["joints"]]
    T = np.array(seg["object_poses"][0])
    a = arms[1]
    side = a.diff_ik(a.fk(qs[1]) @ translation(0, shift, 0), qs[1], max_iterations=50, tolerance_sq=1e-24)["q"]
    bad = copy.deepcopy(plan)
    bad["segments"][2] = joint_moves(qs, 1, [side, qs[1]], T, [1.0, 1.0], knots=20)
    return bad


def test_clearance_violation(lshape, built, arms):
    """The released hand slides towards the bar: its finger's inner face, 22.5 mm
    from the bar when the hand is at its grasp, comes within 0.5 mm of it."""
    task, plan = built
    report = check(task, _slide(task, arms, plan, 0.022),
                   r"^segment 2 \(transit, arm 'right'\) " + TIME + r": clearance: right/right_finger - object "
                   r"\(arm-object\) 0.5[0-9]* mm apart, less than the clearance 1 mm$")
    assert all("right_finger - object" in f for f in report.failures)
    _, local = seconds(report.failures[0])
    assert local == pytest.approx(1.0, abs=0.01)                          # the end of the slide
    assert report.checks["min_clearance"] == pytest.approx(0.0005, abs=2e-5)


def test_clearance_of_a_transfer_from_its_support(lshape, arms):
    """A transfer that dips to 0.5 mm above the board and rises again: the
    clearance is waived only for the lift from a placement (or the start) and the
    descent to one (or the goal), so a dip away from a placement is a violation,
    in one transfer or split into two at the dip."""
    T0 = np.asarray(lshape.start_pose)
    qs = [np.asarray(q) for q in lshape.start_q]
    dip = (REST_Z + 0.0005) - T0[2, 3]
    a, qs, T = transfer(lshape, arms, qs, T0, [0, 0, dip], 2.0)
    b, qs, T = transfer(lshape, arms, qs, T, [0, 0, -dip], 1.5)
    task = lshape.replace(goal_pose=T)
    report = check(task, plan_dict(task, arms, [a, b]),
                   r"^segment 0 \(transfer\) at 2\.0000 s \(segment time 2\.0000 s\): the object comes within 0.5 mm "
                   r"of support 'board' away from a placement, less than the clearance 1 mm$",
                   r"^segment 1 \(transfer\) at 2\.0000 s \(segment time 0\.0000 s\): the object comes within 0.5 mm")
    assert len(report.failures) == 2, report.failures
    one = {"kind": "transfer", "arm": None, "times": a["times"] + [2.0 + t for t in b["times"][1:]],
           "object_poses": a["object_poses"] + b["object_poses"][1:]}
    for key in ("joints", "velocities", "accelerations"):
        one[key] = [x + y[1:] for x, y in zip(a[key], b[key])]
    report = check(task, plan_dict(task, arms, [one]), r"^segment 0 \(transfer\) at 2\.0000 s .*: the object comes "
                                                       r"within 0.5 mm of support 'board' away from a placement")
    assert len(report.failures) == 1, report.failures
    # with the dip a placement (a release and grasp of the right arm there), it is the descent and the lift
    T1 = np.array(a["object_poses"][-1])
    switch = ik_switch(task, arms, qs_of(a), T1, 1)
    report = ikswitch.validate(task, plan_dict(task, arms, [a] + switch + [b]))
    assert not any("comes within" in f for f in report.failures), report.failures


def test_collision(built, arms):
    """The released hand slides 25 mm towards the bar: its finger goes 2.5 mm into it."""
    task, plan = built
    report = check(task, _slide(task, arms, plan, 0.025),
                   r"^segment 2 \(transit, arm 'right'\) " + TIME + r": collision: right/right_finger - object "
                   r"\(arm-object\), penetration 2.5[0-9]* mm$")
    assert all("right_finger - object" in f for f in report.failures)


def test_object_sinking_into_the_support(lshape, arms):
    task, plan = lshape_plan(lshape, arms, rest_z=REST_Z - 0.001)
    report = check(task, plan, r"^segment 1 \(release, arm 'right'\) " + TIME + r": the object sinks 0.001 m into "
                               r"support 'board' \(tolerance 0.0001 m\)$",
                   r"^segment 0 \(transfer\) " + TIME + r": the object sinks 0.001 m into support 'board'")
    assert report.checks["support_contacts"] == [0]        # no corner within 1e-4 m of the plane


def _mid_air(lshape, arms, com=None):
    """Down 5 cm from the start, IK switch of the left arm in mid-air (9 cm above the
    board), back up."""
    task = lshape if com is None else lshape.replace(object=ObjectSpec(lshape.object.urdf, com=com))
    T, qs = np.asarray(task.start_pose), [np.asarray(q) for q in task.start_q]
    a, qs, T = transfer(task, arms, qs, T, [0, 0, -0.05], 1.0)
    switch = ik_switch(task, arms, qs, T, 0)
    b, qs, T = transfer(task, arms, qs, T, [0, 0, 0.05], 1.0)
    task = task.replace(goal_pose=T)
    return task, plan_dict(task, arms, [a] + switch + [b])


def test_statics_grip_force(lshape, arms):
    """The right hand alone holds the L in mid-air by friction, its centre of mass
    moved to that hand's TCP (no moment about it): both pads, their normals
    horizontal, carry the weight along TCP z, an edge of the friction pyramids,
    so the least grip force is m g / (2 mu) exactly."""
    com = np.asarray(lshape.grasps[1])[:3, 3]
    task, plan = _mid_air(lshape, arms, com=com)
    tcp = task.start_pose @ task.grasps[1]
    assert abs(tcp[2, 1]) < 1e-12 and tcp[2, 2] == pytest.approx(-1.0)      # TCP y horizontal, z down
    mu = task.params.get("finger_friction", 0.5)
    need = task.object.mass * 9.81 / (2 * mu)
    report = ikswitch.validate(task, plan)
    assert report, str(report)
    assert report.checks["support_contacts"] == [0]
    assert report.checks["required_grip_force"] == pytest.approx(need, rel=1e-6)
    weak = task.replace(params={**task.params, "max_grip_force": 0.9 * need})
    gentle = copy.deepcopy(plan)
    gentle["segments"][3]["gripper"]["force"] = 0.9 * need
    check(weak, gentle, r"^segment 1 \(release, arm 'left'\): the object is not in static equilibrium with arm 'left' "
                        r"released \(0 support contact\(s\), 1 holding arm\(s\)\): the grip forces it needs exceed the "
                        rf"grip bounds: {need:.3g} N \(arm 'right', bound {0.9 * need:.3g} N\)$")
    slippery = task.replace(params={**task.params, "finger_friction": mu / 2})
    assert ikswitch.validate(slippery, plan).checks["required_grip_force"] == pytest.approx(2 * need, rel=1e-6)


def test_statics_grip_force_of_the_last_grasp(lshape, arms):
    """Both arms switch on the board, the right one first, the centre of mass moved
    out beyond the bars (the hand that holds must hold a moment): when the left
    one lets go, the right one holds with the force it closed with."""
    far = lshape.replace(object=ObjectSpec(lshape.object.urdf, com=[0.3, 0.0, 0.0]))
    task, plan = lshape_plan(far, arms, released=(1, 0))
    report = ikswitch.validate(task, plan)
    assert report, str(report)
    need = report.checks["release_grip_forces"][1]        # the right hand holding
    assert 1.0 < need < 60.0
    gentle = copy.deepcopy(plan)
    gentle["segments"][3]["gripper"]["force"] = 0.5 * need
    check(task, gentle, r"^segment 4 \(release, arm 'left'\): the object is not in static equilibrium with arm 'left' "
                        r"released \(7 support contact\(s\), 1 holding arm\(s\)\): the grip forces it needs exceed the "
                        rf"grip bounds: [0-9.]+ N \(arm 'right', bound {0.5 * need:.3g} N\)$")


def qs_of(seg):
    return [np.array(q[-1]) for q in seg["joints"]]


def test_statics_centre_of_mass(lshape, arms):
    """The L resting flat on the board, its centre of mass moved 1 m out beyond the
    bars: the left hand alone must hold that moment; with a small grip bound it
    cannot, nor without one once the mass grows."""
    task, plan = lshape_plan(lshape, arms)
    assert ikswitch.validate(task, plan)
    far = task.replace(object=ObjectSpec(task.object.urdf, com=[1.0, 0.0, 0.0]))
    gentle = copy.deepcopy(plan)
    gentle["segments"][3]["gripper"]["force"] = 5.0
    report = check(far.replace(params={**far.params, "max_grip_force": 5.0}), gentle,
                   r"^segment 1 \(release, arm 'right'\): the object is not in static equilibrium with arm 'right' "
                   r"released \(7 support contact\(s\), 1 holding arm\(s\)\): the grip forces it needs exceed")
    assert len(report.failures) == 1
    heavy = task.replace(object=ObjectSpec(task.object.urdf, mass=500.0, com=[1.0, 0.0, 0.0]))
    check(heavy, plan, r"^segment 1 \(release, arm 'right'\): the object is not in static equilibrium")


def test_recorded_infeasible_equilibrium(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad["segments"][1]["equilibrium"] = {"feasible": False, "reason": "made up"}
    report = check(task, bad, r"^segment 1 \(release, arm 'right'\): the plan records an infeasible static "
                              r"equilibrium \(made up\)$")
    assert len(report.failures) == 1


def test_one_ik_switch_too_many(lshape, arms):
    """The IK-switch limit counts IK switches (placements), not grasp segments:
    both arms switching at one placement is one; two placements are two."""
    task, both = lshape_plan(lshape.replace(max_regrasps=1), arms, released=(1, 0))
    report = ikswitch.validate(task, both)
    assert report, str(report)
    assert report.checks["ik_switches"] == 1 and report.checks["grasps"] == 2
    task, twice = lshape_plan(lshape.replace(max_regrasps=1), arms, placements=2)
    report = check(task, twice, r"^the plan has 2 IK switch\(es\) \(segments 1-3, 6-8\), more than the task's "
                                r"max_regrasps = 1$")
    assert len(report.failures) == 1
    assert ikswitch.validate(task.replace(max_regrasps=2), twice)


def test_discontinuity_at_a_join(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad["segments"][3]["joints"][1] = (np.array(bad["segments"][3]["joints"][1]) + [0, 0, 1e-3, 0, 0, 0]).tolist()
    check(task, bad, r"^segment 2 -> 3 at [0-9.]+ s: arm 'right' joints jump by 0.001 rad from the end of segment 2 to "
                     r"the start of segment 3 \(tolerance 1e-06\)$",
          r"^segment 3 -> 4 at [0-9.]+ s: arm 'right' joints jump by 0.001 rad",
          r"^segment 3 \(grasp, arm 'right'\) " + TIME + r": arm 'right' does not grasp at its grasp: ")
    bad = copy.deepcopy(plan)
    bad["segments"][4]["object_poses"] = [(translation(0, 0, 1e-3) @ np.array(T)).tolist()
                                          for T in bad["segments"][4]["object_poses"]]
    check(task, bad, r"^segment 3 -> 4 at [0-9.]+ s: the object pose jumps by 0.001 m and 0 rad from the end of "
                     r"segment 3 to the start of segment 4")


def test_joint_limit(built, arms):
    """The transit passes through a configuration 0.05 rad beyond joint5's upper limit."""
    task, plan = built
    seg = plan["segments"][2]
    qs = [np.array(q[0]) for q in seg["joints"]]
    beyond = qs[1].copy()
    beyond[4] = arms[1].upper[4] + 0.05
    bad = copy.deepcopy(plan)
    bad["segments"][2] = joint_moves(qs, 1, [beyond, qs[1]], np.array(seg["object_poses"][0]), [2.0, 2.0])
    report = check(task, bad, r"^segment 2 \(transit, arm 'right'\) " + TIME + r": arm 'right' joint 'joint5' = "
                              r"1.70806 rad is outside its limits \[-1.65806, 1.65806\] \(from [0-9.]+ s to "
                              r"[0-9.]+ s\)$")
    _, local = seconds(next(f for f in report.failures if "joint5" in f))
    assert local == pytest.approx(2.0, abs=1e-9)                          # the worst sample: the point beyond


def test_arms_that_must_stay_still(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    seg = bad["segments"][2]
    q = np.array(seg["joints"][0])
    q[5:8, 0] += 1e-3                                     # the left arm, holding, twitches during the transit
    seg["joints"][0] = q.tolist()
    report = check(task, bad, r"^segment 2 \(transit, arm 'right'\) " + TIME + r": arm 'left' moves during the "
                              r"transit of arm 'right' \(0.001 rad from the segment's first configuration; tolerance "
                              r"1e-09\)$")
    assert seconds(report.failures[0])[1] == pytest.approx(bad["segments"][2]["times"][5], abs=1e-9)
    bad = copy.deepcopy(plan)
    seg = bad["segments"][2]
    seg["object_poses"] = [seg["object_poses"][0]] + [(translation(0.001, 0, 0) @ np.array(T)).tolist()
                                                      for T in seg["object_poses"][1:]]
    check(task, bad, r"^segment 2 \(transit, arm 'right'\) " + TIME + r": the object moves while it rests \(0.001 m")


def test_gripper(built):
    task, plan = built
    bad = copy.deepcopy(plan)
    bad["segments"][1]["gripper"]["action"] = "close"
    bad["segments"][3]["gripper"]["force"] = 500.0
    bad["segments"][3]["times"][-1] = 1.0
    check(task, bad, r"^segment 1 \(release, arm 'right'\): gripper action 'close', a release is 'open'$",
          r"^segment 3 \(grasp, arm 'right'\): grip force 500 N is outside \(0, max_grip_force = 100 N\]$",
          r"^segment 3 \(grasp, arm 'right'\): the segment lasts 1 s, not the gripper's duration \+ settle = 0.6 s$")


def test_sequence(built):
    task, plan = built
    s = plan["segments"]
    report = check(task, cut(plan, [s[0], s[1], s[3], s[4]]),
                   r"^segment 2 \(grasp, arm 'right'\): no transit of arm 'right' since its release in segment 1 ")
    assert len(report.failures) == 1
    check(task, cut(plan, [s[0], s[1], s[2], s[4]]),
          r"^segment 3 \(transfer\): arm 'right' is released \(segment 1\) and has not grasped again; a transfer "
          r"needs every arm holding$")
    check(task, cut(plan, [s[0], s[2], s[3], s[4]]),
          r"^segment 1 \(transit, arm 'right'\): arm 'right' moves alone without having been released",
          r"^segment 2 \(grasp, arm 'right'\): arm 'right' grasps without having been released")
    check(task, cut(plan, [s[0], s[1], s[2]]), r"^the plan ends with arm 'right' released \(segment 1\)$")


def test_start_goal_and_task(built, lshape):
    task, plan = built
    check(lshape, plan, r"^segment 4 \(transfer\) at [0-9.]+ s \(final\): the object pose is 0.6[0-9]+ m and 0 rad "
                        r"from the task's goal_pose \(tolerance 0.0001\)$")
    check(task, cut(plan, plan["segments"][1:]),
          r"^segment 0 \(release, arm 'right'\) at 0 s: the object pose is 0.142 m and 0 rad from the task's "
          r"start_pose \(tolerance 0.0001\)$",
          r"^segment 0 \(release, arm 'right'\) at 0 s: arm 'left' joints are [0-9.]+ rad from the task's start_q")
    report = check(task, dict(plan, task="chair"), r"^plan is for task 'chair', not 'lshape'$")
    assert len(report.failures) == 1


def test_structure(built, tmp_path):
    task, plan = built

    def malformed(change, pattern):
        d = copy.deepcopy(plan)
        change(d)
        check(task, d, "^malformed plan: " + pattern)

    malformed(lambda d: d["segments"][0].pop("velocities"), r"segment 0: key 'velocities' is missing$")
    malformed(lambda d: d["segments"][0]["joints"][1].pop(), r"segment 0\.joints\[1\] must have shape \(101, m\)")
    malformed(lambda d: d.update(format="ikswitch-path"), r"'format' is 'ikswitch-path', expected 'ikswitch-plan'")
    malformed(lambda d: d.update(version=3), r"plan format version 3 is not supported")
    malformed(lambda d: d["segments"][2].update(kind="walk"), r"segment 2: kind must be one of transfer, release, "
                                                              r"transit, grasp, got 'walk'$")
    malformed(lambda d: d["segments"][1].update(times=[0.0], joints=[q[:1] for q in d["segments"][1]["joints"]]),
              r"segment 1: ")
    # only the keys the format defines for the segment's kind (a misspelt one would go unread)
    malformed(lambda d: d["segments"][2].update(colour="red"), r"segment 2: unknown key 'colour' \(a segment has ")
    malformed(lambda d: d["segments"][0].update(gripper=d["segments"][1]["gripper"]),
              r"segment 0 \(transfer\): only a release or a grasp has 'gripper'$")
    malformed(lambda d: d["segments"][3].update(contacts=[{"point": [0, 0, 0], "normal": [0, 0, 1], "friction": 0.4}]),
              r"segment 3 \(grasp\): only a release has 'contacts'$")
    malformed(lambda d: d["segments"][1].update(contacts=[{"point": [0, 0, 0], "friction": 0.4}]),
              r"segment 1\.contacts\[0\]: key 'normal' is missing$")
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(plan)[:1000])
    check(task, f, r"^malformed plan: .*plan.json' is not valid JSON: ")
    bad = copy.deepcopy(plan)
    bad["segments"][0]["times"][3] = bad["segments"][0]["times"][2]
    check(task, bad, r"^segment 0 \(transfer\) points 2->3: times must increase strictly")
    bad = copy.deepcopy(plan)
    bad["segments"][0]["joints"][0][4][2] = float("nan")
    check(task, bad, r"^segment 0 \(transfer\) point 4: arm 'left' joints hold NaN or infinite values$")
    bad = copy.deepcopy(plan)
    bad["arms"][1]["joint_names"] = ["a", "b", "c", "d", "e", "f"]
    check(task, bad, r"^the plan's arm 'right' has joints \['a', ")
    check(task, dict(plan, stats={"duration": 1.0}), r"^the plan's stats give a duration of 1 s, its segments last "
                                                     r"7.2 s$")


# ---------------------------------------------------------------------------
# The statics helpers
# ---------------------------------------------------------------------------

def test_support_contacts_and_grasp_widths(lshape):
    T = translation(0, 0, REST_Z - lshape.start_pose[2, 3]) @ lshape.start_pose
    c = support_contacts(lshape, T)
    assert len(c) == 7
    for x in c:
        assert abs(x["point"][2]) < 1e-12 and x["normal"].tolist() == [0, 0, 1] and x["friction"] == 0.4
    assert support_contacts(lshape, lshape.start_pose) == []
    assert grasp_half_widths(lshape) == [pytest.approx((0.02, 0.02))] * 2    # across bar B, across bar A
    r = static_equilibrium(lshape, T, holding=[])
    assert r["feasible"] and len(r["support_forces"]) == 7
    total = np.sum(r["support_forces"], axis=0)
    np.testing.assert_allclose(total, [0, 0, lshape.object.mass * 9.81], atol=1e-6)
    r = static_equilibrium(lshape, lshape.start_pose, holding=[])
    assert not r["feasible"] and r["reason"] == "no support contact and no holding arm: nothing balances gravity"


def test_threads_share_the_scene(built):
    """validate() from several threads at once: each holds the task's PyBullet scene
    in turn, and all agree."""
    from concurrent.futures import ThreadPoolExecutor

    task, plan = built
    with ThreadPoolExecutor(3) as pool:
        reports = list(pool.map(lambda _: ikswitch.validate(task, plan), range(3)))
    assert all(r.ok for r in reports)
    assert len({(r.checks["distance_queries"], r.checks["max_position_residual"]) for r in reports}) == 1
