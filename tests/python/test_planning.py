"""Stage-1 planning through the Python API: every returned path is re-checked
from scratch by ikswitch.validate (an independent numpy/FK/collision check)."""

import _thread
import threading
import time

import numpy as np
import pytest

import ikswitch
from ikswitch import tasks
from ikswitch.planner import plan
from ikswitch.tasks.queries import same_component_queries


@pytest.fixture(scope="module")
def queries():
    return same_component_queries()


@pytest.fixture(scope="module", params=["lshape", "chair"])
def task(request):
    return tasks.load(request.param)


def assert_valid(task, result):
    assert result.success, result.status
    report = ikswitch.validate(task, result)
    assert report.ok, str(report)
    return report


@pytest.mark.parametrize("name", ["lshape-a", "lshape-b", "chair-a", "chair-b"])
def test_same_component_queries_are_solved_by_both_planners(queries, name):
    q = queries[name]
    r = plan(q, seed=3, timeout=20)
    assert_valid(q, r)
    assert r.stats["regrasps"] == 0 and r.global_path.num_switches == 0
    b = plan(q, seed=3, timeout=30, planner="ompl-projected", range=0.3)
    assert_valid(q, b)
    assert b.global_path.num_switches == 0
    # Both end at the designated goal configuration (validate checks it too).
    for res in (r, b):
        end = res.global_path.transfers[-1].configuration(-1)
        assert all(np.allclose(a, g, atol=1e-3) for a, g in zip(end, q.goal_q))


def test_baseline_goal_is_the_goal_pose(queries):
    """The baseline ends at one of the goal pose's IK combinations (OMPL
    GoalStates): with goal_configs=k, one of the first k of
    goal_configurations (the arms' FK at its end holds the goal pose)."""
    from ikswitch.planner import goal_configurations

    q = queries["chair-a"].replace(goal_q=None)   # the goal pose, not the designated configuration
    goals = goal_configurations(q)
    assert len(goals) > 3
    for k in (1, 3, None):
        params = {"range": 0.3} if k is None else {"range": 0.3, "goal_configs": k}
        r = plan(q, seed=2, timeout=30, planner="ompl-projected", **params)
        assert_valid(q, r)
        end = r.global_path.transfers[-1].configuration(-1)
        reached = [i for i, g in enumerate(goals) if all(np.allclose(a, b, atol=1e-6) for a, b in zip(end, g))]
        assert reached and reached[0] < (k or len(goals)), (k, reached)
        assert r.params.get("goal_configs") == k
    with pytest.raises(ikswitch.InvalidInputError, match="'goal_configs' must be an integer >= 1"):
        plan(q, seed=2, timeout=1, planner="ompl-projected", goal_configs=0)


def test_reference_tasks_need_regrasps(task):
    for planner, params in [("ikswitch", {}), ("ompl-projected", {"range": 0.3})]:
        r = plan(task, seed=1, timeout=1.5, max_regrasps=0, planner=planner, **params)
        assert not r.success, f"{planner} connected {task.name} without an IK switch"
        assert r.global_path is None and r.status


def test_stage1_within_the_ik_switch_limit(task):
    for seed in range(3):
        r = plan(task, seed=seed, timeout=20)
        report = assert_valid(task, r)
        assert 1 <= r.global_path.num_switches <= task.max_regrasps
        assert report.checks["max_position_residual"] <= 1e-4
        for key in ("total_time", "global_time", "regrasp_time", "iterations", "start_tree", "goal_tree",
                    "regrasps", "stage2_failures"):
            assert key in r.stats
        # Each regrasp switches an arm between two IK solutions of the same grasp pose.
        for g in r.global_path.switches:
            for i in g.arms:
                assert np.abs(g.before[i] - g.after[i]).max() > 1e-3


