"""ikswitch: closed-chain manipulation of large objects by several robot arms.

Kinematics (:class:`Arm`), every IK solution of a pose, collision checking
(:class:`CollisionWorld`) and the bundled models of the two-arm Denso VS060
workcell (:mod:`ikswitch.workcell`); tasks (:mod:`ikswitch.tasks`), global
paths (:mod:`ikswitch.paths`), complete plans (:mod:`ikswitch.plan`) and their
independent check (:func:`validate`).
"""

from ._core import (CollisionWorld, InvalidInputError, RigidBody, UnsupportedModelError, __version__,
                    package_search_path, resolve_resource)
from .kinematics import Arm
from .models import urdf_dir, urdf_path
from .workcell import Workcell
from . import geometry, planner, tasks
from .paths import GlobalPath, Regrasp, Transfer
from .plan import Plan, Segment
from .tasks import Task
from . import validate   # the package; calling it validates (ikswitch.validate(task, plan))
from .validate import ValidationReport

__all__ = [
    "Arm",
    "CollisionWorld",
    "GlobalPath",
    "InvalidInputError",
    "Plan",
    "Regrasp",
    "RigidBody",
    "Segment",
    "Task",
    "Transfer",
    "UnsupportedModelError",
    "ValidationReport",
    "Workcell",
    "urdf_dir",
    "urdf_path",
    "geometry",
    "package_search_path",
    "resolve_resource",
    "tasks",
    "validate",
    "__version__",
]
