"""Same-component queries: start and goal configurations that one closed-chain
motion joins without an IK switch (with IK-switch limit 0 any complete closed-chain
planner must solve them). Tests and benchmarks compare the IK-switch planner
with the OMPL peer (:mod:`ikswitch.peers.ompl`) on them. Every query designates
its goal configuration (``goal_q``), so that both planners answer the same
question. Query classes:

``tracked``
    The built-in tasks with goals reached by closed-chain tracking from the start
    through an intermediate pose (:data:`SAME_COMPONENT_MOVES`): straight-line
    moves of ikswitch's own tracker, solved in one or two iterations.
``long``
    Moves of at least 0.4 m and 90 deg of object rotation.
``obstacle``
    Moves around a post or a shelf added to the cell between start and goal (the
    straight line from start to goal runs into it).
``near-limits``
    Moves whose start or goal configuration has a joint within 0.05 rad of its limit.
``three-arm``
    Moves of the L-shape held by three arms (:func:`three_arm_lshape`).

The last four are the *harder* queries, stored in ``harder_queries.json`` beside
this file with how they were chosen: random goal poses (not tracked), their IK
combinations closest to the start, screened with the IK-switch planner at IK-switch
limit 0; a query belongs to the set only when a run connected it, and its record
names that run (planner, seed, timeout, time). OMPL played no part in choosing
them. ``benchmarks/screen_queries.py`` wrote the file (its command is in it).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["SAME_COMPONENT_MOVES", "QUERY_CLASSES", "HARDER_QUERIES_FILE", "same_component_queries", "moved",
           "harder_queries", "harder_table", "query_names", "query_class", "class_of", "queries", "query_info",
           "three_arm_lshape", "with_obstacles", "rotation_angle"]

QUERY_CLASSES = ("tracked", "long", "obstacle", "near-limits", "three-arm")

HARDER_QUERIES_FILE = Path(__file__).with_name("harder_queries.json")

# Per query: the task and two moves of the object, each (translation (m),
# world rotation axis, angle (rad)) applied to the pose reached so far.
SAME_COMPONENT_MOVES = {
    "lshape-a": ("lshape", [((-0.07, -0.05, 0.06), (0, 0, 1), 0.3), ((-0.05, 0.05, -0.02), (0, 0, 1), -0.5)]),
    "lshape-b": ("lshape", [((-0.04, 0.0, 0.09), (0, 0, 1), -0.2), ((-0.05, 0.05, -0.05), (1, 0, 0), 0.2)]),
    "chair-a": ("chair", [((0.10, -0.11, 0.04), (1, 0, 0), -0.25), ((-0.09, 0.07, 0.11), (1, 0, 0), 0.01)]),
    "chair-b": ("chair", [((0.11, -0.11, 0.11), (0, 1, 0), 0.16), ((-0.12, -0.01, 0.04), (1, 0, 0), 0.09)]),
}

#: The third arm of :func:`three_arm_lshape`: a VS060 facing the other two from the
#: far side of the table, holding bar A 2 cm from the object frame, its hand turned
#: by pi about the approach axis.
THIRD_ARM_BASE = (0.85, 0.0, 0.0)
THIRD_ARM_GRASP_X = -0.02


def moved(T, translation, axis, angle):
    """T rotated by ``angle`` about the world ``axis`` (through its origin) and translated."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    out = np.array(T, dtype=float)
    out[:3, :3] = R @ out[:3, :3]
    out[:3, 3] += translation
    return out


