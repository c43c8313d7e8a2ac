"""Execution of plans in PyBullet (ikswitch.sim): the exported trajectory played as
it is and the tracking error, compliance against position control, releases on
the support, a grasp that holds what the planner's grasp model holds (and slips
or drops what it does not), the sensor model and bad input.

Plans are made here with a fixed seed (the L-shape plans in tens of
milliseconds); every expectation is checked against quantities computed in
the test (plan poses, the object's weight, the recorded wrenches, the statics
of the planner's grasp model)."""

import json
import math

import numpy as np
import pytest

from ikswitch import Plan, tasks
from ikswitch.cli import main
from ikswitch.geometry import pose_residual
from ikswitch.planner import plan
from ikswitch.sim import ComplianceGains, ExecutionConfig, ModelError, damped_inverse, execute, load_plan

pytest.importorskip("pybullet")

ERROR = ModelError.from_magnitudes(3.0, 1.0)      # the follower's base 3 mm off, the object 1 deg in its hand
BASE_ERROR = ModelError.from_magnitudes(3.0, 0.0)  # the follower's base 3 mm off

@pytest.fixture(scope="module")
def lshape():
    return tasks.load("lshape")


@pytest.fixture(scope="module")
def lshape_result(lshape):
    r = plan(lshape, seed=1, timeout=20)
    assert r.success, r.status
    assert r.plan.num_switches >= 1          # the plan has a release on the support
    return r


@pytest.fixture(scope="module")
def lshape_plan(lshape_result):
    return lshape_result.plan


@pytest.fixture(scope="module")
def exact_run(lshape, lshape_plan):
    return execute(lshape, lshape_plan, compliance=True)


@pytest.fixture(scope="module")
def error_runs(lshape, lshape_plan):
    return (execute(lshape, lshape_plan, compliance=True, model_error=BASE_ERROR),
            execute(lshape, lshape_plan, compliance=False, model_error=BASE_ERROR))


@pytest.fixture(scope="module")
def rotation_runs(lshape, lshape_plan):
    return (execute(lshape, lshape_plan, compliance=True, model_error=ERROR),
            execute(lshape, lshape_plan, compliance=False, model_error=ERROR))


def test_plan_executes_to_the_goal(exact_run, lshape_plan, lshape):
    r = exact_run
    assert r.success, r.reason
    assert not r.dropped and not r.slid
    # The recorded object error against the plan stays small all along, and at the end.
    assert r.max_object_error < 0.003
    assert r.final_object_error < 0.003
    assert r.final_object_rotation_error < math.radians(1.0)
    # The plan's goal is the task's goal.
    assert pose_residual(lshape_plan.final.object_pose, lshape.goal_pose)[0] < 1e-3


def test_sensors_carry_the_object_weight(exact_run, lshape):
    """While both hands hold the object still, clear of the support, the two
    tool-compensated sensor forces add up to the object's weight (at the start,
    once the follower's hand has closed, and at the goal), read as a wrist sensor
    is, averaged over the stretch's last 50 ms (PyBullet's finger contacts chatter
    by up to 0.2 N from one 4 ms step to the next while nothing moves)."""
    r = exact_run
    held = r.closed & (r.support_force == 0)
    weight = lshape.object.mass * 9.81
    start = np.flatnonzero(held & (r.segments == -1))
    goal = np.flatnonzero(held & (r.plan_times >= r.plan_times[-1]))
    assert len(start) and len(goal)
    for stretch in (start, goal):
        window = stretch[r.times[stretch] >= r.times[stretch[-1]] - 0.05]
        assert len(window) >= 5
        t = (r.wrenches[window, 0, :3] + r.wrenches[window, 1, :3]).mean(axis=0)
        assert np.abs(t - [0, 0, weight]).max() < 0.03 * weight, (r.times[window[-1]], t, weight)
    # The internal force is what a hand applies beyond its share of the two hands' sum, the
    # least-norm split (moments over the pads' 1 cm lever; numpy's SVD pseudo-inverse of the
    # scaled grasp matrix here). The two hands' excesses are opposite: half their difference
    # minus half the difference of their shares, which is zero when the hands stand
    # symmetrically about the centre of mass.
    com = np.asarray(lshape.object.com, dtype=float)
    for j in np.flatnonzero(r.closed)[::25]:
        c = (r.object_poses[j] @ np.append(com, 1.0))[:3]
        blocks = []
        for i in range(2):
            x = r.tcp_positions[j, i] - c
            B = np.eye(6)
            B[3:, :3] = [[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]]     # moment of f about c
            B[:, 3:] *= 0.01                                                       # unknowns tau / 1 cm
            blocks.append(B)
        shares = (np.linalg.pinv(np.hstack(blocks)) @ r.wrenches[j].sum(axis=0)).reshape(2, 6)[:, :3]
        d = (r.wrenches[j, 0, :3] - r.wrenches[j, 1, :3]) / 2 - (shares[0] - shares[1]) / 2
        assert np.linalg.norm(d) == pytest.approx(r.internal_force[j], rel=1e-6, abs=1e-9)
        assert np.allclose(r.internal_force_per_arm[j], np.linalg.norm(d), rtol=1e-6, atol=1e-9)


