"""The task parameters the validator judges a plan under, and their defaults.

A plan is checked under the task's physics and limits, not under what the plan
or the planner's call says: ``task.params`` when it sets a parameter, else its
default as the parameter registry declares it (:data:`ikswitch.parameters.PARAMETERS`,
declared once for the planner, the later stages and the validator):
``velocity_scaling``, ``acceleration_scaling``, ``object_speed_limit``,
``object_angular_speed_limit``, ``clearance``, ``max_grip_force``,
``finger_friction``.
"""

from __future__ import annotations

__all__ = ["value"]


def value(task, name: str) -> float:
    """The task's value of parameter ``name``, or its declared default."""
    params = task.params or {}
    if name in params:
        return float(params[name])
    from ..parameters import PARAMETERS

    return float(PARAMETERS[name].default)
