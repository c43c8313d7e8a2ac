"""The reference two-arm workcell: two Denso VS060 arms with F/T sensors and
grippers, side by side along y and facing +x, on pedestals whose tops are
flush with the support surface z = 0 (reference data, section 3).

The bases are 1.072 m apart (the authors' setup; the paper's text quotes an
optimised 1.042 m): pass ``base_distance`` to change it.
"""

from __future__ import annotations

import numpy as np

from . import _core
from .kinematics import Arm
from .models import urdf_path

__all__ = ["Workcell", "translation"]

BASE_DISTANCE = 1.072
ARM_NAMES = ("left", "right")


def translation(x: float, y: float, z: float) -> np.ndarray:
    """A 4x4 pose with identity rotation."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


class Workcell:
    """Arms, environment and (optionally) a held object, with a collision world.

    ``object`` is a bundled model name (``"lshape"``, ``"chair"``), a URDF path, or None.
    """

    def __init__(self, object: str | None = None, base_distance: float = BASE_DISTANCE):
        if not np.isfinite(base_distance) or base_distance <= 0:
            raise ValueError(f"base_distance must be a positive distance in metres, got {base_distance!r}")
        robot = urdf_path("denso_vs060")
        self.base_poses = [translation(0.0, -base_distance / 2, 0.0), translation(0.0, base_distance / 2, 0.0)]
        self.arms = [Arm(robot, "base_link", "tcp", base_pose=B) for B in self.base_poses]
        self.arm_names = list(ARM_NAMES)
        self.environment_urdf = urdf_path("workcell")
        self.object_urdf = None
        if object is not None:
            self.object_urdf = object if str(object).endswith(".urdf") else urdf_path(object)
        self.world = _core.CollisionWorld(self.arms, object_urdf=self.object_urdf,
                                          environment=[self.environment_urdf], arm_names=self.arm_names)
        self.object = _core.RigidBody.from_urdf(self.object_urdf) if self.object_urdf else None
