"""ikswitch: closed-chain manipulation of large objects by several robot arms.

The pipeline in four calls::

    import ikswitch
    task = ikswitch.tasks.load("lshape")                 # or a YAML task file
    result = ikswitch.plan(task, seed=1, timeout=30.0)   # a PlanResult
    report = ikswitch.validate(task, result.plan)        # the independent check
    run = ikswitch.execute(task, result.plan)            # PyBullet, with compliance

Planning (:func:`plan`, :class:`PlanResult`, in :mod:`ikswitch.planner`; its
parameters in :mod:`ikswitch.parameters`); kinematics (:class:`Arm`), every IK
solution of a pose, collision checking (:class:`CollisionWorld`) and the
bundled models of the two-arm Denso VS060 workcell (:mod:`ikswitch.workcell`);
tasks (:mod:`ikswitch.tasks`), global paths (:mod:`ikswitch.paths`), complete
plans and their file format (:class:`Plan`, :mod:`ikswitch.plan_format`),
their independent check (:func:`validate`) and their execution in PyBullet
(:func:`execute`, :mod:`ikswitch.sim`; PyBullet is imported when a plan is
executed, not with the package).
"""

from ._core import (CollisionWorld, InvalidInputError, RigidBody, UnsupportedModelError, __version__,
                    package_search_path, resolve_resource)
from .kinematics import Arm
from .models import urdf_dir, urdf_path
from .workcell import Workcell
from . import geometry, planner, tasks
from .paths import GlobalPath, IKSwitch, Transfer
from .plan_format import Plan, Segment
from .planner import PlanResult, plan
from .tasks import Task
from .sim import execute
from . import validate   # the package; calling it validates (ikswitch.validate(task, plan))
from .validate import ValidationReport

__all__ = [
    "Arm",
    "CollisionWorld",
    "GlobalPath",
    "InvalidInputError",
    "Plan",
    "PlanResult",
    "IKSwitch",
    "RigidBody",
    "Segment",
    "Task",
    "Transfer",
    "UnsupportedModelError",
    "ValidationReport",
    "Workcell",
    "execute",
    "plan",
    "urdf_dir",
    "urdf_path",
    "geometry",
    "package_search_path",
    "resolve_resource",
    "tasks",
    "validate",
    "__version__",
]
