"""Execution of k arms (ikswitch.sim): one leader, k - 1 compliant followers.

* k = 3 compliance on a short three-UR5 plan built here (the bar lifted, the right arm
  released and grasped again while the two others hold it, the bar carried on): the internal
  wrench stays bounded under a model error, and the object follows the plan's object
  poses within what the leader's own tracking explains (computed here through the
  planning model's forward kinematics of the leader's measured joints);
* a planned ur5_trio plan and a planned two-arm cell of PyPI robots (ur5_bar), each up to
  its first IK switch and the transfer after it, executed without a drop or slip;
* the report and the plot name the arms and their roles; bad input.

Runs are short (a few simulated seconds each) to keep the suite's time small."""

import dataclasses

import numpy as np
import pytest

from ikswitch import Plan, tasks
from ikswitch.cli import main
from ikswitch.geometry import inverse, pose_residual
from ikswitch.planner import plan
from ikswitch.sim import ExecutionConfig, ModelError, execute, load_plan, make_report
from ikswitch.sim.world import SLIP_DISTANCE

pytest.importorskip("pybullet")
if "example-robot-data" not in __import__("ikswitch.models", fromlist=["x"]).installed_packages():
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

from plans_v2 import ik_switch, plan_dict, transfer  # noqa: E402  (after the skips)

BASE_ERROR = ModelError.from_magnitudes(3.0, 0.0)      # the first follower's base 3 mm off


@pytest.fixture(scope="module")
def trio():
    return tasks.load("ur5_trio")


@pytest.fixture(scope="module")
def trio_handmade(trio):
    """Lift the bar 4 cm and carry it 4 cm along x (all three hold), IK-switch the right
    arm (a follower) in the air while left and middle hold, carry the bar back down."""
    arms = trio.make_arms()
    T = np.asarray(trio.start_pose, dtype=float)
    qs = [np.asarray(q, dtype=float) for q in trio.start_q]
    up, qs, T = transfer(trio, arms, qs, T, [0.04, 0.0, 0.04], 1.2)
    switch = ik_switch(trio, arms, qs, T, 1, retreat_distance=0.04, duration=0.7)
    down, qs, T = transfer(trio, arms, qs, T, [-0.04, 0.0, -0.04], 1.2)
    d = plan_dict(trio, arms, [up] + switch + [down])
    return trio.replace(goal_pose=T), Plan.from_dict(d)


@pytest.fixture(scope="module")
def trio_runs(trio_handmade):
    """Compliance led by the middle arm (any arm may lead; left and right follow, left's
    base 3 mm off) and position control of all three, on the same plan and error."""
    task, p = trio_handmade
    return (execute(task, p, compliance=True, model_error=BASE_ERROR, config=ExecutionConfig(leader=2)),
            execute(task, p, compliance=False, model_error=BASE_ERROR, config=ExecutionConfig(leader=2)))


def _planned_object(p, t):
    """The plan's object pose at plan time t, from its segments' knots: position linear,
    rotation slerped between the two knots around t (scipy's Slerp; the knots are 20 ms
    or less apart, so this is within micrometres of the plan's quintic)."""
    from scipy.spatial.transform import Rotation, Slerp

    starts = np.concatenate([[0.0], np.cumsum([s.duration for s in p.segments])])
    k = min(int(np.searchsorted(starts, t, side="right")) - 1, len(p.segments) - 1)
    seg = p.segments[k]
    u = np.clip(t - starts[k], seg.times[0], seg.times[-1])
    j = min(int(np.searchsorted(seg.times, u, side="right")), len(seg.times) - 1)
    i = max(j - 1, 0)
    a = 0.0 if seg.times[j] == seg.times[i] else (u - seg.times[i]) / (seg.times[j] - seg.times[i])
    A, B = np.asarray(seg.object_poses[i], dtype=float), np.asarray(seg.object_poses[j], dtype=float)
    T = np.eye(4)
    T[:3, :3] = Slerp([0.0, 1.0], Rotation.from_matrix([A[:3, :3], B[:3, :3]]))(a).as_matrix()
    T[:3, 3] = (1 - a) * A[:3, 3] + a * B[:3, 3]
    return T


