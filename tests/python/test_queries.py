"""The same-component queries of every class, the OMPL peer on them, the sweep and
the tuned configurations: each harder query meets its class's definition (checked
here from the task, independently of how it was chosen), the run recorded as its
witness connects it again, and the OMPL peer plans valid paths for two and three arms."""

import json

import numpy as np
import pytest

import ikswitch
from ikswitch import _core
from ikswitch.planner import plan, system_of
from ikswitch.tasks import queries as Q


@pytest.fixture(scope="module")
def harder():
    return Q.harder_queries()


def margin(task, qs):
    return min(float(np.min(np.minimum(np.asarray(q) - a.lower, a.upper - np.asarray(q))))
               for a, q in zip(task.make_arms(), qs))


def test_every_class_has_queries():
    names = Q.query_names()
    classes = {Q.query_class(n) for n in names}
    assert classes == set(Q.QUERY_CLASSES)
    for cls in Q.QUERY_CLASSES:
        assert Q.query_names([cls]), cls
    table = Q.harder_table()
    assert table["command"].startswith("python benchmarks/screen_queries.py")
    for cls, s in table["screening"].items():
        assert s["admitted"] == len(Q.query_names([cls])) and s["goal_poses_screened"] >= s["admitted"]
    with pytest.raises(ValueError, match="no same-component query 'nope'"):
        Q.query_class("nope")


def test_queries_meet_their_class(harder):
    for name, task in harder.items():
        info = Q.query_info(name)
        cls = info["class"]
        assert task.max_regrasps == 0 and task.goal_q is not None, name
        assert Q.class_of(task.name) == cls
        d = float(np.linalg.norm(np.asarray(task.goal_pose)[:3, 3] - np.asarray(task.start_pose)[:3, 3]))
        rot = Q.rotation_angle(task.start_pose, task.goal_pose)
        assert d == pytest.approx(info["move"]["distance_m"], abs=1e-3)
        if cls == "long":
            assert d >= 0.4 and rot >= np.pi / 2 - 1e-9, (name, d, np.degrees(rot))
        if cls == "near-limits":
            assert min(margin(task, task.start_q), margin(task, task.goal_q)) < 0.05, name
        if cls == "three-arm":
            assert task.num_arms == 3
        else:
            assert task.num_arms == 2
        if cls == "obstacle":
            # An obstacle in the cell, and the tracker's straight line runs into it
            # (it does not in the cell without it).
            assert len(task.environment) == 2 and info["obstacles"]
            line = _core.track(system_of(task), [np.asarray(q) for q in task.start_q], np.asarray(task.start_pose),
                               np.asarray(task.goal_pose), allow_regrasp=False)
            assert line["status"] == "trapped" and line["reason"] == "collision", line["reason"]
            free = task.replace(environment=task.environment[:1])
            line = _core.track(system_of(free), [np.asarray(q) for q in free.start_q], np.asarray(free.start_pose),
                               np.asarray(free.goal_pose), allow_regrasp=False)
            assert line.get("reason") != "collision"


def test_the_recorded_run_connects_each_harder_query(harder):
    """The witness of each query: the IK-switch planner at IK-switch limit 0 with the
    recorded seed connects it (given time enough on a loaded machine), validated."""
    for name, task in harder.items():
        w = Q.query_info(name)["witness"]
        assert w["planner"] == "ikswitch" and w["max_regrasps"] == 0
        r = plan(task, seed=w["seed"], timeout=max(30.0, 10 * w["timeout"]), max_regrasps=0)
        assert r.success, (name, r.status)
        assert r.global_path.num_switches == 0
        report = ikswitch.validate(task, r)
        assert report.ok, (name, str(report))


def test_three_arm_lshape():
    t = Q.three_arm_lshape()
    assert t.num_arms == 3 and t.arm_names == ["left", "right", "far"]
    assert system_of(t).total_dof == 18


@pytest.mark.parametrize("params", [{"space": "projected", "range": 0.3, "partial_extension": True},
                                    {"space": "atlas"}, {"space": "tangent-bundle"}])
def test_the_ompl_peer_plans_for_three_arms(harder, params):
    """k arms: a three-arm query planned, validated, ending at the designated goal."""
    name = Q.query_names(["three-arm"])[0]
    task = harder[name]
    r = plan(task, seed=1, timeout=30, planner="ompl", **params)
    assert r.success, r.status
    assert ikswitch.validate(task, r).ok
    end = r.global_path.transfers[-1].configuration(-1)
    assert all(np.allclose(a, g, atol=1e-3) for a, g in zip(end, task.goal_q))
    assert len(end) == 3


def test_stock_ompl_says_why_it_fails_on_three_arms(harder):
    task = harder[Q.query_names(["three-arm"])[0]]
    r = plan(task, seed=1, timeout=1.0, planner="ompl")
    assert not r.success
    assert r.status.startswith("timeout: ") and "did not arrive" in r.status and "partial_extension" in r.status


def test_the_sweep_ranks_and_writes_a_tuned_table(tmp_path, monkeypatch):
    from ikswitch.bench import ompl_sweep
    from ikswitch.peers import ompl

    configs = [{"space": "projected", "algorithm": "RRTConnect", "range": 0.3, "partial_extension": True},
               {"space": "projected", "algorithm": "RRTConnect", "range": 0.3}]
    cfg = ompl_sweep.SweepConfig(seeds=2, timeout=2.0, refine=1, queries=("lshape-a",), configurations=configs)
    sweep = ompl_sweep.run_sweep(cfg, tmp_path, log=lambda m: None)
    c = sweep["classes"]["tracked"]
    assert c["queries"] == ["lshape-a"] and c["stock"]["config"] == {}
    # stage 1, then the best configuration's delta x lambda refinements
    assert len(c["ranking"]) == 2 + 9
    best = c["best"]
    assert best["solved"] == best["runs"] == 2
    keys = [ompl_sweep._rank_key(v) for v in c["ranking"]]
    assert keys == sorted(keys)
    assert (tmp_path / "sweep.json").is_file()
    md = ompl_sweep.sweep_markdown(sweep, "cmd")
    assert "| stock | projected RRTConnect (OMPL's defaults) |" in md
    table = ompl_sweep.tuned_table(sweep, "cmd")
    assert table["classes"]["tracked"]["params"] == best["config"]
    assert table["classes"]["two-arm"]["params"] == best["config"]

    # ompl-tuned reads the table: the class of a query, or the two-arm default.
    path = tmp_path / "ompl_tuned.json"
    path.write_text(json.dumps(table))
    monkeypatch.setattr(ompl, "TUNED_FILE", path)
    task = Q.same_component_queries(["lshape-a"])["lshape-a"]
    r = plan(task, seed=0, timeout=10, planner="ompl-tuned")
    assert r.success and r.stats["configuration"].startswith("ompl-tuned (tracked): ")
    assert ikswitch.validate(task, r).ok
    lshape = ikswitch.tasks.load("lshape")
    assert ompl.tuned_configuration(lshape)[0] == "two-arm"
    with pytest.raises(ValueError, match="no tuned configuration for 'nope'"):
        plan(task, seed=0, timeout=1, planner="ompl-tuned", query_class="nope")
    monkeypatch.setattr(ompl, "TUNED_FILE", tmp_path / "missing.json")
    with pytest.raises(ValueError, match="missing.json is missing .run .ikswitch bench ompl-sweep --write-tuned"):
        plan(task, seed=0, timeout=1, planner="ompl-tuned")
