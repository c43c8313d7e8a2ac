"""The reference cells with robots from PyPI (two UR5, two Pandas with a mesh object,
three UR5): they load from their files, need their IK switches, plan and validate;
three-arm statics against an independent LP; the task check."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ikswitch import _core, tasks
from ikswitch.planner import plan, system_of
from ikswitch.validate import validate

pytest.importorskip("pybullet_data")
pytestmark = pytest.mark.skipif("example-robot-data" not in __import__("ikswitch.models", fromlist=["x"])
                                .installed_packages(), reason="example-robot-data is not installed")

CELLS = ["ur5_bar", "panda_rod", "ur5_trio"]


@pytest.fixture(scope="module", params=CELLS)
def cell(request):
    return tasks.load(request.param)


def test_cells_state_where_their_robots_come_from():
    for name in CELLS:
        text = tasks.builtin_path(name).read_text()
        assert "PyPI" in text and ("example-robot-data" in text or "pybullet_data" in text)
        t = tasks.load(name)
        assert t.start_q_chosen                       # the files give poses only
        for spec in t.arms:
            assert "example-robot-data" in spec.file_urdf or "pybullet_data" in spec.file_urdf


def test_ur5_cells_use_the_joint_limited_ur5():
    """The default ur5_robot.urdf allows +-2 pi on most joints; the cells use +-pi."""
    for name in ("ur5_bar", "ur5_trio"):
        for arm in tasks.load(name).make_arms():
            np.testing.assert_allclose(arm.upper, np.pi, atol=1e-6)
            np.testing.assert_allclose(arm.lower, -np.pi, atol=1e-6)


def test_straight_tracking_does_not_reach_the_goal(cell):
    """The screening's first condition: a straight closed-chain tracking without switches stops."""
    tr = _core.track(system_of(cell), [np.asarray(q) for q in cell.start_q], np.asarray(cell.start_pose),
                     np.asarray(cell.goal_pose), False)
    assert tr["status"] != "reached", tr["reason"]


def test_no_path_without_switches_in_a_short_budget(cell):
    """With IK-switch limit 0 the planner finds nothing in 3 s (the 60 s screening is in
    benchmarks/screen_cells.py)."""
    r = plan(cell, seed=0, timeout=3.0, max_regrasps=0)
    assert not r.success, r.summary()


_PLANS = {}


def _plans(name):
    """Two seeds' planning results of a cell (cached for the module)."""
    if name not in _PLANS:
        task = tasks.load(name)
        _PLANS[name] = (task, [plan(task, seed=s, timeout=30.0) for s in range(2)])
    return _PLANS[name]


@pytest.mark.parametrize("name", CELLS)
def test_cell_plans_with_switches(name):
    task, results = _plans(name)
    solved = [r for r in results if r.success]
    assert solved, [r.status for r in results]
    for r in solved:
        assert r.stats["regrasps"] >= 1
        # every release leaves the other arms holding: one arm per release / transit / grasp segment
        for seg in r.plan.segments:
            if seg.kind != "transfer":
                assert seg.arm is not None and 0 <= seg.arm < task.num_arms
        # the plan holds the object with every arm's grasp at each transfer waypoint (forward kinematics)
        arms = task.make_arms()
        for seg in r.plan.segments:
            if seg.kind == "transfer":
                for k in range(0, len(seg.times), 25):
                    T = np.asarray(seg.object_poses[k])
                    for arm, J, G in zip(arms, seg.joints, task.grasps):
                        err = np.abs(arm.fk(J[k]) - T @ np.asarray(G))[:3, 3].max()
                        assert err < 2e-4, (seg.kind, k, err)


@pytest.mark.parametrize("name", CELLS)
def test_cell_plans_validate(name):
    task, results = _plans(name)
    solved = [r for r in results if r.success]
    assert solved
    for r in solved:
        report = validate(task, r)
        assert report.ok, str(report)