def test_three_arm_compliance_bounds_the_internal_wrench(trio_runs, trio_handmade):
    """A follower's base 3 mm off squeezes the three-arm chain under position control;
    the two compliant followers take the error out (the two-arm controller's bound,
    half the position-controlled peak, and the residual at the end of the run)."""
    task, _ = trio_handmade
    comp, pos = trio_runs
    assert comp.success, comp.reason
    assert not comp.dropped and not comp.slid
    assert comp.wrenches.shape[1:] == (3, 6) and comp.holding.shape[1] == 3
    # 3 mm against the chain's stiffness (1e4 N/m or more at a TCP): tens of newtons.
    assert pos.rms_internal_force > 5.0
    assert comp.peak_internal_force < 0.5 * pos.peak_internal_force
    assert comp.rms_internal_force < 0.35 * pos.rms_internal_force
    # Bounded to the end: the last 0.2 s (three arms holding at the goal) far below the squeeze.
    tail = comp.times > comp.times[-1] - 0.2
    assert comp.closed[tail].all()
    assert comp.internal_force[tail].max() < 0.25 * pos.internal_force[tail].max()
    # The internal force is each holding hand's force beyond its share of the load: the
    # least-norm split (moments over the pads' 1 cm lever) of the hands' summed wrench,
    # here by numpy's SVD pseudo-inverse of the scaled grasp matrix.
    com = np.asarray(task.object.com, dtype=float)
    for j in np.flatnonzero(comp.closed)[::40]:
        h = np.flatnonzero(comp.holding[j])
        c = (comp.object_poses[j] @ np.append(com, 1.0))[:3]
        blocks = []
        for i in h:
            r = comp.tcp_positions[j, i] - c
            B = np.eye(6)
            B[3:, :3] = [[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]]    # moment of f about c
            B[:, 3:] *= 0.01                                                       # unknowns tau / 1 cm
            blocks.append(B)
        W = comp.wrenches[j, h].sum(axis=0)                    # recorded about the COM
        u = np.linalg.pinv(np.hstack(blocks)) @ W
        shares = u.reshape(len(h), 6)[:, :3]
        expected = np.linalg.norm(comp.wrenches[j, h, :3] - shares, axis=1)
        assert expected.max() == pytest.approx(comp.internal_force[j], rel=1e-6, abs=1e-9)
        assert np.allclose(expected, comp.internal_force_per_arm[j, h], rtol=1e-6, atol=1e-9)


def test_three_arm_object_follows_the_plan(trio_handmade, trio_runs):
    """The object against the plan's own object poses (read from its knots here, not
    through the simulation's sampling). The leader is position controlled and the
    followers comply, so the object is where the leader's hand holds it: its error is
    the leader's tracking error, FK of the leader's measured joints through the planning
    model times the inverse grasp, plus the grasp's give (its contact points stretch up
    to SLIP_DISTANCE before they slip; with the pads 2 cm apart, a rotation of up to
    2 SLIP_DISTANCE / 2 cm, moving points 0.3 m from the pads by 3 mm at most: we allow
    1 mm, a rotation of 1 / 300 rad)."""
    task, p = trio_handmade
    comp, _ = trio_runs
    leader = task.make_arms()[comp.leader]
    G = np.asarray(task.grasps[comp.leader], dtype=float)
    on_plan = np.flatnonzero(comp.segments >= 0)
    worst = 0.0
    for j in on_plan[::5]:
        planned = _planned_object(p, comp.plan_times[j])
        dp, dr = pose_residual(comp.object_poses[j], planned)
        via_leader = leader.fk(comp.joint_positions[comp.leader][j]) @ inverse(G)
        lp, lr = pose_residual(via_leader, planned)
        assert dp <= lp + 1e-3, (comp.plan_times[j], dp, lp)
        assert dr <= lr + 1.0 / 300.0, (comp.plan_times[j], dr, lr)
        worst = max(worst, dp)
    # The leader's own servo lag: its TCP stiffness (about 1e4 N/m) against the few newtons
    # the compliant followers leave, and the joint servos' tracking along the plan: mm.
    assert worst < 3e-3, worst
    assert comp.final_object_error < 2e-3


def test_one_arm_released_while_the_two_others_hold(trio_runs, trio_handmade):
    _, p = trio_handmade
    comp, _ = trio_runs
    transit = np.flatnonzero(comp.segments == 2)          # up, release, transit, grasp, down
    assert len(transit)
    assert not comp.holding[transit, 1].any()
    assert comp.holding[transit][:, [0, 2]].all() and comp.closed[transit].all()
    assert max(comp.release_motions) < 2e-3                 # held in the air by the two others


def test_report_and_plot_name_the_arms(trio_runs, trio):
    comp, pos = trio_runs
    report = make_report(comp, pos)
    assert report["leader"] == "middle"
    assert [a["name"] for a in report["arms"]] == trio.arm_names
    assert [a["role"] for a in report["arms"]] == ["follower", "follower", "leader"]
    assert [a["role"] for a in report["position_control"]["arms"]] == ["position controlled"] * 2 + ["leader"]
    # Per arm: the largest internal force while it holds is the run's peak for one of them.
    assert max(a["peak_internal_force_n"] for a in report["arms"]) == pytest.approx(comp.peak_internal_force)
    assert report["arms"][1]["held_fraction"] < 1.0 == report["arms"][0]["held_fraction"]
    assert "leader middle, followers left, right" in comp.summary()
    assert comp.arms_summary()[2].startswith("middle (leader)")
    from ikswitch.sim.report import internal_force_figure

    fig = internal_force_figure([comp, pos], "t")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    for name, role in (("left", "follower"), ("right", "follower"), ("middle", "leader")):
        assert any(lab.startswith(f"{name} ({role})") for lab in labels), labels
    assert any("right" == t.get_text() for t in fig.axes[0].texts)     # the released arm's span


