"""Path lengths of a plan, the same for every planner's plan (benchmark records).

``path_length_joint``: the length of the plan's path in joint space, every
arm's joints stacked (rad; the sum over consecutive waypoints of the Euclidean
norm of the change). ``path_length_object``: the length of the object's path
(m, the sum of its position changes); ``path_length_object_rotation``: the
object's rotation along the path (rad, the sum of the angles between
consecutive orientations). Releases and regrasps add nothing; a transit adds
its arm's motion.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plan_path_lengths"]


def plan_path_lengths(plan) -> dict:
    joint = trans = rot = 0.0
    for seg in plan.segments:
        if len(seg) < 2:
            continue
        Q = np.hstack([np.asarray(q, dtype=float) for q in seg.joints])
        joint += float(np.linalg.norm(np.diff(Q, axis=0), axis=1).sum())
        P = np.asarray(seg.object_poses, dtype=float)
        trans += float(np.linalg.norm(np.diff(P[:, :3, 3], axis=0), axis=1).sum())
        R0, R1 = P[:-1, :3, :3], P[1:, :3, :3]
        cos = (np.einsum("kij,kij->k", R0, R1) - 1.0) / 2.0     # trace(R0^T R1) = 1 + 2 cos(angle)
        rot += float(np.arccos(np.clip(cos, -1.0, 1.0)).sum())
    return {"path_length_joint": joint, "path_length_object": trans, "path_length_object_rotation": rot}
