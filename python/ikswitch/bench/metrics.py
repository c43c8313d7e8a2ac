"""Path lengths of a plan, the same for every planner's plan (benchmark records).

``path_length_joint``: the length of the plan's path in joint space, every
arm's joints stacked (rad; the sum over consecutive waypoints of the Euclidean
norm of the change). ``path_length_object``: the length of the object's path
(m, the sum of its position changes); ``path_length_object_rotation``: the
object's rotation along the path (rad, the sum of the angles between
consecutive orientations). Releases and grasps add nothing; a transit adds
its arm's motion.
"""

from __future__ import annotations

from ..paths import path_lengths

__all__ = ["plan_path_lengths"]


def plan_path_lengths(plan) -> dict:
    """The lengths of a plan's segments (:func:`ikswitch.paths.path_lengths`, the same
    as a global path's; the OMPL peer's geometric path is measured with it too)."""
    return path_lengths(plan.segments)