def _first_switch(p):
    """The plan up to its first IK switch's grasp (the first transfer, a release, the
    transit and the grasp): a short run that has every kind of segment."""
    k = [s.kind for s in p.segments].index("grasp")
    return dataclasses.replace(p, segments=p.segments[:k + 1])


def _solved(task, seeds=range(4)):
    for s in seeds:
        r = plan(task, seed=s, timeout=30.0)
        if r.success and r.plan.num_switches >= 1:
            return r.plan
    pytest.fail(f"{task.name}: no plan with an IK switch in {len(seeds)} seeds")


@pytest.mark.parametrize("name", ["ur5_trio", "ur5_bar"])
def test_a_planned_cell_executes_without_drop_or_slip(name):
    """A planned plan of the three-UR5 cell and of the two-UR5 cell (example-robot-data),
    up to its first IK switch's grasp, under compliance with a model error: the object
    reaches that point of the plan, no drop, no slip; while the released arm is away the
    others hold the object (on the support)."""
    task = tasks.load(name)
    p = _first_switch(_solved(task))
    run = execute(task, p, compliance=True, model_error=BASE_ERROR)      # judged at the plan's end
    assert run.success, run.reason
    assert not run.dropped and not run.slid
    assert run.max_grasp_slip < 1e-3
    assert run.max_object_error < 0.01
    released = next(s.arm for s in p.segments if s.kind == "release")
    assert not run.holding[:, released].all()         # the switch was executed


def test_bad_input(trio, trio_handmade, tmp_path, capsys):
    task, p = trio_handmade
    bar = tasks.load("ur5_bar")
    with pytest.raises(ValueError, match="the plan is for task 'ur5_trio', not for 'ur5_bar'"):
        execute(bar, p)
    anonymous = Plan(p.segments, task="")
    with pytest.raises(ValueError, match="the plan moves 3 arm"):
        load_plan(bar, anonymous)
    with pytest.raises(ValueError, match="leader is 3; the task has 3 arms"):
        execute(task, p, config=ExecutionConfig(leader=3))
    with pytest.raises(ValueError, match="ModelError.arm is 4"):
        execute(task, p, model_error=ModelError(arm=4))
    path = tmp_path / "trio_plan.json"
    p.save(path)
    assert main(["execute", "ur5_bar", str(path)]) == 2
    assert "the plan is for task 'ur5_trio'" in capsys.readouterr().err
    assert main(["execute", "ur5_trio", str(path), "--leader", "4"]) == 2
    assert "out of range" in capsys.readouterr().err


def test_arms_of_different_models_execute():
    """A UR5 (example-robot-data, 6 joints) and a Panda (pybullet_data, 7 joints, its base
    turned and raised) carry the ur5_bar cell's bar 4 cm up and out and back under
    compliance, the Panda following with its base 3 mm off: each arm's joints its own
    model's, the wrist sensors found on robots without an ft_sensor_joint, no drop, no slip."""
    import copy

    from ikswitch.geometry import rot_z, translation

    ur5 = tasks.load("ur5_bar")
    d = ur5.to_dict(relative_to=tasks.builtin_path("ur5_bar").parent)
    d["name"] = "ur5_panda_bar"
    d["arms"][1] = {"name": "panda", "urdf": "package://pybullet_data/franka_panda/panda.urdf",
                    "base_link": "panda_link0", "tip_link": "panda_grasptarget",
                    "joint_positions": {"panda_finger_joint1": 0.04},
                    "base_pose": (translation(0.0, 0.45, 0.05) @ rot_z(-0.3)).tolist()}
    d.pop("goal_q", None)
    task = tasks.Task.from_dict(copy.deepcopy(d), base_dir=tasks.builtin_path("ur5_bar").parent)
    arms = task.make_arms()
    T = np.asarray(task.start_pose, dtype=float)
    qs = [np.asarray(q, dtype=float) for q in task.start_q]
    out, qs, T = transfer(task, arms, qs, T, [0.04, 0.0, 0.04], 1.2)
    back, qs, T = transfer(task, arms, qs, T, [-0.04, 0.0, -0.04], 1.2)
    p = Plan.from_dict(plan_dict(task, arms, [out, back]))
    run = execute(task, p, compliance=True, model_error=BASE_ERROR)
    assert run.success, run.reason
    assert not run.dropped and not run.slid
    assert [q.shape[1] for q in run.joint_positions] == [6, 7]
    assert run.max_object_error < 3e-3
    assert [a["role"] for a in run.arms_dict()] == ["leader", "follower"]
