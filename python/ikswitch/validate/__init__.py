"""An independent check of a complete plan, or of a stage-1 global path, against its task.

:func:`validate` re-checks a plan (:class:`ikswitch.Plan`, its JSON file or
dict, or a planner result) or a :class:`ikswitch.paths.GlobalPath` from
scratch, with none of the planner's code: the models are the task's URDF files
loaded afresh by PyBullet (its own parser, kinematics and collision engine),
the statics an LP of its own solved by HiGHS (``scipy.optimize.linprog``), the
trajectory evaluated here from the file format::

    report = ikswitch.validate(task, result)     # or a Plan, a GlobalPath, a dict or a file
    if not report:
        print(report)                            # every failure, naming the segment and the time
    report.checks["max_position_residual"], report.checks["grid_step"]

Plans (format version 2; version 1, the planner's until its timing writes
version 2, is read through a conversion and held to what v1 promised, see
:mod:`ikswitch.validate.inputs`) are checked on a dense uniform time grid:
every :data:`GRID_STEP` = 2 ms of each segment (the ``grid_step`` argument),
its end and each of its points, the trajectory between the points being the
quintic of the format (position, velocity and acceleration matched at both
points; :mod:`ikswitch.validate.trajectory`):

a. closed chain: in a transfer the object pose at each sample is the one the
   first arm implies (its TCP @ grasp^-1), and every other arm's TCP is within
   1e-4 m and 1e-3 rad of ``object_pose @ grasp``; the recorded object poses
   at the points are within the same of the implied one. In a release,
   transit or grasp of arm a the object pose is constant (1e-6) and the other
   arms hold it; arm a holds it where it releases and where it grasps;
b. joint limits, velocity and acceleration limits at every sample (the URDF
   velocity limits and ``<urdf stem>_limits.json`` acceleration limits, or
   without that file the velocity limits over 0.25 s as ikswitch documents, times
   the task's ``params["velocity_scaling"]`` and
   ``params["acceleration_scaling"]``, default 0.5 and 0.3 as the planner's;
   relative slack 1e-6); in a transfer the speed of the object frame's origin
   and its angular speed within ``params["object_speed_limit"]`` (0.25 m/s) and
   ``params["object_angular_speed_limit"]`` (0.5 rad/s); every segment starts
   and ends at rest (velocities and accelerations within 1e-6); in a release
   and a grasp every arm is still, in a transit of arm a every other arm
   (1e-9 rad);
c. continuity: each segment starts where the previous one ends, in positions,
   velocities and accelerations (1e-6) and the object pose (1e-6 m and rad);
   the plan starts at the task's start_q and start_pose (1e-4) and ends at
   its goal_pose, and at its goal_q when it designates one (1e-4);
d. collisions (:mod:`ikswitch.validate.collision`): every pair of links of
   the arms, the object and the environment at least the task's clearance
   ``params["clearance"]`` (default 3 mm) apart at every sample (links of one
   arm: not touching), touching being a collision, except a holding arm's fingers and the object, and the
   object and a support plane it rests on (while it rests, and in the descent
   and lift of a transfer) as long as it does not sink into it by more than
   1e-4 m;
e. static equilibrium at every release (:mod:`ikswitch.validate.statics`):
   the object on its support contacts and in the hands of the other arms
   (finger friction ``params["finger_friction"]``, grip force at most
   ``params["max_grip_force"]`` and at most the force each arm last closed
   with), friction cones as 48-edge inscribed pyramids; a release whose
   recorded equilibrium is infeasible fails too;
f. the sequence: each IK switch (the segments between two transfers) is,
   for one arm at a time, its release, one or more transits and its grasp,
   and there are at most ``task.max_regrasps`` IK switches; releases open and
   grasps close the gripper over its duration, then settle (the segment
   lasting duration + settle), with a grip force within max_grip_force;
g. the plan's ``task`` name is the task's name (exactly).

Global paths: for every transfer and waypoint, the grasps (1e-4 m, 1e-3
rad), the joint limits, joint speeds between waypoints within the velocity
limits, collisions as in (d) at samples between waypoints (joints linear,
the object geodesic, no sample moving the object more than 5 mm or 0.01 rad
nor a joint more than 0.01 rad); continuity with the task's start and at each
IK switch (1e-6; an IK switch moves only its listed arms, and its ``after``
configuration holds the grasps, is within the limits and collision free); the
goal (1e-4) and goal_q; at most ``task.max_regrasps`` IK switches.
"""