def lshape_plan_weight(r):
    return tasks.load(r.task).object.mass * 9.81


def test_release_leaves_the_object_resting_on_the_support(exact_run, lshape_plan):
    r = exact_run
    kinds = [s.kind for s in lshape_plan.segments]
    k = kinds.index("release")
    released = np.isin(r.segments, [k, k + 1, k + 2])         # release, transit, regrasp
    assert released.any()
    # The support carries part of the weight while one hand holds it ...
    assert np.median(r.support_force[released & ~r.closed]) > 0.5
    # ... and the object stays where it was put down.
    assert r.release_motions and max(r.release_motions) < 0.002
    start = np.flatnonzero(released)[0]
    obj_err = r.object_error[released]
    assert np.max(np.abs(obj_err - r.object_error[start])) < 0.002
    # At the end of the release (every arm still) the support and the holding hand carry
    # the object's weight between them, and the released hand's sensor reads (about)
    # nothing: the tool's weight is removed.
    a = lshape_plan.segments[k].arm
    j = np.flatnonzero(r.segments == k)[-1]
    assert not r.closed[j]
    weight = lshape_plan_weight(r)
    assert r.support_force[j] + r.wrenches[j, 1 - a, 2] == pytest.approx(weight, rel=0.03)
    assert np.abs(r.wrenches[j, a, :3]).max() < 0.2


def test_compliance_lowers_the_internal_force(error_runs):
    comp, pos = error_runs
    # Position control with the follower's base 3 mm off squeezes the chair-less chain all
    # along the plan (about 1e4 N/m of chain stiffness) ...
    assert pos.rms_internal_force > 10.0
    # ... and compliance keeps it small: well below half, peak and RMS, on the same plan and error.
    assert comp.peak_internal_force < 0.5 * pos.peak_internal_force
    assert comp.rms_internal_force < 0.35 * pos.rms_internal_force
    assert comp.success, comp.reason
    assert not comp.dropped
    m = comp.metrics_dict()
    assert m["peak_internal_force_n"] == pytest.approx(float(np.nanmax(comp.internal_force[comp.closed])))
    json.dumps(m)                              # plain numbers, JSON-ready


def test_compliance_keeps_a_rotated_grasp_from_slipping(rotation_runs):
    """The object 1 deg off in the follower's hand (and its base 3 mm off): a stiff chain
    turns that into more torque about the closing axis than the grip holds (4 contact
    points at +-10 mm, mu F / 2 = 25 N each: about 1 N m), so under position control the
    grasp slips in the hand; compliance relieves the torque and the grasp holds."""
    comp, pos = rotation_runs
    assert pos.max_grasp_slip > 1e-3
    assert comp.max_grasp_slip < 1e-4
    assert comp.success, comp.reason
    assert comp.peak_internal_torque < pos.peak_internal_torque


