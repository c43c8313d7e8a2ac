"""ikswitch: closed-chain manipulation of large objects by several robot arms.

Kinematics (:class:`Arm`), every IK solution of a pose, collision checking
(:class:`CollisionWorld`) and the bundled models of the two-arm Denso VS060
workcell (:mod:`ikswitch.workcell`).
"""

from ._core import CollisionWorld, InvalidInputError, RigidBody, UnsupportedModelError, __version__
from .kinematics import Arm
from .models import urdf_dir, urdf_path
from .workcell import Workcell

__all__ = [
    "Arm",
    "CollisionWorld",
    "InvalidInputError",
    "RigidBody",
    "UnsupportedModelError",
    "Workcell",
    "urdf_dir",
    "urdf_path",
    "__version__",
]
