"""Same-component queries: the built-in tasks with goals that are certainly in
the start's component, because they are reached by closed-chain tracking from
the start through an intermediate pose. With regrasp limit 0 any complete
closed-chain planner must solve them; tests and benchmarks compare the
IK-switch planner with the OMPL constrained baseline on them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SAME_COMPONENT_MOVES", "same_component_queries", "moved"]

# Per query: the task and two moves of the object, each (translation (m),
# world rotation axis, angle (rad)) applied to the pose reached so far.
SAME_COMPONENT_MOVES = {
    "lshape-a": ("lshape", [((-0.07, -0.05, 0.06), (0, 0, 1), 0.3), ((-0.05, 0.05, -0.02), (0, 0, 1), -0.5)]),
    "lshape-b": ("lshape", [((-0.04, 0.0, 0.09), (0, 0, 1), -0.2), ((-0.05, 0.05, -0.05), (1, 0, 0), 0.2)]),
    "chair-a": ("chair", [((0.10, -0.11, 0.04), (1, 0, 0), -0.25), ((-0.09, 0.07, 0.11), (1, 0, 0), 0.01)]),
    "chair-b": ("chair", [((0.11, -0.11, 0.11), (0, 1, 0), 0.16), ((-0.12, -0.01, 0.04), (1, 0, 0), 0.09)]),
}


def moved(T, translation, axis, angle):
    """T rotated by ``angle`` about the world ``axis`` (through its origin) and translated."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    out = np.array(T, dtype=float)
    out[:3, :3] = R @ out[:3, :3]
    out[:3, 3] += translation
    return out


def same_component_queries(names=None) -> dict:
    """``{query name: task}`` with regrasp limit 0; raises RuntimeError if a move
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
        out[name] = task.replace(goal_pose=T, max_regrasps=0, name=f"{task_name}:{name}")
    return out