from __future__ import annotations

import math
import numbers
import os
import sys
import types

from . import statics as _statics
from .inputs import Malformed, PlanData, load
from .report import Failures, ValidationReport
from .scene import scene_of

__all__ = ["GRID_STEP", "ValidationReport", "grasp_half_widths", "static_equilibrium", "support_contacts",
           "validate"]

GRID_STEP = 0.002   # s, the plan check's time grid


def validate(task, result_or_path, *, max_listed: int = 10, grid_step: float = GRID_STEP) -> ValidationReport:
    """Check a plan or a stage-1 global path against ``task`` (a
    :class:`ikswitch.tasks.Task` or the name or file of one); see the module
    docstring for the checks.

    ``result_or_path``: a planner result (its ``plan`` when it has one, else
    its ``global_path``), a :class:`ikswitch.Plan` or
    :class:`ikswitch.paths.GlobalPath`, a dict of either (possibly under a
    ``"plan"`` or ``"global_path"`` key) or the path of a JSON file of one. At
    most ``max_listed`` failures of each kind are listed (the rest counted).
    ``grid_step`` (s): the step of the plan check's time grid.
    """
    if isinstance(grid_step, bool) or not isinstance(grid_step, numbers.Real) or not math.isfinite(grid_step) \
            or grid_step <= 0:
        raise ValueError(f"validate: grid_step must be a positive number of seconds, got {grid_step!r}")
    if isinstance(task, (str, os.PathLike)):
        from .. import tasks as _tasks

        task = _tasks.load(task)
    fails = Failures(max_listed)
    checks: dict = {}
    try:
        loaded = load(result_or_path)
    except Malformed as e:
        if e.what == "plan":
            checks["kind"] = "plan"
        fails.add("structure", f"malformed {e.what}: {e}")
        return ValidationReport(ok=False, failures=fails.result(), checks=checks)
    with scene_of(task) as scene:
        if isinstance(loaded, PlanData):
            from .plan import validate_plan

            checks["kind"] = "plan"
            validate_plan(task, loaded, scene, fails, checks, float(grid_step))
        else:
            from .path import validate_path

            validate_path(task, loaded, scene, fails, checks)
    return ValidationReport(ok=not fails, failures=fails.result(), checks=checks)


def support_contacts(task, object_pose, tolerance: float = _statics.SUPPORT_TOLERANCE) -> list:
    """The object's support contacts at ``object_pose`` (its box corners, as
    PyBullet reads the object, within ``tolerance`` m of a support plane of the
    task); see :func:`ikswitch.validate.statics.support_contacts`."""
    with scene_of(task) as scene:
        found = _statics.support_contacts(task, object_pose, scene.object_shape, tolerance)
    return [{k: c[k] for k in ("point", "normal", "friction")} for c in found]


def grasp_half_widths(task) -> list:
    """Per arm, the distances from its TCP to the object's surface along TCP +y and -y."""
    with scene_of(task) as scene:
        return _statics.grasp_half_widths(task, scene.object_shape)


def static_equilibrium(task, object_pose, holding, contacts=None, grip_bounds=None) -> dict:
    """Static equilibrium of the object at ``object_pose`` on ``contacts`` (default
    :func:`support_contacts`) held by the arms ``holding``, as :func:`validate`
    checks it at a release; see :func:`ikswitch.validate.statics.static_equilibrium`."""
    with scene_of(task) as scene:
        boxes = scene.object_shape
        contacts = _statics.support_contacts(task, object_pose, boxes) if contacts is None else list(contacts)
        return _statics.static_equilibrium(task, object_pose, holding, contacts, boxes,
                                           [a.pad_half_length for a in scene.arms], grip_bounds)


class _CallableModule(types.ModuleType):
    """``ikswitch.validate`` is this package, and calling it calls :func:`validate`:
    ``ikswitch.validate(task, plan)`` works however the package was imported
    (``import ikswitch.validate as v`` gives the package, not the function)."""

    def __call__(self, task, result_or_path, **kwargs) -> ValidationReport:
        return validate(task, result_or_path, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