def test_stage2_counters_and_reused_switches():
    """Stage-2 counters add up, and plans that reuse an IK switch planned for an
    earlier global path (possibly played backwards) validate from scratch."""
    task = tasks.load("chair")
    reused = []
    for seed in range(50):  # few chair plans fail a switch after planning another one: 2 of the first 50
        r = plan(task, seed=seed, timeout=20)
        assert r.success, r.status
        s = r.stats
        rejected = s["equilibrium_failures"] + s["path_failures"] + s["transit_failures"]
        assert rejected <= s["placements_tried"]
        # The screening's rejections and the memory's skips are placements tried too.
        assert rejected + s["reach_failures"] + s["known_failures"] <= s["placements_tried"]
        # Stage 2 planned every switch it was asked for that was neither reused nor failed.
        assert s["stage2_successes"] == s["switch_plans"] - s["switch_cache_hits"] - s["stage2_failures"]
        assert s["refused_paths"] <= s["stage2_failures"]
        assert s["stage2_failures_per_success"] == pytest.approx(s["stage2_failures"] / s["stage2_successes"])
        # Every failed global path failed one switch; every switch of the returned
        # global path was planned or reused.
        assert s["switch_plans"] >= s["stage2_failures"] + r.global_path.num_switches
        assert 0 <= s["switch_cache_hits"] <= s["switch_plans"] - s["stage2_failures"]
        if s["switch_cache_hits"]:
            reused.append(r)
        if len(reused) >= 2:
            break
    assert reused, "no chair plan in 50 seeds reused a switch: the cache is never hit"
    for r in reused:
        assert_valid(task, r)


@pytest.mark.parametrize("name,seed", [("chair", 11), ("lshape", 1)])
def test_one_seed_one_result(name, seed):
    t = tasks.load(name)
    a, b = plan(t, seed=seed, timeout=20), plan(t, seed=seed, timeout=20)
    assert a.success and b.success
    assert a.stats["iterations"] == b.stats["iterations"]
    for ta, tb in zip(a.global_path.transfers, b.global_path.transfers):
        np.testing.assert_array_equal(ta.object_poses, tb.object_poses)
    # The complete plan too, transits (OMPL RRTConnect and its path simplifier) included.
    assert [s.kind for s in a.plan.segments] == [s.kind for s in b.plan.segments]
    for sa, sb in zip(a.plan.segments, b.plan.segments):
        np.testing.assert_array_equal(sa.times, sb.times)
        for ja, jb in zip(sa.joints, sb.joints):
            np.testing.assert_array_equal(ja, jb)