def test_the_exported_trajectory_is_executed_as_it_is(exact_run, lshape_plan, lshape):
    """The servos follow the exported trajectory itself: the recorded joint tracking error
    is measured against it (a few hundredths of a degree when nothing else disturbs the
    arms) and the recorded plan times run through the whole plan; the object's error
    against the plan's object poses stays small."""
    r = exact_run
    playing = r.segments >= 0
    assert r.plan_times[playing][-1] == pytest.approx(lshape_plan.duration, abs=r.times[1] - r.times[0] + 1e-9)
    assert np.all(np.diff(r.plan_times[playing]) >= -1e-12)
    # every segment of the plan is played, in order
    assert list(np.unique(r.segments[playing])) == list(range(len(lshape_plan.segments)))
    m = r.metrics_dict()
    assert m["max_joint_tracking_error_rad"] == r.max_joint_error > 0
    assert r.max_joint_error < math.radians(0.5)
    assert r.rms_joint_error <= r.max_joint_error
    assert r.joint_error.shape == (len(r.times), 2)
    assert r.max_object_error < 0.003


def _two_segment_plan(task, rest_z, released, grip=None):
    """A hand-made plan of the L-shape (tests/python/test_plan_format.build_geometry),
    timed: down from the start to height rest_z, arm `released` lets go, retreats and
    comes back, grasps, up 10 cm. With `grip`, the task's max_grip_force."""
    from handmade import build_geometry

    from ikswitch.timing import time_plan

    if grip is not None:
        task = task.replace(params=dict(task.params, max_grip_force=grip))
    task, geo = build_geometry(task, task.make_arms(), rest_z=rest_z, released=released)
    return task, time_plan(task, geo)


def test_a_release_out_of_equilibrium_drops_or_slides_the_object(lshape):
    """The planner's grasp model (static_equilibrium of the validator, the planner's own
    LP): the right arm releases the L-shape 8 cm above the board, the left arm alone
    holds it, which with 100 N of grip it can (about 38 N needed) and with 20 N it
    cannot. In simulation the 100 N plan holds; the 20 N one drops or slides it."""
    from ikswitch.validate import static_equilibrium

    strong, plan = _two_segment_plan(lshape, rest_z=0.10, released=1)
    T = plan.segments[1].object_poses[0]
    assert static_equilibrium(strong, T, [0], [])["feasible"]
    r = execute(strong, plan, compliance=True)
    assert r.success and not r.slid and not r.dropped, r.reason
    weak, weak_plan = _two_segment_plan(lshape, rest_z=0.10, released=1, grip=20.0)
    assert not static_equilibrium(weak, T, [0], [])["feasible"]
    assert weak_plan.segments[1].gripper["force"] == 20.0
    r = execute(weak, weak_plan, compliance=True)
    assert not r.success and (r.slid or r.dropped), r.summary()


def test_a_grip_too_weak_for_the_object_slips(lshape, lshape_plan):
    """The planner's plan with 100 N of grip, executed by grippers that close with 3 N:
    each finger contact holds mu F / 2 = 0.75 N, the two hands 6 N together, about the
    L-shape's weight (5.6 N) before any acceleration: it slips out of the hands."""
    weak = lshape.replace(params=dict(lshape.params, max_grip_force=3.0))
    r = execute(weak, lshape_plan, compliance=True)
    assert not r.success and (r.slid or r.dropped), r.summary()
    assert r.max_grasp_slip > 0.005 or r.dropped


def test_model_error_is_what_it_says():
    e = ModelError.from_magnitudes(3.0, 2.0, direction=(0, 0, 2))
    assert np.allclose(e.base_offset, [0, 0, 0.003])
    assert e.grasp_rotation == pytest.approx(math.radians(2.0))
    assert e.base_error_mm == pytest.approx(3.0)


def test_damped_inverse():
    rng = np.random.default_rng(5)
    J = rng.normal(size=(6, 6))
    assert np.allclose(damped_inverse(J, epsilon=1e-6) @ J, np.eye(6), atol=1e-8)
    U, _, Vt = np.linalg.svd(J)
    Js = U @ np.diag([1, 1, 1, 1, 1, 1e-6]) @ Vt        # nearly singular
    step = damped_inverse(Js, 0.04, 0.04) @ U[:, -1]    # along the lost direction
    assert np.linalg.norm(step) < 1.0 / 0.04            # bounded (the exact inverse gives 1e6)


