"""The Python face of :class:`ikswitch._core.Arm`: also reads acceleration limits."""

from __future__ import annotations

from . import _core
from .models import acceleration_limits as _limits_file

__all__ = ["Arm"]


class Arm(_core.Arm):
    """A serial arm read from a URDF chain ``base_link`` -> ``tip_link``.

    ``base_pose`` (4x4) places the base link in the world. Acceleration limits
    (a sequence, or a dict by joint name) come from ``acceleration_limits`` or,
    when not given, from ``<urdf stem>_limits.json`` beside the URDF (as for the
    bundled VS060); otherwise they are infinite. With ``expected_dof`` a chain
    with another number of joints raises InvalidInputError.

    Queries: ``fk(q)`` (4x4), ``jacobian(q)`` (6 x n, world axes, rows v then w),
    ``ik(T)`` (every solution within limits as an (m, n) array), ``diff_ik``,
    ``ik_score``, and batch versions ``fk_batch``, ``jacobian_batch``, ``ik_batch``.
    """

    def __init__(self, urdf_path, base_link, tip_link, base_pose=None, acceleration_limits=None, expected_dof=None):
        urdf_path = str(urdf_path)
        if acceleration_limits is None:
            acceleration_limits = _limits_file(urdf_path)
        super().__init__(urdf_path, base_link, tip_link, base_pose, acceleration_limits, expected_dof)

    def __repr__(self):
        return f"Arm({self.name!r}, {self.base_link!r} -> {self.tip_link!r}, dof={self.dof})"