def test_ctrl_c_stops_planning_promptly(task):
    timer = threading.Timer(0.3, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        plan(task, seed=1, timeout=30, max_regrasps=0)
    assert time.perf_counter() - t0 < 1.5
    timer.cancel()
    # The process is still usable.
    assert plan(task, seed=1, timeout=20).success


def test_bad_arguments_raise(task):
    with pytest.raises(ValueError, match="timeout"):
        plan(task, timeout=-1)
    with pytest.raises(ValueError, match="unknown planner"):
        plan(task, planner="rrt-star")
    with pytest.raises(ValueError, match="unknown planner parameter 'stepsize'"):
        plan(task, stepsize=0.3)
    with pytest.raises(ValueError, match="step_size"):
        plan(task, step_size=-0.3)
    with pytest.raises(ValueError, match="max_regrasps"):
        plan(task, max_regrasps=-1)


def test_cli_plan_and_validate(tmp_path, capsys):
    from ikswitch.cli import main

    out = tmp_path / "plan.json"
    assert main(["plan", "lshape", "--seed", "2", "--timeout", "10", "--out", str(out)]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert "SUCCESS" in line and "validated" in line
    assert main(["validate", "lshape", str(out)]) == 0
    assert main(["plan", "lshape", "--max-regrasps", "0", "--timeout", "0.5"]) == 1
    assert "FAILURE" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["lshape", "chair"])
def test_goal_ik_combinations_match_an_independent_enumeration(name):
    """ClosedChainSystem.ik_combinations (the planner's goal configurations)
    against an enumeration with the Python arms and collision world."""
    import itertools

    from ikswitch.planner import goal_configurations, system_of

    task = tasks.load(name)
    G = np.asarray(task.goal_pose)
    combos = system_of(task).ik_combinations(G, task.start_q, limit_margin=1e-3)
    assert combos
    arms = task.make_arms()
    world = task.make_world(arms)
    sols = []
    for arm, grasp in zip(arms, task.grasps):
        s = [q for q in arm.ik(G @ np.asarray(grasp))
             if np.all(q - arm.lower > 1e-3) and np.all(arm.upper - q > 1e-3)]
        sols.append(s)
    expected = [qs for qs in itertools.product(*sols)
                if not world.in_collision(list(qs), object_pose=G, holding=[True] * len(arms))]
    assert len(combos) == len(expected)
    dist = [sum(float(np.sum((q - q0) ** 2)) for q, q0 in zip(qs, task.start_q)) for qs in combos]
    assert dist == sorted(dist)
    for qs in combos:
        assert any(all(np.allclose(a, b, atol=1e-12) for a, b in zip(qs, e)) for e in expected)
        for arm, q, grasp in zip(arms, qs, task.grasps):
            np.testing.assert_allclose(arm.fk(q), G @ np.asarray(grasp), atol=1e-9)
    # The planners' goals: the task's designated goal_q when it has one, else these combinations.
    first = goal_configurations(task)[0]
    for a, b in zip(first, combos[0] if task.goal_q is None else task.goal_q):
        np.testing.assert_array_equal(a, b)
    if task.goal_q is not None:
        assert len(goal_configurations(task)) == 1
        assert any(all(np.allclose(a, b, atol=1e-9) for a, b in zip(task.goal_q, e)) for e in expected)
    with pytest.raises(ValueError, match="reference"):
        system_of(task).ik_combinations(G, task.start_q[:1])
    with pytest.raises(ValueError, match="limit_margin"):
        system_of(task).ik_combinations(G, task.start_q, limit_margin=-1.0)


def test_plans_end_at_the_designated_goal_configuration():
    """The chair designates its goal configuration: the plan ends there (checked
    against the task's goal_q, not the planner's word), and the same plan fails
    validation for a task that designates another one."""
    chair = tasks.load("chair")
    r = plan(chair, seed=0, timeout=30)
    assert_valid(chair, r)
    for q, g in zip(r.plan.final.joints, chair.goal_q):
        assert np.abs(np.asarray(q) - g).max() < 1e-4
    other = chair.replace(goal_q=[q.tolist() for q in chair.ik_combinations()[1][0]])
    report = ikswitch.validate(other, r)
    assert not report.ok and "goal_q" in str(report)
    b = plan(chair.replace(goal_q=None), seed=0, timeout=30)   # the pose alone: any goal combination
    assert_valid(chair.replace(goal_q=None), b)


@pytest.mark.parametrize("factor", [None, 2.0])
def test_placements_keep_the_statics_reserve(task, factor):
    """Every release of a plan is in equilibrium with the reserve statics_safety_factor:
    its support forces lie in friction cones of mu / factor and its grip forces are at
    most max_grip_force / factor (checked here from the plan's own forces, against the
    exact cones, not the planner's pyramids)."""
    from ikswitch.parameters import PARAMETERS

    k = PARAMETERS["statics_safety_factor"].default if factor is None else factor
    assert k > 1
    kwargs = {} if factor is None else {"statics_safety_factor": factor}
    # Seed 0: with factor 2 the L-shape's seeds 2 and 3 need 7-10 s of the default 10 s timeout.
    r = plan(task, seed=0, **kwargs)
    assert_valid(task, r)
    bound = task.params.get("max_grip_force", PARAMETERS["max_grip_force"].default)
    releases = [s for s in r.plan.segments if s.kind == "release"]
    assert releases
    for s in releases:
        eq = s.equilibrium
        assert eq["feasible"]
        assert max(eq["grip_forces"]) <= bound / k * (1 + 1e-9)
        for c, f in zip(s.contacts, np.asarray(eq["support_forces"])):
            n = np.asarray(c["normal"])
            fn = float(f @ n)
            ft = float(np.linalg.norm(f - fn * n))
            assert fn >= -1e-9 and ft <= c["friction"] / k * fn + 1e-6, (c, f)


def test_the_statics_safety_factor_is_checked(task):
    with pytest.raises(ikswitch.InvalidInputError, match="statics_safety_factor"):
        plan(task, seed=0, statics_safety_factor=0.9)