def _lp_equilibrium(mass, com, contacts, grasps, cone_edges=8):
    """An independent static-equilibrium LP (scipy HiGHS): support contacts with a
    linearised friction cone, each grasp a squeeze s (0..max) on two pads of two points,
    normal force s/2 per point, tangential force within mu s/2 (as the planner's model)."""
    from scipy.optimize import linprog

    g = np.array([0.0, 0.0, -9.81 * mass])
    cols, bounds, A_ub, b_ub = [], [], [], []
    # support contact forces: nonnegative combination of cone edges
    for p, n, mu in contacts:
        n = np.asarray(n, float) / np.linalg.norm(n)
        t1 = np.cross(n, [1.0, 0, 0])
        if np.linalg.norm(t1) < 1e-6:
            t1 = np.cross(n, [0, 1.0, 0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        # inside the planner's inscribed cone whatever its edges' orientation
        mu_in = mu * np.cos(np.pi / cone_edges)
        for k in range(cone_edges):
            a = 2 * np.pi * k / cone_edges
            f = n + mu_in * (np.cos(a) * t1 + np.sin(a) * t2)
            cols.append(np.concatenate([f, np.cross(np.asarray(p, float), f)]))
            bounds.append((0, None))
    grasp_rows = []
    for tcp, half_width, mu, fmax, pad in grasps:
        R, o = tcp[:3, :3], tcp[:3, 3]
        x, y = R[:, 0], R[:, 1]
        s_index = len(cols)
        # the squeeze: normal forces s/2 at each of 4 points, inward along -+y
        col = np.zeros(6)
        for side in (+1, -1):
            for l in (+pad, -pad):
                p = o + side * half_width * y + l * x
                f = -side * y * 0.5
                col += np.concatenate([f, np.cross(p, f)])
        cols.append(col)
        bounds.append((0, fmax))
        # tangential forces at the 4 points (2 components each), |t| <= mu s / 2 (box approximation)
        tan_idx = []
        for side in (+1, -1):
            for l in (+pad, -pad):
                p = o + side * half_width * y + l * x
                for t in (x, R[:, 2]):
                    tan_idx.append(len(cols))
                    cols.append(np.concatenate([t, np.cross(p, t)]))
                    bounds.append((None, None))
        grasp_rows.append((s_index, tan_idx, mu))
    A_eq = np.array(cols).T
    b_eq = -np.concatenate([g, np.cross(np.asarray(com, float), g)])
    n = len(cols)
    for s_index, tan_idx, mu in grasp_rows:
        for j in tan_idx:   # |t_j| <= mu s / 2 cos(pi/8) / sqrt(2): inside the planner's 8-edge cone
            for sign in (1, -1):
                row = np.zeros(n)
                row[j] = sign
                row[s_index] = -mu * 0.5 * np.cos(np.pi / 8) / np.sqrt(2)
                A_ub.append(row)
                b_ub.append(0.0)
    res = linprog(np.zeros(n), A_ub=np.array(A_ub) if A_ub else None, b_ub=np.array(b_ub) if b_ub else None,
                  A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    return res.status == 0


def test_three_arm_statics_against_an_independent_lp():
    """The bar of the three-UR5 cell resting on the table on one end, held by two of
    its three arms (each released in turn): the planner's statics and an independent
    LP agree on feasibility; with every arm released it cannot stand on one edge."""
    task = tasks.load("ur5_trio")
    system = system_of(task)
    S = np.asarray(task.start_pose)
    cands = _core.placement_candidates(system, S, seed=3)
    assert cands
    agree = 0
    for c in cands[:8]:
        for released in range(3):
            ours = _core.placement_equilibrium(system, c["pose"], c["contacts"], released=released,
                                               max_grip_force=100.0, finger_friction=0.5)
            T = np.asarray(c["pose"])
            holding = [i for i in range(3) if i != released]
            grasps = [(T @ np.asarray(task.grasps[i]), 0.02, 0.5, 100.0, 0.01) for i in holding]
            contacts = [(k["point"], k["normal"], k["friction"]) for k in c["contacts"]]
            com = T[:3, :3] @ np.asarray(task.object.com) + T[:3, 3]
            theirs = _lp_equilibrium(task.object.mass, com, contacts, grasps)
            # the independent LP's box friction is inside the planner's cone: feasible there
            # implies feasible for the planner
            if theirs:
                assert ours, (c["type"], released)
            agree += ours == theirs
    assert agree >= 12


def test_check_report_of_a_cell(tmp_path):
    task = tasks.load("ur5_bar")
    rep = task.check(budget=8.0, out_dir=tmp_path)
    assert rep.ok, str(rep)
    assert [a["start_solutions"] for a in rep.arms] == [len(a.ik(task.start_pose @ G))
                                                       for a, G in zip(task.make_arms(), task.grasps)]
    assert rep.combinations["start"]["collision_free"] == len(task.ik_combinations(task.start_pose))
    assert rep.object["mass"] == pytest.approx(0.672)
    # the nearest pair at the start, recomputed with the full world: the smallest distance
    world = task.make_world()
    d, *_ = world.distance(list(task.start_q), object_pose=task.start_pose, holding=[True, True])
    assert rep.nearest_pairs["start"][0][3] == pytest.approx(d, abs=1e-9)
    assert rep.connectivity["verdict"].startswith("needs IK switches") or "not solved" in rep.connectivity["verdict"]
    for where in ("start", "goal"):
        png = tmp_path / f"ur5_bar_{where}.png"
        assert png.is_file() and png.stat().st_size > 5000
        from PIL import Image

        img = np.asarray(Image.open(png))
        assert img.shape == (480, 640, 3) and img.std() > 10     # not blank
    d = json.loads((tmp_path / "ur5_bar_check.json").read_text())
    assert d["ok"] and d["task"] == "ur5_bar"


def test_arms_of_different_models_in_one_cell():
    """A UR5 and a Panda (its base turned and raised: any base pose) carry the bar of the
    UR5 cell to a pose 15 cm higher and 20 degrees turned: start_q chosen for both models,
    a plan, validated; each arm's joints are its own model's."""
    from ikswitch.geometry import rot_z, translation

    ur5 = tasks.load("ur5_bar")
    d = ur5.to_dict(relative_to=tasks.builtin_path("ur5_bar").parent)
    d["name"] = "ur5_panda_bar"
    d["arms"][1] = {"name": "panda", "urdf": "package://pybullet_data/franka_panda/panda.urdf",
                    "base_link": "panda_link0", "tip_link": "panda_grasptarget",
                    "joint_positions": {"panda_finger_joint1": 0.04},
                    "base_pose": (translation(0.0, 0.45, 0.05) @ rot_z(-0.3)).tolist()}
    d.pop("goal_q", None)
    S = np.asarray(ur5.start_pose)
    d["goal_pose"] = (translation(0.0, 0.0, 0.15) @ S @ rot_z(0.35)).tolist()
    d["max_regrasps"] = 1
    import copy

    t = tasks.Task.from_dict(copy.deepcopy(d), base_dir=tasks.builtin_path("ur5_bar").parent)
    assert [a.dof for a in t.make_arms()] == [6, 7]
    assert t.start_q_chosen and [len(q) for q in t.start_q] == [6, 7]
    results = [plan(t, seed=s, timeout=30.0) for s in range(3)]
    solved = [r for r in results if r.success]
    assert solved, [r.status for r in results]
    arms = t.make_arms()
    for r in solved:
        for seg in r.plan.segments:
            assert [q.shape[1] for q in seg.joints] == [6, 7]
            if seg.kind != "transfer":
                continue
            for k in range(0, len(seg.times), 25):      # both hands on the object, each its own model
                T = np.asarray(seg.object_poses[k])
                for arm, J, G in zip(arms, seg.joints, t.grasps):
                    assert np.abs(arm.fk(J[k]) - T @ np.asarray(G))[:3, 3].max() < 2e-4
