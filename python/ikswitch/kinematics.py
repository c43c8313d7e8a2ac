"""The Python face of :class:`ikswitch._core.Arm`: also reads acceleration limits."""

from __future__ import annotations

from . import _core
from .models import acceleration_limits as _limits_file

__all__ = ["Arm", "DEFAULT_ACCELERATION_TIME"]

#: s: an arm without acceleration limits (no ``<urdf stem>_limits.json`` and none
#: given) gets, for each joint, its velocity limit divided by this: full speed
#: from rest in 0.25 s. Chosen below the VS060's own ratios (its accelerations are
#: 5.0 to 7.9 times its velocities, full speed in 0.13-0.2 s), as an unknown arm's
#: drives are better assumed weaker than a small industrial arm's.
DEFAULT_ACCELERATION_TIME = 0.25


class Arm(_core.Arm):
    """A serial arm read from a URDF chain ``base_link`` -> ``tip_link``.

    ``base_pose`` (4x4) places the base link in the world. Acceleration limits
    (a sequence, or a dict by joint name) come from ``acceleration_limits`` or,
    when not given, from ``<urdf stem>_limits.json`` beside the URDF (as for the
    bundled VS060); without either, each joint's velocity limit divided by
    :data:`DEFAULT_ACCELERATION_TIME` (URDF has no field for them; a joint without
    a finite velocity limit then has none). With ``expected_dof`` a chain with
    another number of joints raises InvalidInputError.

    ``redundancy`` (keyword only, 7-joint arms): how ``ik`` resolves the
    redundancy, ``{"joint": name, "samples": n}`` or ``{"joint": name, "values":
    [...]}``. The joint is held at each value, by default the centres of 8 equal
    cells of its range, and the other six joints are solved in every branch
    (closed form where the remaining chain has one: KUKA iiwa with joint 3
    held, Franka Panda with joint 7; numeric otherwise). The default joint is
    the first of joints 3, 7, 1, 5, 2, 4, 6 whose holding leaves a closed form.
    ``arm.redundancy`` gives the options in force, ``arm.ik_at(T, value)`` the
    solutions at any one value.

    Robot descriptions with meshes: ``mesh_collision`` is ``"bvh"`` (the meshes as
    given, the default) or ``"convex"`` (one convex hull per mesh);
    ``packages`` ({name: folder}) and ``package_path`` ([folder, ...]) say where
    ``package://`` URIs point, before IKSWITCH_PACKAGE_PATH, ROS_PACKAGE_PATH and
    the URDF's own folder and its ancestors (:func:`ikswitch.resolve_resource`);
    ``joint_positions`` ({joint: value}) places the links on movable joints off the
    chain (gripper fingers), which otherwise stand at 0 clamped into their limits
    (mimic joints follow their master).

    Queries: ``fk(q)`` (4x4), ``jacobian(q)`` (6 x n, world axes, rows v then w),
    ``ik(T)`` (every solution within limits as an (m, n) array), ``diff_ik``,
    ``ik_score``, and batch versions ``fk_batch``, ``jacobian_batch``, ``ik_batch``.
    """

    def __init__(self, urdf_path, base_link, tip_link, base_pose=None, acceleration_limits=None, expected_dof=None,
                 *, redundancy=None, mesh_collision=None, packages=None, package_path=None, joint_positions=None):
        urdf_path = str(urdf_path)
        if acceleration_limits is None:
            acceleration_limits = _limits_file(urdf_path)
        super().__init__(urdf_path, base_link, tip_link, base_pose, acceleration_limits, expected_dof,
                         redundancy=redundancy, mesh_collision=mesh_collision, packages=packages,
                         package_path=package_path, joint_positions=joint_positions,
                         acceleration_time=DEFAULT_ACCELERATION_TIME if acceleration_limits is None else None)

    def __repr__(self):
        return f"Arm({self.name!r}, {self.base_link!r} -> {self.tip_link!r}, dof={self.dof})"