def rotation_angle(A, B) -> float:
    """The angle (rad) of the rotation between the orientations of poses A and B."""
    R = np.asarray(A)[:3, :3].T @ np.asarray(B)[:3, :3]
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def _rot_z(a):
    T = np.eye(4)
    T[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    return T


def three_arm_lshape(start_q=None):
    """The L-shape task with a third arm, "far" (VS060 based at :data:`THIRD_ARM_BASE`
    facing -x), holding bar A at object x = :data:`THIRD_ARM_GRASP_X`, hand turned by
    pi. The start pose is the L-shape's; ``start_q`` (three joint vectors) defaults to
    the L-shape's two with the far arm's collision-free IK solution of the largest IK
    score. Goal: the start pose (set one with ``replace``), IK-switch limit 0."""
    from . import load
    from .task import ArmSpec

    base = load("lshape")
    T = _rot_z(np.pi)
    T[:3, 3] = THIRD_ARM_BASE
    G = _rot_z(np.pi)
    G[:3, 3] = (THIRD_ARM_GRASP_X, 0.0, 0.0)
    arms = list(base.arms) + [ArmSpec("far", "denso_vs060", base_pose=T)]
    grasps = list(base.grasps) + [G]
    common = dict(arms=arms, grasps=grasps, goal_pose=base.start_pose, max_regrasps=0, name="lshape3",
                  description="The L-shape held by three arms (two of the reference workcell and a third "
                              "facing them): same-component queries.")
    if start_q is not None:
        return base.replace(start_q=[np.asarray(q) for q in start_q], **common)
    far = arms[2].make_arm()
    sols = sorted(far.ik(np.asarray(base.start_pose) @ G), key=lambda q: -far.ik_score(q))
    last = None
    for q in sols:
        try:
            return base.replace(start_q=[*base.start_q, q], **common)
        except ValueError as e:   # this solution collides: the next one
            last = e
    raise RuntimeError(f"three-arm L-shape: no collision-free IK solution of the third arm ({last})")


def with_obstacles(task, obstacles):
    """``task`` with static obstacles added to its environment: ``obstacles`` a list of
    ``{"urdf": name or path, "pose": 4x4}`` (the bundled ``post`` and ``shelf``)."""
    from .task import EnvironmentSpec

    if not obstacles:
        return task
    env = list(task.environment) + [EnvironmentSpec(o["urdf"], np.asarray(o["pose"], float)) for o in obstacles]
    return task.replace(environment=env)


def same_component_queries(names=None) -> dict:
    """The ``tracked`` queries: ``{query name: task}`` with IK-switch limit 0 and the
    tracked end as the designated goal configuration; raises RuntimeError if a move
    cannot be tracked (the models changed and the queries need updating)."""
    from .. import _core
    from ..planner import system_of
    from . import load

    out = {}
    for name, (task_name, moves) in SAME_COMPONENT_MOVES.items():
        if names is not None and name not in names:
            continue
        task = load(task_name)
        system = system_of(task)
        q, T = [np.asarray(x) for x in task.start_q], np.asarray(task.start_pose)
        for d, axis, angle in moves:
            r = _core.track(system, q, T, moved(T, d, axis, angle), allow_regrasp=False)
            if r["status"] != "reached":
                raise RuntimeError(f"same-component query {name}: a move cannot be tracked ({r['reason']})")
            q, T = [j[-1] for j in r["joints"]], r["object_poses"][-1]
        out[name] = task.replace(goal_pose=T, goal_q=q, max_regrasps=0, name=f"{task_name}:{name}")
    return out


def harder_table() -> dict:
    """The contents of ``harder_queries.json`` (``queries``: one record per query;
    ``screening``: how they were chosen; ``command``)."""
    try:
        return json.loads(HARDER_QUERIES_FILE.read_text())
    except FileNotFoundError:
        return {"queries": [], "screening": {}, "command": None}


def _base_task(base: str):
    from . import load

    return three_arm_lshape() if base == "lshape3" else load(base)


def harder_queries(names=None) -> dict:
    """The harder queries, ``{query name: task}`` (IK-switch limit 0, designated goal)."""
    out = {}
    for rec in harder_table()["queries"]:
        if names is not None and rec["name"] not in names:
            continue
        base = with_obstacles(_base_task(rec["base"]), rec.get("obstacles"))
        out[rec["name"]] = base.replace(
            start_q=[np.asarray(q) for q in rec["start_q"]], start_pose=np.asarray(rec["start_pose"]),
            goal_pose=np.asarray(rec["goal_pose"]), goal_q=[np.asarray(q) for q in rec["goal_q"]], max_regrasps=0,
            name=f"{rec['base']}:{rec['name']}")
    return out


def query_names(classes=None) -> list:
    """Names of every query (of the given classes), tracked ones first."""
    names = [(n, "tracked") for n in SAME_COMPONENT_MOVES] + [
        (r["name"], r["class"]) for r in harder_table()["queries"]]
    return [n for n, c in names if classes is None or c in classes]


def query_class(name: str) -> str:
    """The class of a query name; ValueError for an unknown one."""
    if name in SAME_COMPONENT_MOVES:
        return "tracked"
    for r in harder_table()["queries"]:
        if r["name"] == name:
            return r["class"]
    raise ValueError(f"no same-component query {name!r}; queries: {', '.join(query_names())}")


def class_of(task_name: str):
    """The query class of a task by its name (``lshape:lshape-a`` -> ``tracked``), or
    None for a task that is not a query."""
    if not isinstance(task_name, str) or ":" not in task_name:
        return None
    try:
        return query_class(task_name.split(":", 1)[1])
    except ValueError:
        return None


def query_info(name: str) -> dict:
    """What is known of a query: its class, base task and, for a harder query, its
    record (move, joint margins, straight-line tracking, the run that connected it)."""
    if name in SAME_COMPONENT_MOVES:
        return {"name": name, "class": "tracked", "base": SAME_COMPONENT_MOVES[name][0]}
    for r in harder_table()["queries"]:
        if r["name"] == name:
            return {k: v for k, v in r.items() if k not in ("start_q", "start_pose", "goal_pose", "goal_q")}
    raise ValueError(f"no same-component query {name!r}; queries: {', '.join(query_names())}")


def queries(names=None) -> dict:
    """Every query (or those named): ``{name: task}``."""
    wanted = None if names is None else set(names)
    out = same_component_queries(None if wanted is None else wanted & set(SAME_COMPONENT_MOVES))
    out.update(harder_queries(wanted))
    return out