def test_bad_input(lshape, lshape_plan, tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        execute(lshape, tmp_path / "missing.json")
    chair = tasks.load("chair")
    other = Plan(lshape_plan.segments, task="chair")
    with pytest.raises(ValueError, match="for task 'chair'"):
        load_plan(lshape, other)
    with pytest.raises(ValueError, match="for task 'lshape'"):
        execute(chair, lshape_plan)
    with pytest.raises(ValueError, match="base error"):
        ModelError.from_magnitudes(-1.0, 0.0)
    with pytest.raises(ValueError, match="grasp error"):
        ModelError.from_magnitudes(0.0, -0.5)
    with pytest.raises(ValueError, match="finite"):
        ModelError.from_magnitudes(float("nan"), 0.0)
    with pytest.raises(ValueError, match="direction"):
        ModelError.from_magnitudes(1.0, 0.0, direction=(0, 0, 0))
    with pytest.raises(ValueError, match="kp_force"):
        ComplianceGains(kp_force=-1.0)
    with pytest.raises(ValueError, match="leader"):
        execute(lshape, lshape_plan, config=ExecutionConfig(leader=5))
    with pytest.raises(ValueError, match="compliance"):
        execute(lshape, lshape_plan, compliance="yes")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="bad.json"):
        execute(lshape, bad)


def test_cli_execute_reports_bad_input(tmp_path, capsys, lshape_plan):
    assert main(["execute", "lshape", str(tmp_path / "nope.json")]) == 2
    assert "nope.json" in capsys.readouterr().err
    path = tmp_path / "plan.json"
    lshape_plan.save(path)
    assert main(["execute", "chair", str(path)]) == 2
    assert "for task 'lshape'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["execute", "lshape", str(path), "--base-error-mm", "-2"])
    assert "--base-error-mm" in capsys.readouterr().err
    # An unknown leader (name or index) is named, with the task's arms.
    assert main(["execute", "lshape", str(path), "--leader", "middle"]) == 2
    err = capsys.readouterr().err
    assert "no arm 'middle'" in err and "left, right" in err
    assert main(["execute", "lshape", str(path), "--leader", "2"]) == 2
    assert "out of range" in capsys.readouterr().err


def test_cli_execute_compare_writes_report(tmp_path, lshape_plan):
    path = tmp_path / "plan.json"
    lshape_plan.save(path)
    out = tmp_path / "out"
    code = main(["execute", "lshape", str(path), "--compare", "--base-error-mm", "3", "--out", str(out)])
    report = json.loads((out / "report.json").read_text())
    assert code == (0 if report["success"] and report["position_control"]["success"] else 1)
    assert report["position_control"]["peak_internal_force_n"] > report["peak_internal_force_n"]
    assert (out / "internal_force.png").stat().st_size > 1000


def test_demo_execution_writes_the_report(tmp_path, lshape, lshape_result):
    """The demo's execution part (as ikswitch demo runs it on the chair), here on
    the short L-shape plan: both modes, the animation, the plot and report.json."""
    from PIL import Image

    from ikswitch.sim.commands import DEMO_BASE_ERROR_MM, demo_execution

    ok = demo_execution(lshape, lshape_result, tmp_path)
    report = json.loads((tmp_path / "report.json").read_text())
    assert ok == report["success"]
    assert report["planning"]["regrasps"] == lshape_result.plan.num_switches
    assert report["planning"]["plan_duration_s"] == pytest.approx(lshape_result.plan.duration)
    assert report["model_error"]["base_error_mm"] == pytest.approx(DEMO_BASE_ERROR_MM)
    pc = report["position_control"]
    for key in ("success", "peak_internal_force_n", "rms_internal_force_n", "max_object_error_m", "dropped"):
        assert key in report and key in pc
    assert report["compliance"] and not pc["compliance"]
    assert "max_joint_tracking_error_rad" in report and "max_joint_tracking_error_rad" in pc
    # the demo's model error rotates the object in the follower's hand: position control
    # squeezes harder or lets the grasp slip
    assert report["peak_internal_force_n"] < pc["peak_internal_force_n"] or pc["max_grasp_slip_m"] > 1e-3
    with Image.open(tmp_path / "lshape.gif") as gif:
        # Real-time playback of the simulated run (frames every 12 control cycles at 240 Hz;
        # the GIF writer merges identical frames, adding up their durations).
        total = 0
        for k in range(gif.n_frames):
            gif.seek(k)
            total += gif.info["duration"]
        assert gif.n_frames > 20
        assert total / 1000 == pytest.approx(report["simulated_time_s"], abs=0.1)
    assert (tmp_path / "internal_force.png").stat().st_size > 1000
